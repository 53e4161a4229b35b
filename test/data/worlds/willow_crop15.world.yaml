# ../shared/worlds/real/willow.yaml: crop x 12.50..27.50, y 0.00..15.00 m (scripts/make_test_worlds.py)
name: willow_crop15
map: willow_crop15.yaml
wall_height: 2.8
starts: auto
features: {mode: auto, seed: 7, doors: 6, extinguishers: 2, distractors: 2}
