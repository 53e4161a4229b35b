# coordinator (thesis 5.2.2 responder), one per master team; loaded into the node's private
# namespace by launch/coordinator.launch. Protocol timeouts are wall-clock seconds.
# robots: registered members; only they may send (set per team by the launch file).
robots: [master1, slave1, slave2]
# linked responder of the other master team ("" = none) and its members known in advance
# (the rest is learned from its R_VERIFY answers)
peer_ns: ""
peer_robots: []
verify_period: 0.5      # VERIFY every registered robot this often
down_timeout: 3.0       # silent this long -> declared down (team_status)
message_ttl: 30.0       # a message whose destination stays down this long is given up (reported)
reply_timeout: 0.2      # no STR_*/ACKNOWLEDGE within this -> rescheduled as the newest request
backoff_max: 2.0        # cap of the exponential backoff of rescheduled requests
queue_bound: 1000       # messages held per destination; beyond: ERROR "queue full"
window: 256             # handshakes in flight per destination
chunk_bytes: 262144     # map data chunk size (DATA frames between STR_MAP_TX and COMP_MAP_TX)
max_message_bytes: 33554432
client_queue_bound: 20000   # read by CoordinatorClient: messages a robot holds locally
status_period: 0.5      # team_status republished this often (and on every change)
metrics_period: 1.0
log_period: 10.0        # metrics line in the log at most this often
tick_period: 0.01
