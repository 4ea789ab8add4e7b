"""Part 2: the belt model's simulation, servotraj's C++ core against scipy.signal and python-control.

All three get servotraj's own 4th-order belt model (A, B, C, D with the default parameters), the
same sample time (125 us) and the same input of N samples, from rest: a chain of rest-to-rest
trapezoid moves between random targets, held for a dwell after each, sampled for a zero-order
hold. Each side is timed discretisation plus simulation, best of up to three runs (a slow anchor stops
after 15 s of runs):
- servotraj: ``discretize_zoh`` then ``simulate`` (C++);
- scipy.signal: ``cont2discrete(..., method="zoh")`` then ``dlsim``;
- python-control: ``c2d(..., "zoh")`` then ``forced_response`` on the discrete system (exact ZOH,
  so comparable to the last digit), and ``forced_response`` on the continuous system, which
  treats the input as piecewise linear between samples (not a ZOH; reported for its speed, its
  difference shows the hold mismatch, not an error).
The largest difference is over every output (motor and load angle and speed), against servotraj.
"""
from __future__ import annotations

from typing import Dict, List

import numpy as np

import adapters
from common import (UNAVAILABLE, Unavailable, anchor_label, best_of, check_size, import_anchor, missing, row,
                    speedup)

SECTION = "belt simulation"
SAMPLES = {"full": 1_000_000, "quick": 100_000, "tiny": 2_000}
REPEATS = {"full": 3, "quick": 3, "tiny": 1}
SAMPLE_TIME_S = 125e-6
VMAX, AMAX = 24.0, 4314.0  # Table 2.1


def _trapezoid(t: np.ndarray, d: float, v: float, a: float) -> np.ndarray:
    """Position of a rest-to-rest trapezoid/triangle from 0 to d at times t (numpy, closed form)."""
    s, d = np.sign(d), abs(d)
    if d <= v * v / a:
        v = np.sqrt(d * a)
    ta = v / a
    total = d / v + ta
    t = np.clip(t, 0.0, total)
    x = np.where(t < ta, 0.5 * a * t ** 2,
                 np.where(t < total - ta, 0.5 * a * ta ** 2 + v * (t - ta), d - 0.5 * a * (total - t) ** 2))
    return s * x


def reference_input(n: int, seed: int = 7) -> np.ndarray:
    """n samples of chained trapezoid moves between random targets in [-1, 1] rad, starting at 0."""
    rng = np.random.default_rng(seed)
    u = np.empty(n)
    k, pos = 0, 0.0
    while k < n:
        target = rng.uniform(-1.0, 1.0)
        d = target - pos
        ta = VMAX / AMAX
        total = (2 * np.sqrt(abs(d) / AMAX)) if abs(d) <= VMAX ** 2 / AMAX else abs(d) / VMAX + ta
        m = int(np.ceil(total / SAMPLE_TIME_S)) + int(rng.integers(200, 2000))
        t = np.arange(m) * SAMPLE_TIME_S
        seg = pos + _trapezoid(t, d, VMAX, AMAX)
        take = min(m, n - k)
        u[k:k + take] = seg[:take]
        k += take
        pos = target
    return u


def run(size: str = "full") -> List[Dict[str, object]]:
    """Rows of part 2."""
    check_size(size)
    n, reps = SAMPLES[size], REPEATS[size]
    case = f"{n} samples at 125 us"
    rows: List[Dict[str, object]] = []
    try:
        A, B, C, D = adapters.belt_state_space()
        sim = adapters.belt_simulate_fn(SAMPLE_TIME_S)
    except Unavailable as e:
        return [missing(SECTION, case, "all of part 2 (needs servotraj's belt model)", str(e))]
    u = reference_input(n)
    y_st = sim(u)
    t_st = best_of(lambda: sim(u), reps)
    rows.append(row(SECTION, case, "servotraj C++ simulation throughput", unit="Msamples/s",
                    servotraj=n / t_st / 1e6, note="discretise + simulate, best of %d" % reps))

    # scipy.signal
    try:
        sig = import_anchor("scipy.signal")

        def scipy_run():
            Ad, Bd, Cd, Dd, _ = sig.cont2discrete((A, B, C, D), SAMPLE_TIME_S, method="zoh")
            _, y, _ = sig.dlsim((Ad, Bd, Cd, Dd, SAMPLE_TIME_S), u, x0=np.zeros(A.shape[0]))
            return y

        y_sp = np.asarray(scipy_run())
        t_sp = best_of(scipy_run, reps, max_time_s=15.0)
        label = anchor_label("scipy")
        rows.append(row(SECTION, case, "largest output difference vs scipy cont2discrete+dlsim",
                        unit="rad or rad/s", servotraj=float(np.abs(y_sp - y_st).max()), anchor=label,
                        note="max over theta_m, omega_m, theta_l, omega_l"))
        rows.append(row(SECTION, case, "simulation time vs scipy cont2discrete+dlsim", unit="ms",
                        servotraj=t_st * 1e3, anchor=label, anchor_value=t_sp * 1e3, ratio=speedup(t_sp, t_st),
                        note="speed-up = scipy / servotraj"))
    except Unavailable as e:
        rows.append(missing(SECTION, case, "scipy.signal side", str(e), anchor="scipy", status=UNAVAILABLE))

    # python-control
    try:
        ct = import_anchor("control")
        label = anchor_label("control")
        tt = np.arange(n) * SAMPLE_TIME_S

        def control_zoh():
            sysd = ct.c2d(ct.ss(A, B, C, D), SAMPLE_TIME_S, "zoh")
            return ct.forced_response(sysd, T=tt, U=u, X0=np.zeros(A.shape[0])).outputs

        def control_cont():
            return ct.forced_response(ct.ss(A, B, C, D), T=tt, U=u, X0=np.zeros(A.shape[0])).outputs

        y_cz = np.asarray(control_zoh()).T
        t_cz = best_of(control_zoh, reps, max_time_s=15.0)
        rows.append(row(SECTION, case, "largest output difference vs control c2d(zoh)+forced_response",
                        unit="rad or rad/s", servotraj=float(np.abs(y_cz - y_st).max()), anchor=label,
                        note="max over all four outputs"))
        rows.append(row(SECTION, case, "simulation time vs control c2d(zoh)+forced_response", unit="ms",
                        servotraj=t_st * 1e3, anchor=label, anchor_value=t_cz * 1e3, ratio=speedup(t_cz, t_st),
                        note="speed-up = control / servotraj"))
        y_cc = np.asarray(control_cont()).T
        t_cc = best_of(control_cont, reps, max_time_s=15.0)
        load = 2  # theta_l
        rows.append(row(SECTION, case, "largest load-angle diff. vs control forced_response (continuous)",
                        unit="rad", servotraj=float(np.abs(y_cc[:, load] - y_st[:, load]).max()), anchor=label,
                        note="control interpolates the input linearly between samples (not a ZOH): "
                             "this is the hold mismatch, not an error of either side"))
        rows.append(row(SECTION, case, "simulation time vs control forced_response (continuous)", unit="ms",
                        servotraj=t_st * 1e3, anchor=label, anchor_value=t_cc * 1e3, ratio=speedup(t_cc, t_st),
                        note="speed-up = control / servotraj"))
    except Unavailable as e:
        rows.append(missing(SECTION, case, "python-control side", str(e), anchor="control", status=UNAVAILABLE))
    return rows
