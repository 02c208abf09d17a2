"""Joint roles, named postures and the standing posture's distance from the joint limits."""

from __future__ import annotations

import shutil

import numpy as np
import pinocchio as pin
import pytest
import yaml

import wbcomp.robot as wr
from wbcomp.exceptions import ConfigError, NameLookupError, RobotDescriptionError
from wbcomp.paths import robots_dir
from wbcomp.robot_description import JOINT_ROLES

PITCH_ROLES = [f"{s}_{j}" for s in "lr" for j in ("hip_pitch", "knee_pitch", "ankle_pitch")]


def _world_axis(robot: wr.Robot, joint: str) -> np.ndarray:
    model = robot.model
    data = model.createData()
    pin.computeJointJacobians(model, data, robot.q_stand)
    jid = model.getJointId(robot.joint_name(joint))
    jac = pin.getJointJacobian(model, data, jid, pin.LOCAL_WORLD_ALIGNED)
    return np.asarray(jac[3:, robot.joint_v_index(joint)])


def test_bhr6p_roles_are_its_joint_names(bhr6p):
    assert set(bhr6p.joint_roles) == set(JOINT_ROLES)
    for role, name in bhr6p.joint_roles.items():
        assert role == name
        assert bhr6p.joint_index(role) == bhr6p.joint_names.index(name)


def test_talos_roles_resolve_to_its_joints(talos):
    assert talos.joint_name("l_knee_pitch") == "leg_left_4_joint"
    assert talos.joint_name("waist_pitch") == "torso_2_joint"
    assert talos.joint_q_index("r_hip_pitch") == talos.joint_q_index("leg_right_3_joint")
    assert talos.joint_v_index("l_elbow_pitch") == talos.joint_v_index("arm_left_4_joint")
    # a model joint name still resolves to itself
    assert talos.joint_name("head_1_joint") == "head_1_joint"


@pytest.mark.parametrize("robot_name", ["bhr6p", "talos"])
def test_pitch_roles_turn_about_the_lateral_axis(robot_name, bhr6p, talos):
    robot = {"bhr6p": bhr6p, "talos": talos}[robot_name]
    for role in [*PITCH_ROLES, "waist_pitch", "l_elbow_pitch", "r_elbow_pitch"]:
        axis = _world_axis(robot, role)
        assert abs(axis[1]) > 0.9, (role, axis)


@pytest.mark.parametrize("robot_name", ["bhr6p", "talos"])
def test_unknown_role_is_a_one_line_error(robot_name, bhr6p, talos):
    robot = {"bhr6p": bhr6p, "talos": talos}[robot_name]
    with pytest.raises(NameLookupError) as err:
        robot.joint_index("l_hip_pich")
    text = str(err.value)
    assert "\n" not in text
    assert "'l_hip_pich'" in text
    assert "l_hip_pitch" in text


def test_role_a_robot_lacks_is_unknown(talos):
    with pytest.raises(NameLookupError, match="waist_roll"):
        talos.joint_name("waist_roll")


def _copy_bhr6p(tmp_path, change):
    folder = tmp_path / "bot"
    shutil.copytree(robots_dir() / "bhr6p", folder)
    path = folder / "robot.yaml"
    data = yaml.safe_load(path.read_text())
    change(data)
    path.write_text(yaml.safe_dump(data))
    return folder


def test_unknown_role_key_in_description_names_its_path(tmp_path):
    folder = _copy_bhr6p(tmp_path, lambda d: d["joint_roles"].update(l_toe_pitch="l_ankle_pitch"))
    with pytest.raises(ConfigError) as err:
        wr.load_robot(folder)
    assert err.value.path == "joint_roles.l_toe_pitch"


def test_role_mapped_to_a_missing_joint_is_rejected(tmp_path):
    folder = _copy_bhr6p(tmp_path, lambda d: d["joint_roles"].update(waist_yaw="no_such_joint"))
    with pytest.raises(RobotDescriptionError, match=r"joint_roles\.waist_yaw"):
        wr.load_robot(folder)


@pytest.mark.parametrize("robot_name", ["bhr6p", "talos"])
def test_kneel_on_hands_posture_is_within_limits(robot_name, bhr6p, talos):
    robot = {"bhr6p": bhr6p, "talos": talos}[robot_name]
    posture = robot.posture("kneel_on_hands")
    assert posture.base_rpy[1] > 0.0  # leaning forward
    for joint, angle in posture.joints.items():
        j = robot.joint_index(joint)
        assert robot.q_min[j] <= angle <= robot.q_max[j]


def test_unknown_posture_lists_the_postures(talos):
    with pytest.raises(NameLookupError, match="kneel_on_hands"):
        talos.posture("sit")


def test_posture_outside_the_joint_range_is_rejected(tmp_path):
    def change(d):
        d["postures"]["kneel_on_hands"]["joints"]["l_knee_pitch"] = 9.0

    with pytest.raises(RobotDescriptionError, match=r"postures\.kneel_on_hands\.joints"):
        wr.load_robot(_copy_bhr6p(tmp_path, change))


@pytest.mark.parametrize("robot_name", ["bhr6p", "talos"])
def test_q_stand_is_strictly_inside_the_joint_limits(robot_name, bhr6p, talos):
    robot = {"bhr6p": bhr6p, "talos": talos}[robot_name]
    q = robot.q_stand[7:]
    assert (q > robot.q_min + wr.STAND_LIMIT_MARGIN).all()
    assert (q < robot.q_max - wr.STAND_LIMIT_MARGIN).all()


def test_q_stand_on_a_limit_is_rejected(tmp_path):
    # l_hip_yaw's range includes 0; put the standing angle exactly on its lower limit
    robot = wr.load_robot("bhr6p")
    low = float(robot.q_min[robot.joint_index("l_hip_yaw")])

    def change(d):
        d["q_stand"]["joints"].update(l_hip_yaw=low, r_hip_yaw=-low)

    with pytest.raises(RobotDescriptionError, match="strictly inside"):
        wr.load_robot(_copy_bhr6p(tmp_path, change))
