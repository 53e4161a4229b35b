#!/usr/bin/env python3
"""rostest node: waits for the scenario monitor's summary.json and checks it against bounds.

Params (private): summary (path), timeout (wall s), min_coverage, max_model_error,
require_all_tasks (bool), max_lost (int), min_tasks (int).
"""
import json
import os
import sys
import time
import unittest

import rospy
import rostest


class ScenarioCheck(unittest.TestCase):
    def test_summary(self):
        path = rospy.get_param("~summary")
        timeout = float(rospy.get_param("~timeout", 600.0))
        start = time.time()
        deadline = start + timeout

        def fresh():  # a summary of an earlier run in the same out_dir does not count
            return os.path.exists(path) and os.path.getmtime(path) >= start - 1.0

        while not fresh() and time.time() < deadline and not rospy.is_shutdown():
            time.sleep(1.0)
        self.assertTrue(fresh(), "no summary.json after %.0f s: %s" % (timeout, path))
        time.sleep(1.0)  # the monitor writes the file in one go; let it finish
        with open(path) as f:
            s = json.load(f)
        rospy.loginfo("scenario summary: %s", json.dumps(s, sort_keys=True))
        self.assertTrue(s.get("completed"), "run incomplete: %s" % s.get("reason"))
        self.assertGreaterEqual(s["coverage_ratio"], float(rospy.get_param("~min_coverage", 0.95)))
        if rospy.get_param("~require_all_tasks", True):
            self.assertEqual(s["tasks_done"], s["tasks_total"])
            self.assertGreaterEqual(s["tasks_total"], int(rospy.get_param("~min_tasks", 1)))
        self.assertLessEqual(s["protocol"]["lost"], int(rospy.get_param("~max_lost", 0)))
        max_err = float(rospy.get_param("~max_model_error", 0.05))
        if s["tasks_total"] > 0:
            self.assertGreater(s["fused_points"], 0)
            self.assertLessEqual(s["model_error_mean_m"], max_err)
        for f in rospy.get_param("~files", []):
            full = os.path.join(os.path.dirname(path), f)
            self.assertTrue(os.path.exists(full), "missing output " + full)


if __name__ == "__main__":
    rospy.init_node("scenario_check")
    rostest.rosrun("coop_mapping", "scenario_check", ScenarioCheck, sys.argv)
