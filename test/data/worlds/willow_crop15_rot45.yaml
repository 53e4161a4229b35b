image: willow_crop15_rot45.png
resolution: 0.0500
origin: [9.3750, -3.1250, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
