"""The command users run, end to end, and its file I/O: ``servotraj program FILE --out D --no-plots``
and ``servotraj verify D`` on the size test (cncjs_tball-pocket.gcode), each in a fresh child process
(CPU and wall time, peak RSS), then the plan folder's reading and writing against the general paths
they replace, measured in this same run on the files just written:

- trajectory.csv read by io.read_csv_chunks (the core parser) / by its general path (np.loadtxt on
  the split lines, what it falls back to for any text the writer does not write);
- summary.json written by io.write_json / by json.dump(indent=2) of the same jsonable value.

    .venv/bin/python bench/cli.py [--file FILE.gcode]

:func:`run` is ``make bench``'s part (bench/run.py). Ratios are speed-ups (anchor / servotraj).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Dict, List, Tuple

import numpy as np

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:  # bench/common.py
    sys.path.insert(0, str(HERE))

FOLDER = Path(__file__).resolve().parents[1].parent / "shared" / "realworld" / "gcode"
SIZE_TEST = "cncjs_tball-pocket.gcode"
SECTION = "cli"


def _child(args: List[str]) -> Dict[str, float]:
    """Wall, CPU (user + system) and peak RSS (MB) of ``python -m servotraj ARGS`` in a fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "servotraj", *args], capture_output=True, text=True)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise RuntimeError(f"servotraj {' '.join(args)}: exit {done.returncode}: {done.stderr.strip()[-300:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu, "rss_mb": after.ru_maxrss / 1024}


def _cpu(fn) -> float:
    t = time.process_time()
    fn()
    return time.process_time() - t


def _read(path: Path) -> Tuple[int, str]:
    """The rows read_csv_chunks gives, and a digest of every value's bits, in order."""
    from servotraj import io

    rows, digest = 0, hashlib.sha256()
    for chunk in io.read_csv_chunks(path):
        for column in chunk.values():
            digest.update(np.ascontiguousarray(column, dtype=np.float64).tobytes())
        rows += next(iter(chunk.values())).size
    return rows, digest.hexdigest()


def _read_general(path: Path) -> Tuple[int, str]:
    """:func:`_read` with the core parser turned off: the np.loadtxt path, same pieces."""
    from servotraj import io

    saved = io._fast_rows
    io._fast_rows = lambda text, columns: None
    try:
        return _read(path)
    finally:
        io._fast_rows = saved


def measure(path: Path, tmp: Path) -> Dict[str, Any]:
    """Every figure of :func:`run` for one program."""
    from servotraj import io

    out = tmp / "plan"
    r: Dict[str, Any] = {"program": _child(["program", str(path), "--out", str(out), "--force", "--quiet",
                                            "--no-plots"])}
    r["verify"] = _child(["verify", str(out)])
    traj, summary_path = out / "trajectory.csv", out / "summary.json"
    r["csv_mb"], r["json_mb"] = traj.stat().st_size / 1e6, summary_path.stat().st_size / 1e6
    reads: List[Tuple[int, str]] = []
    r["read_core_s"] = _cpu(lambda: reads.append(_read(traj)))
    r["read_general_s"] = _cpu(lambda: reads.append(_read_general(traj)))
    r["rows"], r["same_values"] = reads[0][0], reads[0] == reads[1]
    value = io.jsonable(json.loads(summary_path.read_text(encoding="utf-8")))

    def general() -> None:
        with open(tmp / "general.json", "w", encoding="utf-8") as f:
            json.dump(io.jsonable(value), f, indent=2, allow_nan=False)
            f.write("\n")

    r["json_core_s"] = _cpu(lambda: io.write_json(tmp / "fast.json", value))
    r["json_general_s"] = _cpu(general)
    fast, slow = (tmp / "fast.json").read_bytes(), (tmp / "general.json").read_bytes()
    r["json_same"] = fast == slow == summary_path.read_bytes()
    return r


def run(size: str = "full") -> List[Dict[str, Any]]:
    """Rows for bench/run.py."""
    from common import check_size, missing, row

    check_size(size)
    name = SIZE_TEST if size != "tiny" else "cncjs_circle-inch.gcode"
    path = FOLDER / name
    if not path.is_file():
        return [missing(SECTION, name, "all", f"no programs at {FOLDER}")]
    with tempfile.TemporaryDirectory() as tmp:
        r = measure(path, Path(tmp))
    p, v = r["program"], r["verify"]
    sizes = f"trajectory.csv {r['csv_mb']:.0f} MB, summary.json {r['json_mb']:.1f} MB"
    return [
        row(SECTION, name, "servotraj program FILE --no-plots, CPU (fresh process)", unit="s", servotraj=p["cpu_s"],
            note=f"wall {p['wall_s']:.1f} s, peak RSS {p['rss_mb']:.0f} MB; {sizes}"),
        row(SECTION, name, "servotraj verify DIR, CPU (fresh process)", unit="s", servotraj=v["cpu_s"],
            note=f"wall {v['wall_s']:.1f} s, peak RSS {v['rss_mb']:.0f} MB"),
        row(SECTION, name, "trajectory.csv read (io.read_csv_chunks), CPU", unit="s", servotraj=r["read_core_s"],
            anchor="np.loadtxt (its general path)", anchor_value=r["read_general_s"],
            ratio=r["read_general_s"] / max(r["read_core_s"], 1e-9),
            note=f"{r['rows']} rows, every value's bits the same by both: {r['same_values']}"),
        row(SECTION, name, "summary.json written (io.write_json), CPU", unit="s", servotraj=r["json_core_s"],
            anchor="json.dump(indent=2)", anchor_value=r["json_general_s"],
            ratio=r["json_general_s"] / max(r["json_core_s"], 1e-9),
            note=f"byte for byte the same as json.dump and the plan's: {r['json_same']}"),
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--file", type=Path, default=FOLDER / SIZE_TEST)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        print(json.dumps(measure(args.file, Path(tmp)), indent=1))


if __name__ == "__main__":
    main()
