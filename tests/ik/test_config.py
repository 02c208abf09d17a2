import numpy as np
import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.ik import IKConfig, TaskConfig


def test_defaults_are_valid_and_soles_hard():
    cfg = IKConfig()
    assert cfg.soles.hard
    assert not cfg.com.hard
    assert cfg.dt == 0.004
    assert cfg.on_failure == "raise"


def test_from_dict_partial_nested_keeps_other_defaults():
    cfg = IKConfig.from_dict(
        {"com": {"priority": "hard"}, "torso": {"weight": 3}, "on_failure": "hold", "dt": 0.002}
    )
    assert cfg.com == TaskConfig(priority="hard", weight=IKConfig().com.weight)
    assert cfg.torso.weight == 3.0 and isinstance(cfg.torso.weight, float)
    assert cfg.on_failure == "hold"
    assert cfg.dt == 0.002
    assert cfg.soles == IKConfig().soles


@pytest.mark.parametrize(
    ("d", "path"),
    [
        ({"wieght": 1.0}, "ik.wieght"),
        ({"com": {"wieght": 1.0}}, "ik.com.wieght"),
        ({"com": {"priority": "scaled"}}, "ik.com.priority"),
        ({"com": {"weight": "heavy"}}, "ik.com.weight"),
        ({"com": {"weight": -1.0}}, "ik.com.weight"),
        ({"com": 3}, "ik.com"),
        ({"dt": 0.0}, "ik.dt"),
        ({"max_iterations": 2.5}, "ik.max_iterations"),
        ({"velocity_limits": "yes"}, "ik.velocity_limits"),
        ({"on_failure": "ignore"}, "ik.on_failure"),
        ({"posture_weight": True}, "ik.posture_weight"),
    ],
)
def test_from_dict_rejects_bad_entries_naming_the_path(d, path):
    with pytest.raises(ConfigError) as info:
        IKConfig.from_dict(d)
    assert info.value.path == path


def test_from_dict_custom_root_path():
    with pytest.raises(ConfigError, match=r"controller\.ik\.soles\.orientation_weight"):
        IKConfig.from_dict({"soles": {"orientation_weight": 0.0}}, path="controller.ik")


def test_not_a_mapping():
    with pytest.raises(ConfigError):
        IKConfig.from_dict([("dt", 0.1)])  # type: ignore[arg-type]


def test_joint_weights_hold_listed_joints_at_the_reference():
    import wbcomp
    from wbcomp.exceptions import NameLookupError
    from wbcomp.ik import WholeBodyIK

    robot = wbcomp.load_robot("bhr6p")
    q0 = robot.q_stand.copy()
    free = WholeBodyIK(robot, IKConfig())
    held = WholeBodyIK(robot, IKConfig(joint_weights={"waist_roll": 1e4, "waist_pitch": 1e4}))
    targets = free.targets_at(q0)
    # ask for a CoM 3 cm to the side: the free waist leans, the held one stays near 0
    moved = targets.__class__(
        targets.T_world_lsole,
        targets.T_world_rsole,
        targets.com_world + np.array([0.0, 0.03, 0.0]),
        targets.R_world_torso,
        targets.q_arms,
    )
    i = list(robot.joint_names).index("waist_roll")
    j0 = q0[7:]
    q_free = free.solve(moved, converge=True)
    q_held = held.solve(moved, converge=True)
    assert abs(q_free[i] - j0[i]) > 0.01
    assert abs(q_held[i] - j0[i]) < 0.2 * abs(q_free[i] - j0[i])
    with pytest.raises(NameLookupError, match="no_such_joint"):
        WholeBodyIK(robot, IKConfig(joint_weights={"no_such_joint": 1.0}))


def test_best_effort_reaches_a_jumped_target_where_hold_stays_still():
    import wbcomp
    from wbcomp.ik import WholeBodyIK

    robot = wbcomp.load_robot("bhr6p")
    q0 = robot.q_stand.copy()
    hold = WholeBodyIK(robot, IKConfig(on_failure="hold"))
    best = WholeBodyIK(robot, IKConfig(on_failure="best_effort"))
    t = hold.targets_at(q0)
    T_l = t.T_world_lsole.copy()
    T_l[0, 3] += 0.05  # 5 cm in one tick: beyond one velocity-limited step
    jumped = t.__class__(T_l, t.T_world_rsole, t.com_world, t.R_world_torso, t.q_arms)
    for _ in range(60):
        q_hold = hold.solve(jumped)
        q_best = best.solve(jumped)
    assert not hold.ok and np.allclose(q_hold, q0[7:])  # held still
    assert best.ok  # reached over the ticks
    assert np.all(np.isfinite(q_best))
