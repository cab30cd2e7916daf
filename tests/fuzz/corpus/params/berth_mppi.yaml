# MPPI docking controller, profile `berth` (the default). What differs from the paper and why:
# docs/controller.md. Keys not given here take the profile defaults (run a component with --help).
berth_mppi:
  ros__parameters:
    profile: berth
    mppi:
      samples: 2048
      horizon: 64
      dt: 0.1
      iterations: 1
      threads: 2
      seed: 1
      lambda: 1.0
      adaptive_lambda: true
      target_ess_fraction: 0.05
      noise_std: [2.0, 2.0, 2.0, 2.0]
      noise_min_scale: 0.15
      noise_scale_distance: 1.5
      control_cost_gamma: 0.05
      nominal_samples: 1
      zero_samples: 1
      thrust_rate_limit: 30.0
      smoothing: {enabled: true, window: 9, order: 2}
      visualization_samples: 16
    supervisor:
      max_estimate_age: 30.0        # s; the dock is static and tracked in the world frame: keep driving to it while hidden (going around from behind)
      search_yaw_rate: 0.15
      latch_radius: 0.5
      latch_heading: 0.35
      explore: true                 # one wall in view: look around its nearer end
      disturbance_observer: true    # estimate current/wind from odometry, roll it out (integral action)
      observer_time_constant: 1.0   # s
    critics:
      dock_goal: {weight: 3.0, only_after_entry: true, huber_delta: 0.1, axis_weight: 10.0}
      velocity: {back_weight: 0.5, lateral_weight: 1.0, rotation_weight: 5.0, max_speed_weight: 200.0,
                 hinge: true, max_speed: 0.4, max_speed_near: 0.05, far_distance: 5.0, near_distance: 0.3}
      dock_heading: {weight: 10.0, ramp_far: 3.0, ramp_near: 1.0}
      dock_orientation: {weight: 30.0}
      clearance: {weight: 30.0, safe_distance: 0.4, contact_distance: 0.05, collision_weight: 1000.0,
                  wall_half_thickness: 0.05}
      entrance: {weight: 3.0, inflation: 1.2, approach_offset: 0.4, lateral_penalty: 2.0}
      terminal: {enabled: true, position_weight: 200.0, heading_weight: 200.0, velocity_weight: 500.0,
                 yaw_rate_weight: 200.0, path_weight: 20.0, inflation: 1.2}
