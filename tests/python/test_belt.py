"""servotraj.belt: profile, models, simulation, compensator and figures of merit, with real numbers."""
import math

import numpy as np
import pytest

import servotraj
from servotraj import belt
from servotraj.verify import verify_plan
from servotraj.io import jsonable

VMAX, AMAX, T = 24.0, 4314.0, 125e-6


def settings(**over):
    s = belt.SCHEMA.defaults()
    for table, values in over.items():
        s[table].update(values)
    return s


@pytest.fixture(scope="module")
def demo():
    return belt.plan(belt.SCHEMA.defaults())


def test_vectorised_durations_match_the_closed_form():
    rng = np.random.default_rng(1)
    d = rng.uniform(-5, 5, 10_000)
    v = rng.uniform(0.1, 50, d.size)
    a = rng.uniform(1, 1e4, d.size)
    got = servotraj.trapezoid_durations(d, v, a)
    ad = np.abs(d)
    want = np.where(ad <= v * v / a, 2 * np.sqrt(ad / a), ad / v + v / a)
    assert np.max(np.abs(got - want) / np.maximum(want, 1e-300)) < 1e-14
    assert servotraj.trapezoid_duration(math.pi, VMAX, AMAX) == pytest.approx(math.pi / VMAX + VMAX / AMAX, rel=1e-15)


def test_profile_arrays_and_sampling():
    p = belt.plan_reference(0.5, -1.0, VMAX, AMAX)
    t = np.linspace(0, p.duration_s, 101)
    assert np.max(np.abs(p.velocities(t))) <= VMAX * (1 + 1e-12)
    assert p.positions(np.array([p.duration_s]))[0] == pytest.approx(-0.5, abs=1e-15)
    r = belt.sample_reference(p, T, 5)
    assert r.size == math.ceil(p.duration_s / T) + 6 and r[0] == 0.5 and r[-1] == pytest.approx(-0.5)


def test_modes_are_the_documented_poles():
    m = belt.belt_modes(servotraj.BeltParams())
    assert m["real_poles"] == pytest.approx([-79.778, -14.428], rel=1e-4)
    assert m["belt_mode_hz"] == pytest.approx(441.29, rel=1e-4)
    assert m["belt_mode_damping"] == pytest.approx(0.0292, rel=2e-3)


def test_simulation_agrees_with_the_analytic_solution():
    p = servotraj.BeltParams()
    r = belt.sample_reference(belt.plan_reference(0.0, math.pi, VMAX, AMAX), T, 400)
    u = belt.compensate(p, 130.0, r, T)
    sim = belt.simulate_belt(p, u, T, 0.0)
    t = np.arange(u.size) * T
    an = servotraj.analytic_response(servotraj.step_response(servotraj.belt_load_transfer(p)), u, T, 0.0, t)
    assert np.max(np.abs(an - sim["theta_l"])) < 1e-9


def test_vibration_estimator_separates_ringing_from_lag():
    modes = belt.belt_modes(servotraj.BeltParams())
    tau = np.arange(0, 0.5, T)
    lag = -0.3 * np.exp(modes["real_poles"][1] * tau) + 0.05 * (130 * tau) ** 2 * np.exp(-130 * tau)
    ring = 1e-3 * np.exp(modes["belt_mode_sigma"] * tau) * np.sin(modes["belt_mode_omega_d"] * tau + 0.4)
    pp, _ = belt._residual_vibration(tau, lag + ring, modes, 130.0)
    assert pp == pytest.approx(ring.max() - ring.min(), rel=1e-4)
    pp0, rms0 = belt._residual_vibration(tau, lag, modes, 130.0)
    assert pp0 < 1e-12 and rms0 < 1e-12  # filter lag alone is not vibration


def test_compensated_versus_uncompensated_figures(demo):
    c, u = demo.summary()["compensated"], demo.summary()["uncompensated"]
    assert demo.summary()["duration_s"] == pytest.approx(math.pi / VMAX + VMAX / AMAX, rel=1e-14)
    # The compensated load follows H r: its ramp lag is 4 vmax / gamma.
    assert c["max_tracking_error_rad"] == pytest.approx(4 * VMAX / 130.0, rel=2e-3)
    # Uncompensated: the slow servo lag, about vmax/Kp (1 + DL/Kv) at cruise.
    assert u["max_tracking_error_rad"] > 1.5
    assert c["overshoot_rad"] < 1e-9 and u["overshoot_rad"] < 1e-9
    assert c["settling_time_s"] == pytest.approx(0.1058, abs=1e-3)
    assert u["settling_time_s"] > 6 * c["settling_time_s"]
    # Belt-mode ringing: small with these gains (the slow loop smooths r), but six orders above the
    # compensated load's, which is at rounding level.
    assert 1e-7 < u["residual_vibration_rad"] < 1e-5
    assert c["residual_vibration_rad"] < 1e-11
    assert u["vibration_fit_rms_rad"] < 1e-9 and c["vibration_fit_rms_rad"] < 1e-8


def test_motor_velocity_spike_sits_at_the_acceleration_changes(demo):
    # The belt-mode content of the motor velocity appears right after the acceleration jumps of r.
    switches = belt.plan_reference(0.0, math.pi, VMAX, AMAX).switch_times()
    u = demo.summary()["uncompensated"]
    assert np.min(np.abs(u["motor_velocity_spike_time_s"] - switches)) < 0.01
    assert u["motor_velocity_spike_rad_s"] > 10 * demo.summary()["compensated"]["motor_velocity_spike_rad_s"]
    # The high-pass keeps a 441 Hz sinusoid and removes a 20 Hz one.
    t = np.arange(0, 0.2, T)
    x = np.sin(2 * np.pi * 20 * t) + 1e-3 * np.sin(2 * np.pi * 441 * t)
    y = belt.high_pass(x, T, 220.0)
    assert np.max(np.abs(y[400:-400] - 1e-3 * np.sin(2 * np.pi * 441 * t[400:-400]))) < 2e-4


def test_demo_plan_passes_its_verification_and_runs_past_the_end(demo):
    report = verify_plan(demo.columns(), jsonable(demo.summary()))
    assert report.ok, report.text()
    assert demo.columns()["t"][-1] >= demo.summary()["duration_s"] + 1.0 - T


def test_shaper_option_adds_the_shaped_figures_and_keeps_limits_on_u():
    run = belt.plan(settings(compensator={"shaper": "zvd"}))
    s = run.summary()
    assert s["input"] == "shaper:zvd"
    td = 1 / (s["model"]["belt_mode_hz"] * math.sqrt(1 - s["model"]["belt_mode_damping"] ** 2))
    assert s["shaped"]["duration_s"] == pytest.approx(s["duration_s"] + td, rel=1e-12)
    assert s["shaper"]["amplitudes"][1] == pytest.approx(0.5, abs=0.03)
    assert s["shaped"]["residual_vibration_rad"] < s["uncompensated"]["residual_vibration_rad"] / 10
    report = verify_plan(run.columns(), jsonable(s))
    assert report.ok and any("of u" in c.name for c in report.checks)


def test_jerk_option_plans_the_s_curve():
    run = belt.plan(settings(move={"jerk": 2e6}))
    s = run.summary()
    assert s["profile"] == "scurve"
    assert s["duration_s"] == pytest.approx(math.pi / VMAX + VMAX / AMAX + AMAX / 2e6, rel=1e-14)
    assert verify_plan(run.columns(), jsonable(s)).ok


def test_zero_distance_negative_distance_and_offset_start():
    empty = belt.plan(settings(move={"distance": 0.0, "start": 1.0}))
    assert empty.summary()["duration_s"] == 0.0
    assert np.all(empty.columns()["r"] == 1.0) and np.allclose(empty.columns()["theta_l"], 1.0, atol=1e-12)
    assert empty.summary()["compensated"]["settling_time_s"] == 0.0
    back = belt.plan(settings(move={"distance": -0.1, "start": 2.0}))
    assert back.summary()["profile"] == "triangle"
    assert back.summary()["duration_s"] == pytest.approx(2 * math.sqrt(0.1 / AMAX), rel=1e-14)
    assert back.columns()["theta_l"][-1] == pytest.approx(1.9, abs=1e-4)
    assert back.summary()["compensated"]["overshoot_rad"] < 1e-9
    assert verify_plan(back.columns(), jsonable(back.summary())).ok


def test_sample_time_too_coarse_is_refused():
    with pytest.raises(servotraj.InputError, match="too coarse.*441.*Nyquist"):
        belt.plan(settings(simulation={"sample_time": 2e-3}))


def test_model_error_on_kl_shows_the_robustness_of_each_input():
    # Designed on the nominal belt, simulated on a belt 20% stiffer: F = H/G_L no longer cancels the
    # belt mode exactly and the load rings; the ZVD shaper is the robust one of the shapers.
    nominal = servotraj.BeltParams()
    stiff = servotraj.BeltParams(KL=1.2 * nominal.KL)
    c = belt.plan(settings(), plant=stiff).summary()
    assert c["plant"]["KL"] == pytest.approx(1.2 * 51.3)
    nominal = belt.plan(settings()).summary()["compensated"]["residual_vibration_rad"]
    assert c["compensated"]["residual_vibration_rad"] > 1e3 * nominal
    assert c["compensated"]["overshoot_rad"] < 1e-6
    zv = belt.plan(settings(compensator={"shaper": "zv"}), plant=stiff).summary()["shaped"]
    zvd = belt.plan(settings(compensator={"shaper": "zvd"}), plant=stiff).summary()["shaped"]
    assert zvd["residual_vibration_rad"] < zv["residual_vibration_rad"]


def test_regression_huge_distance_is_bad_input_not_overflow():
    # --distance 1e308 used to end in OverflowError (int(inf) samples) with a traceback.
    s = belt.SCHEMA.defaults()
    s["move"]["vmax"] = 1e-300
    with pytest.raises(servotraj.InputError, match=r"samples for a .* move, more than 20000000"):
        belt.plan(s)
    with pytest.raises(servotraj.InputError, match=r"\[move\] distance: must be <= 1e\+06"):
        belt.SCHEMA.load(overrides={"move": {"distance": 1e308}})
    with pytest.raises(servotraj.InputError, match=r"\[move\] start: must be >= -1e\+06"):
        belt.SCHEMA.load(overrides={"move": {"start": -1e300}})


def test_regression_move_shorter_than_one_sample_verifies():
    # amax = vmax = 1e300 plans a move far shorter than T: it arrives at sample 1, which the verifier
    # used to refuse (it looked for the target from sample ceil(duration/T - 1e-9) = 0).
    s = belt.SCHEMA.defaults()
    s["move"].update(vmax=1e300, amax=1e300)
    run = belt.plan(s)
    assert run.columns()["r"][0] == 0.0 and run.columns()["r"][1] == pytest.approx(math.pi, rel=1e-15)
    report = verify_plan(run.columns(), jsonable(run.summary()))
    assert report.ok, report.text()
