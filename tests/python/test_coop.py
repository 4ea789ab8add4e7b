"""servotraj.coop: the Chapter 3 planner through its Python API, checked with independent numpy code."""
import numpy as np
import pytest

import servotraj
from servotraj import _core
from servotraj.coop import SCHEMA, plan
from servotraj.urdf import arm_from_urdf

FK_TOL_M = 1e-9  # own FK against the written end effectors
OBJECTIVE_TOL_M = 2e-4  # relative motion against the objective between knots (measured about 0.11 mm)


def _fk(q, l2, l3, base, mirrored):
    x = l2 * np.sin(q[:, 0]) + l3 * np.sin(q[:, 0] + q[:, 1])
    y = l2 * np.cos(q[:, 0]) + l3 * np.cos(q[:, 0] + q[:, 1])
    return np.column_stack([base[0] + (-x if mirrored else x), base[1] + y])


def _acc(q, ts):
    return np.abs(np.diff(np.concatenate([q[:1], q, q[-1:]]), 2, axis=0)) / ts ** 2


@pytest.fixture(scope="module")
def default_plan():
    return plan()


def test_fk_of_output_angles_reproduces_the_objective(default_plan):
    c = default_plan.columns()
    qa = np.column_stack([c["alpha_a"], c["beta_a"]])
    qb = np.column_stack([c["alpha_b"], c["beta_b"]])
    pa = _fk(qa, 0.27, 0.23, (0.0, 0.0), False)
    pb = _fk(qb, 0.25, 0.215, (0.5, 0.0), True)
    assert np.abs(pa - np.column_stack([c["xa"], c["ya"]])).max() < FK_TOL_M
    assert np.abs(pb - np.column_stack([c["xb"], c["yb"]])).max() < FK_TOL_M
    rel = default_plan.locus_start + (pa - pa[0]) - (pb - pb[0])
    # Objective: the S locus (radius 1 cm) under the trapezoid, after the 0.1 s lead-in.
    locus = servotraj.make_s_locus(0.01)
    L, vmax, amax = locus.length, 0.035, 0.08
    total = L / vmax + vmax / amax
    t = np.clip(c["t"] - 0.1, 0, total)
    ta = vmax / amax
    s = np.where(t <= ta, 0.5 * amax * t ** 2, np.where(t <= total - ta, 0.5 * amax * ta ** 2 + vmax * (t - ta),
                                                        L - 0.5 * amax * (total - t) ** 2))
    obj = locus.positions(s)
    err = np.linalg.norm(rel - obj, axis=1)
    assert err.max() < OBJECTIVE_TOL_M
    assert err.max() > 1e-5  # the quartic does leave the path between knots (about 0.11 mm)


def test_every_sampled_joint_acceleration_within_3f(default_plan):
    c = default_plan.columns()
    q = np.column_stack([c["alpha_a"], c["beta_a"], c["alpha_b"], c["beta_b"]])
    acc = _acc(q, 0.002).max(axis=0)
    assert np.all(acc <= 0.9 * (1 + 1e-9))
    assert acc.max() > 0.85  # the bound is used, not just respected


def test_cooperative_beats_single_arm_under_the_thesis_discipline(default_plan):
    s = default_plan.summary()
    assert s["duration_s"] == pytest.approx(2.8, abs=1e-9)  # lead-in + 27 segments
    assert s["duration_s"] < s["mono_duration_s"]
    assert s["max_err_x_m"]["cooperative"] < s["max_err_x_m"]["single_arm"] / 3
    assert s["max_err_y_m"]["cooperative"] < s["max_err_y_m"]["single_arm"] / 3


def test_single_arm_baseline_meets_its_limits_on_its_samples():
    locus = servotraj.make_s_locus(0.01)
    inp = _core.MonoInput()
    inp.arm, inp.accel_limit_rad_s2, inp.speed_limit_m_s, inp.sample_time_s = _core.performer_mk2(), 0.9, 0.035, 0.002
    inp.start_m = [0.25, 0.30]
    r = _core.mono_min_time(locus, inp)
    q, p = r.q, r.p
    assert _acc(q, 0.002).max() <= 0.9
    assert (np.linalg.norm(np.diff(p, axis=0), axis=1) / 0.002).max() <= 0.035 * (1 + 1e-9)
    assert np.linalg.norm(p[-1] - (np.array([0.25, 0.30]) + locus.end - locus.start)) < 1e-12
    assert 2.0 < r.duration_s < 2.6  # about 2.35 s (docs/assumptions.md)


def test_thesis_bisection_breaks_its_limit(default_plan):
    th = default_plan.summary()["single_arm"]["thesis_bisection_a"]
    assert th["max_ratio_to_limit"] > 1.0 and th["fraction_above_limit"] > 0.0


def test_node_counts_with_and_without_shortlisting_are_measured():
    counts = {}
    settings = SCHEMA.defaults()
    settings["search"]["allowance"] = 0.1
    modes = (("off", _core.Shortlist.Off), ("prune", _core.Shortlist.Prune), ("order", _core.Shortlist.Order))
    for name, mode in modes:
        r = plan(settings, shortlist=mode, baselines=False)
        counts[name] = r.raw.search.stats.nodes_generated
    assert counts["prune"] < counts["off"]
    assert counts["order"] == counts["off"]  # ordering keeps every feasible child
    print("nodes generated:", counts)


def test_closed_form_ik_agrees_with_kdl():
    for params in (_core.performer_mk2(), _core.performer_mk3()):
        arm = _core.Arm(params)
        for p in ([0.25, 0.30], [0.2, 0.35], [0.3, 0.25]):
            q = arm.ik(p)
            qk = arm.ik_kdl(p, q + 0.03)
            assert np.allclose(q, qk, atol=1e-6)
            assert np.allclose(arm.fk_kdl(q), p, atol=1e-12)
        assert arm.ik([5.0, 5.0]) is None


def test_urdf_reader_builds_the_arm_and_refuses_non_planar_chains(tmp_path):
    def urdf(axis2="0 0 1", joints=2):
        j3 = ('<joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>'
              '<origin xyz="0 0.1 0"/><axis xyz="0 0 1"/></joint>') if joints == 3 else ""
        tool_parent = "l3" if joints == 3 else "l2"
        l3 = '<link name="l3"/>' if joints == 3 else ""
        return f"""<robot name="r"><link name="base"/><link name="l1"/><link name="l2"/>{l3}<link name="tool"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/></joint>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0.27 0"/><axis xyz="{axis2}"/></joint>
{j3}<joint name="tcp" type="fixed"><parent link="{tool_parent}"/><child link="tool"/><origin xyz="0 0.23 0"/></joint></robot>"""  # noqa: E501
    p = tmp_path / "arm.urdf"
    p.write_text(urdf())
    a = arm_from_urdf(p)
    assert (a.l2_m, a.l3_m) == pytest.approx((0.27, 0.23))
    assert a.mirrored  # +z axes turn counter-clockwise: the mirrored arm of (3.1)
    # The arm built from the URDF has the FK of its KDL chain: (3.12), mirrored.
    q = np.array([0.4, 0.9])
    x = 0.27 * np.sin(0.4) + 0.23 * np.sin(1.3)
    assert np.allclose(_core.Arm(a).fk_kdl(q), [-x, 0.27 * np.cos(0.4) + 0.23 * np.cos(1.3)], atol=1e-12)
    p.write_text(urdf(axis2="0 0 -1"))
    with pytest.raises(servotraj.InputError, match="opposite"):
        arm_from_urdf(p)
    p.write_text(urdf(axis2="1 0 0"))
    with pytest.raises(servotraj.InputError, match="non-planar"):
        arm_from_urdf(p)
    p.write_text(urdf(joints=3))
    with pytest.raises(servotraj.InputError, match="2 revolute"):
        arm_from_urdf(p)


def test_documented_config_equals_the_defaults(repo):
    assert SCHEMA.load(repo / "configs" / "coop.toml") == SCHEMA.defaults()


def test_schema_defaults_are_the_issue_keys():
    assert set(SCHEMA.tables) == {"robot_a", "robot_b", "cooperative", "search", "servo"}
    # The issue's keys, plus urdf (a planar two-link chain from a URDF file gives links and mirrored),
    # plus issue 14's minimum-time objective and its joint bounds on the samples.
    assert set(SCHEMA.tables["robot_a"]) == {"links", "base", "mirrored", "elbow", "joint_accel_limit", "urdf",
                                             "joint_accel_max", "joint_vel_max"}
    # Issue 15: a CSV locus's corner fillet and length unit.
    assert set(SCHEMA.tables["cooperative"]) == {"locus", "fillet", "units", "objective", "vmax", "amax", "start",
                                                 "segment_time",
                                                 "sample_time"}
    assert set(SCHEMA.tables["search"]) == {"grid", "allowance", "node_budget", "time_budget"}
    assert set(SCHEMA.tables["servo"]) == {"kp", "kv"}


def test_regression_short_segment_between_two_corners_plans(tmp_path):
    # A 6e-8 m piece between two reversals made the single-arm baseline divide by zero and cast
    # inf to a sample count: servotraj coop died with a segmentation fault (found by hypothesis).
    from servotraj import coop as coop_api
    from servotraj.io import jsonable
    from servotraj.verify import verify_plan

    p = tmp_path / "seg.csv"
    p.write_text("x,y\n5.960464477539063e-08,-0.005732033231935742\n-0.0,4.758328897212133e-247\n"
                 "5.960464477539063e-08,-2.2250738585072014e-308\n-0.008921548142645699,2.225073858507e-311\n")
    s = coop_api.SCHEMA.load(overrides={"cooperative": {"locus": str(p)}})
    r = coop_api.plan(s)
    assert r.summary()["mono_duration_s"] > 0
    assert verify_plan(r.columns(), jsonable(r.summary())).ok
