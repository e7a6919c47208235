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
    pose, collided, recovery, turn = poses[start], False, 0, 1.0
    start_distance = field(pose)
    for _ in range(150):
        if field(pose) <= 1.0:
            break
        s = navigator.step(world.render(pose).rgb, rgb=True)
        assert not s.final or s.state == "done", (s.state, s.reason)
        if s.final:
            break
        v, omega = s.v, s.omega
        if collided:  # bumper reflex, as eval navigation: turn 3 steps, then 3 straight
            if recovery == 0:
                turn = 1.0 if omega >= 0 else -1.0
            recovery = 6
        if recovery > 0:
            v, omega = (0.0, turn * 1.5) if recovery > 3 else (v, 0.0)
            recovery -= 1
        pose, collided = world.step(pose, v, omega)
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
    with pytest.raises(ValueError, match="discrete.done_frames: an integer"):
        robohop.Navigator(m, controller={"discrete.done_frames": 2.5})
    with pytest.raises(ValueError, match="forward_speed"):
        robohop.Navigator(m, controller={"continuous.forward_speed": -1})
    with pytest.raises(TypeError, match="continuous.tau"):
        robohop.Navigator(m, controller={"continuous.tau": "6"})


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
