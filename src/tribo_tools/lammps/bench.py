"""Benchmark: the tribo_rig core against LAMMPS (Debian's lmp) on the same vibrated bed.

Each case runs ours and LAMMPS alternately, several times, and reports medians; ratio_vs_lammps = our ns
per particle-step / LAMMPS's (mechanics only, one core), measured in the same run on the same settled bed.
mechanics_N: our mechanics alone, one thread. full_N: our full physics (charging, the production field on
two threads, Coulomb forces), plus reference_ns_per_particle_step (the every-step direct sum, timed on a
short stretch), field_rms_error (the worst of 20 instants against the direct sum, docs/model.md §4) and
fresh_field_rms_error (the worst over the first 0.1 s of a fresh charging run).
N = 95 and 764 are the 1 g and 8 g beds in the 50 mm cup; N = 10000 is a 105 g bed in a 180 mm cup.
full_N_charged: the same bed charged near saturation, with K_r = 0 (60 s of shaking: where the charged beads
press on the side wall and the step costs most), from a checkpoint that the bench makes once, in stages of
15 s that an interrupted bench resumes from, and keeps in build/bench (delete it to make it again; a kept
bed of another length is refused; the 8 g bed's takes about 2 hours on this 2-core machine). A prefix
fixed_ or block_ chooses the stepper (integration.stepper); a plain name runs the configured one. Every case reports the stepper
and fine_share, the share of bead-steps on the fine (1 µs) level, and touching_share, the share of
bead-steps of beads in a contact at their plan's start (block stepper; −1 for the fixed one): a bead in
contact stays on the fine level whatever the plan.
A charged case also times LAMMPS on the charged bed itself, which its ratio_vs_lammps (the settled bed, a
granular gas) does not: lammps_held_forces_ns_per_particle_step, LAMMPS's mechanics with each bead's Coulomb
force as it was at the checkpoint held on it (fix addforce; the contact load of the charged bed at the cost of
mechanics alone), in the same repetitions, with ratio_vs_lammps_held_forces and the beads at the side wall at
the start and end of LAMMPS's run (the held forces keep them there, or the figure is not the charged bed's);
and lammps_held_charges_ns_per_particle_step, LAMMPS with the beads' charges held and their Coulomb forces
summed over every pair (pair coul/cut; no charge exchange), timed once on a short stretch, with
ratio_vs_lammps_held_charges.
"""
import argparse
import glob
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile

from tribo_tools import UserError
from tribo_tools.lammps import files, peer, runner
from tribo_tools.lammps.ours import command, settled_bed
from tribo_tools.rig import RigValues, executable, field_threads_for, package_root

# s of shaking with K_r = 0 before a charged case: the 8 g bed at 60 s is within ~7% of the charge it tends to
# (Q = 9.3, 12.6, 14.2, 15.0 nC/g at 15, 30, 45, 60 s; docs/performance.md)
CHARGED_SECONDS = {95: 60.0, 764: 60.0}
STAGE_SECONDS = 15.0  # s of sim time per stage of making a charged bed (each kept until the bed is made)
CHARGED_SET = ["--set", "charging.enabled=true", "--set", "charging.relaxation_fraction=0"]

HELD_WARM_STEPS = 1000  # LAMMPS's steps on a charged bed before its timed run (its contact histories form)
HELD_CHARGES_WORK = 10 ** 6  # particle-steps of the held-charges run (every pair each step: about 6 s at 764 beads)
AT_WALL = 1e-5  # m: a bead whose centre is within this of R − r is at the side wall

# the wider cup of the 10000-bead case: a 105 g bed in the 50 mm cup would be 60 mm deep
WIDE_RADIUS = 0.09  # m
WIDE_BEADS = 2000  # beds of more beads than this get the wide cup, and shorter runs


def log(msg):
    print(f"[bench] {msg}", file=sys.stderr, flush=True)


def run_ours(rig, beads, warm_s, timed_s, extra=()):
    """tribo_bench's JSON line for a bed of `beads` beads."""
    cmd = command("tribo_bench", rig, "--bed-mass", str(rig.mass_of_beads(beads)), "--warm", str(warm_s),
                  "--timed", str(timed_s), *extra)
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def charged_file(beads):
    return os.path.join(package_root(), "build", "bench", f"charged_{beads}.ckpt")


def checkpoint_time(path):
    """s: the sim time a checkpoint holds (its third line: time, steps, beads)"""
    with open(path) as f:
        f.readline(), f.readline()
        return float(f.readline().split()[0])


def charged_bed(rig, beads, box, settled, path=None, seconds=None, stage_seconds=STAGE_SECONDS):
    """The charged bed of full_<beads>_charged, made once (the block stepper shakes it) and kept at `path`.
    It is made in stages of about `stage_seconds`, each kept beside it until the last, so that an
    interrupted bench (the 8 g bed takes hours) resumes from the last stage made instead of from the
    settled bed. A kept bed of another length is refused, not used."""
    path = path or charged_file(beads)
    seconds = CHARGED_SECONDS[beads] if seconds is None else seconds
    stages = max(1, math.ceil(seconds / stage_seconds - 1e-9))
    length = seconds / stages
    expected = stages * (length + 1e-6)  # s: each stage is its warm-up and one timed step
    # a stage's name says where it ends and how long the stages are: a bed of another length or staging
    # never takes it up
    stage_files = [f"{path}.{k * length:g}s_in_{length:g}s_stages" for k in range(1, stages + 1)]
    if os.path.exists(path):
        held = checkpoint_time(path)
        if abs(held - expected) > 0.01 * seconds:  # (a bed made in one run, 60.001 s, is the same bed)
            raise UserError(f"{path} holds the bed at t = {held:.6f} s, the charged case's is {expected:.6f} s "
                            f"({seconds:g} s of shaking): delete it to make it again")
        for leftover in glob.glob(glob.escape(path) + ".*s_in_*s_stages*"):  # (cut short after the last stage)
            os.remove(leftover)
        return
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    log(f"charging the {beads}-bead bed for {seconds:g} s of sim time with K_r = 0, once (kept as {path}), "
        f"in {stages} stages of {length:g} s")
    previous = settled
    for k, stage in enumerate(stage_files, 1):
        if not os.path.exists(stage):
            log(f"charging stage {k}/{stages} (an interrupted bench resumes from the last stage made: {stage})")
            # its progress lines (stderr) go straight through; tribo_bench writes the stage whole or not at all
            # (a .partial file, renamed once written)
            cmd = command("tribo_bench", rig, "--bed-mass", str(rig.mass_of_beads(beads)), "--warm", str(length),
                          "--timed", "1e-6", *box, *CHARGED_SET, "--set", "integration.stepper=block",
                          "--settled", previous, "--save", stage, "--progress", "60")
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        previous = stage
    for stage in stage_files[:-1]:
        os.remove(stage)
    os.replace(previous, path)


def side_wall_beads(states, world, radii):
    """How many beads sit at the side wall (centre within AT_WALL of R − r)."""
    return sum(1 for state, r in zip(states, radii)
               if math.hypot(state[0], state[1]) > world.cylinder_radius - r - AT_WALL)


class HeldBed:
    """A charged bed, as LAMMPS runs it: the checkpoint's beads (tribo_bench --export-lammps and
    --export-coulomb) in two working directories, one with the Coulomb forces held (three atomfiles), one
    with the charges (a hybrid data file)."""

    def __init__(self, rig, beads, ours_args, work):
        self.beads = beads
        self.forces_dir = os.path.join(work, f"held_forces_{beads}")
        self.charges_dir = os.path.join(work, f"held_charges_{beads}")
        for d in (self.forces_dir, self.charges_dir):
            os.makedirs(d, exist_ok=True)
        data = os.path.join(self.forces_dir, peer.bed_data_name(beads))
        coulomb_path = os.path.join(work, f"coulomb_{beads}.txt")
        subprocess.run(command("tribo_bench", rig, "--bed-mass", str(rig.mass_of_beads(beads)), "--warm", "0",
                               "--timed", "0.000001", *ours_args, "--export-lammps", data,
                               "--export-coulomb", coulomb_path), check=True, capture_output=True)
        self.data = files.read_data(data)
        coulomb = files.read_coulomb(coulomb_path, beads)
        self.atomfiles = [f"held_f{axis}.txt" for axis in "xyz"]
        for k, name in enumerate(self.atomfiles):
            files.write_atomfile(os.path.join(self.forces_dir, name), [f[k] for f in coulomb.forces],
                                 f"the {'xyz'[k]} component of each bead's Coulomb force, N")
        files.write_data(os.path.join(self.charges_dir, peer.bed_data_name(beads)), self.data, coulomb.charges)
        # every pair: the box's diagonal
        self.cutoff = math.sqrt(sum((hi - lo) ** 2 for lo, hi in self.data.bounds))
        self.radii = [d / 2 for d in self.data.diameters]

    def run_held_forces(self, text, world, timed_steps):
        """LAMMPS's ns per particle-step with the forces held, and the beads at the side wall at its start
        and end."""
        dump = "held_forces_end.dump"
        with open(os.path.join(self.forces_dir, peer.REFERENCE_NAME), "w") as dst:
            dst.write(peer.with_held_forces(text, self.atomfiles)
                      + f"write_dump all custom {dump} id x y z modify format float %.17g\n")
        output = runner.run(peer.REFERENCE_NAME, self.forces_dir,
                            {"N": self.beads, "warm": HELD_WARM_STEPS, "steps": timed_steps})
        end = files.read_dump(os.path.join(self.forces_dir, dump))[-1]
        ids, xs, ys = end.column("id"), end.column("x"), end.column("y")
        positions = [(xs[k], ys[k]) for k in sorted(range(len(ids)), key=ids.__getitem__)]
        return runner.ns_per_particle_step(output), [side_wall_beads(self.data.states, world, self.radii),
                                                     side_wall_beads(positions, world, self.radii)]

    def run_held_charges(self, text):
        """LAMMPS's ns per particle-step with the charges held (every pair's Coulomb force, each step)."""
        with open(os.path.join(self.charges_dir, peer.REFERENCE_NAME), "w") as dst:
            dst.write(peer.with_held_charges(text, self.cutoff))
        steps = max(100, HELD_CHARGES_WORK // self.beads)
        output = runner.run(peer.REFERENCE_NAME, self.charges_dir, {"N": self.beads, "warm": 100, "steps": steps})
        return runner.ns_per_particle_step(output), steps


def box_radius(world, beads):
    """m: the cup of both codes, the reference input's but for the 10^4-bead bed"""
    return WIDE_RADIUS if beads > WIDE_BEADS else world.cylinder_radius


def bed_input(reference_text, world, beads):
    """The reference input with the cup of a bed of `beads` beads."""
    radius = box_radius(world, beads)
    return peer.with_cylinder_radius(reference_text, radius) if radius != world.cylinder_radius else reference_text


def run_lammps(reference_text, world, beads, warm_steps, timed_steps, workdir):
    """LAMMPS's ns per particle-step on the settled bed workdir/beads_N.data, timed after warm_steps."""
    text = bed_input(reference_text, world, beads)
    with open(os.path.join(workdir, peer.REFERENCE_NAME), "w") as dst:
        dst.write(text)
    output = runner.run(peer.REFERENCE_NAME, workdir, {"N": beads, "warm": warm_steps, "steps": timed_steps})
    return runner.ns_per_particle_step(output)


def bench_snapshot(rig, beads, work, reps):
    """Frames per second of tribo_snapshot at 1280x720 on one core (LP_NUM_THREADS=1: Mesa's llvmpipe
    rasterises on one thread), drawing a vibrated bed of `beads` read from a bag."""
    out = os.path.join(work, f"snapshot_{beads}")
    subprocess.run(command("tribo_run", rig, "--bed-mass", str(rig.mass_of_beads(beads)), "--duration", "0.1",
                           "--quiet", "--set", "bed.settle_time_max=0.3", "--out", out), check=True,
                   capture_output=True)
    fps = []
    for rep in range(reps):
        text = subprocess.run([executable("tribo_snapshot"), "--bag", os.path.join(out, "run.bag"), "--out",
                               os.path.join(out, "frame.png"), "--bench", "20"], check=True, capture_output=True,
                              text=True, env=dict(os.environ, LP_NUM_THREADS="1")).stdout
        fps.append(json.loads(text.strip().splitlines()[-1])["frames_per_second"])
    return {"name": f"snapshot_{beads}", "beads": beads, "width": 1280, "height": 720,
            "frames_per_second": round(statistics.median(fps), 3), "repetitions": reps, "threads": 1}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="shorter runs, 3 repetitions (under 5 minutes)")
    ap.add_argument("--out", help="the JSON file to write (default: bench/bench.json in the package)")
    ap.add_argument("--cases", default=None,
                    help="comma-separated; default: all, or without the 10^4-bead cases with --quick")
    args = ap.parse_args(argv)
    if args.cases is None:
        # the 10^4-bead bed alone settles for minutes: --quick leaves it out unless asked for
        big = [] if args.quick else ["mechanics_10000"]
        args.cases = ",".join(["mechanics_95", "mechanics_764"] + big +
                              ["full_95", "full_764"] + ([] if args.quick else ["full_10000"]) +
                              ["block_mechanics_95", "block_mechanics_764", "block_full_95", "block_full_764"] +
                              ([] if args.quick else ["block_full_10000"]) +
                              ["full_95_charged", "block_full_95_charged"] +
                              ([] if args.quick else ["full_764_charged", "block_full_764_charged"]) + ["snapshot_764"])
    try:
        results = bench(args)
        out = args.out or os.path.join(package_root(), "bench", "bench.json")
    except UserError as error:
        print(f"bench: {error}", file=sys.stderr)
        return 1
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    with open(out, "w") as f:
        json.dump({"cases": results}, f, indent=2)
    print(json.dumps({"cases": results}, indent=2))
    log(f"wrote {out}")
    return 0


def bench(args):
    """The cases' figures, one dictionary each."""
    runner.lmp()  # fails at once, not after the first case, when LAMMPS is missing
    rig = RigValues()
    reference = peer.reference_input()
    world = peer.world(reference)
    dt = rig.time_step  # s: our step; both codes run the same number of steps
    results = []
    held_beds = {}  # beads: the charged bed as LAMMPS runs it, and its held-charges figure (once per bed)
    with tempfile.TemporaryDirectory() as work:
        for name in args.cases.split(","):
            # fixed_… and block_… choose the stepper (integration.stepper); a plain name runs the default
            stepper = None
            for prefix in ("fixed", "block"):
                if name.startswith(prefix + "_"):
                    stepper = prefix
            rest = name[len(stepper) + 1 if stepper else 0:]
            charged = rest.endswith("_charged")
            kind, beads = rest[:-len("_charged") if charged else None].rsplit("_", 1)
            beads = int(beads)
            if charged and (kind != "full" or beads not in CHARGED_SECONDS):
                raise UserError(f"unknown case {name}; charged cases are full_95_charged and full_764_charged")
            if kind == "snapshot":
                results.append(bench_snapshot(rig, beads, work, 3 if args.quick else 5))
                log(json.dumps(results[-1]))
                continue
            if kind not in ("mechanics", "full"):
                raise UserError(f"unknown case {name}; cases are [fixed_|block_]mechanics_N, [fixed_|block_]full_N or snapshot_N")
            big = beads > WIDE_BEADS
            reps = 1 if (big and args.quick) else (3 if (args.quick or big) else 5)
            if big:
                # 0.05 s (a period of the 20 Hz shaker) timed after 0.1 s: the bed lands on the plate in it,
                # where its charge moves and its field is summed anew (timed 0.01 s after 0.02 s, the bed was
                # still in its first flight and cost a quarter as much)
                warm_steps, timed_steps = 100000, 50000
            else:
                warm_steps, timed_steps = (200000, 100000) if args.quick else (500000, 200000)
            box = ["--set", f"box.inner_radius={box_radius(world, beads)}"]
            if big:
                box += ["--set", "bed.settle_time_max=0.3"]
            settled_bed(rig, beads, os.path.join(work, peer.bed_data_name(beads)),
                        box + ["--settled", os.path.join(work, f"settled_{beads}.ckpt")])
            ours_args = box + (["--set", "charging.enabled=true", "--name", "full"] if kind == "full" else [])
            if stepper:
                ours_args += ["--set", f"integration.stepper={stepper}"]
            if charged:
                ours_args += CHARGED_SET[2:]
                charged_bed(rig, beads, box, os.path.join(work, f"settled_{beads}.ckpt"))
            # every run of every case with these beads starts from one settled bed, settled once (10^4
            # beads take minutes), which LAMMPS gets too
            ours_args += ["--settled", charged_file(beads) if charged else os.path.join(work, f"settled_{beads}.ckpt")]
            if charged and beads not in held_beds:
                log(f"{name}: the charged bed for LAMMPS (its forces held, and its charges held)")
                held_beds[beads] = [HeldBed(rig, beads, ours_args, work), None]
            held_bed = held_beds[beads][0] if charged else None
            ours, theirs, rtf, rss, errors, fine, touching = [], [], [], [], [], [], []
            held, side_wall = [], []
            for rep in range(reps):
                log(f"{name}: repetition {rep + 1}/{reps}")
                o = run_ours(rig, beads, warm_steps * dt, timed_steps * dt,
                             ours_args + (["--field-error", "20"] if kind == "full" else []))
                if o["beads"] != beads:
                    raise UserError(f"tribo_bench ran {o['beads']} beads, not {beads}: {o}")
                ours.append(o["ns_per_particle_step"])
                rtf.append(o["real_time_factor"])
                rss.append(o["peak_rss_mb"])
                fine.append(o["fine_share"])
                touching.append(o["touching_share"])
                if kind == "full":
                    errors.append(o["field_rms_error"])
                theirs.append(run_lammps(reference, world, beads, warm_steps, timed_steps, work))
                log(f"  ours {ours[-1]:.2f} ns, LAMMPS {theirs[-1]:.2f} ns per particle-step")
                if charged:
                    t, wall_beads = held_bed.run_held_forces(bed_input(reference, world, beads), world, timed_steps)
                    held.append(t)
                    side_wall.append(wall_beads)
                    log(f"  LAMMPS with the Coulomb forces held {t:.2f} ns per particle-step; beads at the side "
                        f"wall {wall_beads[0]} at its start, {wall_beads[1]} at its end")
            ratios = [a / b for a, b in zip(ours, theirs)]
            case = {
                "name": name, "beads": beads, "stepper": o["stepper"],
                # the share of bead-steps on the fine level (1 µs); the rest are closed-form flights
                "fine_share": round(statistics.median(fine), 4),
                # of them, the bead-steps of beads in a contact at their plan's start (block stepper; −1: fixed)
                "touching_share": round(statistics.median(touching), 4),
                "ns_per_particle_step": round(statistics.median(ours), 3),
                "lammps_ns_per_particle_step": round(statistics.median(theirs), 3),
                "ratio_vs_lammps": round(statistics.median(ratios), 4),
                "real_time_factor": round(statistics.median(rtf), 4),
                "peak_rss_mb": round(max(rss), 2),
                "repetitions": reps, "timed_steps": timed_steps, "warm_steps": warm_steps,
            }
            if charged:
                case["lammps_held_forces_ns_per_particle_step"] = round(statistics.median(held), 3)
                case["ratio_vs_lammps_held_forces"] = round(statistics.median(a / b for a, b in zip(ours, held)), 4)
                # (the fewest of the repetitions, at the start and at the end)
                case["lammps_held_forces_side_wall_beads"] = [min(w[k] for w in side_wall) for k in (0, 1)]
                case["lammps_held_forces_warm_steps"] = HELD_WARM_STEPS
                if held_beds[beads][1] is None:
                    log(f"{name}: LAMMPS with the charges held (every pair), a short stretch")
                    held_beds[beads][1] = held_bed.run_held_charges(bed_input(reference, world, beads))
                t, steps = held_beds[beads][1]
                case["lammps_held_charges_ns_per_particle_step"] = round(t, 3)
                case["ratio_vs_lammps_held_charges"] = round(statistics.median(ours) / t, 5)
                case["lammps_held_charges_timed_steps"] = steps
            if kind == "full" and not charged and stepper != "block":  # (the field's figures: once per bed)
                # the reference path (direct sum every step and at every contact), a short stretch after
                # the same (production) warm-up
                short = 20 if big else 2000
                log(f"{name}: reference path, {short} steps")
                ref = run_ours(rig, beads, warm_steps * dt, short * dt, ours_args + ["--timed-path", "reference"])
                case["reference_ns_per_particle_step"] = round(ref["ns_per_particle_step"], 3)
                case["field_rms_error"] = max(errors)
                # and from t = 0 of a fresh charging run, through the first impacts (each adds a good part
                # of the bed's charge; at 10^4 beads the first landing comes after 0.05 s): 1012 steps between
                # instants
                instants = 100
                log(f"{name}: field error over the first {instants * 1012 * dt:.2f} s of a fresh run")
                fresh = run_ours(rig, beads, 0.0, dt, ours_args + ["--field-error", str(instants)])
                case["fresh_field_rms_error"] = fresh["field_rms_error"]
                case["field_split"] = o["field_split"]
                case["field_threads"] = field_threads_for(beads)
            results.append(case)
            log(json.dumps(results[-1]))
    return results
