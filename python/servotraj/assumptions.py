"""What servotraj assumes where the thesis is silent or ambiguous, as data (docs/assumptions.md says
the same at length, with the thesis's figures). The report and the generated section of docs/thesis.md show it."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

__all__ = ["Assumption", "ASSUMPTIONS"]


@dataclass(frozen=True)
class Assumption:
    """A point where the thesis is silent or ambiguous, and what servotraj decided."""

    topic: str  #: what it is about
    chapter: str  #: "2", "3" or "4"
    thesis: str  #: what the thesis gives (or does not)
    decision: str  #: servotraj's choice, and why


#: servotraj's decisions, summarised from docs/assumptions.md (its defaults, readings and differences
#: from the thesis). The report adds the values each plan used.
ASSUMPTIONS: Tuple[Assumption, ...] = (
    Assumption("Belt inertias JM, JL", "2", "Not in Table 2.1.",
               "JM = 1.0e-5 kg m^2 and JL = 2.0e-5 kg m^2: they give the pole structure the analytic solution "
               "(2.16, 2.17) assumes, two real poles (about -79.8 and -14.4 rad/s) and one lightly damped pair "
               "(about 441 Hz, zeta about 0.03)."),
    Assumption("Compensator filter H(s)", "2", "(2.14) writes H = gamma^4/(s - gamma)^4 with gamma = -130.",
               "Four coincident poles at s = -130 rad/s: H(s) = 130^4/(s + 130)^4, configured by gamma = 130."),
    Assumption("Belt demo move", "2", "The move distance is not given.",
               "A rest-to-rest move under Table 2.1's vmax and amax; the distance used is in the belt summary."),
    Assumption("Arm servo gains", "3", "The gains of the second-order model (3.9) are not given.",
               "servotraj chooses Kp and Kv (recorded in the coop summary) and saturates each joint at its "
               "acceleration limit, the thesis's 'limited torque conditions'."),
    Assumption("Placement of the arms", "3", "Base positions, the start point and elbow configuration are not "
               "given.", "Robot B's base 0.50 m from A's, mirrored and facing it; both end effectors start at "
               "(0.25, 0.30) m; both elbows with beta > 0. There one arm alone cannot follow the S within f, two can."),
    Assumption("Cooperative task time", "3", "Table 3.2 reports 2.38 s.",
               "Table 3.1's limits fix the trapezoid at L/vmax + vmax/amax = 2.6815 s, so 2.38 s cannot be "
               "reproduced from them. The search ends when both arms are back at rest within f, allowing a "
               "few extra hold segments."),
    Assumption("Fairness objective (3.8)", "3", "Written Max{Z}; the text means making the two arms' maximum "
               "joint speeds equal.", "Minimise the difference of the two arms' maximum joint speeds, with a "
               "small tie-break on their speeds so that the arms do not drift together and come to rest."),
    Assumption("Shortlisting (3.16)", "3", "d_a = m_a + allowance, not said against what.",
               "A dual-robot candidate stays in the refined space when each joint acceleration is within the "
               "single-robot acceleration at that segment plus the allowance; the allowance is a parameter and "
               "node counts are reported with and without it."),
    Assumption("Start from rest (3.25)", "3", "The quartic makes a segment's start velocity equal its Euler "
               "velocity.", "A lead-in segment with zero net displacement starts the plan from rest."),
    Assumption("Kinematics (3.13, 3.14)", "3", "(3.13) lost a sign in the text; (3.14) uses asin.",
               "P_B(t+1) = P_B(t) + dP_A - dQ in the common frame; the inverse kinematics uses atan2, valid "
               "over the whole workspace."),
    Assumption("Single-arm baseline (App. E)", "3", "The bisection of Appendix E breaks its limits "
               "(no look-ahead).", "A time-optimal forward and backward pass along the path, verified on its "
               "samples; Appendix E's literal method is kept as the thesis variant. Two fair bounds are "
               "reported: knot-level f with the same quartic as the cooperative plan, and the same true bound "
               "on the samples."),
    Assumption("Equal-time single arm (Table 3.2)", "3", "Which arm, and on what trajectory, is not said.",
               "Robot A on the same knots and quartic as the cooperative plan, both simulated through the same "
               "saturating servo."),
    Assumption("Start of the Cartesian robots", "4", "Not given.",
               "Both end effectors start at (0.15, 0.30) m in the common frame, where Fig. 4.7 shows robot A."),
    Assumption("Minimum-time planner (Ch. 4)", "4", "Steps a-w, taken literally, end 2.6-16% above the limit.",
               "By default, when no increment works, step back k samples (k by doubling, then bisection) and "
               "bisect there for the largest increment from which maximum deceleration still gets past the "
               "failure point, guided by the braking curve of an exact time-optimal solver (same durations, far "
               "fewer fold-backs); `--variant thesis` keeps the literal rules."),
    Assumption("Literal steps p), r), u)-w) (Ch. 4)", "4", "Ambiguous in the text.",
               "Step p) counts from the sample where the fold-back pointer was set; r) means q); the stoppage "
               "velocity is amax T per axis (cpp/src/mintime.cpp)."),
    Assumption("Sharing between two Cartesian robots", "4", "A goes to its furthest point, B takes the rest.",
               "Every step is split 50/50 along the chord, so the pair is exactly one robot at 2 amax; "
               "the contribution bound (4.15) then never binds."),
    Assumption("Between samples (Ch. 4)", "4", "Constrains the samples only (4.13).",
               "With the braking guide (default), every step's path speed also stays within the continuous "
               "curvature speed limit over the step (`speed_cap`): a step straddling a line-arc joint may not "
               "enter the arc faster than it allows (the rounded rectangle otherwise ends 0.5-0.6% below the "
               "continuous limit); and every chord stays within 10 um of the path (`chord_tolerance`)."),
    Assumption("Discretisation (4.17)", "4", "Writes the displacement as v T + a T^2.",
               "The constraint is imposed on the sampled second difference, which is what the servo sees, "
               "planned at amax T^2 (1 - 1e-10) so rounding cannot break it."),
    Assumption("No-solution test (4.23, 4.24)", "4", "Wrong as written (a chord is missing).",
               "Test whether the two acceleration ranges overlap, working with the scalar displacement along "
               "the chord direction."),
)
