#!/usr/bin/env python3
"""Scenario robustness (issue 10): kills one node of a running scenario mid-run.

The victim is shut down (rosnode kill, as a crash of the robot's brain: its body stays where it
stood) once the run is far enough for the kill to matter, so that the test asserts something:

  ~node          node to kill, e.g. /master2/master_explorer or /slave2/slave_agent
  ~min_sim_time  sim time (s; the sim clock starts at 0) before the kill (default 30)
  ~wait_master   if set: wait until that master's task_list holds >= ~min_tasks tasks
                 (so the failed master leaves recorded tasks for the others)
  ~wait_busy     robot or list of robots: wait until one's status is in ~busy_states
                 (default [NAVIGATING]) with a current task (a slave killed on its way to a task leaves it
                 unfinished); "{robot}" in ~node is replaced by that robot's name
  ~delay         sim s to wait after the conditions hold (default 5)
  ~deadline      sim time (s) at which it kills anyway (default 600)

It sets the parameters /scenario_kill/killed (node name), /scenario_kill/killed_at (sim time),
/scenario_kill/task (the task ~wait_busy was on, 0 if none), /scenario_kill/conditions_held
(false: killed at ~deadline), /scenario_kill/busy_robot and /scenario_kill/busy_state (the
watched robot that was busy and its last state before the kill, "" if none), read by
scenario_check.py.
"""
import time

import rosnode
import rospy

from coop_mapping.msg import RobotStatus, TaskList


class Killer(object):
    def __init__(self):
        self.node = rospy.get_param("~node")
        self.min_sim = float(rospy.get_param("~min_sim_time", 30.0))
        self.wait_master = rospy.get_param("~wait_master", "")
        self.min_tasks = int(rospy.get_param("~min_tasks", 1))
        wb = rospy.get_param("~wait_busy", [])
        self.wait_busy = [wb] if isinstance(wb, str) and wb else list(wb)
        names = rospy.get_param("~busy_states", ["NAVIGATING"])
        self.busy_states = [getattr(RobotStatus, "STATE_" + n) for n in names]
        self.state_names = dict((getattr(RobotStatus, a), a[len("STATE_"):])
                                for a in dir(RobotStatus) if a.startswith("STATE_"))
        self.delay = float(rospy.get_param("~delay", 5.0))
        self.deadline = float(rospy.get_param("~deadline", 600.0))
        self.tasks = 0
        self.busy = False
        self.current = 0
        self.robot = ""
        self.state = ""
        self.frozen = False
        self.subs = []
        if self.wait_master:
            self.subs.append(rospy.Subscriber("/%s/task_list" % self.wait_master, TaskList,
                                              self.on_tasks, queue_size=5))
        for r in self.wait_busy:
            self.subs.append(rospy.Subscriber("/%s/status" % r, RobotStatus, self.on_status,
                                              queue_size=10))

    def on_tasks(self, m):
        self.tasks = max(self.tasks, len(m.tasks))

    def on_status(self, m):
        # on its way to a task (NAVIGATING): killed now, the task stays unfinished (a scan in
        # progress might still be sent before the kill lands)
        busy = m.state in self.busy_states and m.current_task != 0
        if self.frozen and m.robot == self.robot:
            self.state = self.state_names.get(m.state, str(m.state))  # its state at the kill
        if self.frozen or (self.robot and self.robot != m.robot):
            return  # the victim and its task are chosen once the conditions hold
        self.busy = busy
        self.current = m.current_task if busy else 0
        self.robot = m.robot if busy else ""
        self.state = self.state_names.get(m.state, "") if busy else ""

    def ready(self):
        if self.wait_master and self.tasks < self.min_tasks:
            return False
        if self.wait_busy and not self.busy:
            return False
        return True

    def run(self):
        while not rospy.is_shutdown() and rospy.Time.now().is_zero():
            time.sleep(0.1)  # waiting for /clock
        ready_at = None
        while not rospy.is_shutdown():
            t = rospy.Time.now().to_sec()  # sim_clock starts at 0
            if ready_at is None and t >= self.min_sim and self.ready():
                ready_at = t
                self.frozen = True
                rospy.loginfo("scenario_kill: conditions hold at %.1f s sim (tasks %d, busy %s); "
                              "killing %s in %.1f s sim", t, self.tasks, self.busy, self.node,
                              self.delay)
            if (ready_at is not None and t >= ready_at + self.delay) or t >= self.deadline:
                if ready_at is None:
                    rospy.logwarn("scenario_kill: deadline %.0f s sim reached before the "
                                  "conditions held", self.deadline)
                node = self.node.replace("{robot}", self.robot or
                                         (self.wait_busy[0] if self.wait_busy else ""))
                ok, bad = rosnode.kill_nodes([node])
                rospy.logwarn("scenario_kill: killed %s at %.1f s sim, on task %d (%s)", node, t,
                              self.current, "ok" if ok else "FAILED: %s" % bad)
                if ok:
                    rospy.set_param("/scenario_kill/killed", node)
                    rospy.set_param("/scenario_kill/robot", node.strip("/").split("/")[0])
                    rospy.set_param("/scenario_kill/killed_at", t)
                    # the task the killed robot was on (0: none / not watched)
                    rospy.set_param("/scenario_kill/task", int(self.current))
                    rospy.set_param("/scenario_kill/conditions_held", ready_at is not None)
                    rospy.set_param("/scenario_kill/busy_robot", self.robot)
                    rospy.set_param("/scenario_kill/busy_state", self.state)
                return
            time.sleep(0.2)


if __name__ == "__main__":
    rospy.init_node("scenario_kill")
    Killer().run()
    rospy.spin()
