"""The compiled fast paths of the walking tick give the numpy paths' bits.

Each case runs the same inputs with the kernels on and off (off: the module-level kernel
replaced by None, or the stage's ``_compiled`` flag cleared, as without numba) and
compares every output and state buffer byte for byte. A change of the numpy code that
the kernel does not follow fails here.
"""

from __future__ import annotations

import types

import numpy as np
import pytest

from tests.utils import random_rotation
from wbcomp.control import _kernels as control_kernels
from wbcomp.control import compliance, filters
from wbcomp.robot import load_robot
from wbcomp.walking import ankle as ankle_module
from wbcomp.walking import metrics as metrics_module
from wbcomp.walking.ankle import AnkleCompliance, AnkleComplianceConfig
from wbcomp.walking.config import StabilizerConfig
from wbcomp.walking.estimator import EstimatorConfig, StateEstimator
from wbcomp.walking.metrics import WalkingMetrics, WalkingMetricsConfig
from wbcomp.walking.stabilizer import CoMStabilizer

pytestmark = pytest.mark.skipif(not control_kernels.NUMBA, reason="numba not installed")


@pytest.fixture(scope="module")
def robot():
    return load_robot("bhr6p")


def _ankle_run(monkeypatch: pytest.MonkeyPatch, compiled: bool, damping: float | None) -> bytes:
    if not compiled:
        monkeypatch.setattr(ankle_module, "_rate_error", None)
        monkeypatch.setattr(ankle_module, "_ankle_damping", None)
        monkeypatch.setattr(filters, "_fd_kernel", None)
        monkeypatch.setattr(compliance, "_step_kernel", None)
    a = AnkleCompliance(AnkleComplianceConfig(damping=damping), 0.004)
    rng = np.random.default_rng(3)
    out = []
    for k in range(1500):
        m = np.array([[400.0, 3.0, -2.0], [300.0, 1.0, 5.0]])
        m += rng.standard_normal((2, 3)) * [150.0, 20.0, 20.0]
        m[0, 1] += 500.0 * (k > 700)  # a sustained torque: damping and offsets saturate
        if k % 211 == 5:
            m[0, 1] = np.nan  # a rejected sample
        if k % 300 == 150:
            m[1, 0] = 5.0  # an unloaded foot
        fz = 350.0 + rng.standard_normal(2) * 80.0
        o = a.update(m, fz, rng.standard_normal((2, 2)) * 10.0, rng.standard_normal(2) * 5.0)
        out += [o.offset.ravel(), o.desired.ravel(), o.rate_error.ravel(), a._damp.ravel()]
        out += [a.controller.dp_dot, a.controller.fault_count.astype(float)]
    monkeypatch.undo()
    return np.concatenate(out).tobytes()


@pytest.mark.parametrize("damping", [400.0, None])
def test_ankle_compliance_kernels_are_bit_identical(
    monkeypatch: pytest.MonkeyPatch, damping: float | None
) -> None:
    assert _ankle_run(monkeypatch, True, damping) == _ankle_run(monkeypatch, False, damping)


def _estimator_run(
    robot, compiled: bool, cutoff: float | None, ref: np.ndarray | None, retune: bool = False
) -> bytes:
    e = StateEstimator(robot, 0.786, 0.004, EstimatorConfig(com_velocity_cutoff=cutoff), 9.81, ref)
    assert e._compiled
    e._compiled = compiled
    rng = np.random.default_rng(4)
    q0 = np.asarray(robot.q_stand)[7:]
    out = []
    for k in range(300):
        if retune and k == 150:  # settings changed between two runs (public attributes)
            e.config = EstimatorConfig(
                contact_force=80.0, support_force=600.0, com_velocity_cutoff=cutoff
            )
            e.com_height = 0.7
            e.b = (0.7 / 9.81) ** 0.5
        q = q0 + rng.standard_normal(q0.shape) * 0.05
        v = rng.standard_normal(q0.shape)
        R = random_rotation(rng)
        gyro = rng.standard_normal(3)
        f = rng.standard_normal((2, 3)) * [20.0, 20.0, 300.0] + [0.0, 0.0, 250.0]
        if k % 7 == 0:
            f[0, 2] = rng.uniform(-50.0, 60.0)  # unloaded, barely loaded or pulling feet
        if k % 11 == 0:
            f[1, 2] = rng.uniform(-50.0, 60.0)
        t = rng.standard_normal((2, 3)) * 10.0
        feet = rng.standard_normal((2, 3)) * 0.1
        contact = np.array([k % 3 != 0, k % 5 != 0])
        est = e.update(q, v, R, gyro, (f[0], f[1]), (t[0], t[1]), feet, contact)
        out += [est.com, est.com_velocity, est.dcm, est.zmp, est.vrp, est.cop.ravel()]
        out += [est.wrench.ravel(), est.loaded.astype(float), est.weights, est.tilt]
        out += [est.tilt_rate, est.R_world_base.ravel(), est.base_position]
        out += [est.sole_position.ravel(), est.sole_yaw, [est.total_force, est.supported]]
    return np.concatenate(out).tobytes()


@pytest.mark.parametrize(("cutoff", "sensor_reference"), [(None, True), (8.0, False)])
@pytest.mark.slow
def test_state_estimator_kernel_is_bit_identical(
    robot, cutoff: float | None, sensor_reference: bool
) -> None:
    ref = None if sensor_reference else np.zeros((2, 3))  # the sole centre: torques shifted
    assert _estimator_run(robot, True, cutoff, ref) == _estimator_run(robot, False, cutoff, ref)


def test_state_estimator_kernel_follows_changed_settings(robot) -> None:
    """``config``, ``com_height`` and ``b`` reassigned: the kernel reads them as numpy does."""
    on = _estimator_run(robot, True, None, None, retune=True)
    assert on == _estimator_run(robot, False, None, None, retune=True)
    assert on != _estimator_run(robot, True, None, None)


def _stabilizer_run(compiled: bool) -> bytes:
    s = CoMStabilizer(StabilizerConfig(), com_height=0.786, dt=0.004)
    assert s._compiled
    s._compiled = compiled
    rng = np.random.default_rng(5)
    out = []
    for k in range(1500):
        scale = 0.01 * (1.0 + 300.0 * (k % 500 > 420))  # saturates now and then
        vrp, dcm = rng.standard_normal(2) * scale, rng.standard_normal(2) * scale
        if k % 333 == 7:
            vrp[1] = np.nan
        o = s.update(vrp, dcm)
        out += [o.offset, o.velocity, o.acceleration, o.jerk, [o.saturated, o.fault]]
        out += [s.state.ravel(), s.fault_count.astype(float)]
    return np.concatenate(out).tobytes()


def test_stabilizer_kernel_is_bit_identical() -> None:
    assert _stabilizer_run(True) == _stabilizer_run(False)


def _metrics_run(monkeypatch: pytest.MonkeyPatch, robot, compiled: bool) -> bytes:
    if not compiled:
        monkeypatch.setattr(metrics_module, "_metrics_kernel", None)
    m = WalkingMetrics(WalkingMetricsConfig(), robot, None, 0.004)
    rng = np.random.default_rng(6)
    for k in range(1100):  # past the history's first growth (1024 rows)
        fz = rng.standard_normal(2) * 200.0 + 300.0
        est = types.SimpleNamespace(
            com=rng.standard_normal(3),
            dcm=rng.standard_normal(3),
            tilt=rng.standard_normal(2) * (0.1 if k != 9 else np.nan),
            fz=fz,
            zmp=rng.standard_normal(3),
            loaded=fz > 30.0,
            total_force=float(fz.sum()),
            supported=bool(k % 4),
        )
        offset = rng.standard_normal((2, 3)) * 0.01
        m.update(k * 0.004, k, rng.standard_normal(3), est, offset, bool(k % 9))
    monkeypatch.undo()
    parts = [m._history[: m._n].ravel(), m.peak_fz, m.max_offset]
    parts.append([m.max_dcm, m.max_tilt, m.ik_failures, m._n])
    return np.concatenate(parts).tobytes()


def test_walking_metrics_kernel_is_bit_identical(monkeypatch: pytest.MonkeyPatch, robot) -> None:
    assert _metrics_run(monkeypatch, robot, True) == _metrics_run(monkeypatch, robot, False)
