# Perception (LiDAR dock detector + tracker). Every key is declared in
# components/perception/src/config.cpp with its range; `berth_detect --help` lists them all.
berth_perception:
  ros__parameters:
    detector:
      max_range: 40.0            # m, returns beyond are dropped (the paper's code)
      mount: [0.0, 0.0, 0.0]     # LiDAR pose in base_link [x m, y m, yaw rad]
      dbscan:
        eps: 0.5                 # m
        min_points: 10           # neighbours incl. the point itself
        search: grid             # grid (exact, fast) | kdtree (PCL, reference)
      min_cluster_points: 20
      reference_resolution_deg: 0.1  # the point counts here are for 0.1 deg rays; sparser scans scale them down
      max_dock_extent: 8.0       # m, longer clusters (a quay wall) are not the dock
      merge_gap: 1.5             # m, clusters this close are also tried as one dock
      gmm:
        max_iterations: 15
        tolerance: 0.001
        max_points: 80
      ransac:
        threshold: 0.25          # m
        max_iterations: 200
      line_loss_scale: 0.1       # m, Huber
      line_max_points: 40
      parallel_tolerance_deg: 10.0
      width_tolerance: 0.6       # m
      fit_gate: 0.5              # m
      inlier_threshold: 0.25     # m
      max_fit_points: 300
      min_wall_points: 15
      min_wall_extent: 0.8       # m
      free_space_margin: 0.5     # m
      min_quality: 0.3
      footprint:
        length: 1.5              # m
        beam: 1.0                # m
      seed: 1
    template:
      side_length: 4.0           # m
      half_width: 1.75           # m, axis to side-wall centre line
      back_offset: 2.0           # m, centre to back-wall centre line
      wall_thickness: 0.1        # m
      entry_distance: 2.0        # m
      loss_scale: 0.15           # m, Cauchy
      max_iterations: 10
      min_sigma_xy: 0.01         # m
      min_sigma_theta_deg: 0.17
    tracker:
      process_noise_xy: 0.01     # m/sqrt(s)
      process_noise_theta_deg: 0.11
      gate_chi2: 16.27           # 3 dof, 99.9 %
      reinit_after_rejections: 5
      reinit_min_s: 3.0          # s the consistent rejections must span (a multipath jump is shorter)
      min_quality: 0.3
