#!/usr/bin/env python3
"""The snapshot node (issue 5) renders the latest particles/states to PNG on snapshot/render, and every
0.5 s of sim time (snapshot_every); each file is a PNG of the configured size."""
import os
import shutil
import time
import unittest

import rospy
import rostest
from PIL import Image
from tribo_rig.srv import RenderSnapshot

DIRECTORY = "/tmp/tribo_snapshot_node_test"


class SnapshotNodeTest(unittest.TestCase):
    def test_renders_on_request_and_periodically(self):
        rospy.init_node("snapshot_node_test")
        # removed at the end, so that the next run cannot find this run's files
        self.addCleanup(shutil.rmtree, DIRECTORY, True)
        rospy.wait_for_service("snapshot/render", timeout=60)
        render = rospy.ServiceProxy("snapshot/render", RenderSnapshot)
        start = time.monotonic()
        while rospy.get_time() < 0.3 and time.monotonic() - start < 120:
            time.sleep(0.05)
        path = os.path.join(DIRECTORY, f"requested_{os.getpid()}.png")
        response = render(path)
        self.assertTrue(response.success, response.message)
        self.assertEqual(Image.open(path).size, (1280, 720))
        while rospy.get_time() < 1.15 and time.monotonic() - start < 180:
            time.sleep(0.05)
        time.sleep(1.0)
        for t in (0.0, 0.5, 1.0):
            name = os.path.join(DIRECTORY, "snapshot_%010.4f.png" % t)
            self.assertTrue(os.path.exists(name), f"no periodic snapshot at {t} s ({name})")
            self.assertEqual(Image.open(name).size, (1280, 720))


if __name__ == "__main__":
    rostest.rosrun("tribo_rig", "snapshot_node", SnapshotNodeTest)
