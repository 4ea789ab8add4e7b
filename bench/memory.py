"""Part 6: peak resident memory of each planner on its largest case, beside the anchors'.

Each case runs in a fresh Python subprocess (``python bench/memory.py --child CASE --size SIZE``),
which reports its peak RSS at the end: VmHWM from /proc/self/status, the high-water mark of its own
address space. (ru_maxrss from wait4/getrusage is no good here: Linux carries the parent's peak
across fork and exec, so every child would report at least the benchmark process's own peak.)
A baseline child that only imports numpy and servotraj gives the interpreter's share, which the
``above baseline`` figure takes off.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path
from typing import Callable, Dict, List, Tuple

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from common import UNAVAILABLE, Unavailable, check_size, missing, row  # noqa: E402

SECTION = "memory"
EXIT_UNAVAILABLE = 3


def _baseline(size: str) -> None:
    import numpy  # noqa: F401
    import servotraj  # noqa: F401


def _mintime(size: str) -> None:
    import adapters
    from scaling import FACTORS, chained_s
    adapters.mintime_plan(chained_s(FACTORS[size][-1]), 1.0, 2, 0.002)


def _time_optimal(size: str) -> None:
    import adapters
    from scaling import FACTORS, chained_s
    adapters.time_optimal_limit(chained_s(FACTORS[size][-1]), 2.0)


def _coop(size: str) -> None:
    import tempfile
    import adapters
    from scaling import FACTORS, circle_gcode
    with tempfile.TemporaryDirectory() as tmp:
        adapters.coop_plan(str(circle_gcode(FACTORS[size][-1], Path(tmp))))


def _belt_sim(size: str) -> None:
    import adapters
    from belt_sim import SAMPLE_TIME_S, SAMPLES, reference_input
    adapters.belt_simulate_fn(SAMPLE_TIME_S)(reference_input(SAMPLES[size]))


def _belt_planner(size: str) -> None:
    import adapters
    adapters.belt_run_default()


def _profiles(size: str) -> None:
    import adapters
    from profiles import COUNTS, problems
    p = problems(COUNTS[size])
    adapters.trapezoid_batch(p["distance"], p["vmax"], p["amax"])


def _ruckig(size: str) -> None:
    from profiles import COUNTS, problems, ruckig_durations
    ruckig_durations(problems(COUNTS[size]))


def _toppra(size: str) -> None:
    from path_timing import SWEEP, loci, toppra_solve
    name, locus, amax = loci()[-1] if size != "tiny" else loci()[0]
    toppra_solve(locus, 2 * amax, SWEEP[size][-1])


def _scipy(size: str) -> None:
    import numpy as np
    from common import import_anchor
    sig = import_anchor("scipy.signal")
    import adapters
    from belt_sim import SAMPLE_TIME_S, SAMPLES, reference_input
    A, B, C, D = adapters.belt_state_space()
    Ad, Bd, Cd, Dd, _ = sig.cont2discrete((A, B, C, D), SAMPLE_TIME_S, method="zoh")
    sig.dlsim((Ad, Bd, Cd, Dd, SAMPLE_TIME_S), reference_input(SAMPLES[size]), x0=np.zeros(A.shape[0]))


def _control(size: str) -> None:
    import numpy as np
    from common import import_anchor
    ct = import_anchor("control")
    import adapters
    from belt_sim import SAMPLE_TIME_S, SAMPLES, reference_input
    A, B, C, D = adapters.belt_state_space()
    u = reference_input(SAMPLES[size])
    sysd = ct.c2d(ct.ss(A, B, C, D), SAMPLE_TIME_S, "zoh")
    ct.forced_response(sysd, T=np.arange(u.size) * SAMPLE_TIME_S, U=u, X0=np.zeros(4))


def _program(size: str) -> None:
    """``servotraj program`` end to end (read, plan, verify, write, plots) on the size test of
    issue 12 (tiny: a small program), as bench/program.py times it."""
    import tempfile
    from program import FOLDER, SIZE_TEST
    from servotraj.cli import main as cli
    path = FOLDER / (SIZE_TEST if size != "tiny" else "cncjs_circle-inch.gcode")
    if not path.is_file():
        raise Unavailable(f"no program at {path}")
    with tempfile.TemporaryDirectory() as tmp:
        if cli(["program", str(path), "--out", str(Path(tmp) / "out"), "--quiet"]) != 0:
            raise SystemExit(1)


def _program_wild(size: str) -> None:
    """``servotraj program`` end to end on the program named by $SERVOTRAJ_MEMORY_PROGRAM: the worst
    case found outside the repository (issue 12 item 8: a laser program of 3 671 moves whose one
    2 742-segment contour took the certificate's grid to 1.1 GB at 2005216), kept out of git."""
    import os
    import tempfile
    from servotraj.cli import main as cli
    given = os.environ.get("SERVOTRAJ_MEMORY_PROGRAM", "")
    if not given or not Path(given).is_file():
        raise Unavailable("set SERVOTRAJ_MEMORY_PROGRAM to a G-code file to measure it")
    with tempfile.TemporaryDirectory() as tmp:
        if cli(["program", given, "--out", str(Path(tmp) / "out"), "--quiet"]) != 0:
            raise SystemExit(1)


#: Hours of motion of the generated long outline, by bench size (the wild sweep's longest real
#: program, a pcb2gcode board outline at F0.04 in/min, ran 13 h).
LONG_HOURS = {"tiny": 0.02, "quick": 1.0, "full": 13.0}
#: Its feed (in/min): 1.016 mm/min, a slow engraving feed.
LONG_FEED_IN_MIN = 0.04


def long_outline_gcode(hours: float, path: Path) -> Path:
    """Write a pcb2gcode-like outline program of about ``hours`` of slow motion to ``path``.

    Inches, G64 P0.0004, F0.04: ten small rectangular cutouts and one board outline with rounded
    corners (each corner 8 short G1 chords, as CAM writes arcs), every shape cut in two depth
    passes with a plunge, a zero dwell and a retract between; the outline is half of the feed
    length, so its two passes are the program's two largest blocks (about a quarter of the
    samples each). Only the feed length scales with ``hours``."""
    import math

    feed_in = LONG_FEED_IN_MIN * hours * 60.0  # inches of feed at F
    side = feed_in / 2 / 2 / 4  # the outline: two passes, a square of four sides (less its corners)
    r = 0.1 * side  # corner radius
    cut = feed_in / 2 / 10 / 2 / 4  # each cutout: a square, two passes
    out = ["( generated by bench/memory.py: a pcb2gcode-like outline )", "G94", "G20", "G90",
           "G64 P0.00040", "G01 F0.04000", "G00 Z1.60000", "M5", "G04 P1.00000", "M6", "M3", "G04 P1.00000",
           "G00 Z0.05000"]

    def shape(points):
        out.append(f"G00 X{points[0][0]:.5f} Y{points[0][1]:.5f}")
        for depth in (-0.04, -0.08):
            out.extend([f"G01 Z{depth:.5f} F0.02000", "G04 P0", "G01 F0.04000"])
            out.extend(f"G01 X{x:.5f} Y{y:.5f}" for x, y in points[1:])
        out.extend(["G04 P0", "G00 Z0.05000"])

    for k in range(10):
        x0, y0 = 0.2 + (k % 5) * (cut + 0.2), 0.2 + (k // 5) * (cut + 0.2)
        shape([(x0, y0), (x0, y0 + cut), (x0 + cut, y0 + cut), (x0 + cut, y0), (x0, y0)])
    x0, y0 = -0.1, -0.1
    pts = [(x0 + r, y0)]
    corners = [(x0 + side - r, y0 + r, -math.pi / 2), (x0 + side - r, y0 + side - r, 0.0),
               (x0 + r, y0 + side - r, math.pi / 2), (x0 + r, y0 + r, math.pi)]
    for cx, cy, a0 in corners:
        pts += [(cx + r * math.cos(a0 + i * math.pi / 16), cy + r * math.sin(a0 + i * math.pi / 16)) for i in range(9)]
    pts.append(pts[0])
    shape(pts)
    out += ["G00 Z1.60000", "M5", "M2"]
    path.write_text("\n".join(out) + "\n")
    return path


def _program_long(size: str) -> None:
    """``servotraj program`` end to end on the generated long outline (:func:`long_outline_gcode`,
    LONG_HOURS[size] of motion)."""
    import tempfile
    from servotraj.cli import main as cli
    with tempfile.TemporaryDirectory() as tmp:
        path = long_outline_gcode(LONG_HOURS.get(size, LONG_HOURS["full"]), Path(tmp) / "outline.ngc")
        if cli(["program", str(path), "--out", str(Path(tmp) / "out"), "--quiet"]) != 0:
            raise SystemExit(1)


#: case -> (what it runs, is it servotraj's, the anchor it stands beside, description)
CASES: Dict[str, Tuple[Callable[[str], None], str]] = {
    "baseline": (_baseline, "python + numpy + servotraj imported, nothing run"),
    "mintime": (_mintime, "mintime, S chained x16, 2 robots, T = 2 ms"),
    "time_optimal": (_time_optimal, "time-optimal reference, S chained x16, box 2 m/s^2"),
    "coop": (_coop, "coop, circle r=1cm traced x16, default arms"),
    "program": (_program, "servotraj program, cncjs_tball-pocket.gcode (40 000 segments, 2.6 M samples) end to "
                "end; goal <= 500 MB"),
    "program_wild": (_program_wild, "servotraj program, $SERVOTRAJ_MEMORY_PROGRAM end to end (the worst real "
                     "program found: 1.1 GB at 2005216); goal <= 500 MB"),
    "program_long": (_program_long, "servotraj program, a generated pcb2gcode-like outline at F0.04 in/min "
                     "(13 h of motion, about 23 M samples at 2 ms) end to end; goal <= 500 MB"),
    "belt_simulation": (_belt_sim, "belt model C++ simulation, 10^6 samples"),
    "belt_planner": (_belt_planner, "belt planner, default move (pi rad, 1 s settle window)"),
    "profiles": (_profiles, "vectorised profiles, 10^4 problems"),
    "anchor ruckig": (_ruckig, "Ruckig, 10^4 profiles"),
    "anchor toppra": (_toppra, "toppra, rounded rectangle, box 2, 100000 gridpoints"),
    "anchor scipy": (_scipy, "scipy cont2discrete + dlsim, 10^6 samples"),
    "anchor control": (_control, "python-control c2d + forced_response, 10^6 samples"),
}


PEAK_TAG = "peak-rss-kib:"


def _peak_kib() -> int:
    """This process's peak resident set (KiB): VmHWM of /proc/self/status."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1])
    raise Unavailable("no VmHWM in /proc/self/status (not Linux?)")


def measure(case: str, size: str) -> Tuple[int, float, str]:
    """Run case in a child; (exit status, peak RSS in MiB or NaN, its output without the peak line)."""
    proc = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", case, "--size", size],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    peak = float("nan")
    lines = []
    for line in proc.stdout.splitlines():
        if line.startswith(PEAK_TAG):
            peak = int(line[len(PEAK_TAG):]) / 1024.0
        else:
            lines.append(line)
    return proc.returncode, peak, "\n".join(lines).strip()


def run(size: str = "full") -> List[Dict[str, object]]:
    """Rows of part 6."""
    check_size(size)
    rows: List[Dict[str, object]] = []
    code, base, out = measure("baseline", size)
    if code != 0:
        return [missing(SECTION, "baseline", "peak RSS", f"baseline child failed: {out[-300:]}")]
    rows.append(row(SECTION, CASES["baseline"][1], "peak RSS", unit="MiB", servotraj=base))
    for case, (_, what) in CASES.items():
        if case == "baseline":
            continue
        code, rss, out = measure(case, size)
        anchor = case.startswith("anchor ")
        label = what if size == "full" else f"{what} ({size} size)"
        if code == EXIT_UNAVAILABLE:
            rows.append(missing(SECTION, label, "peak RSS", out.splitlines()[-1] if out else "unavailable",
                                anchor=case[7:] if anchor else "", status=UNAVAILABLE if anchor else "not measured"))
            continue
        if code != 0:
            rows.append(missing(SECTION, label, "peak RSS", f"child failed (exit {code}): {out[-300:]}"))
            continue
        kw = {"anchor": case[7:], "anchor_value": rss} if anchor else {"servotraj": rss}
        rows.append(row(SECTION, label, "peak RSS", unit="MiB", ratio=rss - base,
                        note="ratio column = MiB above the baseline child", **kw))
    return rows


def _child(case: str, size: str) -> int:
    fn = CASES[case][0]
    try:
        fn(size)
        print(f"{PEAK_TAG}{_peak_kib()}", flush=True)
    except Unavailable as e:
        print(str(e))
        return EXIT_UNAVAILABLE
    return 0


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--child", required=True, choices=sorted(CASES))
    ap.add_argument("--size", default="full")
    a = ap.parse_args()
    sys.exit(_child(a.child, a.size))
