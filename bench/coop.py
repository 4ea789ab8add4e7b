"""Benchmark of the cooperative planner (thesis Ch. 3): planning time of the default S case, node
counts with and without shortlisting, and how the search behaves as f is lowered.

Run: .venv/bin/python bench/coop.py [--reps N] [--out FILE.json]. Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import json
import time

from servotraj import _core
from servotraj.coop import SCHEMA, plan
from servotraj.errors import NoSolutionError


def settings(f=0.3, allowance=None, grid=11, budget=100_000):
    s = SCHEMA.defaults()
    s["robot_a"]["joint_accel_limit"] = s["robot_b"]["joint_accel_limit"] = f
    s["search"]["allowance"] = allowance
    s["search"]["grid"] = grid
    s["search"]["node_budget"] = budget
    return s


def run(s, **kw):
    t0 = time.perf_counter()
    try:
        r = plan(s, baselines=False, **kw)
        st = r.raw.search.stats
        return {"ok": True, "duration_s": r.raw.duration_s, "nodes": st.nodes_generated,
                "fold_backs": st.fold_backs, "deleted": st.nodes_deleted, "deepest": st.deepest_level,
                "search_ms": 1e3 * st.search_time_s, "wall_ms": 1e3 * (time.perf_counter() - t0)}
    except NoSolutionError as e:
        return {"ok": False, "why": str(e), "wall_ms": 1e3 * (time.perf_counter() - t0)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--reps", type=int, default=30)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    out = {}

    times, walls = [], []
    for _ in range(args.reps):
        t0 = time.perf_counter()
        r = plan(baselines=False)
        walls.append(time.perf_counter() - t0)
        times.append(r.raw.planning_time_s)
    st = r.raw.search.stats
    full = plan()
    out["default"] = {"search_and_fine_ms_best": 1e3 * min(times),
                      "search_and_fine_ms_median": 1e3 * sorted(times)[len(times) // 2],
                      "python_call_ms_best": 1e3 * min(walls),
                      "with_baselines_and_simulation_ms": 1e3 * full.planning_time_s,
                      "nodes": st.nodes_generated, "fold_backs": st.fold_backs, "deleted": st.nodes_deleted,
                      "duration_s": r.raw.duration_s}
    d = out["default"]
    print(f"default S case: search + fine level {d['search_and_fine_ms_best']:.2f} ms best "
          f"({d['search_and_fine_ms_median']:.2f} ms median) of {args.reps}; "
          f"Python call {d['python_call_ms_best']:.2f} ms; "
          f"with baselines and simulations {d['with_baselines_and_simulation_ms']:.1f} ms (goal: < 50 ms)")
    print(f"  {d['nodes']} nodes, {d['deleted']} deleted, {d['fold_backs']} fold-backs, "
          f"duration {d['duration_s']:.2f} s")

    fs = (0.3, 0.25, 0.2, 0.19, 0.18, 0.175, 0.17)
    variants = [("off", None, None), ("prune a=0.02", 0.02, _core.Shortlist.Prune),
                ("prune a=0.05", 0.05, _core.Shortlist.Prune), ("prune a=0.1", 0.1, _core.Shortlist.Prune),
                ("prune a=0.3", 0.3, _core.Shortlist.Prune), ("order a=0.05", 0.05, _core.Shortlist.Order),
                ("order a=0.1", 0.1, _core.Shortlist.Order), ("margin w=0.05", None, _core.Shortlist.Margin)]
    out["sweep"] = {}
    print("\nnodes generated / fold-backs (x: no plan within 100000 nodes, or the tree exhausted)")
    print("variant        " + "".join(f"{f:>15.3f}" for f in fs))
    for name, allowance, mode in variants:
        row = []
        for f in fs:
            res = run(settings(f, allowance), shortlist=mode)
            out["sweep"][f"{name} f={f}"] = res
            row.append(f"{res['nodes']}/{res['fold_backs']}" if res["ok"] else "x")
        print(f"{name:<15}" + "".join(f"{c:>15}" for c in row))

    print("\nnear the limit, grid resolution, without shortlisting and with the margin ordering:")
    for grid, mode in ((7, None), (7, _core.Shortlist.Margin), (11, None), (11, _core.Shortlist.Margin),
                       (21, None), (21, _core.Shortlist.Margin)):
        for f in (0.2, 0.18, 0.175):
            res = run(settings(f, grid=grid, budget=100_000), shortlist=mode)
            name = "margin" if mode is not None else "off"
            out["sweep"][f"grid {grid} {name} f={f}"] = res
            tag = (f"ok {res['duration_s']:.1f} s, {res['nodes']} nodes, {res['fold_backs']} fold-backs, "
                   f"{res['search_ms']:.1f} ms") if res["ok"] else res["why"].split(";", 1)[-1].strip()
            print(f"  grid {grid:>2} {name:<6} f {f:.3f}: {tag}")

    print("\nissue 14's fixed-law cases (planning call, best of 3; the CLI adds ~0.3 s of start-up):")
    out["issue_14"] = {}
    for vmax, amax in ((0.045, 0.08), (0.05, 0.08), (0.06, 0.08), (0.08, 0.08), (0.06, 0.16), (0.08, 0.16),
                       (0.035, 0.16)):
        s = SCHEMA.defaults()
        s["cooperative"]["vmax"], s["cooperative"]["amax"] = vmax, amax
        results = [run(s) for _ in range(3)]
        res = min(results, key=lambda r: r["wall_ms"])
        out["issue_14"][f"vmax {vmax} amax {amax}"] = res
        if res["ok"]:
            tag = f"plan {res['duration_s']:.2f} s, {res['nodes']} nodes"
        else:
            tag = "refused: " + res["why"].split(" (")[0].split(";")[0][:110]
        print(f"  vmax {vmax:.3f} amax {amax:.2f}: {res['wall_ms']:7.1f} ms  {tag}")

    print("\nanti-drift measures (default f):")
    for tie, brake in ((0.05, True), (0.0, True), (0.05, False), (0.0, False)):
        res = run(settings(), tie_break=tie, braking_check=brake)
        out["sweep"][f"tie {tie} brake {brake}"] = res
        tag = (f"ok {res['duration_s']:.1f} s, {res['nodes']} nodes, {res['fold_backs']} fold-backs") if res["ok"] \
            else res["why"].split(";", 1)[-1].strip()
        print(f"  tie_break {tie:<4} braking_check {str(brake):<5}: {tag}")
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
