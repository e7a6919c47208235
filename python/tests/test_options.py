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
