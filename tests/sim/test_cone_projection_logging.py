"""With ``project_cone``, the contact forces the simulator reports are the projected ones.

The torque-saturated substep projects its corrected point forces onto the friction cone
after its solve; the body wrenches it reports (``gt/contact/*/force``, the F/T sensors)
must be aggregated from those forces, not from the unprojected ones of the solve. (Before
the fix: ``fall_forward`` with rigid arms logged a hand force of 4.4 kN pulling on the
ground, ``[4050, 37, -1632] N``, at 1.664 s: the projection had set every point to 0.)
"""

from __future__ import annotations

import numpy as np
import pytest

from experiments.falling import MODES
from wbcomp.runner import run_task

BODIES = ("l_sole", "r_sole", "l_knee", "r_knee", "l_hand", "r_hand", "chest")


@pytest.mark.slow
def test_reported_contact_forces_lie_in_the_friction_cone(bhr6p):
    overrides = {
        "duration": 1.7,
        "sim.contact.project_cone": True,
        **MODES["rigid"],
    }
    result = run_task("fall_forward", overrides=overrides, robot=bhr6p)
    mu = result.task.sim.contact.friction
    log = result.log
    loaded = 0
    for body in BODIES:
        f = np.asarray(log[f"gt/contact/{body}/force"])
        fn, ft = f[:, 2], np.hypot(f[:, 0], f[:, 1])
        loaded += int((fn > 100.0).sum())
        assert fn.min() >= -1e-9, (body, fn.min())
        assert np.all(ft <= mu * fn * (1.0 + 1e-9) + 1e-9), (body, (ft - mu * fn).max())
    assert loaded > 50  # the robot did land on its pads
