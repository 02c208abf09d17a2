import math

import numpy as np
import pytest

from wbcomp.exceptions import ParameterError
from wbcomp.walking import WalkingConfig, build_schedule, foot_trajectories


def _feet(plan, dt=0.004, height=0.05):
    cfg = WalkingConfig(dt=dt, swing_height=height)
    schedule = build_schedule(plan, cfg)
    t = np.arange(math.floor(schedule.duration / dt + 1e-9) + 1) * dt
    return schedule, foot_trajectories(schedule, t, height)


def test_swing_apex_and_landing(plan):
    schedule, feet = _feet(plan)
    transitions = plan.transitions()
    for k, ph in enumerate(schedule.ss_phases()):
        tr = transitions[k]
        i = tr.touch_down.index
        dt = feet.t[1]
        lo, hi = np.rint(np.array([schedule.starts[ph], schedule.ends[ph]]) / dt).astype(int)
        z = feet.position[lo : hi + 1, i, 2]
        z0, z1 = tr.lift_off.position[2], tr.touch_down.position[2]
        mid = (lo + hi) // 2
        # Apex 0.05 m above the lift-off/touch-down line at mid-swing (exact sample) ...
        assert feet.position[mid, i, 2] - 0.5 * (z0 + z1) == pytest.approx(0.05)
        # ... and the clearance over the quintic base profile peaks there.
        s = np.linspace(0.0, 1.0, z.size)
        base = z0 + (z1 - z0) * (10 * s**3 - 15 * s**4 + 6 * s**5)
        assert np.max(z - base) == pytest.approx(0.05, abs=1e-12)
        assert np.argmax(z - base) == mid - lo
        # Lands exactly on the footstep, with zero velocity and acceleration.
        np.testing.assert_allclose(feet.position[hi, i], tr.touch_down.position, atol=1e-12)
        np.testing.assert_allclose(feet.velocity[[lo, hi], i], 0.0, atol=1e-12)
        np.testing.assert_allclose(feet.acceleration[[lo, hi], i], 0.0, atol=1e-12)
        assert feet.yaw[hi, i] == pytest.approx(tr.touch_down.yaw)
        # Velocity tends to zero at the ends (quintic): one tick in, |v| = O(dt²).
        assert np.linalg.norm(feet.velocity[hi - 1, i]) < 5e-2
        # The stance foot does not move.
        j = tr.stance.index
        np.testing.assert_allclose(
            feet.position[lo : hi + 1, j], np.tile(tr.stance.position, (hi + 1 - lo, 1))
        )
        assert not feet.contact[lo + 1 : hi, i].any()
        assert feet.contact[lo : hi + 1, j].all()


def test_velocity_and_acceleration_are_derivatives_of_position(plan):
    _, feet = _feet(plan, dt=0.0005)
    dt = 0.0005
    fd = (feet.position[2:] - feet.position[:-2]) / (2 * dt)
    np.testing.assert_allclose(fd, feet.velocity[1:-1], atol=2e-3)
    fd2 = (feet.velocity[2:] - feet.velocity[:-2]) / (2 * dt)
    np.testing.assert_allclose(fd2, feet.acceleration[1:-1], atol=5e-2)
    fdy = (feet.yaw[2:] - feet.yaw[:-2]) / (2 * dt)
    np.testing.assert_allclose(fdy, feet.yaw_rate[1:-1], atol=2e-3)


def test_both_feet_in_contact_outside_single_support(plan):
    schedule, feet = _feet(plan)
    k = schedule.phase_index(feet.t)
    single = schedule.kinds[k] == 2
    assert feet.contact[~single].all()
    assert (feet.contact[single].sum(axis=1) == 1).all()
    assert (feet.swing_phase[~single] == 0).all()


def test_transforms_are_rigid(plan):
    _, feet = _feet(plan)
    k = feet.t.size // 3
    T = feet.transforms(k)
    for i in range(2):
        R = T[i, :3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(T[i, :3, 3], feet.position[k, i])
        assert math.atan2(R[1, 0], R[0, 0]) == pytest.approx(
            math.remainder(feet.yaw[k, i], 2 * math.pi)
        )


def test_swing_height_validated(plan):
    schedule = build_schedule(plan, WalkingConfig())
    with pytest.raises(ParameterError):
        foot_trajectories(schedule, np.zeros(3), -0.01)


def test_plan_without_steps_keeps_both_feet_at_their_placements(plan):
    from wbcomp.walking import FootstepPlan

    still = FootstepPlan(plan.left_start, plan.right_start, ())
    _, feet = _feet(still)
    assert feet.contact.all()
    np.testing.assert_allclose(
        feet.position[:, 0], np.broadcast_to(plan.left_start.position, (feet.t.size, 3))
    )
    np.testing.assert_allclose(
        feet.position[:, 1], np.broadcast_to(plan.right_start.position, (feet.t.size, 3))
    )
    assert not feet.velocity.any()


def test_landing_profile_rises_first_and_comes_down_over_the_placement(plan):
    cfg = WalkingConfig(dt=0.001, swing_height=0.05)
    schedule = build_schedule(plan, cfg)
    t = np.arange(math.floor(schedule.duration / 0.001 + 1e-9) + 1) * 0.001
    feet = foot_trajectories(schedule, t, 0.05, 0.75, 0.15, 0.35, 0.45)
    for k, ph in enumerate(schedule.ss_phases()):
        tr = plan.transitions()[k]
        i = tr.touch_down.index
        lo, hi = np.rint(np.array([schedule.starts[ph], schedule.ends[ph]]) / 0.001).astype(int)
        s = (t[lo : hi + 1] - t[lo]) / (t[hi] - t[lo])
        p = feet.position[lo : hi + 1, i]
        z0 = tr.lift_off.position[2]
        # no horizontal motion before s = 0.15, none after 0.75
        np.testing.assert_allclose(p[s <= 0.15, :2] - tr.lift_off.position[:2], 0.0, atol=1e-9)
        np.testing.assert_allclose(p[s >= 0.75, :2] - tr.touch_down.position[:2], 0.0, atol=1e-9)
        # at the apex height between the end of the rise and the start of the descent
        band = (s >= 0.35) & (s <= 0.45)
        if tr.touch_down.position[2] == z0:  # flat step: exactly at the apex height
            np.testing.assert_allclose(p[band, 2] - z0, 0.05, atol=1e-9)
        np.testing.assert_allclose(p[-1], tr.touch_down.position, atol=1e-12)
        np.testing.assert_allclose(feet.velocity[[lo, hi], i], 0.0, atol=1e-9)


def test_landing_adapter_holds_the_touch_height_and_decays_in_the_next_swing():
    from wbcomp.walking.landing import LandingAdapter, LandingConfig

    land = LandingAdapter(
        LandingConfig(force_threshold=40.0, min_swing_phase=0.5, confirm_samples=1)
    )
    contact = np.array([True, False])
    # right foot swinging down, no force: no offset; a force before half the swing is ignored
    h = land.update(np.array([400.0, 100.0]), contact, np.array([0.0, 0.3]), np.array([0.0, 0.04]))
    assert not h.any()
    h = land.update(np.array([400.0, 0.0]), contact, np.array([0.0, 0.6]), np.array([0.0, 0.03]))
    assert not h.any()
    # touches at z = 0.025: held there while the plan descends to the ground
    land.update(np.array([300.0, 100.0]), contact, np.array([0.0, 0.7]), np.array([0.0, 0.025]))
    h = land.update(np.array([300.0, 0.0]), contact, np.array([0.0, 0.9]), np.array([0.0, 0.005]))
    assert abs(h[1] - 0.02) < 1e-12
    land.update(np.array([300.0, 0.0]), contact, np.array([0.0, 0.999]), np.array([0.0, 0.0]))
    h = land.update(np.array([250.0, 250.0]), np.array([True, True]), np.zeros(2), np.zeros(2))
    assert abs(h[1] - 0.025) < 1e-12  # stands on the box
    # next swing of the right foot: the offset decays to zero with the quintic
    sw = np.array([True, False])
    h1 = land.update(np.array([500.0, 0.0]), sw, np.array([0.0, 0.5]), np.array([0.0, 0.05])).copy()
    assert abs(h1[1] - 0.0125) < 1e-12
    h2 = land.update(np.array([500.0, 0.0]), sw, np.array([0.0, 0.999]), np.array([0.0, 0.0]))
    assert 0.0 <= h2[1] < 1e-6
    assert not land.update(np.zeros(2), sw, np.zeros(2), np.zeros(2))[0]


def test_landing_adapter_holds_a_touching_foot_at_its_measured_height():
    from wbcomp.walking.landing import LandingAdapter, LandingConfig

    contact, phase = np.array([True, False]), np.array([0.0, 0.7])
    heights = {}
    for mode in ("measured", "commanded"):
        land = LandingAdapter(
            LandingConfig(confirm_samples=1, touch_height=mode, touch_margin=0.002)
        )
        # commanded 18 mm (the command runs ahead), the sole measured on a 25 mm box
        land.update(
            np.array([300.0, 100.0]), contact, phase, np.array([0.0, 0.018]), np.array([0, 0.025])
        )
        h = land.update(np.array([300.0, 200.0]), contact, np.array([0.0, 0.9]), np.zeros(2))
        heights[mode] = float(h[1])
    assert heights["measured"] == pytest.approx(0.023)  # the margin below the measured height
    assert heights["commanded"] == pytest.approx(0.018)


def test_landing_adapter_disabled_gives_zero():
    from wbcomp.walking.landing import LandingAdapter, LandingConfig

    land = LandingAdapter(LandingConfig(enabled=False))
    h = land.update(
        np.array([0.0, 500.0]), np.array([True, False]), np.array([0.0, 0.9]), np.array([0.0, 0.01])
    )
    assert not h.any()


def test_landing_adapter_needs_consecutive_samples_to_take_a_touch_down():
    from wbcomp.walking.landing import LandingAdapter, LandingConfig

    land = LandingAdapter(
        LandingConfig(force_threshold=40.0, min_swing_phase=0.5, confirm_samples=3)
    )
    contact = np.array([True, False])
    phase, z = np.array([0.0, 0.7]), np.array([0.0, 0.03])
    # a single spike, then quiet: not a landing
    for fz in (500.0, 0.0, 0.0, 0.0):
        h = land.update(np.array([400.0, fz]), contact, phase, z)
    assert not land.touched[1] and h[1] == 0.0
    # three samples in a row: landed at the height of the third
    for fz in (100.0, 100.0):
        land.update(np.array([400.0, fz]), contact, phase, z)
    assert not land.touched[1]
    land.update(np.array([400.0, 100.0]), contact, phase, z)
    assert land.touched[1]


def test_decay_start_holds_the_height_a_foot_stood_at_until_then():
    from wbcomp.walking.landing import LandingAdapter, LandingConfig

    land = LandingAdapter(LandingConfig(decay_start=0.6))
    both = np.array([True, True])
    land.offset[:] = [0.0, 0.025]  # the right foot stood on a 2.5 cm box
    land.update(np.array([250.0, 250.0]), both, np.zeros(2), np.zeros(2))
    sw = np.array([True, False])
    for s in (0.0, 0.3, 0.6):  # held through the rise and the horizontal motion
        h = land.update(np.array([500.0, 0.0]), sw, np.array([0.0, s]), np.zeros(2))
        assert h[1] == pytest.approx(0.025)
    h = land.update(np.array([500.0, 0.0]), sw, np.array([0.0, 0.8]), np.zeros(2))
    assert h[1] == pytest.approx(0.0125)  # half-way through the descent: the quintic's half
    h = land.update(np.array([500.0, 0.0]), sw, np.array([0.0, 0.999]), np.zeros(2))
    assert 0.0 <= h[1] < 1e-6


def test_sole_leveler_counters_the_torso_tilt_while_swinging_then_decays():
    from wbcomp.walking.leveling import LevelingConfig, SoleLeveler

    cfg = LevelingConfig(
        enabled=True, gain=1.0, limit=0.05, decay_time=0.1, rate_limit=1e3, cutoff=None
    )
    lev = SoleLeveler(cfg, 0.004)
    standing = np.array([True, False])
    off = lev.update(np.array([0.02, -0.03]), standing)
    np.testing.assert_allclose(off[1], [-0.02, 0.03])  # the swing sole is levelled
    np.testing.assert_allclose(off[0], 0.0)  # the stance sole is not
    off = lev.update(np.array([0.2, -0.3]), standing)
    np.testing.assert_allclose(off[1], [-0.05, 0.05])  # clamped
    # lands: held, then decays with the time constant
    off = lev.update(np.array([0.0, 0.0]), np.array([True, True])).copy()
    np.testing.assert_allclose(off[1], np.array([-0.05, 0.05]) * math.exp(-0.04))
    for _ in range(250):
        off = lev.update(np.array([0.01, 0.01]), np.array([True, True]))
    assert np.all(np.abs(off) < 1e-5)
    # disabled: always zero
    off_lev = SoleLeveler(LevelingConfig(enabled=False), 0.004)
    assert not off_lev.update(np.array([0.1, 0.1]), np.array([False, False])).any()


def test_sole_leveler_ramps_in_holds_on_nan_and_turns_into_the_sole_axes():
    from wbcomp.walking.leveling import LevelingConfig, SoleLeveler

    lev = SoleLeveler(LevelingConfig(rate_limit=0.5, cutoff=None), 0.004)
    swing = np.array([False, False])
    off = lev.update(np.array([0.0, 0.04]), swing)
    np.testing.assert_allclose(off[:, 1], -0.002)  # 0.5 rad/s x 4 ms, not -0.04 at once
    for _ in range(30):
        off = lev.update(np.array([0.0, 0.04]), swing)
    np.testing.assert_allclose(off[:, 1], -0.04)
    held = off.copy()
    off = lev.update(np.array([math.nan, 0.0]), swing)  # IMU dropout: hold, do not snap
    np.testing.assert_array_equal(off, held)
    # a sole yawed by 90 deg from the torso heading: the torso pitch is the sole's roll
    lev = SoleLeveler(LevelingConfig(rate_limit=1e3, cutoff=None), 0.004)
    off = lev.update(np.array([0.0, 0.03]), swing, np.array([math.pi / 2, 0.0]))
    np.testing.assert_allclose(off[0], [-0.03, 0.0], atol=1e-12)
    np.testing.assert_allclose(off[1], [0.0, -0.03], atol=1e-12)
    with pytest.raises(ParameterError):
        SoleLeveler(LevelingConfig(), dt="fast")  # type: ignore[arg-type]


def test_sole_leveler_low_passes_the_tilt():
    """IMU sample noise does not reach the swing-sole targets; a step comes in at 2 Hz."""
    from wbcomp.walking.leveling import LevelingConfig, SoleLeveler

    dt = 0.004
    lev = SoleLeveler(LevelingConfig(rate_limit=1e3, cutoff=2.0), dt)
    swing = np.array([False, False])
    lev.update(np.zeros(2), swing)
    off = lev.update(np.array([0.0, 0.04]), swing)
    alpha = -math.expm1(-2.0 * math.pi * 2.0 * dt)
    assert off[0, 1] == pytest.approx(-0.04 * alpha)
    for _ in range(int(0.5 / dt)):  # 0.5 s = 6.3 time constants
        off = lev.update(np.array([0.0, 0.04]), swing)
    assert off[0, 1] == pytest.approx(-0.04, rel=0.01)
    rng = np.random.default_rng(0)
    lev.reset()
    spread = [lev.update(rng.normal(scale=0.01, size=2), swing)[0, 0] for _ in range(2000)]
    assert np.std(spread[500:]) < 0.25 * 0.01  # white noise attenuated


def _leaning_leveler(pitch, gain=1.0, **kw):
    """A leveler whose right (swinging) sole carries the correction of a forward lean."""
    from wbcomp.walking.leveling import LevelingConfig, SoleLeveler

    cfg = LevelingConfig(rate_limit=1e3, cutoff=None, position_gain=gain, **kw)
    lev = SoleLeveler(cfg, 0.004)
    lev.update(np.array([0.0, pitch]), np.array([True, False]))
    return lev


def _sole_targets(yaw=0.0):
    """Left sole standing at (0, 0.1, 0), right swinging 0.3 m ahead, 5 cm up; yawed."""
    c, s = math.cos(yaw), math.sin(yaw)
    Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    T = np.tile(np.eye(4), (2, 1, 1))
    for i, p in enumerate(([0.0, 0.1, 0.0], [0.3, -0.1, 0.05])):
        T[i, :3, :3] = Rz
        T[i, :3, 3] = Rz @ np.array(p)
    return T


SWING = np.array([True, False])  # the left foot stands, the right one swings


def test_level_positions_raise_a_foot_ahead_of_a_forward_leaning_stance():
    """A 4 deg forward lean lowers a foot 0.3 m ahead by ~2 cm; the swing target is turned
    back about the stance sole by the lean times ``position_gain``."""
    theta = math.radians(4.0)
    for gain in (1.0, 0.5):
        lev = _leaning_leveler(theta, gain)
        np.testing.assert_allclose(lev.offset[1], [0.0, -theta])
        T = _sole_targets()
        before = T.copy()
        lev.level_positions(before, T, SWING)
        np.testing.assert_array_equal(T[0], before[0])  # the standing sole stays
        np.testing.assert_array_equal(T[1, :3, :3], before[1, :3, :3])  # orientation kept
        d0, d1 = before[1, :3, 3] - before[0, :3, 3], T[1, :3, 3] - T[0, :3, 3]
        assert np.linalg.norm(d1) == pytest.approx(np.linalg.norm(d0), abs=1e-15)
        phi = gain * theta  # R_y(-phi) about the standing sole
        expected = [
            math.cos(phi) * 0.3 - math.sin(phi) * 0.05,
            -0.2,
            math.sin(phi) * 0.3 + math.cos(phi) * 0.05,
        ]
        np.testing.assert_allclose(d1, expected, atol=1e-15)
        np.testing.assert_allclose(lev.shift[1], T[1, :3, 3] - before[1, :3, 3], atol=0)
    assert T[1, 2, 3] - before[1, 2, 3] == pytest.approx(0.3 * math.sin(0.5 * theta), rel=0.05)
    # a backward lean lowers it instead
    lev = _leaning_leveler(-theta)
    T = _sole_targets()
    lev.level_positions(before, T, SWING)
    assert T[1, 2, 3] < before[1, 2, 3]


def test_level_positions_turn_with_the_soles_heading():
    """The same scene yawed by 60 deg (the correction is in the sole's axes) is the yawed
    result: the foot is raised by the same height, its horizontal move turns with it."""
    theta = math.radians(3.0)
    out = []
    for yaw in (0.0, math.radians(60.0)):
        lev = _leaning_leveler(theta)
        T = _sole_targets(yaw)
        before = T.copy()
        lev.level_positions(before, T, SWING)
        out.append(T[1, :3, 3] - before[1, :3, 3])
    c, s = math.cos(math.radians(60.0)), math.sin(math.radians(60.0))
    (x, y, z) = out[0]
    np.testing.assert_allclose(out[1], [c * x - s * y, s * x + c * y, z], atol=1e-15)


def test_level_positions_do_nothing_without_a_stance_sole_a_correction_or_a_gain():
    from wbcomp.walking.leveling import LevelingConfig, SoleLeveler

    theta = math.radians(4.0)
    for lev, standing in (
        (_leaning_leveler(theta), np.array([False, False])),  # nothing to turn about
        (_leaning_leveler(theta, gain=0.0), SWING),  # orientation only
        (_leaning_leveler(0.0), SWING),  # no lean
    ):
        T = _sole_targets()
        before = T.copy()
        lev.level_positions(before, T, standing)
        np.testing.assert_array_equal(T, before)
    off = SoleLeveler(LevelingConfig(enabled=False), 0.004)
    off.offset[1] = [0.0, -theta]  # even with a correction set by hand
    T = _sole_targets()
    before = T.copy()
    off.level_positions(before, T, SWING)
    np.testing.assert_array_equal(T, before)
    lev = _leaning_leveler(theta)
    lev.reset()
    assert not lev.shift.any() and not lev.offset.any()


def test_level_positions_decay_smoothly_after_the_touch_down_and_hold_in_flight():
    """At the touch-down the correction does not jump: it decays with
    ``position_decay_time``, also while the other foot lifts off and swings (the standing
    foot's target is never turned about a swinging one); with no foot down it is held."""
    theta = math.radians(4.0)
    lev = _leaning_leveler(theta, position_decay_time=0.04)
    plan = _sole_targets()
    T = plan.copy()
    lev.level_positions(plan, T, SWING)
    raised = float(lev.shift[1, 2])
    assert raised > 0.02
    decay = math.exp(-0.004 / 0.04)
    rises = []
    for k in range(60):  # lands; 40 ms later the left foot lifts off
        standing = np.array([k < 10, True])
        T = plan.copy()
        lev.level_positions(plan, T, standing)
        rises.append(T[1, 2, 3] - plan[1, 2, 3])
    np.testing.assert_allclose(rises, raised * decay ** np.arange(1, 61), rtol=1e-12)
    held = lev.shift.copy()
    T = plan.copy()
    lev.level_positions(plan, T, np.array([False, False]))  # flight: held and applied
    np.testing.assert_array_equal(lev.shift, held)
    np.testing.assert_array_equal(T[:, :3, 3], plan[:, :3, 3] + held)


def _rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def test_level_positions_undo_a_roll_lean_whatever_the_swing_soles_heading():
    """With both gains 1 the swing target is turned back about the stance sole by exactly
    the inverse of the lean, R_x(-phi), also for a swing sole yawed by 90 deg from the
    stance sole and the heading (the correction is read in that sole's own axes)."""
    from wbcomp.walking.leveling import LevelingConfig, SoleLeveler

    phi = math.radians(3.0)
    for yaw in (0.0, math.pi / 2):
        cfg = LevelingConfig(rate_limit=1e3, cutoff=None, position_gain=1.0)
        lev = SoleLeveler(cfg, 0.004)
        lev.update(np.array([phi, 0.0]), SWING, np.array([0.0, yaw]))
        T = _sole_targets()
        c, s = math.cos(yaw), math.sin(yaw)
        T[1, :3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        before = T.copy()
        lev.level_positions(before, T, SWING)
        p0, p1 = before[0, :3, 3], before[1, :3, 3]
        np.testing.assert_allclose(T[1, :3, 3], p0 + _rot_x(-phi) @ (p1 - p0), atol=1e-15)
        assert T[1, 2, 3] > before[1, 2, 3]  # a right foot under a lean to the right: up


def test_level_positions_rebuild_the_shift_at_a_lift_off():
    """A foot that lifts off with some leveling left gets its shift from that correction at
    once (the documented step, small: the correction has decayed over a whole stance)."""
    theta = math.radians(4.0)
    lev = _leaning_leveler(theta, gain=0.5)  # the defaults
    plan = _sole_targets()
    for _ in range(240):  # the right foot stands 0.96 s: its correction decays
        lev.update(np.zeros(2), np.array([True, True]))
        lev.level_positions(plan, plan.copy(), np.array([True, True]))
    assert np.abs(lev.shift).max() < 1e-9
    left = -lev.offset[1, 1]
    assert 0.0 < left < 0.05 * theta
    T = plan.copy()
    lev.level_positions(plan, T, SWING)  # lifts off (its correction not yet updated)
    assert lev.shift[1, 2] == pytest.approx(0.3 * math.sin(0.5 * left), rel=0.05)
    assert lev.shift[1, 2] < 5e-4


def test_leveling_position_options_are_validated():
    from wbcomp.exceptions import ConfigError
    from wbcomp.walking.leveling import LevelingConfig

    for bad in (-0.1, 1.5):
        with pytest.raises(ConfigError, match="position_gain"):
            LevelingConfig.from_dict({"position_gain": bad}, "leveling")
    with pytest.raises(ConfigError, match="position_decay_time"):
        LevelingConfig.from_dict({"position_decay_time": 0.0}, "leveling")


def test_level_positions_kernel_matches_the_reference():
    from wbcomp.walking import _kernels

    if _kernels.level_positions_step is None:
        pytest.skip("needs numba")
    rng = np.random.default_rng(3)
    for _ in range(200):
        T0 = _sole_targets(rng.uniform(-3, 3))
        T0[:, :3, 3] += rng.uniform(-0.2, 0.2, (2, 3))
        offset = rng.uniform(-0.09, 0.09, (2, 2))
        shift0 = rng.uniform(-0.01, 0.01, (2, 3))
        standing = rng.random(2) < 0.5
        outs = []
        for fn in (_kernels.level_positions_step, _kernels.level_positions_step_reference):
            T, shift = T0.copy(), shift0.copy()
            fn(T0.copy(), T, offset, shift, standing, 0.5, 0.9)
            outs.append((T, shift))
        np.testing.assert_allclose(outs[0][0], outs[1][0], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(outs[0][1], outs[1][1], rtol=1e-12, atol=1e-15)
