# ../shared/worlds/real/uwb_lab.yaml: crop x -3.20..11.80, y -7.20..7.80 m (scripts/make_test_worlds.py)
name: uwb_lab_crop15
map: uwb_lab_crop15.yaml
wall_height: 2.8
starts: auto
features: {mode: auto, seed: 7, doors: 6, extinguishers: 2, distractors: 2}
