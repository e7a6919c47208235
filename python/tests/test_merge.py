"""robohop.merge (issue 26): `robohop merge` in-process, its keywords from
the C++ declaration (sessions::MergeOptions), its errors and warnings."""
import warnings

import numpy as np
import pytest

import robohop


@pytest.fixture(scope="module")
def two_maps(demo):
    """Two overlapping stretches of the demo sequence, mapped."""
    _, _, images = demo
    return robohop.build_map(images[:7]), robohop.build_map(images[5:])


def test_merge_appends_the_sessions_and_links_them(two_maps):
    a, b = two_maps
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # linked: no warning
        m = robohop.merge([a, b])
    assert m.num_frames == a.num_frames + b.num_frames
    assert m.num_nodes == a.num_nodes + b.num_nodes
    # The first map's ids and edges come first, unchanged; the links join the two.
    assert np.array_equal(m.edges[: a.num_edges], a.edges)
    assert np.array_equal(m.node_frame[: a.num_nodes], a.node_frame)
    assert np.array_equal(m.node_frame[a.num_nodes:], b.node_frame + a.num_frames)
    assert m.num_edges > a.num_edges + b.num_edges
    plan = robohop.Planner(m).plan(0, m.num_nodes - 1)
    assert plan
    # Its step between the sessions is typed cross-session, as plan --json types it.
    types = [e[2] for e in plan.edges]
    assert "cross-session" in types
    assert types == [e["type"] for e in plan.to_dict()["edges"]]


def test_merge_of_paths_equals_the_cli(two_maps, tmp_path, cli):
    a, b = two_maps
    a.save(tmp_path / "a.db")
    b.save(tmp_path / "b.db")
    cli("merge", tmp_path / "a.db", tmp_path / "b.db", "-o", tmp_path / "ab.db")
    from_cli = robohop.Map.load(tmp_path / "ab.db")
    m = robohop.merge([tmp_path / "a.db", str(tmp_path / "b.db")])
    assert m.num_nodes == from_cli.num_nodes
    assert np.array_equal(m.edges, from_cli.edges)
    assert np.array_equal(m.edge_types, from_cli.edge_types)


def test_merge_takes_every_declared_option_by_keyword(two_maps):
    a, b = two_maps
    options = robohop.merge_options()
    names = {o["name"] for o in options}
    assert {"require_connected", "link_candidate_frames", "link_min_matches", "link_verification"} <= names
    m = robohop.merge([a, b], link_candidate_frames=3, link_min_matches=5, link_verification="shift",
                      require_connected=True)
    assert m.num_nodes == a.num_nodes + b.num_nodes
    with pytest.raises(ValueError, match="link_candidate_frames"):
        robohop.merge([a, b], link_candidate_frames=0)
    with pytest.raises(TypeError, match="unknown option 'bogus'"):
        robohop.merge([a, b], bogus=1)
    assert "link_candidate_frames" in robohop.merge.__doc__


def test_merge_refuses_mismatched_maps_and_a_session_merged_twice(two_maps, demo):
    a, b = two_maps
    _, _, images = demo
    wide = robohop.build_map(images[:3], processing_width=160)
    with pytest.raises(robohop.Error, match=r"maps\[1\].*processing size 160x.*maps\[0\]"):
        robohop.merge([a, wide])
    with pytest.raises(robohop.Error, match="already in the output"):
        robohop.merge([a, a])
    with pytest.raises(TypeError, match="maps"):
        robohop.merge(a)
    with pytest.raises(TypeError, match=r"maps\[1\]"):
        robohop.merge([a, 3])
    with pytest.raises(ValueError, match="at least two"):
        robohop.merge([a])


def test_disconnected_sessions_warn_and_require_connected_raises(two_maps):
    a, _ = two_maps
    builder = robohop.MapBuilder()
    for i in range(4):  # three flat stripes: too few segments for a verified link
        image = np.zeros((240, 320, 3), np.uint8)
        image[:80] = (40, 80 + 10 * i, 200)
        image[80:160] = (200, 60, 30 + 10 * i)
        image[160:] = (90, 200, 120)
        builder.add_frame(image)
    far = builder.build()
    with pytest.warns(UserWarning, match="no cross-session edge joins"):
        robohop.merge([a, far])
    with pytest.raises(robohop.Error, match="every session connected"):
        robohop.merge([a, far], require_connected=True)
