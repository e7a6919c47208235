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
