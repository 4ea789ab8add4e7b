"""The .pyi stub of the extension stays in step with the extension itself."""
import ast
from pathlib import Path

import servotraj
from servotraj import _core

STUB = Path(servotraj.__file__).with_name("_core.pyi")


def _stub_names():
    tree = ast.parse(STUB.read_text())
    names = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = node
    return names


def _public(obj):
    return {n for n in dir(obj) if not n.startswith("_")}


def test_every_extension_name_is_stubbed_and_every_stub_exists():
    stub = {n for n in _stub_names() if not n.startswith("_")}
    core = _public(_core)
    assert core - stub == set(), f"in _core but not in _core.pyi: {sorted(core - stub)}"
    assert stub - core == set(), f"in _core.pyi but not in _core: {sorted(stub - core)}"


def test_class_members_are_stubbed():
    stubs = _stub_names()
    missing = []
    for name, node in stubs.items():
        if not isinstance(node, ast.ClassDef) or issubclass(type(getattr(_core, name)), type(Exception)):
            continue
        if isinstance(getattr(_core, name), type) and issubclass(getattr(_core, name), BaseException):
            continue
        stubbed = {b.name for b in node.body if isinstance(b, (ast.FunctionDef, ast.ClassDef))}
        stubbed |= {b.target.id for b in node.body if isinstance(b, ast.AnnAssign) and isinstance(b.target, ast.Name)}
        real = {m for m in vars(getattr(_core, name)) if not m.startswith("_")}
        missing += [f"{name}.{m}" for m in sorted(real - stubbed)]
    assert missing == [], f"members without a stub: {missing}"


def test_every_public_name_has_a_docstring():
    undocumented = []
    for name in _public(_core):
        obj = getattr(_core, name)
        if callable(obj) and not (obj.__doc__ or "").strip():
            undocumented.append(name)
    assert undocumented == []


def test_package_reexports_core_with_all():
    assert set(_public(_core)) <= set(servotraj.__all__)
    for name in servotraj.__all__:
        assert hasattr(servotraj, name), name


def test_package_re_exports_exactly_the_extension_names():
    # The package's explicit list must follow the extension: a name bound in C++ and not listed
    # would be missing from `servotraj.*`, a listed name no longer bound would fail the import.
    assert set(servotraj.__all__) - {"__version__"} == _public(_core)
    assert all(getattr(servotraj, n) is getattr(_core, n) for n in _public(_core))
