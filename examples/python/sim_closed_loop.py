"""A closed loop in robohop's simulator, in Python: teach (render a run and
map it), then repeat (render, Navigator.step, sim.Robot.step) until the goal object
is within 1 m.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sim_closed_loop.py --seed 1 [--top-down out.png]
"""
import argparse

import numpy as np

import robohop
from robohop import sim


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-steps", type=int, default=150)
    ap.add_argument("--top-down", help="write the world from above with the trajectory (PNG)")
    args = ap.parse_args()

    world = sim.World(seed=args.seed)
    teach = world.teach_run()
    poses, path_m = [tuple(p) for p in teach["poses"]], teach["path_m"]

    # Goal (as `eval navigation`'s easy split): an object covering >= 4 % of a
    # teach frame near its centre, within 0.9 m of that pose, and a start 3 m
    # of teach path before it, at least 2.5 m away.
    def pick():
        for f in range(len(poses)):
            if path_m[f] < 4.0:
                continue
            ids = world.render(poses[f]).instance_ids
            for v, c in zip(*[a.tolist() for a in np.unique(ids, return_counts=True)]):
                if v <= 0 or c < 0.04 * ids.size or world.category_of(v) in ("floor", "ceiling", "wall"):
                    continue
                if abs(np.nonzero(ids == v)[1].mean() - ids.shape[1] / 2) > 0.3 * ids.shape[1]:
                    continue
                field = world.geodesic_to_object(v)
                start = int(np.searchsorted(path_m, path_m[f] - 3.0, side="right")) - 1
                if field(poses[f]) <= 0.9 and field(poses[start]) >= 2.5:
                    return f, v, start, field
        raise SystemExit("no goal object on this seed's teach run")

    goal_frame, goal_object, start, field = pick()

    # Teach: map the frames around the way from start to goal.
    builder = robohop.MapBuilder()
    first, last = max(0, start - 4), min(len(poses) - 1, goal_frame + 2)
    for i in range(first, last + 1):
        builder.add_frame(world.render(poses[i]).bgr)
    m = builder.build()
    goals = [int(n) for i in range(goal_frame - 2, last + 1) for n in m.nodes_of_frame(i - first)
             if (world.render(poses[i]).instance_ids[m.mask(int(n))] == goal_object).mean() >= 0.5]

    # Repeat, with the robot eval navigation drives (its bumper reflex included).
    navigator = robohop.Navigator(m)
    navigator.set_goal(goals)
    robot = world.robot(poses[start])
    pose, trajectory = robot.pose, [robot.pose]
    for _ in range(args.max_steps):
        if field(pose) <= 1.0:
            break
        step = navigator.step(robot.render().bgr)
        if step.final:
            break
        pose, _ = robot.step(step.v, step.omega)
        trajectory.append(pose)
    print(f"goal {world.category_of(goal_object)} (instance {goal_object}): {len(trajectory) - 1} steps, "
          f"{field(trajectory[0]):.2f} m -> {field(pose):.2f} m, {'reached' if field(pose) <= 1.0 else 'not reached'}")
    if args.top_down:
        robohop.write_image(args.top_down, world.top_down([poses[first:last + 1], trajectory],
                                                          goal_instance=goal_object))
    return 0 if field(pose) <= 1.0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
