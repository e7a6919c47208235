"""Issue 25 acceptance (Python side): every declared controller and
navigation-map option (the C++ structs' Describe, listed by `robohop options
--json`) is reachable from Python under the same name: the controller's as
Navigator(controller={name: value}) and controller_option_names(), the
navigation map's as NavigationMap(m, name=value) (and Navigator(m, name=value))
keywords, the map build options' as MapBuilder / build_map keywords
(robohop.map_options(): the declared name with '.' -> '_', and the alias, as
`robohop map`'s flags)."""
import re

import pytest

import robohop
from test_navigation import own_descriptor_map


def declared(cli):
    return cli("options")["options"]


def another_value(o):
    """A valid value other than the default, as Python passes it."""
    if o["type"] == "bool":
        return o["default"] != "true"
    if o["type"].endswith("or none"):
        return 0.5
    if o["type"] == "int":
        d = int(o["default"])
        return d + 1 if not o["range"].endswith(f", {d}]") else d - 1
    d = float(o["default"])
    return d * 0.5 if d != 0 else 0.01


def test_every_declared_option_is_reachable_from_python(cli):
    options = declared(cli)
    controller = [o for o in options if o["group"] == "controller"]
    navigation_map = [o for o in options if o["group"] == "navigation map"]
    assert len(controller) >= 39 and len(navigation_map) >= 4
    names = robohop.controller_option_names()
    assert sorted(o["name"] for o in controller) == sorted(names)
    assert [o["name"] for o in robohop.controller_options()] == [o["name"] for o in controller]
    assert all(o["doc"] for o in robohop.controller_options())
    m = own_descriptor_map()[4]
    nav_map = robohop.NavigationMap(m, layers=1)
    for o in controller:
        robohop.Navigator(nav_map, controller={o["name"]: another_value(o)})  # accepted, in range
    # NavigationMap's keywords: one per declared field, same name (a missing one is a TypeError).
    for o in navigation_map:
        robohop.NavigationMap(m, **{o["name"]: another_value(o)})
    with pytest.raises(ValueError, match="continuous.tau"):  # the unknown name's message lists the valid ones
        robohop.Navigator(m, controller={"continuous.tauu": 1})


def test_navigation_map_keywords_are_the_declared_options(cli):
    """NavigationMap(m, **options) takes its keywords from the declaration
    (navigation::NavigationMapOptions::Describe): each declared name is accepted and
    takes effect, a value outside the declared range is a ValueError naming
    it, an unknown name a TypeError listing the valid ones, and help() shows
    every name with its default and doc."""
    declared_map = [o for o in declared(cli) if o["group"] == "navigation map"]
    names = [o["name"] for o in declared_map]
    m = own_descriptor_map()[4]
    assert robohop.NavigationMap(m).layers == int(next(o for o in declared_map if o["name"] == "layers")["default"])
    assert robohop.NavigationMap(m, layers=1).layers == 1
    for o in declared_map:
        robohop.NavigationMap(m, **{o["name"]: another_value(o)})
        if o["type"] in ("int", "real") and o["range"].startswith(("[", "(")):
            hi = float(o["range"].strip("[]()").split(",")[1])
            above = int(hi) + 1 if o["type"] == "int" else hi + 1
            with pytest.raises(ValueError, match=rf"^{o['name']}: must be in .*, got {above}$"):
                robohop.NavigationMap(m, **{o["name"]: above})
            if o["type"] == "int":  # Python types are checked: a float is no int
                with pytest.raises(TypeError, match=rf"^{o['name']}: expected an int, got float$"):
                    robohop.NavigationMap(m, **{o["name"]: float(o["default"])})
    with pytest.raises(TypeError, match="unknown option 'layerz'") as refused:
        robohop.NavigationMap(m, layerz=1)
    assert all(n in str(refused.value) for n in names)
    with pytest.raises(TypeError, match="layers"):
        robohop.NavigationMap(m, layers="2")
    doc = robohop.NavigationMap.__init__.__doc__
    for o in declared_map:
        assert o["name"] in doc and o["doc"] in doc


def test_navigation_map_stub_names_every_declared_option(cli):
    """The type stub (what IDEs and docs show) spells NavigationMap's keywords
    as declared, with the declared defaults: a field added to the
    declaration without the stub fails here."""
    import ast
    import pathlib

    stub = ast.parse((pathlib.Path(robohop.__file__).parent / "__init__.pyi").read_text())  # as test_api's STUBS
    cls = next(n for n in stub.body if isinstance(n, ast.ClassDef) and n.name == "NavigationMap")
    init = next(n for n in cls.body if isinstance(n, ast.FunctionDef) and n.name == "__init__")
    stub_defaults = {a.arg: ast.literal_eval(d) for a, d in zip(init.args.kwonlyargs, init.args.kw_defaults)}
    declared_map = [o for o in declared(cli) if o["group"] == "navigation map"]
    assert list(stub_defaults) == [o["name"] for o in declared_map]
    for o in declared_map:
        want = {"bool": lambda t: t == "true", "int": int}.get(o["type"], float)(o["default"])
        assert stub_defaults[o["name"]] == want, o["name"]
    # Navigator(map, ...) takes them too (after its own keywords), with the same defaults.
    cls = next(n for n in stub.body if isinstance(n, ast.ClassDef) and n.name == "Navigator")
    init = next(n for n in cls.body if isinstance(n, ast.FunctionDef) and n.name == "__init__")
    navigator = {a.arg: ast.literal_eval(d) for a, d in zip(init.args.kwonlyargs, init.args.kw_defaults)}
    assert list(navigator)[:3] == ["start_threshold", "max_unlocalized_steps", "controller"]
    assert {k: v for k, v in navigator.items() if k in stub_defaults} == stub_defaults
    assert list(navigator)[3:] == list(stub_defaults)


# Map build options (MapBuildOptions::Describe): robohop.map_options() lists
# the keywords of MapBuilder and build_map, derived from the declaration.

SETTERS = {"device", "resize"}  # keywords that set other fields (device: three; resize: size_policy)
# Cross-field rules a changed value needs (MapBuildOptions::IsValid).
COMPANIONS = {
    "segmenter_method": {"segmenter_masks_dir": "masks"},  # coco-rle needs its folder
    "graph_association": {"keypoints_method": "sift"},     # keypoint association needs keypoints
    "clip_stuff": {"clip_model_dir": "clip"},               # stuff removal needs CLIP
}
# Values that need a model or files the test does not have: build_map accepts
# the keyword (the options are checked first) and fails building (robohop.Error).
NEEDS_MODEL = {"segmenter_method", "clip_model_dir", "clip_stuff"}


def another_map_value(o):
    """A valid value other than the default, as Python passes it, and what
    Map.build_options records for it."""
    t, d, r = o["type"], o["default"], o["range"]
    if "|" in t or (t == "text" and "|" in r):
        v = next(c for c in r.split("|") if c != d)
        return v, v
    if t == "text":
        return "x", "x"
    if t == "list":
        return ["a", "b"], ["a", "b"]
    if t == "bool":
        return d != "true", d != "true"
    if t == "int":
        d = int(d)
        hi = float(r.split(",")[1].strip(" ])")) if r.startswith(("[", "(")) else float("inf")
        v = 2 * d if 0 < 2 * d <= hi else (d + 1 if d + 1 <= hi else d - 1)
        return v, v
    d = float(d)
    return d * 0.5 if d != 0 else 0.01, pytest.approx(d * 0.5 if d != 0 else 0.01, rel=1e-6)


def recorded(options, field):
    for key in field.split("."):
        options = options[key]
    return options


def test_map_options_list_every_declared_build_option_once():
    options = robohop.map_options()
    names = [o["name"] for o in options]
    aliases = [a for o in options for a in o["aliases"]]
    assert len(names) >= 55 and len(set(names + aliases)) == len(names) + len(aliases)
    fields = [o["field"] for o in options if o["name"] not in SETTERS]
    assert names[:len(fields)] == [f.replace(".", "_") for f in fields]  # the declared names, '.' -> '_'
    assert {o["name"] for o in options[len(fields):]} == SETTERS
    assert all(o["doc"] and o["type"] for o in options)
    # Every field the map records is declared: the build options' JSON has no key without a keyword.
    def leaves(d, prefix=""):
        return [p for k, v in d.items() for p in (leaves(v, prefix + k + ".") if isinstance(v, dict) else [prefix + k])]
    assert sorted(leaves(robohop.MapBuilder().options)) == sorted(fields)
    # Today's keywords (before the declaration) are all still taken.
    for old in ("segmenter", "descriptor", "masks_dir", "descriptors_dir", "segmenter_model", "describer_model",
                "device", "min_area", "felzenszwalb_k", "felzenszwalb_sigma", "felzenszwalb_min_size", "intra",
                "window", "threshold", "fallback", "close_loop", "associate_all", "association", "keypoints",
                "keypoint_model", "max_keypoints", "width", "resize"):
        assert old in names + aliases, old
    doc = robohop.MapBuilder.__doc__
    for o in options:
        assert o["name"] in doc and o["doc"] in doc and all(a in doc for a in o["aliases"])


def test_every_map_option_keyword_sets_its_field(images, tmp_path):
    """Each name and alias of map_options() is a keyword of MapBuilder and
    build_map that changes its field, as the built map's build_options say."""
    paths = []
    for i, image in enumerate(images[:2]):
        paths.append(str(tmp_path / f"frame_{i}.png"))
        robohop.write_image(paths[-1], image)
    for o in robohop.map_options():
        if o["name"] in SETTERS:
            continue
        value, want = another_map_value(o)
        default = recorded(robohop.MapBuilder().options, o["field"])
        assert want != default, o["name"]
        for keyword in [o["name"]] + o["aliases"]:
            kwargs = {keyword: value, **COMPANIONS.get(o["name"], {})}
            assert recorded(robohop.MapBuilder(**kwargs).options, o["field"]) == want, keyword
            if o["name"] in NEEDS_MODEL:
                with pytest.raises(robohop.Error):
                    robohop.build_map(paths, **kwargs)
                continue
            m = robohop.build_map(paths, **kwargs)
            assert recorded(m.build_options, o["field"]) == want, keyword
            assert m.summary()["build_options"] == m.build_options
    # The setters: device sets the three devices, resize=True the size policy.
    m = robohop.build_map(paths, device="cuda", resize=True)
    assert [recorded(m.build_options, f) for f in ("segmenter.device", "describer.device", "clip.device")] == \
        ["cuda"] * 3
    assert m.build_options["size_policy"] == "resize"
    # A field's own keyword wins over the setter.
    assert robohop.MapBuilder(device="cuda", segmenter_device="cpu").options["segmenter"]["device"] == "cpu"
    # The Eq. 1 threshold defaults per descriptor unless given (by either name).
    neural = dict(descriptor="dinov2", describer_model="model")
    assert robohop.MapBuilder(**neural).options["graph"]["inter_threshold"] == pytest.approx(0.80)
    assert robohop.MapBuilder(**neural, threshold=0.9).options["graph"]["inter_threshold"] == pytest.approx(0.9)
    assert robohop.MapBuilder(**neural, graph_inter_threshold=0.9).options["graph"]["inter_threshold"] == \
        pytest.approx(0.9)


def test_bad_map_option_values_name_the_keyword_as_given():
    with pytest.raises(ValueError, match=r"^min_area: must be in \[0, 1\), got 2.0$"):
        robohop.MapBuilder(min_area=2.0)
    with pytest.raises(ValueError, match=r"^segmenter_min_area_fraction: must be in \[0, 1\), got 2$"):
        robohop.build_map([], segmenter_min_area_fraction=2)
    with pytest.raises(ValueError, match=r"^descriptor: must be classical, .* or clip, got 'sift'$"):
        robohop.MapBuilder(descriptor="sift")
    with pytest.raises(ValueError, match=r"^graph_intra_mode: must be delaunay, .*, got 'x'$"):
        robohop.MapBuilder(graph_intra_mode="x")
    with pytest.raises(ValueError, match=r"^device: must be cpu or cuda, got 'gpu'$"):
        robohop.MapBuilder(device="gpu")
    with pytest.raises(TypeError, match=r"^window: expected an int, got str$"):
        robohop.MapBuilder(window="3")
    with pytest.raises(TypeError, match=r"^graph_inter_window: expected an int, got float$"):
        robohop.MapBuilder(graph_inter_window=3.0)
    with pytest.raises(TypeError, match=r"^close_loop: expected a bool, got int$"):
        robohop.MapBuilder(close_loop=1)
    with pytest.raises(TypeError, match=r"^stuff_labels: expected a list of str, got str$"):
        robohop.MapBuilder(stuff_labels="floor")
    with pytest.raises(TypeError, match=r"^masks_dir: expected a str, got int$"):
        robohop.MapBuilder(masks_dir=3)
    with pytest.raises(TypeError, match=r"min_area and segmenter_min_area_fraction are the same option"):
        robohop.MapBuilder(min_area=0.1, segmenter_min_area_fraction=0.2)
    # A cross-field rule (IsValid) names the fields by their keywords.
    with pytest.raises(ValueError, match="graph_association 'keypoints' needs keypoints_method"):
        robohop.MapBuilder(association="keypoints")
    # Out of each declared range, by name and by alias.
    for o in robohop.map_options():
        if o["type"] in ("int", "real") and o["range"].startswith(("[", "(")):
            hi = float(o["range"].split(",")[1].strip(" ])"))
            above = int(hi) + 1 if o["type"] == "int" else hi + 1
            for keyword in [o["name"]] + o["aliases"]:
                with pytest.raises(ValueError, match=rf"^{keyword}: must be in .*, got {above}$"):
                    robohop.MapBuilder(**{keyword: above})
    # An unknown keyword lists every name and alias.
    for call in (robohop.MapBuilder, lambda **kw: robohop.build_map([], **kw)):
        with pytest.raises(TypeError, match="unknown option 'min_areaa'") as refused:
            call(min_areaa=0.1)
        assert all(o["name"] in str(refused.value) and all(a in str(refused.value) for a in o["aliases"])
                   for o in robohop.map_options())


# What a method needs beside it (MapBuildOptions::IsValid); the options are
# checked when MapBuilder is made, the models loaded only when frames come.
METHOD_COMPANIONS = {
    "coco-rle": {"masks_dir": "masks"}, "sam": {"segmenter_model": "m"}, "fastsam": {"segmenter_model": "m"},
    "npy": {"descriptors_dir": "d"}, "dinov2": {"describer_model": "m"}, "dino": {"describer_model": "m"},
    "clip": {"describer_model": "m"},
}


METHODS_AND_DEVICES = {"segmenter.method", "describer.method", "keypoints.method", "keypoints.model",
                       "segmenter.device", "describer.device", "clip.device"}


def test_every_declared_name_of_every_enum_option_round_trips():
    """Methods, devices and modes are enums whose names are declared once
    (issue 25): map_options() lists them (its type and range), each is taken
    by the keyword and every alias and recorded by that name in the options'
    JSON (what map files store), and any other name is refused listing them."""
    enums = [o for o in robohop.map_options() if "|" in o["type"]]
    fields = {o["field"] for o in enums}
    assert METHODS_AND_DEVICES | {"graph.intra_mode", "graph.association", "size_policy"} <= fields
    for o in enums:
        assert o["range"] == o["type"], o["name"]
        names = o["range"].split("|")
        assert "caller-masks" not in names and "caller-descriptors" not in names  # recorded, never chosen
        for name in names:
            for keyword in [o["name"]] + o["aliases"]:
                kwargs = {keyword: name, **METHOD_COMPANIONS.get(name if "method" in o["field"] else "", {})}
                if o["field"] == "graph.association" and name != "descriptor":
                    kwargs["keypoints"] = "sift"
                options = robohop.MapBuilder(**kwargs).options
                for field in o["field"].split():  # device (a setter): all three
                    got = recorded(options, field)
                    # The methods and devices have no aliases; another enum's alias
                    # (graph_intra_mode intra-dt) records its value's own name.
                    assert got == name if field in METHODS_AND_DEVICES else got in names, (keyword, name, got)
        choices = ", ".join(names[:-1]) + " or " + names[-1]
        for keyword in [o["name"]] + o["aliases"]:
            with pytest.raises(ValueError, match=rf"^{keyword}: must be {re.escape(choices)}, got 'nope'$"):
                robohop.MapBuilder(**{keyword: "nope"})
    # A name only maps record is no choice.
    with pytest.raises(ValueError, match=r"^segmenter: must be felzenszwalb, coco-rle, sam or fastsam, "
                                         r"got 'caller-masks'$"):
        robohop.MapBuilder(segmenter="caller-masks")


def test_map_builder_stub_names_every_map_option():
    """The type stub's _MapOptions (MapBuilder's and build_map's **options)
    has every keyword and alias of map_options(), typed as declared."""
    import ast
    import pathlib

    stub = ast.parse((pathlib.Path(robohop.__file__).parent / "__init__.pyi").read_text())
    cls = next(n for n in stub.body if isinstance(n, ast.ClassDef) and n.name == "_MapOptions")
    typed = {n.target.id: ast.unparse(n.annotation) for n in cls.body if isinstance(n, ast.AnnAssign)}
    python_type = {"text": "str", "list": "list[str]", "bool": "bool", "int": "int", "real": "float"}
    want = {}
    for o in robohop.map_options():
        for keyword in [o["name"]] + o["aliases"]:
            want[keyword] = python_type.get(o["type"], "str")  # enums: their names, str
    assert typed == want


def test_navigator_takes_the_navigation_map_options_of_a_map(cli):
    """Navigator(map, **options): with a Map, its keywords beyond mode,
    start_threshold, max_unlocalized_steps and controller are the declared
    navigation map options (layers was a hand-written keyword); with a
    NavigationMap they are refused (the NavigationMap has its own)."""
    m = own_descriptor_map()[4]
    declared_map = [o for o in declared(cli) if o["group"] == "navigation map"]
    for o in declared_map:
        robohop.Navigator(m, **{o["name"]: another_value(o)})
    with pytest.raises(ValueError, match=r"^layers: must be in \[0, 8\], got 9$"):
        robohop.Navigator(m, layers=9)
    with pytest.raises(TypeError, match="unknown option 'layerz'"):
        robohop.Navigator(m, layerz=1)
    with pytest.raises(TypeError, match="layers: a NavigationMap's options are its own"):
        robohop.Navigator(robohop.NavigationMap(m), layers=1)
    with pytest.raises(TypeError, match="map: expected a robohop.Map or robohop.NavigationMap, got int"):
        robohop.Navigator(3)
    # The controller dict: values typed as declared, by the key as given.
    with pytest.raises(TypeError, match=r"^controller\['continuous.goal_lock'\]: expected a bool, got int$"):
        robohop.Navigator(m, controller={"continuous.goal_lock": 1})
    robohop.Navigator(m, controller={"navigator.start_threshold": None})  # an optional: None unsets it
    assert all("aliases" in o and "field" in o for o in robohop.controller_options())


def test_map_option_keywords_are_the_cli_flags(cli_bin):
    """Python's map keywords are `robohop map`'s flags in snake_case: each
    declared name and alias is a --kebab-case flag (issue 25: one name per
    option in every front end), but for Python's own older keywords."""
    import subprocess

    help_text = subprocess.run([cli_bin, "map", "--help"], capture_output=True, text=True, timeout=60).stdout
    flags = set(re.findall(r"(?<![\w-])--([a-z][a-z0-9-]*)", help_text))
    python_only = {"masks_dir", "descriptors_dir"}  # the CLI's --masks and --descriptors
    for o in robohop.map_options():
        for keyword in [o["name"]] + o["aliases"]:
            if keyword not in python_only:
                assert keyword.replace("_", "-") in flags, keyword


def test_localizer_takes_every_declared_localizer_option(small_map):
    """Localizer's keywords are LocalizerOptions::Describe's names and
    aliases (robohop.localizer_options()), each changing its option."""
    options = robohop.localizer_options()
    names = [o["name"] for o in options]
    assert names == ["layers", "match_threshold", "query_sequence", "verify_frames", "index_method", "index_nprobe",
                     "index_ef_search", "index_auto_threshold_nodes", "index_stored"]
    assert [o["aliases"] for o in options] == [[], ["threshold"], ["sequence"], [], ["index"], ["nprobe"],
                                               ["ef_search"], [], []]
    doc = robohop.Localizer.__init__.__doc__
    assert all(o["name"] in doc and o["doc"] in doc for o in options)
    m = small_map
    assert robohop.Localizer(m, layers=1).layers == 1
    assert robohop.Localizer(m, match_threshold=0.5).threshold == pytest.approx(0.5)
    assert robohop.Localizer(m, threshold=0.25).threshold == pytest.approx(0.25)
    assert robohop.Localizer(m, threshold=None).threshold == pytest.approx(0.97)  # the descriptor's default
    robohop.Localizer(m, query_sequence=True)
    robohop.Localizer(m, sequence=False)
    with pytest.raises(ValueError, match=r"^layers: must be in \[0, 8\], got 9$"):
        robohop.Localizer(m, layers=9)
    with pytest.raises(ValueError, match=r"^threshold: must be in \[-1, 1\], got 2.0$"):
        robohop.Localizer(m, threshold=2.0)
    with pytest.raises(TypeError, match=r"unknown option 'radius' \(the options: layers, match_threshold"):
        robohop.Localizer(m, radius=3)
    with pytest.raises(ValueError, match="verify_frames needs keypoints"):
        robohop.Localizer(m, verify_frames=2)
    # The retrieval index group (issue 28): the method reaches the Localizer, bad values are refused.
    assert robohop.Localizer(m).index["method"] == "exact"  # a small map: below the auto threshold
    assert robohop.Localizer(m, index="IVF4,Flat", nprobe=4).index == {"method": "IVF4,Flat", "stored": False}
    assert robohop.Localizer(m, index_method="exact", index_auto_threshold_nodes=1).index["method"] == "exact"
    with pytest.raises(ValueError, match=r"^nprobe: must be in \[1, 65536\], got 0$"):
        robohop.Localizer(m, nprobe=0)
    with pytest.raises(ValueError, match=r"^index_stored: must be use, require or ignore, got 'maybe'$"):
        robohop.Localizer(m, index_stored="maybe")


# A valid value other than the default for each declared simulator option.
WORLD_VALUES = {"seed": 2, "rooms": 3, "min_objects": 10, "max_objects": 30, "cell_size": 0.1, "change": 0.3,
                "change_seed": 2, "width": 64,
                "height": 48, "hfov_deg": 90.0, "height_m": 1.2, "radius": 0.15, "dt": 0.1, "max_v": 0.4,
                "max_omega": 1.0, "bumper_recovery": False}


def test_sim_world_takes_every_declared_world_camera_and_robot_option():
    """sim.World's keywords are the declared fields of WorldOptions,
    CameraOptions, RobotOptions and SimRobotOptions' bumper_recovery
    (simulation::SimWorldOptions, sim.world_options()), today's keywords
    (camera_height_m, robot_radius) as aliases; each is taken; a value out of
    range names the keyword; an unknown keyword lists the names."""
    sim = robohop.sim
    options = sim.world_options()
    names = [o["name"] for o in options]
    assert names == list(WORLD_VALUES)
    aliases = {o["name"]: o["aliases"] for o in options}
    assert aliases["height_m"] == ["camera_height_m"] and aliases["radius"] == ["robot_radius"]
    assert aliases["hfov_deg"] == ["hfov"]
    doc = sim.World.__init__.__doc__
    assert all(o["name"] in doc and o["doc"] in doc for o in options)
    for name, value in WORLD_VALUES.items():
        sim.World(**{name: value})
    w = sim.World(3, width=64, height=48, camera_height_m=1.2, robot_radius=0.15, dt=0.1)
    assert w.seed == 3 and w.dt == pytest.approx(0.1) and w.robot_radius == pytest.approx(0.15)
    assert sim.World(seed=4).seed == 4
    pose = tuple(w.teach_run()["poses"][0])
    assert sim.World(3, bumper_recovery=False).robot(pose).bumper_recovery is False  # its robots' default
    assert w.render(pose).bgr.shape == (48, 64, 3)
    with pytest.raises(ValueError, match=r"^rooms: must be in \[1, 16\], got 17$"):
        sim.World(rooms=17)
    with pytest.raises(ValueError, match=r"^camera_height_m: must be in \(0, 2.6\), got 3.0$"):
        sim.World(camera_height_m=3.0)
    with pytest.raises(ValueError, match=r"^seed: must be a 32-bit int"):
        sim.World(-1)
    with pytest.raises(ValueError, match=r"max_objects must be in \[min_objects, 200\]"):
        sim.World(min_objects=50, max_objects=40)
    with pytest.raises(TypeError, match=r"unknown option 'fov' \(the options: seed, rooms, min_objects"):
        sim.World(fov=90)
    with pytest.raises(TypeError, match=r"radius and robot_radius are the same option"):
        sim.World(radius=0.1, robot_radius=0.1)


def test_sim_robot_takes_every_declared_sim_robot_option():
    """World.robot's keywords are SimRobotOptions' declared fields
    (sim.robot_options(): camera_*, robot_*, bumper_recovery), defaulting to
    the world's camera and unicycle."""
    sim = robohop.sim
    options = sim.robot_options()
    assert [o["name"] for o in options] == [
        "camera_width", "camera_height", "camera_hfov_deg", "camera_height_m", "robot_radius", "robot_dt",
        "robot_max_v", "robot_max_omega", "bumper_recovery"]
    assert sim.World.robot.__doc__ and "bumper_recovery" in sim.World.robot.__doc__
    w = sim.World(3, width=64, height=48)
    pose = tuple(w.teach_run()["poses"][0])
    assert w.robot(pose).bumper_recovery is True
    assert w.robot(pose, bumper_recovery=False).bumper_recovery is False
    assert w.robot(pose).render().bgr.shape == (48, 64, 3)  # the world's camera
    assert w.robot(pose, camera_width=80).render().bgr.shape == (48, 80, 3)
    for name, value in [("camera_hfov_deg", 90.0), ("camera_height_m", 1.2), ("robot_radius", 0.15),
                        ("robot_dt", 0.1), ("robot_max_v", 0.4), ("robot_max_omega", 1.0), ("camera_height", 32)]:
        w.robot(pose, **{name: value})
    with pytest.raises(ValueError, match=r"^robot_dt: must be in \(0, 10\], got 0.0$"):
        w.robot(pose, robot_dt=0.0)
    with pytest.raises(TypeError, match=r"unknown option 'bumper' \(the options: camera_width"):
        w.robot(pose, bumper=True)


def test_demo_sequence_takes_every_declared_demo_option():
    """sim.demo_sequence's keywords are the declared fields of
    simulation::DemoSequenceOptions (the flags of `robohop demo`), frames
    also positional; each is taken and changes the images; a value out of
    range names the keyword; an unknown keyword lists the names; help()
    shows each name and doc line."""
    sim = robohop.sim
    doc = sim.demo_sequence.__doc__
    for name in ("frames", "width", "height", "objects", "seed"):
        assert f"{name}=" in doc, name
    base = sim.demo_sequence(3, width=96, height=64)
    assert len(base) == 3 and base[0].shape == (64, 96, 3)
    assert len(sim.demo_sequence(frames=2, width=96, height=64)) == 2
    assert len(sim.demo_sequence()) == 24  # the declared default
    for name, value in {"objects": 3, "seed": 7}.items():
        other = sim.demo_sequence(3, width=96, height=64, **{name: value})
        assert any((a != b).any() for a, b in zip(base, other)), name
    with pytest.raises(ValueError, match=r"^objects: must be in \[1, 256\], got 0$"):
        sim.demo_sequence(2, objects=0)
    with pytest.raises(ValueError, match=r"^frames: must be in \[2, 100000\], got 1$"):
        sim.demo_sequence(1)
    with pytest.raises(TypeError, match=r"unknown option 'fov' \(the options: frames, width, height, objects, seed"):
        sim.demo_sequence(2, fov=90)
    with pytest.raises(TypeError, match=r"^width: expected an int"):
        sim.demo_sequence(2, width="wide")
