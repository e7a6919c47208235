"""Open-vocabulary queries from Python: CLIP vectors from numpy, a Python
callable as the text encoder, the library's ranking, stuff flags,
relational search and parser, the Navigator's goal by text, and errors."""
import threading

import numpy as np
import pytest

import robohop

DIM = 6


@pytest.fixture(scope="module")
def base_map():
    builder = robohop.MapBuilder()
    for image in robohop.sim.demo_sequence(5):
        builder.add_frame(image)
    return builder.build()


@pytest.fixture()
def clip_map(base_map, tmp_path):
    """A fresh copy of the demo map (so set_clip does not leak between tests)
    with random CLIP vectors; returns (map, vectors as given)."""
    path = tmp_path / "m.db"
    base_map.save(path)
    m = robohop.Map.load(path)
    vectors = np.random.default_rng(3).normal(size=(m.num_nodes, DIM)).astype(np.float32)
    m.set_clip(vectors)
    return m, vectors


def cosine_ranking(vectors, q, exclude=None):
    """What RankNodes computes, in numpy: cosine, best first, ties by lower id."""
    v = vectors / np.linalg.norm(vectors, axis=1, keepdims=True)
    s = v @ (q / np.linalg.norm(q))
    order = sorted(range(len(s)), key=lambda i: (-s[i], i))
    if exclude is not None:
        order = [i for i in order if not exclude[i]]
    return np.array(order), s


class Table:
    """A stand-in text encoder: fixed vectors for known texts; counts calls."""

    def __init__(self, table):
        self.table, self.calls = table, []

    def __call__(self, text):
        self.calls.append(text)
        return self.table[text]


def test_set_clip_round_trips_through_save(clip_map, tmp_path):
    m, vectors = clip_map
    expected = vectors / np.linalg.norm(vectors, axis=1, keepdims=True)
    assert m.clip.shape == (m.num_nodes, DIM) and m.clip.dtype == np.float32
    np.testing.assert_allclose(m.clip, expected, rtol=1e-5, atol=1e-6)
    m.save(tmp_path / "clip.db")
    back = robohop.Map.load(tmp_path / "clip.db")
    np.testing.assert_allclose(back.clip, expected, rtol=1e-5, atol=1e-6)
    m.set_clip(None)
    assert m.clip is None
    m.set_clip(vectors.astype(np.float64))  # float64 accepted, stored as float32
    assert m.clip.dtype == np.float32


def test_set_clip_errors_name_the_argument(clip_map):
    m, vectors = clip_map
    with pytest.raises(TypeError, match="clip.*float32"):
        m.set_clip(vectors.astype(np.int32))
    with pytest.raises(ValueError, match=r"clip: expected shape \(%d, D\)" % m.num_nodes):
        m.set_clip(vectors[:-1])
    with pytest.raises(ValueError, match="clip"):
        m.set_clip(vectors[:, 0])
    bad = vectors.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="clip: contains NaN"):
        m.set_clip(bad)
    np.testing.assert_allclose(np.linalg.norm(m.clip, axis=1), 1.0, rtol=1e-5)  # unchanged by the failures


def test_rank_nodes_by_embedding_and_by_text_match_numpy_cosine(clip_map):
    m, vectors = clip_map
    q = np.random.default_rng(9).normal(size=DIM).astype(np.float32)
    order, s = cosine_ranking(vectors, q)
    nodes, scores = robohop.rank_nodes(m, q, top_k=7)
    assert nodes.dtype == np.int64 and scores.dtype == np.float32
    assert nodes.tolist() == order[:7].tolist()
    np.testing.assert_allclose(scores, s[order[:7]], rtol=1e-5, atol=1e-6)
    # A plain callable (one call per text) and a batched TextEncoder give the same.
    enc = Table({"a red chair": 3.0 * q})
    by_text, _ = robohop.rank_nodes(m, "a red chair", enc, top_k=7)
    assert by_text.tolist() == nodes.tolist() and enc.calls == ["a red chair"]
    batched = robohop.TextEncoder(lambda texts: np.stack([q for _ in texts]), batched=True)
    assert batched.dim is None
    assert robohop.rank_nodes(m, "a red chair", batched, top_k=7)[0].tolist() == nodes.tolist()
    assert batched.dim == DIM and batched.batched
    # top_k larger than the map: every node; 0: none.
    assert len(robohop.rank_nodes(m, q, top_k=10 ** 6)[0]) == m.num_nodes
    assert len(robohop.rank_nodes(m, q, top_k=0)[0]) == 0


def test_rank_nodes_exclude(clip_map):
    m, vectors = clip_map
    q = vectors[11]
    exclude = np.zeros(m.num_nodes, dtype=bool)
    exclude[11] = True
    exclude[::3] = True
    order, _ = cosine_ranking(vectors, q, exclude)
    nodes, _ = robohop.rank_nodes(m, q, top_k=5, exclude=exclude)
    assert 11 not in nodes and nodes.tolist() == order[:5].tolist()
    with pytest.raises(TypeError, match="exclude: expected a bool array"):
        robohop.rank_nodes(m, q, exclude=exclude.astype(np.uint8))
    with pytest.raises(ValueError, match=r"exclude: expected shape \(%d,\)" % m.num_nodes):
        robohop.rank_nodes(m, q, exclude=exclude[:-1])


class EncoderFailure(Exception):
    pass


def test_encoder_errors(clip_map):
    m, _ = clip_map
    def raising(text):
        raise EncoderFailure("model not loaded: " + text)
    with pytest.raises(EncoderFailure, match="model not loaded: chair"):
        robohop.rank_nodes(m, "chair", raising)
    with pytest.raises(EncoderFailure):
        robohop.select_relational(m, "chair", "table", robohop.TextEncoder(raising))
    with pytest.raises(EncoderFailure):
        robohop.flag_stuff(m, raising)
    with pytest.raises(TypeError, match="encoder: required for a text query"):
        robohop.rank_nodes(m, "chair")
    with pytest.raises(TypeError, match="encoder: expected a callable"):
        robohop.rank_nodes(m, "chair", 42)
    with pytest.raises(TypeError, match="encoder: the callable returned dtype int64"):
        robohop.rank_nodes(m, "chair", lambda t: np.arange(DIM))
    with pytest.raises(TypeError, match="encoder: the callable returned str"):
        robohop.rank_nodes(m, "chair", lambda t: "nope")
    with pytest.raises(ValueError, match=r"encoder: the callable returned shape \(2, 6\) for one text"):
        robohop.rank_nodes(m, "chair", lambda t: np.ones((2, DIM), np.float32))
    with pytest.raises(ValueError, match=r"encoder: the callable returned shape \(1, 6\) for 2 texts"):
        robohop.TextEncoder(lambda t: np.ones((1, DIM), np.float32), batched=True).encode(["a", "b"])
    with pytest.raises(ValueError, match="encoder: 4-dimensional text embeddings, the map's CLIP vectors have 6"):
        robohop.rank_nodes(m, "chair", lambda t: np.ones(4, np.float32))
    with pytest.raises(ValueError, match="encoder: the callable returned NaN"):
        robohop.rank_nodes(m, "chair", lambda t: np.full(DIM, np.nan, np.float32))
    with pytest.raises(ValueError, match="query: 3-dimensional"):
        robohop.rank_nodes(m, np.ones(3, np.float32))
    with pytest.raises(TypeError, match="query: expected a str or a 1-D float32 embedding"):
        robohop.rank_nodes(m, np.ones(DIM, np.int32))
    with pytest.raises(ValueError, match="top_k: must be >= 0"):
        robohop.rank_nodes(m, np.ones(DIM, np.float32), top_k=-1)
    with pytest.raises(TypeError, match="fn: expected a callable"):
        robohop.TextEncoder(3)
    # A map without CLIP vectors: the library's error.
    m.set_clip(None)
    with pytest.raises(robohop.Error, match="no CLIP vectors"):
        robohop.rank_nodes(m, np.ones(DIM, np.float32))


def test_flag_stuff_matches_numpy_argmax(clip_map):
    m, vectors = clip_map
    labels = {"floor": vectors[0], "ceiling": vectors[1], "wall": vectors[2], "object": vectors[3] + vectors[4]}
    enc = Table(labels)
    flags = robohop.flag_stuff(m, enc)
    assert flags.dtype == np.bool_ and flags.shape == (m.num_nodes,)
    assert enc.calls == ["floor", "ceiling", "wall", "object"]  # StuffOptions' defaults
    lab = np.stack([labels[k] for k in ("floor", "ceiling", "wall", "object")])
    lab = lab / np.linalg.norm(lab, axis=1, keepdims=True)
    expected = (m.clip @ lab.T).argmax(1) < 3
    assert flags.tolist() == expected.tolist()
    assert flags[0] and flags[1] and flags[2] and 0 < flags.sum() < m.num_nodes
    custom = robohop.flag_stuff(m, Table({"grass": vectors[5], "tree": vectors[6]}), labels=["grass"],
                                thing_labels=["tree"])
    assert custom[5] and not custom[6]
    with pytest.raises(ValueError, match="invalid stuff option: StuffOptions.labels must not be empty"):
        robohop.flag_stuff(m, enc, labels=[])


def test_select_relational_picks_the_cheapest_pair(clip_map):
    m, vectors = clip_map
    target, reference = vectors[20], vectors[60]
    r = robohop.select_relational(m, target, reference)
    planner = robohop.Planner(m)
    t_nodes = robohop.rank_nodes(m, target, top_k=3)[0].tolist()
    r_nodes = robohop.rank_nodes(m, reference, top_k=3)[0].tolist()
    assert [n for n, _ in r["target_candidates"]] == t_nodes
    assert [n for n, _ in r["reference_candidates"]] == r_nodes
    costs = []
    for t in t_nodes:
        refs = [x for x in r_nodes if x != t]
        p = planner.plan(t, refs)
        costs.append(p.cost if p.found else None)
    reachable = [c for c in costs if c is not None]
    assert r["found"] == bool(reachable)
    best = min(reachable)
    assert r["path_cost"] == best and r["target"] == t_nodes[costs.index(best)]
    assert r["path"][0] == r["target"] and r["path"][-1] == r["reference"] and r["reference"] in r_nodes
    # Texts through one encoder call, a given planner, and its checks.
    enc = robohop.TextEncoder(lambda texts: np.stack([{"seat": target, "shop": reference}[t] for t in texts]),
                              batched=True)
    same = robohop.select_relational(m, "seat", "shop", enc, planner=planner)
    assert same["target"] == r["target"] and same["path"].tolist() == r["path"].tolist()
    with pytest.raises(TypeError, match="planner: expected a robohop.Planner"):
        robohop.select_relational(m, target, reference, planner="intra-dt")
    with pytest.raises(ValueError, match="top_k: must be >= 1"):
        robohop.select_relational(m, target, reference, top_k=0)


def test_select_relational_refuses_a_planner_of_another_map(clip_map, base_map):
    m, vectors = clip_map
    with pytest.raises(ValueError, match="planner: built on another map"):
        robohop.select_relational(m, vectors[1], vectors[2], planner=robohop.Planner(base_map))


@pytest.mark.parametrize("sentence,expected", [
    ("find the closest chair to the window", ("chair", "window")),
    ("the lamp next to the sofa", ("lamp", "sofa")),
    ("Where is the mug on the table?", ("mug", "table")),
    ("sofa", None),
    ("go to the kitchen", None),
])
def test_parse_relational(sentence, expected):
    assert robohop.parse_relational(sentence) == expected


def test_navigator_goal_by_text(clip_map):
    m, vectors = clip_map
    nav = robohop.Navigator(m, mode="discrete")
    enc = Table({"the blue door": vectors[33]})
    goal = nav.set_goal_text("the blue door", enc)
    assert goal == robohop.rank_nodes(m, vectors[33], top_k=1)[0][0] == 33
    assert nav.goals.tolist() == [33]
    exclude = np.zeros(m.num_nodes, dtype=bool)
    exclude[33] = True
    second = nav.set_goal_text("the blue door", enc, exclude=exclude)
    assert second == robohop.rank_nodes(m, vectors[33], top_k=2)[0][1]
    with pytest.raises(EncoderFailure):
        nav.set_goal_text("x", lambda t: (_ for _ in ()).throw(EncoderFailure("no")))
    assert nav.goals.tolist() == [second]  # a failed call keeps the goal
    m.set_clip(None)
    with pytest.raises(robohop.Error, match="no CLIP vectors"):
        nav.set_goal_text("the blue door", enc)


def test_set_clip_while_other_threads_query(clip_map):
    m, vectors = clip_map
    stop, errors = threading.Event(), []

    def query():
        try:
            while not stop.is_set():
                nodes, _ = robohop.rank_nodes(m, vectors[5], top_k=1)
                assert len(nodes) == 1
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=query) for _ in range(2)]
    for t in threads:
        t.start()
    rng = np.random.default_rng(1)
    for _ in range(50):
        m.set_clip(rng.normal(size=vectors.shape).astype(np.float32))
    stop.set()
    for t in threads:
        t.join(10)
    assert not errors
    m.set_clip(vectors)
    assert robohop.rank_nodes(m, vectors[5], top_k=1)[0][0] == 5


def tiny_clip_models():
    """The tiny test models folder (tools/export/make_test_models.py, written at
    build time; CTest passes ROBOHOP_TEST_MODELS_DIR), skipped with the reason
    when this build could not write them (no torch: a SKIPPED file)."""
    import os
    d = os.environ.get("ROBOHOP_TEST_MODELS_DIR")
    if not d:
        pytest.skip("ROBOHOP_TEST_MODELS_DIR is not set (CTest's python_tests sets it)")
    skipped = os.path.join(d, "SKIPPED")
    if os.path.exists(skipped):
        pytest.skip("tiny test models not written: " + open(skipped).read().strip())
    assert os.path.exists(os.path.join(d, "clip_tiny", "model.json")), d + " holds neither the test models nor SKIPPED"
    return d


def tiny_clip_encoder():
    """clip_tiny's text side in numpy: the sum of the WORDS vectors of the
    text's words (make_test_models.py), what its TorchScript encoder computes."""
    import re
    import sys
    from conftest import SOURCE_DIR
    sys.path.insert(0, str(SOURCE_DIR / "tools" / "export"))
    from make_test_models import WORDS

    def encode(text):
        v = np.zeros(3, np.float32)
        for w in re.findall(r"[a-z]+", text.lower()):
            if w in WORDS:
                v += np.asarray(WORDS[w], np.float32)
        return v
    return encode


def test_query_to_dict_is_the_cli_query_json(cli, tmp_path):
    """robohop.query with the user's own encoder is `robohop query`: the same
    library answerer (queries/answer.h) and JSON writer (report::QueryJson), so
    to_dict() equals `query --json` key for key, for text and relational
    queries, stuff flagged with the caller's encoder, --plain and
    --include-stuff. Only "clip_model" differs: the CLI names its model
    folder, Python's encoder has none (""). ("map" is map_name.)"""
    models = tiny_clip_models()
    images = tmp_path / "images"
    images.mkdir()
    image = np.full((120, 160, 3), 255, np.uint8)  # BGR: white wall, five blocks
    for (x, y), bgr in zip(((4, 20), (40, 76), (72, 20), (100, 76), (132, 20)),
                           ((0, 0, 255), (0, 255, 0), (0, 255, 255), (0, 0, 255), (255, 0, 0))):
        image[y:y + 24, x:x + 24] = bgr
    for f in range(3):
        robohop.write_image(images / f"f{10 + f}.png", image)
    path = tmp_path / "m.db"
    cli("map", images, "-o", path, "--width", 160, "--describer", "dinov2", "--describer-model",
        f"{models}/dinov2_tiny", "--clip-model", f"{models}/clip_tiny", "--flag-stuff",
        "--thing-labels", "red,green,blue,yellow", "--threads", 1)
    m = robohop.Map.load(path)
    encode = tiny_clip_encoder()
    cases = [("yellow", {"top": 3}, []), ("white", {"top": 2}, []), ("white", {"top": 2, "include_stuff": True},
             ["--include-stuff"]), ("the closest red box to the blue box", {}, []),
             ("the closest red box to the blue box", {"plain": True, "top": 4}, ["--plain"])]
    kinds = set()
    for text, kwargs, flags in cases:
        top = kwargs.get("top", 5)
        want = cli("query", path, text, "--top", top, *flags)
        got = robohop.query(m, text, encode, map_name=str(path), **kwargs)
        d = got.to_dict()
        assert want.pop("clip_model") != "" and d.pop("clip_model") == ""
        assert d == want, text
        kinds.add(got.kind)
        assert got.kind == want["kind"] and got.query == text
        if got.kind == "text":
            assert [n for n, _ in got.results] == [r["node"] for r in want["results"]]
            assert got.parser is None and got.target is None
        else:
            assert (got.parser, got.target, got.reference) == ("built-in", "red box", "blue box")
            assert got.found and got.chosen_target == want["chosen"]["target"]["node"]
            assert got.chosen_reference == want["chosen"]["reference"]["node"]
            assert got.path.tolist() == want["path"] and got.path_cost == want["path_cost"]
            assert [n for n, _ in got.target_candidates] == [r["node"] for r in want["target_candidates"]]
    assert kinds == {"text", "relational"}
    # The wall is flagged stuff: "white" finds it only with include_stuff.
    assert robohop.query(m, "white", encode, top=1, include_stuff=True).results[0][1] > 0.99
    assert robohop.query(m, "white", encode, top=1).results[0][1] < 0.99


def test_query_refusals_name_the_argument(clip_map):
    m, _ = clip_map
    enc = Table({"chair": np.ones(DIM, np.float32)})
    with pytest.raises(ValueError, match="top must be >= 1, got 0"):
        robohop.query(m, "chair", enc, top=0)
    with pytest.raises(ValueError, match="candidates must be >= 1, got 0"):
        robohop.query(m, "chair", enc, candidates=0)
    with pytest.raises(ValueError, match="text must not be empty"):
        robohop.query(m, "", enc)
    with pytest.raises(TypeError, match="encoder: expected a callable"):
        robohop.query(m, "chair", None)
    with pytest.raises(ValueError, match="encoder: 6-dimensional|encoder: .*dimensions"):
        robohop.query(m, "chair", lambda t: np.ones(3, np.float32))
    a = robohop.query(m, "chair", enc, top=2)
    assert a.kind == "text" and len(a.results) == 2 and a.to_dict()["map"] == ""
    assert "robohop.QueryAnswer text" in repr(a)
