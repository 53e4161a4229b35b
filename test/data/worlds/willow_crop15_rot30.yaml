image: willow_crop15_rot30.png
resolution: 0.0500
origin: [9.7500, -2.7500, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
