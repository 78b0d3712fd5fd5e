"""scripts/stepper_check: the block stepper against the fixed one on whole beds (docs/physics.md, "Block
time steps"), or, with --against KEY=VALUE, the fixed path against itself with those settings (does a
setting change the bed beyond the spread between seeds?). For each bed, independent seeds are run on both
paths with tribo_run, full physics, and the tools' own analysis reads each bag: the time-averaged mean and
95th-percentile bead heights, the bead-bead and bead-plate collision rates N_pp and N_pw, the side-wall rate,
K_pw = N_pw/(N_pp + N_pw) and the specific charge Q(t) at 2, 5 and 10 s. The rates and heights are those of
the shaken bed from --steady-from (2 s) on: a settled 1 g bed is one layer of beads at rest at one height,
and its first second of shaking is all of them bouncing in step until that breaks up, which rounding sets
(the fixed path itself, its settled heights moved by 1e-15 m, changes that second's plate rate by 1–4% at
6–8σ; docs/physics.md). Q(t) counts from the start. Each figure's two means must agree within 2σ of their
difference (σ from the spread between seeds). Prints a table (markdown) and writes a JSON file; exit 1 if a
figure disagrees. --first-seed and --combine run a long check in parts (on one machine or several) and
compare the parts' runs as one.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile

import numpy as np

from tribo_tools import UserError
from tribo_tools.analysis import analyse
from tribo_tools.rig import RigValues, executable

TIMES = (2.0, 5.0, 10.0)  # s of shaking: Q(t)


def run(bed_mass, seed, duration, path_sets, out, sets=()):
    cmd = [executable("tribo_run"), "--bed-mass", str(bed_mass), "--duration", str(duration), "--seed", str(seed),
           "--quiet", "--checkpoint-every", "0", "--out", out]
    for kv in list(sets) + list(path_sets):  # the path's own settings last: they win
        cmd += ["--set", kv]
    subprocess.run(cmd, check=True)
    return os.path.join(out, "run.bag")


def figures(bag, rig, duration, steady_from=0.0):
    a = analyse([bag], rig, steady_from=steady_from)
    r = a.results
    col, h = r["collisions"], r["heights"]
    out = {
        "height_mean_mm": 1e3 * h["mean"]["value"],
        "height_p95_mm": 1e3 * h["p95"]["value"],
        "N_pp_per_s": col["bead_bead"]["rate"]["value"],
        "N_pw_per_s": col["bead_plate"]["rate"]["value"],
        "side_wall_per_s": col["bead_side_wall"]["rate"]["value"],
        "K_pw": col["K_pw"]["value"],
    }
    # Q(t) from the bag's bed/charge, in nC/g
    from tribo_tools.bags import read_bags
    data = read_bags([bag])
    t, q, m = data.bed_charge["t"], data.bed_charge["bead_charge"], data.bed_charge["bed_mass"]
    start = r["start"]["value"]
    for at in TIMES:
        if at <= duration + 1e-9 and np.any(q != 0):
            k = int(np.argmin(np.abs(t - (start + at))))
            out[f"Q_{at:g}s_nC_per_g"] = 1e6 * float(q[k] / m[k])
    return out


def compare(samples_a, samples_b):
    """(mean a, mean b, difference, sigma of the difference, within 2 sigma)."""
    ma, mb = statistics.mean(samples_a), statistics.mean(samples_b)
    se2 = statistics.variance(samples_a) / len(samples_a) + statistics.variance(samples_b) / len(samples_b)
    sigma = math.sqrt(se2)
    return ma, mb, mb - ma, sigma, abs(mb - ma) <= 2 * sigma


def setting(text):
    """A KEY=VALUE override, checked for its form here (tribo_run checks the key and the value)."""
    key, eq, value = text.partition("=")
    if not eq or not key.strip() or not value.strip():
        raise argparse.ArgumentTypeError(f"'{text}' is not KEY=VALUE (e.g. integration.time_step=2e-6)")
    return text


def paths(against):
    """The two paths as (label, settings): the fixed and block steppers, or the fixed path without and with
    the --against settings."""
    if not against:
        return [("fixed", ["integration.stepper=fixed"]), ("block", ["integration.stepper=block"])]
    return [("fixed", ["integration.stepper=fixed"]),
            ("fixed, " + " ".join(against), ["integration.stepper=fixed"] + list(against))]


def report_lines(first, second, per_bed):
    """The comparison of each bed's figures: (report entries, table lines, how many disagree). per_bed:
    [(bed kg, [first path's figures per seed], [second path's …])]."""
    report, failed = [], 0
    lines = [f"| bed | figure | {first} | {second} | second − first | σ | within 2σ |",
             "|---|---|---|---|---|---|---|"]
    for bed, runs_a, runs_b in per_bed:
        for key in runs_a[0]:
            if any(key not in f for f in runs_a + runs_b):  # Q(t) of a run without charge
                print(f"[stepper_check] {key}: not in every run of both paths, left out", file=sys.stderr)
                continue
            a = [f[key] for f in runs_a]
            b = [f[key] for f in runs_b]
            ma, mb, diff, sigma, ok = compare(a, b)
            failed += not ok
            report.append({"bed_kg": bed, "figure": key, "first": first, "second": second, "first_values": a,
                           "second_values": b, "first_mean": ma, "second_mean": mb, "sigma": sigma,
                           "within_2_sigma": ok})
            lines.append(f"| {1e3 * bed:g} g | {key} | {ma:.4g} | {mb:.4g} | {diff:+.3g} | {sigma:.3g} | "
                         f"{'yes' if ok else 'NO'} |")
    return report, lines, failed


def combined(files):
    """The runs of several reports of the same check (the same beds, paths, duration and window, distinct
    seeds), as (first, second, per_bed, seed_list, duration, steady_from), the parts' runs and seeds in the
    order given: a long check run in parts, on one machine or on several."""
    parts = []
    for name in files:
        try:
            with open(name) as f:
                parts.append((name, json.load(f)))
        except (OSError, ValueError) as error:
            raise UserError(f"--combine: cannot read {name} as a stepper_check report ({error})")
    name0, r0 = parts[0]
    seen = {}
    for name, r in parts:
        if not isinstance(r, dict) or "seed_list" not in r or not r.get("figures"):
            raise UserError(f"--combine: {name} does not name its seeds and figures (a report written before "
                            "--first-seed, or not a stepper_check report)")
        if r.get("steady_from_s", 0.0) != r0.get("steady_from_s", 0.0):
            raise UserError(f"--combine: {name} counts rates and heights from {r.get('steady_from_s', 0.0):g} s, "
                            f"{name0} from {r0.get('steady_from_s', 0.0):g} s; only one window combines")
        if r["duration_s"] != r0["duration_s"]:
            raise UserError(f"--combine: {name} ran {r['duration_s']:g} s, {name0} {r0['duration_s']:g} s; "
                            "only runs of one duration combine")
        paths_of = {(e["first"], e["second"]) for e in r["figures"]}
        if paths_of != {(e["first"], e["second"]) for e in r0["figures"]}:
            raise UserError(f"--combine: {name} compares {sorted(paths_of)}, {name0} other paths")
        seeds = set(r["seed_list"])
        for e in r["figures"]:
            if len(e["first_values"]) != len(r["seed_list"]) or len(e["second_values"]) != len(r["seed_list"]):
                raise UserError(f"--combine: {name} names {len(r['seed_list'])} seeds but holds "
                                f"{len(e['first_values'])} and {len(e['second_values'])} runs of {e['figure']}")
        for other, other_seeds in seen.items():
            if seeds & other_seeds:
                raise UserError(f"--combine: {name} and {other} share seeds {sorted(seeds & other_seeds)[:5]}; "
                                "each part must run its own (--first-seed)")
        seen[name] = seeds
    first, second = r0["figures"][0]["first"], r0["figures"][0]["second"]
    beds = []
    for e in r0["figures"]:
        if e["bed_kg"] not in beds:
            beds.append(e["bed_kg"])
    per_bed = []
    for bed in beds:
        figures_of = [e["figure"] for e in r0["figures"] if e["bed_kg"] == bed]
        runs = ([], [])
        for name, r in parts:
            entries = {e["figure"]: e for e in r["figures"] if e["bed_kg"] == bed}
            if set(entries) != set(figures_of):
                raise UserError(f"--combine: {name} has other figures or beds than {name0}")
            for side, key in ((0, "first_values"), (1, "second_values")):
                for k in range(len(entries[figures_of[0]][key])):
                    runs[side].append({fig: entries[fig][key][k] for fig in figures_of})
        per_bed.append((bed, runs[0], runs[1]))
    seed_list = [seed for name, r in parts for seed in r["seed_list"]]
    return first, second, per_bed, seed_list, r0["duration_s"], r0.get("steady_from_s", 0.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--beds", help="bed masses, kg (default: the 1 g and 8 g beds)")
    ap.add_argument("--seeds", type=int, help="independent beds per path (default 4)")
    ap.add_argument("--first-seed", type=int,
                    help="the first seed (default 1): seeds first-seed … first-seed + seeds − 1, so that a long "
                    "check can run in parts, to be put together with --combine")
    ap.add_argument("--duration", type=float, help="s of shaking per run (default 10)")
    ap.add_argument("--steady-from", type=float, metavar="S",
                    help="s of shaking from which the collision rates and heights count (default 2: after the "
                    "settled layer's bouncing in step has broken up); Q(t) counts from the start")
    ap.add_argument("--out", default="stepper_check.json")
    ap.add_argument("--set", action="append", metavar="KEY=VALUE",
                    type=setting, help="a configuration override for both paths (repeatable), e.g. "
                    "charging.enabled=false")
    ap.add_argument("--against", action="append", metavar="KEY=VALUE", type=setting,
                    help="compare the fixed path with the fixed path under this override (repeatable), e.g. "
                    "integration.time_step=2e-6, instead of the fixed stepper with the block one")
    ap.add_argument("--combine", nargs="+", metavar="REPORT",
                    help="run nothing: put together the reports (--out files) of parts of one check, run with "
                    "distinct seeds, and compare their runs as one")
    args = ap.parse_args(argv)
    run_options = {"--beds": "beds", "--seeds": "seeds", "--first-seed": "first_seed", "--duration": "duration",
                   "--steady-from": "steady_from", "--set": "set", "--against": "against"}
    given = [flag for flag, name in run_options.items() if getattr(args, name) is not None]
    if args.combine and given:
        print(f"stepper_check: --combine runs nothing, so {', '.join(given)} would not apply: the parts' reports "
              "say how they ran", file=sys.stderr)
        return 1
    defaults = {"beds": "0.001,0.008", "seeds": 4, "first_seed": 1, "duration": 10.0, "steady_from": 2.0, "set": [],
                "against": []}
    for name, value in defaults.items():
        if getattr(args, name) is None:
            setattr(args, name, value)
    try:
        if args.combine:
            first, second, per_bed, seed_list, duration, steady_from = combined(args.combine)
        else:
            first, second, per_bed = run_check(args)
            seed_list, duration = list(range(args.first_seed, args.first_seed + args.seeds)), args.duration
            steady_from = args.steady_from
    except (UserError, subprocess.CalledProcessError) as error:
        print(f"stepper_check: {error}", file=sys.stderr)
        return 1
    report, lines, failed = report_lines(first, second, per_bed)
    with open(args.out, "w") as f:
        json.dump({"seeds": len(seed_list), "seed_list": seed_list, "duration_s": duration,
                   "steady_from_s": steady_from, "figures": report}, f, indent=2)
    print("\n".join(lines))
    print(f"[stepper_check] {len(report) - failed} of {len(report)} figures agree within 2σ ({len(seed_list)} seeds a "
          f"path); written {args.out}", file=sys.stderr)
    return 1 if failed else 0


def run_check(args):
    """Runs each bed's seeds on both paths: (first label, second label, per_bed as report_lines takes it)."""
    if args.seeds < 2:
        raise UserError("--seeds must be at least 2 (the error is the spread between seeds)")
    if args.first_seed < 1:
        raise UserError(f"--first-seed must be at least 1, not {args.first_seed}")
    if not 0 <= args.steady_from < args.duration:
        raise UserError(f"--steady-from must be at least 0 and below --duration ({args.duration:g} s), not "
                        f"{args.steady_from:g}")
    rig = RigValues()
    two_paths = paths(args.against)
    (first, _), (second, _) = two_paths
    per_bed = []
    with tempfile.TemporaryDirectory(prefix="tribo_stepper_check_") as work:
        for bed in (float(b) for b in args.beds.split(",")):
            per_path = []
            for number, (label, path_sets) in enumerate(two_paths):
                per_path.append([])
                for seed in range(args.first_seed, args.first_seed + args.seeds):
                    print(f"[stepper_check] {1e3 * bed:g} g bed, seed {seed}, {label}, "
                          f"{args.duration:g} s", file=sys.stderr, flush=True)
                    out = os.path.join(work, f"{bed}_{number}_{seed}")
                    bag = run(bed, seed, args.duration, path_sets, out, args.set)
                    per_path[number].append(figures(bag, rig, args.duration, args.steady_from))
            per_bed.append((bed, per_path[0], per_path[1]))
    return first, second, per_bed
