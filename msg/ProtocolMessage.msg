# One message of the responder protocol (thesis 5.2.2).
# descriptor: Table 5.3 (plus ERROR, our addition for rejected requests).
uint8 REQ_POS_TX=1
uint8 REQ_MAP_TX=2
uint8 STR_POS_TX=3
uint8 STR_MAP_TX=4
uint8 COMP_MAP_TX=5
uint8 ACKNOWLEDGE=6
uint8 VERIFY=7
uint8 R_VERIFY=8
uint8 ERROR=9
# Position data and map data chunks travel with descriptor DATA (the "data" of Fig. 5.5).
uint8 DATA=10

# data_kind tells which ID table id_type refers to.
uint8 KIND_NONE=0
uint8 KIND_POSITION=1
uint8 KIND_MAP=2

# Map IDs, Table 5.1
uint8 MAP_EDGE=0
uint8 MAP_OCCUPANCY_GRID=1
uint8 MAP_FEATURE=2
uint8 MAP_RANGE_IMAGE=3

# Position IDs, Table 5.2
uint8 POS_ACTUAL=0
uint8 POS_MASTER_DESTINATION=1
uint8 POS_SLAVE_DESTINATION=2
uint8 POS_SCANNING=3

uint8 descriptor
# Table 5.4 header: ID type, destination address, data -- plus source, sequence, stamp.
uint8 data_kind
uint8 id_type
string source
string destination
uint64 sequence
time stamp
# Chunking of large maps (STR_MAP_TX ... DATA* ... COMP_MAP_TX).
uint32 chunk_index
uint32 chunk_count
# Serialized payload (ROS serialization of the typed message, e.g. Pose2D, EdgeMap,
# nav_msgs/OccupancyGrid, FeatureMap, ScanResult).
uint8[] payload
# Human-readable reason with descriptor ERROR.
string error
# Added by the protocol issue: incarnation of the source (a restarted robot opens new streams)
# and the lowest sequence of this (source, destination, session) stream the hop sender may
# still send (the receiver skips gaps below it).
uint64 session
uint64 base_sequence
