"""The parts of the built-in simulator (:class:`~wbcomp.sim.ContactSimulator` is their façade).

* :mod:`.kinematics`: the rigid-body model the kernels read, and its state (placements,
  Jacobians, centroidal map);
* :mod:`.points`: the contact points and the soles' plate slots in the kernels' arrays;
* :mod:`.servo`: the commanded line of a period and the servo's arrays;
* :mod:`.saturation`: the torque-saturated substep (active set, numpy);
* :mod:`.readout`: the observation, its sensor faults and the ground truth;
* :mod:`.stepping`: the control period, substep by substep or in one kernel call.
"""
