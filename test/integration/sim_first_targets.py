#!/usr/bin/env python3
"""rostest node (issue 17): the first exploration targets of a perception-off ROS run agree
with those of coop_sim's robots model on the same world and starts.

Waits until every master in ~robots published its first plan (master_explorer's latched
`plan` topic, nav_msgs/Path: the path of a new target, ending at the target, map frame), then
runs `coop_sim --model robots` on ~world with ~strategy (the first targets only:
--max-time ~sim_time) and asserts that each master's first target lies within ~tolerance (m)
of the simulator's (its robots[].first_target map_x / map_y, the same map frame: master1's
start pose). The same start times too: the ROS masters start their sweeps when their first
scan and pose are in (about 1.2 s sim after the clock, up to a control period apart); the
sweep start of each (its first `status` in state SWEEPING) is the simulator's
--start-delays. ~latency (sim s per message, coop_sim --latency): in the ROS runs a master's
first plan comes 0.2-0.6 s after its sweep without the peer's sweep edge map (the first
plans' region counts show it: 3 and 2 regions, the peer's regions not among them), so the
simulator delivers later than that too (1 s); the acknowledgements do not matter here (the
two first targets are further apart than coordination_range).

Tolerance: ~tolerance (0.5 m) when the first plans saw the same number of frontier regions
(the status detail "N regions" vs coop_sim's candidates): the target is a frontier cell of
the region, which moves by a few 0.1 m cells with the last scans of the sweep (measured
0.10-0.28 m). Otherwise the grids after the sweep differ (a scan inserted late or dropped
under load) and the choice may be another region: the ROS target must then be one of
coop_sim's candidate regions within ~other_grid_tolerance (1.0 m; measured 0.41 m).
Params (private): robots (list), world, strategy, tolerance, other_grid_tolerance, latency,
sim_time (sim s), timeout (wall s).
"""
import json
import math
import re
import subprocess
import time
import unittest

import roslib.packages
import rospy
import rostest
from coop_mapping.msg import RobotStatus
from nav_msgs.msg import Path


class SimFirstTargets(unittest.TestCase):
    def test_first_targets(self):
        robots = rospy.get_param("~robots", ["master1", "master2"])
        world = rospy.get_param("~world", "lab_20x20")
        strategy = rospy.get_param("~strategy", "frontier")
        tolerance = float(rospy.get_param("~tolerance", 0.5))
        other_grid_tolerance = float(rospy.get_param("~other_grid_tolerance", 1.0))
        latency = float(rospy.get_param("~latency", 1.0))
        timeout = float(rospy.get_param("~timeout", 240.0))
        firsts = {}

        def on_plan(msg, robot):
            if robot not in firsts and msg.poses:
                p = msg.poses[-1].pose.position
                firsts[robot] = (p.x, p.y, msg.header.stamp.to_sec())

        sweeps, regions = {}, {}

        def on_status(msg, robot):
            if robot not in sweeps and msg.state == RobotStatus.STATE_SWEEPING:
                sweeps[robot] = msg.header.stamp.to_sec()
            m = re.search(r"^target \(.*, (\d+) regions", msg.detail)
            if robot not in regions and msg.state == RobotStatus.STATE_NAVIGATING and m:
                regions[robot] = int(m.group(1))  # of the first plan

        subs = [rospy.Subscriber("/%s/plan" % r, Path, on_plan, callback_args=r) for r in robots]
        subs += [rospy.Subscriber("/%s/status" % r, RobotStatus, on_status, callback_args=r)
                 for r in robots]
        deadline = time.time() + timeout
        while len(firsts) < len(robots) and time.time() < deadline and not rospy.is_shutdown():
            time.sleep(0.2)
        for s in subs:
            s.unregister()
        self.assertEqual(sorted(firsts), sorted(robots),
                         "no first plan of %s after %.0f s wall"
                         % ([r for r in robots if r not in firsts], timeout))
        self.assertEqual(sorted(sweeps), sorted(robots), "no sweep start of every master seen")
        binary = roslib.packages.find_node("coop_mapping", "coop_sim")
        self.assertTrue(binary, "coop_sim binary not found (build coop_sim_cli)")
        cmd = [binary[0], "--model", "robots", "--world", world, "--master-strategy", strategy,
               "--masters", str(len(robots)), "--starts", "world",
               "--max-time", str(float(rospy.get_param("~sim_time", 30.0))),
               "--start-delays", ",".join("%.2f" % sweeps[r] for r in robots),
               "--latency", str(latency)]
        rospy.loginfo("sweep starts %s; %s", sweeps, " ".join(cmd))
        run = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             timeout=600)
        self.assertEqual(run.returncode, 0, "coop_sim failed: %s" % run.stderr.strip())
        sim = {r["name"]: r for r in json.loads(run.stdout)["robots"]}
        for robot in robots:
            self.assertIn("first_target", sim.get(robot, {}), "coop_sim: no first target of " + robot)
            st = sim[robot]["first_target"]
            ros = firsts[robot]
            d = math.hypot(ros[0] - st["map_x"], ros[1] - st["map_y"])
            rospy.loginfo("%s first target: ROS (%.2f, %.2f) at %.1f s, coop_sim (%.2f, %.2f) at "
                          "%.1f s: %.2f m apart", robot, ros[0], ros[1], ros[2], st["map_x"],
                          st["map_y"], st["t_s"], d)
            print("%s first target: ROS (%.2f, %.2f) at %.1f s, coop_sim (%.2f, %.2f) at %.1f s: "
                  "%.2f m apart" % (robot, ros[0], ros[1], ros[2], st["map_x"], st["map_y"],
                                    st["t_s"], d))
            candidates = st.get("candidates_map", [])
            if regions.get(robot) == len(candidates):
                # the same frontier regions after the sweep: the same choice
                self.assertLessEqual(d, tolerance, "%s: first targets %.2f m apart (ROS %s, "
                                     "coop_sim %s)" % (robot, d, ros[:2], (st["map_x"], st["map_y"])))
            else:
                # The sweeps' grids differ (a ROS scan inserted late or dropped under load, a
                # peer's edge map in before the plan or not): another set of regions, hence
                # possibly another choice; the ROS target is still one of the sim's regions.
                near = min(math.hypot(ros[0] - c[0], ros[1] - c[1]) for c in candidates)
                rospy.logwarn("%s: %s regions in ROS, %d in coop_sim: ROS target %.2f m from the "
                              "nearest coop_sim region", robot, regions.get(robot),
                              len(candidates), near)
                self.assertLessEqual(near, other_grid_tolerance, "%s: ROS first target %s is none "
                                     "of coop_sim's "
                                     "regions %s" % (robot, ros[:2], candidates))


if __name__ == "__main__":
    rospy.init_node("sim_first_targets")
    rostest.rosrun("coop_mapping", "sim_first_targets", SimFirstTargets)
