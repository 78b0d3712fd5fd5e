"""scripts/stepper_check: the block stepper against the fixed one on whole beds (docs/physics.md, "Block
time steps"), or, with --against KEY=VALUE, the fixed path against itself with those settings (does a
setting change the bed beyond the spread between seeds?). For each bed, independent seeds are run on both
paths with tribo_run, full physics, and the tools' own analysis reads each bag: the time-averaged mean and
95th-percentile bead heights, the bead-bead and bead-plate collision rates N_pp and N_pw, the side-wall rate,
K_pw = N_pw/(N_pp + N_pw) and the specific charge Q(t) at 2, 5 and 10 s. Each figure's two means must agree
within 2σ of their difference (σ from the spread between seeds). Prints a table (markdown) and writes a JSON
file; exit 1 if a figure disagrees.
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


def figures(bag, rig, duration):
    a = analyse([bag], rig)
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--beds", default="0.001,0.008", help="bed masses, kg (default: the 1 g and 8 g beds)")
    ap.add_argument("--seeds", type=int, default=4, help="independent beds per path (default 4)")
    ap.add_argument("--duration", type=float, default=10.0, help="s of shaking per run (default 10)")
    ap.add_argument("--out", default="stepper_check.json")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    type=setting, help="a configuration override for both paths (repeatable), e.g. "
                    "charging.enabled=false")
    ap.add_argument("--against", action="append", default=[], metavar="KEY=VALUE", type=setting,
                    help="compare the fixed path with the fixed path under this override (repeatable), e.g. "
                    "integration.time_step=2e-6, instead of the fixed stepper with the block one")
    args = ap.parse_args(argv)
    if args.seeds < 2:
        print("stepper_check: --seeds must be at least 2 (the error is the spread between seeds)", file=sys.stderr)
        return 1
    rig = RigValues()
    report, failed = [], 0
    two_paths = paths(args.against)
    (first, _), (second, _) = two_paths
    lines = [f"| bed | figure | {first} | {second} | second − first | σ | within 2σ |",
             "|---|---|---|---|---|---|---|"]
    try:
        with tempfile.TemporaryDirectory(prefix="tribo_stepper_check_") as work:
            for bed in (float(b) for b in args.beds.split(",")):
                per_path = []
                for number, (label, path_sets) in enumerate(two_paths):
                    per_path.append([])
                    for seed in range(1, args.seeds + 1):
                        print(f"[stepper_check] {1e3 * bed:g} g bed, seed {seed}, {label}, "
                              f"{args.duration:g} s", file=sys.stderr, flush=True)
                        out = os.path.join(work, f"{bed}_{number}_{seed}")
                        per_path[number].append(figures(run(bed, seed, args.duration, path_sets, out, args.set), rig,
                                                        args.duration))
                for key in per_path[0][0]:
                    if any(key not in f for f in per_path[0] + per_path[1]):  # Q(t) of a run without charge
                        print(f"[stepper_check] {key}: not in every run of both paths, left out", file=sys.stderr)
                        continue
                    a = [f[key] for f in per_path[0]]
                    b = [f[key] for f in per_path[1]]
                    ma, mb, diff, sigma, ok = compare(a, b)
                    failed += not ok
                    report.append({"bed_kg": bed, "figure": key, "first": first, "second": second, "first_values": a,
                                   "second_values": b, "first_mean": ma, "second_mean": mb, "sigma": sigma,
                                   "within_2_sigma": ok})
                    lines.append(f"| {1e3 * bed:g} g | {key} | {ma:.4g} | {mb:.4g} | {diff:+.3g} | {sigma:.3g} | "
                                 f"{'yes' if ok else 'NO'} |")
    except (UserError, subprocess.CalledProcessError) as error:
        print(f"stepper_check: {error}", file=sys.stderr)
        return 1
    with open(args.out, "w") as f:
        json.dump({"seeds": args.seeds, "duration_s": args.duration, "figures": report}, f, indent=2)
    print("\n".join(lines))
    print(f"[stepper_check] {len(report) - failed} of {len(report)} figures agree within 2σ; written {args.out}",
          file=sys.stderr)
    return 1 if failed else 0
