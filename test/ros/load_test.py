#!/usr/bin/env python3
"""The rig under load (issue 13, load.test): test/ros/load_client.cpp calls shaker/set_drive at 1 kHz of
wall time, valid and invalid commands alternating, electrometer/measure at 10 Hz and
simulator/save_checkpoint every 5 s, for 30 s of sim time at pace 0.125. Then:
- the simulator kept its rate: sim time advanced at 90% of the pace or more in every 5 s of wall time;
- every valid command was accepted and every invalid one refused with its reason (all seven kinds);
- no message on the rig topics was lost in the recorded bag: each topic's header sequence numbers run
  without a gap, the periodic topics' stamps are contiguous at their rates to the end of the run, every
  accepted drive is on shaker/drive, and the simulator's plate (/tf) is the shaker's (shaker/state) at
  every common stamp (to 1 nm; a lost or late drive moves the plate by micrometres), so the simulator applied every drive the shaker published;
- the simulator's and the shaker's resident memory stayed flat (within 5% from 10 s of sim time on)."""
import json
import os
import subprocess
import time
import unittest
import xmlrpc.client

import rosbag
import rosgraph
import rosnode
import rospy
import rostest

from rig_test_support import binary

HOME = os.environ["ROS_HOME"]
BAG = os.path.join(HOME, "load_test.bag")
DURATION = 30.0     # s of sim time (load.test)
PACE = 0.125        # real-time factor cap (load.test)
RATES = {"particles/states": 50, "bed/charge": 100, "shaker/state": 1000, "collisions/stats": 10}  # Hz, rig.yaml
WALL_LIMIT = 600.0  # s


def pid_of(master, node):
    code, _, pid = xmlrpc.client.ServerProxy(rosnode.get_api_uri(master, node)).getPid("/load_test")
    assert code == 1, node
    return pid


def resident_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError(f"no VmRSS for pid {pid}")


class LoadTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("load_test")
        for name in ("shaker/set_drive", "electrometer/measure", "simulator/save_checkpoint"):
            rospy.wait_for_service(name, timeout=60)
        master = rosgraph.Master("/load_test")
        start = time.monotonic()
        while not {"/simulator", "/shaker"} <= set(rosnode.get_node_names()) and time.monotonic() - start < 30:
            time.sleep(0.2)
        pids = {n: pid_of(master, "/" + n) for n in ("simulator", "shaker")}
        client = subprocess.Popen(
            [binary("load_client"), "--rate", "1000", "--until", str(DURATION - 0.5), "--measure-every", "100",
             "--checkpoint-every", "5000", "--checkpoint-path", os.path.join(HOME, "load_test.checkpoint")],
            stdout=subprocess.PIPE, text=True)
        cls.samples = []  # (wall s, sim s, {node: RSS kB})
        start = time.monotonic()
        while client.poll() is None and time.monotonic() - start < WALL_LIMIT:
            cls.samples.append((time.monotonic(), rospy.get_time(), {n: resident_kb(p) for n, p in pids.items()}))
            time.sleep(0.5)
        if client.poll() is None:
            client.kill()
        cls.report = json.loads(client.stdout.read())
        # the run ends at DURATION; then rosbag record is stopped as roslaunch would, and closes the bag
        while rospy.get_time() < DURATION - 1e-6 and time.monotonic() - start < WALL_LIMIT:
            time.sleep(0.1)
        rosnode.kill_nodes(["/recorder"])
        while os.path.exists(BAG + ".active") and time.monotonic() - start < WALL_LIMIT:
            time.sleep(0.1)
        settled = [rss for _, s, rss in cls.samples if s > 10.0]
        if settled:  # the figures, for docs/faults.md
            print("[load] client: %s" % json.dumps(cls.report))
            for node in ("simulator", "shaker"):
                print("[load] %s resident memory: %d kB at 10 s, %d kB at most after" %
                      (node, settled[0][node], max(r[node] for r in settled)))
        cls.bag = {}
        with rosbag.Bag(BAG) as bag:
            for topic, msg, _ in bag.read_messages():
                cls.bag.setdefault(topic.lstrip("/"), []).append(msg)

    def test_the_load_was_applied(self):
        r = self.report
        self.assertEqual(r["first_problem"], "", r)
        self.assertEqual(r["failed_calls"], 0, r)
        self.assertGreater(r["call_rate"], 800, f"the client held {r['call_rate']} calls/s, not ~1000: {r}")
        self.assertGreater(r["sim_seconds"], DURATION - 5, r)

    def test_every_command_answered_as_it_deserves(self):
        r = self.report
        self.assertEqual(r["valid_accepted"], r["valid_sent"], r)
        self.assertEqual(r["refused_with_reason"], r["invalid_sent"], r)
        self.assertEqual(sorted(r["refused_by_kind"]), [str(k) for k in range(7)], r)
        self.assertEqual(r["valid_readings"], r["measures"], r)
        self.assertGreater(r["checkpoints"], 5, r)
        self.assertEqual(r["checkpoints_written"], r["checkpoints"], r)
        with open(os.path.join(HOME, "load_test.checkpoint")) as f:
            self.assertTrue(f.read().endswith("end\n"), "the last ~save_checkpoint file is cut short")

    def test_the_simulator_kept_its_rate(self):
        loaded = [(w, s) for w, s, _ in self.samples if 1.0 < s < DURATION - 1.0]
        self.assertGreater(len(loaded), 50)
        for (w0, s0), (w1, s1) in zip(loaded, loaded[10:]):  # 10 samples: ~5 s of wall time
            self.assertGreater((s1 - s0) / (w1 - w0), 0.9 * PACE,
                               f"sim time advanced {s1 - s0:.2f} s in {w1 - w0:.2f} s of wall time from t = {s0:.2f} s")

    def test_resident_memory_stays_flat(self):
        settled = [rss for _, s, rss in self.samples if s > 10.0]
        self.assertGreater(len(settled), 20)
        for node in ("simulator", "shaker"):
            first, peak = settled[0][node], max(r[node] for r in settled)
            self.assertLessEqual(peak, 1.05 * first, f"{node}: resident memory grew from {first} kB to {peak} kB")

    def test_no_rig_message_lost_in_the_bag(self):
        for topic in ("particles/states", "bed/charge", "shaker/state", "collisions/stats", "electrometer/reading",
                      "shaker/drive"):
            seq = [m.header.seq for m in self.bag.get(topic, [])]
            self.assertGreater(len(seq), 1, topic)
            gaps = [(a, b) for a, b in zip(seq, seq[1:]) if b != a + 1]
            self.assertEqual(gaps, [], f"{topic}: sequence numbers jump {gaps[:5]} ({len(gaps)} gaps)")
        for topic, rate in RATES.items():
            stamps = [m.header.stamp.to_sec() for m in self.bag[topic]]
            jumps = [(a, b) for a, b in zip(stamps, stamps[1:]) if abs(b - a - 1.0 / rate) > 1e-6]
            self.assertEqual(jumps, [], f"{topic}: stamps not at {rate} Hz: {jumps[:5]}")
            self.assertGreater(stamps[-1], DURATION - 2.0 / rate, f"{topic} ends at {stamps[-1]} s")
        # the latched drive of rig.yaml, then each accepted command
        self.assertEqual(len(self.bag["shaker/drive"]), 1 + self.report["valid_accepted"])

    def test_the_simulators_plate_is_the_shakers(self):
        # the simulator's clock is a sum of steps, the shaker's k/rate: match them to the microsecond and
        # carry the shaker's sample over the difference (~1e-7 s) with its velocity
        sensed = {round(m.header.stamp.to_sec() * 1e6): m for m in self.bag["shaker/state"]}
        compared = 0
        for tf in self.bag["tf"]:
            for t in tf.transforms:
                when = t.header.stamp.to_sec()
                sample = sensed.get(round(when * 1e6))
                if not t.child_frame_id.endswith("plate") or sample is None:
                    continue
                z = sample.displacement + sample.velocity * (when - sample.header.stamp.to_sec())
                self.assertAlmostEqual(t.transform.translation.z, z, delta=1e-9,
                                       msg=f"plate at t = {when} s: simulator {t.transform.translation.z} m, "
                                           f"shaker {z} m")
                compared += 1
        self.assertGreater(compared, 0.9 * 100 * DURATION)

if __name__ == "__main__":
    rostest.rosrun("tribo_rig", "load", LoadTest)
