#!/usr/bin/python3
"""robohop's ROS 1 tests (CTest ros_*): each starts its own roscore on a free
loopback port (rosharness.RosWorld) and stops everything it started.

  test_ros.py closed_loop|merged_map|safety|bag_import|launch_files|messages --build BUILD --robohop BIN
"""
import argparse
import json
import os
import random
import signal
import sqlite3
import struct
import subprocess
import sys
import time
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rosharness import ClosedLoop, RosWorld, eval_episodes, map_seed_from_bag, wait_for  # noqa: E402


def check(ok, message):
    if not ok:
        raise AssertionError(message)


# --- closed loop: sim + navigator through roscore, goals set by service ---

def test_closed_loop(args):
    """Seed 1, easy split, the first 2 episodes of `eval navigation`: the map
    is made from the teach run recorded as a bag; every episode the eval
    succeeds in must succeed through ROS (lockstep: the same loop)."""
    with RosWorld(args.build) as world:
        ev = eval_episodes(args.robohop, "1", 2, env=world.env)
        db, mapped = map_seed_from_bag(world, args.robohop, 1, world.dir)
        check(mapped["frames"] > 50, "the teach bag mapped to %d frames" % mapped["frames"])
        loop = ClosedLoop(world, 1, db)
        results = []
        for ep in ev["episodes"]:
            check(max(ep["goal_node_ids"]) < mapped["nodes"], "goal nodes beyond the bag's map")
            r = loop.run_episode(ep)
            results.append(r)
            print("episode %d: eval %s in %d steps, ROS %s in %d steps (closest %.2f m)" %
                  (ep["episode"], "success" if ep["success"] else "failure", ep["steps"], r["outcome"], r["steps"],
                   r["min_distance"]))
        check(any(ep["success"] for ep in ev["episodes"]), "eval navigation reached no goal on seed 1 (test premise)")
        for ep, r in zip(ev["episodes"], results):
            if ep["success"]:
                check(r["success"], "episode %d: eval navigation reaches the goal, ROS did not (%s)" %
                      (ep["episode"], r["outcome"]))


# --- a merged map (issue 26): load it, plan and localize across its sessions ---

def test_merged_map(args):
    """Seed 1's teach bag mapped twice -- every 3rd frame, and every frame
    (the map test_closed_loop drives on) -- and merged with the sparse map
    first, so the full map is session 1 and its node ids shift by session
    0's nodes (its node keys do not). load_map says the two sessions; in
    the closed loop of seed 1's first 2 easy episodes, goals given as
    session 1's nodes, every episode eval navigation succeeds in succeeds;
    every status names the session of the frame it localized in."""
    import rospy
    with RosWorld(args.build) as world:
        from robohop_ros.srv import LoadMap
        ev = eval_episodes(args.robohop, "1", 2, env=world.env)
        full, mapped = map_seed_from_bag(world, args.robohop, 1, world.dir)
        sparse = os.path.join(world.dir, "sparse.db")
        world.run([args.robohop, "map", "--bag", os.path.join(world.dir, "teach1.bag"), "--topic", "/camera/image",
                   "--every", "3", "-o", sparse])
        merged = os.path.join(world.dir, "merged.db")
        m = json.loads(world.run([args.robohop, "merge", sparse, full, "-o", merged, "--json"]).stdout)
        info = json.loads(world.run([args.robohop, "info", merged, "--json"]).stdout)
        sessions = info["sessions"]
        check(m["connected"] and len(sessions) == 2 and info["cross_session_edges"] > 0,
              "the merged map: %d sessions, %d cross-session edges, connected %s" %
              (len(sessions), info["cross_session_edges"], m["connected"]))
        check(sessions[1]["nodes"] == mapped["nodes"], "session 1 is the full map")
        offset = sessions[1]["first_node"]

        def session_of(frame):
            return [i for i, x in enumerate(sessions) if x["first_frame"] <= frame < x["first_frame"] + x["frames"]][0]

        loop = ClosedLoop(world, 1, merged)
        load_map = rospy.ServiceProxy("/robohop_navigator/load_map", LoadMap)
        r = load_map(path=merged)
        check(r.success and ("2 sessions (") in r.message and
              ("%d cross-session edges" % info["cross_session_edges"]) in r.message, "load_map: " + r.message)
        print("load_map: " + r.message)
        for ep in ev["episodes"]:
            goal = [g + offset for g in ep["goal_node_ids"]]
            # The goal's key is the full map's: its index in session 1 is the eval's node id.
            plan = json.loads(world.run([args.robohop, "plan", merged, "--from", str(goal[0]), "--to", str(goal[0]),
                                         "--json"], check=False).stdout)
            check(plan["nodes"][0]["key"] == {"session": sessions[1]["id"], "index": ep["goal_node_ids"][0]},
                  "goal node %d's key: %s" % (goal[0], plan["nodes"][0]["key"]))
            r = loop.run_episode(dict(ep, goal_node_ids=goal))
            localized = [st for st in loop.statuses if st.localized_frame >= 0]
            wrong = [(st.localized_frame, st.localized_session, st.localized_session_name) for st in localized
                     if st.localized_session != session_of(st.localized_frame) or
                     st.localized_session_id != sessions[st.localized_session]["id"] or
                     st.localized_session_name != sessions[st.localized_session]["name"]]
            check(localized and not wrong, "episode %d: statuses naming another session than their frame's: %s" %
                  (ep["episode"], wrong[:5]))
            seen = sorted(set(st.localized_session for st in localized))
            print("episode %d: eval %s in %d steps, ROS on the merged map %s in %d steps (closest %.2f m), "
                  "localized in sessions %s" % (ep["episode"], "success" if ep["success"] else "failure", ep["steps"],
                                               r["outcome"], r["steps"], r["min_distance"], seen))
            if ep["success"]:
                check(r["success"], "episode %d: eval navigation reaches the goal, ROS on the merged map did not (%s)" %
                      (ep["episode"], r["outcome"]))
        check(any(ep["success"] for ep in ev["episodes"]), "eval navigation reached no goal on seed 1 (test premise)")
        loop.close()


# --- safety: image timeout, unknown goals, a corrupt map ---

def teach_images(world, args, every=6):
    """A small map and a few teach images of seed 1 (read back from its bag)."""
    import rosbag
    bag = os.path.join(world.dir, "teach1.bag")
    world.run([os.path.join(world.pkg_bin, "robohop_teach_bag"), "--seed", "1", "-o", bag])
    db = os.path.join(world.dir, "small.db")
    world.run([args.robohop, "map", "--bag", bag, "--topic", "/camera/image", "--every", str(every), "-o", db])
    with rosbag.Bag(bag) as b:
        images = [m for _, m, _ in b.read_messages(topics=["/camera/image"])][:40]
    return db, images


def map_nodes(db):
    """(node, frame, segment, area fraction, width fraction) of every node of a map file."""
    with sqlite3.connect(db) as con:
        rows = con.execute("SELECT s.node_id, s.frame_id, s.segment_index, s.area, s.bbox_w, f.width, f.height "
                           "FROM segments s JOIN frames f ON s.frame_id = f.frame_id ORDER BY s.node_id").fetchall()
    return [(n, fr, seg, area / float(w * h), bw / float(w)) for n, fr, seg, area, bw, w, h in rows]


def test_safety(args):
    import rospy
    from geometry_msgs.msg import Twist
    from sensor_msgs.msg import Image
    from std_srvs.srv import Trigger
    with RosWorld(args.build) as world:
        db, images = teach_images(world, args)
        from robohop_ros.msg import NavigatorStatus
        from robohop_ros.srv import LoadMap, SetGoal
        timeout = 0.5
        world.node("robohop_navigator", "robohop_navigator", {"map": db, "image_timeout": timeout},
                   {"image": "/camera/image"})
        twists, statuses = [], []
        rospy.Subscriber("/cmd_vel", Twist, lambda m: twists.append((time.time(), m)), queue_size=1000)
        rospy.Subscriber("/robohop_navigator/status", NavigatorStatus, lambda m: statuses.append((time.time(), m)),
                         queue_size=1000)
        annotated = []
        rospy.Subscriber("/robohop_navigator/annotated", Image, lambda m: annotated.append(m), queue_size=10)
        pub = rospy.Publisher("/camera/image", Image, queue_size=10)
        for s in ("set_goal", "load_map", "stop"):
            rospy.wait_for_service("/robohop_navigator/" + s, timeout=60)
        set_goal = rospy.ServiceProxy("/robohop_navigator/set_goal", SetGoal)
        load_map = rospy.ServiceProxy("/robohop_navigator/load_map", LoadMap)
        wait_for(lambda: pub.get_num_connections() > 0, 30, "the navigator to subscribe the images")

        # 1. A goal that does not exist: refused, naming it.
        r = set_goal(nodes=[987654])
        check(not r.success and "987654" in r.message, "unknown node goal: %s / %s" % (r.success, r.message))
        r = set_goal(use_frame_segment=True, frame=4242, segment=0)
        check(not r.success and "4242" in r.message, "unknown frame goal: %s / %s" % (r.success, r.message))
        r = set_goal(nodes=[1], text="sofa")
        check(not r.success, "two goal kinds at once were accepted")
        r = set_goal(text="sofa")  # the map has no CLIP vectors (or robohop no libtorch)
        check(not r.success and "CLIP" in r.message, "text goal on a map without CLIP: %s / %s" % (r.success, r.message))
        # A goal so large it is stuff (> ~stuff_area_fraction 0.1), cut out of the planning graph:
        # refused at once, naming the node, its area, the rule and the parameter.
        nodes = map_nodes(db)
        stuff = [n for n in nodes if n[3] > 0.1]
        check(stuff, "the small map has no node covering more than 10% of its frame (test premise)")
        n, fr, seg, area, _ = stuff[0]
        r = set_goal(use_frame_segment=True, frame=fr, segment=seg)
        want = ["goal node %d (frame %d, segment %d)" % (n, fr, seg), "covers %.1f%% of its frame" % (100 * area),
                "stuff_area_fraction 0.1", "~stuff_area_fraction"]
        check(not r.success and all(w in r.message for w in want),
              "stuff goal: %s / %s (want %s)" % (r.success, r.message, want))
        print("stuff goal refused: " + r.message)
        # Objects (not stuff) for the goals below.
        objects = [n for n in nodes if n[3] <= 0.1 and n[4] <= 0.6]
        goal = [n for n in objects if n[1] == 5][0]

        # 2. Images stop: a zero Twist within the timeout.
        r = set_goal(use_frame_segment=True, frame=5, segment=goal[2])
        check(r.success, "set_goal frame 5 segment %d: %s" % (goal[2], r.message))
        for img in images[:15]:
            img.header.stamp = rospy.Time.now()
            pub.publish(img)
            last_image = time.time()
            time.sleep(0.1)
        wait_for(lambda: sum(1 for _, m in statuses if m.state not in ("stopped", "idle")) >= 10, 30,
                 "status answers to the images")
        check(annotated and annotated[-1].encoding == "bgr8" and (annotated[-1].width, annotated[-1].height) == (320, 240),
              "no 320x240 annotated image while subscribed")
        moving = [m for _, m in twists if m.linear.x != 0 or m.angular.z != 0]
        check(moving, "the navigator never drove while it had images")
        n_before = len(twists)
        # The mechanism, not its latency (timings live in ros/scripts/ros_closed_loop.py): a timeout
        # status whose reason is the node's own measure of the gap since the last image, at least the
        # timeout, with a zero command; and every command from then on zero.
        wait_for(lambda: any(m.state == "timeout" for t, m in statuses if t > last_image), 60,
                 "a timeout status after the images stopped")
        t_timeout, first = min(((t, m) for t, m in statuses if t > last_image and m.state == "timeout"),
                               key=lambda x: x[0])
        gap = first.reason.startswith("no image for ") and float(first.reason.split()[3])
        check(gap and gap >= timeout and first.v == 0 and first.omega == 0,
              "the timeout status: %s (want 'no image for X s', X >= %.2f, a zero command)" % (first.reason, timeout))
        wait_for(lambda: any(t > t_timeout for t, _ in twists), 10, "a command after the timeout")
        after = [m for t, m in twists[n_before:] if t >= t_timeout]
        check(after and all(m.linear.x == 0 and m.angular.z == 0 for m in after),
              "the commands after the timeout are not all zero")
        print("image timeout: %s (timeout %.1f s), zero Twist after it" % (first.reason, timeout))

        # 3. A corrupt map in load_map: refused with the map's error, the old map kept.
        bad = os.path.join(world.dir, "corrupt.db")
        with open(bad, "wb") as f:
            f.write(b"SQLite format 3\0" + os.urandom(3000))
        r = load_map(path=bad)
        check(not r.success and "corrupt.db" in r.message, "corrupt map: %s / %s" % (r.success, r.message))
        missing = os.path.join(world.dir, "missing.db")
        r = load_map(path=missing)
        check(not r.success and "missing.db" in r.message, "missing map: %s / %s" % (r.success, r.message))
        r = set_goal(nodes=[objects[0][0]])
        check(r.success, "the node lost its map after a refused load: " + r.message)
        statuses.clear()
        images[0].header.stamp = rospy.Time.now()
        pub.publish(images[0])
        wait_for(lambda: any(m.map == db for _, m in statuses), 10, "a status naming the previous map")
        r = load_map(path=db)
        check(r.success, "reloading the good map: " + r.message)
        print("corrupt map refused, previous map kept")

        # 4. Shutdown: the last command is a zero Twist.
        set_goal(nodes=[objects[0][0]])
        n_before = len(twists)
        world.stop("robohop_navigator", signal.SIGINT)
        wait_for(lambda: len(twists) > n_before, 5, "a command on shutdown")
        last = twists[-1][1]
        check(last.linear.x == 0 and last.angular.z == 0, "the command on shutdown is not zero")


# --- the bag importer: count, order, timestamps, --every ---

def png_bytes(w, h, rgb):
    raw = b"".join(b"\0" + bytes(rgb) * w for _ in range(h))
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def test_bag_import(args):
    import rosbag
    import rospy
    from sensor_msgs.msg import CompressedImage, Image
    from std_msgs.msg import String
    with RosWorld(args.build) as world:
        bag_path = os.path.join(world.dir, "drive.bag")
        n, w, h = 9, 64, 48
        stamps = [100.0 + 0.5 * i for i in range(n)]
        order = list(range(n))
        random.Random(3).shuffle(order)  # recorded out of order: the importer must sort by time
        with rosbag.Bag(bag_path, "w") as bag:
            for i in order:
                img = Image()
                img.header.stamp = rospy.Time.from_sec(stamps[i])
                img.encoding = "rgb8"
                img.width, img.height, img.step = w, h, 3 * w
                # Left half a colour that tells the image apart, right half grey.
                row = bytes([20 * i + 10, 200 - 15 * i, 90]) * (w // 2) + bytes([128, 128, 128]) * (w // 2)
                img.data = row * h
                bag.write("/camera/image", img, rospy.Time.from_sec(stamps[i]))
                bag.write("/chatter", String(data="x"), rospy.Time.from_sec(stamps[i]))
            for i in range(3):
                c = CompressedImage()
                c.header.stamp = rospy.Time.from_sec(200.0 + i)
                c.format = "png"
                c.data = png_bytes(w, h, (30 * i, 60, 90))
                bag.write("/camera/image/compressed", c, rospy.Time.from_sec(200.0 + i))

        def import_bag(topic, every, name):
            db = os.path.join(world.dir, name)
            r = world.run([args.robohop, "map", "--bag", bag_path, "--topic", topic, "--every", str(every),
                           "-o", db, "--json"])
            out = json.loads(r.stdout)
            with sqlite3.connect(db) as con:
                rows = con.execute("SELECT frame_id, source_path, width, height FROM frames ORDER BY frame_id").fetchall()
            return out, rows

        for every in (1, 3, 4):
            out, rows = import_bag("/camera/image", every, "every%d.db" % every)
            want = list(range(0, n, every))
            got_index = [f["index"] for f in out["bag_frames"]]
            got_stamps = [f["stamp"] for f in out["bag_frames"]]
            check(out["frames"] == len(want) and len(rows) == len(want),
                  "--every %d: %d frames, want %d" % (every, out["frames"], len(want)))
            check(got_index == want, "--every %d: message indices %s, want %s" % (every, got_index, want))
            check(all(abs(a - stamps[i]) < 1e-6 for a, i in zip(got_stamps, want)),
                  "--every %d: stamps %s" % (every, got_stamps))
            for (frame, source, fw, fh), i in zip(rows, want):
                check(source.endswith("/camera/image#%d@%.6f" % (i, stamps[i])), "frame %d source %s" % (frame, source))
                check(fw == 320 and fh == 240, "frame %d is %dx%d, want the processing size 320x240" % (frame, fw, fh))
            print("--every %d: %d frames, stamps %s" % (every, len(rows), got_stamps))

        # Issue 26: the session is named by the bag's file stem (the legends
        # and the ROS status showed its id), unless --session-name says.
        info = json.loads(world.run([args.robohop, "info", os.path.join(world.dir, "every1.db"), "--json"]).stdout)
        check([s["name"] for s in info["sessions"]] == ["drive"], "bag map sessions: %s" % info["sessions"])
        named = os.path.join(world.dir, "named.db")
        world.run([args.robohop, "map", "--bag", bag_path, "--topic", "/camera/image", "--every", "4",
                   "--session-name", "night", "-o", named])
        info = json.loads(world.run([args.robohop, "info", named, "--json"]).stdout)
        check([s["name"] for s in info["sessions"]] == ["night"], "--session-name: %s" % info["sessions"])

        out, rows = import_bag("/camera/image/compressed", 1, "compressed.db")
        check(out["frames"] == 3 and [f["stamp"] for f in out["bag_frames"]] == [200.0, 201.0, 202.0],
              "compressed topic: %s" % out["bag_frames"])

        # Issue 24 item 5: a bag-built map's frame images are read back from
        # the bag (they were gray with no word); a moved bag is named.
        figure = os.path.join(world.dir, "frame2.png")
        r = world.run([args.robohop, "draw", "frame", os.path.join(world.dir, "every1.db"), "2", "-o", figure])
        check("drawn on gray" not in r.stderr and os.path.exists(figure), "draw frame of a bag map: %s" % r.stderr)
        moved = bag_path + ".moved"
        os.rename(bag_path, moved)
        gray_figure = os.path.join(world.dir, "frame2_gray.png")
        r = world.run([args.robohop, "draw", "frame", os.path.join(world.dir, "every1.db"), "2", "-o", gray_figure])
        check("drawn on gray" in r.stderr and bag_path + ": no such file" in r.stderr,
              "draw frame with the bag moved away: %s" % r.stderr)
        os.rename(moved, bag_path)
        with open(figure, "rb") as a, open(gray_figure, "rb") as b:
            check(a.read() != b.read(), "the frame drawn from the bag is the gray stand-in")

        # Issue 24 item 15: frames of another size are refused as for folders
        # (naming the message and both sizes), or resized with --resize; a
        # directory given as --bag is called one.
        sizes_bag = os.path.join(world.dir, "sizes.bag")
        with rosbag.Bag(sizes_bag, "w") as bag:
            for i, (sw, sh) in enumerate([(64, 48), (128, 96), (96, 48)]):
                img = Image()
                img.header.stamp = rospy.Time.from_sec(10.0 + i)
                img.encoding = "rgb8"
                img.width, img.height, img.step = sw, sh, 3 * sw
                img.data = bytes([40 * i, 90, 200 - 40 * i]) * (sw * sh)
                bag.write("/camera/image", img, rospy.Time.from_sec(10.0 + i))
        db = os.path.join(world.dir, "sizes.db")
        r = world.run([args.robohop, "map", "--bag", sizes_bag, "--topic", "/camera/image", "-o", db], check=False)
        check(r.returncode == 1 and "message 2 (stamp 12.000000) is 96x48" in r.stderr and "64x48" in r.stderr
              and "--resize" in r.stderr and not os.path.exists(db), "frames of another size: %s" % r.stderr)
        r = world.run([args.robohop, "map", "--bag", sizes_bag, "--topic", "/camera/image", "-o", db, "--resize",
                       "--json"])
        check(json.loads(r.stdout)["frames"] == 3, "--resize: %s" % r.stdout)
        r = world.run([args.robohop, "map", "--bag", world.dir, "--topic", "/camera/image", "-o",
                       os.path.join(world.dir, "dir.db")], check=False)
        check(r.returncode == 1 and "is a directory" in r.stderr, "--bag DIR: %s" % r.stderr)
        print("bag frames read back for draw; other sizes refused; a directory named")

        # Errors name the bag and the topic; nothing is written.
        db = os.path.join(world.dir, "none.db")
        r = world.run([args.robohop, "map", "--bag", bag_path, "--topic", "/nope", "-o", db], check=False)
        check(r.returncode == 1 and "/nope" in r.stderr and "/camera/image" in r.stderr and not os.path.exists(db),
              "absent topic: exit %d, %s" % (r.returncode, r.stderr))
        r = world.run([args.robohop, "map", "--bag", bag_path, "--topic", "/chatter", "-o", db], check=False)
        check(r.returncode == 1 and "std_msgs/String" in r.stderr, "non-image topic: %s" % r.stderr)
        junk = os.path.join(world.dir, "junk.bag")
        with open(junk, "wb") as f:
            f.write(b"#ROSBAG V2.0\n" + os.urandom(500))
        r = world.run([args.robohop, "map", "--bag", junk, "--topic", "/camera/image", "-o", db], check=False)
        check(r.returncode == 1 and "junk.bag" in r.stderr and not os.path.exists(db), "corrupt bag: %s" % r.stderr)
        r = world.run([args.robohop, "map", "--bag", bag_path, "-o", db], check=False)
        check(r.returncode == 2 and "--topic" in r.stderr, "missing --topic: %s" % r.stderr)
        r = world.run([args.robohop, "map", "--bag", bag_path, "--topic", "/camera/image", "-o", db], check=False,
                      env={"ROBOHOP_ROSBAG_PLUGIN": os.path.join(world.dir, "nowhere.so")})
        check(r.returncode == 1 and "ROS bag plugin" in r.stderr and "install_deps" in r.stderr,
              "no plugin: %s" % r.stderr)


# --- the launch files resolve the package and its nodes ---

def test_launch_files(args):
    world = RosWorld(args.build)
    pkg = os.path.join(os.path.abspath(args.build), "ros", "robohop_ros")
    for launch, extra in (("sim_navigator.launch", ["map:=/tmp/x.db"]), ("robot.launch", ["map:=/tmp/x.db"])):
        r = world.run(["roslaunch", "--nodes", "robohop_ros", launch] + extra)
        nodes = r.stdout.split()
        check("/robohop_navigator" in nodes, "%s: nodes %s" % (launch, nodes))
        r = world.run(["roslaunch", "--args", "/robohop_navigator", "robohop_ros", launch] + extra)
        check(os.path.join(pkg, "bin", "robohop_navigator") in r.stdout, "%s: command %s" % (launch, r.stdout))
        if launch == "robot.launch":
            r = world.run(["roslaunch", "--args", "/robohop_navigator", "robohop_ros", launch, "map:=/tmp/x.db",
                           "image:=/cam/rgb", "cmd_vel:=/base/cmd_vel"])
            check("image:=/cam/rgb" in r.stdout and "cmd_vel:=/base/cmd_vel" in r.stdout,
                  "robot.launch remaps: " + r.stdout)
    print("launch files resolve robohop_ros and its nodes")


# --- the package's messages and services, from the build tree ---

def test_messages(args):
    """rosmsg / rossrv find robohop_ros's types through ROS_PACKAGE_PATH (RosWorld: build/ros)."""
    world = RosWorld(args.build)
    r = world.run(["rosmsg", "show", "robohop_ros/NavigatorStatus"])
    for field in ("std_msgs/Header header", "string state", "string reason", "uint32[] goals",
                  "int32 localized_session", "string localized_session_id", "string localized_session_name"):
        check(field in r.stdout, "rosmsg show robohop_ros/NavigatorStatus lacks %r:\n%s" % (field, r.stdout))
    r = world.run(["rossrv", "show", "robohop_ros/SetGoal"])
    check("uint32[] nodes" in r.stdout and "---" in r.stdout and "bool success" in r.stdout,
          "rossrv show robohop_ros/SetGoal:\n" + r.stdout)
    for srv in ("LoadMap", "ResetPose"):
        world.run(["rossrv", "show", "robohop_ros/" + srv])
    print("rosmsg/rossrv show robohop_ros types from the build tree")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("test", choices=["closed_loop", "merged_map", "safety", "bag_import", "launch_files", "messages"])
    ap.add_argument("--build", required=True)
    ap.add_argument("--robohop", required=True)
    args = ap.parse_args()
    for tool in ("roscore", "roslaunch") + (("rosmsg", "rossrv") if args.test == "messages" else ()):
        if subprocess.run(["which", tool], capture_output=True).returncode != 0:
            print("SKIPPED: %s not found (scripts/install_deps.sh installs Debian's ROS 1)" % tool)
            return 0
    globals()["test_" + args.test](args)
    print("PASSED ros_" + args.test)
    return 0


if __name__ == "__main__":
    sys.exit(main())
