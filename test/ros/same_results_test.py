#!/usr/bin/env python3
"""A run of the node suite (launch/rig.launch, 1 g, seed 1, 1 s) and one of the headless runner with the
same configuration and seed hold the same rig topics with the same types, and the same Q(t): both
compose the same deterministic core, so the bed charge agrees at every stamp to rounding (far inside
"within statistical error")."""
import os
import shutil
import subprocess
import tempfile
import threading
import time
import unittest

import rosbag
import rospy
import rostest
from rig_test_support import PACKAGE, binary
from tribo_rig.msg import BedCharge




class SameResultsTest(unittest.TestCase):
    def test_nodes_and_headless_runner_agree(self):
        rospy.init_node("same_results_test")
        lock = threading.Lock()
        node_charge = {}

        def on_charge(msg):
            with lock:
                node_charge[round(msg.header.stamp.to_sec(), 6)] = msg.bead_charge
        rospy.Subscriber("bed/charge", BedCharge, on_charge, queue_size=100000)
        start = time.monotonic()
        while rospy.get_time() < 0.05 and time.monotonic() - start < 120:  # the nodes are up and running
            time.sleep(0.02)
        published = dict(rospy.get_published_topics())
        # the headless run meanwhile (no master needed), same files, seed and duration
        work = tempfile.mkdtemp(prefix="tribo_same_")
        self.addCleanup(shutil.rmtree, work, True)
        subprocess.run([binary("tribo_run"), "--duration", "1", "--seed", "1", "--bed-mass", "0.001", "--quiet",
                        "--out", work, "--charging", os.path.join(PACKAGE, "config", "charging.yaml")],
                       check=True, timeout=300)
        start = time.monotonic()
        while rospy.get_time() < 1.0 and time.monotonic() - start < 240:
            time.sleep(0.05)
        time.sleep(0.5)
        headless = {}
        topics = {}
        with rosbag.Bag(os.path.join(work, "run.bag")) as bag:
            for topic, info in bag.get_type_and_topic_info().topics.items():
                topics[topic] = info.msg_type
            for _, msg, _ in bag.read_messages(topics=["bed/charge"]):
                headless[round(msg.header.stamp.to_sec(), 6)] = msg.bead_charge
        for topic, kind in topics.items():
            self.assertEqual(published.get("/" + topic), kind, f"{topic}: the nodes publish {published.get('/' + topic)}")
        with lock:
            nodes = dict(node_charge)
        common = sorted(set(nodes) & set(headless))
        # same_results.test holds the run until this test's subscription is connected: every stamp is common
        self.assertEqual(len(common), len(headless), f"{len(headless) - len(common)} bed/charge stamps missing")
        self.assertGreaterEqual(common[-1], 0.99)
        self.assertGreater(headless[common[-1]], 0.0)
        for t in common:
            self.assertAlmostEqual(nodes[t], headless[t], delta=1e-9 * abs(headless[common[-1]]),
                                   msg=f"Q differs at t = {t} s")


if __name__ == "__main__":
    rostest.rosrun("tribo_rig", "same_results", SameResultsTest)
