"""Independent checks of a sampled plan, sharing no code with the planners.

Every planning command writes ``summary.json`` with a ``planner`` key ("belt", "mintime", "coop")
and the ``limits`` it planned under. :func:`verify_dir` re-reads the written files and runs the
checks of ``servotraj.verify.<planner>``; the planning commands call :func:`verify_plan` on the
same data before they write anything.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping

import numpy as np

from ..errors import InputError
from ..io import read_csv, read_json

__all__ = ["Check", "Report", "verify_plan", "verify_dir", "PLANNERS"]

#: Planners with a checker module ``servotraj.verify.<name>`` providing ``checks(columns, summary)``.
PLANNERS = ("belt", "mintime", "coop")


@dataclass
class Check:
    """One verified property: its name, the measured value, the bound, and whether it held."""

    name: str  #: what was checked, e.g. "max |ax| of robot A"
    value: float  #: the measured figure
    bound: float  #: the limit it must not exceed
    ok: bool  #: value within bound

    def line(self) -> str:
        """One line for the report."""
        return f"{'ok  ' if self.ok else 'FAIL'} {self.name}: {self.value:.6g} (bound {self.bound:.6g})"


def within(name: str, value: float, bound: float) -> Check:
    """A Check that holds when value <= bound (NaN never holds)."""
    value = float(value)
    return Check(name, value, float(bound), bool(np.isfinite(value) and value <= bound))


@dataclass
class Report:
    """All checks of one plan."""

    planner: str  #: which planner wrote the plan
    checks: List[Check] = field(default_factory=list)  #: in the order they ran

    @property
    def ok(self) -> bool:
        """True when every check held."""
        return all(c.ok for c in self.checks)

    def failures(self) -> List[Check]:
        """The checks that did not hold."""
        return [c for c in self.checks if not c.ok]

    def text(self) -> str:
        """The short report that ``servotraj verify`` prints."""
        head = f"{self.planner}: {'verified' if self.ok else 'VIOLATES ITS LIMITS'} ({len(self.checks)} checks)"
        return "\n".join([head] + ["  " + c.line() for c in self.checks])


def verify_plan(columns: Mapping[str, np.ndarray], summary: Mapping[str, Any]) -> Report:
    """Check a plan given as its trajectory columns and its summary (with ``planner`` and ``limits``)."""
    if not isinstance(summary, Mapping):
        raise InputError("summary.json: expected a JSON object")
    planner = summary.get("planner")
    if planner not in PLANNERS:
        raise InputError(f"summary.json: planner must be one of {', '.join(PLANNERS)}, got {planner!r}")
    module = importlib.import_module(f"servotraj.verify.{planner}")
    return Report(planner, list(module.checks(columns, summary)))


def verify_dir(path: Path | str) -> Report:
    """Re-check the plan written in folder ``path`` (trajectory.csv and summary.json)."""
    path = Path(path)
    summary_path, traj_path = path / "summary.json", path / "trajectory.csv"
    for p in (summary_path, traj_path):
        if not p.is_file():
            raise InputError(f"{p}: not found (is {path} a plan folder?)")
    try:
        summary = read_json(summary_path)
    except ValueError as e:
        raise InputError(f"{summary_path}: not valid JSON: {e}") from None
    try:
        columns: Dict[str, np.ndarray] = read_csv(traj_path)
    except (ValueError, UnicodeDecodeError, UserWarning) as e:
        raise InputError(f"{traj_path}: not a servotraj trajectory: {e}") from None
    return verify_plan(columns, summary)
