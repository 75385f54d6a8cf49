import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import pentapod_kin as pk

settings.register_profile(
    "default", max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "thorough", max_examples=1000, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
# CI draws the same examples on every run (a red build is then always reproducible);
# local runs explore new ones each time
settings.register_profile("ci", parent=settings.get_profile("default"), derandomize=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE",
                                     "ci" if os.environ.get("CI") == "true" else "default"))


@pytest.fixture(scope="session")
def robot():
    return pk.Robot()


@pytest.fixture(scope="session")
def wide_robot():
    """A robot whose limits admit the hand-worked cases outside the defaults."""
    limits = np.radians([[0.0, 180.0], [30.0, 210.0], [0.0, 180.0]])
    return pk.Robot(joint_limits=limits, stand_height=0.1)
