import math

import numpy as np
import pytest

from wbcomp.control.analysis import discrete_loop_matrix, discrete_loop_matrix_filtered
from wbcomp.control.config import PRESETS, TABLE_I_R
from wbcomp.control.gains import lqr_gains
from wbcomp.exceptions import ConfigError, ParameterError
from wbcomp.walking.ankle import AnkleCompliance
from wbcomp.walking.controller_config import WalkingControllerConfig
from wbcomp.walking.paper_preset import (
    IDENTIFIED_BUILTIN,
    IDENTIFIED_MUJOCO,
    PAPER_R_SCALE,
    PAPER_R_SCALE_MUJOCO,
    apply_paper_preset,
)

TABLE_I_NAMES = {"z": "ankle_z", "roll": "ankle_roll", "pitch": "ankle_pitch"}


def _radius(M: np.ndarray) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(M))))


@pytest.mark.parametrize("name", ["paper", "paper_table_i", "paper_mujoco"])
def test_paper_preset_runs_the_printed_laws_only(name):
    cfg = WalkingControllerConfig.from_dict({"preset": name, "ankle_compliance": {"enabled": True}})
    ankle = cfg.ankle_compliance
    assert cfg.preset == name
    assert ankle.enabled and ankle.desired_force == "pattern"
    assert ankle.rate_deadband == (0.0, 0.0, 0.0)
    assert all(math.isinf(v) for v in ankle.rate_error_limit)
    assert ankle.damping is None and ankle.dcm_cop_gain == (0.0, 0.0)
    assert ankle.cop_margin is None and not ankle.tilt_guard
    stages = ("landing", "leveling", "conformation", "step_adjustment", "step_timing")
    for stage in (*stages, "dynamics_filter"):
        assert not getattr(cfg, stage).enabled, stage
    assert cfg.stabilizer.enabled and cfg.posture.enabled  # the paper's Eqs. (19), (27)


def test_keys_after_the_preset_change_it_and_the_default_is_unchanged():
    cfg = WalkingControllerConfig.from_dict(
        {"preset": "paper", "ankle_compliance": {"desired_force": "measured_total"}}
    )
    assert cfg.ankle_compliance.desired_force == "measured_total"
    assert cfg.ankle_compliance.rate_deadband == (0.0, 0.0, 0.0)
    default = WalkingControllerConfig.from_dict({})
    assert WalkingControllerConfig.from_dict({"preset": "wbcomp"}) == default
    assert default.ankle_compliance.rate_deadband != (0.0, 0.0, 0.0)
    assert default.landing.enabled and default.preset == "wbcomp"


def test_unknown_preset_names_the_field():
    with pytest.raises(ConfigError, match=r"controller\.config\.preset"):
        WalkingControllerConfig.from_dict({"preset": "printed"})
    with pytest.raises(ParameterError, match="preset"):
        apply_paper_preset(WalkingControllerConfig(), "wbcomp")


def test_table_i_preset_keeps_the_default_design_models():
    ankle = WalkingControllerConfig.from_dict({"preset": "paper_table_i"}).ankle_compliance
    for axis, preset in TABLE_I_NAMES.items():
        a, p = getattr(ankle, axis), PRESETS[preset]
        assert (a.k1, a.k2, a.b, a.R) == (p.k1, p.k2, p.b, p.R)


#: Preset -> (the plant's identified models, its R factors).
DESIGNS = {
    "paper": (IDENTIFIED_BUILTIN, PAPER_R_SCALE),
    "paper_mujoco": (IDENTIFIED_MUJOCO, PAPER_R_SCALE_MUJOCO),
}


@pytest.mark.parametrize("preset", list(DESIGNS))
@pytest.mark.parametrize("axis", ["z", "roll", "pitch"])
def test_paper_gains_are_stable_with_the_rate_term_on_the_identified_model(preset, axis):
    """Eq. (18) with ḟ at T = 4 ms on the models identified on each plant: the preset's R
    is stable, Table I's R is not."""
    ankle = WalkingControllerConfig.from_dict({"preset": preset}).ankle_compliance
    a = getattr(ankle, axis)
    models, scale = DESIGNS[preset]
    model = models[axis]
    assert (a.k1, a.k2, a.b) == (model.k1, model.k2, model.b)
    assert a.R == pytest.approx(TABLE_I_R[TABLE_I_NAMES[axis]] * scale[axis])
    kappa = a.gains().kappa
    assert _radius(discrete_loop_matrix(model, kappa, 0.004)) < 1.0
    assert _radius(discrete_loop_matrix_filtered(model, kappa, 0.004, a.derivative.cutoff)) < 1.0
    table_i = lqr_gains(model, a.Q, TABLE_I_R[TABLE_I_NAMES[axis]]).kappa
    assert _radius(discrete_loop_matrix(model, table_i, 0.004)) > 1.0
    smaller = lqr_gains(model, a.Q, a.R / 10.0).kappa  # the smallest power of ten
    exact = _radius(discrete_loop_matrix(model, smaller, 0.004))
    filtered = _radius(discrete_loop_matrix_filtered(model, smaller, 0.004, a.derivative.cutoff))
    assert max(exact, filtered) > 1.0


def test_the_preset_builds_an_ankle_controller():
    cfg = WalkingControllerConfig.from_dict({"preset": "paper"})
    ankle = AnkleCompliance(cfg.ankle_compliance, dt=0.004)
    assert ankle.controller is not None
