"""Whole G-code programs of ../shared/realworld/gcode: planned or refused, cycle time, limit, gap,
planning and verification time, one row per file.

    .venv/bin/python bench/program.py [--folder DIR] [--only NAME ...] [--json FILE] [key=value ...]

``key=value`` overrides a top-level program setting (``corner_tolerance=0``, ``amax=2``).

:func:`run` is ``make bench``'s part (bench/run.py): issue 12 item 8's figures for the size test,
``cncjs_tball-pocket.gcode`` (40 000 segments): planning time (goal <= 2 s), the end-to-end CLI time
(``servotraj program FILE``: read, plan, verify, write, plots) and its peak memory (goal <= 500 MB),
in a fresh child process, the planning's time and peak RSS in a fresh process of its own, the
independent verification's time, and planning time on the first
1/4, 1/2 and all of the program and (full) on the program twice over (linear growth: time per
sample stays flat), and with ``SERVOTRAJ_BENCH_BEFORE_PYTHON`` set to another build's python the
planning's CPU time against that build's, fresh processes alternated in the same run; then every program's
cycle, gap and planning time. Times are CPU times (the process's, the core's thread included; the
child's from getrusage), with the wall time in the note: on a shared machine only CPU compares.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Dict, List

from servotraj import program
from servotraj.errors import InputError, NoSolutionError
from servotraj.io import jsonable
from servotraj.verify import verify_plan

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:  # bench/common.py, for run()
    sys.path.insert(0, str(HERE))

FOLDER = Path(__file__).resolve().parents[1].parent / "shared" / "realworld" / "gcode"


def measure(path: Path, overrides: Dict[str, Any]) -> Dict[str, Any]:
    """One program: planned (and verified) or refused, with its figures."""
    row: Dict[str, Any] = {"file": path.name}
    settings = program.SCHEMA.load(overrides={"": {"program": str(path), **overrides}})
    start = time.perf_counter()
    try:
        p = program.plan(settings)
    except InputError as e:
        row.update(result="refused", message=str(e).split(": ", 1)[-1][:90], line=str(e).split(":")[1])
        return row
    except NoSolutionError as e:
        row.update(result="no plan", message=str(e)[:120], planning_s=time.perf_counter() - start)
        return row
    row["planning_s"] = time.perf_counter() - start
    start = time.perf_counter()
    summary = jsonable(p.summary())
    report = verify_plan(p.columns(), summary)
    row["verify_s"] = time.perf_counter() - start
    row.update(result="planned" if report.ok else "FAILS VERIFY", cycle_s=p.duration_s, limit_s=p.limit_s,
               gap=p.optimality_gap, samples=int(p.t.size), blocks=len(p.blocks),
               feed_utilisation=summary.get("feed_utilisation"), warnings=len(p.warnings))
    if not report.ok:
        row["message"] = "; ".join(c.line() for c in report.failures())[:160]
    return row


SECTION = "whole G-code programs"
#: The size test of issue 12 item 8.
SIZE_TEST = "cncjs_tball-pocket.gcode"
GOAL_PLANNING_S = 2.0
GOAL_PEAK_MIB = 500.0
PEAK_TAG = "peak-rss-kib:"
PLAN_TAG = "plan-child:"
#: Fractions of the size test's lines planned for the growth table.
FRACTIONS = (0.25, 0.5, 1.0)
#: The size test repeated (the same blocks, corners and feeds again): growth at equal structure.
REPEATS = (2,)


def _repeated(path: Path, times: int, folder: Path) -> Path:
    """The program ``times`` times over, one copy after the other (its end words M2, M30 and ``%``
    dropped, one M2 at the end): each copy starts where the program starts, so the longer program
    has the same blocks again."""
    lines = [ln for ln in path.read_text(encoding="utf-8", errors="replace").splitlines()
             if ln.strip().upper() not in ("M2", "M30", "M02", "%")]
    out = folder / f"{path.stem}-x{times}{path.suffix}"
    out.write_text("\n".join(lines * times) + "\nM2\n", encoding="utf-8")
    return out


def _head(path: Path, fraction: float, folder: Path) -> Path:
    """The first ``fraction`` of the program's lines as a program of its own (ended by M2)."""
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    out = folder / f"{path.stem}-{int(100 * fraction)}pct{path.suffix}"
    keep = lines[:max(1, int(len(lines) * fraction))]
    if fraction < 1.0:
        keep.append("M2")
    out.write_text("\n".join(keep) + "\n", encoding="utf-8")
    return out


def _plan_timed(path: Path, verify: bool = False) -> Dict[str, Any]:
    """program.plan on ``path``: wall and CPU time (the process's, the core's thread included: on a
    shared machine the CPU time is the figure that compares), and with ``verify`` the independent
    verification's."""
    settings = program.SCHEMA.load(overrides={"": {"program": str(path)}})
    start, cpu = time.perf_counter(), time.process_time()
    p = program.plan(settings)
    out = {"planning_s": time.perf_counter() - start, "planning_cpu_s": time.process_time() - cpu,
           "samples": int(p.t.size), "gap": p.optimality_gap, "lines": p.program.line_count,
           "duration_s": p.duration_s, "limit_s": p.limit_s}
    if verify:
        start, cpu = time.perf_counter(), time.process_time()
        report = verify_plan(p.columns(), jsonable(p.summary()))
        out.update(verify_s=time.perf_counter() - start, verify_cpu_s=time.process_time() - cpu, verified=report.ok)
    return out


def _plan_child(path: Path, python: str = sys.executable) -> Dict[str, Any]:
    """program.plan on ``path`` in a fresh interpreter (``python``: this one, or another build's): its
    CPU time and the process's peak RSS (VmHWM: imports, reading and planning; the planning's own
    memory is what a fresh process shows)."""
    proc = subprocess.run([python, str(Path(__file__).resolve()), "--plan-child", str(path)],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    for line in proc.stdout.splitlines():
        if line.startswith(PLAN_TAG):
            return {"status": proc.returncode, **json.loads(line[len(PLAN_TAG):])}
    return {"status": proc.returncode or 1, "output": proc.stdout[-300:]}


def _plan_main(path: str) -> int:
    out = _plan_timed(Path(path))
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            out["peak_mib"] = int(line.split()[1]) / 1024.0
    print(PLAN_TAG + json.dumps(out), flush=True)
    return 0


def _child(*args: str) -> Dict[str, Any]:
    """This script as a fresh interpreter with ``args``: its exit status, wall and CPU time, and the
    peak RSS (VmHWM) it prints."""
    start = time.perf_counter()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run([sys.executable, str(Path(__file__).resolve()), *args], stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    peak = None
    for line in proc.stdout.splitlines():
        if line.startswith(PEAK_TAG):
            peak = int(line[len(PEAK_TAG):]) / 1024.0
    return {"status": proc.returncode, "wall_s": wall, "cpu_s": cpu, "peak_mib": peak, "output": proc.stdout[-300:]}


def _cli_child(path: Path) -> Dict[str, Any]:
    """``servotraj program FILE`` end to end in a fresh interpreter: wall time and peak RSS (VmHWM);
    then (``verify``) ``servotraj verify`` of the folder it wrote, in a fresh interpreter of its own."""
    with tempfile.TemporaryDirectory() as tmp:
        out = _child("--cli-child", str(path), str(Path(tmp) / "out"))
        if out["status"] == 0:
            out["verify"] = _child("--verify-child", str(Path(tmp) / "out"))
    return out


#: Another build's interpreter (a venv's bin/python) to time the size test against in the same run.
BEFORE_ENV = "SERVOTRAJ_BENCH_BEFORE_PYTHON"
#: Fresh processes of each build, alternated: before, after, before, after, ...
BEFORE_AFTER_RUNS = 3


def _before_after(path: Path, case: str) -> List[Dict[str, Any]]:
    """Rows: the size test's planning in fresh processes of the build named by $SERVOTRAJ_BENCH_BEFORE_PYTHON
    and of this one, alternated in one run (on a shared machine only a ratio measured so compares):
    the best CPU of each, their ratio, and whether the plans agree (duration and limit)."""
    from common import missing, row

    what = "planning time (program.plan), fresh process, this build / the before build, CPU"
    before = os.environ.get(BEFORE_ENV, "")
    if not before:
        return [missing(SECTION, case, what, f"set {BEFORE_ENV} to another build's python to compare")]
    runs: Dict[str, List[Dict[str, Any]]] = {"before": [], "after": []}
    for _ in range(BEFORE_AFTER_RUNS):
        for who, python in (("before", before), ("after", sys.executable)):
            r = _plan_child(path, python)
            if r["status"] != 0:
                return [missing(SECTION, case, what, f"{who} build exit {r['status']}: {r.get('output', '')}")]
            runs[who].append(r)
    b = min(runs["before"], key=lambda r: r["planning_cpu_s"])
    a = min(runs["after"], key=lambda r: r["planning_cpu_s"])
    same = "duration_s" in b and (a["duration_s"], a["limit_s"]) == (b["duration_s"], b["limit_s"])
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    return [row(SECTION, case, what, unit="s", servotraj=a["planning_cpu_s"], anchor="before build",
                anchor_value=b["planning_cpu_s"], ratio=a["planning_cpu_s"] / b["planning_cpu_s"],
                note=f"best of {BEFORE_AFTER_RUNS} alternated runs each; wall {a['planning_s']:.2f} s / "
                f"{b['planning_s']:.2f} s; peak RSS {a.get('peak_mib', 0):.0f} / {b.get('peak_mib', 0):.0f} MiB; "
                f"{'same duration and limit' if same else 'PLANS DIFFER (duration or limit)'}; load {load}")]


def _jerk_steps_growth() -> List[Dict[str, Any]]:
    """Rows: the steps of a jerk-limited rest-to-rest move (program._jerk_steps, which plans the
    moves of a block below a micrometre under a jerk limit) at 1, 4 and 16 times the ramp's length
    m (4^2 the distance, 4^-3 the jerk), CPU per step against the shortest's: flat when the search
    for m is linear (it was quadratic: 23 s for 69 488 steps)."""
    from common import row

    def best(d: float, j: float) -> Any:
        times, n = [], 0
        for _ in range(3):
            start = time.process_time()
            n = program._jerk_steps(d, 1e-6, float("inf"), j).size
            times.append(time.process_time() - start)
        return min(times), n

    base_s, base_n = best(1e-2, 1e-9)
    rows = []
    for scale in (4, 16):
        t, n = best(1e-2 * scale ** 2, 1e-9 / scale ** 3)
        rows.append(row(SECTION, "jerk-limited steps to rest (_jerk_steps)", f"CPU for {n} steps ({scale}x the ramp)",
                        unit="s", servotraj=t, ratio=(t / n) / (base_s / max(base_n, 1)),
                        note=f"ratio column = CPU per step / at {base_n} steps ({base_s * 1e3:.2f} ms); 1: linear"))
    return rows


def run(size: str = "full") -> List[Dict[str, Any]]:
    """Rows for bench/run.py: the size test's figures, its growth, then (full) every program."""
    from common import check_size, missing, row

    check_size(size)
    path = FOLDER / SIZE_TEST
    if not path.is_file():
        return [missing(SECTION, SIZE_TEST, "all", f"no programs at {FOLDER}")]
    rows: List[Dict[str, Any]] = []
    if size == "tiny":
        path = FOLDER / "cncjs_circle-inch.gcode"
    case = f"{path.name} (size test)" if path.name == SIZE_TEST else path.name
    with tempfile.TemporaryDirectory() as tmp:
        growth = []
        for frac in (FRACTIONS if size != "tiny" else (1.0,)):
            growth.append((frac, _plan_timed(_head(path, frac, Path(tmp)) if frac < 1.0 else path,
                                             verify=frac == 1.0)))
    whole = growth[-1][1]
    rows.append(row(SECTION, case, "planning time (program.plan: read + plan + certificate), CPU", unit="s",
                    servotraj=whole["planning_cpu_s"], note=f"goal <= {GOAL_PLANNING_S:g} s; wall "
                    f"{whole['planning_s']:.2f} s; {whole['samples']} samples, gap {100 * whole['gap']:+.3f}%"))
    # The goal is the wall time on a 2-core machine, where the motion blocks plan two at a time:
    # best of 3 in this process (the first is the run above), with the CPU time of the same run.
    runs = [whole] + ([_plan_timed(path) for _ in range(2)] if size != "tiny" else [])
    best = min(runs, key=lambda r: r["planning_s"])
    rows.append(row(SECTION, case, f"planning time (program.plan), wall, best of {len(runs)}", unit="s",
                    servotraj=best["planning_s"], note=f"goal <= {GOAL_PLANNING_S:g} s on 2 cores; CPU "
                    f"{best['planning_cpu_s']:.2f} s of that run; wall only compares on an idle machine"))
    per = whole["planning_cpu_s"] / max(whole["samples"], 1)
    for frac, r in growth[:-1]:
        rows.append(row(SECTION, case, f"planning time, first {int(100 * frac)}% of the lines, CPU", unit="s",
                        servotraj=r["planning_cpu_s"], ratio=(r["planning_cpu_s"] / max(r["samples"], 1)) / per,
                        note=f"{r['samples']} samples; ratio column = CPU time per sample / the whole program's "
                        "(1: linear growth; a head ends inside the largest contour before its one corner, and a "
                        "contour without corners gets the whole-path certificate, far dearer per sample)"))
    if size == "full":
        with tempfile.TemporaryDirectory() as tmp:
            for times in REPEATS:
                r = _plan_timed(_repeated(path, times, Path(tmp)))
                rows.append(row(SECTION, case, f"planning time, the program {times} times over, CPU", unit="s",
                                servotraj=r["planning_cpu_s"], ratio=(r["planning_cpu_s"] / max(r["samples"], 1)) / per,
                                note=f"{r['samples']} samples, wall {r['planning_s']:.2f} s; ratio column = CPU time "
                                "per sample / the program's once (1: linear growth at the same blocks)"))
    fresh = _plan_child(path)
    if fresh["status"] != 0:
        rows.append(missing(SECTION, case, "planning in a fresh process", f"exit {fresh['status']}: "
                            f"{fresh.get('output', '')}"))
    else:
        rows.append(row(SECTION, case, "planning time in a fresh process (program.plan), CPU", unit="s",
                        servotraj=fresh["planning_cpu_s"], note=f"goal <= {GOAL_PLANNING_S:g} s; wall "
                        f"{fresh['planning_s']:.2f} s"))
        rows.append(row(SECTION, case, "peak RSS of that process (import, read, plan)", unit="MiB",
                        servotraj=fresh.get("peak_mib"), note=f"goal <= {GOAL_PEAK_MIB:g} MB"))
    if size != "tiny":
        rows += _before_after(path, case)
    rows.append(row(SECTION, case, "independent verification (verify_plan), CPU", unit="s",
                    servotraj=whole["verify_cpu_s"], note=f"wall {whole['verify_s']:.2f} s; "
                    f"{'verified' if whole['verified'] else 'FAILS its verification'}"))
    cli = _cli_child(path)
    if cli["status"] != 0:
        rows.append(missing(SECTION, case, "end-to-end CLI", f"exit {cli['status']}: {cli['output']}"))
    else:
        rows.append(row(SECTION, case, "end-to-end `servotraj program FILE` (fresh process: import, read, plan, "
                        "verify, write, plots), CPU", unit="s", servotraj=cli["cpu_s"],
                        note=f"wall {cli['wall_s']:.2f} s"))
        rows.append(row(SECTION, case, "peak RSS of that process", unit="MiB", servotraj=cli["peak_mib"],
                        note=f"goal <= {GOAL_PEAK_MIB:g} MB"))
        v = cli["verify"]
        what = "`servotraj verify DIR` of that plan (fresh process; trajectory.csv read in pieces)"
        if v["status"] != 0:
            rows.append(missing(SECTION, case, what, f"exit {v['status']}: {v['output']}"))
        else:
            rows.append(row(SECTION, case, f"{what}, CPU", unit="s", servotraj=v["cpu_s"],
                            note=f"wall {v['wall_s']:.2f} s"))
            rows.append(row(SECTION, case, "peak RSS of that process", unit="MiB", servotraj=v["peak_mib"],
                            note=f"goal <= {GOAL_PEAK_MIB:g} MB"))
    rows += _jerk_steps_growth()
    if size == "full":
        for other in sorted(FOLDER.iterdir()):
            r = measure(other, {})
            gap = r.get("gap")
            rows.append(row(SECTION, other.name, f"{r['result']}: planning time", unit="s",
                            servotraj=r.get("planning_s"), ratio=gap,
                            note=("ratio column = cycle / limit - 1" if gap is not None else r.get("message", ""))))
    return rows


def _cli_main(path: str, out: str) -> int:
    from servotraj.cli import main as cli

    status = cli(["program", path, "--out", out, "--quiet"])
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            print(f"{PEAK_TAG}{int(line.split()[1])}", flush=True)
    return status


def _verify_main(out: str) -> int:
    from servotraj.cli import main as cli

    status = cli(["verify", out])
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            print(f"{PEAK_TAG}{int(line.split()[1])}", flush=True)
    return status


def main(argv: List[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--folder", type=Path, default=FOLDER)
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("overrides", nargs="*", help="key=value program settings")
    ap.add_argument("--cli-child", nargs=2, metavar=("FILE", "OUT"), help=argparse.SUPPRESS)
    ap.add_argument("--plan-child", metavar="FILE", help=argparse.SUPPRESS)
    ap.add_argument("--verify-child", metavar="OUT", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.cli_child:
        return _cli_main(*args.cli_child)
    if args.verify_child:
        return _verify_main(args.verify_child)
    if args.plan_child:
        return _plan_main(args.plan_child)
    if not args.folder.is_dir():
        print(f"bench program: no programs at {args.folder}: skipped")
        return 0
    overrides = {}
    for kv in args.overrides:
        k, v = kv.split("=", 1)
        overrides[k] = float(v) if v.replace(".", "", 1).replace("e-", "", 1).isdigit() else v
    rows = []
    print("| file | result | cycle (s) | limit (s) | gap | planning (s) | verify (s) | note |")
    print("|---|---|---|---|---|---|---|---|")
    for path in sorted(args.folder.iterdir()):
        if args.only and path.name not in args.only:
            continue
        r = measure(path, overrides)
        rows.append(r)
        gap = "" if r.get("gap") is None else f"{100 * r['gap']:+.2f}%"

        def fmt(k: str, f: str, r: Dict[str, Any] = r) -> str:
            return f.format(r[k]) if r.get(k) is not None else ""
        print(f"| {r['file']} | {r['result']} | {fmt('cycle_s', '{:.3f}')} | {fmt('limit_s', '{:.3f}')} | {gap} | "
              f"{fmt('planning_s', '{:.2f}')} | {fmt('verify_s', '{:.2f}')} | {r.get('message', '')} |")
        sys.stdout.flush()
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
