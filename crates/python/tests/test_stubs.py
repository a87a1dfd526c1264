"""The type stubs name what the module has: every public function, class
and attribute, and nothing it lacks."""

import ast
import pathlib

import quell

STUB = pathlib.Path(quell.__file__).with_name("__init__.pyi")
# Names that exist only for typing.
TYPING_ONLY = {"ArrayLike", "Placement", "Config", "Strategy"}


def stub_tree():
    return ast.parse(STUB.read_text())


def test_the_package_ships_stubs_and_py_typed():
    assert STUB.exists() and STUB.with_name("py.typed").exists()


def test_top_level_names_match():
    names = set()
    for node in stub_tree().body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets)
    assert names - TYPING_ONLY == set(quell.__all__)


def test_class_members_match():
    for node in stub_tree().body:
        if not isinstance(node, ast.ClassDef) or node.name in TYPING_ONLY:
            continue
        cls = getattr(quell, node.name)
        for item in node.body:
            name = getattr(item, "name", None) or getattr(getattr(item, "target", None), "id", None)
            if name and name != "__init__" and not issubclass(cls, BaseException):
                assert hasattr(cls, name), f"{node.name}.{name} is in the stubs only"
