"""Bags the study tests write themselves: the instrument topics of a real rig (wall-clock stamps, never
starting at 0) carrying a known charging curve Q_inf (1 - exp(-t/tau)) plus Gaussian noise; and a test
class with a working directory of its own."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import genpy
import numpy as np
import rosbag
from tribo_rig.msg import ElectrometerReading, ShakerState

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("TRIBO_BIN", os.path.join(ROOT, "build", "devel", "lib", "tribo_rig"))
WALL_CLOCK_START = 1.7e9  # s: a lab bag's stamps are wall-clock time
BED_MASS = 1e-3  # kg


class WorkDirTest(unittest.TestCase):
    """A test with a working directory of its own, self.dir (its name from `prefix`), removed after it."""
    prefix = "study_test_"

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix=self.prefix)

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)


def curve(t, q_inf, tau):
    return q_inf * -np.expm1(-np.asarray(t, float) / tau)


def _stamp(t):
    return genpy.Time.from_sec(WALL_CLOCK_START + t)


def write_instrument_bag(path, q_inf, tau, noise, duration, rng, before=2.0, reading_rate=10.0,
                         sensor_rate=200.0, frequency=20.0, amplitude=1.5e-3, pours=0, stop=False):
    """shaker/state (at rest for `before` s, then shaking for `duration` s, then at rest if `stop`) and
    electrometer/reading. pours = 0: readings at reading_rate throughout; pours = k: no stream, k readings
    just after the shaking stops (the lab protocol). Charges in C/kg, noise in C/kg."""
    omega = 2 * np.pi * frequency
    end = duration + (1.0 if stop or pours else 0.0)
    messages = []  # (t, topic, msg), written in time order as a recorder would
    for k in range(int(round((before + end) * sensor_rate)) + 1):
        t = -before + k / sensor_rate
        shaking = 0 <= t < duration or (0 <= t and not (stop or pours))
        s = ShakerState()
        s.header.stamp = _stamp(t)
        s.frequency = frequency if shaking else 0.0
        s.amplitude = amplitude if shaking else 0.0
        s.displacement = amplitude * np.sin(omega * t) if shaking else 0.0
        s.velocity = amplitude * omega * np.cos(omega * t) if shaking else 0.0
        s.acceleration = -amplitude * omega ** 2 * np.sin(omega * t) if shaking else 0.0
        s.relative_acceleration = amplitude * omega ** 2 / 9.81 if shaking else 0.0
        messages.append((t, "shaker/state", s))
    if pours:
        times = [duration + 0.3 + 0.1 * j for j in range(pours)]
        values = [curve(duration, q_inf, tau) + noise * rng.standard_normal() for _ in times]
    else:
        times = [k / reading_rate for k in range(int(round(duration * reading_rate)) + 1)]
        values = curve(times, q_inf, tau) + noise * rng.standard_normal(len(times))
    for t, q in zip(times, values):
        r = ElectrometerReading()
        r.header.stamp = _stamp(t)
        r.specific_charge = float(q)
        r.charge = float(q) * BED_MASS
        r.bed_mass = BED_MASS
        r.range = 2e-6
        r.valid = True
        messages.append((t, "electrometer/reading", r))
    messages.sort(key=lambda m: m[0])
    # small chunks, as a long recording has many: a bag cut short keeps all but its last
    with rosbag.Bag(path, "w", chunk_threshold=32 * 1024) as bag:
        for _t, topic, msg in messages:
            bag.write(topic, msg, msg.header.stamp)


def tool(name, *args, **kwargs):
    """Runs one of the package's executables; returns the CompletedProcess."""
    return subprocess.run([os.path.join(BIN, name)] + [str(a) for a in args], capture_output=True, text=True,
                          **kwargs)


def load_yaml(path):
    import yaml
    with open(path) as f:
        return yaml.safe_load(f)


def simulate(out_dir, *args):
    """A short tribo_run into out_dir (run.bag, summary.yaml)."""
    result = tool("tribo_run", "--out", out_dir, "--quiet", *args)
    if result.returncode != 0:
        sys.stderr.write(result.stderr)
        raise RuntimeError("tribo_run failed (%d)" % result.returncode)
    return os.path.join(out_dir, "run.bag")
