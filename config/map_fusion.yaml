# map_fusion defaults (thesis 6.5.4 / 7.3). Topics: ScanResult per master (republished slave
# scans) and the masters' occupancy grids.
scan_topics: ["/master1/scan_results", "/master2/scan_results"]
grid_topics: ["/master1/grid", "/master2/grid"]
map_frame: map
# OctoMap leaf (m) and the global cloud's voxel downsampling leaf (m)
octomap_resolution: 0.05
cloud_voxel: 0.02
# fast insertion: end points beyond max_range clear space only (< 0: none); free rays cut to
# their last max_free_range metres (< 0: whole ray); ray-casting threads
octomap_max_range: -1.0
octomap_max_free_range: -1.0
octomap_threads: 2
# scan registration against the global cloud before insertion (beyond the thesis)
registration: true
registration_method: gicp          # gicp | point_to_plane | point_to_point
registration_coarse_voxel: 0.16
registration_fine_voxel: 0.08
registration_coarse_max_correspondence: 0.5
registration_fine_max_correspondence: 0.15
registration_coarse_max_iterations: 20
registration_fine_max_iterations: 30
registration_max_translation: 0.5  # m, bound on the sensor-pose change
registration_max_rotation: 0.2     # rad
registration_min_overlap: 0.2
registration_min_observability: 0.01  # smallest eigenvalue of mean n n^T (corridor guard)
registration_min_improvement: 0.2     # the correction must cut the mean truncated squared distance by 20 % (a scan placed right keeps its pose)
# per-scan meshes: range images (organized clouds, or dense clouds with ScanResult.image_mask,
# as rosi_capture sends) by the scan-order triangulation of Fig. 6.28, an edge only where the
# ranges differ by <= mesh_jump_base + mesh_jump_factor * range (m, per m)
build_mesh: true
mesh_jump_base: 0.05
mesh_jump_factor: 0.10
# dense clouds without their image layout are meshed by greedy projection on this leaf (m;
# <= 0: no mesh for them), edges up to mesh_max_edge (m)
mesh_max_edge: 0.3
mesh_voxel: 0.05
min_points: 10
# outputs
publish_period: 2.0
markers_cut_ceiling: true
mesh_marker_max_triangles: 200000
ceiling_cut_height: 2.2
export_prefix: global
out_dir: /tmp/coop_mapping_fusion
save_on_shutdown: false
# optional ground truth (map_server YAML of the world) for model_error_mean_m
truth_map: ""
wall_height: 3.0
floor_z: 0.0
