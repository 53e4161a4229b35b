string robot
bool up
time last_seen
