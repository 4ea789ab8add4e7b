"""Independent checks of a ``servotraj coop-sweep`` folder: its sweep.csv against itself and its summary.

A sweep writes no trajectory of its own (each cell's plans were verified as the sweep planned them,
and the row says so), so the folder is checked for what it states:

- sweep.csv has the sweep's columns and one row per cell, indexed 0, 1, ... in the grid's order
  (start points outermost, then base Y, then base X), with the base and start of each row on the
  summary's grid;
- every time is a finite number > 0; a verified row has a pair time, and a row that lacks a time
  or failed verification says why;
- best_single_s is the smaller of the single-arm times given, and speedup_vs_best_single is
  best_single_s / pair_s, recomputed from the row;
- the summary's counts (cells, planned, verified, pair_faster), its best speed-up, fastest pair and
  reference cell agree with the rows.

A folder whose rows hold no pair time at all is refused (nothing to verify).
"""
from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional

from ..errors import InputError
from . import Check, Report

#: sweep.csv's columns as the sweep documents them (kept here, not imported: the checks stand alone).
HEADER = ("index", "base_b_x_m", "base_b_y_m", "start_x_m", "start_y_m", "pair_s", "a_alone_s", "b_alone_s",
          "best_single_s", "speedup_vs_best_single", "verified", "reason")
_TIMES = ("pair_s", "a_alone_s", "b_alone_s", "best_single_s", "speedup_vs_best_single")
#: sweep.csv holds 12 significant digits: a ratio of two of them is good to about 1e-11.
_REL = 1e-9
_MAX_BYTES = 64 * 1024 * 1024


def _number(path: Path, line: int, key: str, text: str) -> Optional[float]:
    if text == "":
        return None
    try:
        x = float(text)
    except ValueError:
        raise InputError(f"{path}:{line}: {key} {text!r} is not a number") from None
    return x


def read_rows(path: Path) -> List[Dict[str, Any]]:
    """sweep.csv as rows of numbers (None for an empty field); InputError naming the file and line."""
    if not path.is_file():
        raise InputError(f"{path}: not found (a coop-sweep folder holds sweep.csv)")
    if path.stat().st_size > _MAX_BYTES:
        raise InputError(f"{path}: larger than {_MAX_BYTES} bytes")
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            header = tuple(next(reader, ()))
            if header != HEADER:
                raise InputError(f"{path}:1: expected the columns {','.join(HEADER)}")
            rows = []
            for line, rec in enumerate(reader, start=2):
                if len(rec) != len(HEADER):
                    raise InputError(f"{path}:{line}: {len(rec)} fields, expected {len(HEADER)}")
                row: Dict[str, Any] = dict(zip(HEADER, rec))
                for key in HEADER[:10]:
                    row[key] = _number(path, line, key, rec[HEADER.index(key)])
                if row["verified"] not in ("yes", "no"):
                    raise InputError(f"{path}:{line}: verified must be yes or no, got {row['verified']!r}")
                row["line"] = line
                rows.append(row)
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text file") from None
    except csv.Error as e:
        raise InputError(f"{path}: malformed CSV: {e}") from None
    return rows


def _close(a: Optional[float], b: Optional[float]) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return math.isfinite(a) and math.isfinite(b) and abs(a - b) <= _REL * max(abs(a), abs(b))


def _grid(summary: Mapping[str, Any]) -> List[tuple]:
    g = summary["grid"]
    xs, ys, starts = [float(v) for v in g["base_x_m"]], [float(v) for v in g["base_y_m"]], g["start_m"]
    return [(x, y, float(s[0]), float(s[1])) for s in starts for y in ys for x in xs]


def _rows_with(rows: List[Dict[str, Any]], what: str) -> Check:
    return Check(what, float(len(rows)), 0.0, not rows)


def checks_folder(folder: Path, summary: Mapping[str, Any]) -> List[Check]:
    """The checks of one coop-sweep folder (``summary``: its summary.json as parsed)."""
    path = folder / "sweep.csv"
    rows = read_rows(path)
    if not any(r["pair_s"] is not None for r in rows):
        raise InputError(f"{path}: no cell of the sweep has a pair plan: nothing to verify")
    out: List[Check] = []
    out.append(Check("rows of sweep.csv vs summary cells", float(len(rows)), float(summary["cells"]),
                     len(rows) == int(summary["cells"])))
    out.append(_rows_with([r for i, r in enumerate(rows) if r["index"] != i], "rows out of index order 0, 1, ..."))
    grid = _grid(summary)
    placed = [r for r, g in zip(rows, grid)
              if not all(_close(r[k], v) for k, v in zip(("base_b_x_m", "base_b_y_m", "start_x_m", "start_y_m"), g))]
    out.append(Check("grid points of the summary vs the rows' base and start", float(len(grid)), float(len(rows)),
                     len(grid) == len(rows) and not placed))
    out.append(_rows_with([r for r in rows if any(r[k] is not None and not (math.isfinite(r[k]) and r[k] > 0)
                                                  for k in _TIMES)], "rows with a time or speed-up not > 0"))
    out.append(_rows_with([r for r in rows if r["verified"] == "yes" and r["pair_s"] is None],
                          "verified rows without a pair time"))
    out.append(_rows_with([r for r in rows if r["reason"] == "" and (
        r["verified"] != "yes" or any(r[k] is None for k in ("pair_s", "a_alone_s", "b_alone_s")))],
        "rows missing a plan or failing verification that give no reason"))
    singles = {r["line"]: [t for t in (r["a_alone_s"], r["b_alone_s"]) if t is not None] for r in rows}
    out.append(_rows_with([r for r in rows if not _close(r["best_single_s"], min(singles[r["line"]], default=None))],
                          "rows whose best_single_s is not the smaller single-arm time"))
    out.append(_rows_with([r for r in rows if not _close(
        r["speedup_vs_best_single"],
        r["best_single_s"] / r["pair_s"] if r["pair_s"] and r["best_single_s"] is not None else None)],
        "rows whose speedup_vs_best_single is not best_single_s / pair_s, recomputed"))
    planned = [r for r in rows if r["pair_s"] is not None]
    faster = [r for r in planned if r["speedup_vs_best_single"] is not None and r["speedup_vs_best_single"] > 1]
    counts = {"planned": len(planned), "verified": sum(1 for r in rows if r["verified"] == "yes"),
              "pair_faster": len(faster)}
    bad = [k for k, v in counts.items() if summary[k] != v]
    out.append(Check(f"summary's counts vs the rows ({', '.join(bad) if bad else 'planned, verified, pair_faster'})",
                     float(len(bad)), 0.0, not bad))
    with_speedup = [r for r in planned if r["speedup_vs_best_single"] is not None]
    best = max(with_speedup, key=lambda r: (r["speedup_vs_best_single"], -r["index"]), default=None)
    fastest = min(planned, key=lambda r: (r["pair_s"], r["index"]), default=None)
    for name, row in (("best_speedup", best), ("fastest_pair", fastest)):
        stated = summary[name]
        ok = (row is None and stated is None) or (row is not None and isinstance(stated, Mapping) and all(
            _close(stated.get(k), row[k]) for k in ("base_b_x_m", "base_b_y_m", "start_x_m", "start_y_m", "pair_s",
                                                     "speedup_vs_best_single")))
        out.append(Check(f"summary's {name} is the rows' (recomputed)", 0.0 if ok else 1.0, 0.0, ok))
    ref = summary.get("reference")
    if isinstance(ref, Mapping):
        same = [r for r in rows if all(_close(ref.get(k), r[k]) for k in ("base_b_x_m", "base_b_y_m", "start_x_m",
                                                                            "start_y_m"))]
        if same:  # the reference placement is a cell of the grid: its figures are that row's
            ok = all(_close(ref.get(k), same[0][k]) for k in _TIMES)
            out.append(Check("summary's reference cell vs its row", 0.0 if ok else 1.0, 0.0, ok))
    return out


def verify_folder(folder: Path | str, summary: Mapping[str, Any]) -> Report:
    """Report on the coop-sweep folder ``folder`` whose summary.json is ``summary``."""
    folder = Path(folder)
    try:
        checks = checks_folder(folder, summary)
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as e:
        what = f"missing {e.args[0]!r}" if isinstance(e, KeyError) and e.args else f"{type(e).__name__}: {e}"
        raise InputError(f"{folder / 'summary.json'}: not a complete coop-sweep summary ({what})") from None
    return Report("coop_sweep", checks, limits_from="the sweep's own summary.json and sweep.csv")
