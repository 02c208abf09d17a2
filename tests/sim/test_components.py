"""Unit tests of the simulator's parts: terrain, contact law, servo, sensors."""

from __future__ import annotations

import numpy as np
import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.sim import (
    BoxConfig,
    ChannelFaults,
    ContactConfig,
    ContactModel,
    DropoutWindow,
    FtFaults,
    ImuFaults,
    SensorModel,
    SensorsConfig,
    Servo,
    ServoConfig,
    Terrain,
    TerrainConfig,
)
from wbcomp.sim import _kernels as K


def test_terrain_ground_top_and_side_faces():
    terrain = Terrain(
        TerrainConfig(boxes=(BoxConfig(center=(1.0, 0.0), size=(0.4, 0.2), height=0.05),))
    )
    pts = np.array(
        [
            [0.0, 0.0, -0.01],  # ground: 1 cm deep
            [1.0, 0.0, 0.045],  # on top of the box: 5 mm deep
            [1.195, 0.0, 0.02],  # inside, 5 mm from the +x side face
            [1.0, 0.098, 0.02],  # inside, 2 mm from the +y side face
            [1.0, 0.0, 0.06],  # above the box
        ]
    )
    depth, normal = terrain.penetration(pts)
    np.testing.assert_allclose(depth[:4], [0.01, 0.005, 0.005, 0.002], atol=1e-12)
    assert depth[4] < 0
    np.testing.assert_allclose(normal, [[0, 0, 1], [0, 0, 1], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    assert terrain.max_height == pytest.approx(0.05)
    np.testing.assert_allclose(
        terrain.height(np.array([0.0, 1.1]), np.array([0.0, 0.05])), [0.0, 0.05]
    )
    tops_only = Terrain(TerrainConfig(boxes=terrain.config.boxes, side_faces=False))
    d2, n2 = tops_only.penetration(pts[2:3])
    assert d2[0] == pytest.approx(0.03) and n2[0, 2] == 1.0


class _Body:
    def __init__(self, name, points, k=1e5, c=1e3):
        self.name, self.points, self.stiffness, self.damping = name, np.asarray(points), k, c


def test_contact_law_no_pull_cone_and_stick():
    model = ContactModel([_Body("a", np.zeros((4, 3)))], ContactConfig(friction=0.5))
    pts = np.array([[0.0, 0.0, -0.001], [0.0, 0.0, -0.001], [0.0, 0.0, 0.01], [0.0, 0.0, -0.001]]).T
    model.reset(pts)
    vel = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.5], [0.0, 0.0, -1.0], [0.0, 0.0, 0.0]]).T
    moved = pts.copy()
    moved[0, 3] += 0.01  # point 3 slid 1 cm: beyond the cone, it slips
    moved[0, 0] += 1e-5  # point 0 slid 10 µm: sticks, elastic pull back
    f, fn, a, b = model.forces(moved, vel, -moved[2], None, 1e-3)
    assert fn[0] == pytest.approx(100.0)  # 1e5 * 1e-3
    assert fn[1] == 0.0  # leaving fast: no pulling force
    assert fn[2] == 0.0 and np.all(f[:, 2] == 0.0)  # above the ground
    assert f[0, 0] == pytest.approx(-1e5 * 1e-5)  # stick spring
    assert abs(f[0, 3]) == pytest.approx(0.5 * fn[3])  # on the cone
    assert np.all(np.hypot(f[0], f[1]) <= 0.5 * fn + 1e-12)
    assert b[3] == 0.0 and b[0] > 0.0 and a[1] == 0.0
    viscous = ContactModel([_Body("a", np.zeros((1, 3)))], ContactConfig(friction_model="viscous"))
    f, fn, _, _ = viscous.forces(
        np.array([[0.0], [0.0], [-0.001]]), np.array([[1.0], [0.0], [0.0]]), np.array([0.001]), None
    )
    assert f[0, 0] == pytest.approx(-0.8 * fn[0])


def test_contact_unknown_body_override():
    with pytest.raises(ConfigError, match=r"sim.contact.bodies.nose"):
        ContactModel(
            [_Body("a", np.zeros((1, 3)))], ContactConfig.from_dict({"bodies": {"nose": {}}})
        )


def _servo_run(servo, q, v, target, n_substeps, h=1e-3):
    """The compiled servo law on its own: ``n_substeps`` substeps holding ``target``."""
    ja = np.zeros((K.N_JROWS, q.size))
    ja[K.QMIN], ja[K.QMAX], ja[K.VMAX] = servo.q_min, servo.q_max, servo.v_max
    st = np.zeros(K.N_STATE)
    st[K.S_H], st[K.S_DT] = h, 4 * h
    st[K.S_KP], st[K.S_KD], st[K.S_FF] = servo.kp, servo.kd, servo.ff
    qf, vf = np.zeros(7 + q.size), np.zeros(6 + q.size)
    qf[7:], vf[6:] = q, v
    K.begin_period(qf, target, target, ja, st, False)
    vmax_seen = np.zeros(q.size)
    for _ in range(n_substeps):
        K._servo(qf, vf, ja, st, 0.0, servo.ideal, servo.limit_position, False, True)
        qf[7:], vf[6:] = ja[K.QJ], ja[K.VJ]
        vmax_seen = np.maximum(vmax_seen, np.abs(vf[6:]))
    return qf[7:], vf[6:], vmax_seen


def test_second_order_servo_tracks_with_limits():
    n = 2
    servo = Servo(
        ServoConfig(bandwidth=20.0), -np.ones(n), np.ones(n), np.array([1.0, 100.0]), np.ones(n)
    )
    target = np.array([0.5, 0.5])
    q, _, vmax_seen = _servo_run(servo, np.zeros(n), np.zeros(n), target, 2000)
    np.testing.assert_allclose(q, target, atol=1e-6)
    assert vmax_seen[0] <= 1.0 + 1e-12  # velocity limited
    assert vmax_seen[1] > 1.0
    qj, vj = np.array([1.2, 0.0]), np.array([2.0, 0.0])
    ja = np.zeros((K.N_JROWS, n))
    ja[K.QMIN], ja[K.QMAX] = servo.q_min, servo.q_max
    K.hard_stops(qj, vj, ja)
    assert qj[0] == 1.0 and vj[0] == 0.0


def _reading(rng):
    return (rng.normal(size=3), rng.normal(size=3))


def test_sensor_faults_off_by_default_and_seeded():
    model = SensorModel(None, 0.004, 21)
    assert not model.enabled
    cfg = SensorsConfig(l_ft=FtFaults(force=ChannelFaults(noise_std=2.0, bias=(0.0, 0.0, 20.0))))
    samples = []
    for seed in (3, 3, 4):
        m = SensorModel(cfg, 0.004, 21, seed=seed)
        samples.append(
            np.array([m.l_ft.apply(k * 0.004, (np.zeros(3), np.zeros(3)))[0] for k in range(2000)])
        )
    np.testing.assert_array_equal(samples[0], samples[1])
    assert not np.array_equal(samples[0], samples[2])
    np.testing.assert_allclose(samples[0].mean(axis=0), [0, 0, 20.0], atol=0.2)
    np.testing.assert_allclose(samples[0].std(axis=0), 2.0, rtol=0.08)


def test_sensor_spikes_dropout_and_delay():
    dt = 0.004
    cfg = SensorsConfig(
        r_ft=FtFaults(
            force=ChannelFaults(spike_magnitude=1000.0, spike_times=(0.1,), spike_axis=2),
            dropout=(DropoutWindow(start=0.2, duration=0.05, mode="nan"),),
        ),
        imu=ImuFaults(
            delay=0.008, dropout=(DropoutWindow(start=0.3, duration=0.02, mode="stale"),)
        ),
    )
    m = SensorModel(cfg, dt, 21)
    out = []
    for k in range(100):
        t = k * dt
        force = np.array([0.0, 0.0, float(k)])
        out.append(
            (
                t,
                m.r_ft.apply(t, (force, np.zeros(3)))[0],
                m.imu.apply(t, (np.eye(3), np.full(3, k), np.zeros(3)))[1],
            )
        )
    by_tick = {round(t / dt): (f, g) for t, f, g in out}
    assert abs(by_tick[25][0][2] - 25.0) == pytest.approx(1000.0)  # spike at 0.1 s
    assert by_tick[24][0][2] == 24.0 and by_tick[26][0][2] == 26.0
    assert all(np.isnan(by_tick[k][0]).all() for k in range(50, 62))  # 0.2 .. 0.25 s
    assert by_tick[63][0][2] == 63.0
    assert by_tick[10][1][0] == 8.0  # IMU delayed by 2 periods
    assert by_tick[76][1][0] == by_tick[74][1][0] == 72.0  # stale during 0.3 .. 0.32 s
    assert by_tick[80][1][0] == 78.0


def test_sensor_bad_sizes():
    cfg = SensorsConfig.from_dict({"l_ft": {"force": {"bias": [1.0, 2.0]}}})
    with pytest.raises(ConfigError, match=r"sensors.l_ft.force.bias"):
        SensorModel(cfg, 0.004, 21)


def test_flat_fast_path_matches_general_law():
    rng = np.random.default_rng(1)
    n = 12
    pts = np.vstack((rng.uniform(-0.1, 0.1, (2, n)), rng.uniform(-2e-3, 1e-3, (1, n))))
    vel = rng.normal(scale=0.05, size=(3, n))
    for model_name in ("anchor", "viscous"):
        model = ContactModel(
            [_Body("a", np.zeros((n, 3)))], ContactConfig(friction_model=model_name)
        )
        model.reset(pts + rng.normal(scale=2e-4, size=(3, n)))
        flat = model.point_array(1e-3)
        flat[K.PTS : K.PTS + 3], flat[K.VEL : K.VEL + 3] = pts, vel
        for _ in range(3):  # anchors evolve identically
            f1, fn1, a1, b1 = model.forces(pts, vel, -pts[2], None, 1e-3)
            K._forces_flat(flat, 0.0, model_name == "anchor", 0.01, True)
            np.testing.assert_allclose(flat[K.FSTAR : K.FSTAR + 3], f1, atol=1e-9)
            np.testing.assert_allclose(flat[K.FN], fn1, atol=1e-9)
            np.testing.assert_allclose(
                flat[K.GAINS : K.GAINS + 3], np.stack((b1, b1, a1)), atol=1e-9
            )
            np.testing.assert_allclose(flat[K.ANC : K.ANC + 2], model.anchors[:2], atol=1e-15)


def _project(model, f, points, normal):
    """The compiled cone projection on given forces: the projected forces, or ``None``."""
    P = model.point_array(0.0)
    P[K.FORCE : K.FORCE + 3], P[K.PTS : K.PTS + 3] = f, points
    if normal is not None:
        P[K.NORMAL : K.NORMAL + 3] = normal
    mom = np.zeros(6)
    if not K.project_cone(P, np.zeros((6, 3, f.shape[1])), normal is None, 1e-3, mom, True):
        return None
    model.anchors[:] = P[K.ANC : K.ANC + 3]
    return P[K.FORCE : K.FORCE + 3].copy()


def test_project_cone_puts_corrected_forces_back_on_the_cone():
    from types import SimpleNamespace

    body = SimpleNamespace(name="foot", points=np.zeros((3, 3)), stiffness=1e5, damping=1e3)
    model = ContactModel([body], ContactConfig(friction=0.5, project_cone=True))
    points = np.array([[0.0, 0.1, 0.2], [0.0, 0.0, 0.0], [-0.001, -0.001, -0.001]])
    model.reset(points)
    f = np.array([[10.0, 400.0, 5.0], [0.0, 300.0, 0.0], [100.0, 100.0, -20.0]])
    out = _project(model, f, points, None)
    assert out is not None
    np.testing.assert_allclose(out[:, 0], f[:, 0])  # inside: untouched
    assert np.hypot(out[0, 1], out[1, 1]) == pytest.approx(0.5 * 100.0)  # on the cone
    np.testing.assert_allclose(out[:2, 1] / np.hypot(*out[:2, 1]), [0.8, 0.6])  # same direction
    np.testing.assert_allclose(out[:, 2], 0.0)  # pulling: no force at all
    # the projected points' anchors slide so that the stick spring gives the cone force
    np.testing.assert_allclose(1e5 * (model.anchors[:2, 1] - points[:2, 1]), out[:2, 1])
    np.testing.assert_allclose(model.anchors[:, 0], points[:, 0])
    assert _project(model, out, points, None) is None  # idempotent
    # a tilted normal: the same projection in the normal's frame
    n = np.tile(np.array([[0.0], [0.6], [0.8]]), (1, 3))
    g = np.array([[80.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    g[:, 1] = 100.0 * n[:, 1]
    g[:, 0] += 100.0 * n[:, 0]
    out = _project(model, g, points, n)
    assert out is not None
    fn = (out * n).sum(axis=0)
    ft = out - fn * n
    assert fn[0] == pytest.approx(100.0) and np.linalg.norm(ft[:, 0]) == pytest.approx(50.0)
