"""Independent checks of a sampled plan, sharing no code with the planners.

Every planning command writes ``summary.json`` with a ``planner`` key ("belt", "mintime", "coop", "program")
and the ``limits`` it planned under. :func:`verify_dir` re-reads the written files and runs the
checks of ``servotraj.verify.<planner>``; the planning commands call :func:`verify_plan` on the
same data before they write anything.
"""
from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, List, Mapping, Optional

import numpy as np

from ..errors import InputError
from ..io import read_csv_chunks, read_plan

__all__ = ["Check", "Report", "verify_plan", "verify_chunks", "verify_dir", "PLANNERS", "STREAMED"]

#: Planners with a checker module ``servotraj.verify.<name>`` providing ``checks(columns, summary)``.
PLANNERS = ("belt", "mintime", "coop", "program", "coop_mintime")
#: Planners whose checker also takes the samples in pieces (``checks_streamed(chunks, summary)``):
#: their trajectory.csv is read a few MB at a time, up to io.MAX_STREAMED_PLAN_BYTES (the others'
#: whole, up to io.MAX_PLAN_BYTES).
STREAMED = ("program", "mintime")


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
    limits_from: str = "the plan's own summary.json"  #: where the bounds checked against came from

    @property
    def ok(self) -> bool:
        """True when every check held."""
        return all(c.ok for c in self.checks)

    def failures(self) -> List[Check]:
        """The checks that did not hold."""
        return [c for c in self.checks if not c.ok]

    def text(self) -> str:
        """The short report that ``servotraj verify`` prints."""
        head = (f"{self.planner}: {'verified' if self.ok else 'VIOLATES ITS LIMITS'} ({len(self.checks)} checks; "
                f"limits from {self.limits_from})")
        return "\n".join([head] + ["  " + c.line() for c in self.checks])


def _planner_of(summary: Any) -> str:
    """The planner a summary names; InputError when it is not an object naming one of PLANNERS."""
    if not isinstance(summary, Mapping):
        raise InputError("summary.json: expected a JSON object")
    planner = summary.get("planner")
    if planner not in PLANNERS:
        raise InputError(f"summary.json: planner must be one of {', '.join(PLANNERS)}, got {planner!r}")
    return planner


#: What a checker raises when it indexes a summary or trajectory that lacks what it needs.
_INCOMPLETE = (KeyError, TypeError, ValueError, IndexError, ZeroDivisionError, AttributeError, OverflowError)


def _incomplete(planner: str, e: Exception) -> InputError:
    """The one-line error for a plan whose checker hit ``e`` (one of _INCOMPLETE)."""
    what = f"missing {e.args[0]!r}" if isinstance(e, KeyError) and e.args else f"{type(e).__name__}: {e}"
    return InputError(f"summary.json/trajectory.csv: not a complete {planner} plan ({what})")


def verify_plan(columns: Mapping[str, np.ndarray], summary: Mapping[str, Any]) -> Report:
    """Check a plan given as its trajectory columns and its summary (with ``planner`` and ``limits``)."""
    planner = _planner_of(summary)
    module = importlib.import_module(f"servotraj.verify.{planner}")
    _require_fields(planner, module, columns, summary)
    try:
        # NaN or inf in a tampered file must fail its checks (within() never holds on NaN), not warn.
        with np.errstate(all="ignore"):
            return Report(planner, consistency_checks(planner, summary) + list(module.checks(columns, summary)))
    except _INCOMPLETE as e:
        raise _incomplete(planner, e) from None


def verify_chunks(chunks: Callable[[], Iterable[Mapping[str, np.ndarray]]], summary: Mapping[str, Any]) -> Report:
    """:func:`verify_plan` on samples that ``chunks()`` yields in pieces (dicts of columns; called once
    per pass the checker makes): the same checks and figures, in memory that does not grow with the
    samples. For the planners in STREAMED; any other gets its pieces joined."""
    planner = _planner_of(summary)
    if planner not in STREAMED:
        pieces = list(chunks())
        names = list(pieces[0]) if pieces else []
        return verify_plan({k: np.concatenate([np.asarray(p[k], float) for p in pieces]) for k in names}, summary)
    module = importlib.import_module(f"servotraj.verify.{planner}")
    first = next(iter(chunks()), None)
    _require_fields(planner, module, {} if first is None else first, summary)
    try:
        with np.errstate(all="ignore"):
            return Report(planner, consistency_checks(planner, summary) + list(module.checks_streamed(chunks, summary)))
    except _INCOMPLETE as e:
        raise _incomplete(planner, e) from None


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


def verify_dir(path: Path | str, machine: Optional[Path | str] = None) -> Report:
    """Re-check the plan written in folder ``path`` (trajectory.csv and summary.json), or the
    coop-sweep folder ``path`` (sweep.csv and summary.json: :mod:`servotraj.verify.coop_sweep`).

    A plan folder stands alone: its locus is read from the copy kept beside it (``source`` in
    summary.json), after checking that copy's SHA-256, not from where the locus was when planned.
    ``machine``: a TOML file in the planner's own settings format whose limits are checked instead
    of those the summary states (:func:`machine_limits`)."""
    sweep = _sweep_summary(Path(path))
    if sweep is not None:
        if machine is not None:
            raise InputError(f"{path}: a coop-sweep folder states no limits of its own to replace; leave out --config")
        from .coop_sweep import verify_folder

        return verify_folder(path, sweep)
    streamed = _streamed_summary(Path(path))
    if streamed is not None:
        # A whole program's (or a mintime plan's) samples: trajectory.csv read a few MB at a time
        # (twice: the corner check, or robot A's share of each step, needs a second pass), never whole.
        traj = Path(path) / "trajectory.csv"
        summary = standalone_summary(Path(path), streamed)
        if machine is not None:
            summary = machine_limits(summary, machine)
        spilled = importlib.import_module(f"servotraj.verify.{streamed['planner']}").SECOND_PASS
        with _SpilledCsv(traj, spilled) as chunks:
            report = verify_chunks(chunks, summary)
        if machine is not None:
            report.limits_from = str(machine)
        return report
    summary, columns = read_plan(path)
    summary = standalone_summary(Path(path), summary)
    if machine is None:
        return verify_plan(columns, summary)
    summary = machine_limits(summary, machine)
    report = verify_plan(columns, summary)
    report.limits_from = str(machine)
    return report


class _SpilledCsv:
    """trajectory.csv's pieces for a checker's passes: the first whole pass parses the text and keeps
    the columns ``spilled`` (what the later passes read: the checker's SECOND_PASS) in a temporary
    binary file, which the later passes read back instead of parsing the text again (a few MB at a
    time; the file is removed on exit)."""

    ROWS = 1 << 17  #: rows per piece read back

    def __init__(self, path: Path, spilled: Iterable[str] = ("xc", "yc")):
        import tempfile

        self.path = path
        self.SPILLED = tuple(spilled)
        self._spill = tempfile.TemporaryFile(prefix="servotraj-verify-")
        self._complete = False

    def __enter__(self) -> "_SpilledCsv":
        return self

    def __exit__(self, *exc: Any) -> None:
        self._spill.close()

    def __call__(self) -> Iterable[Mapping[str, np.ndarray]]:
        return self._read_back() if self._complete else self._parse()

    def _parse(self):
        self._spill.seek(0)
        self._spill.truncate()
        for chunk in read_csv_chunks(self.path):
            if all(k in chunk for k in self.SPILLED):
                self._spill.write(np.column_stack([chunk[k] for k in self.SPILLED]).tobytes())
            yield chunk
        self._complete = True

    def _read_back(self):
        self._spill.seek(0)
        width = len(self.SPILLED)
        while True:
            data = np.fromfile(self._spill, dtype=np.float64, count=self.ROWS * width)
            if not data.size:
                return
            rows = data.reshape(-1, width)
            yield {k: rows[:, i] for i, k in enumerate(self.SPILLED)}


def _streamed_summary(folder: Path) -> Optional[Mapping[str, Any]]:
    """The summary of a plan folder whose planner's checks take the samples in pieces (STREAMED),
    None for any other folder (read whole, by read_plan, with its messages)."""
    from ..io import read_json

    summary_path, traj_path = folder / "summary.json", folder / "trajectory.csv"
    if not summary_path.is_file() or not traj_path.is_file():
        return None
    try:
        summary = read_json(summary_path)
    except (ValueError, UnicodeDecodeError) as e:
        raise InputError(f"{summary_path}: not valid JSON: {e}") from None
    return summary if isinstance(summary, Mapping) and summary.get("planner") in STREAMED else None


def _sweep_summary(folder: Path) -> Optional[Mapping[str, Any]]:
    """The summary of a ``servotraj coop-sweep`` folder (planner "coop_sweep"), None for any other folder."""
    from ..io import read_json

    path = folder / "summary.json"
    if not path.is_file() or (folder / "trajectory.csv").is_file():
        return None
    try:
        summary = read_json(path)
    except (ValueError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: not valid JSON: {e}") from None
    return summary if isinstance(summary, Mapping) and summary.get("planner") == "coop_sweep" else None


def _same(a: Any, b: Any) -> bool:
    if a is None or b is None or isinstance(a, bool) or isinstance(b, bool):
        return a == b
    try:
        return bool(np.allclose(np.asarray(a, float), np.asarray(b, float), rtol=1e-12, atol=0))
    except (TypeError, ValueError):
        return a == b


def consistency_checks(planner: str, summary: Mapping[str, Any]) -> List[Check]:
    """Checks that the limits a summary states agree with the inputs it records elsewhere (so that
    raising one ``limits.*`` entry alone is caught): one Check per disagreeing pair, or one that holds."""
    lim = summary.get("limits", {})
    pairs: List[tuple] = []
    if planner == "belt" and isinstance(summary.get("params"), Mapping):
        p = summary["params"]
        pairs = [("vmax", lim.get("vmax"), p.get("vmax")), ("amax", lim.get("amax"), p.get("amax")),
                 ("sample_time", lim.get("sample_time"), p.get("sample_time"))]
    elif planner == "mintime":
        pairs = [("amax", lim.get("amax"), summary.get("amax")),
                 ("sample_time_s", lim.get("sample_time_s"), summary.get("sample_time_s")),
                 ("robots", lim.get("robots"), summary.get("robots")),
                 ("curvature_speed_cap", lim.get("curvature_speed_cap"), summary.get("speed_cap")),
                 ("chord_tolerance_m", lim.get("chord_tolerance_m"), summary.get("chord_tolerance_m"))]
    elif planner == "coop" and isinstance(summary.get("robots"), Mapping):
        r = summary["robots"]
        for k in ("a", "b"):
            f = r.get(k, {}).get("joint_accel_limit") if isinstance(r.get(k), Mapping) else None
            if f is not None:
                pairs += [(f"joint_accel_{k}", lim.get(f"joint_accel_{k}"), 3 * float(f)),
                          (f"knot_accel_{k}", lim.get(f"knot_accel_{k}"), f)]
    bad = [name for name, a, b in pairs if not _same(a, b)]
    return [Check(f"summary's limits agree with its inputs ({', '.join(bad) if bad else 'all'})",
                  float(len(bad)), 0.0, not bad)]


def machine_limits(summary: Mapping[str, Any], machine: Path | str) -> Mapping[str, Any]:
    """``summary`` with its limits replaced by those of ``machine`` (a TOML file in the format of the
    planner that wrote the plan): belt: [move] vmax and amax bound the command u; mintime: amax;
    coop: each [robot_*] joint_accel_limit f (3 f on the samples). Unset keys keep their defaults."""
    import copy

    planner = summary.get("planner")
    if planner not in PLANNERS:
        raise InputError(f"summary.json: planner must be one of {', '.join(PLANNERS)}, got {planner!r}")
    schema = importlib.import_module(f"servotraj.{planner}").SCHEMA
    settings = schema.load(machine)
    out = copy.deepcopy(dict(summary))
    lim = out.setdefault("limits", {})
    if not isinstance(lim, dict):
        raise InputError("summary.json: 'limits' must be a JSON object")
    if planner == "belt":
        lim.update(u_vmax=settings["move"]["vmax"], u_amax=settings["move"]["amax"], u_within_limits=True,
                   u_jerk=settings["move"]["jerk"] or None)
    elif planner == "mintime":
        lim["amax"] = settings[""]["amax"]
        out["amax"] = settings[""]["amax"]
    else:
        for k in ("a", "b"):
            f = settings[f"robot_{k}"]["joint_accel_limit"]
            lim[f"joint_accel_{k}"], lim[f"knot_accel_{k}"] = 3 * f, f
            if isinstance(out.get("robots"), dict) and isinstance(out["robots"].get(k), dict):
                out["robots"][k]["joint_accel_limit"] = f
    return out


def standalone_summary(folder: Path, summary: Any) -> Any:
    """``summary`` with every mention of its locus file replaced by the copy in ``folder``, once the
    copy's hash matches the one recorded. A plan from before copies were kept is returned as is."""
    from ..io import _LOCUS_FIELDS, file_sha256

    if not isinstance(summary, Mapping) or "source" not in summary:
        return summary
    source = summary["source"]
    if not (isinstance(source, Mapping) and all(isinstance(source.get(k), str) for k in ("locus", "copy", "sha256"))
            and "/" not in source["copy"] and source["copy"] not in ("", ".", "..")):
        raise InputError("summary.json: 'source' must name the locus, its copy in the folder and its sha256")
    copy = folder / source["copy"]
    if not copy.is_file():
        raise InputError(f"{copy}: the plan's copy of its locus is missing (the folder does not stand alone)")
    if file_sha256(copy) != source["sha256"]:
        raise InputError(f"{copy}: the plan's copy of its locus has changed since planning (its sha256 differs "
                         f"from summary.json's)")
    out = dict(summary)
    for table, key in _LOCUS_FIELDS:
        node = out.get(table)
        if isinstance(node, Mapping) and node.get(key) == source["locus"]:
            out[table] = dict(node, **{key: str(copy.resolve())})
    return out
