# master_explorer defaults (doc/exploration.md). Loaded into the node's private namespace.
# robot: master1                # default: the node's namespace
# map_frame: map                # base_frame / odom_frame default to <robot>/base_link, <robot>/odom
localization: tf                # tf: map -> base_link (ekf_slam or the sim); odom: odometry + start_pose
# start_pose: [0.0, 0.0, 0.0]   # map pose of the odom origin (localization: odom)
coordinator_ns: /team1
use_coordinator: true
peers: []                       # the other master(s), e.g. [master2]
slaves: []                      # this master's slaves, e.g. [slave1, slave2]
# peer_slaves: {master2: [slave3, slave4]}   # taken over when the peer is declared down (3.2)
slave_strategy: distributed     # distributed (Alg. 5.3 on the slaves) | centralized (Alg. 5.2 here)

# occupancy grid (4.2.1, Table 4.1)
resolution: 0.10                # Table 4.1 has 0.20 m; 0.10 m keeps 0.9 m doorways open for the 0.8 m body
size_x: 40.0                    # metres, centred on the map origin unless origin_x/origin_y given: the first
size_y: 40.0                    # extent (grow: true) or the fixed size (grow: false)
grow: true                      # the grid grows as the map grows (whole growth_chunk per side, at most max_size)
growth_chunk: 20.0
max_size: 600.0                 # metres per side (600 m at 0.2 m: 36 MB)
prior: 0.5
max_insert_range: 8.0           # LMS200 returns beyond this are used as free space up to it

# robot (frontier minimum size, obstacle inflation of eq. 4.1)
robot_radius: 0.40              # Odete2 collision cylinder r = 0.40 m (URDF): blocked closer than this - half a cell
comfort_clearance: 0.8          # m: cells with less clearance cost more (paths keep to the middle where there is room)
clearance_cost: 3.0             # extra step cost at the hard limit (0 = the thesis' plain wave, eq. 4.1)
robot_width: 0.80

# prospects (eq. 4.2-4.7)
selection: prospect             # prospect (eq. 4.5/4.7) | nearest (Yamauchi) | burgard
a: 1.0
b: 1.0
normalize_distance: true
use_localizability: true        # needs feature_map; without it E^l is neutral (1)
visibility_range: 6.0
no_feature_cost: 10.0
l_min: 0.0
use_coordination: true
coordination_range: 4.0         # sensor range around another robot's target (E^cor = 0)
burgard_beta: 1.0

# master strategy (5.4)
strategy: frontier              # frontier | subareas | dynamic
subareas: 4
t_task: 10.0
area: []                        # [min_x, min_y, max_x, max_y] in the map frame; [] = grid bounds

# general approach (Fig. 4.6)
sweep_speed: 0.8                # rad/s for the 360 deg sweep
sweep_angle: 6.2832
stereo_captures: 4              # stereo/capture calls per sweep (if the service exists)
max_linear: 0.3
max_angular: 1.0
lookahead: 0.6
goal_tolerance: 0.3
obstacle_stop: 0.55             # from base_link: the body reaches 0.40 m
front_half_width: 0.40
robot_stop: 1.0
body_radius: 0.0                # m: the body disc the follower keeps off the laser returns (URDF: 0.40); 0 = the front box only (0.40: README Status)
body_offset: 0.05               # m: its centre ahead of base_link
obstacle_memory: 0.0            # s the follower keeps laser returns within 1.2 m (a jamb beside the body is out of the laser view); 0 = the latest scan only (3 s cost time in coop_sim --model robots)
narrow_clearance: 0.0           # m: a laser return this close to the body centre is a narrow place (a doorway): pursuit
narrow_lookahead: 0.25          #   point narrow_lookahead ahead, at most narrow_speed, for narrow_hold m driven after the
narrow_speed: 0.15              #   last such return (the jamb beside the body is out of the laser view); 0 = off
narrow_hold: 0.8                #   OFF for the master: 0.65 slowed it near the other robots at the start, where the slaves
                                #   take their first scans, and its body went into them (willow crop: model error 5.6 / 7.2 cm
                                #   mean, p95 0.44 m, against 2.3 cm off); README Status
path_centre_shift: 0.1          # m a path point may move sideways off the walls where its clearance < comfort_clearance
                                # (the cell path ran 10 cm off the middle of 1.0 m doors); 0 = the cell centres
park_radius: 15.0               # m of path: a master that is done drives to the widest spot this near and parks (makes
                                # room for the slaves; not the middle of a corridor); 0 = it stops where it is
park_keep_away: 3.0             # m the parking place keeps from every robot it knows of and from its open scan places
                                # (parked beside a scanning slave, its body was in the range image)
navigation_timeout_factor: 3.0
blocked_timeout: 15.0
max_blocked_replans: 4        # replans of one target (within 2 m) whose path hit a new obstacle before it is blacklisted
no_go_radius: 0.25              # m: blocked 15 s by a wall (Occupied, no robot near), the planner keeps paths this far from
                                # the point 0.45 m ahead until the blacklist is forgiven (a gap the body cannot pass); 0 = off
stuck_timeout: 20.0             # no 0.3 m of progress for this long: back up, count a failure
max_failures: 2                 # a target that failed twice is blacklisted
blacklist_radius: 0.6
wait_period: 3.0
early_arrival_radius: 0.6
position_period: 2.0            # actual position (ID 0) to the peers
ack_refresh: 15.0               # re-send the acknowledgement (ID 1) of the held target this often
reservation_timeout: 60.0       # a peer's reservation without refresh expires after this
edge_map_period: 4.0            # edge map of the latest scan while driving (keeps the responder queue short)
task_spacing: 3.0               # minimum distance between two places to 3D-scan (view_planning: false only)

# scan places for the slaves (view planning, exploration/view_planner.h, doc/exploration.md)
view_planning: false            # true: scan places for wall coverage while exploring (make demo; issue 19); false: a task where the master stops for a sweep (task_spacing apart)
view_period: 5.0                # s (sim) between two plans; tasks go out while the exploration goes on
view_min_step: 2                # first plan once the master is in this exploration step (the slaves do not start
                                # driving while every robot still stands in the start area)
view_range: 7.0                 # m, RoSi range used for planning (LMS200 8 m minus a margin)
view_min_new_cells: 25          # a new scan must add this many uncovered wall cells (25 x 0.2 m = 5 m of wall: a scan costs a slave ~1 min)
view_min_new_fraction: 0.0      # ... and this fraction of all wall cells
view_min_new_cells_exploring: 60 # while we explore, a place whose cone looks into Unknown space (> view_unsettled_fraction
view_unsettled_fraction: 0.1    # of its rays end in Unknown cells) must add this many: its walls are not known yet
                                # (coop_sim computer_center_60x20, model_eval --scan-poses: wall completeness 0.77 -> 0.85)
view_max_scans: 40              # tasks of this master at most (20 spent the cap on the first-mapped half of the building)
view_min_clearance: 0.65        # m from a place to every obstacle (slave_agent robot_radius: the slaves get there)
view_reach_clearance: -1.0      # m: places reachable through cells this far from obstacles (the slaves' robot_radius;
                                # < 0 = view_min_clearance). 0.45 with slave robot_radius 0.45 scanned the rooms behind
                                # 1 m doors (coop_sim cc 0.91), but the slaves then wedged in uwb_lab's doorways
view_candidate_spacing: 0.8     # m between candidate places
view_headings: 16               # headings tried per place
view_half_cone: 0.8727          # rad, RoSi cone half angle (100 deg, thesis 6.5.1)
view_max_incidence: 1.309       # rad (75 deg) between the line of sight and the wall normal
view_min_height_fraction: 0.75  # of the wall band view_wall_z_min..view_wall_z_max inside the cone
view_sensor_height: 0.95        # m, RoSi centre above the floor (odete2_slave.urdf)
view_landmark_bonus: 20.0       # gain (wall cells) for facing a mapped landmark no scan faces yet
view_robot_body_radius: 0.6     # m: Occupied cells this close to a robot (its body) are not walls to scan
grid_wall_period: 0.5           # wall s: the grid (1 Hz sim, ~0.4 MB) goes out at most this often (20-40x real time)
control_gap: 1.0                # sim s between two control ticks above which the gap (the node did not run while
                                # the clock went on) is not counted towards the stuck / blocked / nav / sweep timeouts
trail_clear_radius: 0.45        # m: Occupied cells this close to a robot's reported path (not its body now) are freed
                                # (ghosts of moving robots; also our own path after a peer's edge map); 0 = off
driver_max_step: 0.2            # s of motion the driver integrates per odometry message at most (odete_sim: 0.2):
                                # the stuck / navigation timeouts count this driven time, not the clock's
blacklist_retries: 2            # when no region is left but targets are blacklisted, forget the blacklist (this often per run)
plan_robot_free_radius: 0.0      # m: when planning, Occupied cells this close to a known robot (peers, our slaves) are free:
                                # a slave scanning in a doorway is no wall (coop_sim willow: masters "done" at 160 / 317 s,
                                # coverage 0.34, without it); the body is 0.40 m, a wall beside it >= 0.5 m away. OFF: 0.5 in
                                # the ROS bench demo (before pathBlocked ignored the freed cells) livelocked master2 ("path
                                # blocked by a new obstacle" at once after each plan) to the 3600 s timeout; not re-measured
