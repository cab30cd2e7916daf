# Parameters of berth_sim (ROS 2 parameter-file layout). Every key is optional: a missing key
# keeps its default; an unknown key, a wrong type or an out-of-range value stops start-up with
# exit code 2. `berth_sim --help` lists every declared parameter with its default and range.
berth_sim:
  ros__parameters:
    seed: 1                      # seed of every random draw (LiDAR noise, odometry noise, disturbances)
    physics:
      dt: 0.01                   # s, RK4 step of the vessel model
    control:
      period: 0.1                # s, the controller answers each control step
    odom:
      rate_hz: 50.0
    vessel:                      # the paper code's quarter-scale Roboat
      m11: 12.0
      m22: 24.0
      m33: 1.5
      d11: 6.0
      d22: 8.0
      d33: 1.35
      length: 1.5
      beam: 1.0
    world:
      file: paper                # paper | clutter | marina (config/worlds/NAME.yaml) or a world file's path (docs/worlds.md)
    lidar:
      num_rays: 3600
      range_max: 50.0
      rate_hz: 5.0
      noise_sigma: 0.1
    disturbance:
      preset: none               # none | current | wind | waves | current_wind
    episode:
      position_tolerance: 0.10   # m
      heading_tolerance_deg: 2.0
      speed_tolerance: 0.02      # m/s
      yaw_rate_tolerance: 0.02   # rad/s
      hold_time: 10.0            # s the tolerances must hold continuously
      max_time: 180.0            # s
    lockstep:
      timeout_s: 2.0             # wall-clock wait for an answer before a missed deadline
      require_perception: true
    realtime:
      watchdog_s: 0.5
