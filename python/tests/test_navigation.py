"""The Navigator and the simulator from Python: a short closed loop that must
reach its goal, observations from your own masks and descriptors, the JSON
of a step."""
import numpy as np
import pytest

import robohop
from robohop import sim

STUFF = ("floor", "ceiling", "wall")


def choose_goal(world, poses, path_m, ids_of, width=320, height=240):
    """As `eval navigation`'s easy split: an object covering >= 4 % of a teach
    frame near its centre, within 0.9 m of that pose; the start is the teach
    pose 3 m of path before it, at least 2.5 m (geodesic) from the object."""
    for f in range(len(poses)):
        if path_m[f] < 4.0:
            continue
        ids = ids_of(f)
        values, counts = np.unique(ids, return_counts=True)
        for v, c in zip(values.tolist(), counts.tolist()):
            if v <= 0 or c < 0.04 * width * height or world.category_of(v) in STUFF:
                continue
            if abs(np.nonzero(ids == v)[1].mean() - width / 2) > 0.3 * width:
                continue
            field = world.geodesic_to_object(v)
            start = int(np.searchsorted(path_m, path_m[f] - 3.0, side="right")) - 1
            if field(poses[f]) <= 0.9 and field(poses[start]) >= 2.5:
                return f, v, start, field
    raise AssertionError("no goal object seen up close on the teach run")


def test_closed_loop_in_the_simulator_reaches_the_goal():
    world = sim.World(seed=1)
    teach = world.teach_run()
    poses = [tuple(p) for p in teach["poses"]]
    frames = {}

    def frame(i):
        if i not in frames:
            frames[i] = world.render(poses[i])
        return frames[i]

    goal_frame, goal_object, start, field = choose_goal(world, poses, teach["path_m"],
                                                        lambda i: frame(i).instance_ids)
    # Map the teach frames from a little before the start to just past the goal.
    first, last = max(0, start - 4), min(len(poses) - 1, goal_frame + 2)
    builder = robohop.MapBuilder()
    for i in range(first, last + 1):
        builder.add_frame(frame(i).rgb, rgb=True)
    m = builder.build()
    goals = []  # nodes of frames near the goal frame that are mostly the goal object
    for i in range(max(first, goal_frame - 2), last + 1):
        is_goal = frame(i).instance_ids == goal_object
        for n in m.nodes_of_frame(i - first):
            mask = m.mask(int(n))
            if 2 * np.count_nonzero(mask & is_goal) >= np.count_nonzero(mask):
                goals.append(int(n))
    assert goals

    navigator = robohop.Navigator(m, mode="continuous")
    assert navigator.step(frame(first).bgr).state == "idle"
    navigator.set_goal(goals)
    robot = world.robot(poses[start])  # with the bumper reflex, as eval navigation
    pose = robot.pose
    start_distance = field(pose)
    for _ in range(150):
        if field(pose) <= 1.0:
            break
        s = navigator.step(robot.render().rgb, rgb=True)
        assert not s.final or s.state == "done", (s.state, s.reason)
        if s.final:
            break
        pose, _ = robot.step(s.v, s.omega)
    assert start_distance >= 2.5
    assert field(pose) <= 1.0, f"ended {field(pose):.2f} m from the goal object (started {start_distance:.2f} m)"


def test_step_with_own_masks_and_descriptors():
    world = sim.World(seed=2)
    teach = world.teach_run()
    poses = [tuple(p) for p in teach["poses"]][:8]
    dim = max(i for i, _ in world.categories) + 1

    def observe(pose):  # ground-truth segments, one-hot descriptors
        ids = world.render(pose).instance_ids
        labels = [v for v, c in zip(*np.unique(ids, return_counts=True)) if v > 0 and c >= 0.002 * ids.size]
        masks = np.stack([ids == v for v in labels])
        return masks, np.eye(dim, dtype=np.float32)[labels]

    builder = robohop.MapBuilder(threshold=0.5)
    for p in poses:
        masks, desc = observe(p)
        builder.add_frame(world.render(p).bgr, masks=masks, descriptors=desc)
    m = builder.build()
    navigator = robohop.Navigator(robohop.NavigationMap(m, layers=1), mode="continuous")
    navigator.set_goal(m.nodes_of_frame(m.num_frames - 1))
    s = navigator.step(*observe(poses[0]))
    assert s.matches > 0 and s.state in ("move", "search", "done")
    d = s.to_dict()
    assert {"step", "state", "reason", "v", "omega", "matches", "path_length"} <= set(d)
    assert d["state"] == s.state and d["v"] == pytest.approx(s.v) and d["matches"] == s.matches
    with pytest.raises(ValueError, match="descriptors"):
        navigator.step(observe(poses[0])[0], np.ones((1, dim), np.float32))
    with pytest.raises(ValueError, match="mode"):
        robohop.Navigator(m, mode="sideways")
    navigator.stop()
    assert navigator.step(*observe(poses[0])).state == "stopped"

    # Controller options by name, with the controllers' own ranges.
    assert "continuous.forward_speed" in robohop.controller_option_names()
    nav_map = robohop.NavigationMap(m, layers=1, retriangulate=True)
    assert nav_map.stuff.shape == (m.num_nodes,)
    still = robohop.Navigator(nav_map, mode="continuous", controller={"continuous.forward_speed": 0.0,
                                                                      "continuous.goal_lock": False})
    still.set_goal(m.nodes_of_frame(m.num_frames - 1))
    moving = robohop.Navigator(nav_map, mode="continuous")
    moving.set_goal(m.nodes_of_frame(m.num_frames - 1))
    a, b = moving.step(*observe(poses[0])), still.step(*observe(poses[0]))
    assert a.state == b.state == "move" and a.v > 0 and b.v == 0
    with pytest.raises(ValueError, match="continuous.speeed"):
        robohop.Navigator(m, controller={"continuous.speeed": 1})
    with pytest.raises(TypeError, match=r"^controller\['discrete.done_frames'\]: expected an int, got float$"):
        robohop.Navigator(m, controller={"discrete.done_frames": 2.5})
    with pytest.raises(ValueError, match="forward_speed"):
        robohop.Navigator(m, controller={"continuous.forward_speed": -1})
    with pytest.raises(TypeError, match="continuous.tau"):
        robohop.Navigator(m, controller={"continuous.tau": "6"})


def own_descriptor_map(seed=2, frames=8):
    """A map of your own segments and descriptors (ground-truth masks, one-hot
    rows of the world's instance ids: `dim` dimensions), and how to observe."""
    world = sim.World(seed=seed)
    poses = [tuple(p) for p in world.teach_run()["poses"]][:frames]
    dim = max(i for i, _ in world.categories) + 1

    def observe(pose):
        ids = world.render(pose).instance_ids
        labels = [v for v, c in zip(*np.unique(ids, return_counts=True)) if v > 0 and c >= 0.002 * ids.size]
        return np.stack([ids == v for v in labels]), np.eye(dim, dtype=np.float32)[labels]

    builder = robohop.MapBuilder(threshold=0.5)
    for p in poses:
        builder.add_frame(world.render(p).bgr, masks=observe(p)[0], descriptors=observe(p)[1])
    return world, poses, dim, observe, builder.build()


def test_own_descriptors_map_refuses_an_image_and_says_what_to_do():
    """Issue 24.1: step(image) on a map of your own descriptors described the
    image with the classical describer (424-dim) and multiplied it with the
    map's rows unchecked; the Localizer refused without saying what to do."""
    world, poses, dim, observe, m = own_descriptor_map()
    navigator = robohop.Navigator(m, mode="continuous")
    navigator.set_goal(m.nodes_of_frame(m.num_frames - 1))
    image = world.render(poses[0]).bgr
    advice = f"this map was built with your own {dim}-dim descriptors"
    with pytest.raises(robohop.Error, match=advice) as e:
        navigator.step(image)
    assert "step(masks, descriptors)" in str(e.value)
    # The Localizer does not describe the image as classical first (the map's
    # build options record the caller's masks and descriptors): it says so.
    with pytest.raises(robohop.Error, match="segmented by the caller") as e:
        robohop.Localizer(m).localize(image)
    assert "localize(image, masks, descriptors)" in str(e.value)
    assert navigator.step(*observe(poses[0])).state in ("move", "search", "done")


def test_step_refuses_descriptors_of_another_dimension_and_masks_of_another_aspect():
    """Issue 24.13: any descriptor dimension and any mask aspect were accepted."""
    world, poses, dim, observe, m = own_descriptor_map()
    for mode in ("continuous", "discrete"):
        navigator = robohop.Navigator(m, mode=mode)
        navigator.set_goal(m.nodes_of_frame(m.num_frames - 1))
        masks, desc = observe(poses[0])
        for d in (16, 1, 5000):
            other = np.ones((len(masks), d), np.float32)
            with pytest.raises(robohop.Error, match=f"dimension {d} but the map's nodes have {dim}"):
                navigator.step(masks, other)
        wide = np.concatenate([masks, masks], axis=2)  # (K, 240, 640) against 320 x 240 frames
        with pytest.raises(robohop.Error, match=r"640 x 240 .* 320 x 240"):
            navigator.step(wide, desc)
        assert navigator.step(masks, desc).state != "failed"


def test_stuff_goal_refused_at_set_goal_naming_node_area_rule_and_option():
    """Issue 24.2: a goal node so large it is stuff (> stuff_area_fraction) is
    cut out of the planning graph; set_goal accepted it and every step then
    failed 'goal unreachable' without a reason."""
    world, poses, dim, observe, m = own_descriptor_map()
    stuff = robohop.NavigationMap(m, layers=1).stuff
    areas = [(int(n), float(m.mask(int(n)).mean())) for n in np.nonzero(stuff)[0]]
    large = [(n, a) for n, a in areas if a > 0.1]
    assert large, "no node covers more than 10% of its frame (test premise)"
    node, area = large[0]
    navigator = robohop.Navigator(m, mode="continuous")
    navigator.set_goal(m.nodes_of_frame(m.num_frames - 1))
    with pytest.raises(robohop.Error) as e:
        navigator.set_goal(node)
    message = str(e.value)
    for part in (f"goal node {node} (frame ", f"covers {100 * area:.1f}% of its frame",
                 "more than stuff_area_fraction 0.1", "NavigationMap(m, stuff_area_fraction="):
        assert part in message, (part, message)
    assert list(navigator.goals) == list(m.nodes_of_frame(m.num_frames - 1))  # the goal it had
    # With the limit raised it is no stuff: accepted.
    loose = robohop.Navigator(robohop.NavigationMap(m, layers=1, stuff_area_fraction=1.0, stuff_width_fraction=1.0))
    loose.set_goal(node)


def test_world_arrays_and_motion():
    world = sim.World(seed=3, width=64, height=48)
    pose = tuple(world.teach_run()["poses"][0])
    f = world.render(pose)
    assert f.bgr.shape == (48, 64, 3) and f.bgr.dtype == np.uint8
    assert np.array_equal(f.rgb, f.bgr[:, :, ::-1])
    assert f.instance_ids.dtype == np.int32 and f.depth.dtype == np.float32 and np.all(f.depth > 0)
    (x, y, yaw), collided = world.step(pose, 0.5, 0.0)
    assert not collided and np.hypot(x - pose[0], y - pose[1]) == pytest.approx(0.5 * world.dt, rel=1e-3)
    with pytest.raises(robohop.Error):
        world.step(pose, float("nan"), 0.0)


def test_robot_is_the_unicycle_through_the_bumper_reflex():
    world = sim.World(seed=3, width=64, height=48)
    start = tuple(world.teach_run()["poses"][0])
    robot, bare = world.robot(start), world.robot(start, bumper_recovery=False)
    assert robot.bumper_recovery and not bare.bumper_recovery
    assert np.array_equal(robot.render().bgr, world.render(start).bgr)
    # Drive straight on until a wall or object blocks the translation.
    pose = start
    for _ in range(400):
        pose, collided = robot.step(0.5, 0.0)
        assert (pose, collided) == bare.step(0.5, 0.0)  # the same until a bump
        if collided:
            break
    assert collided, "never bumped into anything"
    # After the bump the reflex turns in place 3 steps (full rate, the way the command turned: left for
    # omega >= 0), then drives straight (3 steps, unless it bumps again); the bare unicycle keeps pushing.
    for i in range(4):
        before = robot.pose
        pose, _ = robot.step(0.5, 0.0)
        if i < 3:
            assert robot.command == (0.0, 1.5) and pose[:2] == before[:2], i
        else:
            assert robot.command == (0.5, 0.0), i
    bare_pose, bare_collided = bare.step(0.5, 0.0)
    assert bare.command == (0.5, 0.0) and bare_collided and bare_pose != pose
    assert robot.steps == bare.steps + 3
    with pytest.raises(robohop.Error, match="not free space"):
        robot.reset((-1000.0, -1000.0, 0.0))
    with pytest.raises(robohop.Error):
        robot.step(float("inf"), 0.0)
    robot.reset(start)
    assert robot.pose == start and robot.steps == 0 and not robot.collided
