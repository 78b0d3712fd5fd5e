#!/usr/bin/env python3
"""A missing or invalid parameter stops the node with one message naming the key, the value, the allowed
range and where it came from, and a non-zero exit (docs/rig.md). Each node is started by hand, in a namespace
of its own, against the parameter trees set here."""
import os
import subprocess
import unittest

import rospy
import rostest
from rig_test_support import PACKAGE, binary
import yaml




def rig_tree():
    with open(os.path.join(PACKAGE, "config", "rig.yaml")) as f:
        return yaml.safe_load(f)


def run_node(name, namespace, *args):
    p = subprocess.run([binary(name), f"__ns:={namespace}", *args], capture_output=True, text=True,
                       timeout=60)
    return p.returncode, p.stdout + p.stderr


class ParamsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("params_test")

    def test_missing_rig_tree_is_named(self):
        code, out = run_node("simulator", "/empty")
        self.assertEqual(code, 1, out)
        self.assertIn("parameter /empty/rig is missing", out)

    def test_out_of_range_value_names_key_value_range_and_source(self):
        tree = rig_tree()
        tree["bed"]["mass"] = -0.002
        rospy.set_param("/bad_mass/rig", tree)
        for node in ("simulator", "shaker", "electrometer"):
            code, out = run_node(node, "/bad_mass")
            self.assertEqual(code, 1, out)
            self.assertIn("bed.mass = -0.002 is out of range; allowed: 0 kg < value <= 1 kg", out)
            self.assertIn("parameter /bad_mass/rig", out)

    def test_unknown_key_and_wrong_type_are_refused(self):
        tree = rig_tree()
        tree["shaker"]["frequncy"] = 20
        rospy.set_param("/typo/rig", tree)
        code, out = run_node("shaker", "/typo")
        self.assertEqual(code, 1, out)
        self.assertIn("shaker.frequncy is not a known key", out)
        tree = rig_tree()
        tree["electrometer"]["range"] = "large"
        rospy.set_param("/wrong_type/rig", tree)
        code, out = run_node("electrometer", "/wrong_type")
        self.assertEqual(code, 1, out)
        self.assertIn("electrometer.range = large is not a number", out)

    def test_launch_argument_out_of_range_is_refused(self):
        rospy.set_param("/pace/rig", rig_tree())
        code, out = run_node("simulator", "/pace", "_pace:=-1")
        self.assertEqual(code, 1, out)
        self.assertIn("parameter /pace/simulator/pace = -1 is out of range", out)

    def test_bed_that_does_not_fit_is_refused(self):
        tree = rig_tree()
        tree["box"]["lid"] = {"enabled": True, "height": 0.004}
        tree["bed"]["mass"] = 0.008
        rospy.set_param("/no_fit/rig", tree)
        code, out = run_node("simulator", "/no_fit")
        self.assertEqual(code, 1, out)
        self.assertIn("does not fit below the lid at box.lid.height = 0.004", out)


if __name__ == "__main__":
    rostest.rosrun("tribo_rig", "params", ParamsTest)
