"""How many examples the property tests generate: modest in CI, many more for local runs.

``HYPOTHESIS_PROFILE=long`` (what ``make property`` sets) multiplies every budget by 20.
"""
import os

from hypothesis import HealthCheck, settings

SCALE = {"ci": 1, "long": 20}.get(os.environ.get("HYPOTHESIS_PROFILE", "ci"), 1)


def budget(n: int, **kwargs):
    """hypothesis settings for ``n`` examples in CI (``n * SCALE`` locally), without deadlines."""
    return settings(max_examples=n * SCALE, deadline=None, derandomize=SCALE == 1,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much], **kwargs)
