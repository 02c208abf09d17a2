"""WholeBodyIK.copy_configuration / to_pinocchio: cheap rollout records, same as ``q``."""

import numpy as np
import pytest

from wbcomp.exceptions import ParameterError
from wbcomp.ik import WholeBodyIK
from wbcomp.ik.bench import walking_targets
from wbcomp.robot import load_robot


@pytest.fixture(scope="module")
def robot():
    return load_robot("bhr6p")


def test_records_mapped_to_pinocchio_equal_q_at_every_tick(robot):
    ik = WholeBodyIK(robot)
    targets = walking_targets(robot, 40)
    rows = np.zeros((len(targets), ik.nq))
    expected = []
    for k, t in enumerate(targets):
        ik.solve(t)
        ik.copy_configuration(rows[k])
        expected.append(ik.q)
    q = ik.to_pinocchio(rows)
    assert q.shape == (len(targets), robot.model.nq)
    np.testing.assert_array_equal(q, np.array(expected))
    # one row, and into a given buffer
    out = np.full(robot.model.nq, np.nan)
    assert ik.to_pinocchio(rows[-1], out=out) is out
    np.testing.assert_array_equal(out, expected[-1])
    # the records are copies: later solves do not change them
    before = rows[-1].copy()
    ik.solve(targets[-1])
    np.testing.assert_array_equal(rows[-1], before)


def test_to_pinocchio_rejects_wrong_shapes(robot):
    ik = WholeBodyIK(robot)
    with pytest.raises(ParameterError, match="q_placo"):
        ik.to_pinocchio(np.zeros(ik.nq + 1))
    with pytest.raises(ParameterError, match="out"):
        ik.to_pinocchio(np.zeros((2, ik.nq)), out=np.zeros((3, robot.model.nq)))
