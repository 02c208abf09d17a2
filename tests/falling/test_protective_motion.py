from __future__ import annotations

import math

import numpy as np
import pytest

from wbcomp.exceptions import ControlError, ParameterError
from wbcomp.falling import protective_motion as pm
from wbcomp.falling.config import ProtectiveMotionConfig
from wbcomp.falling.fall_simulation import simulate
from wbcomp.falling.profiles import ViaPointProfile
from wbcomp.falling.protective_motion import (
    ProtectiveMotion,
    fall_problem,
    load_protective_motion,
    map_to_whole_body,
    settings_hash,
)
from wbcomp.falling.wholebody import WholeBodyFallMap


def test_committed_file_is_current(packaged_motion, bhr6p):
    """Fails when a setting, the robot or MODEL_VERSION changed: regenerate the file
    with ``python -m wbcomp.falling``."""
    assert packaged_motion.metadata["settings_hash"] == settings_hash(
        bhr6p, ProtectiveMotionConfig()
    )
    assert packaged_motion.joint_names == bhr6p.joint_names


def test_respects_joint_position_and_velocity_limits(packaged_motion, bhr6p):
    q = packaged_motion.q
    assert np.all(q >= bhr6p.q_min - 1e-9) and np.all(q <= bhr6p.q_max + 1e-9)
    rates = np.diff(q, axis=0) / np.diff(packaged_motion.times)[:, None]
    assert np.all(np.abs(rates) <= 1.02 * bhr6p.v_max)
    np.testing.assert_allclose(q[0], bhr6p.q_stand[7:], atol=1e-9)


def _contact_min_heights(robot, q):
    out = {}
    for body in robot.contact_bodies:
        T = robot.frame_placement(q, body.frame)
        out[body.name] = float(np.min((T.rotation @ body.points.T)[2] + T.translation[2]))
    return out


def test_soles_knees_chest_follow_the_model(packaged_motion, bhr6p):
    """With the base following the model, the knee contact points reach the ground exactly
    at the modelled knee touchdown, the toes stay on the ground, and the chest lands last."""
    robot, motion = bhr6p, packaged_motion
    t_knee, t_hand, t_chest = (
        motion.knee_contact_time, motion.hand_contact_time, motion.chest_contact_time
    )  # fmt: skip
    assert 0.0 < t_knee < t_hand < t_chest < motion.duration
    for side in ("l_knee", "r_knee"):
        assert robot.frame_position(motion.configuration(t_knee), side)[2] == pytest.approx(
            0.0, abs=1e-6
        )
        for t in np.linspace(0.0, t_knee - 0.01, 20):
            assert robot.frame_position(motion.configuration(t), side)[2] > 1e-4
    assert robot.frame_position(motion.configuration(t_chest), "chest")[2] == pytest.approx(
        0.0, abs=1e-6
    )
    for t in motion.times[(motion.times <= t_chest)][::3]:  # samples (no base interpolation)
        q = motion.configuration(t)
        heights = _contact_min_heights(robot, q)
        assert heights["l_sole"] >= -1e-6 and heights["r_sole"] >= -1e-6
        if t < t_knee:  # tipping over the toe edge: the soles' front corners on the ground
            assert min(heights["l_sole"], heights["r_sole"]) == pytest.approx(0.0, abs=1e-6)
        assert robot.frame_position(q, "head")[2] - 0.09 >= -1e-6
    # the hands reach the ground after the knees, before the chest
    for t in motion.times[motion.times < t_hand - 0.005]:
        q = motion.configuration(t)
        assert min(robot.frame_position(q, f)[2] for f in ("l_hand", "r_hand")) > 0.0


def test_sample_interpolates_and_holds(packaged_motion):
    m = packaged_motion
    np.testing.assert_allclose(m.sample(m.times[10]), m.q[10])
    np.testing.assert_allclose(
        m.sample(0.5 * (m.times[10] + m.times[11])), 0.5 * (m.q[10] + m.q[11])
    )
    np.testing.assert_allclose(m.sample(-1.0), m.q[0])
    np.testing.assert_allclose(m.sample(m.duration + 5.0), m.q[-1])
    assert m.configuration(0.3).shape == (7 + m.q.shape[1],)


def test_save_load_round_trip(packaged_motion, tmp_path):
    path = tmp_path / "motion.npz"
    packaged_motion.save(path)
    loaded = ProtectiveMotion.load(path)
    np.testing.assert_array_equal(loaded.q, packaged_motion.q)
    np.testing.assert_array_equal(loaded.times, packaged_motion.times)
    assert loaded.metadata == packaged_motion.metadata
    assert loaded.hand_contact_time == packaged_motion.hand_contact_time


def test_value_validation(packaged_motion):
    with pytest.raises(ParameterError):
        ProtectiveMotion(
            times=np.array([0.0, 0.0]), q=np.zeros((2, 21)),
            joint_names=packaged_motion.joint_names,
            base_position=np.zeros((2, 3)), base_quaternion=np.zeros((2, 4)),
            knee_contact_time=0.1, hand_contact_time=0.2, chest_contact_time=0.3,
        )  # fmt: skip


def test_mapping_is_reproducible(packaged_motion, bhr6p):
    config = ProtectiveMotionConfig()
    wmap = WholeBodyFallMap(bhr6p, config)
    problem = fall_problem(wmap, config)
    sim = problem.simulate(np.array(packaged_motion.metadata["two_phase"]["x"]))
    motion = map_to_whole_body(wmap, sim, config)
    np.testing.assert_allclose(motion.q, packaged_motion.q, atol=1e-9)
    np.testing.assert_allclose(motion.base_position, packaged_motion.base_position, atol=1e-9)


def test_wholebody_points_match_the_reduced_model(bhr6p):
    wmap = WholeBodyFallMap(bhr6p)
    model = wmap.model
    g = model.geometry
    rng = np.random.default_rng(0)
    lo, hi = model.leg_length_range
    for _ in range(5):
        theta, length = rng.uniform(-0.2, 0.6), rng.uniform(lo, hi)
        psi = rng.uniform(*model.flywheel_range)
        beta = theta + model.alpha(length)
        a = model.lower_leg_length
        joint = (g.toe[0] + a * math.sin(beta), a * math.cos(beta))
        pts = model.points(joint, theta - model.gamma(length), psi, beta)
        q = wmap.configuration(wmap.joint_angles(model.knee_angle(length), psi), beta)
        data = bhr6p.fk(q)
        world = {
            "knee": bhr6p.frame_position(q, "l_knee"),
            "chest": bhr6p.frame_position(q, "chest"),
            "head": bhr6p.frame_position(q, "head"),
            "hip": data.oMi[bhr6p.model.getJointId("l_hip_pitch")].translation,
            "knee_joint": data.oMi[bhr6p.model.getJointId("l_knee_pitch")].translation,
        }
        for name, p in world.items():
            np.testing.assert_allclose(pts[name], p[[0, 2]], atol=1e-9)


def test_cache_regenerates_only_when_settings_change(bhr6p, packaged_motion, tmp_path, monkeypatch):
    calls = []

    def fake_generate(robot, config):
        calls.append(config)
        meta = dict(packaged_motion.metadata, settings_hash=settings_hash(robot, config))
        motion = ProtectiveMotion(
            times=packaged_motion.times, q=packaged_motion.q,
            joint_names=packaged_motion.joint_names, base_position=packaged_motion.base_position,
            base_quaternion=packaged_motion.base_quaternion,
            knee_contact_time=packaged_motion.knee_contact_time,
            hand_contact_time=packaged_motion.hand_contact_time,
            chest_contact_time=packaged_motion.chest_contact_time, metadata=meta,
        )  # fmt: skip
        return motion, None

    monkeypatch.setattr(pm, "generate", fake_generate)
    # default settings: the committed file is used, nothing is generated
    load_protective_motion(bhr6p, directory=tmp_path)
    assert calls == []
    # a changed setting: generated once, then read from the cache
    changed = ProtectiveMotionConfig(elbow_flexion=0.25)
    first = load_protective_motion(bhr6p, changed, directory=tmp_path)
    assert len(calls) == 1
    second = load_protective_motion(bhr6p, changed, directory=tmp_path)
    assert len(calls) == 1
    assert second.metadata["settings_hash"] == first.metadata["settings_hash"]
    assert second.metadata["settings_hash"] != packaged_motion.metadata["settings_hash"]
    load_protective_motion(bhr6p, changed, directory=tmp_path, regenerate=True)
    assert len(calls) == 2


def test_mapping_rejects_a_fall_without_knee_phase(bhr6p):
    wmap = WholeBodyFallMap(bhr6p)
    model = wmap.model
    sim = simulate(
        model, ViaPointProfile.constant(model.stand_length), ViaPointProfile.constant(0.0),
        model.stand_angle + 0.2, 0.8, two_phase=False,
    )  # fmt: skip
    with pytest.raises(ControlError):
        map_to_whole_body(wmap, sim)
