# sim_clock defaults: the single simulated time source (/clock).
real_time_factor: 20.0   # simulated seconds per wall second
step: 0.01               # simulated seconds per /clock message (every node receives each one:
                         # with many nodes, 0.02 halves the load; keep <= the fastest timer period)
start_time: 1.0          # first /clock value (s)
duration: 0.0            # stop publishing after this many simulated seconds (0 = never)
# Lock-step (adaptive real-time factor; off when empty): topics of the nodes that must keep up,
# e.g. the robots' cmd_vel. The clock holds while a topic heard within heartbeat_timeout wall s
# has been silent for more than max_lag sim s, so real_time_factor becomes a maximum.
# An entry may be "topic:max_lag"; max_lag must exceed the topic's period plus one step.
# heartbeat_topics: [/master1/cmd_vel, ...]   (two_masters.launch sets it with lock_step)
max_lag: 0.45            # sim s (below odete_sim's cmd_timeout 0.5: no stale-command stop)
heartbeat_timeout: 0.5   # wall s: a topic silent this long (node quiet, down or killed) is ignored
