# lab_20x20 with the masters in different rooms (test/integration/sim_first_targets.test): master1
# at lab_20x20's start, master2 in the upper right room, out of each other's sight.
name: lab_20x20_apart
map: ../../../config/worlds/lab_20x20.yaml
wall_height: 3.00
starts:
  master1: [2.000, 2.000, 0.0000]
  master2: [16.000, 17.000, 3.1416]
  slave1: [3.500, 2.000, 0.0000]
  slave2: [3.500, 3.500, 0.0000]
landmarks:
  - {type: door, position: [3.000, 0.200], yaw: 1.5708}
  - {type: door, position: [10.000, 0.200], yaw: 1.5708}
  - {type: door, position: [17.000, 0.200], yaw: 1.5708}
  - {type: door, position: [5.000, 19.800], yaw: -1.5708}
  - {type: door, position: [15.000, 19.800], yaw: -1.5708}
  - {type: door, position: [0.200, 8.000], yaw: 0.0000}
  - {type: door, position: [0.200, 15.000], yaw: 0.0000}
  - {type: door, position: [19.800, 6.000], yaw: 3.1416}
  - {type: door, position: [19.800, 14.000], yaw: 3.1416}
  - {type: extinguisher, position: [19.695, 10.000], yaw: 3.1416, radius: 0.0750, height: 0.4000, z: 0.8000}
  - {type: extinguisher, position: [0.305, 3.000], yaw: 0.0000, radius: 0.0750, height: 0.4000, z: 0.8000}
  - {type: bin, position: [18.500, 1.500], radius: 0.2000, height: 0.6000}
  - {type: panel, position: [8.000, 19.800], yaw: -1.5708, width: 0.5000, height: 0.3500, z: 1.0000}
