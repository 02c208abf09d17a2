description: The sensor-fault campaign of `wbcomp faults` (wbcomp/runner/faults.py) as a study - the fault-free baseline and 19 faults, each alone, on both walking tasks and both plants.
# `wbcomp faults TASK` puts the dropouts and the scheduled spikes at 40 % of the duration:
# 4.6 s of the walking tasks' 11.5 s. The F/T full scale is 1000 N and 100 N m (1 % is
# sigma 10 N, 1 N m). A test checks that these cases are those of standard_faults(4.6).
# Not carried over from the campaign: the CoM deviation from the baseline run (it needs the
# baseline's log); `safety.latched_time_s` shows the runs that ended in the safe mode.
tasks: [walk_flat, walk_uneven]
grid:
  fault:
    cases:
      none: {}                        # no fault (baseline)
      ft_noise_1pct:                  # F/T white noise, 1 % full scale, both sensors
        {sensors.l_ft.force.noise_std: 10.0, sensors.l_ft.torque.noise_std: 1.0,
         sensors.r_ft.force.noise_std: 10.0, sensors.r_ft.torque.noise_std: 1.0}
      ft_noise_3pct:                  # 3 % full scale
        {sensors.l_ft.force.noise_std: 30.0, sensors.l_ft.torque.noise_std: 3.0,
         sensors.r_ft.force.noise_std: 30.0, sensors.r_ft.torque.noise_std: 3.0}
      ft_bias_pos:                    # +20 N, +2 N m on every axis, both sensors
        {sensors.l_ft.force.bias: 20.0, sensors.l_ft.torque.bias: 2.0,
         sensors.r_ft.force.bias: 20.0, sensors.r_ft.torque.bias: 2.0}
      ft_bias_neg:
        {sensors.l_ft.force.bias: -20.0, sensors.l_ft.torque.bias: -2.0,
         sensors.r_ft.force.bias: -20.0, sensors.r_ft.torque.bias: -2.0}
      ft_bias_split:                  # left +20 N, +2 N m; right -20 N, -2 N m
        {sensors.l_ft.force.bias: 20.0, sensors.l_ft.torque.bias: 2.0,
         sensors.r_ft.force.bias: -20.0, sensors.r_ft.torque.bias: -2.0}
      ft_spikes:                      # 1000 N single-sample spikes, 1/s + one at 4.6 s
        {sensors.l_ft.force.spike_magnitude: 1000.0, sensors.l_ft.force.spike_rate: 1.0,
         sensors.l_ft.force.spike_times: [4.6],
         sensors.r_ft.force.spike_magnitude: 1000.0, sensors.r_ft.force.spike_rate: 1.0,
         sensors.r_ft.force.spike_times: [4.6]}
      ft_spikes_z:                    # the same on the vertical component only
        {sensors.l_ft.force.spike_magnitude: 1000.0, sensors.l_ft.force.spike_rate: 1.0,
         sensors.l_ft.force.spike_times: [4.6], sensors.l_ft.force.spike_axis: 2,
         sensors.r_ft.force.spike_magnitude: 1000.0, sensors.r_ft.force.spike_rate: 1.0,
         sensors.r_ft.force.spike_times: [4.6], sensors.r_ft.force.spike_axis: 2}
      # one sensor reports NaN (or repeats its last sample) for 50 ms from 4.6 s
      l_ft_dropout_nan: {sensors.l_ft.dropout: [{start: 4.6, duration: 0.05, mode: nan}]}
      l_ft_dropout_stale: {sensors.l_ft.dropout: [{start: 4.6, duration: 0.05, mode: stale}]}
      r_ft_dropout_nan: {sensors.r_ft.dropout: [{start: 4.6, duration: 0.05, mode: nan}]}
      r_ft_dropout_stale: {sensors.r_ft.dropout: [{start: 4.6, duration: 0.05, mode: stale}]}
      imu_dropout_nan: {sensors.imu.dropout: [{start: 4.6, duration: 0.05, mode: nan}]}
      imu_dropout_stale: {sensors.imu.dropout: [{start: 4.6, duration: 0.05, mode: stale}]}
      encoders_dropout_nan: {sensors.encoders.dropout: [{start: 4.6, duration: 0.05, mode: nan}]}
      encoders_dropout_stale:
        {sensors.encoders.dropout: [{start: 4.6, duration: 0.05, mode: stale}]}
      imu_noise:                      # sigma 0.01 rad, 0.05 rad/s, 0.2 m/s^2
        {sensors.imu.orientation.noise_std: 0.01, sensors.imu.angular_velocity.noise_std: 0.05,
         sensors.imu.linear_acceleration.noise_std: 0.2}
      imu_bias:                       # 1 deg roll and pitch, 0.01 rad/s, 0.1 m/s^2
        {sensors.imu.orientation.bias: [0.017453292519943295, 0.017453292519943295, 0.0],
         sensors.imu.angular_velocity.bias: 0.01, sensors.imu.linear_acceleration.bias: 0.1}
      latency_1: {sim.command_delay: 1}   # commands applied 1 control period late
      latency_2: {sim.command_delay: 2}
plants:
  sim.backend: [builtin, mujoco]
metrics: [fall_time_s, max_torso_tilt_deg, peak_contact_force_N.l_sole, peak_contact_force_N.r_sole, safety.latched_time_s]
