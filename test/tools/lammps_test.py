"""tribo_tools.lammps and the rig values it takes from config/rig.yaml: a data file written and read back
is the same beads, digit for digit, and tribo_collide reads it so too; the rig values are the yaml's; the
reference input's world is read from its lines, and its edits change those lines alone; scripts/bench's
charged beds are made in stages that an interrupted bench resumes from, and LAMMPS runs them with the
Coulomb forces or charges that tribo_bench exports; scripts/crosscheck's parts, run with distinct seeds,
combine into the one run of all their seeds."""
import math
import os
import shutil
import subprocess
import tempfile
import unittest
from unittest import mock

import yaml

from tribo_tools import UserError
from tribo_tools.lammps import bench, crosscheck, files, peer, runner
from tribo_tools.lammps.ours import command, settled_bed
from tribo_tools.rig import RigValues, package_root

RIG_YAML = os.path.join(package_root(), "config", "rig.yaml")


def awkward_beads(rig):
    """Three of the rig's beads whose states need all 17 digits."""
    states = [(0.1 + 0.2, -1.0 / 3.0, 0.005, 1e-17, -0.25, 2.0 / 7.0, 0.0, 123.456789012345678, -1.5e-300),
              (-0.01, 0.0, 0.0101, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
              (math.pi / 1000, math.e / 1000, 0.02, -0.3, 0.1, 0.05, 7.0, -8.0, 9.0)]
    return files.Beads(diameters=[2 * rig.bead_radius] * 3, densities=[rig.bead_density] * 3, states=states,
                       bounds=((-0.03, 0.03), (-0.03, 0.03), (-0.005, 0.06)), title="lammps_test beads")


class WorkDirTest(unittest.TestCase):
    """A test with a working directory of its own (self.dir, removed after it) and the rig values."""
    prefix = "lammps_test_"

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix=self.prefix)
        self.rig = RigValues()

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)


class LammpsFilesTest(WorkDirTest):

    def test_a_data_file_written_and_read_back_is_the_same_beads(self):
        beads = awkward_beads(self.rig)
        path = os.path.join(self.dir, "beads.data")
        files.write_data(path, beads)
        self.assertEqual(files.read_data(path), beads)

    def test_tribo_collide_reads_the_same_states_from_it(self):
        beads = awkward_beads(self.rig)
        path = os.path.join(self.dir, "beads.data")
        files.write_data(path, beads)
        # no drive, no gravity: at step 0 the core prints the states it read
        out = subprocess.run(command("tribo_collide", self.rig, "--data", path, "--steps", "0", "--set", "gravity=0",
                                     "--set", "shaker.enabled=false"), check=True, capture_output=True,
                             text=True).stdout
        printed = [tuple(float(x) for x in line.split()[2:]) for line in out.splitlines()]
        self.assertEqual(printed, beads.states)

    def test_reads_the_settled_bed_tribo_bench_exports(self):
        path = settled_bed(self.rig, 95, os.path.join(self.dir, "beads_95.data"), ("--set", "bed.settle_time_max=0.2"))
        bed = files.read_data(path)
        self.assertEqual(len(bed.states), 95)
        self.assertEqual(set(bed.diameters), {2 * self.rig.bead_radius})
        self.assertTrue(all(self.rig.bead_radius * 0.99 < s[2] < 0.02 for s in bed.states), "beads above the plate")

    def test_a_wrong_line_is_named_with_its_number(self):
        path = os.path.join(self.dir, "bad.data")
        with open(path, "w") as f:
            f.write("title\n\n1 atoms\n1 atom types\n-1 1 xlo xhi\n-1 1 ylo yhi\n-1 1 zlo zhi\n\n"
                    "Atoms\n\n1 1 0.002 2500 0 0\n")
        with self.assertRaisesRegex(UserError, "bad.data:11: this Atoms line needs 7 numbers, has 6"):
            files.read_data(path)

    def test_dump_frames_are_read_in_order_by_column(self):
        path = os.path.join(self.dir, "heights.dump")
        with open(path, "w") as f:
            for step, zs in ((0, (0.001, 0.002)), (1000, (0.0015, 0.0025))):
                f.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n"
                        f"-1 1\n-1 1\n-1 1\nITEM: ATOMS z\n{zs[0]}\n{zs[1]}\n")
        frames = files.read_dump(path)
        self.assertEqual([f.step for f in frames], [0, 1000])
        self.assertEqual(frames[1].column("z"), [0.0015, 0.0025])


class RigValuesTest(unittest.TestCase):
    def test_the_values_are_the_yamls(self):
        with open(RIG_YAML) as f:
            given = yaml.safe_load(f)
        rig = RigValues()
        self.assertEqual(rig.bead_radius, given["bead"]["diameter"] / 2)
        self.assertEqual(rig.bead_density, given["bead"]["material"]["density"])
        self.assertEqual(rig.gravity, given["gravity"])
        self.assertEqual(rig.amplitude, given["shaker"]["amplitude"])
        self.assertEqual(rig.frequency, given["shaker"]["frequency"])
        self.assertEqual(rig.box_radius, given["box"]["inner_radius"])
        self.assertEqual(rig.time_step, given["integration"]["time_step"])
        self.assertAlmostEqual(rig.bead_mass, given["bead"]["material"]["density"] * math.pi / 6
                               * given["bead"]["diameter"] ** 3, delta=1e-12 * rig.bead_mass)
        self.assertEqual(rig.mass_of_beads(764), 764 * rig.bead_mass)

    def test_a_key_left_out_keeps_the_packages_value(self):
        with tempfile.NamedTemporaryFile("w", suffix=".yaml") as f:
            f.write("bead:\n  diameter: 3.0e-3\n")
            f.flush()
            rig = RigValues(f.name)
        self.assertEqual(rig.bead_radius, 1.5e-3)
        self.assertEqual(rig.time_step, RigValues().time_step)


def commands(text):
    """A LAMMPS input without its comment lines."""
    return "\n".join(line for line in text.splitlines() if not line.startswith("#"))


class PeerInputTest(unittest.TestCase):
    def setUp(self):
        self.text = peer.reference_input()

    def test_the_reference_world_is_the_rigs(self):
        # the benchmark runs our core on rig.yaml beside LAMMPS on its input: the same bed only if so
        world, rig = peer.world(self.text), RigValues()
        self.assertEqual((world.time_step, world.gravity, world.wiggle_amplitude, world.wiggle_frequency,
                          world.cylinder_radius),
                         (rig.time_step, rig.gravity, rig.amplitude, rig.frequency, rig.box_radius))

    def test_the_plate_starts_at_rest_at_its_lowest(self):
        world = peer.world(self.text)
        self.assertEqual(world.plate_height(0.0), -world.wiggle_amplitude)
        self.assertAlmostEqual(world.plate_height(0.5 * world.wiggle_period), world.wiggle_amplitude, delta=1e-15)
        self.assertIn(f"shaker.phase={-math.pi / 2!r}", world.our_overrides())

    def test_edits_change_their_lines_alone(self):
        lines = set(self.text.splitlines())
        for edited, gone in ((peer.without_wiggle(self.text), 2), (peer.without_gravity(self.text), 1),
                             (peer.keeping_data_velocities(self.text), 1),
                             (peer.with_cylinder_radius(self.text, 0.09), 1),
                             # the velocity line; and the atom style and both pair lines
                             (peer.with_held_forces(self.text, ["a", "b", "c"]), 1),
                             (peer.with_held_charges(self.text, 0.3), 4)):
            self.assertEqual(len(lines - set(edited.splitlines())), gone, edited)
        self.assertNotIn("wiggle", commands(peer.without_wiggle(self.text)))
        self.assertEqual(peer.world(peer.with_cylinder_radius(self.text, 0.09)).cylinder_radius, 0.09)

    def test_a_missing_line_is_refused(self):
        with self.assertRaisesRegex(UserError, "fix gravity"):
            peer.without_gravity(peer.without_gravity(self.text))
        with self.assertRaisesRegex(UserError, "timestep"):
            peer.world(self.text.replace("timestep", "# timestep"))

    def test_model_matched_lines_give_our_damping_and_keep_the_world(self):
        constants = {"bead_bead.damping_alpha": 0.2, "bead_box.damping_alpha": 0.6,
                     "bead_box.youngs_eff": 1.6e9, "bead_box.shear_eff": 2.8e8}
        matched = peer.model_matched_input(self.text, constants)
        self.assertEqual(commands(matched).count("limit_damping"), 3)
        self.assertEqual(peer.world(matched), peer.world(self.text))
        for alpha in (0.2, 0.6):
            self.assertAlmostEqual(peer.tsuji_polynomial(peer.lammps_restitution_for(alpha)), alpha, delta=1e-12)



class HeldBedTest(WorkDirTest):
    """scripts/bench runs LAMMPS on a charged bed with its Coulomb forces held, or its charges: the forces
    tribo_bench exports are the ones LAMMPS's own pair coul/cut sums from the exported charges, and the
    edited input holds them on the beads they belong to."""
    prefix = "held_bed_test_"

    def test_lammps_sums_the_exported_charges_to_the_exported_forces(self):
        args = ["--set", "bed.settle_time_max=0.2", "--set", "charging.enabled=true",
                "--set", "charging.initial_charge=2e-10"]
        bed = bench.HeldBed(self.rig, 95, args, self.dir)
        coulomb = files.read_coulomb(os.path.join(self.dir, "coulomb_95.txt"), 95)
        self.assertEqual(coulomb.charges, [2e-10] * 95)
        with open(os.path.join(bed.charges_dir, "forces.in"), "w") as f:
            f.write(f"units si\natom_style hybrid sphere charge\nboundary f f f\nnewton off\n"
                    f"read_data {peer.bed_data_name(95)}\npair_style coul/cut {bed.cutoff!r}\npair_coeff * *\n"
                    f"neighbor 0.0005 bin\nrun 0\n"
                    f"write_dump all custom forces.dump id fx fy fz modify format float %.17g\n")
        runner.run("forces.in", bed.charges_dir)
        frame = files.read_dump(os.path.join(bed.charges_dir, "forces.dump"))[-1]
        theirs = {int(i): (fx, fy, fz) for i, fx, fy, fz in frame.rows}
        self.assertEqual(sorted(theirs), list(range(1, 96)))
        for i, ours in enumerate(coulomb.forces, 1):
            # the two codes' Coulomb constants differ by 5e-6 (LAMMPS's si units: 8.9876e9)
            self.assertLess(math.dist(theirs[i], ours), 2e-5 * math.hypot(*ours), f"bead {i}")

    def test_a_wrong_coulomb_line_is_named_with_its_number(self):
        path = os.path.join(self.dir, "coulomb.txt")
        with open(path, "w") as f:
            f.write("# id charge fx fy fz\n1 1e-10 0 0 0\n2 1e-10 zero 0 0\n")
        with self.assertRaisesRegex(UserError, "coulomb.txt:3: expected 'id charge fx fy fz' for atom 2"):
            files.read_coulomb(path, 2)
        with self.assertRaisesRegex(UserError, "holds 1 beads, not 2"):
            with open(path, "w") as f:
                f.write("1 1e-10 0 0 0\n")
            files.read_coulomb(path, 2)

    def test_the_held_forces_act_on_their_own_beads(self):
        world = peer.world(peer.reference_input())
        beads = files.Beads(diameters=[2 * self.rig.bead_radius] * 3, densities=[self.rig.bead_density] * 3,
                            states=[(-0.01, 0.0, 0.02) + (0.0,) * 6, (0.0, 0.01, 0.03) + (0.0,) * 6,
                                    (0.01, 0.0, 0.04) + (0.0,) * 6],
                            bounds=((-0.03, 0.03), (-0.03, 0.03), (-0.005, 0.06)))  # in the air, apart
        files.write_data(os.path.join(self.dir, peer.bed_data_name(3)), beads)
        held = [(1e-5, -2e-5, 3e-5), (-4e-6, 5e-6, -6e-6), (7e-7, 8e-7, 9e-7)]  # N
        names = [f"held_f{axis}.txt" for axis in "xyz"]
        for k, name in enumerate(names):
            files.write_atomfile(os.path.join(self.dir, name), [f[k] for f in held], "test forces")
        with open(os.path.join(self.dir, "held.in"), "w") as f:
            f.write(peer.with_held_forces(peer.reference_input(), names)
                    + "write_dump all custom forces.dump id fx fy fz modify format float %.17g\n")
        runner.run("held.in", self.dir, {"N": 3, "warm": 0, "steps": 0})
        frame = files.read_dump(os.path.join(self.dir, "forces.dump"))[-1]
        weight = self.rig.bead_density * 4 / 3 * math.pi * self.rig.bead_radius ** 3 * world.gravity  # N
        for i, fx, fy, fz in frame.rows:
            expected = held[int(i) - 1]
            self.assertAlmostEqual(fx, expected[0], delta=1e-15)
            self.assertAlmostEqual(fy, expected[1], delta=1e-15)
            self.assertAlmostEqual(fz, expected[2] - weight, delta=1e-15)


class ChargedBedTest(WorkDirTest):
    """scripts/bench's charged beds take hours to make (the 8 g bed): they are made in stages, each kept
    whole until the last, so that an interrupted bench resumes from the last stage made."""

    prefix = "charged_bed_test_"

    def setUp(self):
        super().setUp()
        self.path = os.path.join(self.dir, "charged_95.ckpt")
        self.settled = os.path.join(self.dir, "settled_95.ckpt")  # (settled and written by the first stage)
        self.args = (self.rig, 95, ["--set", "bed.settle_time_max=0.2"], self.settled, self.path, 0.003, 0.001)
        self.stages = [self.path + f".{t}s_in_0.001s_stages" for t in ("0.001", "0.002", "0.003")]

    def test_an_interrupted_making_resumes_from_the_last_stage(self):
        real_run = subprocess.run
        calls = []

        def cut_short_in_the_second_stage(cmd, **kwargs):
            calls.append(cmd)
            if len(calls) == 2:  # as tribo_bench leaves a save cut short: a part-written .partial beside it
                with open(cmd[cmd.index("--save") + 1] + ".partial", "w") as f:
                    f.write("tribo_rig_checkpoint 3\ntime_steps_beads 3\n")
                raise KeyboardInterrupt
            return real_run(cmd, **kwargs)

        def recorded(cmd, **kwargs):
            calls.append(cmd)
            return real_run(cmd, **kwargs)

        with mock.patch.object(bench.subprocess, "run", side_effect=cut_short_in_the_second_stage):
            with self.assertRaises(KeyboardInterrupt):
                bench.charged_bed(*self.args)
        self.assertTrue(os.path.exists(self.stages[0]))
        self.assertFalse(os.path.exists(self.stages[1]))
        self.assertFalse(os.path.exists(self.path))

        calls.clear()
        with mock.patch.object(bench.subprocess, "run", side_effect=recorded):
            bench.charged_bed(*self.args)
        self.assertEqual(len(calls), 2, "stages 2 and 3 only")
        self.assertEqual(calls[0][calls[0].index("--settled") + 1], self.stages[0])
        self.assertEqual(calls[1][calls[1].index("--settled") + 1], self.stages[1])
        self.assertEqual(sorted(os.listdir(self.dir)), ["charged_95.ckpt", "settled_95.ckpt"])
        self.assertAlmostEqual(bench.checkpoint_time(self.path), 3 * (0.001 + 1e-6), delta=1e-9)

        calls.clear()
        with mock.patch.object(bench.subprocess, "run", side_effect=recorded):
            bench.charged_bed(*self.args)
        self.assertEqual(calls, [], "a bed made once is kept")

    def test_a_kept_bed_of_another_length_is_refused(self):
        bench.charged_bed(*self.args)
        longer = self.args[:5] + (0.006, 0.001)
        with self.assertRaisesRegex(UserError, "holds the bed at t = 0.003003 s.*delete it"):
            bench.charged_bed(*longer)


if __name__ == "__main__":
    unittest.main()



class CrosscheckReportTest(WorkDirTest):
    """scripts/crosscheck --out and --combine: the parts' seeds put together compare as one run of them all."""
    SETTINGS = {"ours": "side wall curved as LAMMPS zcylinder", "lammps": "peer", "seeds": 3, "warm_s": 2.0,
                "sample_s": 2.0}

    def part(self, name, seeds, offset, settings=None):
        # ours `offset` m above LAMMPS on both figures, with a spread between seeds
        spread = [1e-4 * ((7 * s) % 5) for s in seeds]
        runs = {95: {"seeds": list(seeds), "lm": [5e-3 + d for d in spread], "lp": [13e-3 + d for d in spread],
                     "om": [5e-3 + offset + d for d in spread], "op": [13e-3 + offset + d for d in spread]}}
        path = os.path.join(self.dir, name)
        crosscheck.write_report(path, settings or self.SETTINGS, runs)
        return path, runs[95]

    def test_the_parts_combine_into_the_run_of_all_their_seeds(self):
        a, ra = self.part("a.json", [1, 2, 3], 0.0)
        b, rb = self.part("b.json", [4, 5, 6], 0.0)
        settings, runs = crosscheck.combined([a, b])
        self.assertEqual(runs[95]["seeds"], [1, 2, 3, 4, 5, 6])
        for key in crosscheck.FIGURES:
            self.assertEqual(runs[95][key], ra[key] + rb[key])
        self.assertEqual(settings["seeds"], 6)
        # equal codes agree; ours 1 mm higher on every seed does not
        self.assertEqual(crosscheck.main(["--combine", a, b]), 0)
        c, _ = self.part("c.json", [1, 2, 3], 1e-3)
        d, _ = self.part("d.json", [4, 5, 6], 1e-3)
        self.assertEqual(crosscheck.main(["--combine", c, d]), 1)

    def test_parts_of_different_checks_or_with_the_same_seeds_are_refused(self):
        a, _ = self.part("a.json", [1, 2, 3], 0.0)
        again, _ = self.part("again.json", [3, 4, 5], 0.0)
        with self.assertRaisesRegex(UserError, r"repeats seeds \[3\]"):
            crosscheck.combined([a, again])
        other, _ = self.part("other.json", [4, 5, 6], 0.0, dict(self.SETTINGS, warm_s=5.0))
        with self.assertRaisesRegex(UserError, "other settings"):
            crosscheck.combined([a, other])
        broken = os.path.join(self.dir, "broken.json")
        with open(broken, "w") as f:
            f.write("{}")
        with self.assertRaisesRegex(UserError, "cannot read .*broken.json as a crosscheck report"):
            crosscheck.combined([a, broken])
