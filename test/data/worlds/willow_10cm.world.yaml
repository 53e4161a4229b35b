# ../shared/worlds/real/willow.yaml: resampled to 0.100 m (scripts/make_test_worlds.py)
name: willow_10cm
map: willow_10cm.yaml
wall_height: 2.8
starts: auto
features: {mode: auto, seed: 7, doors: 20, extinguishers: 4, distractors: 2}
