"""scripts/stepper_check: the block stepper against the fixed one on whole beds (docs/physics.md, "Block
time steps"). For each bed, independent seeds are run on both paths with tribo_run, full physics, and the
tools' own analysis reads each bag: the time-averaged mean and 95th-percentile bead heights, the
bead-bead and bead-plate collision rates N_pp and N_pw, the side-wall rate, K_pw = N_pw/(N_pp + N_pw)
and the specific charge Q(t) at 2, 5 and 10 s. Each figure's two means must agree within 2σ of their
difference (σ from the spread between seeds). Prints a table (markdown) and writes a JSON file; exit 1
if a figure disagrees.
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


def run(bed_mass, seed, duration, stepper, out, sets=()):
    cmd = [executable("tribo_run"), "--bed-mass", str(bed_mass), "--duration", str(duration), "--seed", str(seed),
           "--quiet", "--checkpoint-every", "0", "--out", out, "--set", f"integration.stepper={stepper}"]
    for kv in sets:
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--beds", default="0.001,0.008", help="bed masses, kg (default: the 1 g and 8 g beds)")
    ap.add_argument("--seeds", type=int, default=4, help="independent beds per path (default 4)")
    ap.add_argument("--duration", type=float, default=10.0, help="s of shaking per run (default 10)")
    ap.add_argument("--out", default="stepper_check.json")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a configuration override for both paths (repeatable), e.g. charging.enabled=false")
    args = ap.parse_args(argv)
    if args.seeds < 2:
        print("stepper_check: --seeds must be at least 2 (the error is the spread between seeds)", file=sys.stderr)
        return 1
    rig = RigValues()
    report, failed = [], 0
    lines = ["| bed | figure | fixed | block | block − fixed | σ | within 2σ |", "|---|---|---|---|---|---|---|"]
    try:
        with tempfile.TemporaryDirectory(prefix="tribo_stepper_check_") as work:
            for bed in (float(b) for b in args.beds.split(",")):
                per_path = {}
                for stepper in ("fixed", "block"):
                    per_path[stepper] = []
                    for seed in range(1, args.seeds + 1):
                        print(f"[stepper_check] {1e3 * bed:g} g bed, seed {seed}, {stepper} stepper, "
                              f"{args.duration:g} s", file=sys.stderr, flush=True)
                        out = os.path.join(work, f"{bed}_{stepper}_{seed}")
                        per_path[stepper].append(figures(run(bed, seed, args.duration, stepper, out, args.set), rig,
                                                         args.duration))
                for key in per_path["fixed"][0]:
                    a = [f[key] for f in per_path["fixed"]]
                    b = [f[key] for f in per_path["block"]]
                    ma, mb, diff, sigma, ok = compare(a, b)
                    failed += not ok
                    report.append({"bed_kg": bed, "figure": key, "fixed": a, "block": b, "fixed_mean": ma,
                                   "block_mean": mb, "sigma": sigma, "within_2_sigma": ok})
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
