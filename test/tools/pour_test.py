"""The lab protocol recorded with the rig, as the README says: `roslaunch tribo_rig rig.launch
record:=true pour_at:=T_V` stops the shaker at t_v and pours; each bag then holds its pours on
electrometer/reading, and tribo_analyze reads the set as the pour protocol, one point Q(t_v) a bag."""
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import unittest

import rosbag

from study_fixtures import load_yaml, tool

VIBRATION_TIMES = (0.3, 0.6, 0.9, 1.2)  # s


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_launch(command, env, timeout=300):
    """roslaunch in a session of its own: on a time-out, the whole rig is stopped, not left running."""
    process = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               start_new_session=True)
    try:
        output, _ = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        output, _ = process.communicate()
        raise AssertionError("roslaunch did not end within %d s:\n%s" % (timeout, output[-3000:]))
    return subprocess.CompletedProcess(command, process.returncode, output, "")


class PourRecordingTest(unittest.TestCase):
    def test_bags_recorded_with_pour_at_are_the_pour_protocol(self):
        work = tempfile.mkdtemp(prefix="pour_test_")
        try:
            bags, stops = [], []
            for t_v in VIBRATION_TIMES:
                bag = os.path.join(work, "tv%.1f.bag" % t_v)
                port = free_port()
                env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_IP="127.0.0.1",
                           ROS_HOME=os.path.join(work, "ros_home"))
                env.pop("ROS_HOSTNAME", None)
                # a bed at rest costs ten times a shaken one per step: a short settle before the pours
                launch = run_launch(["roslaunch", "-p", str(port), "tribo_rig", "rig.launch", "record:=true",
                                     "bag:=" + bag, "bed_mass:=0.0002", "duration:=%g" % (t_v + 0.8),
                                     "pour_at:=%g" % t_v, "pours:=2", "pour_settle:=0.2"], env)
                self.assertTrue(os.path.isfile(bag), "no bag: %s" % launch.stdout[-3000:])
                bags.append(bag)
                with rosbag.Bag(bag) as b:
                    readings = [m for _t, m, _s in b.read_messages(topics=["electrometer/reading"])]
                    drives = [m for _t, m, _s in b.read_messages(topics=["shaker/drive"])]
                # only the pours: the Faraday cup reads the bed once it is poured, after the stop
                self.assertEqual(len(readings), 2, launch.stdout[-3000:])
                stop = [d for d in drives if not d.enabled]
                self.assertEqual(len(stop), 1)
                stopped = stop[0].header.stamp.to_sec()
                self.assertGreaterEqual(stopped, t_v)
                stops.append(stopped)
                for r in readings:
                    self.assertTrue(r.valid)
                    self.assertGreater(r.header.stamp.to_sec(), stopped + 0.15)
                    self.assertAlmostEqual(r.bed_mass, 0.0002)  # the bed mass of bed/charge
            out = os.path.join(work, "analysis")
            result = tool("tribo_analyze", *bags, "--out", out)
            self.assertEqual(result.returncode, 0, result.stderr)
            a = load_yaml(os.path.join(out, "analysis.yaml"))
            self.assertEqual(a["protocol"], "pours")
            points = a["pours"]
            self.assertEqual(len(points), len(VIBRATION_TIMES))
            for p, stopped in zip(points, stops):
                # t_v is the shaking's duration as the bag records it: from the drive at 0 to the stop
                self.assertAlmostEqual(p["vibration_time"], stopped, delta=1e-6)
                with rosbag.Bag(p["bag"]) as b:
                    pours = [m.specific_charge for _t, m, _s in b.read_messages(topics=["electrometer/reading"])]
                self.assertAlmostEqual(p["specific_charge"], 1e6 * sum(pours) / len(pours), delta=1e-9)
            charges = [p["specific_charge"] for p in points]
            self.assertEqual(charges, sorted(charges), "the bed charges the longer it is shaken")
        finally:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    unittest.main()
