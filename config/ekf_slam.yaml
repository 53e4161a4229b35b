# ekf_slam defaults (doc/slam.md). Loaded into the node's private namespace.
mode: slam                 # slam | localization (known map: ~map_file or ~map_topic, no augmentation)
# robot: (default: the namespace, e.g. master1); frames default to <robot>/odom, <robot>/base_link
map_frame: map
# urdf: (default config/urdf/odete2_<master|slave>.urdf); sensor mounts and wheel distance D
# sensor_frame: (default <robot>/stereo_left_optical) for landmark frames without frame_id
start_pose: [0.0, 0.0, 0.0]    # robot start in the map frame (master1: the origin, thesis 5.1)
start_sigma: [0.0, 0.0, 0.0]   # A.12: P = 0 at the start of the map
map_file: ""               # YAML map to start from (slam) or to localize against (localization)
map_topic: ""              # localization: coop_mapping/FeatureMap topic of the master's map
output_dir: "."            # save_map with an empty path writes <output_dir>/<robot>_feature_map.yaml
# Process noise (eq. A.6-A.8): wheel speed noise per wheel, per odometry step (m/s)
sigma_v: 0.02
# wheel_distance: (default from the URDF wheel joints, 0.50 m on Odete2)
# Measurement noise (eq. A.19) when an observation carries no covariance
sigma_range: 0.03          # m
sigma_bearing: 0.005       # rad
sigma_elevation: 0.005     # rad
min_sigma_bearing: 0.0     # rad: floor of every observation's bearing noise (masters: 0.02, robot_master.launch)
min_range: 0.05
max_range: 30.0
# Data association (chi-square, 3 dof)
gate_chi2: 11.345          # 99 %: nearest neighbour must be inside
new_landmark_chi2: 21.108  # 99.99 %: farther than this from every landmark -> new landmark
ambiguity_margin: 4.0      # 2nd best - best below this (both in the gate) -> ambiguous, rejected
id_outlier_chi2: 25.902    # observation with a landmark_id refused beyond this
# Landmarks that keep failing to be re-observed
max_misses: 6              # consecutive frames in view without a match -> deleted (0 = never)
keep_after_observations: 8 # ... unless observed this often
visible_range: 6.0         # "in view" for the miss count
visible_bearing: 0.45
visible_elevation: 0.35
obs_max_delay: 0.3         # s: odometry lag so late landmark frames are fused at their own time
map_publish_rate: 1.0      # Hz: feature_map (+ markers) when it changed
publish_tf: true           # map -> <robot>/odom
