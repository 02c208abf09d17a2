"""Excitation experiments on a plant, and the identification of its contact models."""

from __future__ import annotations

import numpy as np
import pytest

from wbcomp.control import PRESETS, lqr_gains
from wbcomp.control.analysis import discrete_loop_matrix
from wbcomp.control.identification import fit_viscoelastic
from wbcomp.exceptions import ConfigError
from wbcomp.runner.excitation import (
    _LWA,
    ExcitationConfig,
    _initial_q,
    _leg,
    excitation_offset,
    run_excitation,
)
from wbcomp.sim.simulator import ContactSimulator


def test_signals_stay_in_their_window_and_amplitude() -> None:
    for signal in ("chirp", "steps"):
        cfg = ExcitationConfig(signal=signal, amplitude=1e-3, settle=1.0, duration=4.0)
        t = np.arange(0.0, 6.0, 0.004)
        x = np.array([excitation_offset(cfg, s) for s in t])
        assert np.all(x[(t < 1.0) | (t > 5.0)] == 0.0)
        inside = x[(t > 1.0) & (t < 5.0)]
        assert np.max(np.abs(inside)) == pytest.approx(1e-3, rel=1e-3)
    steps = ExcitationConfig(signal="steps", amplitude=1e-3, settle=1.0, f_start=0.5)
    assert {excitation_offset(steps, 1.5), excitation_offset(steps, 2.5)} == {1e-3, -1e-3}


def test_the_taper_ends_the_chirp_at_rest() -> None:
    cfg = ExcitationConfig(amplitude=1e-3, settle=1.0, duration=4.0, f_end=10.0)
    tapered = ExcitationConfig.from_dict({**cfg.to_dict(), "taper": 0.5})
    t = np.arange(1.0, 5.0, 1e-4)
    plain = np.array([excitation_offset(cfg, s) for s in t])
    faded = np.array([excitation_offset(tapered, s) for s in t])
    np.testing.assert_array_equal(plain[t < 4.5], faded[t < 4.5])
    assert abs(faded[-1]) < 1e-6 < abs(plain[-1])  # no step at the end
    assert np.max(np.abs(np.diff(faded))) <= np.max(np.abs(np.diff(plain)))


def test_bad_settings_name_their_field() -> None:
    with pytest.raises(ConfigError, match=r"^f_end: must exceed f_start"):
        ExcitationConfig.from_dict({"f_start": 5.0, "f_end": 2.0})
    with pytest.raises(ConfigError, match=r"^axis"):
        ExcitationConfig.from_dict({"axis": "yaw"})
    with pytest.raises(ConfigError, match=r"^lead: must not exceed settle / 2"):
        ExcitationConfig.from_dict({"settle": 1.0, "lead": 0.6})
    with pytest.raises(ConfigError, match=r"^taper: must not exceed duration"):
        ExcitationConfig.from_dict({"duration": 1.0, "taper": 2.0})


@pytest.mark.slow
def test_z_on_the_builtin_plant_identifies_the_sole_contact(bhr6p) -> None:
    """The sole's 9 points of 1.1e5 N/m (robot.yaml) in series with the fixture, through
    any backend factory; and the sampled loop of Eq. (18) with the identified gains."""
    built = []

    def factory(*args):
        built.append(ContactSimulator(*args))
        return built[-1]

    cfg = ExcitationConfig(axis="z", duration=4.0, f_end=10.0)
    record = run_excitation(bhr6p, cfg, make_backend=factory)
    assert len(built) == 1 and record.period == pytest.approx(built[0].dt)
    fit = fit_viscoelastic(record)
    sole = sum(b.stiffness * len(b.points) for b in bhr6p.contact_bodies if b.name == "l_sole")
    expected = 1.0 / (1.0 / sole + 1.0 / cfg.fixture.stiffness)
    assert fit.model.static_stiffness == pytest.approx(expected, rel=0.1)
    assert fit.nrmse < 0.02
    axis = PRESETS["ankle_z"]
    kappa = lqr_gains(fit.model, axis.Q, axis.R).kappa
    radius = np.max(np.abs(np.linalg.eigvals(discrete_loop_matrix(fit.model, kappa, cfg.sim.dt))))
    assert radius > 1.0  # Eq. (18) with its ḟ term: unstable at T = 4 ms on this contact


@pytest.mark.slow
@pytest.mark.parametrize("axis", ["roll", "arm"])
def test_angular_axes_fit_well(bhr6p, axis: str) -> None:
    fit = fit_viscoelastic(run_excitation(bhr6p, ExcitationConfig(axis=axis, duration=4.0)))
    assert fit.nrmse < 0.05
    assert fit.model.static_stiffness > 10 * PRESETS["ankle_roll"].model().static_stiffness


#: The excitation of the MuJoCo plant: below its servo-and-leg mode, the chirp tapered,
#: recorded after the press has stopped ringing (docs/method.md, identification).
MUJOCO = {"sim": {"backend": "mujoco"}, "f_end": 10.0, "taper": 0.5, "lead": 0.2}


def _servo_compliance(robot, cfg: ExcitationConfig) -> np.ndarray:
    """6x6 compliance J K⁻¹ Jᵀ of the pressed leg's servos at the sole (K = I_j ω²)."""
    from wbcomp.sim.mujoco.model import joint_inertia

    q0 = _initial_q(robot, cfg)
    idx = _leg(robot, cfg.side)
    J = robot.frame_jacobian(q0, robot.frames.l_sole, _LWA)[:, 6 + idx]
    omega = 2.0 * np.pi * cfg.sim.servo.bandwidth
    kp = joint_inertia(robot, cfg.sim.mujoco.armature)[idx] * omega**2
    compliance: np.ndarray = J @ np.diag(1.0 / kp) @ J.T
    return compliance


@pytest.mark.slow
def test_z_on_mujoco_is_the_servo_in_series_with_the_sole(bhr6p) -> None:
    """MuJoCo's joints are torque-driven servos (stiffness I_j ω²): the commanded sole
    height reaches the ground through the leg's servo stiffness in series with the sole
    contact, at least as stiff as the built-in's sole (the ribbed plate has more contacts
    than the built-in's 9 points); Eq. (5) fits it in the band below the servo-and-leg
    mode, and Eq. (18) with its ḟ term and Table I's R is unstable at T = 4 ms on it, as on
    the built-in plant."""
    pytest.importorskip("mujoco")
    cfg = ExcitationConfig.from_dict({**MUJOCO, "axis": "z", "duration": 4.0})
    fit = fit_viscoelastic(run_excitation(bhr6p, cfg))
    assert fit.nrmse < 0.08
    sole = sum(b.stiffness * len(b.points) for b in bhr6p.contact_bodies if b.name == "l_sole")
    servo = 1.0 / _servo_compliance(bhr6p, cfg)[2, 2]
    series = 1.0 / (1.0 / sole + 1.0 / servo)
    assert 0.9 * series < fit.model.static_stiffness < 1.1 * servo
    axis = PRESETS["ankle_z"]
    kappa = lqr_gains(fit.model, axis.Q, axis.R).kappa
    radius = np.max(np.abs(np.linalg.eigvals(discrete_loop_matrix(fit.model, kappa, cfg.sim.dt))))
    assert radius > 1.0


@pytest.mark.slow
@pytest.mark.parametrize("axis", ["roll", "arm"])
def test_angular_axes_on_mujoco_fit_and_are_softer_than_on_the_builtin_plant(bhr6p, axis):
    """The servo in series makes MuJoCo's contact softer than the built-in plant's, whose
    kinematic servos leave the contact alone."""
    pytest.importorskip("mujoco")
    fits = {
        plant: fit_viscoelastic(
            run_excitation(bhr6p, ExcitationConfig.from_dict({**MUJOCO, "axis": axis, **sim}))
        )
        for plant, sim in (("mujoco", {}), ("builtin", {"sim": {"backend": "builtin"}}))
    }
    assert fits["mujoco"].nrmse < 0.1 and fits["builtin"].nrmse < 0.02
    ratio = fits["mujoco"].model.static_stiffness / fits["builtin"].model.static_stiffness
    assert 0.05 < ratio < 0.7
