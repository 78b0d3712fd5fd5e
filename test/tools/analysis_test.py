"""tribo_analyze: the fit gives back a known charging curve within its intervals, the pour protocol
agrees with the continuous record, collision rates and heights equal what the bag itself holds, and
every bad input gets its one message, exit status 1 and no partial output."""
import csv
import math
import os
import shutil
import struct
import tempfile
import unittest

import numpy as np
import rosbag

from study_fixtures import (BED_MASS, WALL_CLOCK_START, WorkDirTest, curve, load_yaml, simulate, tool,
                            write_instrument_bag)

Q_INF = 20e-6  # C/kg (20 nC/g)
TAU = 10.0  # s
NC = 1e6  # C/kg -> nC/g


def analyse(out, *bags, expect=0):
    result = tool("tribo_analyze", *bags, "--out", out, "--quiet")
    assert result.returncode == expect, "exit %d, expected %d: %s" % (result.returncode, expect, result.stderr)
    return result


class FitTest(WorkDirTest):
    prefix = "analysis_test_"

    def fit(self, noise, name):
        bag = os.path.join(self.dir, name + ".bag")
        write_instrument_bag(bag, Q_INF, TAU, noise, 60.0, np.random.default_rng(11))
        analyse(os.path.join(self.dir, name), bag)
        return load_yaml(os.path.join(self.dir, name, "analysis.yaml"))["specific_charge"]

    def test_known_curve_within_its_intervals_which_shrink_with_less_noise(self):
        noisy, quiet = self.fit(0.5e-6, "noisy"), self.fit(0.05e-6, "quiet")
        for c in (noisy, quiet):
            self.assertEqual(c["source"], "electrometer/reading")
            lo, hi = c["saturation"]["ci95"]
            self.assertLess(lo, Q_INF * NC)
            self.assertGreater(hi, Q_INF * NC)
            lo, hi = c["time_constant"]["ci95"]
            self.assertLess(lo, TAU)
            self.assertGreater(hi, TAU)
            # Q0dot is the least-squares line over t <= tau/4 (the fitted tau): the noiseless curve's
            # own line over that segment lies inside the interval
            t = np.arange(0, 60.05, 0.1)
            t = t[t <= c["time_constant"]["value"] / 4 + 1e-9]
            slope = np.polyfit(t, curve(t, Q_INF, TAU), 1)[0] * NC
            lo, hi = c["initial_rate"]["ci95"]
            self.assertTrue(lo < slope < hi, "%g outside [%g, %g]" % (slope, lo, hi))
        for figure in ("saturation", "time_constant", "initial_rate"):
            width = lambda c: c[figure]["ci95"][1] - c[figure]["ci95"][0]
            self.assertLess(width(quiet), 0.3 * width(noisy), figure)

    def test_time_zero_is_the_start_of_the_shaking_not_the_first_stamp(self):
        bag = os.path.join(self.dir, "late.bag")
        write_instrument_bag(bag, Q_INF, TAU, 0.01e-6, 40.0, np.random.default_rng(3), before=7.0)
        analyse(os.path.join(self.dir, "late"), bag)
        a = load_yaml(os.path.join(self.dir, "late", "analysis.yaml"))
        self.assertAlmostEqual(a["start"]["value"], WALL_CLOCK_START, delta=0.01)
        self.assertLess(abs(a["specific_charge"]["time_constant"]["value"] - TAU), 0.1)
        shaker = a["shaker"]
        self.assertAlmostEqual(shaker["frequency"]["value"], 20.0, delta=0.01)
        self.assertAlmostEqual(shaker["amplitude"]["value"], 1.5e-3, delta=1.5e-5)
        self.assertAlmostEqual(shaker["relative_acceleration"]["value"], 1.5e-3 * (40 * math.pi) ** 2 / 9.81,
                               delta=0.03)
        # said once: a real rig's bag has no collisions or bead states
        self.assertIn("collision rates, K_pp, K_pw, impact speeds, charge per collision", a["not_computed"])


class PourProtocolTest(unittest.TestCase):
    def test_pours_at_several_vibration_times_agree_with_the_continuous_record(self):
        work = tempfile.mkdtemp(prefix="pour_test_")
        try:
            rng = np.random.default_rng(5)
            noise = 0.3e-6
            bags = []
            for t_v in (2, 5, 10, 20, 40, 60):
                for repeat in range(3):
                    bag = os.path.join(work, "tv%02d_%d.bag" % (t_v, repeat))
                    write_instrument_bag(bag, Q_INF, TAU, noise, float(t_v), rng, before=1.0, sensor_rate=100.0,
                                         pours=2)
                    bags.append(bag)
            analyse(os.path.join(work, "pours"), *bags)
            pours = load_yaml(os.path.join(work, "pours", "analysis.yaml"))
            continuous_bag = os.path.join(work, "continuous.bag")
            write_instrument_bag(continuous_bag, Q_INF, TAU, noise, 60.0, rng, sensor_rate=100.0)
            analyse(os.path.join(work, "continuous"), continuous_bag)
            continuous = load_yaml(os.path.join(work, "continuous", "analysis.yaml"))
            self.assertEqual(pours["protocol"], "pours")
            self.assertEqual(len(pours["pours"]), 18)
            self.assertEqual([p["repeats"] for p in pours["pour_points"]["points"]], [3] * 6)
            for p in pours["pours"]:
                self.assertIn(round(p["vibration_time"], 3), (2, 5, 10, 20, 40, 60))
            for figure in ("saturation", "time_constant"):
                value = continuous["specific_charge"][figure]["value"]
                lo, hi = pours["specific_charge"][figure]["ci95"]
                self.assertTrue(lo < value < hi, "%s: continuous %g outside the pours' [%g, %g]" % (figure, value, lo, hi))
        finally:
            shutil.rmtree(work, ignore_errors=True)


class SimulatedBagTest(unittest.TestCase):
    """The analysis' collision rates and heights against the test's own count of the same bag."""

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="simulated_bag_test_")
        cls.bag = simulate(os.path.join(cls.dir, "run"), "--duration", "4", "--seed", "3")
        analyse(os.path.join(cls.dir, "analysis"), cls.bag)
        cls.a = load_yaml(os.path.join(cls.dir, "analysis", "analysis.yaml"))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_collision_rates_are_the_bags_windows_added_up(self):
        stats = []
        with rosbag.Bag(self.bag) as bag:
            for _topic, msg, _t in bag.read_messages(topics=["collisions/stats"]):
                stats.append(msg)
        # windows of 3 s every 0.1 s over 4 s: the one ending at 4 s and the one ending at 1 s
        last = stats[-1]
        first = min(stats, key=lambda m: abs(m.header.stamp.to_sec() - (last.header.stamp.to_sec() - last.window)))
        covered = last.window + first.window
        self.assertAlmostEqual(covered, 4.0, places=6)
        for kind in ("bead_bead", "bead_plate", "bead_side_wall"):
            count = getattr(last, kind).count + getattr(first, kind).count
            self.assertGreater(count, 0, kind)
            entry = self.a["collisions"][kind]
            self.assertEqual(entry["collisions"], count, kind)
            self.assertAlmostEqual(entry["rate"]["value"], count / covered, delta=1e-9 * count)
            speed = (getattr(last, kind).mean_impact_speed * getattr(last, kind).count +
                     getattr(first, kind).mean_impact_speed * getattr(first, kind).count) / count
            self.assertAlmostEqual(entry["mean_impact_speed"]["value"], speed, delta=1e-12)
        pp = self.a["collisions"]["bead_bead"]["rate"]["value"]
        pw = self.a["collisions"]["bead_plate"]["rate"]["value"]
        self.assertAlmostEqual(self.a["collisions"]["K_pw"]["value"], pw / (pp + pw), places=12)

    def test_heights_are_the_bags_bead_positions_averaged(self):
        means, p95s, maxima, settled = [], [], [], None
        with rosbag.Bag(self.bag) as bag:
            for _topic, msg, _t in bag.read_messages(topics=["particles/states"]):
                z = np.array([p.z for p in msg.position])
                k = int(math.ceil(0.95 * len(z))) - 1
                if msg.header.stamp.to_sec() <= 1e-9:
                    settled = np.sort(z)[k]
                    continue
                means.append(z.mean())
                p95s.append(np.sort(z)[k])
                maxima.append(z.max())
                last = msg
        h = self.a["heights"]
        self.assertAlmostEqual(h["H0"]["value"], settled, delta=1e-12)
        self.assertAlmostEqual(h["mean"]["value"], np.mean(means), delta=1e-12)
        self.assertAlmostEqual(h["p95"]["value"], np.mean(p95s), delta=1e-12)
        self.assertAlmostEqual(h["max"]["value"], np.mean(maxima), delta=1e-12)
        self.assertAlmostEqual(h["delta_H"]["value"], np.mean(p95s) - settled, delta=1e-12)
        self.assertEqual(self.a["final_charges"]["beads"], len(last.charge))
        self.assertAlmostEqual(self.a["final_charges"]["mean"]["value"], np.mean(last.charge), delta=1e-24)
        # and the summary of the run, sampled at 1 kHz rather than 50 Hz, is close
        summary = load_yaml(os.path.join(self.dir, "run", "summary.yaml"))
        self.assertAlmostEqual(h["p95"]["value"], summary["height_p95"], delta=0.05 * summary["height_p95"])

    def test_specific_charge_is_bed_charge_over_the_one_bed_mass(self):
        with rosbag.Bag(self.bag) as bag:
            charges = [m for _t, m, _s in bag.read_messages(topics=["bed/charge"])]
        self.assertEqual(charges[-1].bed_mass, BED_MASS)  # m_b, not N m_p
        final = self.a["specific_charge"]["final"]["value"]
        self.assertAlmostEqual(final, charges[-1].bead_charge / BED_MASS * NC, delta=1e-9)
        summary = load_yaml(os.path.join(self.dir, "run", "summary.yaml"))
        self.assertAlmostEqual(summary["specific_charge_final"] * NC, final, delta=1e-5 * abs(final))


class JoinAndFailureTest(WorkDirTest):
    prefix = "join_test_"

    def split(self, seed, first_until, second_from):
        """A 40 s instrument bag, and two bags of it: up to `first_until` s and from `second_from` s."""
        whole = os.path.join(self.dir, "whole.bag")
        write_instrument_bag(whole, Q_INF, TAU, 0.2e-6, 40.0, np.random.default_rng(seed))
        first, second = os.path.join(self.dir, "first.bag"), os.path.join(self.dir, "second.bag")
        with rosbag.Bag(whole) as src, rosbag.Bag(first, "w") as a, rosbag.Bag(second, "w") as b:
            for topic, msg, t in src.read_messages():
                if t.to_sec() < WALL_CLOCK_START + first_until:
                    a.write(topic, msg, t)
                if t.to_sec() >= WALL_CLOCK_START + second_from:
                    b.write(topic, msg, t)
        return whole, first, second

    def test_the_bags_of_a_resumed_run_join_in_time_order(self):
        whole, first, second = self.split(8, first_until=15.0, second_from=15.0)
        analyse(os.path.join(self.dir, "whole"), whole)
        analyse(os.path.join(self.dir, "joined"), second, first)  # given out of order
        whole_a = load_yaml(os.path.join(self.dir, "whole", "analysis.yaml"))
        joined = load_yaml(os.path.join(self.dir, "joined", "analysis.yaml"))
        self.assertEqual(joined["protocol"], "continuous")
        for figure in ("saturation", "time_constant", "initial_rate"):
            self.assertEqual(joined["specific_charge"][figure], whole_a["specific_charge"][figure])
        self.assertEqual(joined["shaker"], whole_a["shaker"])

    def test_overlapping_bags_of_a_killed_and_resumed_run_count_each_moment_once(self):
        # killed after its last checkpoint, a run's first bag runs on past where the resumed bag begins
        whole, first, second = self.split(9, first_until=20.0, second_from=15.0)
        analyse(os.path.join(self.dir, "whole"), whole)
        analyse(os.path.join(self.dir, "joined"), first, second)
        whole_a = load_yaml(os.path.join(self.dir, "whole", "analysis.yaml"))
        joined = load_yaml(os.path.join(self.dir, "joined", "analysis.yaml"))
        for figure in ("saturation", "time_constant", "initial_rate"):
            self.assertEqual(joined["specific_charge"][figure], whole_a["specific_charge"][figure])

    def test_a_fit_that_does_not_converge_is_reported_and_the_data_written(self):
        flat = os.path.join(self.dir, "flat.bag")
        write_instrument_bag(flat, 0.0, TAU, 0.2e-6, 20.0, np.random.default_rng(4))  # no charging at all
        out = os.path.join(self.dir, "flat")
        analyse(out, flat)
        c = load_yaml(os.path.join(out, "analysis.yaml"))["specific_charge"]
        for figure in ("saturation", "time_constant"):
            self.assertIs(c[figure].get("converged"), False, c[figure])
            self.assertIn("no charging curve", c[figure]["reason"])
            self.assertEqual(c[figure]["ci95"], [None, None])
        with open(os.path.join(out, "specific_charge.csv")) as f:
            self.assertEqual(len(list(csv.reader(f))), 1 + 201)


class BadInputTest(WorkDirTest):
    prefix = "bad_input_test_"

    def setUp(self):
        super().setUp()
        self.out = os.path.join(self.dir, "out")

    def refused(self, bag, phrase):
        result = analyse(self.out, bag, expect=1)
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        self.assertEqual(len(lines), 1, result.stderr)
        self.assertIn(phrase, lines[0])
        self.assertTrue(lines[0].startswith("tribo_analyze: "))
        self.assertFalse(os.path.exists(self.out), "partial output left")
        self.assertEqual([n for n in os.listdir(self.dir) if n.startswith(".tribo_analyze")], [])

    def test_missing_file(self):
        self.refused(os.path.join(self.dir, "nothing.bag"), "no such file")

    def test_not_a_bag(self):
        path = os.path.join(self.dir, "notes.bag")
        with open(path, "w") as f:
            f.write("beads: 95\n")
        self.refused(path, "is not a ROS bag")

    def test_bag_without_a_charge_topic(self):
        path = os.path.join(self.dir, "shaker_only.bag")
        write_instrument_bag(path, Q_INF, TAU, 0, 5.0, np.random.default_rng(1))
        with rosbag.Bag(path) as src, rosbag.Bag(os.path.join(self.dir, "s.bag"), "w") as dst:
            for topic, msg, t in src.read_messages(topics=["shaker/state"]):
                dst.write(topic, msg, t)
        self.refused(os.path.join(self.dir, "s.bag"), "no charge topic")

    def test_too_few_points_to_fit(self):
        path = os.path.join(self.dir, "short.bag")
        write_instrument_bag(path, Q_INF, TAU, 0, 0.25, np.random.default_rng(1))  # 3 readings
        self.refused(path, "too few points")

    def test_truncated_bag_is_reindexed_in_a_copy_and_used(self):
        path = os.path.join(self.dir, "cut.bag")
        write_instrument_bag(path, Q_INF, TAU, 0.01e-6, 30.0, np.random.default_rng(2))
        size = os.path.getsize(path)
        with open(path, "r+b") as f:
            f.truncate(int(size * 0.8))  # the index and the last chunk's tail are gone
        with open(path, "rb") as f:
            before = f.read()
        result = analyse(self.out, path)
        with open(path, "rb") as f:
            self.assertEqual(f.read(), before, "the user's bag was modified")
        a = load_yaml(os.path.join(self.out, "analysis.yaml"))
        self.assertTrue(any("reindexed a copy" in n for n in a["notes"]), a["notes"])
        self.assertLess(a["specific_charge"]["record"]["value"], 30.0)
        self.assertGreater(a["specific_charge"]["points"], 100)
        del result


if __name__ == "__main__":
    unittest.main()
