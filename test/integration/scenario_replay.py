#!/usr/bin/env python3
"""rostest (issue 10): a recorded run replayed through perception and map fusion gives the same
model.

1. Records the run with record.launch (results:=true) while the slave ~robot takes ~scans
   RoSi scans (rosi_capture's rosi/scan), turning ~turn rad in place between them; the live
   map_fusion (/live) fuses them as they come.
2. Stops the recorder and checks the bag holds every scan.
3. Plays the bag with replay.launch (prefix /replay, clock:=false: the live sim clock runs on)
   into the second map_fusion (/replay), and through a rosi_capture in replay mode that
   assembles the bag's raw RoSi lines, camera images and tf into scans again, into the third
   map_fusion (/perception).
4. Compares the replayed models with the live one: scans fused, fused point count (equal within ~max_count_diff),
   mean nearest-point distance of the replayed cloud to the live one (<= ~max_mean_dist),
   occupied OctoMap voxels (both counts, and the voxel sets: symmetric difference
   <= ~max_voxel_diff of the live set), mesh triangles; the re-assembled scans are byte-equal
   to the live ones (points, texture) with the same scanning poses.
"""
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rosbag
import rospy
import rostest
import sensor_msgs.point_cloud2 as pc2
from geometry_msgs.msg import Twist
from sensor_msgs.msg import PointCloud2
from visualization_msgs.msg import MarkerArray

from coop_mapping.msg import ScanResult
from coop_mapping.srv import SaveMap, StartScan


def wait_for(pred, timeout, step=0.2):
    end = time.time() + timeout
    while time.time() < end and not rospy.is_shutdown():
        if pred():
            return True
        time.sleep(step)
    return pred()


def stop(proc, timeout=30.0):
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    end = time.time() + timeout
    while proc.poll() is None and time.time() < end:
        time.sleep(0.1)
    if proc.poll() is None:
        proc.kill()
        proc.wait()
        return False
    return True


class Model(object):
    """The latest global cloud and occupied voxels one map_fusion published."""

    def __init__(self, ns):
        self.lock = threading.Lock()
        self.cloud = None
        self.voxels = None
        self.subs = [rospy.Subscriber(ns + "/global_cloud", PointCloud2, self.on_cloud, queue_size=2),
                     rospy.Subscriber(ns + "/occupied_voxels", MarkerArray, self.on_voxels,
                                      queue_size=2)]

    def on_cloud(self, m):
        pts = [(p[0], p[1], p[2]) for p in pc2.read_points(m, field_names=("x", "y", "z"),
                                                           skip_nans=True)]
        with self.lock:
            self.cloud = pts

    def on_voxels(self, m):
        keys = set()
        for mk in m.markers:
            s = mk.scale.x
            for p in mk.points:
                keys.add((round(s, 4), int(math.floor(p.x / s)), int(math.floor(p.y / s)),
                          int(math.floor(p.z / s))))
        with self.lock:
            self.voxels = keys


def stats(save_srv, path):
    r = save_srv(path=path)
    if not r.success:
        return None
    with open(os.path.join(path, "fusion_stats.json")) as f:
        return json.load(f)


def mean_nn_distance(a, b, cell=0.05):
    """Mean distance of every point of a to its nearest point of b (grid hash, exact within
    one cell; points farther than a cell count as one cell)."""
    grid = {}
    for p in b:
        grid.setdefault((int(math.floor(p[0] / cell)), int(math.floor(p[1] / cell)),
                         int(math.floor(p[2] / cell))), []).append(p)
    total = 0.0
    for p in a:
        k = (int(math.floor(p[0] / cell)), int(math.floor(p[1] / cell)),
             int(math.floor(p[2] / cell)))
        best = cell
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for q in grid.get((k[0] + dx, k[1] + dy, k[2] + dz), ()):
                        d = math.sqrt((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2)
                        if d < best:
                            best = d
        total += best
    return total / len(a) if a else float("inf")


class ScenarioReplay(unittest.TestCase):
    def test_replay_gives_the_same_model(self):
        robot = rospy.get_param("~robot", "slave1")
        n_scans = int(rospy.get_param("~scans", 2))
        turn = float(rospy.get_param("~turn", 1.6))
        max_count_diff = float(rospy.get_param("~max_count_diff", 0.005))
        max_mean_dist = float(rospy.get_param("~max_mean_dist", 0.002))
        max_voxel_diff = float(rospy.get_param("~max_voxel_diff", 0.005))
        work = tempfile.mkdtemp(prefix="coop_scenario_replay_")
        bag = os.path.join(work, "run.bag")

        done = {}
        scan_sub = rospy.Subscriber("/%s/rosi/scan_done" % robot, ScanResult,
                                    lambda m: done.__setitem__(m.task_id, m), queue_size=10)
        redone = []  # scans rosi_capture assembled again from the bag (replay mode)
        redone_sub = rospy.Subscriber("/perception/%s/rosi/scan_done" % robot, ScanResult,
                                      redone.append, queue_size=10)
        live, replay, percept = Model("/live"), Model("/replay"), Model("/perception")
        cmd = rospy.Publisher("/%s/cmd_vel" % robot, Twist, queue_size=10)
        for s in ("/%s/rosi/scan" % robot, "/live/save", "/replay/save", "/perception/save"):
            rospy.wait_for_service(s, timeout=90.0)
        scan = rospy.ServiceProxy("/%s/rosi/scan" % robot, StartScan)
        live_save = rospy.ServiceProxy("/live/save", SaveMap)
        replay_save = rospy.ServiceProxy("/replay/save", SaveMap)
        percept_save = rospy.ServiceProxy("/perception/save", SaveMap)
        self.assertTrue(wait_for(lambda: not rospy.Time.now().is_zero(), 60.0), "no /clock")

        # 1. Record while the slave scans.
        rec = subprocess.Popen(["roslaunch", "coop_mapping", "record.launch", "bag:=" + bag,
                                "images:=true", "results:=true"])
        try:
            self.assertTrue(wait_for(lambda: os.path.exists(bag + ".active"), 60.0),
                            "record.launch did not open " + bag)
            time.sleep(2.0)  # the recorder subscribes to the topics once it sees them
            for k in range(1, n_scans + 1):
                if k > 1:  # turn in place (cmd_timeout 0.5 s: publish at 10 Hz), then stand
                    t0 = rospy.Time.now()
                    tw = Twist()
                    tw.angular.z = 0.4
                    while (rospy.Time.now() - t0).to_sec() < turn / 0.4 and not rospy.is_shutdown():
                        cmd.publish(tw)
                        time.sleep(0.02)
                    cmd.publish(Twist())
                    t1 = rospy.Time.now()
                    wait_for(lambda: (rospy.Time.now() - t1).to_sec() > 2.0, 30.0)
                accepted = wait_for(lambda: scan(task_id=k, duration=0.0).accepted, 60.0, 1.0)
                self.assertTrue(accepted, "rosi/scan refused task %d" % k)
                self.assertTrue(wait_for(lambda: k in done, 120.0), "no scan result of task %d" % k)
            live_dir = os.path.join(work, "live")
            self.assertTrue(wait_for(lambda: (stats(live_save, live_dir) or {}).get("scans_fused") ==
                                     n_scans, 60.0, 1.0), "live map_fusion did not fuse every scan")
            time.sleep(1.0)
        finally:
            self.assertTrue(stop(rec), "record.launch did not stop")
        self.assertTrue(os.path.exists(bag), "no bag " + bag)

        # 2. The bag holds every scan, as it was published.
        with rosbag.Bag(bag) as b:
            recorded = [m for _, m, _ in b.read_messages(topics=["/%s/rosi/scan_done" % robot])]
            self.assertGreater(b.get_message_count(topic_filters=["/tf"]), 0)
        self.assertEqual(sorted(m.task_id for m in recorded), list(range(1, n_scans + 1)))
        for m in recorded:
            self.assertEqual(m.cloud.data, done[m.task_id].cloud.data)

        # 3. Replay into /replay/map_fusion (the launch ends when the bag is played).
        play = subprocess.Popen(["roslaunch", "coop_mapping", "replay.launch", "bag:=" + bag,
                                 "prefix:=/replay", "clock:=false", "rate:=10.0", "delay:=2.0"])
        finished = wait_for(lambda: play.poll() is not None, 120.0, 0.5)
        stop(play)
        self.assertTrue(finished, "replay.launch did not finish")
        replay_dir = os.path.join(work, "replay")
        self.assertTrue(wait_for(lambda: (stats(replay_save, replay_dir) or {}).get("scans_fused") ==
                                 n_scans, 60.0, 1.0), "replayed map_fusion did not fuse every scan")

        percept_dir = os.path.join(work, "perception")
        self.assertTrue(wait_for(lambda: (stats(percept_save, percept_dir) or {}).get("scans_fused") ==
                                 n_scans, 60.0, 1.0),
                        "map_fusion of the scans re-assembled from the bag did not fuse every scan")

        # 4. The same scans out of perception (replay mode: task id = scan id, in scan order).
        self.assertEqual(len(redone), n_scans)
        for k, m in enumerate(sorted(redone, key=lambda r: r.task_id), start=1):
            l = done[k]
            self.assertEqual(m.cloud.width * m.cloud.height, l.cloud.width * l.cloud.height)
            self.assertEqual(m.cloud.data, l.cloud.data, "re-assembled scan %d differs" % k)
            dp = math.sqrt((m.scan_pose.position.x - l.scan_pose.position.x) ** 2 +
                           (m.scan_pose.position.y - l.scan_pose.position.y) ** 2 +
                           (m.scan_pose.position.z - l.scan_pose.position.z) ** 2)
            self.assertLess(dp, 1e-3, "scan %d: scanning pose %.4f m from the live one" % (k, dp))
        redone_sub.unregister()

        # 5. The same model.
        a, b = stats(live_save, live_dir), stats(replay_save, replay_dir)
        rospy.loginfo("scenario_replay: live %s", json.dumps(a, sort_keys=True))
        rospy.loginfo("scenario_replay: replay %s", json.dumps(b, sort_keys=True))
        self.assertEqual(a["scans_fused"], b["scans_fused"])
        self.assertEqual(a["input_points"], b["input_points"])
        self.assertGreater(a["fused_points"], 10000)
        self.assertLessEqual(abs(a["fused_points"] - b["fused_points"]),
                             max_count_diff * a["fused_points"])
        self.assertGreater(a["octomap_occupied_voxels"], 1000)
        self.assertLessEqual(abs(a["octomap_occupied_voxels"] - b["octomap_occupied_voxels"]),
                             max_voxel_diff * a["octomap_occupied_voxels"])
        self.assertLessEqual(abs(a["mesh_triangles"] - b["mesh_triangles"]),
                             max_count_diff * max(1, a["mesh_triangles"]))
        c = stats(percept_save, percept_dir)
        rospy.loginfo("scenario_replay: perception %s", json.dumps(c, sort_keys=True))
        self.assertEqual(a["scans_fused"], c["scans_fused"])
        self.assertEqual(a["input_points"], c["input_points"])
        self.assertLessEqual(abs(a["fused_points"] - c["fused_points"]),
                             max_count_diff * a["fused_points"])
        self.assertLessEqual(abs(a["octomap_occupied_voxels"] - c["octomap_occupied_voxels"]),
                             max_voxel_diff * a["octomap_occupied_voxels"])
                # the published clouds and voxel sets (latched; the latest version of each)
        self.assertTrue(wait_for(lambda: live.cloud is not None and replay.cloud is not None and
                                 len(live.cloud) == a["fused_points"] and
                                 len(replay.cloud) == b["fused_points"], 30.0),
                        "global clouds not received")
        self.assertTrue(wait_for(lambda: live.voxels and replay.voxels, 30.0),
                        "occupied voxels not received")
        self.assertTrue(wait_for(lambda: percept.cloud is not None and percept.voxels and
                                 len(percept.cloud) == c["fused_points"], 30.0),
                        "the perception replay's cloud / voxels not received")
        with live.lock, replay.lock, percept.lock:
            lc, lv = list(live.cloud), set(live.voxels)
            others = [("replay", list(replay.cloud), set(replay.voxels)),
                      ("perception", list(percept.cloud), set(percept.voxels))]
        for name, rc, rv in others:
            d_rl, d_lr = mean_nn_distance(rc, lc), mean_nn_distance(lc, rc)
            diff = len(lv.symmetric_difference(rv))
            rospy.loginfo("scenario_replay: %s: %d / %d points, mean distance %.6f / %.6f m, "
                          "%d / %d marker voxels, %d differ", name, len(lc), len(rc), d_rl, d_lr,
                          len(lv), len(rv), diff)
            self.assertLessEqual(d_rl, max_mean_dist, name)
            self.assertLessEqual(d_lr, max_mean_dist, name)
            self.assertLessEqual(diff, max_voxel_diff * len(lv), name)
        scan_sub.unregister()
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    rospy.init_node("scenario_replay")
    rostest.rosrun("coop_mapping", "scenario_replay", ScenarioReplay, sys.argv)
