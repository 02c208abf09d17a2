"""ComplianceController: Eqs. (16)-(17), closed loops, limits, anti-windup, faults."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
import scipy.signal
from hypothesis import given, settings
from hypothesis import strategies as st

from wbcomp.control.compliance import ComplianceController, free_space_stable
from wbcomp.control.config import PRESETS, ComplianceAxisConfig
from wbcomp.control.gains import lqr_gains, place_gains
from wbcomp.control.viscoelastic import ViscoelasticModel
from wbcomp.exceptions import ParameterError

ALL = ["ankle_z", "ankle_roll", "ankle_pitch", "arm_joint"]
MODEL = ViscoelasticModel(1000.0, 500.0, 100.0)


def _zoh(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    n = A.shape[0]
    M = np.zeros((n + B.shape[1], n + B.shape[1]))
    M[:n, :n] = A * dt
    M[:n, n:] = B * dt
    E = scipy.linalg.expm(M)
    return E[:n, :n], E[:n, n:]


def _continuous_step(model: ViscoelasticModel, kappa: np.ndarray, F: float, t: np.ndarray):  # type: ignore[no-untyped-def]
    """Continuous closed loop of Eqs. (10)-(11) for f^d = F (ḟ^d = 0), from rest (lsim)."""
    A, B = model.state_space()
    A_cl = A - B @ kappa[None, :]
    sys = scipy.signal.StateSpace(A_cl, B * kappa[0], np.eye(4), np.zeros((4, 1)))
    _, y, _ = scipy.signal.lsim(sys, np.full(t.size, F), t)
    return y


def test_constant_force_error_converges_to_static_compliance() -> None:
    ctrl = ComplianceController.from_axes([PRESETS[n] for n in ALL], dt=0.004)
    f_des = np.array([245.0, 0.0, 3.0, 0.0])
    df = np.array([40.0, -12.0, 25.0, 100.0])
    for _ in range(5000):
        dp = ctrl.step(f_des + df, f_des, 0.0, 0.0)
    expected = -ctrl.kappa[:, 0] / ctrl.kappa[:, 2] * df
    np.testing.assert_allclose(dp, expected, rtol=1e-9)
    np.testing.assert_allclose(ctrl.dp_dot, 0.0, atol=1e-12)
    # the end point yields: a force excess moves it away (Δp has the sign of f - f^d)
    assert np.all(np.sign(dp) == np.sign(df))


def test_constant_force_error_with_estimated_derivatives() -> None:
    ctrl = ComplianceController.from_axes([PRESETS["ankle_z"]], dt=0.004)
    for _ in range(5000):
        dp = ctrl.step(300.0, 245.0)  # ḟ, ḟ^d estimated by ForwardDifference
    g = ctrl.gains[0] if ctrl.gains else None
    assert g is not None
    assert dp[0] == pytest.approx(g.steady_state_compliance * 55.0, rel=1e-9)


@pytest.mark.parametrize("R", [20.0, 50.0, 100.0, 500.0])
@pytest.mark.slow
def test_sampled_loop_on_eq7_plant_matches_continuous(R: float) -> None:
    """Controller + Eq. (7) plant (ZOH on Δp̈, its f and ḟ fed back) at T = 1 ms."""
    dt, F = 1e-3, 100.0
    g = lqr_gains(MODEL, [1.0, 1.0, 4.0, 1.0], R)
    A, B = MODEL.state_space()
    Phi, Gam = _zoh(A, B, dt)
    ctrl = ComplianceController(g.kappa, dt, dp_limit=1e3, dp_dot_limit=1e3)
    n = 8000
    x = np.zeros(4)
    X, DP = np.zeros((n + 1, 4)), np.zeros(n + 1)
    for k in range(n):
        DP[k + 1] = ctrl.step(x[0], F, x[1], 0.0)[0]
        x = Phi @ x + Gam[:, 0] * ctrl.dp_ddot[0]
        X[k + 1] = x
    t = np.arange(n + 1) * dt
    Y = _continuous_step(MODEL, g.kappa, F, t)
    for i in (0, 2):  # f and p of the plant
        assert np.max(np.abs(X[:, i] - Y[:, i])) <= 0.01 * np.max(np.abs(Y[:, i]))
    # the controller's own Δp (Eq. (16)) follows the plant's p as well
    assert np.max(np.abs(DP - Y[:, 2])) <= 0.01 * np.max(np.abs(Y[:, 2]))


def _position_controlled_loop(ctrl, env, F, n, f0=0.0):  # type: ignore[no-untyped-def]
    """The robot follows p* = Δp exactly (linear within a period); env force by Eq. (6)."""
    a, c, ke, dt = env.relaxation_rate, env.k1 * env.k2 / env.b, env.k2, ctrl.dt
    E = scipy.linalg.expm(np.array([[-a, -c, -ke], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]) * dt)
    f, p, v = f0, 0.0, 0.0
    out = np.zeros((n + 1, 3))
    out[0] = f, p, v
    for k in range(n):
        f_dot = -a * f - c * p - ke * v
        ctrl.step(f, F, f_dot, 0.0)
        v_next = ctrl.dp_dot[0]
        f = E[0] @ np.array([f, p, v_next])
        p, v = ctrl.dp[0], v_next
        out[k + 1] = f, p, v
    return out


@pytest.mark.slow
def test_position_controlled_loop_matches_continuous() -> None:
    dt, F = 1e-3, 50.0
    g = lqr_gains(MODEL, [1.0, 1.0, 4.0, 1.0], 50.0)
    ctrl = ComplianceController(g.kappa, dt, 1e3, 1e3)
    n = 8000
    traj = _position_controlled_loop(ctrl, MODEL, F, n)
    Y = _continuous_step(MODEL, g.kappa, F, np.arange(n + 1) * dt)
    assert np.max(np.abs(traj[:, 0] - Y[:, 0])) <= 0.01 * np.max(np.abs(Y[:, 0]))
    assert np.max(np.abs(traj[:, 1] - Y[:, 2])) <= 0.01 * np.max(np.abs(Y[:, 2]))


@pytest.mark.parametrize("name, scale", [("ankle_z", 1.0), ("ankle_z", 10.0), ("arm_joint", 5.0)])
@pytest.mark.slow
def test_closed_loop_pulls_the_force_towards_the_desired_one(name: str, scale: float) -> None:
    """Environment = viscoelastic model (possibly stiffer than the design one), at T = 4 ms.

    With the robot at rest and f^d = F, f converges to F·kc/(1 + kc) (k the environment's
    static stiffness, c = -κ1/κ3): same sign as F, error reduced by 1/(1 + kc).
    """
    axis = PRESETS[name]
    env = ViscoelasticModel(axis.k1 * scale, axis.k2 * scale, axis.b * scale)
    ctrl = ComplianceController.from_axes([axis], dt=0.004)
    F = 20.0 if name == "ankle_z" else 10.0
    traj = _position_controlled_loop(ctrl, env, F, n=12000)
    kc = env.static_stiffness * ctrl.gains[0].steady_state_compliance  # type: ignore[index]
    f_end = traj[-1, 0]
    assert f_end == pytest.approx(F * kc / (1.0 + kc), rel=1e-3)
    assert 0.0 < f_end < F
    # to get more force the end point pushes into the environment: Δp < 0
    assert traj[-1, 1] < 0.0
    # on the environment, f = -k p at rest (Eq. (5))
    assert f_end == pytest.approx(-env.static_stiffness * traj[-1, 1], rel=1e-3)


def test_obstacle_is_absorbed_within_the_clamp() -> None:
    """An obstacle under a stiff sole with a force error inside the clamp's reach:
    Δp_z settles at +compliance·error (the error is chosen from the preset's own static
    compliance, 80 % of the clamp, so the test holds for any ankle_z gains)."""
    axis = PRESETS["ankle_z"]
    ctrl = ComplianceController.from_axes([axis], dt=0.004)
    c = ctrl.gains[0].steady_state_compliance  # type: ignore[index]
    assert c > 0.0
    error = 0.8 * axis.dp_limit / c  # [N]
    for _ in range(5000):
        dp = ctrl.step(245.0 + error, 245.0, 0.0, 0.0)
    assert dp[0] == pytest.approx(c * error, rel=1e-6)
    assert 0.0 < dp[0] < axis.dp_limit


def test_limits_and_anti_windup() -> None:
    axis = PRESETS["ankle_z"]
    ctrl = ComplianceController.from_axes([axis], dt=0.004)
    dp_hist, v_hist = [], []
    for _ in range(1000):  # 4000 N of excess force: far beyond the 0.02 m clamp
        ctrl.step(4245.0, 245.0, 0.0, 0.0)
        dp_hist.append(ctrl.dp[0])
        v_hist.append(ctrl.dp_dot[0])
    assert max(dp_hist) == axis.dp_limit
    assert dp_hist[-1] == axis.dp_limit
    assert v_hist[-1] == 0.0  # integrator stopped at the bound
    assert max(np.abs(v_hist)) <= axis.dp_dot_limit
    # reverse the error: Δp leaves the bound at once (no wound-up velocity to unwind)
    prev = ctrl.dp[0]
    for _ in range(5):
        ctrl.step(245.0 - 100.0, 245.0, 0.0, 0.0)
        assert ctrl.dp[0] < prev
        prev = ctrl.dp[0]
    # symmetric at the lower bound
    for _ in range(1000):
        ctrl.step(-4000.0, 245.0, 0.0, 0.0)
    assert ctrl.dp[0] == -axis.dp_limit and ctrl.dp_dot[0] == 0.0


def test_run_time_bounds() -> None:
    ctrl = ComplianceController.from_axes([PRESETS["arm_joint"]] * 2, dt=0.004)
    ctrl.set_dp_bounds([-0.1, -1.0], [0.05, 1.0])
    for _ in range(2000):
        dp = ctrl.step([1e4, -1e4], 0.0, 0.0, 0.0)
    np.testing.assert_array_equal(dp, [0.05, -1.0])
    lo, hi = ctrl.bounds
    np.testing.assert_array_equal(lo, [-0.1, -1.0])
    np.testing.assert_array_equal(hi, [0.05, 1.0])
    with pytest.raises(ParameterError):
        ctrl.set_dp_bounds([0.1, 0.0], [0.0, 0.0])
    with pytest.raises(ParameterError):
        ctrl.set_dp_bounds([-np.inf, 0.0], [0.0, 0.0])


def test_set_state_clamps_and_is_what_the_next_step_starts_from() -> None:
    a = ComplianceController.from_axes([PRESETS["ankle_z"]] * 2, dt=0.004)
    b = ComplianceController.from_axes([PRESETS["ankle_z"]] * 2, dt=0.004)
    for _ in range(50):
        a.step([300.0, 200.0], 250.0, 0.0, 0.0)
    b.set_state(a.dp, a.dp_dot)
    np.testing.assert_array_equal(b.dp, a.dp)
    np.testing.assert_allclose(
        a.step([300.0, 200.0], 250.0, 0.0, 0.0), b.step([300.0, 200.0], 250.0, 0.0, 0.0)
    )
    b.set_state([1.0, -1.0], [1e3, -1e3])
    np.testing.assert_array_equal(b.dp, [0.02, -0.02])
    np.testing.assert_array_equal(b.dp_dot, [b.dp_dot_limit[0], -b.dp_dot_limit[1]])
    with pytest.raises(ParameterError):
        b.set_state([np.nan, 0.0], 0.0)


def test_non_finite_sample_is_held_and_counted() -> None:
    axes = [PRESETS["ankle_z"], PRESETS["ankle_roll"]]
    a = ComplianceController.from_axes(axes, dt=0.004)
    b = ComplianceController.from_axes(axes, dt=0.004)
    rng = np.random.default_rng(0)
    f_prev = None
    for k in range(300):
        f = np.array([245.0, 0.0]) + rng.normal(scale=[20.0, 3.0])
        fa = f.copy()
        if k in (50, 51, 200):
            fa[0] = [np.nan, np.inf, -np.inf][[50, 51, 200].index(k)]
            f[0] = f_prev[0]  # type: ignore[index]  # the twin gets the held sample
        da = a.step(fa, [245.0, 0.0])
        db = b.step(f, [245.0, 0.0])
        np.testing.assert_array_equal(da, db)
        f_prev = f
        if k == 50:
            assert a.fault and list(a.last_fault) == [True, False]
    np.testing.assert_array_equal(a.fault_count, [3, 0])
    assert not b.fault
    a.reset()
    assert not a.fault and a.fault_count.sum() == 0
    np.testing.assert_array_equal(a.dp, 0.0)


def test_axis_without_valid_sample_sees_no_error() -> None:
    ctrl = ComplianceController.from_axes([PRESETS["ankle_z"]] * 2, dt=0.004)
    for _ in range(100):
        dp = ctrl.step([np.nan, 300.0], [245.0, 245.0], [0.0, 0.0], [0.0, 0.0])
    assert dp[0] == 0.0 and dp[1] > 0.0
    assert ctrl.fault_count[0] == 100 and ctrl.fault_count[1] == 0


any_float = st.floats(allow_nan=True, allow_infinity=True)
vec2 = st.lists(any_float, min_size=2, max_size=2)
FUZZ_AXES = [PRESETS["ankle_z"], PRESETS["arm_joint"]]
FUZZ_KAPPA = np.stack([a.gains().kappa for a in FUZZ_AXES])


@settings(max_examples=150, deadline=None)
@given(
    st.lists(
        st.tuples(vec2, vec2, st.one_of(st.none(), vec2), st.one_of(st.none(), vec2)),
        min_size=1,
        max_size=30,
    )
)
@pytest.mark.slow
def test_arbitrary_inputs_never_leak_non_finite_values(steps) -> None:  # type: ignore[no-untyped-def]
    ctrl = ComplianceController(
        FUZZ_KAPPA,
        0.004,
        [a.dp_limit for a in FUZZ_AXES],
        [a.dp_dot_limit for a in FUZZ_AXES],
        derivative=[a.derivative for a in FUZZ_AXES],
    )
    lim = ctrl.dp_limit
    for f, fd, fdot, fddot in steps:
        dp = ctrl.step(f, fd, fdot, fddot)
        assert np.all(np.isfinite(dp)) and np.all(np.abs(dp) <= lim)
        assert np.all(np.isfinite(ctrl.dp_dot)) and np.all(np.abs(ctrl.dp_dot) <= ctrl.dp_dot_limit)
        assert np.all(np.isfinite(ctrl.dp_ddot))
        given_inputs = [f, fd] + [x for x in (fdot, fddot) if x is not None]
        bad = ~np.all(np.isfinite(np.array(given_inputs, dtype=float)), axis=0)
        assert np.all(ctrl.last_fault[bad])


def test_vectorised_equals_separate_axes() -> None:
    axes = [PRESETS[n] for n in ALL]
    vec = ComplianceController.from_axes(axes, dt=0.004)
    singles = [ComplianceController.from_axes([a], dt=0.004) for a in axes]
    rng = np.random.default_rng(2)
    for _ in range(300):
        f = rng.normal(scale=[300.0, 30.0, 30.0, 500.0])
        fd = rng.normal(scale=[100.0, 10.0, 10.0, 1.0])
        out = vec.step(f, fd)
        for i, s in enumerate(singles):
            assert out[i] == s.step(f[i], fd[i])[0]


def test_from_axes_uses_the_lqr_gains() -> None:
    axes = [PRESETS["ankle_z"], PRESETS["arm_joint"]]
    ctrl = ComplianceController.from_axes(axes, dt=0.004, names=["z", "q1"])
    for row, axis in zip(ctrl.kappa, axes, strict=True):
        np.testing.assert_allclose(row, lqr_gains(axis.model(), axis.Q, axis.R).kappa, rtol=1e-14)
    assert ctrl.names == ("z", "q1") and ctrl.n == 2
    np.testing.assert_array_equal(ctrl.dp_limit, [axis.dp_limit for axis in axes])
    with pytest.raises(ValueError):
        ctrl.kappa[0, 0] = 1.0  # read-only


def test_step_output_buffer() -> None:
    ctrl = ComplianceController.from_axes([PRESETS["ankle_z"]] * 3, dt=0.004)
    out = np.empty(3)
    assert ctrl.step([300.0] * 3, 245.0, out=out) is out
    ret = ctrl.step([300.0] * 3, 245.0)
    ret[:] = 99.0  # a copy: the state is untouched
    assert np.all(ctrl.dp < 1.0)


@pytest.mark.parametrize("seed", range(20))
def test_free_space_stability_test_matches_eigenvalues(seed: int) -> None:
    rng = np.random.default_rng(seed)
    k = np.array([0.0, 0.0, rng.uniform(-50, 5e4), rng.uniform(-10, 600)])
    dt = 0.004
    M = np.array([[1 - dt * k[3], -dt * k[2]], [dt * (1 - dt * k[3]), 1 - dt * dt * k[2]]])
    rho = np.max(np.abs(np.linalg.eigvals(M)))
    if abs(rho - 1.0) > 1e-9:
        assert bool(free_space_stable(k, dt)) == (rho < 1.0)


def test_free_space_unstable_gains_are_rejected() -> None:
    g = place_gains(MODEL, [-1.0, -2.0, -3.0])  # κ3 < 0: only stable with the environment
    assert g.kappa[2] < 0
    with pytest.raises(ParameterError, match="unstable"):
        ComplianceController(g.kappa, 0.004, 0.1, 1.0)
    fast = lqr_gains(MODEL, [1.0, 1.0, 4.0, 1.0], 20.0).kappa
    with pytest.raises(ParameterError, match="unstable"):
        ComplianceController(fast, 0.2, 0.1, 1.0)  # period too long for κ4


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"kappa": np.zeros((2, 3))}, "kappa"),
        ({"kappa": [np.nan, 0.0, 10.0, 5.0]}, "kappa"),
        ({"dt": 0.0}, "dt"),
        ({"dt": np.nan}, "dt"),
        ({"dp_limit": 0.0}, "dp_limit"),
        ({"dp_limit": np.inf}, "dp_limit"),
        ({"dp_dot_limit": [1.0, 2.0, 3.0]}, "dp_dot_limit"),
        ({"names": ["a", "b", "c"]}, "names"),
        ({"derivative": "fast"}, "derivative"),
    ],
)
def test_bad_construction(kwargs: dict, name: str) -> None:
    args = {"kappa": np.tile([-1e-3, -1e-2, 10.0, 5.0], (2, 1)), "dt": 0.004}
    args.update({"dp_limit": 0.02, "dp_dot_limit": 0.5})
    args.update(kwargs)
    with pytest.raises(ParameterError) as info:
        ComplianceController(**args)
    assert info.value.name == name


def test_bad_step_inputs() -> None:
    ctrl = ComplianceController.from_axes([PRESETS["ankle_z"]] * 2, dt=0.004)
    with pytest.raises(ParameterError) as info:
        ctrl.step([1.0, 2.0, 3.0], 0.0)
    assert info.value.name == "f"
    with pytest.raises(ParameterError):
        ComplianceController.from_axes([], dt=0.004)
    with pytest.raises(ParameterError):
        ComplianceController.from_axes([{"k1": 1.0}], dt=0.004)  # type: ignore[list-item]


def test_axis_config_roundtrip_through_controller() -> None:
    axis = ComplianceAxisConfig(k1=2e4, k2=1e4, b=2e3, R=300.0, dp_limit=0.01, dp_dot_limit=0.2)
    ctrl = ComplianceController.from_axes([axis], dt=0.002)
    for _ in range(5000):
        dp = ctrl.step(10.0, 0.0, 0.0, 0.0)
    assert dp[0] == pytest.approx(axis.gains().steady_state_compliance * 10.0, rel=1e-9)
