# odete_sim defaults (doc/sim.md). Loaded into the node's private namespace.
world: corridor_30x10        # built-in name or path of a world / map_server YAML
map_anchor_robot: master1    # the map frame is this robot's start pose (thesis 5.1)
# robot: (default: the namespace, e.g. master1); robot_type: master | slave (from the name)
# start_pose: [x, y, theta]  # world (floor-plan) coordinates; default from the world file
publish_map_to_odom: false   # ekf_slam publishes map -> odom; true = the TRUE static map -> odom
publish_initial_pose: false  # latched initialpose (PoseWithCovarianceStamped): the start pose in map, for ekf_slam
publish_tf: true             # odom -> base_link
odom_rate: 50.0              # Hz (sim time): drive integration + odom + tf
ground_truth_rate: 20.0      # Hz: ground_truth/pose (the other drivers use it for scans/collisions)
cmd_timeout: 0.5             # s without cmd_vel -> stop
max_speed: 1.2               # m/s (thesis 3.3.1)
max_angular_speed: 1.5       # rad/s
wheel_sigma: 0.02            # sigma_v of eq. A.8 (m/s per wheel per odometry step)
seed: 1                      # all noise is seeded: seed * 7919 + robot index
# SICK LMS200 (Table B.3)
scan_rate: 10.0              # Hz
scan_fov_deg: 180.0
scan_resolution_deg: 0.5     # 1, 0.5 or 0.25
scan_max_range: 80.0
scan_sigma: 0.005            # statistical error (1 sigma)
scan_systematic_max: 0.015   # systematic offset drawn once per scanner in +-15 mm
scan_range_resolution: 0.01  # 10 mm output resolution
other_robots: []             # names of the robots this one can see / collide with
# Bumblebee stereo pair (Table B.1); masters only (needs stereo_*_optical in the URDF)
stereo_enabled: true
stereo_rate: 2.0             # Hz (sim time), rendered only when subscribed; 0 = on request only
image_width: 640
image_height: 480
focal_length: 500.0          # px (rectified; camera_info P right has Tx = -f B)
illumination: day            # day | night
brightness: 1.0
image_noise: 2.0             # grey levels (night x3)
