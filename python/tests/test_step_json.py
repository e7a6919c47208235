"""A Navigator step's to_dict() is the line `robohop navigate --json` prints
for the same step of the same episode (the line's "frame" aside), keys and
values, in both modes: in discrete mode too, where the frame a step
localizes in is the tracked plan node's (report::ReportNavigationStep, which
the ROS status uses as well)."""
import json
import subprocess

import pytest

import robohop


def goal_node(m):
    """A node of the last frame that is no stuff (SetGoal refuses stuff)."""
    stuff = robohop.NavigationMap(m).stuff
    for n in m.nodes_of_frame(m.num_frames - 1):
        if not stuff[int(n)]:
            return int(n)
    raise AssertionError("the demo's last frame has only stuff")


@pytest.mark.parametrize("mode", ["discrete", "continuous"])
def test_step_dict_is_the_cli_navigate_json_line(demo, cli_bin, mode):
    folder, map_path, images = demo
    m = robohop.Map.load(map_path)
    goal = goal_node(m)
    out = subprocess.run([cli_bin, "navigate", str(map_path), "--images", str(folder / "images"),
                          "--goal-node", str(goal), "--mode", mode, "--json"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    lines = [json.loads(line) for line in out.stdout.splitlines()]
    cli_steps = [line for line in lines if "frame" in line and "step" in line]
    assert cli_steps and lines[-1]["mode"] == mode

    navigator = robohop.Navigator(m, mode=mode)
    navigator.set_goal([goal])
    ours = []
    for path in images:
        s = navigator.step(robohop.read_image(path))
        ours.append(s)
        if s.final:
            break
    assert len(ours) == len(cli_steps)
    for s, line in zip(ours, cli_steps):
        expected = {k: v for k, v in line.items() if k != "frame"}
        assert s.to_dict() == expected, line["frame"]
        assert json.loads(s.to_json()) == expected
        assert s.localized_frame == expected.get("localized_frame")
    if mode == "discrete":
        # The episode tracks plan nodes, and each such step localizes in its
        # node's frame (the key the dict lacked before).
        tracked = [s.to_dict() for s in ours if s.target_node is not None]
        assert tracked
        for d in tracked:
            assert d["localized_frame"] == int(m.node_frame[d["target_node"]])
