"""servotraj: offline trajectory planning for servo-driven machines.

The compiled core lives in :mod:`servotraj._core`; this package re-exports its public names (the
explicit list below, which tests/python/test_stubs.py keeps equal to the extension's) and adds the
Python API surface, the CLI, I/O, configs and plots.
"""
from . import _core  # noqa: F401  (servotraj._core stays reachable as an attribute)
from ._core import (  # noqa: F401
    Arm, ArmParams, BeltParams, BlendedLocus, CompensatorHold, CoopHold, CoopMinTimeInput,
    CoopMinTimePlan, CoopMovers, CoopPlan, CoopPlanInput, CoopSearchInput, CoopSearchResult,
    CoopSearchStats, DiscreteFilter, DiscreteStateSpace, Elbow, InputError, InputShaper, JointLimits,
    JointServoParams, Locus, MintimeInput, MintimeResult, MintimeStats, MintimeVariant, MonoComparison,
    MonoInput, MonoTrajectory, NoSolutionError, PathLimits, Profile, ProfileSegment, ProfileState,
    QuarticSamples, RobotAxisLimits, Segment, SegmentKind, ServotrajError, Shortlist, StateSpace,
    StepResponse, ThesisBisection, TimeOptimalLimit, TimeOptimalProfile, TransferFunction,
    analytic_response, apply_filter, belt_load_transfer, belt_model, belt_motor_transfer, blend_corners,
    blend_corners_detailed, compensate, compensator_state_space, compensator_transfer, csv_parse_rows, csv_rows,
    desired_filter,
    discretize_filter, discretize_zoh, first_order_model, interpolate_quartic, inverse_filter_state_space,
    make_circle, make_polyline, make_rounded_rectangle, make_s_locus, make_shaper, make_v_locus,
    matrix_exponential, max_deviation, mono_min_time, performer_mk2, performer_mk3, plan_coop,
    clear_interrupt, plan_coop_min_time, plan_mintime, plan_scurve, plan_trapezoid, refine_time_optimal_limit,
    request_interrupt, rigid_belt_model, rigid_belt_transfer, sample_count, sample_profile, scurve_duration,
    second_order_model, shape_profile, simulate, simulate_from_rest, simulate_joint_servo,
    solve_time_optimal, step_response, time_optimal_limit, trapezoid_duration, trapezoid_durations
)
from ._core import __version__

__all__ = [
    "Arm", "ArmParams", "BeltParams", "BlendedLocus", "CompensatorHold", "CoopHold", "CoopMinTimeInput",
    "CoopMinTimePlan", "CoopMovers", "CoopPlan", "CoopPlanInput", "CoopSearchInput", "CoopSearchResult",
    "CoopSearchStats", "DiscreteFilter", "DiscreteStateSpace", "Elbow", "InputError", "InputShaper", "JointLimits",
    "JointServoParams", "Locus", "MintimeInput", "MintimeResult", "MintimeStats", "MintimeVariant", "MonoComparison",
    "MonoInput", "MonoTrajectory", "NoSolutionError", "PathLimits", "Profile", "ProfileSegment", "ProfileState",
    "QuarticSamples", "RobotAxisLimits", "Segment", "SegmentKind", "ServotrajError", "Shortlist", "StateSpace",
    "StepResponse", "ThesisBisection", "TimeOptimalLimit", "TimeOptimalProfile", "TransferFunction",
    "analytic_response", "apply_filter", "belt_load_transfer", "belt_model", "belt_motor_transfer", "blend_corners",
    "blend_corners_detailed", "compensate", "compensator_state_space", "compensator_transfer", "csv_parse_rows",
    "csv_rows",
    "desired_filter",
    "discretize_filter", "discretize_zoh", "first_order_model", "interpolate_quartic", "inverse_filter_state_space",
    "make_circle", "make_polyline", "make_rounded_rectangle", "make_s_locus", "make_shaper", "make_v_locus",
    "matrix_exponential", "max_deviation", "mono_min_time", "performer_mk2", "performer_mk3", "plan_coop",
    "clear_interrupt", "plan_coop_min_time", "plan_mintime", "plan_scurve", "plan_trapezoid",
    "refine_time_optimal_limit", "request_interrupt", "rigid_belt_model", "rigid_belt_transfer", "sample_count",
    "sample_profile", "scurve_duration",
    "second_order_model", "shape_profile", "simulate", "simulate_from_rest", "simulate_joint_servo",
    "solve_time_optimal", "step_response", "time_optimal_limit", "trapezoid_duration", "trapezoid_durations",
    "__version__",
]

# Curvature-continuous geometry (issue 13): kept apart from the list above so branches adding names merge cleanly.
from ._core import G2Smoothed, make_clothoid, segment_piece, smooth_curvature, smooth_curvature_detailed  # noqa: E402,F401,I001

__all__ += ["G2Smoothed", "make_clothoid", "segment_piece", "smooth_curvature", "smooth_curvature_detailed"]

# The min-time pair's inner objective with its gradient (issue 14), apart for the same reason.
from ._core import coop_split_time  # noqa: E402,F401,I001

__all__ += ["coop_split_time"]

# A whole program's samples written by the core into one buffer (issue 12 item 8), apart as above.
from ._core import segments_under_way, write_mintime_samples  # noqa: E402,F401,I001

__all__ += ["segments_under_way", "write_mintime_samples"]

# The closed-form upper bound on the time-optimal limit (mintime.feasible_time_s reads it), apart as above.
from ._core import feasible_time_s  # noqa: E402,F401,I001

__all__ += ["feasible_time_s"]

# The sampled certificate's reach (split.sampled_reach reads it; issue 12 item 4), apart as above.
from ._core import sampled_reach  # noqa: E402,F401,I001

__all__ += ["sampled_reach"]

# The samples a chord tolerance alone implies (mintime's sample budget reads it), apart as above.
from ._core import chord_samples  # noqa: E402,F401,I001

__all__ += ["chord_samples"]

# A locus to and from columns (program planning, contours of 40 000 segments), apart as above.
from ._core import append_moves, locus_blend_arcs, segment_blends, segment_tags  # noqa: E402,F401,I001

__all__ += ["append_moves", "locus_blend_arcs", "segment_blends", "segment_tags"]
