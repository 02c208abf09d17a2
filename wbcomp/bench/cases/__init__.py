"""The built-in benchmark cases, registered on import, in report order.

==========================  ===========================================================
``compliance.ankle``        :meth:`ComplianceController.step` on the 6 ankle axes (z,
                            roll, pitch of both feet), vectorised
``compliance.arm``          the same on the 6 arm joints
``walking.stabilizer``      :meth:`CoMStabilizer.update` (x, y)
``walking.replan``          :func:`generate_pattern` of a new 10-step straight walk
``ik.placo``                :meth:`WholeBodyIK.solve` on a walking target stream (PlaCo)
``ik.pink``                 the same tasks solved by pink + daqp
``control.walk_tick``       one walking controller tick on observations of a simulated
                            walk
``sim.period``              one :class:`ContactSimulator` control period (all
                            substeps), walking
``sim.mujoco``              the same model and command stream stepped by MuJoCo, same
                            sim time
``e2e.walk_uneven``         the ``walk_uneven`` task end to end through ``run_task``
``e2e.walk_flat``           the ``walk_flat`` task likewise (a walk that does not fall)
``e2e.walk_uneven_mujoco``  ``walk_uneven`` end to end on the MuJoCo plant
==========================  ===========================================================
"""

# isort: skip_file
# The import order is the report order.
from . import control  # noqa: F401
from . import walking  # noqa: F401
from . import ik  # noqa: F401
from . import controller  # noqa: F401
from . import sim  # noqa: F401
from . import end_to_end  # noqa: F401
