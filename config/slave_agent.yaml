# slave_agent defaults (doc/allocation.md). Loaded into the node's private namespace.
# robot_name: (default: the namespace, e.g. slave1)
coordinator_ns: /team1        # the team's responder
master: master1               # whose task lists this slave executes and to whom it reports
team: []                      # the master's slaves in priority order (set by the launch file)
masters: [master1, master2]   # robots a slave always gives way to
distributed_variant: distributed   # distributed (Alg. 5.3) | distributed_v1 (weak, 7.1.2)
map_frame: map
# base_frame: <robot_name>/base_link
initial_pose: [0.0, 0.0, 0.0] # odom origin in the map frame, used only without map -> base_link tf and without initialpose
frame_pose_topic: slam/frame_pose  # ekf_slam's pose per fused landmark frame: the scanning pose ("" = rosi_capture's tf pose)
face_landmark: true           # turn on the spot to face a known door / extinguisher 2.5-7 m away before a scan (RoSi features for the EKF)
face_timeout: 15.0            # s (sim) at most spent turning
face_task_heading: false      # turn to the task's heading (the master's view plan) before a scan; before face_landmark
scan_pose_wait: 3.0           # s (sim) a RoSi result waits for its EKF pose before it is sent with the tf pose
sensor_range: 3.0             # m, CheckCoordination / eq. 4.4
grid_wait: 3.0                # s to wait for the OG map after the task list
peer_wait: 1.0                # s to wait for the other slaves' positions before allocating
scan_duration: 0.0            # s, 0 = RoSi default
scan_timeout: 60.0            # s (sim) to wait for rosi/scan_done before scanning again (3 attempts)
task_timeout: 300.0           # s (sim time) to reach a place before giving it up
replan_after: 3.0             # s blocked before replanning around the other robots
scan_if_blocked_within: 2.0   # m: blocked this close to a place (a robot parked on it, a dead robot), the slave scans from where it stands
goal_search: 1.0              # m around a place searched for a reachable cell (attempt k: k x goal_search)
max_task_attempts: 3          # failed attempts (no path, navigation timeout, scan failure) before a task is handed to a live peer / reported failed
retry_interval: 30.0          # s (sim) before a failed task is tried again without a map update (retries come after the other tasks)
robot_avoid_radius: 0.9       # m blocked around other robots when replanning (their body r 0.40 + front box 0.25 + margin)
robot_radius: 0.65            # m, inflation: body r 0.40 + corner cut of the follower (lookahead / 2 sqrt 2 = 0.14) + 0.1
                              # (0.40 let the slaves plan through 0.9 m doorways of willow, but their follower then hit
                              # the door frames ~800 times a run: the follower must get better before the body alone)
footprint_clear_radius: 0.5    # m around the slave kept free when it plans: its own body (r 0.40 + a cell), which the masters' lasers put into the grid they send, is no obstacle for it
comfort_clearance: 0.9        # m: less clearance costs more (keeps paths off walls and corners where there is room)
clearance_cost: 3.0           #    the follower cuts corners by up to lookahead / 2 sqrt 2)
unknown_traversable: false    # let paths cross unknown cells of the master's grid
control_rate: 10.0            # Hz
status_rate: 2.0              # Hz
position_period: 1.0          # s between actual-position messages (ID 0) to team and master
max_linear: 0.4               # m/s
max_angular: 1.0              # rad/s
lookahead: 0.4                # m
goal_tolerance: 0.25          # m
obstacle_stop: 0.60           # m from base_link, laser return in front: the body disc (r 0.40, 0.05 ahead) reaches 0.45 and
                              # another robot's disc lies 0.05 beyond its visible box: at 0.50 two slaves touched unstopped
robot_stop: 1.0               # m, higher-priority robot ahead
front_half_width: 0.25        # m, half width of the stop box in front (< robot_avoid_radius - 0.40, so a detour passes)
wall_half_width: 0.0          # m: front box half width for returns that are no known robot's (0.40 = the body: door jambs stop
                              # it; robots keep front_half_width); 0 = front_half_width for all. Off: with robot_radius 0.65 the
                              # paths keep off the jambs; it goes with robot_radius 0.45 (doc/exploration.md, session 11)
body_radius: 0.0              # m: the body disc the follower keeps off the laser returns (URDF: 0.40); 0 = the front box only (0.40: README Status)
body_offset: 0.05             # m: its centre ahead of base_link
obstacle_memory: 0.0          # s the follower keeps laser returns within 1.2 m (a jamb beside the body is out of the laser view); 0 = the latest scan only
replan_laser_range: 2.0       # m: a replan around what blocks the slave treats its laser returns this near as obstacles (a slave
                              # of the other team, whose position it is not sent; clutter the grid lacks); 0 = the grid only
pass_offset: 0.6              # m: that replan finds no way and something stands within 1.2 m ahead (two slaves head-on in a
                              # corridor): the next 3 m of the path shifted this far to the right (keep right); 0 = off
back_off_time: 2.0            # s reversing at 0.1 m/s when stuck at an obstacle
stuck_time: 6.0               # s (sim) without progress while driving before backing off and replanning
resend_interval: 1.0          # s, negotiation re-send of unacknowledged reservations
quiet_time: 2.0               # s of silence before unowned tasks are claimed
idle_handover: true           # hand a spare task to an idle peer (4.3.3; distributed strategy only)
handover_slack: 4.0           # m: only if the idle peer gets there no later than we would + this
down_grace: 5.0               # wall s a peer must stay down (TeamStatus) before its tasks are taken over
