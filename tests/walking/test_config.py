import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.walking import PostureConfig, StabilizerConfig, WalkingConfig


def test_defaults_are_the_bhr6p_figures():
    cfg = WalkingConfig()
    assert cfg.step_time == 0.8 and cfg.ds_ratio == 0.2
    assert cfg.ds_time == pytest.approx(0.16)
    assert cfg.ss_time == pytest.approx(0.64)
    # 1.35 km/h with 0.8 s steps: 0.30 m per step.
    assert cfg.step_length / cfg.step_time * 3.6 == pytest.approx(1.35)
    assert cfg.b == pytest.approx((0.8 / 9.81) ** 0.5)
    assert cfg.omega * cfg.b == pytest.approx(1.0)
    assert StabilizerConfig().q_weights == (1.0, 1.0, 4.0, 1.0, 1.0)


def test_from_dict_builds_typed_configs():
    cfg = WalkingConfig.from_dict({"step_time": 1, "n_steps": 4, "first_side": "left"})
    assert cfg.step_time == 1.0 and isinstance(cfg.step_time, float)
    assert cfg.n_steps == 4 and cfg.first_side == "left"
    st = StabilizerConfig.from_dict({"q_weights": [1, 2, 3, 4, 5], "r": 0.1})
    assert st.q_weights == (1.0, 2.0, 3.0, 4.0, 5.0)
    assert PostureConfig.from_dict({"kp_pitch": 10}).kp_pitch == 10.0
    assert cfg.replace(n_steps=2).n_steps == 2


@pytest.mark.parametrize(
    ("cls", "d", "path"),
    [
        (WalkingConfig, {"step_tme": 0.8}, "task.walking.step_tme"),
        (WalkingConfig, {"step_time": "fast"}, "task.walking.step_time"),
        (WalkingConfig, {"step_time": -0.8}, "task.walking.step_time"),
        (WalkingConfig, {"n_steps": True}, "task.walking.n_steps"),
        (WalkingConfig, {"n_steps": 2.0}, "task.walking.n_steps"),
        (WalkingConfig, {"n_steps": 0}, "task.walking.n_steps"),
        (WalkingConfig, {"ds_ratio": 0.0}, "task.walking.ds_ratio"),
        (WalkingConfig, {"ds_split": 1.5}, "task.walking.ds_split"),
        (WalkingConfig, {"first_side": "middle"}, "task.walking.first_side"),
        (WalkingConfig, {"ds_polynomial": "linear"}, "task.walking.ds_polynomial"),
        (WalkingConfig, {"dt": 1.0}, "task.walking.dt"),
        (StabilizerConfig, {"q_weights": [1, 1, 4]}, "task.walking.q_weights"),
        (StabilizerConfig, {"q_weights": [1, 1, "x", 1, 1]}, "task.walking.q_weights.2"),
        (StabilizerConfig, {"q_weights": [1, 1, -4, 1, 1]}, "task.walking.q_weights.2"),
        (StabilizerConfig, {"q_weights": 4.0}, "task.walking.q_weights"),
        (StabilizerConfig, {"r": 0}, "task.walking.r"),
        (StabilizerConfig, {"gain_mapping": "lsq"}, "task.walking.gain_mapping"),
        (PostureConfig, {"torque_limit": 0.0}, "task.walking.torque_limit"),
        (PostureConfig, {"kd_roll": None}, "task.walking.kd_roll"),
    ],
)
def test_from_dict_names_the_offending_path(cls, d, path):
    with pytest.raises(ConfigError) as err:
        cls.from_dict(d, "task.walking")
    assert err.value.path == path


def test_from_dict_needs_a_mapping():
    with pytest.raises(ConfigError) as err:
        WalkingConfig.from_dict([("step_time", 0.8)])  # type: ignore[arg-type]
    assert err.value.path == "walking"
    with pytest.raises(ConfigError):
        WalkingConfig(step_width=-0.1)


def test_posture_gains_scale_with_the_robot_mass():
    base = PostureConfig()
    heavy = base.for_mass(90.0)
    s = 90.0 / base.reference_mass
    assert heavy.kp_roll == pytest.approx(base.kp_roll * s)
    assert heavy.kp_pitch == pytest.approx(base.kp_pitch * s)
    assert heavy.kd_roll == pytest.approx(base.kd_roll * s)
    assert heavy.kd_pitch == pytest.approx(base.kd_pitch * s)
    assert heavy.torque_limit == pytest.approx(base.torque_limit * s)
    assert heavy.min_total_force == base.min_total_force  # a threshold, not a gain
    assert heavy.for_mass(90.0) == heavy  # the same law again
    assert base.for_mass(base.reference_mass) == base
    with pytest.raises(ConfigError, match=r"walking\.mass"):
        base.for_mass(0.0)
