"""scripts/stepper_check --against: the fixed path against itself under a setting. The same settings on both
paths give the same figures and agree; a setting that changes the bed (three times the drive's amplitude)
is found, on the second path alone; a malformed setting is refused with its form named. A check run in parts
(--first-seed) runs the seeds it names and combines into one (--combine); parts that share a seed, count
from another --steady-from or hold other than their seeds' runs are refused, and so are run options beside
--combine. The rates and heights count from --steady-from on, Q(t) from the start."""
import contextlib
import io
import json
import os
import unittest

import numpy as np

from study_fixtures import WorkDirTest
from tribo_tools import stepper_check

SMALL_BED = ["--beds", "0.0003", "--seeds", "3", "--duration", "1", "--steady-from", "0.5"]  # 28 beads, 1 s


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


class PartsTest(WorkDirTest):
    prefix = "stepper_check_parts_test_"

    def part(self, name, first_seed):
        out = os.path.join(self.dir, name)
        args = ["--beds", "0.0003", "--seeds", "2", "--first-seed", str(first_seed), "--duration", "1", "--out", out,
                "--steady-from", "0.5", "--against", "integration.time_step=1e-6"]
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            self.assertEqual(stepper_check.main(args), 0)
        with open(out) as f:
            return out, json.load(f)

    def combine(self, *files):
        out = os.path.join(self.dir, "combined.json")
        err = io.StringIO()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            status = stepper_check.main(["--combine", *files, "--out", out])
        return status, err.getvalue(), out

    def test_parts_run_their_own_seeds_and_combine_into_one_check(self):
        file_a, a = self.part("a.json", 1)
        file_b, b = self.part("b.json", 3)
        self.assertEqual((a["seed_list"], b["seed_list"]), ([1, 2], [3, 4]))
        # the second part's first run is seed 3's, as tribo_run gives it on its own
        alone = stepper_check.figures(
            stepper_check.run(0.0003, 3, 1.0, ["integration.stepper=fixed"], os.path.join(self.dir, "seed3")),
            stepper_check.RigValues(), 1.0, 0.5)
        heights = {r["figure"]: r for r in b["figures"]}["height_mean_mm"]
        self.assertEqual(heights["first_values"][0], alone["height_mean_mm"])
        self.assertNotIn(alone["height_mean_mm"], {r["figure"]: r for r in a["figures"]}["height_mean_mm"]["first_values"])
        status, _, out = self.combine(file_a, file_b)
        self.assertEqual(status, 0)
        with open(out) as f:
            both = json.load(f)
        self.assertEqual(both["seed_list"], [1, 2, 3, 4])
        for entry in both["figures"]:
            parts = [{r["figure"]: r for r in p["figures"]}[entry["figure"]] for p in (a, b)]
            self.assertEqual(entry["first_values"], parts[0]["first_values"] + parts[1]["first_values"])
            self.assertEqual(entry["second_values"], parts[0]["second_values"] + parts[1]["second_values"])

    def refused_beside(self, **changes):
        """Part a (seeds 1–2) and a copy of it with `changes`, combined: refused, nothing written; the message."""
        file_a, a = self.part("a.json", 1)
        a.update(changes)
        file_b = os.path.join(self.dir, "b.json")
        with open(file_b, "w") as f:
            json.dump(a, f)
        status, err, out = self.combine(file_a, file_b)
        self.assertEqual(status, 1)
        self.assertFalse(os.path.exists(out))
        return err

    def test_parts_that_share_a_seed_are_refused(self):
        # the same runs, said to be seeds 2 and 3: seed 2 twice
        self.assertIn("share seeds [2]", self.refused_beside(seed_list=[2, 3]))

    def test_a_part_whose_runs_are_not_its_seeds_is_refused(self):
        # three seeds named, two runs held
        self.assertIn("names 3 seeds but holds 2 and 2 runs", self.refused_beside(seed_list=[3, 4, 5]))

    def test_parts_that_count_from_another_time_are_refused(self):
        err = self.refused_beside(seed_list=[3, 4], steady_from_s=0.25)
        self.assertIn("counts rates and heights from 0.25 s", err)

    def test_run_options_with_combine_are_refused(self):
        file_a, _ = self.part("a.json", 1)
        out = os.path.join(self.dir, "combined.json")
        err = io.StringIO()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            status = stepper_check.main(["--combine", file_a, "--seeds", "8", "--out", out])
        self.assertEqual(status, 1)
        self.assertIn("--combine runs nothing, so --seeds would not apply", err.getvalue())
        self.assertFalse(os.path.exists(out))


class SteadyFromTest(WorkDirTest):
    prefix = "stepper_check_steady_test_"

    def test_rates_and_heights_count_from_steady_from_and_the_charge_from_the_start(self):
        from tribo_tools.bags import read_bags
        rig = stepper_check.RigValues()
        bag = stepper_check.run(0.0003, 5, 2.0, ["integration.stepper=block"], os.path.join(self.dir, "run"))
        whole, late = stepper_check.figures(bag, rig, 2.0), stepper_check.figures(bag, rig, 2.0, 1.0)
        data = read_bags([bag])
        start = stepper_check.analyse([bag], rig).results["start"]["value"]
        # by hand: in a run shorter than the collisions/stats window each message counts from the start, so
        # the count from 1 s on is the last message's less that of the message at 1 s
        s, h = data.collisions, data.heights
        self.assertTrue(np.allclose(s["window"], s["t"] - start))
        last, at = len(s["t"]) - 1, int(np.argmin(np.abs(s["t"] - (start + 1.0))))
        self.assertAlmostEqual(s["t"][at] - start, 1.0, places=6)
        rate = float((s["bead_plate.count"][last] - s["bead_plate.count"][at]) / (s["t"][last] - s["t"][at]))
        self.assertAlmostEqual(late["N_pw_per_s"], rate, places=6)
        states = h["t"] - start > 1.0 + 1e-9
        self.assertAlmostEqual(late["height_mean_mm"], 1e3 * float(h["mean"][states].mean()), places=9)
        self.assertNotEqual(late["height_mean_mm"], whole["height_mean_mm"])
        self.assertNotEqual(late["N_pw_per_s"], whole["N_pw_per_s"])
        self.assertIn("Q_2s_nC_per_g", late)
        self.assertEqual(late["Q_2s_nC_per_g"], whole["Q_2s_nC_per_g"])

    def test_the_rate_from_steady_from_does_not_depend_on_the_collision_window(self):
        # the same run with a 0.3 s collisions/stats window: the rate from 1 s on is put together from a chain
        # of windows on both sides of the subtraction, and comes out the same
        rig = stepper_check.RigValues()
        rates = []
        for window in ("3.0", "0.3"):
            bag = stepper_check.run(0.0003, 5, 2.0, ["integration.stepper=block"], os.path.join(self.dir, window),
                                    [f"output.collision_window={window}"])
            rates.append(stepper_check.figures(bag, rig, 2.0, 1.0)["N_pw_per_s"])
        self.assertGreater(rates[0], 0)
        self.assertAlmostEqual(rates[1], rates[0], places=6)

    def test_a_window_beyond_the_run_is_refused(self):
        err = io.StringIO()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            status = stepper_check.main(["--beds", "0.0003", "--seeds", "2", "--duration", "1",
                                         "--out", os.path.join(self.dir, "x.json")])
        self.assertEqual(status, 1)
        self.assertIn("--steady-from must be at least 0 and below --duration (1 s), not 2", err.getvalue())


if __name__ == "__main__":
    unittest.main()
