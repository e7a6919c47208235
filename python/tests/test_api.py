"""The package's surface: the type stubs (.pyi) name exactly what the module
has, classes report module `robohop` (not the extension), and every public
class, function, method and property has a docstring beyond its signature."""
import ast
import inspect
import pathlib

import robohop

STUBS = pathlib.Path(robohop.__file__).parent


def stub_names(path):
    """{top-level name: set of public member names (classes) or None}."""
    tree = ast.parse(path.read_text())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            members = [n.name if isinstance(n, ast.FunctionDef) else n.target.id for n in node.body
                       if isinstance(n, ast.FunctionDef) or (isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name))]
            out[node.name] = {name for name in members if not name.startswith("_")}
        elif isinstance(node, ast.FunctionDef):
            out[node.name] = None
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[node.target.id] = None
        elif isinstance(node, ast.ImportFrom) and node.module is None:  # from . import sim as sim
            out.update({a.asname or a.name: None for a in node.names})
    return {k: v for k, v in out.items() if not k.startswith("_") or k == "__version__"}


def module_names(module, public):
    out = {}
    for name in public:
        obj = getattr(module, name)
        if inspect.isclass(obj):
            out[name] = {m for m in vars(obj) if not m.startswith("_")}
        else:
            out[name] = None
    return out


def test_stubs_match_the_module():
    public = set(robohop.__all__) | {"__version__"}
    assert set(dir(robohop)) >= public
    assert {n for n in dir(robohop) if not n.startswith("_")} == set(robohop.__all__)
    assert stub_names(STUBS / "__init__.pyi") == module_names(robohop, public)
    sim_public = {n for n in dir(robohop.sim) if not n.startswith("_")}
    sim_stubs = {k: v for k, v in stub_names(STUBS / "sim.pyi").items() if k != "Pose"}  # Pose: a stub-only alias
    assert sim_stubs == module_names(robohop.sim, sim_public)


def test_classes_and_functions_report_the_package_as_their_module():
    for name in robohop.__all__:
        obj = getattr(robohop, name)
        if inspect.isclass(obj) or callable(obj):
            assert obj.__module__ == "robohop", name
    for name in dir(robohop.sim):
        obj = getattr(robohop.sim, name)
        if not name.startswith("_") and (inspect.isclass(obj) or callable(obj)):
            assert obj.__module__ == "robohop.sim", name
    assert repr(robohop.Map).startswith("<class 'robohop.Map'")


def own_doc(obj, name):
    """The docstring without pybind11's signature lines (`name(...) -> ...`)."""
    lines = (getattr(obj, "__doc__", None) or "").splitlines()
    keep = [ln for ln in lines if ln.strip() and ln.strip() != "Overloaded function."
            and not ln.lstrip().lstrip("0123456789. ").startswith(name + "(")]
    return "\n".join(keep).strip()


def test_every_public_class_function_method_and_property_has_a_docstring():
    missing = []
    for module in (robohop, robohop.sim):
        for name in dir(module):
            obj = getattr(module, name)
            if name.startswith("_") or inspect.ismodule(obj) or isinstance(obj, (int, str)):
                continue
            if not own_doc(obj, name):
                missing.append(f"{module.__name__}.{name}")
            if inspect.isclass(obj) and not issubclass(obj, BaseException):
                for member, value in vars(obj).items():
                    if member.startswith("_") and member != "__init__":
                        continue
                    if not own_doc(value, member):
                        missing.append(f"{module.__name__}.{name}.{member}")
    assert not missing, "no docstring: " + ", ".join(missing)
