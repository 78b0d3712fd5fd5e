"""scripts/stepper_check --against: the fixed path against itself under a setting. The same settings on both
paths give the same figures and agree; a setting that changes the bed (three times the drive's amplitude)
is found, on the second path alone; a malformed setting is refused with its form named."""
import contextlib
import io
import json
import os
import unittest

from study_fixtures import WorkDirTest
from tribo_tools import stepper_check

SMALL_BED = ["--beds", "0.0003", "--seeds", "3", "--duration", "1"]  # 28 beads, 1 s of shaking


class AgainstTest(WorkDirTest):
    prefix = "stepper_check_test_"

    def setUp(self):
        super().setUp()
        self.out = os.path.join(self.dir, "check.json")

    def check(self, *args):
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            status = stepper_check.main(SMALL_BED + ["--out", self.out] + list(args))
        with open(self.out) as f:
            return status, {r["figure"]: r for r in json.load(f)["figures"]}

    def test_the_same_settings_on_both_paths_give_the_same_figures(self):
        status, figures = self.check("--against", "integration.time_step=1e-6")
        self.assertEqual(status, 0)
        self.assertIn("height_mean_mm", figures)
        for name, r in figures.items():
            self.assertEqual(r["first_values"], r["second_values"], name)
            self.assertTrue(r["within_2_sigma"], name)

    def test_a_setting_that_changes_the_bed_is_found_on_the_second_path(self):
        status, figures = self.check("--against", "shaker.amplitude=3e-3")
        self.assertEqual(status, 1)
        heights = figures["height_mean_mm"]
        self.assertEqual(heights["first"], "fixed")
        self.assertIn("shaker.amplitude=3e-3", heights["second"])
        self.assertGreater(heights["second_mean"], heights["first_mean"])
        self.assertFalse(heights["within_2_sigma"])

    def test_a_malformed_setting_is_refused_with_its_form(self):
        err = io.StringIO()
        with contextlib.redirect_stderr(err), self.assertRaises(SystemExit) as stop:
            stepper_check.main(SMALL_BED + ["--out", self.out, "--against", "integration.time_step"])
        self.assertEqual(stop.exception.code, 2)
        self.assertIn("'integration.time_step' is not KEY=VALUE", err.getvalue())
        self.assertFalse(os.path.exists(self.out))


if __name__ == "__main__":
    unittest.main()
