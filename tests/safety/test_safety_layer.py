"""SafetyLayer on its own: limits, safe mode, monitor-only, offsets, configuration."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wbcomp.exceptions import ConfigError, ControlError
from wbcomp.interfaces import Command
from wbcomp.runner.safety import FAULT_KINDS, SafetyConfig, SafetyLayer

DT = 0.004
ROBOT = SimpleNamespace(
    joint_names=("a", "b", "c"),
    q_min=np.array([-1.0, -0.5, 0.0]),
    q_max=np.array([1.0, 0.5, 2.0]),
    v_max=np.array([5.0, 2.0, 10.0]),
)
Q0 = np.array([0.0, 0.1, 1.0])
STEP = ROBOT.v_max * DT
OBS = SimpleNamespace(t=0.0)


class Scripted:
    """Returns the scripted commands (or raises the scripted exceptions) in turn."""

    def __init__(self, script, info=None, limits=None):
        self.script = list(script)
        self.calls = 0
        self.reset_calls = 0
        self.info = info or {}
        if limits is not None:
            self.compliance_limits = lambda: limits

    def reset(self, obs):
        self.reset_calls += 1

    def step(self, obs):
        item = self.script[min(self.calls, len(self.script) - 1)]
        self.calls += 1
        if isinstance(item, Exception):
            raise item
        return Command(q=np.asarray(item, dtype=float), info=self.info)

    def metrics(self):
        return {"calls": self.calls}


def layer(**cfg):
    return SafetyLayer(ROBOT, DT, SafetyConfig.from_dict(cfg, path="safety"), Q0, "scripted")


def run(safety, ctrl, n):
    safety.reset(ctrl, OBS)
    out = []
    for k in range(n):
        out.append(safety.step(ctrl, SimpleNamespace(t=k * DT)))
    return out


def test_clean_commands_pass_unchanged():
    safety = layer()
    target = Q0 + 0.5 * STEP
    (s,) = run(safety, Scripted([target]), 1)
    np.testing.assert_array_equal(s.command.q, target)
    np.testing.assert_array_equal(s.raw, target)
    assert not s.safe_mode and not s.events.any()
    assert safety.counts == dict.fromkeys(FAULT_KINDS, 0)
    assert safety.metrics()["safety"]["safe_mode"] is False


def test_position_and_velocity_limits_are_enforced_and_counted():
    safety = layer()
    far = np.array([3.0, -3.0, 1.0])  # beyond q_max of a and q_min of b
    outs = run(safety, Scripted([far]), 400)
    qs = np.array([o.command.q for o in outs])
    # never outside the range, never faster than v_max
    assert np.all(qs >= ROBOT.q_min) and np.all(qs <= ROBOT.q_max)
    steps = np.abs(np.diff(np.vstack([Q0, qs]), axis=0))
    assert np.all(steps <= STEP * (1 + 1e-12))
    # ramps to the clamped target at v_max, then stays
    np.testing.assert_allclose(qs[0], Q0 + np.array([STEP[0], -STEP[1], 0.0]))
    np.testing.assert_array_equal(qs[-1], [1.0, -0.5, 1.0])
    assert safety.counts["clamped_position"] == 400  # every tick's target was clamped
    n_vel = math.ceil(0.6 / STEP[1])  # b needs the longest ramp: 0.6 rad
    assert safety.counts["clamped_velocity"] in (n_vel - 1, n_vel)
    assert safety.first_time == {"clamped_position": 0.0, "clamped_velocity": 0.0}
    assert set(safety.clamped_joints) == {"a", "b"}
    assert outs[0].events[FAULT_KINDS.index("clamped_position")] == 1.0


def test_velocity_scale_and_position_margin():
    safety = layer(velocity_limit_scale=0.5, position_margin=0.1)
    outs = run(safety, Scripted([[2.0, 0.1, 1.0]]), 200)
    qs = np.array([o.command.q for o in outs])
    np.testing.assert_allclose(qs[0, 0], 0.5 * STEP[0])
    assert qs[:, 0].max() == pytest.approx(0.9)
    with pytest.raises(ConfigError, match=r"safety.position_margin: 0.6 rad .* b \[-0.5, 0.5\]"):
        layer(position_margin=0.6)  # b's range is 1 rad wide


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_command_enters_latched_safe_mode(bad):
    safety = layer(latch_after=0.0)
    good = Q0 + np.array([0.01, 0.0, 0.0])
    ctrl = Scripted([good, good, [0.0, bad, 1.0], good])
    outs = run(safety, ctrl, 10)
    for o in outs[2:]:
        np.testing.assert_array_equal(o.command.q, good)  # holds the last safe command
        assert o.safe_mode and o.command.info == {}
    assert ctrl.calls == 3  # latched: never asked again
    assert not np.isfinite(outs[2].raw[1]) and np.isnan(outs[3].raw).all()
    assert safety.counts["non_finite_command"] == 1
    m = safety.metrics()["safety"]
    assert m["safe_mode"] and m["safe_mode_time_s"] == pytest.approx(2 * DT)
    assert "['b']" in m["safe_mode_reason"]
    assert m["latched_time_s"] == pytest.approx(2 * DT) and m["safe_mode_ticks"] == 8


def test_transient_failure_resumes_by_default():
    safety = layer()
    good = Q0 + np.array([0.01, 0.0, 0.0])
    ctrl = Scripted([good, [np.nan] * 3, RuntimeError("glitch"), good + 0.001])
    outs = run(safety, ctrl, 5)
    assert [o.safe_mode for o in outs] == [False, True, True, False, False]
    np.testing.assert_array_equal(outs[2].command.q, good)
    np.testing.assert_allclose(outs[3].command.q, good + 0.001)
    assert safety.counts["non_finite_command"] == 1
    assert safety.counts["controller_exception"] == 1
    m = safety.metrics()["safety"]
    assert m["safe_mode"] and m["safe_mode_ticks"] == 2  # it happened, even if it ended
    assert m["latched_time_s"] is None and not safety.failed


def test_persistent_failure_latches_after_latch_after():
    safety = layer(latch_after=0.02)  # 5 ticks
    good = Q0 + np.array([0.01, 0.0, 0.0])
    # fails 3 ticks (streak broken by a valid command), then for good
    ctrl = Scripted([good, *[RuntimeError("x")] * 3, good, *[RuntimeError("y")] * 20])
    outs = run(safety, ctrl, 20)
    assert safety.failed and ctrl.calls == 11  # ticks 5..10 fail: latched at t = 0.04
    assert safety.metrics()["safety"]["latched_time_s"] == pytest.approx(10 * DT)
    assert safety.counts["controller_exception"] == 3 + 6
    assert [o.safe_mode for o in outs[:6]] == [False, True, True, True, False, True]
    for o in outs[5:]:
        np.testing.assert_array_equal(o.command.q, good)


def test_exception_in_step_and_reset():
    safety = layer(latch_after=0.0)
    ctrl = Scripted([Q0, ZeroDivisionError("boom\n  [[nan, nan],\n   [nan, nan]]" + "x" * 400)])
    outs = run(safety, ctrl, 4)
    np.testing.assert_array_equal(outs[-1].command.q, Q0)
    assert safety.counts["controller_exception"] == 1 and ctrl.calls == 2
    reason = safety.metrics()["safety"]["safe_mode_reason"]
    assert reason.startswith("step raised ZeroDivisionError: boom [[nan, nan], [nan, nan]]")
    assert "\n" not in reason and len(reason) == 300 and reason.endswith("...")

    class BadReset(Scripted):
        def reset(self, obs):
            raise KeyError("missing")

    safety = layer()
    ctrl = BadReset([Q0 + 0.1])
    outs = run(safety, ctrl, 3)
    assert ctrl.calls == 0 and all(o.safe_mode for o in outs)
    np.testing.assert_array_equal(outs[-1].command.q, Q0)  # the initial posture
    assert safety.counts["controller_exception"] == 1
    assert safety.metrics()["safety"]["safe_mode_reason"].startswith("reset raised KeyError")


def test_controller_metrics_error_is_reported_not_raised():
    class BadMetrics(Scripted):
        def metrics(self):
            raise ValueError("no metrics")

    assert layer().controller_metrics(Scripted([Q0])) == {"calls": 0}
    safety = layer()
    assert safety.controller_metrics(BadMetrics([Q0])) == {}
    assert "no metrics" in safety.metrics()["safety"]["metrics_error"]
    with pytest.raises(ValueError):
        layer(on_exception="raise").controller_metrics(BadMetrics([Q0]))


def test_raise_mode_and_disabled_layer():
    with pytest.raises(ControlError, match=r"non-finite command at t=0.0040 s for \['a'\]"):
        run(layer(on_exception="raise"), Scripted([Q0, [np.nan, 0.0, 1.0]]), 3)
    with pytest.raises(RuntimeError, match="x"):
        run(layer(on_exception="raise"), Scripted([RuntimeError("x")]), 1)
    with pytest.raises(ControlError, match="non-finite"):
        run(layer(enabled=False), Scripted([[np.inf, 0.0, 1.0]]), 1)
    # disabled = monitor only: the raw command goes through, the events are still counted
    safety = layer(enabled=False)
    far = np.array([3.0, 0.1, 1.0])
    outs = run(safety, Scripted([far]), 3)
    for o in outs:
        np.testing.assert_array_equal(o.command.q, far)
    assert safety.counts["clamped_position"] == 3 and safety.counts["clamped_velocity"] == 1


def test_wrong_command_type_or_shape_always_raises():
    class Returns(Scripted):
        def step(self, obs):
            return self.script[0]

    for bad, words in (
        (Command(q=Q0[:2]), r"shape \(2,\) at t=0.0000 s; expected \(3,\)"),
        (Command(q=[Q0]), r"shape \(1, 3\)"),
        (Command(q=["x", 0, 0]), "not an array of numbers"),
        (Q0, "ndarray, not Command"),
    ):
        for cfg in ({}, {"enabled": False}, {"latch_after": 0.0}):
            with pytest.raises(ControlError, match="controller 'scripted' returned.*" + words):
                run(layer(**cfg), Returns([bad]), 1)


def test_compliance_offsets_are_checked():
    info = {
        "offset": np.array([[0.01, 0.0, 0.05], [0.0, 0.0, 0.0]]),
        "walking/offset": np.array([[0.0, 0.0, 0.0], [0.03, 0.0, 0.0]]),  # z above 0.02 m
        "arm/offsets": np.zeros(6),
        "com_offset": np.array([5.0, 5.0]),  # not an offset checked by default
    }
    safety = layer()
    run(safety, Scripted([Q0], info=info), 3)
    assert safety.counts["compliance_offset_limit"] == 3
    assert safety.metrics()["safety"]["offset_keys"] == {"walking/offset": 3}
    # a NaN offset is a violation too; the controller's own limits replace the defaults
    info2 = {"offset": np.array([[np.nan, 0, 0], [0, 0, 0]]), "arm/offsets": np.full(6, 0.3)}
    safety = layer()
    run(safety, Scripted([Q0], info=info2, limits={"arm/offsets": 0.2}), 2)
    assert safety.metrics()["safety"]["offset_keys"] == {"arm/offsets": 2, "offset": 2}
    assert safety.counts["compliance_offset_limit"] == 2  # ticks, not keys
    # task-file limits; a mismatch of shape is a configuration error naming the field
    safety = layer(offset_limits={"com_offset": [6.0, 6.0]})
    run(safety, Scripted([Q0], info=info), 2)
    assert safety.counts["compliance_offset_limit"] == 0
    with pytest.raises(ConfigError, match=r"safety.offset_limits: 2 limit\(s\) do not fit"):
        run(layer(offset_limits={"offset": [0.1, 0.1]}), Scripted([Q0], info=info), 1)


@pytest.mark.parametrize(
    ("cfg", "path", "words"),
    [
        ({"velocity_limit_scale": 0.0}, "safety.velocity_limit_scale", "in (0, 1]"),
        ({"velocity_limit_scale": 1.5}, "safety.velocity_limit_scale", "in (0, 1]"),
        ({"velocity_limit_scale": "fast"}, "safety.velocity_limit_scale", "finite number"),
        ({"position_margin": -0.1}, "safety.position_margin", ">= 0"),
        ({"on_exception": "ignore"}, "safety.on_exception", "one of 'hold', 'raise'"),
        ({"enabled": "yes"}, "safety.enabled", "true or false"),
        ({"offset_limits": {"offset": [-1.0]}}, "safety.offset_limits.offset.0", ">= 0"),
        ({"offset_limits": {"offset": []}}, "safety.offset_limits.offset", "at least one"),
        ({"offset_limits": [1.0]}, "safety.offset_limits", "mapping"),
        ({"on_fault": "hold"}, "safety.on_fault", "unknown key"),
    ],
)
def test_bad_configuration_names_the_field(cfg, path, words):
    with pytest.raises(ConfigError) as info:
        SafetyConfig.from_dict(cfg, path="safety")
    assert info.value.path == path
    assert words in str(info.value) and "\n" not in str(info.value)


component = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-5.0, 5.0),
    st.sampled_from([0.0, 1.0, -1.0, 2.0, 1e300]),
)
command = st.one_of(
    st.lists(component, min_size=3, max_size=3),
    st.sampled_from(["raise"]),
)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(command, min_size=1, max_size=25),
    st.sampled_from([0.0, 0.008, 0.2]),
    st.floats(0.05, 1.0),
    st.floats(0.0, 0.4),
)
@pytest.mark.slow
def test_output_is_always_finite_and_within_limits(script, latch_after, scale, margin):
    script = [RuntimeError("x") if s == "raise" else s for s in script]
    safety = layer(latch_after=latch_after, velocity_limit_scale=scale, position_margin=margin)
    low, high = ROBOT.q_min + margin, ROBOT.q_max - margin
    step = scale * STEP
    safety.reset(Scripted(script), OBS)
    ctrl = Scripted(script)
    prev = Q0
    for k in range(len(script)):
        q = safety.step(ctrl, SimpleNamespace(t=k * DT)).command.q
        assert np.isfinite(q).all()
        assert np.all(np.abs(q - prev) <= step * (1 + 1e-12))
        # inside the range once the ramp from Q0 (maybe outside the margin) is over
        inside = (q >= low - 1e-12) & (q <= high + 1e-12)
        approaching = np.abs(q - np.clip(q, low, high)) <= np.abs(prev - np.clip(prev, low, high))
        assert np.all(inside | approaching)
        prev = q
    total = sum(safety.counts.values())
    assert total >= sum(1 for s in script[: ctrl.calls] if isinstance(s, Exception))
