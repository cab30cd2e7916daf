# MPPI docking controller, profile `paper`: the published controller (arXiv 2501.09668,
# Table I) as its public code reads it. For comparison runs; the default is berth_mppi.yaml.
berth_mppi:
  ros__parameters:
    profile: paper
    mppi:
      samples: 500
      horizon: 30
      dt: 0.1
      iterations: 1
      threads: 1
      seed: 1
      lambda: 0.1
      adaptive_lambda: false
      noise_std: [2.449489743, 2.449489743, 2.449489743, 2.449489743]  # covariance 6 I
      noise_min_scale: 1.0
      control_cost_gamma: 0.0
      nominal_samples: 0
      zero_samples: 0
      thrust_rate_limit: 0.0
      smoothing:
        enabled: false
    supervisor:
      max_estimate_age: 1.0
      search_yaw_rate: 0.15
      latch_radius: 0.5
      latch_heading: 3.14159265
    critics:
      dock_goal: {weight: 1.0, only_after_entry: false, huber_delta: 0.0, axis_weight: 0.0}
      velocity: {back_weight: 0.08, lateral_weight: 1.0, rotation_weight: 10.0, max_speed_weight: 5.0,
                 hinge: false, max_speed: 0.3, max_speed_near: 0.3}
      dock_heading: {weight: 3.0, distance_threshold: 0.5}
      dock_orientation: {weight: 1.0, distance_threshold: 0.5}
      clearance: {weight: 2.0, critical_distance: 0.25, warning_distance: 0.5, collision_weight: 0.0,
                  wall_half_thickness: 0.0}
      entrance: {weight: 3.0}
      terminal: {enabled: false}
