"""What the "verifies or is refused" property tests share: a plan that the independent check refuses
becomes a NoSolutionError (as the CLI does before writing), and each refusal is tallied by kind."""
from hypothesis import event

from servotraj.errors import InputError, NoSolutionError, ServotrajError
from servotraj.verify import verify_plan


def raise_unless_verified(columns, summary) -> None:
    """Raise NoSolutionError("verification: ...") when servotraj.verify refuses the plan."""
    report = verify_plan(columns, summary)
    if not report.ok:
        raise NoSolutionError("verification: " + "; ".join(x.line() for x in report.failures()))


def tally_refusal(outcomes: dict, error: ServotrajError, planner_may_fail_verification: bool = False) -> None:
    """Count a refusal: one line, and (unless allowed) never a plan that the planner made but verify refused."""
    message = str(error)
    assert message and "\n" not in message, message
    verification = message.startswith("verification")
    # A plan the planner made but the independent check refused is a planner defect.
    assert planner_may_fail_verification or not verification, message
    if isinstance(error, InputError):
        kind = "input"
    elif planner_may_fail_verification:
        kind = "no solution: verification" if verification else "no solution: search"
    else:
        kind = "no solution"
    outcomes[kind] = outcomes.get(kind, 0) + 1
    event(kind)
