"""The sampled loop of Eq. (18) with its ḟ term, on design and identified-like contact models."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wbcomp.control import PRESETS, ComplianceController, ViscoelasticModel, lqr_gains
from wbcomp.control.analysis import discrete_loop_matrix, discrete_loop_matrix_filtered
from wbcomp.control.identification import simulate_force

DT = 0.004


def radius(M: np.ndarray) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def closed_loop_run(axis, environment: ViscoelasticModel, f0: float, n: int):
    """Eq. (17)/(16) as implemented (ḟ by its ForwardDifference filter) against the model.

    The environment starts relaxing from ``f0`` at ``p = 0`` with ``f^d = 0``; its force is
    the first-order-hold response to the commanded ``Δp`` plus the free decay of ``f0``.
    """
    ctrl = ComplianceController.from_axes([axis], dt=DT)
    t = DT * np.arange(n)
    p, f = np.zeros(n), np.zeros(n)
    f[0] = f0
    free = f0 * np.exp(-environment.relaxation_rate * t)
    for k in range(n - 1):
        p[k + 1] = ctrl.step(np.array([f[k]]), np.zeros(1))[0]
        f[k + 1] = simulate_force(environment, t[: k + 2], p[: k + 2])[-1] + free[k + 1]
    return f, p


def test_filtered_loop_matrix_is_the_implemented_loop() -> None:
    axis = PRESETS["ankle_z"]
    env = axis.model()
    n = 150
    f, p = closed_loop_run(axis, env, 10.0, n)
    M = discrete_loop_matrix_filtered(env, axis.gains().kappa, DT, axis.derivative.cutoff)
    z = np.array([10.0, 0.0, 0.0, 10.0, 0.0])  # first sample: derivative 0
    for k in range(n):
        np.testing.assert_allclose(z[[0, 2]], [f[k], p[k]], rtol=1e-7, atol=1e-9)
        z = M @ z


def test_without_the_rate_term_the_filter_only_adds_its_own_modes() -> None:
    axis = PRESETS["ankle_roll"]
    kappa = axis.gains().kappa
    kappa[1] = 0.0
    cutoff = 30.0
    alpha = -np.expm1(-2.0 * np.pi * cutoff * DT)
    exact = np.linalg.eigvals(discrete_loop_matrix(axis.model(), kappa, DT))
    filtered = np.linalg.eigvals(discrete_loop_matrix_filtered(axis.model(), kappa, DT, cutoff))
    expected = np.r_[exact, 0.0, 1.0 - alpha]
    np.testing.assert_allclose(np.sort_complex(filtered), np.sort_complex(expected), atol=1e-9)


@pytest.mark.parametrize("name", ["ankle_z", "ankle_roll", "ankle_pitch", "arm_joint"])
def test_table_i_gains_are_stable_on_their_design_model(name: str) -> None:
    axis = PRESETS[name]
    kappa = axis.gains().kappa
    assert radius(discrete_loop_matrix(axis.model(), kappa, DT)) < 1.0
    assert radius(discrete_loop_matrix_filtered(axis.model(), kappa, DT, 30.0)) < 1.0


@pytest.mark.parametrize("scale", [300.0, 3000.0])
def test_lqr_on_a_stiff_contact_is_stable_continuous_but_not_sampled(scale: float) -> None:
    """A contact whose relaxation is faster than the loop (a·T > 0.5): the continuous LQR of
    Eqs. (12)-(14) is stable by construction, its sampled loop with the ḟ term is not."""
    axis = PRESETS["ankle_z"]
    m0 = axis.model()
    stiff = ViscoelasticModel(m0.k1 * scale, m0.k2 * scale, m0.b * scale / 20.0)
    assert stiff.relaxation_rate * DT > 0.5
    g = lqr_gains(stiff, axis.Q, axis.R)
    assert np.max(g.poles.real) < 0.0
    assert radius(discrete_loop_matrix(stiff, g.kappa, DT)) > 1.0
    assert radius(discrete_loop_matrix_filtered(stiff, g.kappa, DT, 30.0)) > 1.0
    # the gains designed on today's model meet the stiff plant: unstable too with ḟ
    assert radius(discrete_loop_matrix(stiff, axis.gains().kappa, DT)) > 1.0


def test_without_rate_term_todays_gains_tolerate_the_stiff_contact() -> None:
    axis = PRESETS["ankle_roll"]
    m0 = axis.model()
    stiff = dataclasses.replace(m0, k1=m0.k1 * 20.0, k2=m0.k2 * 20.0, b=m0.b)
    kappa = axis.gains().kappa
    assert radius(discrete_loop_matrix(stiff, kappa, DT)) > 1.0
    kappa[1] = 0.0
    assert radius(discrete_loop_matrix(stiff, kappa, DT)) < 1.0


def _identified(plant: str) -> dict[str, ViscoelasticModel]:
    """The models identified on ``plant`` (``wbcomp identify``), by Table I preset name."""
    from wbcomp.falling.arm_compliance import IDENTIFIED_ARM_MODEL, IDENTIFIED_ARM_MODEL_MUJOCO
    from wbcomp.walking.paper_preset import IDENTIFIED_BUILTIN, IDENTIFIED_MUJOCO

    ankle, arm = {
        "builtin": (IDENTIFIED_BUILTIN, IDENTIFIED_ARM_MODEL),
        "mujoco": (IDENTIFIED_MUJOCO, IDENTIFIED_ARM_MODEL_MUJOCO),
    }[plant]
    out = {f"ankle_{axis}": model for axis, model in ankle.items()}
    out["arm_joint"] = ViscoelasticModel(*arm)
    return out


@pytest.mark.parametrize("plant", ["builtin", "mujoco"])
@pytest.mark.parametrize("name", ["ankle_z", "ankle_roll", "ankle_pitch", "arm_joint"])
def test_eq18_with_its_rate_term_is_unstable_on_each_plants_identified_models(plant, name):
    """Table I's Q and R designed on the model identified on either plant: the sampled loop
    of Eq. (18) as implemented (ḟ by forward difference, 30 Hz) is unstable at 4 ms on
    every axis; without the ḟ term only the built-in plant's z axis is."""
    axis = PRESETS[name]
    model = _identified(plant)[name]
    kappa = lqr_gains(model, axis.Q, axis.R).kappa
    filtered = discrete_loop_matrix_filtered(model, kappa, DT, axis.derivative.cutoff)
    assert radius(filtered) > 1.0
    kappa[1] = 0.0
    no_rate = radius(discrete_loop_matrix(model, kappa, DT))
    assert (no_rate > 1.0) == (plant == "builtin" and name == "ankle_z")
