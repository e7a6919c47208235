#!/usr/bin/python3
"""The measurements of the ROS nodes (issue 12's acceptance), on this machine:

1. latency: an image message -> the Twist message through ROS, against the
   Navigator's own step time (median over --frames frames, classical
   pipeline): the ROS overhead must be <= 10 ms;
2. closed-loop success rate through ROS (robohop_sim in lockstep +
   robohop_navigator, maps made from teach-run bags) against
   `robohop eval navigation` on the same episodes (easy split, seeds 1-5,
   4 episodes each by default).

  /usr/bin/python3 ros/scripts/ros_closed_loop.py --build build [--seeds 1-5] [--episodes 4] [--json OUT]
"""
import argparse
import json
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "test"))
from rosharness import ClosedLoop, RosWorld, eval_episodes, map_seed_from_bag, wait_for  # noqa: E402


def measure_latency(world, robohop, frames):
    import rosbag
    import rospy
    from geometry_msgs.msg import Twist
    from sensor_msgs.msg import Image
    from robohop_ros.msg import NavigatorStatus
    from robohop_ros.srv import SetGoal
    db, mapped = map_seed_from_bag(world, robohop, 1, world.dir)
    with rosbag.Bag(os.path.join(world.dir, "teach1.bag")) as b:
        images = [m for _, m, _ in b.read_messages(topics=["/camera/image"])]
    world.node("robohop_navigator", "robohop_navigator", {"map": db, "image_timeout": 10.0}, {"image": "/camera/image"})
    replies, statuses = [], []
    subs = [rospy.Subscriber("/cmd_vel", Twist, lambda m: replies.append(time.perf_counter()), queue_size=10,
                             tcp_nodelay=True),
            rospy.Subscriber("/robohop_navigator/status", NavigatorStatus, lambda m: statuses.append(m), queue_size=10,
                             tcp_nodelay=True)]
    pub = rospy.Publisher("/camera/image", Image, queue_size=1, tcp_nodelay=True)
    rospy.wait_for_service("/robohop_navigator/set_goal", timeout=60)
    set_goal = rospy.ServiceProxy("/robohop_navigator/set_goal", SetGoal)
    wait_for(lambda: pub.get_num_connections() > 0, 30, "the navigator's image subscription")
    last_frame = mapped["frames"] - 1
    r = set_goal(use_frame_segment=True, frame=last_frame, segment=0)
    assert r.success, r.message
    latencies, steps = [], []
    k = 0
    while len(latencies) < frames:
        if statuses and statuses[-1].final:
            set_goal(use_frame_segment=True, frame=last_frame, segment=0)  # keep it navigating
        img = images[k % len(images)]
        k += 1
        n_r, n_s = len(replies), len(statuses)
        img.header.stamp = rospy.Time.now()
        t0 = time.perf_counter()
        pub.publish(img)
        wait_for(lambda: len(replies) > n_r and len(statuses) > n_s, 30, "the reply to an image")
        s = statuses[n_s]
        if s.final or s.step == 0:
            continue  # the Navigator did not process this frame
        latencies.append(replies[n_r] - t0)
        steps.append(s.step_time)
    for sub in subs:
        sub.unregister()
    world.stop("robohop_navigator")
    ros_ms = 1000 * statistics.median(latencies)
    nav_ms = 1000 * statistics.median(steps)
    return {"frames": len(latencies), "median_image_to_twist_ms": ros_ms, "median_navigator_step_ms": nav_ms,
            "median_overhead_ms": 1000 * statistics.median([a - b for a, b in zip(latencies, steps)]),
            "difference_of_medians_ms": ros_ms - nav_ms}


def parse_seeds(text):
    out = []
    for item in text.split(","):
        a, _, b = item.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--robohop", default=None)
    ap.add_argument("--seeds", default="1-5")
    ap.add_argument("--episodes", type=int, default=4)
    ap.add_argument("--split", default="easy")
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--skip-latency", action="store_true")
    ap.add_argument("--skip-sr", action="store_true")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    robohop = args.robohop or os.path.join(args.build, "bin", "robohop")
    result = {}
    with RosWorld(args.build) as world:
        if not args.skip_latency:
            result["latency"] = measure_latency(world, robohop, args.frames)
            print("latency: %s" % json.dumps(result["latency"]), flush=True)
        if not args.skip_sr:
            t0 = time.time()
            ev = eval_episodes(robohop, args.seeds, args.episodes, split=args.split, env=world.env)
            eval_s = time.time() - t0
            print("eval navigation: SR %.2f over %d episodes (%.0f s)" %
                  (ev["success_rate"] if "success_rate" in ev else
                   sum(e["success"] for e in ev["episodes"]) / len(ev["episodes"]), len(ev["episodes"]), eval_s),
                  flush=True)
            rows = []
            for seed in parse_seeds(args.seeds):
                db, _ = map_seed_from_bag(world, robohop, seed, world.dir)
                loop = ClosedLoop(world, seed, db)
                for ep in [e for e in ev["episodes"] if e["seed"] == seed]:
                    r = loop.run_episode(ep)
                    r["eval_success"] = ep["success"]
                    r["eval_steps"] = ep["steps"]
                    r.pop("step_times")
                    rows.append(r)
                    print("seed %d episode %d: eval %s (%d steps), ROS %s (%d steps)" %
                          (seed, ep["episode"], ep["success"], ep["steps"], r["outcome"], r["steps"]), flush=True)
                loop.close()
            n = len(rows)
            result["closed_loop"] = {
                "episodes": n, "split": args.split, "seeds": args.seeds,
                "sr_ros": sum(r["success"] for r in rows) / n,
                "sr_eval": sum(r["eval_success"] for r in rows) / n,
                "agree": sum(r["success"] == r["eval_success"] for r in rows),
                "rows": rows}
            c = result["closed_loop"]
            print("closed loop: SR through ROS %.2f, eval navigation %.2f, %d/%d episodes agree" %
                  (c["sr_ros"], c["sr_eval"], c["agree"], n), flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
