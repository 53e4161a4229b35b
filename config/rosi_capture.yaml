# rosi_capture defaults (thesis 6.5, 5.3.2). Frames default to "<ns>/rosi", "<ns>/base_link"
# and "map"; mounts come from the slave URDF (~urdf_file or robot_description).
scan_time: 6.0          # s, used when a scan request has duration 0 (half a turn at 30 deg/s)
line_rate: 20.0         # Hz, lines expected = floor(duration * line_rate)
timeout_margin: 2.0     # s beyond the scan duration before a scan counts as partial
points_per_line: 401    # 100 deg at 0.25 deg; other lengths are rejected
min_range: 0.05         # m
max_range: 0.0          # m, 0 = each line's range_max (max-range returns are dropped)
range_sigma: 0.005      # m, LMS200 statistical error (feature covariance)
publish_mesh: true
ply_dir: ""             # write <ns>_scan_<id>.ply here when set
wait_for_camera: true    # refuse scans until the RoSi camera is connected (texture, features)
detect_master: true
detected_robot: ""      # RobotPoseDetection.robot (the beacons do not tell which master)
texture:
  zbuffer_cell: 8
  depth_tolerance: 0.05
  depth_tolerance_factor: 0.03
triangulation:
  jump_base: 0.05       # m
  jump_factor: 0.10     # per metre of range
features:
  min_region_pixels: 150
  min_distance: 2.0     # m (6.5.2)
  max_distance: 8.0
  min_points: 15
  reject_border_regions: true
  classes:              # Alg. 6.4 prior knowledge; landmark_class = LandmarkObservation.CLASS_*
    - {name: door, landmark_class: 1, hue: 220.0, hue_tolerance: 25.0, min_saturation: 0.35,
       min_value: 0.15, width: 1.0, height: 2.0, width_tolerance: 0.25, height_tolerance: 0.35,
       ratio_threshold: 0.85}
    - {name: extinguisher, landmark_class: 2, hue: 0.0, hue_tolerance: 15.0, min_saturation: 0.45,
       min_value: 0.15, width: 0.15, height: 0.40, width_tolerance: 0.08, height_tolerance: 0.12,
       ratio_threshold: 0.85}
beacons:
  intensity_threshold: 0.9   # remission; rosi_sim beacons 0.98, door knobs 0.8
  cluster_radius: 0.08
  max_range: 10.0
