"""Independent checks of a sampled plan, sharing no code with the planners.

Every planning command writes ``summary.json`` with a ``planner`` key ("belt", "mintime", "coop")
and the ``limits`` it planned under. :func:`verify_dir` re-reads the written files and runs the
checks of ``servotraj.verify.<planner>``; the planning commands call :func:`verify_plan` on the
same data before they write anything.
"""
from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, List, Mapping

import numpy as np

from ..errors import InputError
from ..io import read_plan

__all__ = ["Check", "Report", "verify_plan", "verify_dir", "PLANNERS"]

#: Planners with a checker module ``servotraj.verify.<name>`` providing ``checks(columns, summary)``.
PLANNERS = ("belt", "mintime", "coop", "coop_mintime")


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
    _require_fields(planner, module, columns, summary)
    try:
        # NaN or inf in a tampered file must fail its checks (within() never holds on NaN), not warn.
        with np.errstate(all="ignore"):
            return Report(planner, list(module.checks(columns, summary)))
    except (KeyError, TypeError, ValueError, IndexError, ZeroDivisionError, AttributeError, OverflowError) as e:
        # A checker indexing a summary or trajectory that lacks what it needs: say so in one line.
        what = f"missing {e.args[0]!r}" if isinstance(e, KeyError) and e.args else f"{type(e).__name__}: {e}"
        raise InputError(f"summary.json/trajectory.csv: not a complete {planner} plan ({what})") from None


def _require_fields(planner: str, module: Any, columns: Mapping[str, np.ndarray], summary: Mapping[str, Any]) -> None:
    """Refuse, naming the field, a plan whose limits or columns a checker could not use.

    A checker module may declare ``COLUMNS`` (trajectory columns it reads), ``POSITIVE_LIMITS`` and
    ``FINITE_LIMITS`` (numbers in ``summary["limits"]`` that must be finite, and > 0).
    """
    limits = summary.get("limits")
    if not isinstance(limits, Mapping):
        raise InputError(f"summary.json: 'limits' must be a JSON object, got {type(limits).__name__}")
    for name in getattr(module, "COLUMNS", ()):
        if name not in columns:
            raise InputError(f"trajectory.csv: no column {name!r} (a {planner} plan has {', '.join(module.COLUMNS)})")
        if np.asarray(columns[name]).size == 0:
            raise InputError(f"trajectory.csv: column {name!r} is empty")
    positive = tuple(getattr(module, "POSITIVE_LIMITS", ()))
    for name in positive + tuple(getattr(module, "FINITE_LIMITS", ())):
        if name not in limits:
            raise InputError(f"cannot verify this {planner} plan: summary.json lacks limits.{name}")
        value = limits[name]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(f"summary.json: limits.{name} must be a finite number, got {value!r}")
        if name in positive and not value > 0:
            raise InputError(f"summary.json: limits.{name} must be > 0, got {value!r}")


def verify_dir(path: Path | str) -> Report:
    """Re-check the plan written in folder ``path`` (trajectory.csv and summary.json)."""
    summary, columns = read_plan(path)
    return verify_plan(columns, summary)
