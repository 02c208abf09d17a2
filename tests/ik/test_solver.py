"""WholeBodyIK on BHR-6P: accuracy against Pinocchio FK, limits, failure modes."""

import numpy as np
import pinocchio as pin
import pytest

from wbcomp.exceptions import FrameError, IKError, NameLookupError
from wbcomp.ik import IKConfig, IKTargets, TaskConfig, WholeBodyIK
from wbcomp.robot import load_robot


@pytest.fixture(scope="module")
def robot():
    return load_robot("bhr6p")


@pytest.fixture
def ik(robot):
    return WholeBodyIK(robot)


def stand_targets(robot, q=None):
    """Targets read off a configuration with the Robot's own Pinocchio FK."""
    q = robot.q_stand if q is None else q
    f = robot.frames
    return IKTargets(
        T_world_lsole=robot.frame_placement(q, f.l_sole).homogeneous,
        T_world_rsole=robot.frame_placement(q, f.r_sole).homogeneous,
        com_world=robot.com(q),
        R_world_torso=robot.frame_placement(q, f.torso).rotation,
        q_arms={
            side: np.array([q[robot.joint_q_index(n)] for n in names])
            for side, names in robot.arm_joints.items()
        },
    )


def with_(t, **changes):
    d = dict(
        T_world_lsole=t.T_world_lsole,
        T_world_rsole=t.T_world_rsole,
        com_world=t.com_world,
        R_world_torso=t.R_world_torso,
        q_arms=t.q_arms,
    )
    d.update(changes)
    return IKTargets(**d)


def pose_errors(robot, q, frame, T_target):
    T = robot.frame_placement(q, frame)
    dp = np.linalg.norm(T.translation - T_target[:3, 3])
    dr = np.linalg.norm(pin.log3(T_target[:3, :3] @ T.rotation.T))
    return dp, dr


def random_reachable(robot, rng, scale=0.12):
    q = robot.q_stand.copy()
    idx = [robot.joint_q_index(n) for n in robot.joint_names]
    q[idx] = np.clip(
        q[idx] + rng.uniform(-scale, scale, len(idx)), robot.q_min + 0.05, robot.q_max - 0.05
    )
    q[:3] += rng.uniform(-0.03, 0.03, 3)
    rpy = rng.uniform(-0.05, 0.05, 3)
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(rpy)).coeffs()
    return q


def test_standing_targets_are_a_fixed_point(robot, ik):
    q = ik.solve(stand_targets(robot))
    assert q.shape == (robot.n_joints,)
    np.testing.assert_allclose(q, robot.q_stand[7:], atol=1e-9)
    assert ik.ok


@pytest.mark.parametrize("seed", range(5))
def test_random_reachable_targets_match_pinocchio_fk(robot, ik, seed):
    rng = np.random.default_rng(seed)
    q_goal = random_reachable(robot, rng)
    t = stand_targets(robot, q_goal)
    q_cmd = ik.solve(t, converge=True)
    q = ik.q
    np.testing.assert_array_equal(q[7:], q_cmd)  # the command is the joint part
    for frame, T in (
        (robot.frames.l_sole, t.T_world_lsole),
        (robot.frames.r_sole, t.T_world_rsole),
    ):
        dp, dr = pose_errors(robot, q, frame, T)
        assert dp <= 1e-4 and dr <= 1e-3, (frame, dp, dr)
    assert np.linalg.norm(robot.com(q) - t.com_world) <= 1e-4
    assert ik.ok and ik.iterations < IKConfig().max_iterations


def test_command_is_in_joint_names_order(robot, ik):
    rng = np.random.default_rng(7)
    t = stand_targets(robot, random_reachable(robot, rng))
    q_cmd = ik.solve(t, converge=True)
    q = ik.q
    for k, name in enumerate(robot.joint_names):
        assert q_cmd[k] == q[robot.joint_q_index(name)]


@pytest.mark.parametrize(
    "offset",
    [
        pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.025])),  # 2.5 cm sole height offset
        pin.SE3(pin.rpy.rpyToMatrix(0.0, np.deg2rad(5.0), 0.0), np.zeros(3)),  # 5° pitch
        pin.SE3(pin.rpy.rpyToMatrix(np.deg2rad(5.0), 0.0, 0.0), np.zeros(3)),  # 5° roll
    ],
    ids=["z+2.5cm", "pitch5deg", "roll5deg"],
)
def test_sole_offset_tracked_exactly_other_sole_stays(robot, ik, offset):
    t0 = stand_targets(robot)
    T_l = t0.T_world_lsole @ offset.homogeneous  # offset in the sole frame
    t = with_(t0, T_world_lsole=T_l)
    ik.solve(t, converge=True)
    q = ik.q
    dp, dr = pose_errors(robot, q, robot.frames.l_sole, T_l)
    assert dp < 1e-9 and dr < 1e-9
    dp, dr = pose_errors(robot, q, robot.frames.r_sole, t0.T_world_rsole)
    assert dp < 1e-9 and dr < 1e-9
    assert np.linalg.norm(robot.com(q) - t.com_world) <= 1e-4


def test_ramped_offset_tracked_tick_by_tick(robot, ik):
    t0 = stand_targets(robot)
    for k in range(1, 51):  # 2.5 cm in 50 ticks (0.2 s), one QP per tick
        T_l = t0.T_world_lsole.copy()
        T_l[2, 3] += 0.025 * k / 50
        t = with_(t0, T_world_lsole=T_l)
        ik.solve(t)
        dp, dr = pose_errors(robot, ik.q, robot.frames.l_sole, T_l)
        assert dp < 1e-5 and dr < 1e-5
        dp, dr = pose_errors(robot, ik.q, robot.frames.r_sole, t0.T_world_rsole)
        assert dp < 1e-5 and dr < 1e-5


def test_joint_and_velocity_limits_hold_for_unreachable_targets(robot):
    ik = WholeBodyIK(robot, IKConfig(soles=TaskConfig("soft", weight=100.0)))
    t0 = stand_targets(robot)
    T_l = t0.T_world_lsole.copy()
    T_l[:3, 3] += [0.4, 0.3, -0.5]
    t = with_(t0, T_world_lsole=T_l, com_world=t0.com_world + np.array([0.3, 0.0, 0.3]))
    step_max = robot.v_max * IKConfig().dt
    prev = ik.q_cmd
    for _ in range(60):
        q = ik.solve(t)
        assert np.all(np.abs(q - prev) <= step_max * (1 + 1e-9))
        assert np.all(q >= robot.q_min - 1e-9) and np.all(q <= robot.q_max + 1e-9)
        prev = q
    q = ik.solve(t, converge=True)
    assert np.all(q >= robot.q_min - 1e-9) and np.all(q <= robot.q_max + 1e-9)
    at_limit = np.isclose(q, robot.q_min, atol=1e-6) | np.isclose(q, robot.q_max, atol=1e-6)
    assert at_limit.any()  # the target really was out of reach
    assert ik.ok  # soft tasks: best effort is not a failure


def test_impossible_hard_target_raises_with_residuals(robot, ik):
    t0 = stand_targets(robot)
    T_l = t0.T_world_lsole.copy()
    T_l[2, 3] -= 0.5
    q_before = ik.q
    with pytest.raises(IKError) as info:
        ik.solve(with_(t0, T_world_lsole=T_l), converge=True)
    assert info.value.residuals["l_sole.position"] == pytest.approx(0.5, abs=1e-6)
    assert not ik.ok and ik.last_error is info.value
    np.testing.assert_array_equal(ik.q, q_before)  # state rolled back
    ik.solve(t0)
    assert ik.ok and ik.last_error is None


def test_hold_returns_last_valid_command_and_flags(robot):
    ik = WholeBodyIK(robot, IKConfig(on_failure="hold"))
    t0 = stand_targets(robot)
    T_l = t0.T_world_lsole.copy()
    T_l[2, 3] += 0.01
    q_valid = ik.solve(with_(t0, T_world_lsole=T_l), converge=True)
    T_bad = T_l.copy()
    T_bad[0, 3] += 1.0
    q = ik.solve(with_(t0, T_world_lsole=T_bad))
    np.testing.assert_array_equal(q, q_valid)
    assert not ik.ok
    assert isinstance(ik.last_error, IKError)
    assert ik.last_error.residuals["l_sole.position"] > 0.9
    ik.solve(with_(t0, T_world_lsole=T_l))
    assert ik.ok


def test_missed_hard_target_beyond_tolerance_is_a_failure(robot):
    # One linearised step toward a 5 cm jump misses by more than a tight tolerance.
    cfg = IKConfig(velocity_limits=False, position_tolerance=1e-7, on_failure="hold")
    ik = WholeBodyIK(robot, cfg)
    t0 = stand_targets(robot)
    T_l = t0.T_world_lsole.copy()
    T_l[:3, 3] += [0.05, 0.0, 0.05]
    ik.solve(with_(t0, T_world_lsole=T_l))
    assert not ik.ok
    assert "missed its target" in str(ik.last_error)
    assert ik.last_error is not None and ik.last_error.residuals["l_sole.position"] > 1e-7


def test_non_finite_target_fails_explicitly(robot, ik):
    t0 = stand_targets(robot)
    with pytest.raises(IKError):
        ik.solve(with_(t0, com_world=np.array([np.nan, 0.0, 0.8])))
    assert np.isfinite(ik.q).all()


def test_same_inputs_same_output(robot):
    rng = np.random.default_rng(3)
    targets = [stand_targets(robot, random_reachable(robot, rng, scale=0.02)) for _ in range(3)]
    a, b = WholeBodyIK(robot), WholeBodyIK(robot)
    out_a = [a.solve(t, iterations=5) for t in targets]
    out_b = [b.solve(t, iterations=5) for t in targets]
    a.reset(robot.q_stand)
    out_a2 = [a.solve(t, iterations=5) for t in targets]
    for x, y, z in zip(out_a, out_b, out_a2, strict=True):
        np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(x, z)


def test_reset_reseeds_and_clamps(robot, ik):
    q = robot.q_stand.copy()
    k = robot.joint_q_index(robot.joint_names[3])
    q[k] = robot.q_max[3] + 1.0
    ik.reset(q)
    assert ik.q_cmd[3] == robot.q_max[3]
    ik.reset(robot.q_stand[7:])  # joints only: base from q_stand
    np.testing.assert_allclose(ik.q, robot.q_stand, atol=1e-12)
    with pytest.raises(ValueError):
        ik.reset(np.zeros(5))


def test_arm_targets_and_optional_tasks(robot, ik):
    t0 = stand_targets(robot)
    names = robot.arm_joints["left"]
    q_left = np.array([robot.q_stand[robot.joint_q_index(n)] for n in names]) + np.array(
        [0.3, 0.2, -0.3]
    )
    q_cmd = ik.solve(with_(t0, q_arms={"left": q_left}), converge=True)
    got = np.array([q_cmd[robot.joint_names.index(n)] for n in names])
    np.testing.assert_allclose(got, q_left, atol=1e-6)
    # Without arm targets the arms return to the reference posture; no torso task is fine.
    q_cmd = ik.solve(with_(t0, q_arms=None, R_world_torso=None), converge=True)
    got = np.array([q_cmd[robot.joint_names.index(n)] for n in names])
    ref = np.array([robot.q_stand[robot.joint_q_index(n)] for n in names])
    np.testing.assert_allclose(got, ref, atol=1e-6)
    with pytest.raises(NameLookupError, match="side"):
        ik.solve(with_(t0, q_arms={"middle": np.zeros(3)}))


def test_torso_orientation_task(robot, ik):
    t0 = stand_targets(robot)
    R = t0.R_world_torso @ pin.rpy.rpyToMatrix(0.05, 0.1, 0.0)
    ik.solve(with_(t0, R_world_torso=R), converge=True)
    R_got = robot.frame_placement(ik.q, robot.frames.torso).rotation
    assert np.linalg.norm(pin.log3(R @ R_got.T)) < 1e-4


class _RenamedFrames:
    """The robot with one frame role pointing at a frame that does not exist."""

    def __init__(self, robot, **frames):
        import dataclasses

        self._robot = robot
        self.frames = dataclasses.replace(robot.frames, **frames)

    def __getattr__(self, name):
        return getattr(self._robot, name)


def test_unknown_frame_gives_frame_error_listing_names(robot):
    with pytest.raises(FrameError) as info:
        WholeBodyIK(_RenamedFrames(robot, l_sole="left_foot_typo"))
    assert info.value.name == "left_foot_typo"
    assert "l_sole" in info.value.valid
    assert "left_foot_typo" in str(info.value) and "r_sole" in str(info.value)


def test_hard_com_config(robot):
    ik = WholeBodyIK(robot, IKConfig.from_dict({"com": {"priority": "hard"}}))
    t0 = stand_targets(robot)
    t = with_(t0, com_world=t0.com_world + np.array([0.02, -0.01, -0.02]))
    ik.solve(t, converge=True)
    assert np.linalg.norm(robot.com(ik.q) - t.com_world) < 1e-9
    assert "com" in ik.residuals


def test_arm_targets_sent_only_on_change_give_the_same_commands(robot):
    """Skipping unchanged arm targets (and resending zeros) changes no command."""
    t0 = stand_targets(robot)
    left = t0.q_arms["left"]
    streams = [
        {"left": left + 0.2, "right": t0.q_arms["right"]},
        {"left": left + 0.2, "right": t0.q_arms["right"]},
        {"left": np.zeros(3), "right": t0.q_arms["right"]},
        {"left": -np.zeros(3), "right": t0.q_arms["right"]},
        None,  # the reference posture
        {"left": left - 0.1, "right": t0.q_arms["right"] + 0.05},
    ]
    cached, uncached = WholeBodyIK(robot), WholeBodyIK(robot)
    for i, q_arms in enumerate(streams * 3):
        if i == 9:  # a new reference posture must reach both
            q_ref = np.asarray(robot.q_stand[7:], dtype=float) + 0.01
            cached.set_reference_posture(q_ref)
            uncached.set_reference_posture(q_ref)
        uncached._arm_sent = dict.fromkeys(uncached._arm_sent)  # forget: always send
        targets = with_(t0, q_arms=q_arms)
        a, b = cached.solve(targets), uncached.solve(targets)
        assert a.tobytes() == b.tobytes()
    arm = [robot.joint_names.index(n) for n in robot.arm_joints["left"]]
    q = cached.solve(with_(t0, q_arms={"left": left + 0.1}), converge=True)
    np.testing.assert_allclose(q[arm], left + 0.1, atol=1e-4)  # a soft task
