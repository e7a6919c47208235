"""robohop: segment-based topological maps for visual navigation (RoboHop, ICRA 2024).

The C++ library in Python, with numpy arrays in and out::

    import robohop
    m = robohop.Map.load("gp.db")                 # or robohop.build_map(paths), robohop.MapBuilder()
    plan = robohop.Planner(m).plan(12, 4000)      # segment tracks joined by hops
    nav = robohop.Navigator(m, mode="discrete")   # the closed loop
    world = robohop.sim.World(seed=3)             # the simulator
    m.set_clip(vectors)                           # (N, C) CLIP vectors of your own model
    nodes, scores = robohop.rank_nodes(m, "a red chair", my_clip_text_encoder)

Importing robohop loads neither numpy nor libtorch; neural models load on
first use (plugin), numpy on the first array.
"""
import sys as _sys

from ._robohop import (  # noqa: F401
    INTER,
    INTRA,
    Error,
    Localizer,
    Map,
    MapBuilder,
    NavigationMap,
    NavigationStep,
    Navigator,
    PlanResult,
    Planner,
    QueryAnswer,
    TextEncoder,
    build_map,
    controller_option_names,
    controller_options,
    flag_stuff,
    map_options,
    localizer_options,
    merge,
    merge_options,
    parse_relational,
    query,
    rank_nodes,
    read_image,
    select_relational,
    sim,
    write_image,
)

try:
    from ._robohop import __version__  # noqa: F401
except ImportError:  # pragma: no cover
    __version__ = "0"

# `import robohop.sim` and `from robohop.sim import World` work too.
_sys.modules[__name__ + ".sim"] = sim

__all__ = [
    "Error", "Map", "MapBuilder", "build_map", "map_options", "localizer_options", "Planner", "PlanResult", "Localizer",
    "NavigationMap", "Navigator", "NavigationStep", "controller_option_names", "controller_options", "sim", "read_image", "write_image",
    "TextEncoder", "query", "QueryAnswer", "rank_nodes", "flag_stuff", "select_relational", "parse_relational",
    "merge", "merge_options", "INTRA", "INTER",
]

Error.__doc__ = ("robohop::Error, a RuntimeError: bad input at the library boundary (a file that cannot be read, "
                 "an invalid option, a map without what a call needs); the message names the file or option.")
