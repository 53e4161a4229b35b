image: uwb_lab_crop15.png
resolution: 0.0400
origin: [-3.2000, -7.2000, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
