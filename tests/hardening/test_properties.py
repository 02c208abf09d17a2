"""Property tests: arbitrary finite and non-finite inputs never give non-finite or unbounded
outputs, for the compliance core (with run-time bounds, all Table I axes, estimated
force rates), the ankle compliance of both feet and the CoM stabilizer.

tests/control/test_compliance_controller.py already fuzzes the core on two axes with
fixed bounds and given rates, tests/safety the safety layer; these extend them.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wbcomp.control import PRESETS, ComplianceController
from wbcomp.walking import CoMStabilizer, StabilizerConfig
from wbcomp.walking.ankle import AnkleCompliance, AnkleComplianceConfig

anything = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, 1e300, -1e300, 5e-324, np.nan, np.inf, -np.inf]),
    st.floats(-1e4, 1e4),
)
AXES = ("ankle_z", "ankle_roll", "ankle_pitch", "arm_joint")
# LQR designs are solved once (a Riccati solve per example would dominate the run time)
CORE = ComplianceController.from_axes([PRESETS[a] for a in AXES], dt=0.004)
ANKLE = AnkleCompliance(AnkleComplianceConfig(), dt=0.004)
STABILIZER_GAINS = CoMStabilizer(com_height=0.8, dt=0.004).gains


def fresh_core() -> ComplianceController:
    return ComplianceController(
        CORE.kappa,
        0.004,
        CORE.dp_limit,
        CORE.dp_dot_limit,
        derivative=[PRESETS[a].derivative for a in AXES],
    )


def vec(n):
    return st.lists(anything, min_size=n, max_size=n)


@settings(max_examples=120, deadline=None)
@given(
    st.lists(st.tuples(vec(4), vec(4), vec(4), vec(4)), min_size=1, max_size=40),
    st.booleans(),
    st.lists(st.floats(0.0, 0.05), min_size=4, max_size=4),
    st.lists(st.floats(0.0, 0.05), min_size=4, max_size=4),
)
@pytest.mark.slow
def test_compliance_core_with_run_time_bounds(steps, given_rates, lo, hi):
    ctrl = fresh_core()
    for i, (f, f_des, f_dot, f_dot_des) in enumerate(steps):
        if i == len(steps) // 2:  # e.g. a joint range that shrinks mid-run
            ctrl.set_dp_bounds(-np.asarray(lo), np.asarray(hi))
        if given_rates:  # rates given at every step, or estimated at every step
            dp = ctrl.step(f, f_des, f_dot, f_dot_des)
        else:
            dp = ctrl.step(f, f_des)
        lower, upper = ctrl.bounds
        assert np.isfinite(dp).all() and np.isfinite(ctrl.dp_dot).all()
        assert np.all(dp >= lower) and np.all(dp <= upper)
        assert np.all(np.abs(dp) <= ctrl.dp_limit)
        assert np.all(np.abs(ctrl.dp_dot) <= ctrl.dp_dot_limit)
        inputs = [f, f_des, f_dot, f_dot_des] if given_rates else [f, f_des]
        bad = ~np.isfinite(np.array(inputs, dtype=float)).all(axis=0)
        assert np.all(ctrl.last_fault[bad])


@settings(max_examples=80, deadline=None)
@given(
    st.lists(
        st.tuples(vec(6), vec(2), vec(4), st.one_of(st.none(), vec(2))),
        min_size=1,
        max_size=30,
    )
)
@pytest.mark.slow
def test_ankle_compliance_offsets_stay_finite_and_clamped(steps):
    ankle = ANKLE
    ankle.reset()
    limits = ankle.limits
    for measured, fz, torque, delta_tau in steps:
        d = None if delta_tau is None else np.array(delta_tau)
        with np.errstate(all="ignore"):  # overflowing inputs are the point of the test
            out = ankle.update(
                np.array(measured).reshape(2, 3), np.array(fz), np.array(torque).reshape(2, 2), d
            )
        offset = ankle.offset
        assert np.isfinite(offset).all()
        assert np.all(np.abs(offset) <= limits + 1e-15)
        np.testing.assert_array_equal(out.offset, offset)


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(vec(2), vec(2)), min_size=1, max_size=60), st.booleans())
@pytest.mark.slow
def test_stabilizer_state_stays_finite_and_clamped(steps, tight):
    cfg = StabilizerConfig(offset_limit=0.01) if tight else StabilizerConfig()
    stab = CoMStabilizer(cfg, com_height=0.8, dt=0.004, gains=STABILIZER_GAINS)
    for vrp, dcm in steps:
        with np.errstate(all="ignore"):
            out = stab.update(np.array(vrp), np.array(dcm))
        state = stab.state
        assert np.isfinite(state).all() and np.isfinite(out.jerk).all()
        assert np.all(np.abs(out.offset) <= cfg.offset_limit)
        assert np.all(np.abs(out.velocity) <= cfg.velocity_limit)
        assert np.all(np.abs(out.acceleration) <= cfg.acceleration_limit)
        bad = not (np.isfinite(vrp).all() and np.isfinite(dcm).all())
        assert out.fault == bad


def test_compliance_core_acceleration_finite_on_overflow():
    ctrl = fresh_core()
    ctrl.step([1e308] * 4, [-1e308] * 4, [0.0] * 4, [0.0] * 4)
    assert np.isfinite(ctrl.dp).all() and np.isfinite(ctrl.dp_dot).all()
    assert np.isfinite(ctrl.dp_ddot).all() and ctrl.fault
