"""Gains files: the identified models and their gains, written and read back."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from wbcomp.control import PRESETS, ViscoelasticModel
from wbcomp.control.identification import Record, fit_viscoelastic, simulate_force
from wbcomp.exceptions import ConfigError
from wbcomp.runner.gains_file import GainsFile, identified_axis, load_gains_file, write_gains_file

MODEL = ViscoelasticModel(7000.0, 9800.0, 93.0)


def _fit():
    t = np.arange(0.0, 6.0, 0.004)
    p = 0.002 * np.sin(2 * np.pi * (0.3 + 0.8 * t) * t)
    return fit_viscoelastic(Record(t, p, simulate_force(MODEL, t, p) + 5.0))


def test_round_trip_gives_the_controller_types(tmp_path) -> None:
    entry = identified_axis("ankle_roll", _fit(), "identified (synthetic)")
    path = tmp_path / "gains.yaml"
    write_gains_file(path, GainsFile("bhr6p", "synthetic", 0.004, {"ankle_roll": entry}))
    loaded = load_gains_file(path)
    axis = loaded.axis_config("ankle_roll")
    preset = PRESETS["ankle_roll"]
    assert axis.model().static_stiffness == pytest.approx(MODEL.static_stiffness, rel=1e-6)
    assert (axis.R, axis.Q, axis.dp_limit, axis.angular) == (
        preset.R, preset.Q, preset.dp_limit, preset.angular
    )  # fmt: skip
    np.testing.assert_allclose(loaded.axes["ankle_roll"].gains().kappa, axis.gains().kappa)
    assert loaded.axes["ankle_roll"].fit.nrmse == pytest.approx(entry.fit.nrmse)


def test_stale_gains_unknown_axes_and_bad_fields_are_named(tmp_path) -> None:
    entry = identified_axis("ankle_roll", _fit(), "identified (synthetic)")
    path = tmp_path / "gains.yaml"
    write_gains_file(path, GainsFile("bhr6p", "synthetic", 0.004, {"ankle_roll": entry}))
    data = yaml.safe_load(path.read_text())
    data["axes"]["ankle_roll"]["model"]["k1"] *= 2.0
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"axes\.ankle_roll\.kappa: differs from the LQR"):
        load_gains_file(path)
    data["axes"]["ankle_roll"]["model"]["k1"] = -1.0
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"axes\.ankle_roll\.model\.k1"):
        load_gains_file(path)
    data["axes"] = {"ankle_yaw": data["axes"]["ankle_roll"]}
    data["axes"]["ankle_yaw"]["model"]["k1"] = 1.0
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"axes\.ankle_yaw: unknown axis"):
        load_gains_file(path)
    with pytest.raises(ConfigError, match="unknown axis"):
        identified_axis("ankle_yaw", _fit(), "x")
