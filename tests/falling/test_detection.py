from __future__ import annotations

import math

import numpy as np
import pytest

from wbcomp.exceptions import ParameterError
from wbcomp.falling.config import FallDetectorConfig
from wbcomp.falling.detection import FallDetector, torso_tilt

DT = 0.004  # control period [s]


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def imu_sample(yaw, pitch, roll, rates, rng, noise=True):
    """IMU reading for R = Rz(yaw) Ry(pitch) Rx(roll) and body rates (imu frame)."""
    R = rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)
    w = np.asarray(rates, dtype=float)
    if noise:
        R = R @ rot_x(rng.normal(0, 0.003)) @ rot_y(rng.normal(0, 0.003))
        w = w + rng.normal(0.0, 0.02, 3)
    return R, w


def falling_trace(push_rate: float, yaw: float, t_push: float = 0.5, duration: float = 2.5):
    """Torso pitch of a rigid robot tipping over its toes after a push (inverted pendulum).

    Standing, the CoM is 0.135 m behind the toes at 0.79 m height: the push gives the body
    the pitch rate ``push_rate`` at ``t_push``; before it the robot stands still.
    """
    g, length, inertia, m = 9.81, 0.80, 5.97, 50.0
    theta_s = math.atan2(-0.135, 0.786)
    t = np.arange(0.0, duration, DT)
    pitch = np.zeros_like(t)
    rate = np.zeros_like(t)
    phi, phid = 0.0, 0.0
    for i, ti in enumerate(t):
        if ti >= t_push and phid == 0.0 and phi == 0.0:
            phid = push_rate
        if ti >= t_push:
            phidd = m * g * length * math.sin(theta_s + phi) / (m * length**2 + inertia)
            phid += DT * phidd
            phi += DT * phid
            if phi < 0.0:  # fell back on its heels: stands again
                phi, phid = 0.0, 0.0
        pitch[i], rate[i] = phi, phid
    return t, pitch, rate


def test_tilt_measures_forward_pitch_whatever_the_heading():
    rng = np.random.default_rng(0)
    for yaw in rng.uniform(-math.pi, math.pi, 5):
        R, w = imu_sample(yaw, 0.3, 0.0, (0.0, 0.7, 0.0), rng, noise=False)
        tilt = torso_tilt(R, w)
        assert tilt.pitch == pytest.approx(0.3)
        assert tilt.pitch_rate == pytest.approx(0.7)
        assert tilt.tilt == pytest.approx(0.3)
    R, w = imu_sample(0.0, 0.0, 0.2, (0.5, 0.0, 0.0), rng, noise=False)
    tilt = torso_tilt(R, w)
    assert tilt.pitch == pytest.approx(0.0, abs=1e-12)
    assert tilt.pitch_rate == pytest.approx(0.0, abs=1e-12)
    assert tilt.tilt == pytest.approx(0.2)
    assert torso_tilt(rot_y(0.3), np.zeros(3), pitch_offset=0.1).pitch == pytest.approx(0.2)
    with pytest.raises(ParameterError):
        torso_tilt(np.eye(2), np.zeros(3))


@pytest.mark.parametrize("push_rate", [0.7, 1.0, 1.5])
def test_fires_on_a_pushed_fall_within_bound(push_rate):
    rng = np.random.default_rng(1)
    t, pitch, rate = falling_trace(push_rate, yaw=0.4)
    assert pitch[-1] > 1.0, "the synthetic robot must actually fall"
    detector = FallDetector(FallDetectorConfig())
    for ti, p, r in zip(t, pitch, rate, strict=True):
        R, w = imu_sample(0.4, p, 0.0, (0.0, r, 0.0), rng)
        detector.update(ti, R, w)
    assert detector.detected
    # stated bound: after the push, before the true torso pitch exceeds the 15 deg threshold
    # by 2 deg (debounce + noise), and at most 0.6 s after the push (slowest: a push that
    # barely tips the robot over)
    t_bound = t[np.argmax(pitch > math.radians(17.0))]
    assert 0.5 < detector.detection_time <= t_bound
    assert detector.detection_time - 0.5 <= 0.6


def test_never_fires_while_standing_with_sway_and_noise():
    rng = np.random.default_rng(2)
    detector = FallDetector()
    t = np.arange(0.0, 20.0, DT)
    pitch = math.radians(1.0) * np.sin(2 * math.pi * 0.5 * t)
    rate = math.radians(1.0) * 2 * math.pi * 0.5 * np.cos(2 * math.pi * 0.5 * t)
    for ti, p, r in zip(t, pitch, rate, strict=True):
        R, w = imu_sample(0.1, p, 0.0, (0.0, r, 0.0), rng)
        assert not detector.update(ti, R, w)


def test_never_fires_while_walking_and_turning():
    rng = np.random.default_rng(3)
    detector = FallDetector()
    t = np.arange(0.0, 20.0, DT)
    f = 1.0 / 0.8  # step frequency [Hz]
    pitch = math.radians(2.0) + math.radians(3.0) * np.sin(2 * math.pi * f * t)
    pitch_rate = math.radians(3.0) * 2 * math.pi * f * np.cos(2 * math.pi * f * t)
    roll = math.radians(2.0) * np.sin(math.pi * f * t)
    roll_rate = math.radians(2.0) * math.pi * f * np.cos(math.pi * f * t)
    yaw = 0.2 * t  # turning
    for i, ti in enumerate(t):
        R, w = imu_sample(yaw[i], pitch[i], roll[i], (roll_rate[i], pitch_rate[i], 0.2), rng)
        assert not detector.update(ti, R, w)


def test_never_fires_on_a_backward_fall():
    rng = np.random.default_rng(4)
    detector = FallDetector()
    for i in range(300):  # down to -0.72 rad (the heading is undefined past 90 deg)
        phi = -0.5 * (i * DT) ** 2
        R, w = imu_sample(0.0, phi, 0.0, (0.0, -(i * DT), 0.0), rng)
        detector.update(i * DT, R, w)
    assert not detector.detected


def test_debounce_and_latch():
    config = FallDetectorConfig(debounce_samples=3)
    detector = FallDetector(config)
    falling = (rot_y(0.3), np.array([0.0, 1.0, 0.0]))
    upright = (np.eye(3), np.zeros(3))
    seq = [falling, falling, upright, falling, falling]
    for k, (R, w) in enumerate(seq):
        assert not detector.update(k * DT, R, w)
    assert detector.update(5 * DT, *falling)
    assert detector.detection_time == pytest.approx(5 * DT)
    assert detector.update(6 * DT, *upright)  # latched
    assert detector.detection_time == pytest.approx(5 * DT)
    detector.reset()
    assert not detector.detected and detector.detection_time is None


def test_dcm_criterion_is_optional():
    upright = (np.eye(3), np.zeros(3))
    off = FallDetector(FallDetectorConfig(debounce_samples=1))
    assert not off.update(0.0, *upright, dcm_distance=0.2)
    on = FallDetector(FallDetectorConfig(debounce_samples=1, use_dcm=True, dcm_margin=0.05))
    assert not on.update(0.0, *upright, dcm_distance=0.04)
    assert on.update(DT, *upright, dcm_distance=0.06)


def test_slow_lean_without_rate_does_not_fire():
    # leaning the torso on purpose (e.g. 20 deg, slowly) is not a fall
    detector = FallDetector()
    for i in range(2000):
        p = min(math.radians(20.0), 0.1 * i * DT)
        detector.update(
            i * DT, rot_y(p), np.array([0.0, 0.1 if p < math.radians(20) else 0.0, 0.0])
        )
    assert not detector.detected


def test_a_walking_lurch_that_recovers_does_not_fire():
    # walk_uneven stepping onto its box: the torso lurches forwards to ~9.6 deg at up to
    # ~1 rad/s and the walking controller brings it back (a half-sine of the tilt rate)
    rng = np.random.default_rng(3)
    detector = FallDetector()
    peak, duration = math.radians(9.6), 0.3
    amplitude = peak * math.pi / (2.0 * duration)  # [rad/s] rate peak, ~0.9 rad/s
    for i in range(int(1.5 / DT)):
        t = i * DT
        phase = min(t / duration, 2.0)
        rate = amplitude * math.sin(math.pi * phase) if phase < 2.0 else 0.0
        pitch = peak * (1.0 - math.cos(math.pi * phase)) / 2.0 if phase < 2.0 else 0.0
        R, w = imu_sample(0.3, pitch, 0.02, [0.0, rate, 0.0], rng)
        assert not detector.update(t, R, w)
