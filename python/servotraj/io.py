"""Output files: written whole or not at all.

Every planning command writes into a temporary folder beside DIR and moves the files into DIR only
once the plan has been verified, so a failed run leaves nothing half-written behind.
"""
from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import tempfile
import warnings
from pathlib import Path
from typing import Any, Dict, Iterator, Mapping, Sequence, Tuple

import numpy as np

from .errors import InputError

__all__ = ["atomic_output", "write_csv", "read_csv", "write_json", "read_json", "jsonable", "read_plan"]


@contextlib.contextmanager
def atomic_output(out_dir: Path | str) -> Iterator[Path]:
    """Yield a staging folder; on success its files replace those of the same name in ``out_dir``."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    parent = out.resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=parent))
    except OSError as e:
        raise InputError(f"--out {out}: cannot write there: {e.strerror or e}") from None
    try:
        yield stage
        out.mkdir(parents=True, exist_ok=True)
        for item in sorted(stage.iterdir()):
            target = out / item.name
            if target.is_dir() and not target.is_symlink():
                shutil.rmtree(target)
            os.replace(item, target)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def write_csv(path: Path | str, header: Sequence[str], columns: Sequence[Any], precision: int = 12) -> None:
    """Write equal-length columns under ``header`` as CSV with ``precision`` significant digits."""
    data = np.column_stack([np.asarray(c, dtype=float).reshape(-1) for c in columns])
    if data.shape[1] != len(header):
        raise ValueError(f"{len(header)} header names for {data.shape[1]} columns")
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt=f"%.{precision}g")


def read_csv(path: Path | str) -> dict:
    """Read a CSV written by :func:`write_csv` into a dict of column name -> numpy array.

    Raises ValueError for an empty file, a missing header, no data rows or ragged rows.
    """
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip().split(",")
        rows = [line for line in f if line.strip()]
    if not header or not all(name.strip() for name in header):
        raise ValueError("no header line")
    if not rows:
        raise ValueError("no data rows")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        data = np.loadtxt(rows, delimiter=",", ndmin=2)
    if data.shape[1] != len(header):
        raise ValueError(f"{len(header)} header names for {data.shape[1]} columns")
    return {name: data[:, i] for i, name in enumerate(header)}


def jsonable(value: Any) -> Any:
    """Convert numpy scalars and arrays to JSON types; non-finite floats become None."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    return value


def write_json(path: Path | str, data: Mapping[str, Any]) -> None:
    """Write ``data`` as indented JSON, strict (no NaN)."""
    with open(path, "w", encoding="utf-8") as f:
        json.dump(jsonable(data), f, indent=2, allow_nan=False)
        f.write("\n")


def read_json(path: Path | str) -> Any:
    """Read a JSON file."""
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def read_plan(plan_dir: Path | str) -> Tuple[Any, Dict[str, np.ndarray]]:
    """Read a plan folder back: (summary.json as parsed, trajectory.csv as columns).

    Every way a folder can fail to be a plan is an InputError naming the file.
    """
    plan_dir = Path(plan_dir)
    summary_path, traj_path = plan_dir / "summary.json", plan_dir / "trajectory.csv"
    for p in (summary_path, traj_path):
        if not p.is_file():
            raise InputError(f"{p}: not found (is {plan_dir} a plan folder?)")
    try:
        summary = read_json(summary_path)
    except (ValueError, UnicodeDecodeError) as e:
        raise InputError(f"{summary_path}: not valid JSON: {e}") from None
    try:
        columns = read_csv(traj_path)
    except (ValueError, UnicodeDecodeError, UserWarning) as e:
        raise InputError(f"{traj_path}: not a servotraj trajectory: {e}") from None
    return summary, columns
