"""CoM height over unknown terrain: the lift from the feet's landing heights."""

import numpy as np
import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.walking.com_height import CoMHeightAdapter, CoMHeightConfig

DT = 0.004


def settle(adapter, fz, height, standing=(True, True), n=1000):
    for _ in range(n):
        lift = adapter.update(np.asarray(fz, float), np.asarray(height, float), np.array(standing))
    return lift


def test_the_lift_is_the_highest_standing_foot():
    adapter = CoMHeightAdapter(CoMHeightConfig(enabled=True), DT)
    assert settle(adapter, [245.0, 245.0], [0.025, 0.0]) == pytest.approx(0.025, abs=1e-6)
    # the foot on the box swings: the other one's ground
    assert settle(adapter, [0.0, 490.0], [0.025, 0.0], (False, True)) == pytest.approx(0, abs=1e-6)


def test_the_lift_is_low_passed_and_held_while_hoisted():
    cfg = CoMHeightConfig(enabled=True, time_constant=0.2)
    adapter = CoMHeightAdapter(cfg, DT)
    first = adapter.update(np.array([490.0, 0.0]), np.array([0.02, 0.0]), np.array([True, True]))
    assert 0.0 < first < 0.02 * DT / 0.2 * 1.01
    lift = settle(adapter, [490.0, 0.0], [0.02, 0.0])
    assert settle(adapter, [0.0, 0.0], [0.0, 0.0]) == pytest.approx(lift)  # hoisted: held
    adapter.reset()
    assert adapter.height == 0.0


def test_gain_and_switch():
    half = CoMHeightAdapter(CoMHeightConfig(enabled=True, gain=0.5), DT)
    assert settle(half, [490.0, 0.0], [0.02, 0.0]) == pytest.approx(0.01, abs=1e-6)
    off = CoMHeightAdapter(CoMHeightConfig(enabled=False), DT)
    assert settle(off, [490.0, 0.0], [0.02, 0.0]) == 0.0


@pytest.mark.parametrize(
    ("data", "path"),
    [({"gain": 1.5}, "com_height.gain"), ({"time_constant": 0}, "com_height.time_constant")],
)
def test_bad_fields_are_named(data, path):
    with pytest.raises(ConfigError) as err:
        CoMHeightConfig.from_dict(data, "com_height")
    assert err.value.path == path
