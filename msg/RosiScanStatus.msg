# Outcome of one RoSi scan of rosi_capture (published on rosi/scan_status, latched): a complete
# scan is also published on rosi/points, rosi/scan_done...; a partial or failed one only here.
Header header
uint32 task_id
uint32 scan_id
bool complete
uint32 lines_received
uint32 lines_expected
uint32 lines_rejected
uint32 points
uint32 features
string message
