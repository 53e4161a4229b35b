# rosi_sim defaults (RoSi II, thesis 6.5.1; doc/sim.md). Loaded into the node's private namespace.
world: corridor_30x10
map_anchor_robot: master1
cone_deg: 100.0            # scanning cone (180 optional)
resolution_deg: 0.25       # 401 points per line
line_rate: 20.0            # lines per second
line_duration: 0.02        # t_s: time the LMS200 needs for one line (s)
rotation_speed: 0.5235987755982988   # RG = pi/6 rad/s: half a turn in 6 s
scan_angle: 3.141592653589793        # rotation per range image (half a turn)
start_angle: 0.0           # beta of the first line
max_range: 80.0
range_sigma: 0.01          # RoSi depth error (+-2 cm)
range_systematic_max: 0.015
range_resolution: 0.01
publish_scanner_tf: true   # <ns>/rosi -> <ns>/rosi_scanner (skip rosi_rotation_joint in robot_description)
camera_width: 1280         # Sony DFW-SX900 (Table B.2)
camera_height: 960
camera_focal_length: 1100.0
seed: 1
other_robots: []
