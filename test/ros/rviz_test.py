#!/usr/bin/env python3
"""rviz draws the rig: with config/tribo_rig.rviz under Xvfb, while the nodes run, a screenshot shows the
beads as charge-coloured spheres (the diverging map's blue-purple-red, unlike anything else in the view:
white background, grey grid and plate, pale wall) in a blob near the middle of the view. Before the
beads exist, the same test finds none: it checks pixels, not only that rviz started."""
import os
import signal
import time
import unittest
import xmlrpc.client

import rosgraph
import rosnode

import rospy
import rostest
from PIL import ImageGrab


def bead_pixels(image):
    """Pixels of the charge colour map: saturated towards blue or red, little green."""
    rgb = image.convert("RGB")
    w, h = rgb.size
    found = []
    px = rgb.load()
    for y in range(0, h, 2):
        for x in range(0, w, 2):
            r, g, b = px[x, y]
            if g < 130 and (b - g > 60 or r - g > 60):
                found.append((x, y))
    return found, (w, h)


def cloud_subscribers(master):
    _, subscribers, _ = master.getSystemState()
    return [nodes for topic, nodes in subscribers if topic == "/particles/cloud"]


def bring_up_rviz(attempts=4, patience=45.0):
    """Waits for rviz to subscribe to the beads; kills an rviz that hangs at its OpenGL start (a known
    rviz/Mesa hang, seen under load) so that roslaunch starts it again (rviz.test: rviz_respawn).
    Returns the number of restarts."""
    master = rosgraph.Master("/rviz_screenshot_test")
    for attempt in range(attempts):
        start = time.monotonic()
        while time.monotonic() - start < patience:
            if cloud_subscribers(master):
                return attempt
            time.sleep(0.5)
        try:
            code, _, pid = xmlrpc.client.ServerProxy(rosnode.get_api_uri(master, "/rviz")).getPid("/rviz_screenshot_test")
            if code == 1:
                print(f"[rviz_test] rviz did not subscribe in {patience:.0f} s: killing it (pid {pid}) to start it again",
                      flush=True)
                os.kill(pid, signal.SIGKILL)
        except Exception as error:  # not registered yet: give it the next round
            print(f"[rviz_test] rviz not reachable ({error}); waiting again", flush=True)
    raise AssertionError(f"rviz did not come up in {attempts} attempts of {patience:.0f} s")


class RvizTest(unittest.TestCase):
    def test_screenshot_shows_the_beads(self):
        rospy.init_node("rviz_screenshot_test")
        path = rospy.get_param("~screenshot")
        restarts = bring_up_rviz()
        if restarts:
            print(f"[rviz_test] rviz came up after {restarts} restart(s)", flush=True)
        deadline = time.monotonic() + 180
        # wait for the run to be under way (sim time, paced at real time), then let rviz draw
        while rospy.get_time() < 2.0 and time.monotonic() < deadline:
            time.sleep(0.1)
        self.assertGreaterEqual(rospy.get_time(), 2.0, "the run did not start")
        found = []
        while time.monotonic() < deadline:  # (after the run rviz keeps showing its last cloud)
            time.sleep(1.0)
            shot = ImageGrab.grab()
            found, (w, h) = bead_pixels(shot)
            if len(found) > 100:
                break
        shot.save(path)
        self.assertGreater(len(found), 100, f"no beads in the screenshot ({path}): {len(found)} bead pixels")
        cx = sum(x for x, _ in found) / len(found)
        cy = sum(y for _, y in found) / len(found)
        self.assertTrue(0.2 * w < cx < 0.8 * w and 0.2 * h < cy < 0.8 * h,
                        f"the beads are not in the middle of the view: centroid ({cx:.0f}, {cy:.0f}) of {w}x{h}")


if __name__ == "__main__":
    rostest.rosrun("tribo_rig", "rviz_screenshot", RvizTest)
