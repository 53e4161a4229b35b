# What a master sends its slaves (thesis Fig. 5.3): task list + FB map + OG map.
Header header
TaskList task_list
FeatureMap feature_map
nav_msgs/OccupancyGrid grid
