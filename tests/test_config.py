"""The shared dict -> dataclass validator."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, Literal

import pytest

from wbcomp.config import ConfigBase, Positive, PositiveOrInf, Range, fail, from_dict, validate
from wbcomp.exceptions import ConfigError


@dataclass(frozen=True)
class Leaf(ConfigBase):
    type: Literal["leaf"] = "leaf"
    gain: Annotated[float, Positive] = 1.0


@dataclass(frozen=True)
class Other(ConfigBase):
    type: Literal["other"] = "other"
    count: int = 0


@dataclass(frozen=True)
class Root(ConfigBase):
    name: str
    ratio: Annotated[float, Range(0.0, 1.0)] = 0.5
    vec: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mode: Literal["a", "b"] = "a"
    leaf: Leaf = field(default_factory=Leaf)
    items: tuple[Leaf | Other, ...] = ()
    table: dict[str, float] = field(default_factory=dict)
    maybe: Annotated[float, Positive] | None = None


def test_valid_roundtrip():
    cfg = Root.from_dict(
        {
            "name": "x",
            "ratio": 1,
            "vec": [1, 2, 3],
            "items": [{"type": "other", "count": 2}],
            "maybe": None,
        }
    )
    assert cfg.ratio == 1.0 and isinstance(cfg.ratio, float)
    assert cfg.vec == (1.0, 2.0, 3.0)
    assert isinstance(cfg.items[0], Other)
    assert Root.from_dict(cfg.to_dict()) == cfg


@pytest.mark.parametrize(
    ("data", "path", "words"),
    [
        ({"name": "x", "bogus": 1}, "bogus", "unknown key"),
        ({}, "name", "required"),
        ({"name": "x", "ratio": 2.0}, "ratio", "in [0, 1]"),
        ({"name": "x", "ratio": "high"}, "ratio", "finite number"),
        ({"name": "x", "ratio": float("nan")}, "ratio", "finite number"),
        ({"name": "x", "vec": [1, 2]}, "vec", "list of 3"),
        ({"name": "x", "mode": "c"}, "mode", "one of 'a', 'b'"),
        ({"name": "x", "leaf": {"gain": -1}}, "leaf.gain", "> 0"),
        ({"name": "x", "items": [{"type": "leaf"}, {"type": "nope"}]}, "items.1.type", "one of"),
        ({"name": "x", "items": [{"type": "other", "count": 1.5}]}, "items.0.count", "integer"),
        ({"name": "x", "table": {"k": "v"}}, "table.k", "finite number"),
        ({"name": "x", "maybe": 0.0}, "maybe", "> 0"),
        ({"name": True}, "name", "string"),
        ("text", "top", "mapping"),
    ],
)
def test_errors_name_the_dotted_path(data, path, words):
    with pytest.raises(ConfigError) as info:
        from_dict(Root, data, path="top" if path == "top" else "")
    assert info.value.path == path
    assert words in str(info.value)
    assert "\n" not in str(info.value)


def test_path_prefix_and_source():
    with pytest.raises(ConfigError, match=r"^f.yaml: controller.config.gain: expected"):
        Leaf.from_dict({"gain": 0}, path="controller.config", source="f.yaml")


@dataclass(frozen=True)
class Pair(ConfigBase):
    strong: Leaf = field(default_factory=lambda: Leaf(gain=5.0))
    plain: Leaf = field(default_factory=Leaf)


def test_partial_nested_mapping_keeps_the_field_default_instance():
    cfg = Pair.from_dict({"strong": {}, "plain": {"gain": 2}})
    assert cfg.strong.gain == 5.0
    assert cfg.plain.gain == 2.0
    assert Pair.from_dict({"strong": {"gain": 3}}).strong == Leaf(gain=3.0)


@dataclass(frozen=True)
class Checked(ConfigBase):
    lo: Annotated[float, Positive] = 1.0
    hi: Annotated[float, Positive] = 2.0

    def __post_init__(self) -> None:
        validate(self)

    def _validate(self, path: str) -> None:
        if self.hi <= self.lo:
            fail(f"{path}.hi" if path else "hi", f"must be > lo ({self.lo:g})")


def test_validate_checks_direct_construction_and_from_dict_reroots():
    with pytest.raises(ConfigError) as info:
        Checked(lo=-1.0)
    assert info.value.path == "lo"
    with pytest.raises(ConfigError) as info:
        Checked(lo=3.0)
    assert info.value.path == "hi"
    with pytest.raises(ConfigError) as info:
        Checked.from_dict({"lo": 3}, path="ctrl", source="f.yaml")
    assert info.value.path == "ctrl.hi"
    assert info.value.source == "f.yaml"
    assert Checked.from_dict({"lo": 0.5}).lo == 0.5


@dataclass(frozen=True)
class Holder(ConfigBase):
    leaf: Leaf = field(default_factory=Leaf)

    def __post_init__(self) -> None:
        validate(self)


def test_validate_wants_nested_instances():
    with pytest.raises(ConfigError) as info:
        Holder(leaf={"gain": 1.0})  # type: ignore[arg-type]
    assert info.value.path == "leaf"
    assert Holder.from_dict({"leaf": {"gain": 2}}).leaf == Leaf(gain=2.0)


@dataclass(frozen=True)
class Stage(ConfigBase):
    enabled: bool = True
    gain: Annotated[float, Positive] = 1.0
    limits: Annotated[tuple[float, float], Positive] | None = None


Stage.presets = {"soft": Stage(gain=0.1), "stiff": Stage(gain=10.0)}


@dataclass(frozen=True)
class Pipeline(ConfigBase):
    stage: Stage = field(default_factory=lambda: Stage(gain=2.0))


def test_a_stage_with_enabled_is_switched_by_a_bool():
    assert not Pipeline.from_dict({"stage": False}).stage.enabled
    on = Pipeline.from_dict({"stage": True}).stage
    assert on.enabled and on.gain == 2.0  # the field's own default, not the class default
    with pytest.raises(ConfigError, match="expected a mapping"):
        Pipeline.from_dict({"stage": "sometimes"}, path="p")


def test_a_preset_key_starts_from_the_named_instance():
    stage = Pipeline.from_dict({"stage": {"preset": "stiff", "enabled": False}}).stage
    assert stage.gain == 10.0 and not stage.enabled
    with pytest.raises(ConfigError) as err:
        Pipeline.from_dict({"stage": {"preset": "medium"}}, path="p")
    assert err.value.path == "p.stage.preset" and "soft" in err.value.rule
    with pytest.raises(ConfigError, match="valid keys: preset, enabled"):
        Stage.from_dict({"gian": 1.0})


def test_an_optional_value_reports_the_path_inside_it():
    with pytest.raises(ConfigError) as err:
        Stage.from_dict({"limits": [0.1, -0.1]}, path="s")
    assert err.value.path == "s.limits.1"


@dataclass(frozen=True)
class _Limits(ConfigBase):
    limit: Annotated[float, PositiveOrInf] = float("inf")
    finite: Annotated[float, Positive] = 1.0


def test_a_limit_may_be_inf_only_where_its_range_says_so():
    assert _Limits.from_dict({"limit": float("inf")}).limit == float("inf")
    assert _Limits.from_dict({"limit": 2}).limit == 2.0
    for bad in (float("nan"), float("-inf"), 0.0):
        with pytest.raises(ConfigError, match=r"^limit: expected a number > 0 or inf"):
            _Limits.from_dict({"limit": bad})
    with pytest.raises(ConfigError, match=r"^finite: expected a finite number > 0"):
        _Limits.from_dict({"finite": float("inf")})
