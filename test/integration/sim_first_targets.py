#!/usr/bin/env python3
"""rostest node (issue 17): the first exploration targets of a perception-off ROS run agree
with those of coop_sim's robots model on the same world and starts.

Waits until every master in ~robots published its first plan (master_explorer's latched
`plan` topic, nav_msgs/Path: the path of a new target, ending at the target, map frame), then
runs `coop_sim --model robots` on ~world with ~strategy (the first targets only:
--max-time ~sim_time) and asserts that each master's first target lies within ~tolerance (m)
of the simulator's (its robots[].first_target map_x / map_y, the same map frame: master1's
start pose). Params (private): robots (list), world, strategy, tolerance, sim_time (sim s),
timeout (wall s).
"""
import json
import math
import subprocess
import time
import unittest

import roslib.packages
import rospy
import rostest
from nav_msgs.msg import Path


class SimFirstTargets(unittest.TestCase):
    def test_first_targets(self):
        robots = rospy.get_param("~robots", ["master1", "master2"])
        world = rospy.get_param("~world", "lab_20x20")
        strategy = rospy.get_param("~strategy", "frontier")
        tolerance = float(rospy.get_param("~tolerance", 1.0))
        timeout = float(rospy.get_param("~timeout", 240.0))
        firsts = {}

        def on_plan(msg, robot):
            if robot not in firsts and msg.poses:
                p = msg.poses[-1].pose.position
                firsts[robot] = (p.x, p.y, msg.header.stamp.to_sec())

        subs = [rospy.Subscriber("/%s/plan" % r, Path, on_plan, callback_args=r) for r in robots]
        deadline = time.time() + timeout
        while len(firsts) < len(robots) and time.time() < deadline and not rospy.is_shutdown():
            time.sleep(0.2)
        for s in subs:
            s.unregister()
        self.assertEqual(sorted(firsts), sorted(robots),
                         "no first plan of %s after %.0f s wall"
                         % ([r for r in robots if r not in firsts], timeout))
        binary = roslib.packages.find_node("coop_mapping", "coop_sim")
        self.assertTrue(binary, "coop_sim binary not found (build coop_sim_cli)")
        cmd = [binary[0], "--model", "robots", "--world", world, "--master-strategy", strategy,
               "--masters", str(len(robots)), "--starts", "world",
               "--max-time", str(float(rospy.get_param("~sim_time", 30.0)))]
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
            self.assertLessEqual(d, tolerance, "%s: first targets %.2f m apart (ROS %s, coop_sim %s)"
                                 % (robot, d, ros[:2], (st["map_x"], st["map_y"])))


if __name__ == "__main__":
    rospy.init_node("sim_first_targets")
    rostest.rosrun("coop_mapping", "sim_first_targets", SimFirstTargets)
