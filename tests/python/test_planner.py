"""servotraj.planner: every planner has one shape, and write_verified writes only what verifies."""
import ast
import importlib
import inspect
from pathlib import Path

import numpy as np
import pytest

from servotraj import NoSolutionError
from servotraj.config import Schema
from servotraj.io import read_csv, read_json
from servotraj.planner import Plan, write_verified

#: Every planner module, by the name its summary.json records as ``planner``.
PLANNERS = ("belt", "mintime", "coop")

PACKAGE = Path(importlib.import_module("servotraj").__file__).parent


@pytest.fixture(scope="module")
def plans():
    """Each planner's plan on its defaults (coop's baselines included: its summary needs them)."""
    out = {}
    for name in PLANNERS:
        module = importlib.import_module(f"servotraj.{name}")
        out[name] = module.plan(module.SCHEMA.defaults())
    return out


@pytest.mark.parametrize("name", PLANNERS)
def test_every_planner_has_schema_and_plan_of_settings(name):
    module = importlib.import_module(f"servotraj.{name}")
    assert isinstance(module.SCHEMA, Schema)
    params = list(inspect.signature(module.plan).parameters.values())
    assert params and params[0].name == "settings"
    rest = [p for p in params[1:] if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    assert all(p.default is not inspect.Parameter.empty for p in rest), "plan(settings) must be enough"
    demo = importlib.import_module(f"servotraj.commands.{name}").demo  # the demo lives beside the command
    assert callable(demo)


@pytest.mark.parametrize("name", PLANNERS)
def test_every_plan_has_columns_summary_and_plots(name, plans, tmp_path):
    plan = plans[name]
    assert isinstance(plan, Plan)
    columns = plan.columns()
    assert columns and all(isinstance(v, np.ndarray) and v.ndim == 1 for v in columns.values())
    assert len({v.size for v in columns.values()}) == 1, "columns of one length"
    summary = plan.summary()
    assert summary["planner"] == name and "limits" in summary and summary["duration_s"] > 0
    files = plan.write_plots(tmp_path)
    assert files and all(Path(f).is_file() and Path(f).parent == tmp_path for f in files)


@pytest.mark.parametrize("name", PLANNERS)
def test_write_verified_writes_the_folder_with_its_checks(name, plans, tmp_path):
    plan = plans[name]
    summary = write_verified(tmp_path / name, plan, plots=False)
    written = read_json(tmp_path / name / "summary.json")
    assert written == summary and summary["verification"] and all(c["ok"] for c in summary["verification"])
    cols = read_csv(tmp_path / name / "trajectory.csv")
    assert list(cols) == list(plan.columns())
    extra = set(plan.extra_files()) if hasattr(plan, "extra_files") else set()
    assert {p.name for p in (tmp_path / name).iterdir()} == {"trajectory.csv", "summary.json"} | extra


class _Tampered:
    """A plan whose summary claims a tighter limit than its samples meet."""

    def __init__(self, plan, key, factor):
        self._plan, self._key, self._factor = plan, key, factor

    def columns(self):
        return self._plan.columns()

    def summary(self):
        s = dict(self._plan.summary())
        s["limits"] = dict(s["limits"], **{self._key: s["limits"][self._key] * self._factor})
        return s

    def write_plots(self, out_dir):
        raise AssertionError("a refused plan must not be plotted")


@pytest.mark.parametrize("name, key", [("belt", "amax"), ("mintime", "amax"), ("coop", "joint_accel_a")])
def test_write_verified_refuses_a_plan_that_fails_its_checks_and_writes_nothing(name, key, plans, tmp_path):
    out = tmp_path / "out"
    with pytest.raises(NoSolutionError, match="independent verification, nothing written: FAIL"):
        write_verified(out, _Tampered(plans[name], key, 0.5))
    assert not out.exists() and list(tmp_path.iterdir()) == []


def _imports(path: Path, module: str):
    """servotraj modules that ``path`` (module ``module``) imports anywhere, function bodies included."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("servotraj"):
                    yield a.name
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[:len(parts) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            if base.startswith("servotraj"):
                yield base
                for a in node.names:  # `from . import belt` names a module
                    yield f"{base}.{a.name}"


def test_no_import_circle_in_the_package():
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        name = ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)
        modules[name] = path
    graph = {m: {i for i in _imports(p, m) if i in modules and i != m} for m, p in modules.items()}
    # A package's __init__ runs before its modules; importing a module from it is not a circle.
    for m in graph:
        graph[m] = {i for i in graph[m] if not m.startswith(i + ".")}
    state, stack = {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == "open":
                pytest.fail("import circle: " + " -> ".join(stack[stack.index(n):] + [n]))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m)
