# ../shared/worlds/real/malaga_campus.yaml: crop x 12.40..32.40, y -12.00..8.00 m (scripts/make_test_worlds.py)
name: malaga_campus_crop20
map: malaga_campus_crop20.yaml
wall_height: 2.8
starts: auto
features: {mode: auto, seed: 7, doors: 6, extinguishers: 2, distractors: 2}
