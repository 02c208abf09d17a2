"""Compliance axis configuration and the Table I presets."""

from __future__ import annotations

import dataclasses
import math

import pytest

from wbcomp.control.config import (
    PRESETS,
    TABLE_I_Q,
    ComplianceAxisConfig,
    DerivativeFilterConfig,
    get_preset,
    table_i_presets,
)
from wbcomp.exceptions import ConfigError, NameLookupError, ParameterError


def test_table_i_presets() -> None:
    assert set(PRESETS) == {"ankle_z", "ankle_roll", "ankle_pitch", "arm_joint"}
    assert TABLE_I_Q == (1.0, 1.0, 4.0, 1.0)
    expected_r = {"ankle_z": 500.0, "ankle_roll": 20.0, "ankle_pitch": 20.0, "arm_joint": 100.0}
    for name, axis in PRESETS.items():
        assert axis.R == expected_r[name]
        assert axis.Q == (1.0, 1.0, 4.0, 1.0)
    # BHR-6P torque channel
    for name in ("ankle_roll", "ankle_pitch", "arm_joint"):
        axis = PRESETS[name]
        assert (axis.k1, axis.k2, axis.b) == (1000.0, 500.0, 100.0)
        assert axis.angular
    assert not PRESETS["ankle_z"].angular
    # paper clamps, radians in code
    assert PRESETS["ankle_z"].dp_limit == 0.02
    for name in ("ankle_roll", "ankle_pitch"):
        assert PRESETS[name].dp_limit == pytest.approx(5.0 * math.pi / 180.0)
    # every preset designs a stable, compliant controller
    for axis in PRESETS.values():
        g = axis.gains()
        assert max(g.poles.real) < 0 and g.steady_state_compliance > 0


def test_ankle_z_estimate_absorbs_an_obstacle_within_the_clamp() -> None:
    """The documented rationale: ±1.25 cm per foot at about ±60 N of force error."""
    c = PRESETS["ankle_z"].gains().steady_state_compliance
    error = 0.0125 / c
    assert 40.0 < error < 80.0


def test_presets_are_immutable_and_copies_are_fresh() -> None:
    with pytest.raises(TypeError):
        PRESETS["x"] = PRESETS["ankle_z"]  # type: ignore[index]
    with pytest.raises(dataclasses.FrozenInstanceError):
        PRESETS["ankle_z"].R = 1.0  # type: ignore[misc]
    d = table_i_presets()
    d.pop("ankle_z")
    assert "ankle_z" in PRESETS
    assert get_preset("arm_joint") is PRESETS["arm_joint"]
    with pytest.raises(NameLookupError) as info:
        get_preset("knee")
    assert "ankle_z" in str(info.value)


def test_from_dict_full_and_preset_override() -> None:
    d = {
        "k1": 2000,
        "k2": 800.0,
        "b": 50.0,
        "R": 30,
        "dp_limit": 0.05,
        "dp_dot_limit": 1.0,
        "Q": [1, 2, 3, 4],
        "angular": True,
        "derivative": {"cutoff": 15.0, "rate_limit": 1e4},
    }
    axis = ComplianceAxisConfig.from_dict(d)
    assert axis.k1 == 2000.0 and isinstance(axis.k1, float)
    assert axis.Q == (1.0, 2.0, 3.0, 4.0)
    assert axis.derivative == DerivativeFilterConfig(cutoff=15.0, rate_limit=1e4)
    over = ComplianceAxisConfig.from_dict({"preset": "ankle_z", "R": 300.0})
    assert over.R == 300.0
    assert dataclasses.replace(over, R=500.0) == PRESETS["ankle_z"]
    yaml_inf = DerivativeFilterConfig.from_dict({"amplitude_limit": float("inf")})
    assert math.isinf(yaml_inf.amplitude_limit)


@pytest.mark.parametrize(
    "d, path",
    [
        ({"preset": "ankle_z", "gain": 1.0}, "compliance.gain"),
        ({"preset": "ankle_z", "R": "500"}, "compliance.R"),
        ({"preset": "ankle_z", "R": True}, "compliance.R"),
        ({"preset": "ankle_z", "R": -1.0}, "compliance.R"),
        ({"preset": "ankle_z", "dp_limit": float("inf")}, "compliance.dp_limit"),
        ({"preset": "ankle_z", "k2": 0}, "compliance.k2"),
        ({"preset": "ankle_z", "Q": [1, 1, 4]}, "compliance.Q"),
        ({"preset": "ankle_z", "Q": [1, 1, -4, 1]}, "compliance.Q.2"),
        ({"preset": "ankle_z", "angular": "yes"}, "compliance.angular"),
        ({"preset": "ankle_z", "derivative": {"cutof": 3.0}}, "compliance.derivative.cutof"),
        ({"preset": "ankle_z", "derivative": {"cutoff": -3.0}}, "compliance.derivative.cutoff"),
        ({"preset": "ankle_z", "derivative": 3.0}, "compliance.derivative"),
        ({"preset": "knee"}, "compliance.preset"),
        ({"k1": 1.0, "k2": 1.0, "b": 1.0, "R": 1.0, "dp_limit": 1.0}, "compliance.dp_dot_limit"),
    ],
)
def test_from_dict_errors_name_the_dotted_path(d: dict, path: str) -> None:
    with pytest.raises(ConfigError) as info:
        ComplianceAxisConfig.from_dict(d, source="task.yaml")
    assert info.value.path == path
    assert str(info.value).startswith("task.yaml: " + path)


def test_from_dict_custom_path_and_non_mapping() -> None:
    with pytest.raises(ConfigError) as info:
        ComplianceAxisConfig.from_dict({"preset": "ankle_z", "x": 1}, path="ankle.left.z")
    assert info.value.path == "ankle.left.z.x"
    with pytest.raises(ConfigError) as info:
        ComplianceAxisConfig.from_dict([1, 2], path="ankle")  # type: ignore[arg-type]
    assert info.value.path == "ankle"


@pytest.mark.parametrize(
    "field, value",
    [("R", 0.0), ("R", "x"), ("dp_limit", -1.0), ("dp_dot_limit", math.nan), ("b", -2.0)],
)
def test_direct_construction_raises_parameter_error(field: str, value: object) -> None:
    kwargs = {"k1": 1.0, "k2": 1.0, "b": 1.0, "R": 1.0, "dp_limit": 1.0, "dp_dot_limit": 1.0}
    kwargs[field] = value  # type: ignore[assignment]
    with pytest.raises(ParameterError) as info:
        ComplianceAxisConfig(**kwargs)  # type: ignore[arg-type]
    assert info.value.name == field
