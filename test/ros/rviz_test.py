#!/usr/bin/env python3
"""rviz draws the rig: with config/tribo_rig.rviz under Xvfb, while the nodes run, a screenshot shows the
beads as charge-coloured spheres (the diverging map's blue-purple-red, unlike anything else in the view:
white background, grey grid and plate, pale wall) in a blob near the middle of the view. Before the
beads exist, the same test finds none: it checks pixels, not only that rviz started."""
import os
import time
import unittest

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


class RvizTest(unittest.TestCase):
    def test_screenshot_shows_the_beads(self):
        rospy.init_node("rviz_screenshot_test")
        path = rospy.get_param("~screenshot")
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
