"""The compiled fast paths of wbcomp.control give the numpy paths' bits.

Each case runs the same input sequence twice, once with the kernel switched off (the
module-level kernel replaced by None, as without numba), and compares every output and
every state buffer byte for byte (NaN payloads and signed zeros included).
"""

from __future__ import annotations

import numpy as np
import pytest

from wbcomp.control import ComplianceController, ForwardDifference, _kernels, compliance, filters

pytestmark = pytest.mark.skipif(not _kernels.NUMBA, reason="numba not installed")


def test_blas_products_match_numpy_on_this_machine() -> None:
    assert _kernels.blas_products_match()


def test_a_failed_blas_check_warns_once_and_falls_back(monkeypatch: pytest.MonkeyPatch) -> None:
    """A machine whose BLAS rounds differently: one warning, the numpy paths are taken."""

    def wrong(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
        out.fill(1.0)

    monkeypatch.setattr(_kernels, "_products_kernel", wrong)
    monkeypatch.setattr(_kernels, "_blas_ok", None)
    with pytest.warns(RuntimeWarning, match="numpy paths"):
        assert not _kernels.blas_products_match()
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not _kernels.blas_products_match()  # cached: no second warning


def _counting(monkeypatch: pytest.MonkeyPatch, module: object, name: str) -> list[int]:
    """Wrap ``module.name`` (a kernel) to count its calls: the compiled run must use it."""
    kernel, calls = getattr(module, name), [0]

    def counted(*args: object) -> object:
        calls[0] += 1
        return kernel(*args)

    monkeypatch.setattr(module, name, counted)
    return calls


def _signal(rng: np.random.Generator, n_steps: int, n: int) -> np.ndarray:
    x = np.cumsum(rng.standard_normal((n_steps, n)), axis=0) * 20.0
    x[rng.random((n_steps, n)) < 0.01] = np.nan  # rejected samples
    x[rng.random((n_steps, n)) < 0.01] *= 1e6  # beyond the limits
    x[5, 0] = np.inf
    x[7, :] = -0.0
    return x


def _run_filter(monkeypatch: pytest.MonkeyPatch, compiled: bool) -> bytes:
    calls = _counting(monkeypatch, filters, "_fd_kernel")
    if not compiled:
        monkeypatch.setattr(filters, "_fd_kernel", None)
    f = ForwardDifference(
        0.004, 4, cutoff=[np.inf, 20.0, 5.0, 50.0], amplitude_limit=[1e3, np.inf, 500, 2e3],
        rate_limit=[1e5, 1e4, np.inf, 2e4], derivative_limit=[np.inf, 1e4, 5e3, 1e3],
    )  # fmt: skip
    out = []
    for x in _signal(np.random.default_rng(0), 600, 4):
        out.append(f.update(x).copy())
        out.append(f.value)
        out.append(f.accepted.astype(float))
    monkeypatch.undo()
    assert (calls[0] > 500) == compiled
    return np.array(out).tobytes()


def test_forward_difference_kernel_is_bit_identical(monkeypatch: pytest.MonkeyPatch) -> None:
    assert _run_filter(monkeypatch, True) == _run_filter(monkeypatch, False)


def _run_compliance(monkeypatch: pytest.MonkeyPatch, compiled: bool, rates: bool) -> bytes:
    calls = _counting(monkeypatch, compliance, "_step_kernel")
    if not compiled:
        monkeypatch.setattr(compliance, "_step_kernel", None)
    kappa = np.array(
        [[2.0e-4, 1e-5, 40.0, 12.0], [1e-3, 2e-5, 90.0, 19.0], [5e-4, 0.0, 60.0, 15.0]]
    )
    ctrl = ComplianceController(kappa, 0.004, [0.02, 0.08, 0.08], [0.2, 1.0, 1.0])
    rng = np.random.default_rng(1)
    f = _signal(rng, 800, 3)
    f_des = np.cumsum(rng.standard_normal((800, 3)), axis=0) * 10.0
    f_dot = rng.standard_normal((800, 3)) * 300.0
    f_dot[100] = 1e308  # an overflowing Δp̈: a fault
    f_dot_des = rng.standard_normal((800, 3)) * 300.0
    out = []
    for k in range(800):
        if rates:
            dp = ctrl.step(f[k], f_des[k], f_dot[k], f_dot_des[k], out=np.empty(3))
        else:  # ḟ, ḟ^d estimated by the rate filter
            dp = ctrl.step(f[k] * (1e300 if k == 100 else 1.0), f_des[k], out=np.empty(3))
        out += [dp, ctrl.dp_dot, ctrl.dp_ddot, ctrl.fault_count.astype(float)]
        out.append(ctrl.last_fault.astype(float))
    monkeypatch.undo()
    assert (calls[0] > 700) == compiled
    return np.array(out).tobytes()


@pytest.mark.parametrize("rates", [True, False])
def test_compliance_step_kernel_is_bit_identical(
    monkeypatch: pytest.MonkeyPatch, rates: bool
) -> None:
    assert _run_compliance(monkeypatch, True, rates) == _run_compliance(monkeypatch, False, rates)


def test_clear_stale_caches_drops_a_dependent_cache_when_the_helpers_change(tmp_path, monkeypatch):
    import os

    from wbcomp.control import _kernels as k

    helpers = tmp_path / "helpers.py"
    helpers.write_text("x = 1\n")
    monkeypatch.setattr(k, "__file__", str(helpers))
    module = tmp_path / "pkg" / "_kernels.py"
    cache = module.parent / "__pycache__"
    cache.mkdir(parents=True)
    module.write_text("")
    stale = [cache / "_kernels._f-10.py311.nbi", cache / "_kernels._f-10.py311.1.nbc"]
    other = cache / "other._g-3.py311.nbi"  # another module's cache: kept
    for p in [*stale, other]:
        p.write_bytes(b"")
    k.clear_stale_caches(str(module))  # no stamp yet: the caches may be stale
    assert not any(p.exists() for p in stale) and other.exists()
    for p in stale:
        p.write_bytes(b"")
    k.clear_stale_caches(str(module))  # same helpers: caches kept
    assert all(p.exists() for p in stale)
    helpers.write_text("x = 22\n")  # the helpers change (size and mtime)
    os.utime(helpers, ns=(1, 1))
    k.clear_stale_caches(str(module))
    assert not any(p.exists() for p in stale)
