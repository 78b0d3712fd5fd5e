"""Cross-check with the peer: the same settled bed (mechanics only) in LAMMPS and in our core, 2 s of
vibration sampled after 2 s of warm-up; the time-averaged mean and 95th-percentile bead-centre heights
above the plate's mean position agree or not. Each code runs several independent beds (seeds); the
error is the spread between them (block averages of one run underestimate it: the bed fluctuates
slowly). LAMMPS runs the reference input with docs/model.md's contact law (peer.py) unless told otherwise,
and our side wall takes the curvature of LAMMPS's zcylinder (R_eff = 1.02 R), which LAMMPS cannot
drop, unless --side-wall flat (docs/model.md's flat wall).

Why 2 s of warm-up: a settled bed starts in lockstep, every bead bouncing like one ball on the plate,
and that ball's motion is chaotic: a change of 1e-4 in e moves the 0.5-1.0 s mean height of the 1 g
bed by 1-3 mm, in every seed alike (the seeds' small random velocities do not yet tell them apart).
A sample that starts before the bed has forgotten that start compares two chaotic transients, not two
beds. By 1.5 s the beds of both codes are in their steady state.

--out writes each seed's figures to a report; --combine puts the reports of parts run with distinct seeds
(--first-seed) together and compares their seeds as one run."""
import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

from tribo_tools import UserError
from tribo_tools.lammps import peer, runner
from tribo_tools.lammps.files import read_dump
from tribo_tools.lammps.ours import command, set_args, settled_bed
from tribo_tools.rig import RigValues

HEIGHT_SAMPLE_INTERVAL = 1e-3  # s: tribo_bench --heights writes a line every 1 ms; LAMMPS dumps as often


def log(message):
    print(f"[crosscheck] {message}", file=sys.stderr, flush=True)


def p95(values):
    v = sorted(values)
    return v[min(len(v) - 1, math.ceil(0.95 * len(v)) - 1)]


# A settled bed at rest bounces in lockstep: identical beads stay identical until contacts break the
# symmetry, and in a sub-monolayer (1 g) that can take longer than the whole sample. Both codes start
# from the same seeded random velocities instead (m/s, uniform per component), so that both sample a
# desynchronised bed, as a real one is.
JITTER = 0.01


def lammps_heights(rig, world, beads, warm_s, sample_s, work, seed, peer_text):
    """Per dump frame of the sample, the mean and 95th-percentile bead height (m above the plate's mean
    position) in LAMMPS."""
    # settled in the peer's cup, so that the data file's box holds it (the drive's phase left at 0: the bed
    # settles on the plate at 0, where LAMMPS's plate starts)
    settled_bed(rig, beads, os.path.join(work, peer.bed_data_name(beads)),
                ("--jitter", str(JITTER), "--set", f"bed.seed={seed}",
                 "--set", f"box.inner_radius={world.cylinder_radius!r}"))
    with open(os.path.join(work, peer.REFERENCE_NAME), "w") as dst:
        dst.write(peer.keeping_data_velocities(peer_text))
    shutil.copy(peer.input_path(peer.HEIGHTS_NAME), work)
    runner.run(peer.HEIGHTS_NAME, work, {"N": beads, "warm": int(warm_s / world.time_step), "steps": 0,
                                         "every": round(HEIGHT_SAMPLE_INTERVAL / world.time_step),
                                         "sample": int(sample_s / world.time_step)})
    means, p95s = [], []
    for frame in read_dump(os.path.join(work, "heights.dump"))[1:]:  # the first is the sample run's start
        z = [height - world.wiggle_amplitude for height in frame.column("z")]  # LAMMPS's z is ours + A
        means.append(statistics.fmean(z))
        p95s.append(p95(z))
    return means, p95s


def our_heights(rig, world, beads, warm_s, sample_s, work, seed, extra=()):
    """The same in our core (tribo_bench --heights), in the peer's world."""
    path = os.path.join(work, "ours.txt")
    subprocess.run(command("tribo_bench", rig, "--bed-mass", str(rig.mass_of_beads(beads)), "--warm", str(warm_s),
                           "--timed", str(sample_s), "--heights", path, "--jitter", str(JITTER),
                           "--set", f"bed.seed={seed}", *set_args(world.our_overrides()), *extra),
                   check=True, capture_output=True)
    means, p95s = [], []
    for line in open(path):
        if line.startswith("#"):
            continue
        t, mean, q95, _ = map(float, line.split())
        means.append(mean)
        p95s.append(q95)
    return means, p95s


def seed_mean(values):
    """Mean over independent runs and its standard error."""
    return statistics.fmean(values), statistics.stdev(values) / math.sqrt(len(values))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="2 seeds and 0.5 s sampled instead of 4 and 2 s")
    ap.add_argument("--beads", default="95,764")
    ap.add_argument("--seeds", type=int, help="independent beds per code (default 4, --quick 2)")
    ap.add_argument("--first-seed", type=int, default=1, help="bed.seed of the first bed (default 1)")
    ap.add_argument("--peer", choices=("model", "reference"), default="model",
                    help="LAMMPS with docs/model.md's contact law (tribo_tools.lammps.peer, default) or the "
                         "reference input as shipped")
    ap.add_argument("--lammps-input", help="a variant of the reference input for LAMMPS (to probe a difference; "
                    "overrides --peer)")
    ap.add_argument("--warm", type=float, default=2.0, help="s of vibration before the sample (default 2)")
    ap.add_argument("--side-wall", choices=("peer", "flat"), default="peer",
                    help="our side wall's contact law: LAMMPS's zcylinder curvature (default) or docs/model.md's flat wall")
    ap.add_argument("--ours-set", action="append", default=[], metavar="KEY=VALUE",
                    help="a rig.yaml override for our runs only (to probe a difference; repeatable)")
    ap.add_argument("--out", metavar="REPORT", help="also write each seed's figures to this JSON report")
    ap.add_argument("--combine", nargs="+", metavar="REPORT",
                    help="run nothing: put together the --out reports of parts run with distinct seeds and the "
                         "same settings, and compare all their seeds as one run")
    args = ap.parse_args(argv)
    try:
        if args.combine:
            given = [flag for flag, value in (("--quick", args.quick), ("--seeds", args.seeds),
                                              ("--lammps-input", args.lammps_input), ("--ours-set", args.ours_set))
                     if value]
            if given:
                raise UserError(f"--combine runs nothing, so {', '.join(given)} would not apply: the parts' "
                                "reports hold how they were run")
            settings, runs = combined(args.combine)
            print_header(settings)
            print_table_head()
            ok = all([print_rows(beads, r) for beads, r in runs.items()])
            if args.out:
                write_report(args.out, settings, runs)
            return 0 if ok else 1
        seeds = args.seeds or (2 if args.quick else 4)
        if seeds < 2:
            raise UserError("--seeds must be at least 2 (the error is the spread between seeds)")
        return compare(args, seeds)
    except UserError as error:
        print(f"crosscheck: {error}", file=sys.stderr)
        return 1


FIGURES = ("lm", "lp", "om", "op")  # per seed, m: LAMMPS's mean and p95 height, then ours


def print_header(settings):
    print(f"ours: {settings['ours']}")
    print(f"LAMMPS: {settings['lammps']}")
    print(f"{settings['seeds']} seeds per code, {settings['sample_s']} s sampled after {settings['warm_s']} s, "
          "heights above the plate's mean position")


def print_table_head():
    print("| beads | quantity | LAMMPS (mm) | tribo_rig (mm) | difference (mm) | 2 sigma (mm) | agree |")
    print("|---|---|---|---|---|---|---|")


def print_rows(beads, r):
    """The table's rows of one bed's runs {"seeds": [...], "lm": [...], ...}; whether both figures agree."""
    ok = True
    for label, a, b in (("mean height", r["lm"], r["om"]), ("95th percentile", r["lp"], r["op"])):
        (ma, ea), (mb, eb) = seed_mean(a), seed_mean(b)
        sigma2 = 2 * math.hypot(ea, eb)
        agree = abs(ma - mb) <= sigma2
        ok &= agree
        print(f"| {beads} | {label} | {1e3 * ma:.3f} | {1e3 * mb:.3f} | {1e3 * (mb - ma):+.3f} | "
              f"{1e3 * sigma2:.3f} | {'yes' if agree else 'NO'} |", flush=True)
    return ok


def write_report(path, settings, runs):
    with open(path, "w") as f:
        json.dump({"settings": settings, "runs": {str(beads): r for beads, r in runs.items()}}, f, indent=1)


def combined(paths):
    """The settings and the runs of the reports at `paths`, their seeds put together: UserError unless they
    were run with the same settings and distinct seeds."""
    settings, runs = None, {}
    for path in paths:
        try:
            with open(path) as f:
                report = json.load(f)
            part_settings = report["settings"]
            part_runs = {int(beads): r for beads, r in report["runs"].items()}
            for r in part_runs.values():
                if any(len(r[key]) != len(r["seeds"]) for key in FIGURES):
                    raise KeyError("a figure per seed")
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as error:
            raise UserError(f"--combine: cannot read {path} as a crosscheck report ({error})")
        same = {key: part_settings.get(key) for key in ("ours", "lammps", "warm_s", "sample_s")}
        if settings is None:
            settings, first = dict(part_settings, seeds=0), path
        elif same != {key: settings.get(key) for key in same}:
            raise UserError(f"--combine: {path} was run with other settings than {first} ({same}); only parts of "
                            "one check combine")
        elif sorted(part_runs) != sorted(runs):
            raise UserError(f"--combine: {path} has beds {sorted(part_runs)}, {first} {sorted(runs)}")
        for beads, r in part_runs.items():
            into = runs.setdefault(beads, {"seeds": [], **{key: [] for key in FIGURES}})
            shared = set(into["seeds"]) & set(r["seeds"])
            if shared:
                raise UserError(f"--combine: {path} repeats seeds {sorted(shared)[:5]} of {beads} beads; run the "
                                "parts with distinct --first-seed")
            for key in ("seeds",) + FIGURES:
                into[key] += r[key]
    settings["seeds"] = min(len(r["seeds"]) for r in runs.values())
    return settings, runs


def compare(args, seeds):
    rig = RigValues()
    warm, sample = args.warm, (0.5 if args.quick else 2.0)
    if args.lammps_input:
        peer_text = peer.read_input(args.lammps_input)
    else:
        peer_text = peer.peer_input(args.peer, peer.reference_input(), rig)
    world = peer.world(peer_text)  # the world of the input LAMMPS runs, which ours is given too
    ours_set = list(args.ours_set)
    if args.side_wall == "peer":
        ours_set.append(f"box.side_wall_contact_radius={peer.side_wall_contact_radius(peer_text)!r}")
    peer_name = args.lammps_input or ("the reference input as shipped" if args.peer == "reference"
                                      else "the reference input with docs/model.md's contact law (peer.py)")
    settings = {"ours": ('side wall curved as LAMMPS zcylinder' if args.side_wall == 'peer' else 'flat side wall')
                        + (f", {' '.join(ours_set)}" if ours_set else ""),
                "lammps": peer_name, "seeds": seeds, "warm_s": warm, "sample_s": sample}
    print_header(settings)
    print_table_head()
    all_runs, ok = {}, True
    for beads in map(int, args.beads.split(",")):
        runs = all_runs[beads] = {"seeds": [], **{key: [] for key in FIGURES}}
        for seed in range(args.first_seed, args.first_seed + seeds):
            with tempfile.TemporaryDirectory() as work:
                log(f"{beads} beads, seed {seed}: LAMMPS")
                lm, lp = lammps_heights(rig, world, beads, warm, sample, work, seed, peer_text)
                log(f"{beads} beads, seed {seed}: tribo_rig")
                om, op = our_heights(rig, world, beads, warm, sample, work, seed, set_args(ours_set))
            runs["seeds"].append(seed)
            for key, series in zip(FIGURES, (lm, lp, om, op)):
                runs[key].append(statistics.fmean(series))
            log(f"{beads} beads, seed {seed}: mean {1e3 * runs['lm'][-1]:.3f} / {1e3 * runs['om'][-1]:.3f} mm, "
                f"p95 {1e3 * runs['lp'][-1]:.3f} / {1e3 * runs['op'][-1]:.3f} mm (LAMMPS / ours)")
        if args.out:
            write_report(args.out, settings, all_runs)  # after every bed: a cut-short run keeps what it has
        ok &= print_rows(beads, runs)
    return 0 if ok else 1
