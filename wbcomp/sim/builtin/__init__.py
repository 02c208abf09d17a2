"""The parts of the built-in simulator (:class:`~wbcomp.sim.ContactSimulator` is their façade).

Each part is a set of functions on the simulator's arrays; the compiled laws they call
live in :mod:`wbcomp.sim._kernels`, one file with every kernel and helper the control
period's kernel inlines, so numba's on-disk cache (keyed on that file) cannot go stale.

* :mod:`.kinematics`: the rigid-body model the kernels read, and its state (placements,
  Jacobians, centroidal map);
* :mod:`.arrays`: the kernels' state arrays (joint rows, state vector, flags, buffers);
* :mod:`.contact`: the contact points and the soles' plate slots in the kernels' arrays;
* :mod:`.servo`: the validated, delayed command of a period;
* :mod:`.saturation`: the torque-saturated substep (active set, numpy);
* :mod:`.readout`: the observation, its sensor faults and the ground truth;
* :mod:`.stepping`: the control period, substep by substep or in one kernel call.
"""
