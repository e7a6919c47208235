"""The same map gives the same plan, distances and localization from Python
as from the CLI's --json, keypoint verification included: on `robohop demo`'s
sequence and on Gardens Point (skipped with a message when ../shared is not
beside the checkout)."""
import numpy as np
import pytest

import robohop
from test_map import assert_maps_equal


def cli_plan(cli, path, mode, **ends):
    args = ["plan", path, "--mode", mode]
    for key, value in ends.items():
        args += ["--" + key.replace("_", "-"), value]
    out = cli(*args)
    out.pop("map")
    return out


def check_plans(cli, path, m, frame_pairs, node_pairs):
    for mode in ("intra-dt", "intra-all", "da-all"):
        planner = robohop.Planner(m, mode)
        for a, b in frame_pairs:
            ours = planner.plan(planner.nodes_of_frame(a), planner.nodes_of_frame(b))
            assert ours.to_dict() == cli_plan(cli, path, mode, from_frame=a, to_frame=b), (mode, a, b)
        for a, b in node_pairs:
            assert planner.plan(a, b).to_dict() == cli_plan(cli, path, mode, **{"from": a, "to": b}), (mode, a, b)


def check_distances(cli, path, m, goal_frame):
    """distances_to(goals)[s] is the cost of the CLI's plan from s to the goals."""
    planner = robohop.Planner(m)
    goals = planner.nodes_of_frame(goal_frame)
    dist = planner.distances_to(goals)
    assert dist.shape == (m.num_nodes,) and dist.dtype == np.int32
    assert np.all(dist[goals] == 0)
    for s in np.linspace(0, m.num_nodes - 1, 40).astype(int):
        r = planner.plan(int(s), goals)
        assert dist[s] == (r.cost if r.found else -1)
    for s in np.linspace(0, m.num_nodes - 1, 3).astype(int):
        out = cli_plan(cli, path, "intra-dt", **{"from": int(s), "to_frame": goal_frame})
        assert dist[s] == (out["cost"] if out["status"] == "found" else -1)


def check_localization(cli, path, m, queries):
    expected = cli("localize", path, *queries)
    localizer = robohop.Localizer(m)
    assert localizer.threshold == pytest.approx(expected["match_threshold"])
    assert localizer.localize_files(queries) == expected["images"]
    # The same from decoded arrays (no path).
    first = localizer.localize(robohop.read_image(queries[0]))
    assert {k: v for k, v in first.items() if k != "path"} == {
        k: v for k, v in expected["images"][0].items() if k != "path"}


def check_keypoint_localization(cli, path, queries):
    """On a map built with --keypoints, Localizer verifies frames
    (verify_frames) and links a query sequence's segments by keypoints as
    `robohop localize` does: both take LocalizerOptionsForMap."""
    m = robohop.Map.load(path)
    verified = None
    for flags, kwargs in (((), {}), (("--sequence",), {"sequence": True}),
                          (("--verify-frames", 3), {"verify_frames": 3})):
        expected = cli("localize", path, *queries, *flags)
        localizer = robohop.Localizer(m, **kwargs)
        assert localizer.threshold == pytest.approx(expected["match_threshold"])
        assert localizer.localize_files(queries) == expected["images"], flags
        if not kwargs.get("sequence"):
            one = localizer.localize(robohop.read_image(queries[0]))
            assert {k: v for k, v in one.items() if k != "path"} == {
                k: v for k, v in expected["images"][0].items() if k != "path"}, flags
        if kwargs.get("verify_frames"):
            verified = expected
    # Verification ran (keypoint matches found), so the comparison covers it.
    assert any(im["verified_matches"] > 0 for im in verified["images"])


def keypoint_map(cli, folder, images):
    path = folder / "keypoints.db"
    cli("map", *images, "-o", path, "--keypoints", "sift", "--association", "either")
    return path


def test_demo_plans_distances_and_localization(cli, demo):
    folder, path, images = demo
    m = robohop.Map.load(path)
    last = m.num_frames - 1
    check_plans(cli, path, m, [(0, last), (2, 7)], [(0, m.num_nodes - 1), (5, m.num_nodes // 2)])
    check_distances(cli, path, m, last)
    check_localization(cli, path, m, images[1:4])


def test_demo_keypoint_map_localization(cli, demo, tmp_path):
    folder, path, images = demo
    check_keypoint_localization(cli, keypoint_map(cli, tmp_path, images[::2]), images[1:8:3])
    # As `localize --verify-frames` on a map without keypoints: refused.
    with pytest.raises(ValueError, match="verify_frames needs keypoints"):
        robohop.Localizer(robohop.Map.load(path), verify_frames=3)


def test_demo_map_from_python_equals_the_cli_map(demo):
    folder, path, images = demo
    assert_maps_equal(robohop.build_map(folder / "images"), robohop.Map.load(path))


def test_gardens_point(cli, gardens_point):
    path, images, queries = gardens_point
    m = robohop.Map.load(path)
    assert_maps_equal(robohop.build_map(images), m)
    check_plans(cli, path, m, [(0, m.num_frames - 1)], [(12, m.num_nodes - 1)])
    check_distances(cli, path, m, m.num_frames - 1)
    check_localization(cli, path, m, queries)


def test_gardens_point_keypoint_map_localization(cli, gardens_point, tmp_path):
    path, images, queries = gardens_point
    check_keypoint_localization(cli, keypoint_map(cli, tmp_path, images), queries)
