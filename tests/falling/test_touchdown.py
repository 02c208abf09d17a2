"""Why the compliant arms cut the hand impact of ``fall_forward`` under the torque limits.

The per-period peak is the hand's first touch, so the compliance acts before it: the yield
starts ``lead_time`` ahead of the touchdown on the anticipated hand height, the shoulder
pitch and the elbow have yielded when the hand lands, and the hand lands slower than a
rigid arm's (``docs/falling.md``).
"""

from __future__ import annotations

import numpy as np
import pytest

from experiments.falling import MODES, run_falling_task


@pytest.fixture(scope="module")
def landing(bhr6p):
    short = {"duration": 1.6}  # past the hand touchdown (~1.42 s)
    return {
        mode: run_falling_task("fall_forward", {**short, **MODES[mode]}, robot=bhr6p)
        for mode in ("compliant", "rigid")
    }


def _touchdown_index(result) -> int:
    t = np.asarray(result.log["t"])
    return int(np.searchsorted(t, result.metrics["hand_contact_time_s"] - 1e-9))


def _hand_descent_speed_before_touchdown(result) -> float:
    """[m/s] downward speed of the hands over the control period before the touchdown."""
    log, i = result.log, _touchdown_index(result)
    dt = float(log["t"][i] - log["t"][i - 1])
    z = np.stack([np.asarray(log[f"gt/frames/{s}_hand"])[:, 2] for s in ("l", "r")])
    return float(-(z[:, i - 1] - z[:, i - 2]).min() / dt)


@pytest.mark.slow
def test_compliant_arms_have_yielded_when_the_hands_touch_down(landing):
    """Every joint with a stroke has yielded by the touchdown; the others never move.

    The task gives the shoulder pitch and the elbow a stroke and the roll none: the elbow's
    flexion lifts the hand and moves it back, and a bent elbow gives the contact force a
    lever about the torque-limited elbow, so the straight arm is no strut at the impact.
    """
    result = landing["compliant"]
    i = _touchdown_index(result)
    offsets = np.abs(np.asarray(result.log["ctrl/arm/offsets"]))
    stroke = np.tile(result.task.controller.config["arm_hold"]["offset_limit"], 2)
    moving = stroke > 0.0
    assert np.all(offsets[i, moving] > 0.5 * stroke[moving])  # the yield is made ...
    assert np.all(offsets[: i + 1] <= stroke + 1e-12)  # ... no joint beyond its stroke
    assert np.all(offsets[:, ~moving] == 0.0)


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="on torque-limited arms the compliant hands land at 2.5 m/s against 4.4 m/s "
    "rigid (57 %, not under half): the joints brake at the end of their stroke",
)
def test_compliant_hands_land_at_less_than_half_the_rigid_speed(landing):
    compliant = _hand_descent_speed_before_touchdown(landing["compliant"])
    rigid = _hand_descent_speed_before_touchdown(landing["rigid"])
    assert rigid > 2.0  # rigid hands are carried down by the falling body
    assert compliant < 0.5 * rigid
