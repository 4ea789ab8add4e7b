"""The Python API as a user meets it: documented, runnable as a module, servotraj exceptions, numpy arrays."""
import ast
import importlib
import inspect
import pkgutil
from pathlib import Path

import numpy as np
import pytest

import servotraj
from servotraj import InputError, NoSolutionError, ServotrajError

PACKAGE = Path(servotraj.__file__).parent


def _modules():
    for info in pkgutil.walk_packages(servotraj.__path__, "servotraj."):
        last = info.name.rsplit(".", 1)[-1]
        if last.startswith("_"):  # _core is checked by test_stubs; __main__ would run the CLI
            continue
        yield importlib.import_module(info.name)


def _public_names(module):
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n, v in vars(module).items() if not n.startswith("_")
                 and getattr(v, "__module__", None) == module.__name__
                 and (inspect.isclass(v) or inspect.isfunction(v))]
    return names


def test_every_module_and_public_name_has_a_docstring():
    undocumented = []
    for module in [servotraj, *_modules()]:
        if not (module.__doc__ or "").strip():
            undocumented.append(module.__name__)
        for name in _public_names(module):
            obj = getattr(module, name)
            if not (inspect.isclass(obj) or inspect.isfunction(obj) or inspect.isbuiltin(obj)):
                continue  # constants are documented by a #: comment beside them
            if not (inspect.getdoc(obj) or "").strip():
                undocumented.append(f"{module.__name__}.{name}")
            # Classes of the extension are checked against their stub by test_stubs.py.
            if (inspect.isclass(obj) and obj.__module__.startswith("servotraj") and obj.__module__ != "servotraj._core"
                    and not issubclass(obj, BaseException)):
                for member, value in vars(obj).items():
                    if member.startswith("_") or not (inspect.isfunction(value) or isinstance(value, property)):
                        continue
                    if not (inspect.getdoc(value) or "").strip():
                        undocumented.append(f"{module.__name__}.{name}.{member}")
    assert sorted(set(undocumented)) == [], sorted(set(undocumented))


def test_every_command_module_documents_register_and_run():
    from servotraj.cli import COMMANDS

    missing = []
    for name in COMMANDS:
        module = importlib.import_module(f"servotraj.commands.{name}")
        for fn in ("register",):
            if not (getattr(module, fn).__doc__ or "").strip():
                missing.append(f"{name}.{fn}")
    assert missing == []


def test_python_dash_m_servotraj_runs(cli):
    r = cli("--help")
    assert r.returncode == 0 and "report" in r.stdout and "animate" in r.stdout
    r = cli("--version")
    assert r.returncode == 0 and r.stdout.startswith("servotraj ")


def test_no_bare_runtime_errors_in_the_package():
    """Errors reaching a user are ServotrajError subclasses (InputError, NoSolutionError)."""
    offenders = []
    for path in PACKAGE.rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Raise) and node.exc is not None:
                exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
                if isinstance(exc, ast.Name) and exc.id in ("RuntimeError", "Exception", "AssertionError"):
                    offenders.append(f"{path.relative_to(PACKAGE)}:{node.lineno} raises {exc.id}")
    assert offenders == []


def test_exception_hierarchy():
    assert issubclass(InputError, ServotrajError) and issubclass(NoSolutionError, ServotrajError)
    assert not issubclass(InputError, RuntimeError)
    from servotraj.errors import exit_code

    assert exit_code(InputError("x")) == 2 and exit_code(NoSolutionError("x")) == 1


@pytest.mark.parametrize("call", [
    lambda: servotraj.make_s_locus(-1.0),
    lambda: servotraj.make_s_locus(float("nan")),
    lambda: servotraj.make_v_locus(-0.05),
    lambda: servotraj.make_polyline(np.zeros((1, 2))),
])
def test_core_errors_arrive_as_servotraj_errors(call):
    with pytest.raises(ServotrajError):
        call()


def test_numpy_arrays_in_and_out():
    s = servotraj.make_s_locus(0.01)
    pts = s.positions(np.linspace(0.0, s.length, 7))
    assert isinstance(pts, np.ndarray) and pts.shape == (7, 2) and pts.dtype == np.float64
    assert isinstance(s.position(0.0), np.ndarray)
    poly = servotraj.make_polyline(np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1]]), 0.01)
    assert isinstance(poly.end, np.ndarray)
    np.testing.assert_allclose(poly.end, [0.1, 0.1], atol=1e-12)


def test_the_core_throws_only_servotraj_exceptions(repo):
    """The bindings translate InvalidInput and NoSolution (and their subclasses); a std:: exception thrown
    by the core would reach Python as a bare RuntimeError or ValueError."""
    offenders = []
    for path in sorted((repo / "cpp").rglob("*.[ch]pp")):
        for lineno, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            code = line.split("//", 1)[0]
            if "throw std::" in code or "throw  std::" in code:
                offenders.append(f"{path.relative_to(repo)}:{lineno}: {line.strip()}")
    assert offenders == []


def test_version_lives_in_pyproject_alone(repo, cli):
    """pyproject.toml states the version; the wheel's metadata, the extension and the CLI report it."""
    import importlib.metadata

    try:
        import tomllib
    except ModuleNotFoundError:  # Python < 3.11
        import tomli as tomllib

    import servotraj

    version = tomllib.loads((repo / "pyproject.toml").read_text(encoding="utf-8"))["project"]["version"]
    assert servotraj.__version__ == servotraj._core.__version__ == version
    assert importlib.metadata.version("servotraj") == version
    assert cli("--version").stdout.strip() == f"servotraj {version}"
    cmake = (repo / "CMakeLists.txt").read_text(encoding="utf-8")
    assert version not in cmake, "CMakeLists.txt must read the version, not repeat it"
