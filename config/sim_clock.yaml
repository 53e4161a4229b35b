# sim_clock defaults: the single simulated time source (/clock).
real_time_factor: 20.0   # simulated seconds per wall second
step: 0.01               # simulated seconds per /clock message (every node receives each one:
                         # with many nodes, 0.02 halves the load; keep <= the fastest timer period)
start_time: 1.0          # first /clock value (s)
duration: 0.0            # stop publishing after this many simulated seconds (0 = never)
