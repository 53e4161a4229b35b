#!/usr/bin/env python3
"""rostest node: sim_clock's lock-step (~heartbeat_topics). While this node answers every
/clock message on /lockstep_hb the clock runs at its real-time factor; once it goes silent the
clock holds within ~max_lag sim s; after ~heartbeat_timeout wall s of silence the topic is
ignored and the clock runs again."""
import threading
import time
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header


class LockStep(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.clock = None
        self.answer = True
        self.pub = rospy.Publisher("/lockstep_hb", Header, queue_size=10)
        rospy.Subscriber("/clock", Clock, self.on_clock, queue_size=10)

    def on_clock(self, msg):
        with self.lock:
            self.clock = msg.clock.to_sec()
            answer = self.answer
        if answer:
            self.pub.publish(Header())

    def now(self):
        with self.lock:
            return self.clock

    def test_holds_and_resumes(self):
        deadline = time.time() + 30.0
        while self.now() is None or self.now() < 2.0:
            self.assertLess(time.time(), deadline, "no /clock")
            time.sleep(0.05)
        # keeping up: 2 wall s at 20x (a loaded machine may give less, never a hold)
        t0 = self.now()
        time.sleep(2.0)
        ran = self.now() - t0
        self.assertGreater(ran, 8.0, "the clock held although the heartbeat kept up (%.2f sim s)" % ran)
        # silent: within max_lag (0.3) + two steps (0.1) the clock stops
        with self.lock:
            self.answer = False
        t1 = self.now()
        time.sleep(0.6)  # < heartbeat_timeout 1.5 wall s
        held = self.now() - t1
        self.assertLess(held, 0.5, "the clock ran %.2f sim s past a silent heartbeat" % held)
        # silent longer than heartbeat_timeout: ignored, the clock runs again
        time.sleep(1.4)
        t2 = self.now()
        time.sleep(1.0)
        resumed = self.now() - t2
        self.assertGreater(resumed, 4.0, "the clock did not resume after heartbeat_timeout (%.2f sim s)" % resumed)


if __name__ == "__main__":
    rospy.init_node("sim_clock_lockstep_test")
    rostest.rosrun("coop_mapping", "sim_clock_lockstep", LockStep)
