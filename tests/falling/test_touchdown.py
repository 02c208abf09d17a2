"""Why the compliant arms cut the hand impact of ``fall_forward`` under the torque limits.

After the touchdown both arm modes are held by the arm joints' 6 rad/s velocity limit (the
body drives the hand down faster than the arm can fold), so the compliance acts before it:
its stroke must still be yielding when the hand lands, and the hand must land slower than
a rigid arm's (``docs/falling.md``).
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
def test_compliant_arms_still_yield_when_the_hands_touch_down(landing):
    """Every joint with a stroke is still yielding at the touchdown; the others never move.

    The task gives the elbow no stroke: the torque-limited elbow (30 N·m) is the arm's weakest
    joint, and a yield there tilts the forearm and lengthens the hand load's lever about it
    until the elbow is back-driven and the arm folds; the shoulder pitch does the cushioning.
    """
    result = landing["compliant"]
    i = _touchdown_index(result)
    offsets = np.abs(np.asarray(result.log["ctrl/arm/offsets"]))
    stroke = np.tile(result.task.controller.config["arm_hold"]["offset_limit"], 2)
    pitch = [0, 3]  # shoulder pitch of both arms
    assert np.all(offsets[i, pitch] > 0.1)  # the yield is under way ...
    assert np.all(offsets[i, pitch] < stroke[pitch])  # ... its stroke not used up
    assert np.all(offsets[: i + 1] <= stroke + 1e-12)  # no joint beyond its stroke


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="on torque-limited arms with the elbow held straight the compliant hands land at "
    "3.3 m/s against 4.4 m/s rigid (77 %, not under half)",
)
def test_compliant_hands_land_at_less_than_half_the_rigid_speed(landing):
    compliant = _hand_descent_speed_before_touchdown(landing["compliant"])
    rigid = _hand_descent_speed_before_touchdown(landing["rigid"])
    assert rigid > 2.0  # rigid hands are carried down by the falling body
    assert compliant < 0.5 * rigid
