"""Fit of the 3-element model (Eq. (5)) to recorded (t, p, f) series."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from wbcomp.control.identification import (
    MIN_SAMPLES,
    Record,
    arx_initial_guess,
    fit_viscoelastic,
    load_record,
    save_record,
    simulate_force,
)
from wbcomp.control.viscoelastic import ViscoelasticModel
from wbcomp.exceptions import ParameterError

TRUE = ViscoelasticModel(k1=1000.0, k2=500.0, b=100.0)
DT = 0.004


def chirp(duration: float = 10.0, amplitude: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """A logarithmic chirp 0.2 → 20 Hz of the position [m]."""
    t = np.arange(0.0, duration, DT)
    return t, amplitude * scipy.signal.chirp(t, 0.2, duration, 20.0, method="logarithmic", phi=-90)


def noisy_record(model: ViscoelasticModel, noise: float, seed: int = 0) -> Record:
    t, p = chirp()
    f = simulate_force(model, t, p) + 40.0
    rng = np.random.default_rng(seed)
    return Record(t, p, f + rng.normal(0.0, noise * np.std(f), t.size))


def test_simulate_force_is_the_first_order_hold_response_of_eq5() -> None:
    t, p = chirp()
    num, den = TRUE.transfer_function()
    _, expected, _ = scipy.signal.lsim((num, den), p - p[0], t, interp=True)
    np.testing.assert_allclose(
        simulate_force(TRUE, t, p), expected, rtol=0, atol=1e-9 * np.std(expected)
    )


def test_static_response_is_the_static_stiffness() -> None:
    t = np.arange(0.0, 5.0, DT)
    p = np.where(t > 0.1, -0.002, 0.0)
    f = simulate_force(TRUE, t, p)
    assert f[-1] == pytest.approx(0.002 * TRUE.static_stiffness, rel=1e-9)


def test_arx_guess_is_exact_on_noise_free_data() -> None:
    guess = arx_initial_guess(noisy_record(TRUE, 0.0))
    assert guess is not None
    for name in ("k1", "k2", "b"):
        assert getattr(guess, name) == pytest.approx(getattr(TRUE, name), rel=1e-6)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_recovers_known_parameters_from_noisy_data(seed: int) -> None:
    fit = fit_viscoelastic(noisy_record(TRUE, 0.02, seed))
    for name in ("k1", "k2", "b"):
        assert getattr(fit.model, name) == pytest.approx(getattr(TRUE, name), rel=0.02)
    assert fit.nrmse == pytest.approx(0.02, rel=0.1)  # the residual is the noise
    assert fit.r2 == pytest.approx(1.0 - fit.nrmse**2)
    assert all(0.0 < s < 0.02 for s in fit.rel_std)
    assert fit.at_bound == ()


def test_recovers_a_stiff_fast_contact() -> None:
    stiff = ViscoelasticModel(k1=1.7e6, k2=2.2e6, b=2.4e4)  # relaxation 160 1/s, T = 4 ms
    fit = fit_viscoelastic(noisy_record(stiff, 0.01))
    assert fit.model.static_stiffness == pytest.approx(stiff.static_stiffness, rel=0.01)
    assert fit.model.relaxation_rate == pytest.approx(stiff.relaxation_rate, rel=0.05)


def test_a_record_not_at_rest_and_steps() -> None:
    """Offset and initial free response are fitted away; steps excite as well as a chirp."""
    t = np.arange(0.0, 8.0, DT)
    p = 0.005 * np.sign(np.sin(2 * np.pi * 0.5 * t + 0.3))
    f = simulate_force(TRUE, t, p) - 25.0 + 30.0 * np.exp(-TRUE.relaxation_rate * t)
    fit = fit_viscoelastic(Record(t, p, f))
    for name in ("k1", "k2", "b"):
        assert getattr(fit.model, name) == pytest.approx(getattr(TRUE, name), rel=1e-4)
    assert fit.nrmse < 1e-4


def test_jittered_sampling_is_resampled_uniformly() -> None:
    t_u, p_u = chirp(amplitude=0.01)
    rng = np.random.default_rng(3)
    t = t_u + rng.uniform(-0.2, 0.2, t_u.size) * DT
    t[0] = 0.0
    f_fine = simulate_force(TRUE, t_u, p_u)
    rec = Record(t, np.interp(t, t_u, p_u), np.interp(t, t_u, f_fine))
    assert rec.uniform().t.size > 0.99 * t.size
    fit = fit_viscoelastic(rec)
    assert fit.model.static_stiffness == pytest.approx(TRUE.static_stiffness, rel=0.02)


def test_wrong_sign_is_rejected() -> None:
    rec = noisy_record(TRUE, 0.0)
    with pytest.raises(ParameterError, match=r"^f=.*flip the sign"):
        fit_viscoelastic(Record(rec.t, -rec.p, rec.f))


@pytest.mark.parametrize(
    ("field", "t", "p", "f", "message"),
    [
        ("p", np.arange(30.0), np.arange(29.0), np.arange(30.0), "length differs"),
        ("f", np.arange(30.0), np.arange(30.0), np.arange(31.0), "length differs"),
        ("t", np.r_[np.arange(10.0), 5.0, np.arange(11.0, 30.0)], np.arange(30.0), np.zeros(30),
         "increase strictly"),
        ("t", np.arange(MIN_SAMPLES - 1.0), np.arange(MIN_SAMPLES - 1.0),
         np.zeros(MIN_SAMPLES - 1), "too short"),
        ("f", np.arange(30.0), np.arange(30.0), np.r_[np.zeros(7), np.nan, np.zeros(22)],
         "not finite at sample 7"),
        ("p", np.arange(30.0), np.r_[np.zeros(3), np.inf, np.zeros(26)], np.zeros(30),
         "not finite at sample 3"),
        ("p", np.arange(30.0), np.ones(30), np.zeros(30), "constant"),
        ("t", np.zeros((30, 2)), np.arange(30.0), np.zeros(30), "1-D"),
    ],
)  # fmt: skip
def test_bad_input_gets_a_one_line_error_naming_the_field(
    field: str, t: np.ndarray, p: np.ndarray, f: np.ndarray, message: str
) -> None:
    with pytest.raises(ParameterError) as info:
        Record(t, p, f)
    text = str(info.value)
    assert info.value.name == field
    assert text.startswith(f"{field}=") and message in text and "\n" not in text


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_records_round_trip(tmp_path, suffix: str) -> None:
    rec = noisy_record(TRUE, 0.01)
    path = tmp_path / f"rec{suffix}"
    save_record(path, rec)
    back = load_record(path)
    for name in ("t", "p", "f"):
        np.testing.assert_allclose(getattr(back, name), getattr(rec, name), rtol=1e-9, atol=1e-12)


def test_a_missing_column_is_named(tmp_path) -> None:
    path = tmp_path / "log.csv"
    path.write_text("t,p,force\n" + "\n".join(f"{i},{i},{i}" for i in range(30)))
    with pytest.raises(ParameterError, match=r"^f=.*column is missing"):
        load_record(path)
