"""Maps from Python: import cost, numpy views, round trips, map building from
numpy against the COCO-RLE / npy importers, and the error classes."""
import gc
import json

import numpy as np
import pytest

import robohop


def test_error_is_a_runtime_error_with_the_library_message(tmp_path):
    assert issubclass(robohop.Error, RuntimeError)
    missing = tmp_path / "missing.db"
    with pytest.raises(robohop.Error, match="missing.db"):
        robohop.Map.load(missing)


def test_map_arrays(small_map):
    m = small_map
    n = m.num_nodes
    assert m.num_frames == 6 and n > 0
    assert m.node_frame.shape == (n,) and m.node_frame.dtype == np.uint32
    assert np.all(np.diff(m.node_frame.astype(np.int64)) >= 0)  # grouped by frame
    assert m.centroid_x.dtype == np.float32 and m.centroid_y.shape == (n,)
    assert m.area.dtype == np.int64 and np.all(m.area > 0)
    assert m.edges.shape == (m.num_edges, 2) and np.all(m.edges[:, 0] < m.edges[:, 1])
    assert set(np.unique(m.edge_types)) <= {robohop.INTRA, robohop.INTER}
    assert np.array_equal(m.edge_weights, (m.edge_types == robohop.INTRA).astype(np.int32))
    mask = m.mask(0)
    assert mask.dtype == np.bool_ and mask.shape == (240, 320)
    assert mask.sum() == m.area[0]
    ys, xs = np.nonzero(mask)
    assert abs(xs.mean() - m.centroid_x[0]) < 1e-2 and abs(ys.mean() - m.centroid_y[0]) < 1e-2
    for f in range(m.num_frames):
        assert np.array_equal(m.nodes_of_frame(f), np.nonzero(m.node_frame == f)[0])
    assert m.build_options["processing_width"] == 320
    assert m.descriptor_name == "classical-v1"


def test_descriptors_are_a_read_only_view_without_copy(images):
    builder = robohop.MapBuilder()
    for image in images[:3]:
        builder.add_frame(image)
    m = builder.build()
    a, b = m.descriptors, m.descriptors
    assert a.dtype == np.float32 and a.shape[0] == m.num_nodes and a.flags.c_contiguous
    assert np.shares_memory(a, b)  # both views of the map's one matrix
    assert a.base is m  # the array keeps the map alive
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    np.testing.assert_allclose(np.linalg.norm(a, axis=1), 1.0, rtol=1e-5)
    expected = a.copy()
    del m, b
    gc.collect()
    assert np.array_equal(a, expected)  # still valid: the map lives on through a.base


def assert_maps_equal(a, b, descriptors=True):
    assert (a.num_frames, a.num_nodes, a.num_edges) == (b.num_frames, b.num_nodes, b.num_edges)
    for name in ("node_frame", "node_segment", "centroid_x", "centroid_y", "area", "edges", "edge_types",
                 "edge_weights"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    np.testing.assert_allclose(a.edge_similarities, b.edge_similarities, atol=1e-6)
    if descriptors:
        np.testing.assert_allclose(a.descriptors, b.descriptors, atol=1e-6)


def test_save_load_round_trip(small_map, tmp_path):
    path = tmp_path / "m.db"
    small_map.save(path)
    m = robohop.Map.load(path)
    assert_maps_equal(small_map, m)
    assert np.array_equal(m.descriptors, small_map.descriptors)
    assert m.build_options == small_map.build_options
    assert m.descriptor_name == small_map.descriptor_name
    for node in (0, m.num_nodes // 2, m.num_nodes - 1):
        assert np.array_equal(m.mask(node), small_map.mask(node))
    with pytest.raises(robohop.Error):
        small_map.save(path, overwrite=False)
    lean = robohop.Map.load(path, masks=False, vectors=False)
    assert lean.descriptors.shape == (m.num_nodes, 0)
    assert np.array_equal(lean.edges, m.edges)
    with pytest.raises(robohop.Error, match="without masks"):
        lean.mask(0)


def rle_counts(mask):
    """COCO RLE counts (column-major runs, zeros first) of a bool mask."""
    flat = mask.flatten(order="F").astype(np.int8)
    changes = np.nonzero(np.diff(flat))[0] + 1
    runs = np.diff(np.concatenate([[0], changes, [flat.size]]))
    return ([0] if flat[0] else []) + runs.tolist()


# The keypoint case: detected on the caller's masks as `robohop map` does
# (association "keypoints": every inter edge rests on them).
@pytest.mark.parametrize("extra", [{}, {"keypoints": "sift", "keypoint_model": "homography",
                                        "association": "keypoints"}], ids=["descriptors", "keypoints"])
def test_numpy_masks_and_descriptors_equal_the_coco_rle_and_npy_importers(images, tmp_path, extra):
    rng = np.random.default_rng(7)
    h, w = images[0].shape[:2]
    masks_dir, desc_dir = tmp_path / "masks", tmp_path / "desc"
    masks_dir.mkdir()
    desc_dir.mkdir()
    builder = robohop.MapBuilder(segmenter="coco-rle", masks_dir=str(masks_dir), descriptor="npy",
                                 descriptors_dir=str(desc_dir), threshold=0.5, **extra)
    paths = []
    for i, image in enumerate(images):
        # 12 blocks of a 3 x 4 grid, shifted per frame; random 16-D descriptors.
        labels = (np.arange(h)[:, None] * 3 // h) * 4 + ((np.arange(w)[None, :] + 8 * i) % w) * 4 // w
        masks = np.stack([labels == k for k in range(12)])
        desc = rng.normal(size=(12, 16)).astype(np.float32) + np.eye(12, 16, dtype=np.float32) * 5
        path = tmp_path / f"frame_{i:03d}.png"
        robohop.write_image(path, image)
        paths.append(str(path))
        records = [{"segmentation": {"size": [h, w], "counts": rle_counts(mk)}, "predicted_iou": 0.0,
                    "stability_score": 0.0} for mk in masks]
        (masks_dir / f"frame_{i:03d}.json").write_text(json.dumps(records))
        np.save(desc_dir / f"frame_{i:03d}.npy", desc)
        assert builder.add_frame(image, masks=masks, descriptors=desc, path=str(path)) == 12
    ours = builder.build()
    imported = robohop.build_map(paths, segmenter="coco-rle", masks_dir=str(masks_dir), descriptor="npy",
                                 descriptors_dir=str(desc_dir), threshold=0.5, **extra)
    assert_maps_equal(ours, imported)
    assert np.count_nonzero(ours.edge_types == robohop.INTER) > 0
    assert ours.descriptor_name == imported.descriptor_name == "npy"
    assert ours.frame_paths == imported.frame_paths
    # A label image gives the same segments as the stacked masks.
    labels_builder = robohop.MapBuilder(threshold=0.5, **extra)
    for i, image in enumerate(images):
        labels = (np.arange(h)[:, None] * 3 // h) * 4 + ((np.arange(w)[None, :] + 8 * i) % w) * 4 // w
        labels_builder.add_frame(image, masks=labels.astype(np.int32), descriptors=ours.descriptors[
            ours.nodes_of_frame(i)].copy())
    assert_maps_equal(labels_builder.build(), ours)


def test_wrong_arguments_raise_type_and_value_errors(small_map, images):
    builder = robohop.MapBuilder()
    with pytest.raises(TypeError, match="image"):
        builder.add_frame(images[0].astype(np.float32))
    with pytest.raises(ValueError, match="image"):
        builder.add_frame(images[0][:, :, 0])
    with pytest.raises(ValueError, match="masks"):
        builder.add_frame(images[0], masks=np.ones((2, 10, 10), bool))
    with pytest.raises(TypeError, match="masks"):
        builder.add_frame(images[0], masks=np.ones((2, 240, 320), np.float32))
    with pytest.raises(ValueError, match="descriptors"):
        builder.add_frame(images[0], masks=np.ones((1, 240, 320), bool), descriptors=np.ones((2, 4), np.float32))
    with pytest.raises(TypeError, match="descriptors"):
        builder.add_frame(images[0], masks=np.ones((1, 240, 320), bool), descriptors=np.ones((1, 4), np.int32))
    with pytest.raises(ValueError, match="descriptors"):
        builder.add_frame(images[0], descriptors=np.ones((1, 4), np.float32))
    with pytest.raises(TypeError, match="nonsense"):
        robohop.MapBuilder(nonsense=1)
    with pytest.raises(TypeError, match="window"):
        robohop.MapBuilder(window="3")
    with pytest.raises(ValueError, match="^window: must be >= 1, got 0$"):
        robohop.MapBuilder(window=0)
    with pytest.raises(robohop.Error):
        robohop.MapBuilder().build()
    planner = robohop.Planner(small_map)
    with pytest.raises(ValueError, match="mode"):
        robohop.Planner(small_map, mode="astar")
    with pytest.raises(ValueError, match="sources"):
        planner.plan(small_map.num_nodes, 0)
    with pytest.raises(ValueError, match="targets"):
        planner.plan(0, [])
    with pytest.raises(TypeError, match="goals"):
        planner.distances_to(np.array([0.5]))
    with pytest.raises(ValueError, match="node"):
        small_map.mask(-1)
    with pytest.raises(ValueError, match="frame"):
        planner.nodes_of_frame(99)
    with pytest.raises(TypeError, match="path"):
        robohop.Map.load(3.5)


def test_node_ids_in_every_form_give_the_same_search(small_map):
    planner = robohop.Planner(small_map)
    n = small_map.num_nodes
    goals = [3, 40, n - 1]
    expected = planner.distances_to(np.array(goals))
    assert expected.dtype == np.int32 and expected.shape == (n,)
    for form in (goals, tuple(goals), np.array(goals, np.uint32), [np.int64(g) for g in goals],
                 np.array(goals)[::-1].copy()):
        assert np.array_equal(planner.distances_to(form), expected)
    assert np.array_equal(planner.distances_to(np.int64(7)), planner.distances_to([7]))
    assert planner.distances_to(7)[7] == 0
    assert planner.plan([0, 1], (n - 1,)).cost == planner.plan(np.array([0, 1]), n - 1).cost
    with pytest.raises(ValueError, match=r"goals: node %d out of range \(the map has %d nodes\)" % (n, n)):
        planner.distances_to([0, n])
    with pytest.raises(ValueError, match="goals: node -1 out of range"):
        planner.distances_to((-1,))
    with pytest.raises(ValueError, match="goals: node 1267650600228229401496703205376 out of range"):
        planner.distances_to([2 ** 100])
    with pytest.raises(TypeError, match="goals: expected integer node ids, got dtype float64"):
        planner.distances_to([0, 1.5])
    with pytest.raises(TypeError, match="goals: expected node ids, got bool"):
        planner.distances_to(True)
    with pytest.raises(ValueError, match="goals: no node ids given"):
        planner.distances_to(())
    with pytest.raises(ValueError, match="goals: expected a 1-D sequence"):
        planner.distances_to(np.zeros((2, 2), np.int64))


def test_summary_is_what_robohop_info_reports(small_map, tmp_path, request):
    # One map summary (issue 25): Map.summary() has the keys and values of `robohop info --json`.
    import subprocess
    summary = small_map.summary()
    assert summary["frames"] == small_map.num_frames and summary["nodes"] == small_map.num_nodes
    assert summary["descriptor_name"] == small_map.descriptor_name
    assert summary["has_clip"] is False and summary["clip_dim"] == 0
    assert summary["frame_size"] == list(small_map.frame_size(0))
    assert summary["build_options"] == small_map.build_options
    assert "schema_version" not in summary
    cli_bin = request.getfixturevalue("cli_bin")  # the CLI part (skipped when it is not built)
    path = tmp_path / "s.db"
    small_map.save(path)
    info = subprocess.run([cli_bin, "info", path, "--json"], capture_output=True, text=True, timeout=60)
    assert info.returncode == 0, info.stderr
    info = json.loads(info.stdout)
    for key, value in summary.items():
        assert info[key] == value, key


def test_sessions_keys_and_their_inverse(small_map, images, tmp_path):
    # Issue 26: a map's sessions, each node's stable key and back, through save and load.
    sessions = small_map.sessions
    assert len(sessions) == 1
    s = sessions[0]
    assert len(s["id"]) == 32 and s["name"] == "" and s["source"] == ""
    assert (s["first_frame"], s["frames"], s["first_node"], s["nodes"]) == (0, small_map.num_frames, 0,
                                                                             small_map.num_nodes)
    assert s["descriptor_name"] == small_map.descriptor_name and s["build_options"] == small_map.build_options
    summary = small_map.summary()
    assert summary["sessions"] == [{k: v for k, v in s.items() if k != "build_options"}]
    assert summary["cross_session_edges"] == 0 and summary["stale_nodes"] == 0
    for node in (0, small_map.num_nodes - 1):
        key = small_map.key_of(node)
        assert key == {"session": s["id"], "index": node}
        assert small_map.node_of_key(key["session"], key["index"]) == node
    with pytest.raises(IndexError, match="out of range"):
        small_map.key_of(small_map.num_nodes)
    with pytest.raises(KeyError, match="no session '0+' in this map"):
        small_map.node_of_key("0" * 32, 0)
    with pytest.raises(IndexError, match="out of range"):
        small_map.node_of_key(s["id"], small_map.num_nodes)
    small_map.save(tmp_path / "m.db")
    assert robohop.Map.load(tmp_path / "m.db").sessions == sessions
    # The plan and localization name the keys and the session.
    plan = robohop.Planner(small_map).plan(0, small_map.num_nodes - 1).to_dict()
    assert plan["nodes"][0]["key"] == {"session": s["id"], "index": 0}
    assert plan["sessions"] == [{"index": 0, "id": s["id"], "name": ""}]
    found = robohop.Localizer(small_map).localize(images[1])
    assert found["session"] == {"index": 0, "id": s["id"], "name": ""}
    assert found["matches"] and all("key" not in m for m in found["matches"])  # as localize --json
    # session_name names a new map's session; every build is a new session.
    builder = robohop.MapBuilder(session_name="day")
    builder.add_frame(images[0])
    first, second = builder.build(), builder.build()
    assert first.sessions[0]["name"] == "day"
    assert first.sessions[0]["id"] != second.sessions[0]["id"]
