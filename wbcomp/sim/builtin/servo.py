"""The command of a control period: validated, delayed, and the servo's commanded line."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...exceptions import SimulationError

if TYPE_CHECKING:
    from ..simulator import ContactSimulator


def take_command(sim: ContactSimulator, q_cmd: np.ndarray) -> np.ndarray:
    """The validated command of this period (after the configured command delay).

    Raises:
        SimulationError: Wrong shape or a non-finite entry (named by joint).
    """
    cmd = np.array(q_cmd, dtype=float)
    if cmd.shape != (sim.nj,):
        raise SimulationError(f"q_cmd must have shape ({sim.nj},), got {cmd.shape}")
    finite = np.isfinite(cmd)
    if not finite.all():
        bad = [sim.robot.joint_names[i] for i in np.flatnonzero(~finite)]
        raise SimulationError(f"q_cmd is not finite at t={sim.t:.4f} s for {bad}")
    if sim.config.command_delay:
        sim._cmd_queue.append(cmd)
        cmd = sim._cmd_queue.popleft()
    return cmd
