#!/usr/bin/env python3
"""A bag replayed with `rosbag play --clock` reproduces the recorded topics: every message of the rig
topics arrives, in order, with its stamp and content, and /clock carries the bag's sim time. The bag is
made here by the headless runner (charging on, 0.4 s)."""
import io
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
from rosgraph_msgs.msg import Clock
from tribo_rig.msg import BedCharge, CollisionStats, ParticleStates, ShakerState

TOPICS = {"particles/states": ParticleStates, "shaker/state": ShakerState, "bed/charge": BedCharge,
          "collisions/stats": CollisionStats}



def serialized(msg):
    # bytes, not ==: the bag's classes are generated on the fly and never equal the imported ones
    buffer = io.BytesIO()
    msg.serialize(buffer)
    return buffer.getvalue()


class ReplayTest(unittest.TestCase):
    def test_replay_reproduces_the_recorded_topics(self):
        rospy.init_node("replay_test")
        work = tempfile.mkdtemp(prefix="tribo_replay_")
        self.addCleanup(shutil.rmtree, work, True)
        subprocess.run([binary("tribo_run"), "--duration", "0.4", "--quiet", "--out", work, "--charging",
                        os.path.join(PACKAGE, "config", "charging.yaml"), "--set", "output.collision_window=0.2"],
                       check=True, timeout=300)
        bag_path = os.path.join(work, "run.bag")
        recorded = {t: [] for t in TOPICS}
        with rosbag.Bag(bag_path) as bag:
            for topic, msg, _ in bag.read_messages(topics=list(TOPICS)):
                recorded[topic].append(msg)
        lock = threading.Lock()
        received = {t: [] for t in TOPICS}
        clocks = []

        def store(topic):
            def callback(msg):
                with lock:
                    received[topic].append(msg)
            return callback
        for topic, kind in TOPICS.items():
            rospy.Subscriber(topic, kind, store(topic), queue_size=100000)
        rospy.Subscriber("/clock", Clock, lambda m: clocks.append(m.clock.to_sec()), queue_size=100000)
        time.sleep(1.0)  # let the subscriptions settle before anything is played
        subprocess.run(["rosbag", "play", "--clock", "--hz", "1000", "--quiet", "--delay", "1", bag_path], check=True,
                       timeout=120)
        time.sleep(1.0)
        for topic in TOPICS:
            with lock:
                got = list(received[topic])
            want = recorded[topic]
            self.assertGreater(len(want), 0, topic)
            self.assertEqual(len(got), len(want), f"{topic}: {len(got)} replayed of {len(want)} recorded")
            for a, b in zip(got, want):
                self.assertEqual(a.header.stamp, b.header.stamp, topic)
            for a, b in zip(got, want):
                b.header.seq = a.header.seq  # the publisher numbers its messages afresh
                self.assertEqual(serialized(a), serialized(b), f"{topic}: the message at {a.header.stamp} differs")
        states = received["particles/states"]
        self.assertEqual(len(states[-1].position), 95)
        # rosbag play publishes /clock every 1/hz s (1 ms) only while it waits for the next message, so it
        # stops short of the bag's end by up to a period, and by more when loaded: it once stopped at
        # 0.39897 s of 0.4, and at 0.39675 s under scripts/soak's two busy loops. The promise: /clock runs
        # forward, within the bag's time, to its end less 20 ms (5% of the bag)
        self.assertTrue(clocks, "no /clock")
        self.assertEqual(clocks, sorted(clocks), "/clock ran backwards")
        self.assertLessEqual(max(clocks), 0.4 + 1e-9)
        self.assertGreaterEqual(max(clocks), 0.4 - 0.02, f"/clock reached {max(clocks)} s")

if __name__ == "__main__":
    rostest.rosrun("tribo_rig", "replay", ReplayTest)
