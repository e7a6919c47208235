"""Issue 25 acceptance (Python side): every declared controller and
navigation-map option (the C++ structs' Describe, listed by `robohop options
--json`) is reachable from Python under the same name: the controller's as
Navigator(controller={name: value}) and controller_option_names(), the
navigation map's as NavigationMap(m, name=value) keywords."""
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
            with pytest.raises(ValueError, match=o["name"]):
                robohop.NavigationMap(m, **{o["name"]: hi + 1})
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
