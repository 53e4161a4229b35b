image: malaga_campus_crop20.png
resolution: 0.0800
origin: [12.4000, -12.0000, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
