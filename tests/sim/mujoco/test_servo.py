from __future__ import annotations

import numpy as np
import pytest

from wbcomp.sim import Servo, ServoConfig
from wbcomp.sim.mujoco.servo import TrackingServo

mujoco = pytest.importorskip("mujoco")

H = 0.00025  # [s] MuJoCo step
INERTIA = 0.3  # [kg·m²] the hinge's inertia (its body and armature)
TAU_MAX = 500.0  # [N·m]
V_MAX = 10.0  # [rad/s]


def _hinge(kv: float) -> tuple[object, object]:
    """One hinge about y, no gravity, driven by a velocity-loop actuator of gain ``kv``."""
    xml = f"""<mujoco><option timestep="{H}" integrator="implicitfast" gravity="0 0 0"/>
      <worldbody><body><joint name="j" type="hinge" axis="0 1 0" armature="0.1"/>
        <inertial pos="0 0 0" mass="1" diaginertia="0.2 {INERTIA - 0.1} 0.2"/></body>
      </worldbody><actuator><general joint="j" biastype="affine" gainprm="{kv}" biasprm="0 0 {-kv}"
        forcelimited="true" forcerange="{-TAU_MAX} {TAU_MAX}"/></actuator></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    return model, mujoco.MjData(model)


def _stiff_servo(bandwidth: float, stiffness: float, whole: float) -> tuple[TrackingServo, float]:
    """The ``stiff`` tracking servo of the hinge, damped on the inertia ``whole`` [kg·m²]."""
    kv = 2.0 * np.sqrt(stiffness * whole)
    one = np.ones(1)
    config = ServoConfig(bandwidth=bandwidth)
    servo = TrackingServo(config, -one, one, V_MAX * one, TAU_MAX * one, stiffness / kv * one)
    servo.reset(np.zeros(1), np.zeros(1))
    return servo, kv


def _run(servo, model, data, line, load: float = 0.0) -> np.ndarray:
    """Joint positions [rad] after each step along the commanded ``line`` [rad] (per step)."""
    out = []
    for k in range(len(line) - 1):
        mujoco.mj_step1(model, data)
        r, r_next = np.array([line[k]]), np.array([line[k + 1]])
        data.ctrl[:] = servo.demand(data.qpos.copy(), r, r_next, (r_next - r) / H, H)
        data.qfrc_applied[:] = load
        mujoco.mj_step2(model, data)
        out.append(float(data.qpos[0]))
    return np.array(out)


@pytest.mark.parametrize("bandwidth", [10.0, 40.0])
def test_static_give_is_the_load_over_the_stiffness(bandwidth):
    stiffness, load = 3.0e4, 100.0  # [N·m/rad], [N·m]
    servo, kv = _stiff_servo(bandwidth, stiffness, whole=INERTIA)
    model, data = _hinge(kv)
    q = _run(servo, model, data, np.zeros(4000), load=load)
    assert q[-1] == pytest.approx(load / stiffness, rel=1e-3)


def test_command_response_follows_the_builtin_servo_law():
    servo, kv = _stiff_servo(20.0, 3.0e4, whole=10 * INERTIA)
    model, data = _hinge(kv)
    step = 0.1  # [rad] ramped over 50 ms, then held
    line = np.concatenate([np.linspace(0.0, step, 201), np.full(800, step)])
    q = _run(servo, model, data, line)
    law = Servo(ServoConfig(bandwidth=20.0), -np.ones(1), np.ones(1), [V_MAX], [TAU_MAX])
    qb, vb, expected = np.zeros(1), np.zeros(1), []
    for k in range(len(line) - 1):
        r = np.array([line[k]])
        vb = np.clip(vb + H * law.acceleration(qb, vb, r, (line[k + 1] - r) / H), -V_MAX, V_MAX)
        qb = qb + H * vb
        expected.append(float(qb[0]))
    np.testing.assert_allclose(q, expected, atol=0.03 * step)
    assert q[-1] == pytest.approx(step, abs=1e-4)
