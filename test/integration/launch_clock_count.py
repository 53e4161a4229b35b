#!/usr/bin/env python3
"""rostest: the number of /clock subscribers sim_clock waits for is right in every scenario
launch.

two_masters.launch and single_master.launch set /sim_clock/wait_for_subscribers by a formula
kept by hand next to the robots' launch files (every roscpp / rospy node of a run, sim_clock
included, subscribes /clock under use_sim_time). Too low, the clock starts before some nodes
listen and their first messages are lost; too high, the clock never starts. This loads each
launch file with roslaunch's own loader for many argument combinations and checks the formula
against the nodes the launch really starts (+ extra_clock_subscribers).

With nodelets:=true the run's C++ nodes are nodelets of one manager: the manager subscribes
/clock once, each nodelet's loader is kept off it (remapped), and sim_clock waits instead for
~wait_nodelets loaded nodelets, which must equal the loaders the launch starts.
"""
import itertools
import os
import sys
import unittest

import roslaunch.config
import roslaunch.xmlloader
import rospkg
import rospy
import rostest


def load(launch, args):
    cfg = roslaunch.config.ROSLaunchConfig()
    roslaunch.xmlloader.XmlLoader().load(launch, cfg, argv=[os.path.basename(launch)] + args,
                                         verbose=False)
    return cfg


class LaunchClockCount(unittest.TestCase):
    def setUp(self):
        self.launch_dir = os.path.join(rospkg.RosPack().get_path("coop_mapping"), "launch")

    def check(self, name, team_arg, team_sizes):
        launch = os.path.join(self.launch_dir, name)
        checked = 0
        for n, perception, loc, (record, extra), nodelets in itertools.product(
                team_sizes, ("true", "false"), (None, "true", "false"),
                (("false", 0), ("true", 2)), ("false", "true")):
            args = ["%s:=%d" % (team_arg, n), "perception:=" + perception,
                    "record:=" + record, "extra_clock_subscribers:=%d" % extra,
                    "nodelets:=" + nodelets]
            if loc is not None:
                args.append("slave_localization:=" + loc)
            cfg = load(launch, args)
            waited = int(cfg.params["/sim_clock/wait_for_subscribers"].value)
            loaders = [nd for nd in cfg.nodes
                       if nd.package == "nodelet" and nd.args.split()[:1] == ["load"]]
            on_clock = [nd for nd in cfg.nodes if nd not in loaders]
            self.assertEqual(waited, len(on_clock) + extra,
                             "%s %s: sim_clock waits for %d /clock subscribers, the launch "
                             "starts %d nodes on /clock (+%d extra): %s" %
                             (name, " ".join(args), waited, len(on_clock), extra,
                              sorted(nd.namespace + nd.name for nd in on_clock)))
            if nodelets == "true":
                self.assertTrue(loaders, "%s %s: no nodelet loaders" % (name, " ".join(args)))
                self.assertEqual(int(cfg.params["/sim_clock/wait_nodelets"].value), len(loaders),
                                 "%s %s: sim_clock waits for a different number of nodelets "
                                 "than the launch loads" % (name, " ".join(args)))
                self.assertEqual(cfg.params["/sim_clock/wait_nodelet_manager"].value,
                                 "/coop_nodelets")
                for nd in loaders:
                    self.assertIn(["/clock", "/nodelet_loader/clock"], [list(r) for r in nd.remap_args],
                                  "%s%s: the loader subscribes /clock" % (nd.namespace, nd.name))
                    self.assertEqual(nd.args.split()[2], "/coop_nodelets")
            else:
                self.assertFalse(loaders)
                self.assertNotIn("/sim_clock/wait_nodelets", cfg.params)
            checked += 1
        self.assertEqual(checked, len(team_sizes) * 2 * 3 * 2 * 2)

    def test_two_masters(self):
        self.check("two_masters.launch", "slaves_per_master", (0, 1, 4))

    def test_single_master(self):
        self.check("single_master.launch", "slaves", (0, 2))

    def test_the_formula_fails_when_a_node_is_added(self):
        # the check itself can fail: a robot's launch with one more node than the formula knows
        cfg = load(os.path.join(self.launch_dir, "two_masters.launch"),
                   ["slaves_per_master:=1", "perception:=false"])
        waited = int(cfg.params["/sim_clock/wait_for_subscribers"].value)
        self.assertNotEqual(waited, len(cfg.nodes) + 1)


if __name__ == "__main__":
    rospy.init_node("launch_clock_count", anonymous=True)
    rostest.rosrun("coop_mapping", "launch_clock_count", LaunchClockCount, sys.argv)
