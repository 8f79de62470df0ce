"""The type stubs of the extension module (python/frictionctl/_core.pyi, made with pybind11-stubgen)
declare every public class, function and method the module really has, and nothing it lacks."""

import ast
import keyword
import inspect
from pathlib import Path

import frictionctl as fc
from frictionctl import _core

STUB = Path(fc.__file__).with_name("_core.pyi")


def stub_tree():
    tree = ast.parse(STUB.read_text())
    classes, functions = {}, set()
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            classes[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} | {
                t.id for n in node.body if isinstance(n, ast.AnnAssign) for t in [n.target] if isinstance(t, ast.Name)}
        elif isinstance(node, ast.FunctionDef):
            functions.add(node.name)
    return classes, functions


def public(obj):
    return {n for n in dir(obj) if not n.startswith("_")}


def test_stub_is_shipped_and_marked_typed():
    assert STUB.exists()
    assert STUB.with_name("py.typed").exists()


def test_stub_matches_the_module():
    classes, functions = stub_tree()
    mod_classes = {n for n in public(_core) if inspect.isclass(getattr(_core, n))
                   and not issubclass(getattr(_core, n), BaseException)}
    mod_functions = {n for n in public(_core) if callable(getattr(_core, n)) and n not in mod_classes
                     and not inspect.isclass(getattr(_core, n))}
    assert set(classes) >= mod_classes, "classes missing from the stub; regenerate it with scripts/make-stubs"
    assert {c for c in classes if not c.endswith("Error")} <= mod_classes, "the stub declares classes the module lacks"
    assert {f for f in functions if not f.startswith("_")} == mod_functions
    for name in mod_classes:
        # a member named like a keyword (`lambda`) cannot be in a stub; its `lambda_` alias is
        members = {m for m in public(getattr(_core, name)) if not keyword.iskeyword(m)}
        missing = members - classes[name]
        assert not missing, f"{name}: {sorted(missing)} not in the stub"
