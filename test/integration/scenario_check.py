#!/usr/bin/env python3
"""rostest node: waits for the scenario monitor's summary.json and checks it against bounds.

Params (private): summary (path), timeout (wall s), min_coverage, max_model_error,
require_all_tasks (bool), max_lost (int), lost_per_task (int: max_lost grows by that per task of
the run), min_tasks (int), files (outputs that must exist).
Robustness runs (scenario_kill.py killed a node mid-run):
  expect_killed (bool)   the kill happened (/scenario_kill/killed set)
  expect_down (list)     robots the coordinators declared down at the end (summary robots_down)
  master_tasks (dict)    owner master -> minimum number of its tasks; all of them scanned
  expect_busy (dict)     {robot: state}: the kill happened because its conditions held (not at
                         scenario_kill's deadline), with that robot in that state on a task
  killed_slave (string)  the task that slave ("auto": /scenario_kill/robot) was on when
                         killed (/scenario_kill/task, of killed_task_master) was scanned by
                         another slave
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
        if rospy.has_param("~min_reachable_coverage"):  # the evaluator's figure (doc/eval.md)
            self.assertGreaterEqual(s["reachable_coverage"], float(rospy.get_param("~min_reachable_coverage")))
        if rospy.has_param("~min_wall_completeness"):
            self.assertGreaterEqual(s["wall_completeness"], float(rospy.get_param("~min_wall_completeness")))
        if rospy.get_param("~require_all_tasks", True):
            self.assertEqual(s["tasks_done"], s["tasks_total"])
            self.assertEqual(s.get("tasks_failed", 0), 0, "tasks failed for good")
            self.assertGreaterEqual(s["tasks_total"], int(rospy.get_param("~min_tasks", 1)))
        max_lost = int(rospy.get_param("~max_lost", 0)) + \
            int(rospy.get_param("~lost_per_task", 0)) * int(s.get("tasks_total", 0))
        self.assertLessEqual(s["protocol"]["lost"], max_lost, "protocol: more messages lost than "
                             "were in flight to the dead robot")
        max_err = float(rospy.get_param("~max_model_error", 0.05))
        if s["tasks_total"] > 0:
            self.assertGreater(s["fused_points"], 0)
            self.assertLessEqual(s["model_error_mean_m"], max_err)
        if rospy.get_param("~expect_killed", False):
            self.assertTrue(rospy.has_param("/scenario_kill/killed"), "the kill did not happen")
            rospy.loginfo("scenario_check: %s was killed at %.1f s sim",
                          rospy.get_param("/scenario_kill/killed"),
                          rospy.get_param("/scenario_kill/killed_at"))
        for robot, state in rospy.get_param("~expect_busy", {}).items():
            self.assertTrue(rospy.get_param("/scenario_kill/conditions_held", False),
                            "the kill happened at the deadline, not with %s %s" % (robot, state))
            self.assertEqual(rospy.get_param("/scenario_kill/busy_robot", ""), robot,
                             "%s was not the busy robot at the kill" % robot)
            self.assertEqual(rospy.get_param("/scenario_kill/busy_state", ""), state,
                             "%s was not %s at the kill" % (robot, state))
            self.assertGreater(int(rospy.get_param("/scenario_kill/task", 0)), 0,
                               "%s was on no task at the kill" % robot)
        for r in rospy.get_param("~expect_down", []):
            self.assertIn(r, s.get("robots_down", []), "%s not declared down" % r)
        for m, n in rospy.get_param("~master_tasks", {}).items():
            per = s["tasks_per_master"].get(m, {"total": 0, "done": 0})
            self.assertGreaterEqual(per["total"], int(n), "%s recorded too few tasks" % m)
            self.assertEqual(per["done"], per["total"], "tasks of %s not all scanned" % m)
        victim = rospy.get_param("~killed_slave", "")
        if victim == "auto":
            victim = rospy.get_param("/scenario_kill/robot", "")
            self.assertTrue(victim, "no robot was killed")
        if victim:
            task = int(rospy.get_param("/scenario_kill/task", 0))
            owner = rospy.get_param("~killed_task_master", "master1")
            self.assertGreater(task, 0, "%s was not on a task when killed" % victim)
            by = [t["slave"] for t in s["tasks_scanned"] if t["master"] == owner and t["id"] == task]
            self.assertEqual(len(by), 1, "task %d of %s (left by %s) not scanned" % (task, owner, victim))
            self.assertNotEqual(by[0], victim, "task %d scanned by the killed %s" % (task, victim))
        for f in rospy.get_param("~files", []):
            full = os.path.join(os.path.dirname(path), f)
            self.assertTrue(os.path.exists(full), "missing output " + full)


if __name__ == "__main__":
    rospy.init_node("scenario_check")
    rostest.rosrun("coop_mapping", "scenario_check", ScenarioCheck, sys.argv)
