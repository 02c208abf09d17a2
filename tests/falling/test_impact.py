from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.utils import random_rotation
from wbcomp.exceptions import ParameterError
from wbcomp.falling.impact import HandHeightEstimator, VirtualImpactModel

MODEL = VirtualImpactModel()
heights = st.floats(-0.5, 2.0, allow_nan=False)
rates = st.floats(-10.0, 10.0, allow_nan=False)


@given(h=st.floats(0.06, 5.0), hd=rates)
def test_zero_at_and_above_rest_height(h, hd):
    assert MODEL.force(h, hd) == 0.0


@given(h=heights, hd=rates)
def test_never_negative(h, hd):
    assert MODEL.force(h, hd) >= 0.0


@given(h=st.floats(-0.5, 0.0599), hd=st.floats(0.0, 10.0))
def test_damping_only_on_downward_velocity(h, hd):
    # moving up (or still): spring only
    assert MODEL.force(h, hd) == pytest.approx(2.0e5 * (0.06 - h))


@given(h=st.floats(-0.5, 0.0599), hd=st.floats(-10.0, -1e-6))
def test_downward_velocity_adds_damping(h, hd):
    assert MODEL.force(h, hd) == pytest.approx(2.0e5 * (0.06 - h) + 1.0e5 * (-hd))


def test_hand_values_and_vectorisation():
    # Eq. (32) by hand: h = 0.05, hd = -0.1 -> 2e5 * 0.01 + 1e5 * 0.1 = 12000 N
    f = MODEL.force(np.array([0.08, 0.05, 0.0, 0.05]), np.array([-1.0, -0.1, 0.0, 0.3]))
    np.testing.assert_allclose(f, [0.0, 12000.0, 12000.0, 2000.0])
    vec = MODEL.force_vector(np.array([0.05, 0.1]), np.array([-0.1, -0.1]))
    assert vec.shape == (2, 3)
    np.testing.assert_allclose(vec[:, :2], 0.0)
    np.testing.assert_allclose(vec[:, 2], [12000.0, 0.0])


def test_fast_approach_far_above_rest_height_gives_no_force():
    # the literal Eq. (32) would give B * 3 m/s = 3e5 N here; the virtual element only
    # exists below h0
    assert MODEL.force(0.5, -3.0) == 0.0


def test_configurable_and_validated():
    model = VirtualImpactModel(stiffness=1e4, damping=10.0, rest_height=0.1)
    assert model.force(0.0, -1.0) == pytest.approx(1e4 * 0.1 + 10.0)
    for kwargs in ({"stiffness": 0.0}, {"damping": -1.0}, {"rest_height": 0.0}):
        with pytest.raises(ParameterError):
            VirtualImpactModel(**kwargs)
    with pytest.raises(ParameterError):
        MODEL.force(np.nan, 0.0)


def test_hand_height_estimator_matches_kinematics(bhr6p):
    robot = bhr6p
    estimator = HandHeightEstimator(robot)
    rng = np.random.default_rng(3)
    for _ in range(10):
        qj = rng.uniform(robot.q_min, robot.q_max)
        q = robot.configuration(qj, rng.normal(size=3), random_rotation(rng))
        v = rng.normal(size=robot.nv)
        # what the IMU and the encoders measure
        R_world_imu = robot.frame_placement(q, robot.frames.imu).rotation
        gyro = (robot.frame_jacobian(q, robot.frames.imu, pin.ReferenceFrame.LOCAL) @ v)[3:]
        est = estimator.estimate(R_world_imu, gyro, qj, v[6:])
        for i, side in enumerate(("left", "right")):
            true = robot.hand_height_and_rate(q, v, side)
            assert est.height[i] == pytest.approx(true.height, abs=1e-9)
            assert est.velocity[i] == pytest.approx(true.rate, abs=1e-9)


def test_hand_height_estimator_rejects_bad_shapes(bhr6p):
    estimator = HandHeightEstimator(bhr6p)
    qj = bhr6p.q_stand[7:]
    with pytest.raises(ParameterError):
        estimator.estimate(np.eye(2), np.zeros(3), qj, np.zeros(bhr6p.n_joints))
    with pytest.raises(ParameterError):
        estimator.estimate(np.eye(3), np.zeros(2), qj, np.zeros(bhr6p.n_joints))


@given(h=st.floats(0.0601, 5.0), hd=st.floats(-10.0, -1e-3))
def test_printed_law_damps_any_downward_velocity(h, hd):
    """Eq. (32) as printed (no gate): B·max(-ḣ, 0) at any height, spring zero above h0."""
    printed = VirtualImpactModel(damping_gate=False)
    assert printed.force(h, hd) == pytest.approx(1.0e5 * (-hd))
    assert printed.force(h, -hd) == 0.0
    assert MODEL.force(h, hd) == 0.0


def test_printed_law_equals_the_gated_law_below_rest_height():
    printed = VirtualImpactModel(damping_gate=False)
    h = np.array([0.05, 0.0, -0.01])
    hd = np.array([-0.3, 0.2, -1.0])
    np.testing.assert_allclose(printed.force(h, hd), MODEL.force(h, hd))
