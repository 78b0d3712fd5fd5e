#!/usr/bin/env python3
"""The simulator's ~save_checkpoint writes a checkpoint of the running bed (its beads, time and charges)
and ~reset starts a fresh settled bed with charges at q0 = 0 from the current sim time on (sim time does
not run back); electrometer/measure returns one valid reading of the bed's charge."""
import os
import shutil
import tempfile
import threading
import time
import unittest

import rospy
import rostest
from std_srvs.srv import Trigger
from tribo_rig.msg import BedCharge
from tribo_rig.srv import Measure, SaveCheckpoint


class ServicesTest(unittest.TestCase):
    def test_checkpoint_reset_and_measure(self):
        rospy.init_node("services_test")
        lock = threading.Lock()
        charges = []

        def on_charge(msg):
            with lock:
                charges.append((msg.header.stamp.to_sec(), msg.bead_charge))
        rospy.Subscriber("bed/charge", BedCharge, on_charge, queue_size=10000)
        for name in ("simulator/save_checkpoint", "simulator/reset", "electrometer/measure"):
            rospy.wait_for_service(name, timeout=60)
        start = time.monotonic()
        # on a loaded machine the subscription may connect late: wait for its own bed/charge past 0.6 s
        while time.monotonic() - start < 120:
            with lock:
                if charges and charges[-1][0] >= 0.6:
                    break
            time.sleep(0.02)
        reading = rospy.ServiceProxy("electrometer/measure", Measure)().reading
        self.assertTrue(reading.valid)
        self.assertGreater(reading.charge, 0.0)
        work = tempfile.mkdtemp(prefix="tribo_ckpt_")
        self.addCleanup(shutil.rmtree, work, True)
        path = os.path.join(work, "bed.txt")
        saved = rospy.ServiceProxy("simulator/save_checkpoint", SaveCheckpoint)(path)
        self.assertTrue(saved.success, saved.message)
        with open(path) as f:
            text = f.read()
        self.assertTrue(text.startswith("tribo_rig_checkpoint 3\n"))
        self.assertIn("\ncharge 95\n", text)
        t_reset = rospy.get_time()
        reset = rospy.ServiceProxy("simulator/reset", Trigger)()
        self.assertTrue(reset.success, reset.message)
        while rospy.get_time() < t_reset + 0.3 and time.monotonic() - start < 180:
            time.sleep(0.02)
        with lock:
            series = list(charges)
        stamps = [t for t, _ in series]
        self.assertEqual(stamps, sorted(stamps), "sim time ran backwards")
        before = [q for t, q in series if t < t_reset - 0.05]
        self.assertGreater(before[-1], 0.0)
        # right after the reset the bed starts again from q0 = 0: the charge drops far below where it was
        dropped = [q for t, q in series if t > t_reset]
        self.assertTrue(dropped and min(dropped) < 0.2 * before[-1],
                        f"charge did not restart: before {before[-1]}, after {min(dropped) if dropped else None}")

    def test_periodic_checkpoints_are_whole_and_follow_the_run(self):
        # ~checkpoint_every 0.2 s (services.test): a whole checkpoint, and the one before it kept, earlier
        path = os.path.join(os.environ["ROS_HOME"], "services_test.checkpoint")
        start = time.monotonic()
        while time.monotonic() - start < 120 and not os.path.exists(path + ".previous"):
            time.sleep(0.05)
        stamps = []
        for name in (path + ".previous", path):
            with open(name) as f:
                text = f.read()
            self.assertTrue(text.startswith("tribo_rig_checkpoint 3\n"), name + ": not a checkpoint")
            self.assertTrue(text.endswith("end\n"), name + ": cut short")
            stamps.append(float(text.split("\n")[2].split()[0]))
        self.assertLess(stamps[0], stamps[1], "the kept checkpoint is not the earlier one")

if __name__ == "__main__":
    rostest.rosrun("tribo_rig", "services", ServicesTest)
