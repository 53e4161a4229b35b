# stereo_features defaults (doc/features.md). Loaded into the node's private namespace;
# the values equal features::FeatureConfig::defaults().
segmentation: region_growing     # region_growing (6.2, thesis' choice) | mean_shift (6.3)
meanshift_spatial_radius: 8.0    # px
meanshift_colour_radius: 16.0    # L*u*v* units
# base_frame: master1/base_link  # default "<namespace>/base_link"
# urdf_file: .../odete2_master.urdf   # camera mount fallback when tf has none
queue_size: 5
sync_slop: 0.01                  # s between left and right stamps
# Stage 1-2: pre-processing, region growing (Alg. 6.1), reflections, post-processing
canny_low: 40.0
canny_high: 120.0
grow_epsilon: 40.0               # HSV step between neighbouring pixels (hue in degrees)
min_region_pixels: 60
merge_gap: 3                     # px
reflection_gradient: 30.0        # grey levels per px
reflection_margin: 0.25
# Stage 3: feature detection
frame_search: 6.0                # px beyond the region border searched for frame lines
frame_lines: coverage            # coverage | hough (border lines by a Hough transform, 7.2 comparison)
frame_min_coverage: 0.6
frame_outer_min_step: 4.0        # grey levels: the frame's outer edge against the wall
cylinder_min_score: 0.7
# Stage 4: classification (Fig. 6.15b)
epipolar_tolerance: 3.0          # px
min_pixel_ratio: 0.6
min_visible_fraction: 0.75       # "three quarters visible in both images"
min_range: 0.5                   # m
max_range: 12.0
visibility_reference_range: 2.0  # vis_j = min(1, 2 m / range) * visible fraction (eq. 4.3)
# Point features (6.4.3): Sojka corners of the doors' upper corners
detect_corners: true
corner_roi: 14                   # half size of the search window (px)
disparity_sigma: 0.3             # px, for the 3D covariance and the width test
pixel_sigma: 0.3                 # px
sojka_radius: 5
sojka_min_gradient: 20.0
sojka_min_apparency: 40.0
sojka_min_angle_dev: 0.35        # rad
# Prior knowledge (6.4.1): HSV on OpenCV's scale (h 0-180, s and v 0-255)
classes:
  door:          {h: 108, s: 200, v: 150, tol_h: 12, tol_s: 90, tol_v: 125,
                  width: 1.0, height: 2.0, size_tolerance: 0.2, min_fill_ratio: 0.8,
                  needs_frame: true, needs_knob: false, needs_cylinder: false,
                  recess_depth: 0.04}   # leaf behind the wall face: DOOR_CORNER = the leaf's corner
  extinguisher:  {h: 0, s: 200, v: 150, tol_h: 10, tol_s: 90, tol_v: 125,
                  width: 0.15, height: 0.40, size_tolerance: 0.25, min_fill_ratio: 0.6,
                  needs_frame: false, needs_knob: false, needs_cylinder: true}
# Visual robot detector (5.3.1, Alg. 5.1); cube positions from ~slave_urdf_file
detect_robots: true
robot_label: slave               # the cubes do not say which slave it is
robot_detector:
  axle_colour: {h: 60, s: 220, v: 170, tol_h: 14, tol_s: 90, tol_v: 130}
  head_colour: {h: 27, s: 230, v: 190, tol_h: 8, tol_s: 80, tol_v: 120}
  min_range: 2.5
  max_range: 6.5
  min_pixels: 10
