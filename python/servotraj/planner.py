"""The one shape every planner has, and the one way a plan reaches the disk.

A planner module (``servotraj.belt``, ``servotraj.mintime``, ``servotraj.coop``, ...) exposes
``SCHEMA`` (a :class:`servotraj.config.Schema`) and ``plan(settings) -> Plan``. A :class:`Plan`
gives its samples (:meth:`Plan.columns`, the columns of trajectory.csv in order), its summary
(:meth:`Plan.summary`, what summary.json holds, with ``planner`` and the ``limits`` to re-check)
and its figures (:meth:`Plan.write_plots`). :func:`write_verified` checks a plan with code that
shares nothing with the planners (:mod:`servotraj.verify`) and only then writes it, whole.

Optional members a plan may declare:

- ``extra_files() -> Dict[str, Callable[[Path], None]]``: more files of the plan folder, by name,
  each written by its callable into the given path (e.g. coop's knots.csv);
- ``csv_precision`` (int): significant digits of trajectory.csv (default 12);
- ``column_chunks() -> Iterator[Dict[str, np.ndarray]]`` (with ``COLUMNS``, the names in file
  order): the columns a piece at a time, for a plan too long to hold whole (a program's). Then
  :func:`write_verified` verifies and writes trajectory.csv piece by piece and never calls
  ``columns()``.

Nothing here assumes one motion per plan: a plan of many blocks (a whole program of contours,
rapids and dwells) is a Plan whose columns hold every sample of every block in time order.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, Dict, List, Protocol, Union, runtime_checkable

import numpy as np

from .errors import NoSolutionError
from .io import CsvWriter, atomic_output, jsonable, write_csv, write_json

__all__ = ["Plan", "write_verified", "verify", "DEFAULT_CSV_PRECISION"]

#: Significant digits of trajectory.csv unless a plan declares ``csv_precision``.
DEFAULT_CSV_PRECISION = 12


@runtime_checkable
class Plan(Protocol):
    """What every planner's ``plan(settings)`` returns."""

    def columns(self) -> Dict[str, np.ndarray]:
        """The trajectory.csv columns, in file order (SI units, names with the unit where it helps)."""
        ...

    def summary(self) -> Dict[str, Any]:
        """What summary.json holds: ``planner``, the figures, and the ``limits`` the samples must meet."""
        ...

    def write_plots(self, out_dir: Path) -> List[Path]:
        """Write the plan's figures into ``out_dir``; returns the files written."""
        ...


def verify(plan: Plan):
    """The independent checks of ``plan``: (columns, summary, :class:`servotraj.verify.Report`)."""
    from .verify import verify_plan

    columns = plan.columns()
    summary = jsonable(plan.summary())
    return columns, summary, verify_plan(columns, summary)


def write_verified(out_dir: Union[Path, str], plan: Plan, *, plots: bool = True) -> Dict[str, Any]:
    """Verify ``plan`` independently, then write DIR in one atomic step: trajectory.csv, summary.json
    (with the checks it passed under ``verification``), any files of ``plan.extra_files()`` and,
    when ``plots``, the figures. Returns the summary written.

    Raises NoSolutionError naming the failed checks, and writes nothing then."""
    if hasattr(plan, "column_chunks"):
        return _write_streamed(out_dir, plan, plots)
    columns, summary, report = verify(plan)
    _passed(summary, report)
    precision = int(getattr(plan, "csv_precision", DEFAULT_CSV_PRECISION))
    with atomic_output(out_dir) as stage:
        write_csv(stage / "trajectory.csv", list(columns), list(columns.values()), precision=precision)
        _write_rest(stage, plan, summary, plots)
    return summary


def _passed(summary: Dict[str, Any], report: Any) -> None:
    """Record the checks ``report`` passed in ``summary``; NoSolutionError naming the failures."""
    if not report.ok:
        failed = "; ".join(c.line() for c in report.failures())
        raise NoSolutionError(f"the plan fails its independent verification, nothing written: {failed}")
    summary["verification"] = [dict(c.__dict__) for c in report.checks]


def _write_rest(stage: Path, plan: Any, summary: Dict[str, Any], plots: bool) -> None:
    """Everything of a plan folder but trajectory.csv: summary.json, the plan's extra files, the plots."""
    extra: Dict[str, Callable[[Path], None]] = plan.extra_files() if hasattr(plan, "extra_files") else {}
    write_json(stage / "summary.json", summary)
    for name, write in extra.items():
        write(stage / name)
    if plots:
        plan.write_plots(stage)


def _write_streamed(out_dir: Union[Path, str], plan: Any, plots: bool) -> Dict[str, Any]:
    """write_verified for a plan that gives its columns a piece at a time (``column_chunks``): the
    same checks and files, in memory that does not grow with its samples. trajectory.csv is written
    into the staging folder, which becomes DIR only once everything is written."""
    from .verify import verify_chunks

    summary = jsonable(plan.summary())
    _passed(summary, verify_chunks(plan.column_chunks, summary))
    precision = int(getattr(plan, "csv_precision", DEFAULT_CSV_PRECISION))
    header = list(plan.COLUMNS)
    with atomic_output(out_dir) as stage:
        with CsvWriter(stage / "trajectory.csv", header, precision=precision) as csv:
            for chunk in plan.column_chunks():
                csv.write([chunk[name] for name in header])
        _write_rest(stage, plan, summary, plots)
    return summary
