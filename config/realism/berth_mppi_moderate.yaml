# What a team knows of its own boat, for berth_sim's `realism.preset=moderate` (docs/realism.md): the
# values it measures on the bench, not the per-episode errors. run_docking.sh --realism moderate (and so
# monte_carlo.sh) loads this after config/berth_mppi.yaml; docs/controller.md, "Robustness".
berth_mppi:
  ros__parameters:
    sync:
      scan_period: 0.1              # the preset's LiDARs scan at 10 Hz: wait for every scan's detection
    latency:
      odometry_delay: 0.1            # s, the navigation solution's delivery delay
      command_latency: 0.1           # s, command -> the drives act
    filter:
      enabled: true                 # complementary filter of the noisy odometry pose
    supervisor:
      observer_feedforward: true    # the change of each disturbance estimate into the warm start
      observer_time_constant: 0.15  # s: follows gusts
    compensation:
      deadband: 0.1                 # N, the drives' dead-band (measured on the bench)
    model:
      thrusters:                    # the drives' lag as identified (berth_identify), slower than the default 0.05 s
        t0: {time_constant: 0.1}
        t1: {time_constant: 0.1}
        t2: {time_constant: 0.1}
        t3: {time_constant: 0.1}
