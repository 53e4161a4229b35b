image: willow_10cm_rot30.png
resolution: 0.1000
origin: [-7.9250, -11.4250, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
