"""A private ROS 1 world for one test or benchmark run.

RosWorld starts its own roscore on a free loopback port, points this process
(rospy) and every process it starts at it (ROS_MASTER_URI, ROS_IP =
127.0.0.1, a private ROS_HOME), and stops everything it started when it
exits, also on failure, on SIGTERM, and (through PR_SET_PDEATHSIG) when this
process is killed outright. Run with /usr/bin/python3 (Debian's rospy).
"""
import ctypes
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time

_PR_SET_PDEATHSIG = 1


def _die_with_parent():
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class RosWorld:
    def __init__(self, build_dir, work_dir=None):
        self.build = os.path.abspath(build_dir)
        self.tmp = tempfile.TemporaryDirectory(prefix="robohop_ros_") if work_dir is None else None
        self.dir = work_dir or self.tmp.name
        self.port = free_port()
        self.pkg_bin = os.path.join(self.build, "ros", "robohop_ros", "bin")
        env = dict(os.environ)
        env.update({
            "ROS_MASTER_URI": "http://127.0.0.1:%d" % self.port,
            "ROS_IP": "127.0.0.1",
            "ROS_HOME": os.path.join(self.dir, "ros_home"),
            "ROS_LOG_DIR": os.path.join(self.dir, "ros_log"),
            "ROS_PACKAGE_PATH": os.path.join(self.build, "ros") + ":/usr/share",
            "PYTHONPATH": os.path.join(self.build, "ros", "python") + ":" + env.get("PYTHONPATH", ""),
        })
        env.pop("ROS_HOSTNAME", None)
        self.env = env
        self.procs = []  # (name, Popen, log path)

    # --- processes -------------------------------------------------------
    def start(self, name, args):
        log = os.path.join(self.dir, name + ".log")
        p = subprocess.Popen(args, env=self.env, stdout=open(log, "wb"), stderr=subprocess.STDOUT,
                             start_new_session=True, preexec_fn=_die_with_parent)
        self.procs.append((name, p, log))
        return p

    def run(self, args, check=True, timeout=600, env=None):
        r = subprocess.run(args, env=dict(self.env, **(env or {})), capture_output=True, text=True, timeout=timeout,
                           preexec_fn=_die_with_parent)
        if check and r.returncode != 0:
            raise RuntimeError("%s exited %d:\n%s%s" % (" ".join(args), r.returncode, r.stdout, r.stderr))
        return r

    def node(self, name, executable, params=None, remaps=None):
        """Starts a robohop_ros node with private parameters (~name:=value)."""
        args = [os.path.join(self.pkg_bin, executable), "__name:=" + name]
        for k, v in (params or {}).items():
            args.append("_%s:=%s" % (k, json.dumps(v) if isinstance(v, (list, bool)) else v))
        for k, v in (remaps or {}).items():
            args.append("%s:=%s" % (k, v))
        return self.start(name, args)

    def stop(self, name, sig=signal.SIGINT, timeout=10):
        for n, p, _ in self.procs:
            if n == name and p.poll() is None:
                os.killpg(p.pid, sig)
                try:
                    p.wait(timeout)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()

    def log(self, name):
        for n, _, path in self.procs:
            if n == name:
                with open(path, "rb") as f:
                    return f.read().decode("utf-8", "replace")
        return ""

    # --- context ---------------------------------------------------------
    def __enter__(self):
        signal.signal(signal.SIGTERM, lambda *_: sys.exit("robohop ROS test: terminated"))
        os.environ.update({k: self.env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME", "ROS_LOG_DIR",
                                                     "ROS_PACKAGE_PATH")})
        os.environ.pop("ROS_HOSTNAME", None)
        sys.path.insert(0, os.path.join(self.build, "ros", "python"))
        self.start("roscore", ["roscore", "-p", str(self.port)])
        import rosgraph
        deadline = time.time() + 60
        while not rosgraph.is_master_online():
            if time.time() > deadline:
                raise RuntimeError("roscore did not come up on port %d:\n%s" % (self.port, self.log("roscore")))
            time.sleep(0.2)
        import rospy
        rospy.init_node("robohop_test", anonymous=True, disable_signals=True)
        return self

    def __exit__(self, *exc):
        failed = exc[0] is not None
        for name, p, _ in reversed(self.procs):
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGINT)
                except ProcessLookupError:
                    pass
        for name, p, _ in reversed(self.procs):
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
        try:
            import rospy
            rospy.signal_shutdown("test done")
        except Exception:
            pass
        if failed:
            for name, _, _ in self.procs:
                sys.stderr.write("----- %s log (tail) -----\n%s\n" % (name, self.log(name)[-3000:]))
        if self.tmp:
            self.tmp.cleanup()
        return False


def wait_for(predicate, timeout, what):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if predicate():
            return
        time.sleep(0.01)
    raise AssertionError("timed out after %.1f s waiting for %s" % (timeout, what))


# --- the closed loop through ROS: shared by test_ros.py and ros_closed_loop.py ---

def eval_episodes(robohop, seeds, episodes, split="easy", mode="continuous", env=None):
    """`robohop eval navigation` on these episodes: its JSON (episodes with
    start poses, goal node ids, goal instances and success)."""
    r = subprocess.run([robohop, "eval", "navigation", "--seeds", seeds, "--episodes", str(episodes),
                        "--mode", mode, "--split", split, "--setting", "classical", "--threads", "2", "--json"],
                       capture_output=True, text=True, env=env, preexec_fn=_die_with_parent)
    if r.returncode != 0:
        raise RuntimeError("robohop eval navigation failed:\n" + r.stderr)
    return json.loads(r.stdout)


def map_seed_from_bag(world, robohop, seed, out_dir):
    """The teach run of `seed` recorded as a bag, then mapped from it:
    robohop_teach_bag + robohop map --bag (the eval's map, made the robot's way)."""
    bag = os.path.join(out_dir, "teach%d.bag" % seed)
    db = os.path.join(out_dir, "teach%d.db" % seed)
    world.run([os.path.join(world.pkg_bin, "robohop_teach_bag"), "--seed", str(seed), "-o", bag])
    r = world.run([robohop, "map", "--bag", bag, "--topic", "/camera/image", "-o", db, "--overwrite", "--json"])
    return db, json.loads(r.stdout)


class ClosedLoop:
    """robohop_sim (lockstep) + robohop_navigator, driven episode by episode
    through their services, success measured as `eval navigation` does
    (geodesic distance to the goal object <= success_distance)."""

    def __init__(self, world, seed, map_path, mode="continuous", rate=100.0):
        import rospy
        from nav_msgs.msg import Odometry
        from std_msgs.msg import Float64
        from robohop_ros.msg import NavigatorStatus
        self.rospy = rospy
        self.world = world
        world.node("robohop_sim", "robohop_sim", {"seed": seed, "sync": True, "rate": rate, "sync_timeout": 5.0},
                   {"image": "/camera/image"})
        world.node("robohop_navigator", "robohop_navigator", {"map": map_path, "mode": mode, "image_timeout": 5.0},
                   {"image": "/camera/image"})
        self.status = None
        self.distance = None
        self.statuses = []
        self.subs = [rospy.Subscriber("/robohop_navigator/status", NavigatorStatus, self._on_status, queue_size=100),
                     rospy.Subscriber("/robohop_sim/goal_distance", Float64, self._on_distance, queue_size=100)]
        from robohop_ros.srv import SetGoal, ResetPose
        from std_srvs.srv import Trigger
        for s in ("/robohop_sim/reset", "/robohop_navigator/set_goal", "/robohop_navigator/stop"):
            rospy.wait_for_service(s, timeout=120)
        self.reset = rospy.ServiceProxy("/robohop_sim/reset", ResetPose)
        self.set_goal = rospy.ServiceProxy("/robohop_navigator/set_goal", SetGoal)
        self.stop = rospy.ServiceProxy("/robohop_navigator/stop", Trigger)

    def close(self):
        for sub in self.subs:
            sub.unregister()
        self.world.stop("robohop_navigator")
        self.world.stop("robohop_sim")

    def _on_status(self, m):
        self.status = m
        # Only answers to images under this episode's goal (not the
        # stopped/idle answers that may still be on their way).
        if self.recording and m.state not in ("stopped", "idle") and list(m.goals) == self.goal_ids:
            self.statuses.append(m)

    def _on_distance(self, m):
        self.distance = m.data
        if self.recording and m.data >= 0:
            self.min_distance = min(self.min_distance, m.data)

    recording = False
    min_distance = float("inf")
    goal_ids = []

    def run_episode(self, episode, max_steps=500, success_distance=1.0, timeout_s=300):
        """One episode of eval navigation's JSON; returns a dict of what happened."""
        self.stop()
        s = episode["start"]
        r = self.reset(teach_index=-1, x=s["x"], y=s["y"], yaw=s["yaw"], goal_instance=episode["goal_instance"])
        if not r.success:
            raise RuntimeError("reset refused: " + r.message)
        # Wait until the navigator has answered an image of the new pose
        # (while stopped), so that no older image reaches the new goal.
        wait_for(lambda: self.status is not None and self.status.header.stamp > r.stamp, 60,
                 "a navigator status after the reset")
        self.recording = False
        self.min_distance = float("inf")
        self.statuses = []
        self.goal_ids = list(episode["goal_node_ids"])
        g = self.set_goal(nodes=episode["goal_node_ids"])
        if not g.success:
            raise RuntimeError("set_goal refused: " + g.message)
        self.recording = True
        t0 = time.time()
        outcome = "max steps"
        while True:
            st = self.statuses[-1] if self.statuses else None
            if self.min_distance <= success_distance:
                outcome = "success"
                break
            if st is not None and st.final:
                outcome = st.state + " (" + st.reason + ")"
                break
            if st is not None and st.step >= max_steps:
                break
            if time.time() - t0 > timeout_s:
                outcome = "wall timeout"
                break
            time.sleep(0.005)
        self.recording = False
        self.stop()
        steps = max([m.step for m in self.statuses] or [0])
        step_times = [m.step_time for m in self.statuses if m.step > 0]
        return {"seed": episode["seed"], "episode": episode["episode"], "success": outcome == "success",
                "outcome": outcome, "steps": steps, "min_distance": self.min_distance,
                "seconds": time.time() - t0, "step_times": step_times}
