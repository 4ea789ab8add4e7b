"""Belt-drive planner (thesis Ch. 2 and App. D) as a Python API over the C++ core.

The pipeline: a minimum-time rest-to-rest reference r (trapezoid/triangle, or a jerk-limited
S-curve), sampled at T for a zero-order-hold servo; the modified taught data u = F r with
F = H/G_L (2.13)-(2.14), or an input shaper; exact ZOH simulation of the 4th-order belt model;
figures of merit of the load's motion. Every function takes and returns numpy arrays.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional

import numpy as np

from . import _core
from .config import Key, Schema
from .errors import InputError
from .thesis_tables import TABLE_2_1

__all__ = [
    "SCHEMA", "DEFAULT_DISTANCE", "params_from_settings", "plan_reference", "sample_reference",
    "belt_modes", "check_sample_time", "simulate_belt", "compensate", "rigid_compensate", "shaped_reference",
    "figures_of_merit", "high_pass", "BeltRun", "plan",
]

#: Demo move: half a revolution of the pulleys (the thesis gives no distance; servotraj's choice).
DEFAULT_DISTANCE = math.pi

#: The model's defaults are the C++ BeltParams' (Table 2.1 with servotraj's inertias).
_MODEL = _core.BeltParams()

#: Every key of ``servotraj belt``, with units and defaults (configs/belt.toml documents them): the
#: limits and the filter poles of Table 2.1 (thesis_tables), the model of BeltParams.
SCHEMA = Schema({
    "move": [
        Key("start", "float", 0.0, unit="rad", help="position at rest before the move",
            minimum=-1e6, maximum=1e6),
        Key("distance", "float", DEFAULT_DISTANCE, unit="rad", help="signed move distance (0: empty move)",
            flag="--distance", minimum=-1e6, maximum=1e6),
        Key("vmax", "float", TABLE_2_1.row("vmax").value, unit="rad/s", help="velocity limit of the reference",
            positive=True, flag="--vmax"),
        Key("amax", "float", TABLE_2_1.row("amax").value, unit="rad/s^2", help="acceleration limit of the reference",
            positive=True, flag="--amax"),
        Key("jerk", "float", 0.0, unit="rad/s^3", help="jerk limit, 0 for the trapezoid (S-curve if > 0)",
            nonnegative=True, flag="--jerk"),
    ],
    "model": [
        Key("Kp", "float", _MODEL.Kp, unit="1/s", help="position loop gain", positive=True),
        Key("Kv", "float", _MODEL.Kv, unit="N m s/rad", help="servo amplifier velocity gain Kv^g", positive=True),
        Key("KL", "float", _MODEL.KL, unit="N m/rad", help="belt angular spring constant", positive=True),
        Key("DL", "float", _MODEL.DL, unit="N m s/rad", help="load viscous damping", nonnegative=True),
        Key("JM", "float", _MODEL.JM, unit="kg m^2", help="motor + pulley inertia", positive=True),
        Key("JL", "float", _MODEL.JL, unit="kg m^2", help="load + pulley inertia", positive=True),
    ],
    "compensator": [
        Key("gamma", "float", -TABLE_2_1.row("gamma").value, unit="rad/s", help="desired filter poles at -gamma (2.14)",
            positive=True, flag="--gamma"),
        Key("shaper", "str", "none", help="input shaper instead of the compensator: zv, zvd, ei or none",
            choices=("none", "zv", "zvd", "ei"), flag="--shaper"),
        Key("ei_tolerance", "float", 0.05, help="EI shaper's vibration tolerance", positive=True, maximum=0.5),
    ],
    "simulation": [
        Key("sample_time", "float", 125e-6, unit="s", help="servo sampling time T", positive=True,
            flag="--sample-time"),
        Key("settle_window", "float", 1.0, unit="s", help="simulated time after the reference ends",
            positive=True, maximum=100.0),
        Key("tolerance", "float", 1e-4, unit="rad", help="settling tolerance on the load angle", positive=True),
    ],
})

#: Largest number of samples a run may simulate (memory and time guard).
MAX_SAMPLES = 20_000_000
# Positions are bounded (|start|, |distance| <= 1e6 rad) so that the 12 significant digits of
# trajectory.csv still resolve a sample's step (amax T^2 is ~7e-5 rad with Table 2.1's figures).


def params_from_settings(settings: Dict[str, Dict[str, Any]]) -> "_core.BeltParams":
    """BeltParams from the ``[model]`` table of validated settings."""
    m = settings["model"]
    p = _core.BeltParams(Kp=m["Kp"], Kv=m["Kv"], KL=m["KL"], DL=m["DL"], JM=m["JM"], JL=m["JL"])
    p.validate()
    return p


def plan_reference(start: float, distance: float, vmax: float, amax: float, jerk: float = 0.0) -> "_core.Profile":
    """The minimum-time reference: a trapezoid/triangle, or a 7-segment S-curve when ``jerk > 0``."""
    if jerk and jerk > 0:
        return _core.plan_scurve(start, distance, vmax, amax, jerk)
    return _core.plan_trapezoid(start, distance, vmax, amax)


def sample_reference(profile: "_core.Profile", sample_time: float, extra_samples: int = 0) -> np.ndarray:
    """Samples r(kT), k = 0..ceil(duration/T) + extra_samples (2.5)."""
    return np.asarray(_core.sample_profile(profile, sample_time, int(extra_samples)))


def belt_modes(params: "_core.BeltParams") -> Dict[str, Any]:
    """Poles of the belt model: the real ones and the lightly damped pair (frequency in Hz, damping)."""
    poles = np.asarray(_core.belt_model(params).poles())
    real = sorted(float(p.real) for p in poles if abs(p.imag) < 1e-6 * max(1.0, abs(p)))
    pairs = [p for p in poles if p.imag > 1e-6 * max(1.0, abs(p))]
    out: Dict[str, Any] = {"poles": [[float(p.real), float(p.imag)] for p in poles], "real_poles": real}
    if pairs:
        wn = max(abs(p) for p in pairs)
        pair = [p for p in pairs if abs(p) == wn][0]
        out.update(belt_mode_hz=float(wn / (2 * math.pi)), belt_mode_damping=float(-pair.real / wn),
                   belt_mode_sigma=float(pair.real), belt_mode_omega_d=float(pair.imag))
    return out


def check_sample_time(params: "_core.BeltParams", gamma: float, sample_time: float) -> None:
    """Refuse a sample time too coarse for the model: T must be below the Nyquist limit pi/w of the
    fastest mode, the belt mode (or the filter poles at -gamma if faster)."""
    poles = np.asarray(_core.belt_model(params).poles())
    w = max(float(np.max(np.abs(poles))), gamma)
    limit = math.pi / w
    if sample_time >= limit:
        which = f"the belt mode at {w / (2 * math.pi):.4g} Hz" if w > gamma else f"the filter poles at -{gamma:g} rad/s"
        raise InputError(f"[simulation] sample_time (--sample-time): {sample_time:g} s is too coarse for the model: "
                         f"{which} needs T < {limit:.4g} s (Nyquist)")


def simulate_belt(params: "_core.BeltParams", u: np.ndarray, sample_time: float,
                  u_before: float) -> Dict[str, np.ndarray]:
    """Exact ZOH simulation of the 4th-order belt model under held u[k], from rest at u_before.

    Returns arrays theta_m, omega_m, alpha_m (motor acceleration just after each sample), theta_l,
    omega_l, and omega_rigid (motor velocity of the rigid-belt model under the same u).
    """
    u = np.asarray(u, dtype=float)
    model = _core.belt_model(params)
    y = np.asarray(_core.simulate_from_rest(model, _core.discretize_zoh(model, sample_time), u, u_before))
    rigid = _core.rigid_belt_model(params)
    yr = np.asarray(_core.simulate_from_rest(rigid, _core.discretize_zoh(rigid, sample_time), u, u_before))
    A, B = np.asarray(model.A), np.asarray(model.B)
    alpha_m = y @ A[1, :] + B[1, 0] * u
    return {"theta_m": y[:, 0], "omega_m": y[:, 1], "alpha_m": alpha_m, "theta_l": y[:, 2], "omega_l": y[:, 3],
            "omega_rigid": yr[:, 1]}


def compensate(params: "_core.BeltParams", gamma: float, r: np.ndarray, sample_time: float) -> np.ndarray:
    """Modified taught data u = F r, F = H/G_L (2.13), exactly discretised: r linear between samples,
    u[k] the mean of the continuous F r over [kT, (k+1)T) (the held value with the same impulse)."""
    return np.asarray(_core.compensate(params, gamma, np.asarray(r, dtype=float), sample_time))


def rigid_compensate(params: "_core.BeltParams", gamma: float, r: np.ndarray, sample_time: float) -> np.ndarray:
    """u = (H/G_rigid) r: a compensator of the delay dynamics only, blind to the belt (for comparison)."""
    f = _core.inverse_filter_state_space(_core.rigid_belt_transfer(params), gamma)
    return np.asarray(_core.apply_filter(f, _core.discretize_filter(f, sample_time), np.asarray(r, dtype=float), 0))


def shaped_reference(profile: "_core.Profile", shaper: "_core.InputShaper", sample_time: float, n: int) -> np.ndarray:
    """n samples of the reference convolved with the shaper's impulses (exact impulse times)."""
    return np.asarray(_core.shape_profile(profile, shaper, sample_time, int(n)))


def _residual_vibration(tau: np.ndarray, err: np.ndarray, modes: Dict[str, Any], gamma: Optional[float]):
    """Oscillating part of err(tau) after the reference ends, by least squares on the exact form of the
    response once the input is constant or decays like the filter: e^{p tau} for the real poles,
    tau^j e^{-gamma tau} (j < 4) for the filter's tail, and the damped sinusoid of the belt mode.
    Returns (peak-to-peak of the sinusoid part, rms of the fit residual)."""
    if tau.size < 8 or "belt_mode_sigma" not in modes:
        return 0.0, 0.0
    cols = [np.exp(p * tau) for p in modes["real_poles"]]
    if gamma:
        cols += [(gamma * tau) ** j * np.exp(-gamma * tau) for j in range(4)]
    cols.append(np.ones_like(tau))
    env = np.exp(modes["belt_mode_sigma"] * tau)
    wd = modes["belt_mode_omega_d"]
    osc = [env * np.cos(wd * tau), env * np.sin(wd * tau)]
    M = np.column_stack(cols + osc)
    scale = np.max(np.abs(M), axis=0)
    scale[scale == 0] = 1.0
    coef, *_ = np.linalg.lstsq(M / scale, err, rcond=None)
    coef = coef / scale
    vib = coef[-2] * osc[0] + coef[-1] * osc[1]
    resid = err - M @ coef
    return float(vib.max() - vib.min()), float(np.sqrt(np.mean(resid ** 2)))


def high_pass(x: np.ndarray, sample_time: float, cutoff_hz: float, order: int = 4) -> np.ndarray:
    """Zero-phase high-pass of x: gain (f/fc)^2n / (1 + (f/fc)^2n) (a Butterworth magnitude), applied by
    FFT to the even extension of x so that its two ends do not jump."""
    x = np.asarray(x, dtype=float)
    n = x.size
    if n < 4:
        return np.zeros_like(x)
    X = np.fft.rfft(np.concatenate([x, x[::-1]]))
    f = np.fft.rfftfreq(2 * n, sample_time)
    g = (f / cutoff_hz) ** (2 * order)
    return np.fft.irfft(X * (g / (1 + g)), 2 * n)[:n]


def figures_of_merit(t: np.ndarray, r: np.ndarray, u: np.ndarray, sim: Dict[str, np.ndarray], target: float,
                     distance: float, t_end: float, tolerance: float, modes: Dict[str, Any],
                     gamma: Optional[float], sample_time: float) -> Dict[str, Any]:
    """Figures of merit of one simulated move (issue 2, point 5).

    - ``duration_s``: time until the input's reference ends (t_end);
    - ``max_tracking_error_rad``: max |theta_l - r| over the run;
    - ``overshoot_rad``: how far theta_l goes past the target (>= 0);
    - ``residual_vibration_rad``: peak-to-peak of the belt-mode oscillation in theta_l after t_end
      (the smooth lag is fitted out, see _residual_vibration), with the fit residual;
    - ``settling_time_s``: from t_end until |theta_l - target| <= tolerance for good (None: not within the window);
    - ``motor_velocity_spike_rad_s``: peak of the motor velocity's content above half the belt-mode
      frequency (high_pass), the spikes at acceleration changes of Sec. 2.3, with the time of the peak;
    - ``motor_departure_from_rigid_rad_s``: max |omega_m - omega_rigid|, the motor velocity's departure
      from the rigid-belt model (the 2nd-order view that cannot show the spikes);
    - peak motor velocity and acceleration, and the input's sampled peak velocity and acceleration.
    """
    theta_l = sim["theta_l"]
    sign = 1.0 if distance >= 0 else -1.0
    err = theta_l - target
    after = t >= t_end - 1e-12
    vib, fit_rms = _residual_vibration(t[after] - t_end, err[after], modes, gamma)
    outside = np.nonzero(np.abs(err) > tolerance)[0]
    if outside.size == 0:
        settling: Optional[float] = 0.0
    elif outside[-1] == len(t) - 1:
        settling = None
    else:
        settling = max(0.0, float(t[outside[-1] + 1] - t_end))
    cutoff = 0.5 * modes.get("belt_mode_hz", 0.25 / sample_time)
    spike = np.abs(high_pass(sim["omega_m"], sample_time, cutoff))
    k_spike = int(np.argmax(spike)) if spike.size else 0
    du = np.diff(u) / sample_time
    ddu = np.diff(u, 2) / sample_time ** 2
    return {
        "duration_s": float(t_end),
        "max_tracking_error_rad": float(np.max(np.abs(theta_l - r))),
        "overshoot_rad": float(max(0.0, np.max(sign * err))),
        "residual_vibration_rad": vib,
        "vibration_fit_rms_rad": fit_rms,
        "settling_time_s": settling,
        "final_error_rad": float(err[-1]),
        "motor_velocity_spike_rad_s": float(spike[k_spike]) if spike.size else 0.0,
        "motor_velocity_spike_time_s": float(t[k_spike]) if spike.size else 0.0,
        "motor_departure_from_rigid_rad_s": float(np.max(np.abs(sim["omega_m"] - sim["omega_rigid"]))),
        "motor_peak_velocity_rad_s": float(np.max(np.abs(sim["omega_m"]))),
        "motor_peak_acceleration_rad_s2": float(np.max(np.abs(sim["alpha_m"]))),
        "input_peak_velocity_rad_s": float(np.max(np.abs(du))) if du.size else 0.0,
        "input_peak_acceleration_rad_s2": float(np.max(np.abs(ddu))) if ddu.size else 0.0,
    }


@dataclass
class BeltRun:
    """Everything one belt plan produced (a :class:`servotraj.planner.Plan`): the written samples,
    the summary, and the other variants."""

    trajectory: Dict[str, np.ndarray]  #: t, r, u, theta_m, theta_l (what trajectory.csv holds)
    figures: Dict[str, Any]  #: what summary.json holds
    variants: Dict[str, Dict[str, np.ndarray]] = field(default_factory=dict)  #: u and sim per variant

    def columns(self) -> Dict[str, np.ndarray]:
        """The trajectory.csv columns: t (s), r, u, theta_m, theta_l (rad)."""
        return self.trajectory

    def summary(self) -> Dict[str, Any]:
        """What summary.json holds: the move, the model, figures of merit per variant, the limits."""
        return self.figures

    def write_plots(self, out_dir: Path) -> List[Path]:
        """Figs. 2.10-2.12 as PNG files in ``out_dir``."""
        from .plots_belt import write_plots

        return write_plots(out_dir, self)


def _check_settle_window(u: np.ndarray, target: float, distance: float, window: float,
                         u_end_with: Callable[[float], float]) -> None:
    """InputError naming [simulation] settle_window when the compensated command F r has not come
    to the target by the window's end (F's tail outlasts the reference), with a window that does."""
    bound = 1e-6 * max(1.0, abs(distance))  # the bound `servotraj verify` puts on |u[-1] - target|
    if abs(u[-1] - target) <= bound:
        return
    enough = window
    while enough < 1e4:
        enough *= 2.0
        if abs(u_end_with(enough) - target) <= bound:
            break
    raise InputError(f"[simulation] settle_window: {window:g} s is too short for the compensated command to settle "
                     f"(it ends {abs(u[-1] - target):.3g} rad from the target, bound {bound:.3g} rad); "
                     f"{enough:g} s is enough")

def plan(settings: Optional[Dict[str, Dict[str, Any]]] = None, plant: Optional["_core.BeltParams"] = None) -> BeltRun:
    """Plan, compensate (or shape), simulate and measure one move from validated settings (:data:`SCHEMA`;
    its defaults when None).

    The compensator and the shaper are designed on the ``[model]`` parameters; ``plant`` (default: the
    same) is the belt that is simulated, to measure robustness to a model error (e.g. KL off by 20%).
    """
    if settings is None:
        settings = SCHEMA.defaults()
    mv, comp, simcfg = settings["move"], settings["compensator"], settings["simulation"]
    params = params_from_settings(settings)
    T, gamma = simcfg["sample_time"], comp["gamma"]
    check_sample_time(params, gamma, T)
    if plant is not None:
        plant.validate()
        check_sample_time(plant, gamma, T)
    sim_params = plant if plant is not None else params
    # The response after the reference ends is made of the simulated plant's modes.
    plant_modes = belt_modes(sim_params)
    profile = plan_reference(mv["start"], mv["distance"], mv["vmax"], mv["amax"], mv["jerk"])
    modes = belt_modes(params)
    shaper = None
    if comp["shaper"] != "none":
        if "belt_mode_hz" not in modes:
            raise InputError("[compensator] shaper: the model has no oscillatory mode to tune a shaper to")
        shaper = _core.make_shaper(comp["shaper"], modes["belt_mode_hz"], modes["belt_mode_damping"],
                                   comp["ei_tolerance"])
    shaper_s = shaper.duration_s() if shaper is not None else 0.0
    window = simcfg["settle_window"]
    # Count in floats first: a move of 1e300 s (tiny vmax) must be refused, not overflow int().
    n_total = profile.duration_s / T + (shaper_s + window) / T + 3.0
    if not n_total <= MAX_SAMPLES:
        raise InputError(f"[simulation] sample_time (--sample-time): {T:g} s gives {n_total:.3g} samples for a "
                         f"{profile.duration_s:.3g} s move, more than {MAX_SAMPLES}")
    extra = int(math.ceil((shaper_s + window) / T))
    r = sample_reference(profile, T, extra)
    t = np.arange(r.size) * T
    target = mv["start"] + mv["distance"]
    variants: Dict[str, Dict[str, np.ndarray]] = {}
    figures: Dict[str, Any] = {}
    inputs = {"compensated": (compensate(params, gamma, r, T), profile.duration_s, gamma),
              "uncompensated": (r.copy(), profile.duration_s, None),
              "rigid_compensated": (rigid_compensate(params, gamma, r, T), profile.duration_s, gamma)}
    _check_settle_window(inputs["compensated"][0], target, mv["distance"], window,
                         lambda w: compensate(params, gamma,
                                              sample_reference(profile, T, int(math.ceil((shaper_s + w) / T))), T)[-1])
    if shaper is not None:
        inputs["shaped"] = (shaped_reference(profile, shaper, T, r.size), profile.duration_s + shaper_s, None)
    for name, (u, t_end, g) in inputs.items():
        sim = simulate_belt(sim_params, u, T, mv["start"])
        variants[name] = {"u": u, **sim}
        figures[name] = figures_of_merit(t, r, u, sim, target, mv["distance"], t_end, simcfg["tolerance"], plant_modes,
                                         g, T)
    written = "shaped" if shaper is not None else "compensated"
    w = variants[written]
    columns = {"t": t, "r": r, "u": w["u"], "theta_m": w["theta_m"], "theta_l": w["theta_l"]}
    m = settings["model"]
    summary: Dict[str, Any] = {
        "planner": "belt",
        "duration_s": float(profile.duration_s),
        "profile": "scurve" if mv["jerk"] > 0 else ("triangle" if profile.peak_velocity_rad_s < mv["vmax"] * (1 - 1e-12)
                                                     and mv["distance"] != 0 else "trapezoid"),
        "start_rad": mv["start"], "distance_rad": mv["distance"], "target_rad": target,
        "peak_velocity_rad_s": float(profile.peak_velocity_rad_s),
        "input": "compensator" if shaper is None else f"shaper:{comp['shaper']}",
        "params": {"Kp": m["Kp"], "Kv": m["Kv"], "KL": m["KL"], "DL": m["DL"], "JM": m["JM"], "JL": m["JL"],
                   "gamma": gamma, "vmax": mv["vmax"], "amax": mv["amax"], "sample_time": T,
                   "jerk": mv["jerk"] if mv["jerk"] > 0 else None, "shaper": comp["shaper"],
                   "ei_tolerance": comp["ei_tolerance"], "tolerance": simcfg["tolerance"],
                   "settle_window": window},
        "limits": {"vmax": mv["vmax"], "amax": mv["amax"], "jerk": mv["jerk"] if mv["jerk"] > 0 else None,
                   "sample_time": T, "start": mv["start"], "distance": mv["distance"],
                   "duration_s": float(profile.duration_s), "u_within_limits": shaper is not None},
        "model": modes,
        "plant": None if plant is None else {"Kp": plant.Kp, "Kv": plant.Kv, "KL": plant.KL, "DL": plant.DL,
                                             "JM": plant.JM, "JL": plant.JL, **belt_modes(plant)},
        "shaper": None if shaper is None else {"name": shaper.name, "amplitudes": list(shaper.amplitudes),
                                               "times_s": list(shaper.times_s)},
        **figures,
    }
    return BeltRun(trajectory=columns, figures=summary, variants=variants)
