"""Compiled (numba) fast paths of the per-tick control arithmetic, bit-identical to numpy.

On the 2- to 12-element arrays of a control tick a numpy call costs its dispatch
(0.4-1 µs), not its arithmetic; a tick made of a hundred of them costs a hundred
dispatches. The kernels here do the same IEEE operations, in the same order, on scalars
in one compiled call each:

* no fast-math: no reassociation and no contraction of ``a * b + c`` into a fused
  multiply-add (LLVM contracts only with the ``contract`` flag, which numba sets only
  with ``fastmath``), so every product and sum rounds as numpy's does;
* ``error_model="numpy"``: a division by zero gives ``inf``/``NaN`` as in numpy instead of
  raising;
* :func:`fmax` / :func:`fmin` are numpy's ``maximum`` / ``minimum`` (and the halves of
  ``clip``) for float64, NaN and signed zeros included: the first operand if it is NaN
  or strictly greater (smaller), else the second;
* :func:`fma` is the hardware fused multiply-add (LLVM's ``llvm.fma``), for code that
  must reproduce a BLAS kernel's rounding (OpenBLAS's 3x3 ``gemv`` on this machine).

Every kernel is optional: without numba (``NUMBA`` is False, also under
``NUMBA_DISABLE_JIT``) the callers keep their numpy paths, which compute the same bits;
``tests/*/test_kernels.py`` check every kernel against its numpy path byte for byte, so a
change of the numpy code that a kernel does not follow fails there. Compiled code is
cached on disk (``cache=True``, ``__pycache__/*.nbi, *.nbc``): only the first run on a
machine pays the compilation (a few seconds). numba invalidates a cached kernel when its
own file changes, not when a helper it inlines from another file does: the kernel modules
that inline helpers from here call :func:`clear_stale_caches` at import, which drops their
on-disk caches in ``__pycache__`` when this file changed since they were written (caches
elsewhere, under ``NUMBA_CACHE_DIR``, must be cleared by hand after such an edit).
"""

from __future__ import annotations

import glob
import math
import os
from collections.abc import Callable
from typing import Any

try:
    import numba
    from llvmlite import ir
    from numba.core import types
    from numba.extending import intrinsic

    if getattr(numba.config, "DISABLE_JIT", False):  # pragma: no cover - run as Python
        numba = None  # type: ignore[assignment]
except ImportError:  # pragma: no cover - numba is optional
    numba = None  # type: ignore[assignment]

__all__ = [
    "NUMBA",
    "blas_products_match",
    "clear_stale_caches",
    "compliance_step",
    "fma",
    "fmax",
    "fmin",
    "forward_difference",
    "gemm",
    "gemv_c",
    "gemv_f",
    "inline",
    "njit",
]

#: Whether the compiled kernels are available.
NUMBA = numba is not None


def clear_stale_caches(module_file: str) -> None:
    """Drop the numba caches of ``module_file`` if this file changed since they were made.

    For a kernel module that inlines helpers from this one (numba keys a cache on the
    stamp of the kernel's own file only). A stamp of this file (mtime, size) is kept in a
    marker next to the caches; when it differs, the module's ``*.nbi``/``*.nbc`` files in
    its ``__pycache__`` are removed and the marker rewritten. Unwritable folders (an
    installed package) are left alone.

    Args:
        module_file: ``__file__`` of the dependent kernel module.
    """
    try:
        st = os.stat(__file__)
    except OSError:  # pragma: no cover - no source file (frozen)
        return
    stamp = f"{st.st_mtime_ns}:{st.st_size}"
    cache_dir = os.path.join(os.path.dirname(module_file), "__pycache__")
    base = os.path.splitext(os.path.basename(module_file))[0]
    marker = os.path.join(cache_dir, f"{base}.control-kernels-stamp")
    try:
        with open(marker, encoding="ascii") as f:
            if f.read() == stamp:
                return
    except OSError:
        pass
    try:
        for path in glob.glob(os.path.join(cache_dir, f"{base}.*.nb[ic]")):
            os.remove(path)
        os.makedirs(cache_dir, exist_ok=True)
        with open(marker, "w", encoding="ascii") as f:
            f.write(stamp)
    except OSError:  # read-only install: its sources do not change either
        pass


def njit(fn: Callable[..., Any]) -> Any:
    """``numba.njit`` with the settings of this module (``None`` without numba)."""
    if numba is None:  # pragma: no cover - numba is optional
        return None
    return numba.njit(cache=True, error_model="numpy", nogil=True)(fn)


def inline(fn: Callable[..., Any]) -> Any:
    """A helper for kernels, inlined into them (the plain function without numba)."""
    if numba is None:  # pragma: no cover - numba is optional
        return fn
    return numba.njit(inline="always", error_model="numpy")(fn)


_inline = inline


@_inline
def fmax(a: float, b: float) -> float:
    """``np.maximum(a, b)`` on float64 scalars (NaN in ``a`` or ``b`` propagates)."""
    return a if (a > b or a != a) else b


@_inline
def fmin(a: float, b: float) -> float:
    """``np.minimum(a, b)`` on float64 scalars (NaN in ``a`` or ``b`` propagates)."""
    return a if (a < b or a != a) else b


fma: Any  # the intrinsic, called in kernels as fma(a, b, c)
if numba is not None:

    @intrinsic
    def _fma(typingctx: Any, a: Any, b: Any, c: Any) -> Any:
        """``a * b + c`` with one rounding (hardware fused multiply-add)."""
        sig = types.float64(types.float64, types.float64, types.float64)

        def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
            d = ir.DoubleType()
            fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
            return builder.call(fn, args)

        return sig, codegen

    fma = _fma
else:  # pragma: no cover - numba is optional
    fma = None


def _forward_difference(
    raw: Any,
    ok: Any,
    x_prev: Any,
    y: Any,
    amp_low: Any,
    amp_high: Any,
    max_step: Any,
    dt: float,
    alpha: Any,
    y_low: Any,
    y_high: Any,
) -> bool:
    """The fast path of ``ForwardDifference._update`` (every axis initialised).

    ``raw`` holds the sample. Returns False, changing nothing, if an entry is not finite
    (the caller then takes the masked numpy path).
    """
    n = raw.shape[0]
    for i in range(n):
        if not math.isfinite(raw[i]):
            return False
    for i in range(n):
        ok[i] = True
        r = fmin(fmax(raw[i], amp_low[i]), amp_high[i])
        xp = x_prev[i]
        r = fmin(fmax(r, xp - max_step[i]), xp + max_step[i])
        step = r - xp
        raw[i] = r
        x_prev[i] = r
        tmp = step / dt
        tmp = tmp - y[i]
        tmp = tmp * alpha[i]
        y[i] = fmin(fmax(y[i] + tmp, y_low[i]), y_high[i])
    return True


def _compliance_step(
    f: Any,
    f_des: Any,
    f_dot: Any,
    f_dot_des: Any,
    held: Any,
    ops: Any,
    gains: Any,
    acc: Any,
    dt: float,
    dp_dot_low: Any,
    dp_dot_high: Any,
    lower: Any,
    upper: Any,
    bad: Any,
    fault_count: Any,
) -> int:
    """The fast path of ``ComplianceController.step`` with all four inputs given.

    Eq. (17) summed in the numpy path's order, Eq. (16) with the velocity clamp, the
    position bounds with anti-windup. Returns -1, changing nothing, if an input is not
    finite; else 1 if a non-finite Δp̈ was zeroed (a fault, counted), 0 otherwise.
    """
    n = f.shape[0]
    for i in range(n):
        if not (
            math.isfinite(f[i])
            and math.isfinite(f_des[i])
            and math.isfinite(f_dot[i])
            and math.isfinite(f_dot_des[i])
        ):
            return -1
    faults = 0
    for i in range(n):
        held[0, i] = f[i]
        held[1, i] = f_des[i]
        held[2, i] = f_dot[i]
        held[3, i] = f_dot_des[i]
        e1 = f[i] - f_des[i]
        e2 = f_dot[i] - f_dot_des[i]
        ops[0, i] = e1
        ops[1, i] = e2
        dp = ops[2, i]
        dp_dot = ops[3, i]
        a = gains[0, i] * e1 + gains[1, i] * e2
        a = a + gains[2, i] * dp
        a = -(a + gains[3, i] * dp_dot)
        if not math.isfinite(a):
            a = 0.0
            bad[i] = True
            fault_count[i] += 1
            faults = 1
        acc[i] = a
        dp_dot = fmin(fmax(dp_dot + a * dt, dp_dot_low[i]), dp_dot_high[i])
        dp = dp + dp_dot * dt
        if dp >= upper[i]:
            dp = upper[i]
            dp_dot = fmin(dp_dot, 0.0)
        if dp <= lower[i]:
            dp = lower[i]
            dp_dot = fmax(dp_dot, 0.0)
        ops[2, i] = dp
        ops[3, i] = dp_dot
    return faults


#: Compiled kernels (``None`` without numba).
forward_difference = njit(_forward_difference)
compliance_step = njit(_compliance_step)


# ---------------------------------------------------------------------- 3x3 BLAS products
# numpy sends ``A @ x`` and ``A @ B`` on float64 3x3 operands to OpenBLAS, whose kernels
# round differently from a written-out sum (fused multiply-adds, in an order of their
# own). These reproduce them; :func:`blas_products_match` checks, once per process, that
# they do on this machine (another CPU may select other BLAS kernels).


@_inline
def gemv_c(a: Any, x0: float, x1: float, x2: float, i: int) -> float:
    """Row ``i`` of ``A @ x`` for a C-contiguous (3, 3) ``A`` (OpenBLAS ``dgemv_t``)."""
    return fma(a[i, 2], x2, fma(a[i, 0], x0, a[i, 1] * x1))


@_inline
def gemv_f(a: Any, x0: float, x1: float, x2: float, i: int) -> float:
    """Row ``i`` of ``A @ x`` for an F-contiguous (3, 3) ``A`` (OpenBLAS ``dgemv_n``)."""
    return (a[i, 0] * x0 + a[i, 1] * x1) + a[i, 2] * x2


@_inline
def gemm(a: Any, b: Any, i: int, j: int) -> float:
    """Entry ``(i, j)`` of ``A @ B`` for (3, 3) operands of any layout (``dgemm``)."""
    return fma(a[i, 2], b[2, j], fma(a[i, 1], b[1, j], a[i, 0] * b[0, j]))


def _products(a: Any, b: Any, out: Any) -> None:
    """The products of :func:`blas_products_match` by the kernels' formulas.

    ``out[0] = A @ B[:, 0]`` by :func:`gemv_c`, ``out[1]`` by :func:`gemv_f`,
    ``out[2:5] = (A @ B).T`` by :func:`gemm`, ``out[5:8] = (A[:, :2] @ B[:2]).T`` by
    the two-term ``gemm``.
    """
    for i in range(3):
        out[0, i] = gemv_c(a, b[0, 0], b[1, 0], b[2, 0], i)
        out[1, i] = gemv_f(a, b[0, 0], b[1, 0], b[2, 0], i)
        for j in range(3):
            out[2 + j, i] = gemm(a, b, i, j)
            out[5 + j, i] = fma(a[i, 1], b[1, j], a[i, 0] * b[0, j])


_products_kernel = njit(_products)
_blas_ok: bool | None = None


def blas_products_match(samples: int = 300) -> bool:
    """Whether :func:`gemv_c`, :func:`gemv_f` and :func:`gemm` give numpy's bits here.

    Checked once per process on random operands (numpy's own ``@`` on C- and F-ordered
    matrices); False without numba.
    """
    global _blas_ok
    if _blas_ok is None:
        if _products_kernel is None:  # pragma: no cover - numba is optional
            _blas_ok = False
            return _blas_ok
        import numpy as np

        rng = np.random.default_rng(12345)
        out = np.zeros((8, 3))
        ok = True
        for _ in range(samples):
            a = rng.standard_normal((3, 3)) * 10.0 ** rng.integers(-3, 4)
            b = rng.standard_normal((3, 3))
            x = np.ascontiguousarray(b[:, 0])
            _products_kernel(a, b, out)
            # (also the shapes and layouts the callers hand numpy: (3, 3) @ (3, 2) and
            # (3, 2) @ (2, 2) in the stabilizer, stacked strided (3, 3) blocks in the IK
            # targets; OpenBLAS may take another kernel for another shape)
            stack = np.zeros((2, 4, 4))
            stack[0, :3, :3] = a
            stack[1, :3, :3] = b
            ok = (
                np.array_equal(out[0], a @ x)
                and np.array_equal(out[1], np.asfortranarray(a) @ x)
                and np.array_equal(out[2:5], (a @ b).T)
                and np.array_equal(out[2:5], (a @ np.asfortranarray(b)).T)
                and np.array_equal(out[5:], (a[:, :2] @ b[:2]).T)
                and np.array_equal(out[2:4], (a @ b[:, :2]).T)
                and np.array_equal(out[5:7], (a[:, :2] @ b[:2, :2]).T)
                and np.array_equal(
                    out[2:5].T, np.matmul(stack[:, :3, :3], stack[[1, 0], :3, :3])[0]
                )
            )
            if not ok:
                break
        _blas_ok = bool(ok)
        if not ok:
            import warnings

            warnings.warn(
                "the compiled control-tick kernels do not reproduce numpy's 3x3 BLAS "
                "products on this machine (another BLAS or CPU): the controllers run their "
                "numpy paths (the same results, a slower tick)",
                RuntimeWarning,
                stacklevel=2,
            )
    return _blas_ok
