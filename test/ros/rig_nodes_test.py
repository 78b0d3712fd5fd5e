#!/usr/bin/env python3
"""The node suite's promises (issue 4), in sim time, on the default 1 g rig of launch/rig.launch:
- particles/states, shaker/state and electrometer/reading come at their rates (50 Hz, 1 kHz, 10 Hz);
- with zero noise the electrometer reads the simulator's bead charge, and sum(q)/m_b as specific charge;
- the shaker refuses malformed and out-of-envelope commands with a reason, the drive unchanged, and says
  so on /diagnostics;
- a drive change takes effect at its t0 in the shaker's sensor and in the simulator's plate (/tf), with
  the sensed displacement continuous across it."""
import math
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from tf2_msgs.msg import TFMessage
from tribo_rig.msg import BedCharge, ElectrometerReading, ParticleStates, ShakerDrive, ShakerState
from tribo_rig.srv import SetDrive, SetDriveRequest

WALL_TIMEOUT = 240.0  # s of wall time for the whole run


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.messages = {}

    def callback(self, topic):
        def store(msg):
            with self.lock:
                self.messages.setdefault(topic, []).append(msg)
        return store

    def get(self, topic):
        with self.lock:
            return list(self.messages.get(topic, []))


def stamp(msg):
    return msg.header.stamp.to_sec()


class RigNodesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("rig_nodes_test")
        cls.rec = Recorder()
        for topic, kind in (("particles/states", ParticleStates), ("shaker/state", ShakerState),
                            ("electrometer/reading", ElectrometerReading), ("bed/charge", BedCharge),
                            ("shaker/drive", ShakerDrive), ("/tf", TFMessage), ("/diagnostics", DiagnosticArray)):
            rospy.Subscriber(topic, kind, cls.rec.callback(topic), queue_size=10000)
        rospy.wait_for_service("shaker/set_drive", timeout=60)
        cls.set_drive = rospy.ServiceProxy("shaker/set_drive", SetDrive)
        cls.wait_sim(0.3)
        start = time.monotonic()
        while not cls.rec.get("shaker/drive") and time.monotonic() - start < 30:  # the latched drive
            time.sleep(0.02)
        cls.drives_before = len(cls.rec.get("shaker/drive"))
        bad = [
            dict(frequency=float("nan"), amplitude=1e-3),
            dict(frequency=20.0, amplitude=-1e-3),
            dict(frequency=0.0, amplitude=1e-3),
            dict(frequency=20.0, amplitude=4e-3),    # A > 3 mm
            dict(frequency=250.0, amplitude=1e-4),   # nu > 200 Hz
            dict(frequency=60.0, amplitude=1e-3),    # Gamma = 14.5 > 10
            dict(frequency=20.0, amplitude=1e-3, ramp_duration=-1.0),
        ]
        cls.refusals = [(b, cls.set_drive(SetDriveRequest(**b))) for b in bad]
        cls.wait_sim(rospy.get_time() + 0.1)
        cls.drives_after_refusals = len(cls.rec.get("shaker/drive"))
        cls.change = cls.set_drive(SetDriveRequest(t0=0.0, frequency=25.0, amplitude=1.0e-3, ramp_duration=0.1))
        cls.t0 = cls.change.drive.header.stamp.to_sec()
        cls.wait_sim(min(cls.t0 + 0.6, 2.9))

    @classmethod
    def wait_sim(cls, t):
        start = time.monotonic()
        while rospy.get_time() < t:
            if time.monotonic() - start > WALL_TIMEOUT:
                raise AssertionError(f"sim time did not reach {t} s within {WALL_TIMEOUT} s of wall time")
            time.sleep(0.02)

    def check_rate(self, topic, rate, min_count):
        stamps = sorted(stamp(m) for m in self.rec.get(topic))
        self.assertGreaterEqual(len(stamps), min_count, topic)
        gaps = [b - a for a, b in zip(stamps, stamps[1:])]
        for g in gaps:
            self.assertAlmostEqual(g, 1.0 / rate, delta=1e-6, msg=f"{topic}: a gap of {g} s between messages")

    def test_rates_in_sim_time(self):
        self.check_rate("particles/states", 50.0, 20)
        self.check_rate("shaker/state", 1000.0, 500)
        self.check_rate("electrometer/reading", 10.0, 5)

    def test_electrometer_reads_the_simulators_charge(self):
        charge = {round(stamp(m), 6): m for m in self.rec.get("bed/charge")}
        states = {round(stamp(m), 6): m for m in self.rec.get("particles/states")}
        # the test's subscriptions connect one by one while the rig already runs: compare only the readings
        # from the first bed/charge this test received on (an earlier one has nothing to compare with)
        self.assertTrue(charge, "no bed/charge received")
        first_charge = min(charge)
        readings = [r for r in self.rec.get("electrometer/reading") if stamp(r) > 0 and stamp(r) >= first_charge]
        self.assertGreater(len(readings), 3)
        compared = 0
        for r in readings:
            t = round(stamp(r), 6)
            self.assertTrue(r.valid, f"reading at {t} s invalid")
            self.assertEqual(r.bed_mass, 1e-3)
            self.assertIn(t, charge)
            self.assertEqual(r.charge, charge[t].bead_charge)
            self.assertAlmostEqual(r.specific_charge, r.charge / 1e-3, delta=1e-12 * abs(r.specific_charge) + 1e-30)
            if t in states:
                total = sum(states[t].charge)
                self.assertAlmostEqual(r.specific_charge, total / 1e-3, delta=1e-9 * abs(total / 1e-3))
                compared += 1
        self.assertGreater(compared, 2)
        self.assertGreater(readings[-1].charge, 0.0, "glass on PP charges positive")

    def test_shaker_refuses_bad_commands_and_keeps_its_drive(self):
        for request, response in self.refusals:
            self.assertFalse(response.accepted, f"{request} was accepted")
            self.assertTrue(response.reason, f"{request}: refused without a reason")
            self.assertEqual(response.drive.frequency, 20.0)
            self.assertEqual(response.drive.amplitude, 1.5e-3)
        self.assertEqual(self.drives_after_refusals, self.drives_before, "a refused command changed shaker/drive")
        warned = [s for a in self.rec.get("/diagnostics") for s in a.status
                  if "shaker" in s.name and s.level == DiagnosticStatus.WARN and "refused" in s.message]
        self.assertTrue(warned, "no WARN on /diagnostics after the refusals")

    def test_drive_change_takes_effect_at_t0_continuously(self):
        self.assertTrue(self.change.accepted, self.change.reason)
        t0 = self.t0
        samples = sorted(self.rec.get("shaker/state"), key=stamp)
        before = [s for s in samples if stamp(s) < t0 - 1e-9]
        after = [s for s in samples if stamp(s) > t0 + 0.1 + 1e-9]  # past the 0.1 s ramp
        self.assertTrue(before and after)
        self.assertEqual(before[-1].frequency, 20.0)
        self.assertTrue(all(s.frequency == 25.0 and abs(s.amplitude - 1e-3) < 1e-12 for s in after))
        # continuous: no step between consecutive samples beyond what the plate can move in 1 ms, |v| <=
        # A_max w_max + |dA/dt| (the ramp starts from 1.5 mm at the new 25 Hz); a phase jump would be mm
        v_max = 1.5e-3 * 2 * math.pi * 25 + 0.5e-3 / 0.1
        for a, b in zip(samples, samples[1:]):
            self.assertLessEqual(abs(b.displacement - a.displacement), 1.05 * v_max * 1e-3,
                                 f"displacement jumps at {stamp(b)} s")
        # the simulator's plate (rig -> plate on /tf) follows the new drive from t0 on
        sensor = {round(stamp(s), 6): s.displacement for s in samples}
        matched = 0
        for tf_msg in self.rec.get("/tf"):
            for tf in tf_msg.transforms:
                t = round(tf.header.stamp.to_sec(), 6)
                if tf.child_frame_id == "plate" and t in sensor:
                    # 1e-9 m: round-off of the simulator's summed time; a drive applied one step late
                    # would differ by ~2e-7 m
                    self.assertAlmostEqual(tf.transform.translation.z, sensor[t], delta=1e-9,
                                           msg=f"simulator plate differs from the shaker's law at {t} s")
                    matched += t > t0
        self.assertGreater(matched, 10)


if __name__ == "__main__":
    rostest.rosrun("tribo_rig", "rig_nodes", RigNodesTest)
