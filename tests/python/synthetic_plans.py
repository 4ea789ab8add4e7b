"""Small synthetic plan folders with the documented headers and keys, for report and animation tests.

They stand in for a planner whose branch has not landed yet; they are geometry, not plans, and
are never verified as plans.
"""
from pathlib import Path

import numpy as np

from servotraj.io import write_csv, write_json


def _png(path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(3, 2), dpi=50)
    ax.plot([0, 1], [0, 1])
    ax.set_title(title)
    fig.savefig(path)
    plt.close(fig)


def belt(d: Path) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    t = np.linspace(0, 0.2, 50)
    r = np.clip(t / 0.1, 0, 1)
    write_csv(d / "trajectory.csv", ["t", "r", "u", "theta_m", "theta_l"], [t, r, r, r, r])
    write_json(d / "summary.json", {
        "planner": "belt", "duration_s": 0.1, "distance": 1.0,
        "params": {"Kp": 15.0, "Kv": 0.0023, "KL": 51.3, "DL": 5.24e-4, "JM": 1e-5, "JL": 2e-5, "gamma": 130.0,
                   "vmax": 24.0, "amax": 4314.0, "sample_time": 125e-6},
        "compensated": {"residual_vibration_rad": 1e-6, "settling_time_s": 0.001},
        "uncompensated": {"residual_vibration_rad": 1e-3, "settling_time_s": 0.05},
        "limits": {}})
    for name in ("fig2_10_motor", "fig2_11_load_error", "fig2_12_load_tracking"):
        _png(d / f"{name}.png", name)
    return d


def coop(d: Path, n: int = 200) -> Path:
    """Two arms whose joint angles follow smooth curves; end effectors by (3.12)."""
    d.mkdir(parents=True, exist_ok=True)
    t = np.linspace(0, 2.0, n)
    s = 0.5 - 0.5 * np.cos(np.pi * t / 2.0)
    la, lb = (0.27, 0.23), (0.25, 0.215)
    base_a, base_b = (0.0, 0.0), (0.5, 0.0)
    aa, ba = 0.6 + 0.05 * s, 1.2 - 0.04 * np.sin(np.pi * s)
    ab, bb = 0.6 - 0.05 * s, 1.1 + 0.04 * np.sin(np.pi * s)

    def fk(base, links, a, b, mirrored):
        x = links[0] * np.sin(a) + links[1] * np.sin(a + b)
        y = links[0] * np.cos(a) + links[1] * np.cos(a + b)
        return base[0] + (-x if mirrored else x), base[1] + y

    xa, ya = fk(base_a, la, aa, ba, False)
    xb, yb = fk(base_b, lb, ab, bb, True)
    x0, y0 = 0.01, 0.0
    xc, yc = x0 + (xa - xa[0]) - (xb - xb[0]), y0 + (ya - ya[0]) - (yb - yb[0])
    write_csv(d / "trajectory.csv", ["t", "alpha_a", "beta_a", "alpha_b", "beta_b", "xa", "ya", "xb", "yb", "xc", "yc"],
              [t, aa, ba, ab, bb, xa, ya, xb, yb, xc, yc])
    write_json(d / "summary.json", {
        "planner": "coop", "duration_s": 2.0, "mono_duration_s": 3.0, "planning_time_s": 0.01,
        "robots": {"a": {"links": list(la), "base": list(base_a), "mirrored": False, "joint_accel_limit": 0.3},
                   "b": {"links": list(lb), "base": list(base_b), "mirrored": True, "joint_accel_limit": 0.3}},
        "max_err_x_m": {"cooperative": 0.001, "mono": 0.004}, "max_err_y_m": {"cooperative": 0.0005, "mono": 0.002},
        "limits": {}})
    for name in ("fig3_9_coarse", "fig3_13_cooperative", "fig3_15_error"):
        _png(d / f"{name}.png", name)
    return d


def mintime(d: Path, locus: str = "s", robots: int = 2, n: int = 150) -> Path:
    """Relative motion along a circle arc, split 50/50 between the robots."""
    d.mkdir(parents=True, exist_ok=True)
    t = np.linspace(0, 0.6, n)
    phase = np.pi * (0.5 - 0.5 * np.cos(np.pi * t / 0.6))
    xc, yc = 0.01 * np.cos(phase), 0.01 * np.sin(phase)
    share = 0.5 if robots == 2 else 1.0
    xa, ya = share * (xc - xc[0]), share * (yc - yc[0])
    xb, yb = -(1 - share) * (xc - xc[0]), -(1 - share) * (yc - yc[0])
    write_csv(d / "trajectory.csv", ["t", "xa", "ya", "xb", "yb", "xc", "yc"], [t, xa, ya, xb, yb, xc, yc])
    amax = 1.0 if locus == "s" else 0.5
    write_json(d / "summary.json", {
        "planner": "mintime", "locus": locus, "robots": robots, "duration_s": 0.6 + 0.01 * robots, "amax": amax,
        "sample_time_s": 0.002, "limit_s": 0.6, "optimality_gap": 0.01, "limits": {}})
    _png(d / f"{locus}{robots}_pva.png", "pva")
    return d


def demo_dir(root: Path, with_belt=True, with_coop=True, with_mintime=True) -> Path:
    if with_belt:
        belt(root / "belt")
    if with_coop:
        coop(root / "coop")
    if with_mintime:
        for locus in ("s", "v"):
            for robots in (1, 2):
                mintime(root / "mintime" / f"{locus}{robots}", locus, robots)
    return root
