"""tribo_calibrate on a tiny problem (a 0.5 g bed, runs of 1-1.5 s, two values per stage): the values it
writes lie inside the swept ranges, and the written configuration moves Q0dot toward the target."""
import os
import shutil
import subprocess
import tempfile
import unittest

from study_fixtures import BIN, ROOT, load_yaml, simulate, tool

TARGET_RATE = 0.9  # nC g^-1 s^-1: above the default configuration's ~0.65
DELTA_C = (1e-7, 3e-7)  # m
RELAXATION = (1e-7, 1e-4)


def initial_rate(work, name, charging):
    bag = simulate(os.path.join(work, name), "--bed-mass", "0.0005", "--duration", "1", "--charging", charging)
    result = tool("tribo_analyze", bag, "--out", os.path.join(work, name + "_analysis"), "--quiet")
    assert result.returncode == 0, result.stderr
    return load_yaml(os.path.join(work, name + "_analysis", "analysis.yaml"))["specific_charge"]["initial_rate"]["value"]


class CalibrationTest(unittest.TestCase):
    def test_tiny_calibration_writes_values_inside_the_sweep_that_move_the_rate_toward_the_target(self):
        work = tempfile.mkdtemp(prefix="calibration_test_")
        try:
            charging = os.path.join(work, "charging.yaml")
            shutil.copyfile(os.path.join(ROOT, "config", "charging.yaml"), charging)
            result = subprocess.run(
                [os.path.join(BIN, "tribo_calibrate"), "--out", os.path.join(work, "cal"), "--bed-mass", "0.0005",
                 "--delta-c", ",".join("%g" % v for v in DELTA_C), "--relaxation", ",".join("%g" % v for v in RELAXATION),
                 "--seeds", "1", "--rate-duration", "1", "--saturation-duration", "1.5", "--target-rate",
                 str(TARGET_RATE), "--target-saturation", "4", "--charging", charging, "--write"],
                capture_output=True, text=True, timeout=900)
            self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
            written = load_yaml(charging)
            self.assertGreaterEqual(written["tunnelling_distance"], DELTA_C[0])
            self.assertLessEqual(written["tunnelling_distance"], DELTA_C[1])
            self.assertGreaterEqual(written["relaxation_fraction"], RELAXATION[0])
            self.assertLessEqual(written["relaxation_fraction"], RELAXATION[1])
            with open(charging) as f:
                self.assertTrue(f.readline().startswith("# calibrated: "))
            report = os.path.join(work, "cal", "calibration.md")
            self.assertTrue(os.path.isfile(report))
            for png in ("calibration_rate.png", "calibration_saturation.png"):
                self.assertGreater(os.path.getsize(os.path.join(work, "cal", png)), 1000)

            before = initial_rate(work, "before", os.path.join(ROOT, "config", "charging.yaml"))
            after = initial_rate(work, "after", charging)
            self.assertLess(before, TARGET_RATE)
            self.assertGreater(after, before)
            self.assertLess(abs(after - TARGET_RATE), abs(before - TARGET_RATE))
        finally:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    unittest.main()
