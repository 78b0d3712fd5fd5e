"""Benchmark: the tribo_rig core against LAMMPS (Debian's lmp) on the same vibrated bed.

Each case runs ours and LAMMPS alternately, several times, and reports medians; ratio_vs_lammps = our ns
per particle-step / LAMMPS's (mechanics only, one core), measured in the same run on the same settled bed.
mechanics_N: our mechanics alone, one thread. full_N: our full physics (charging, the production field on
two threads, Coulomb forces), plus reference_ns_per_particle_step (the every-step direct sum, timed on a
short stretch), field_rms_error (the worst of 20 instants against the direct sum, docs/model.md §4) and
fresh_field_rms_error (the worst over the first 0.1 s of a fresh charging run, 0.02 s at 10000 beads).
N = 95 and 764 are the 1 g and 8 g beds in the 50 mm cup; N = 10000 is a 105 g bed in a 180 mm cup.
"""
import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "build", "devel", "lib", "tribo_rig")
# the project's own LAMMPS input for the same bed; TRIBO_LAMMPS_INPUT runs another one instead
LAMMPS_INPUT = os.environ.get("TRIBO_LAMMPS_INPUT", os.path.join(ROOT, "scripts", "lammps", "vibrated_bed.in"))
BEAD_MASS = 2500 * 4.0 / 3.0 * 3.141592653589793 * 1e-3 ** 3  # kg


def log(msg):
    print(f"[bench] {msg}", file=sys.stderr, flush=True)


def run_ours(bed_mass, warm_s, timed_s, extra=()):
    cmd = [os.path.join(BIN, "tribo_bench"), "--bed-mass", str(bed_mass), "--warm", str(warm_s),
           "--timed", str(timed_s), *extra]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def settled_bed_for_lammps(bed_mass, beads, workdir, extra=()):
    """Our settled bed as beads_N.data: both codes start from the same bed. (The reference's make_bed.py
    grid puts a 1 g bed in one layer of separated beads that bounce in lockstep and never collide.)"""
    data = os.path.join(workdir, f"beads_{beads}.data")
    if not os.path.exists(data):
        subprocess.run([os.path.join(BIN, "tribo_bench"), "--bed-mass", str(bed_mass), "--warm", "0", "--timed",
                        "0.000001", "--export-lammps", data, *extra], check=True, capture_output=True)
    return data


# the wider cup of the 10000-bead case: a 105 g bed in the 50 mm cup would be 60 mm deep
WIDE_RADIUS = 0.09  # m


def box_radius(beads):
    return WIDE_RADIUS if beads > 2000 else 0.025


def reference_input():
    """The peer benchmark's LAMMPS input (scripts/lammps/vibrated_bed.in, or TRIBO_LAMMPS_INPUT), as text."""
    with open(LAMMPS_INPUT) as src:
        return src.read()


def run_lammps(beads, warm_steps, timed_steps, workdir):
    text = reference_input()
    radius = box_radius(beads)
    if radius != 0.025:
        assert "zcylinder 0.025" in text, "the reference input's cylinder is no longer 0.025 m"
        text = text.replace("zcylinder 0.025", f"zcylinder {radius}")
    with open(os.path.join(workdir, "vibrated_bed.in"), "w") as dst:
        dst.write(text)
    cmd = ["lmp", "-in", "vibrated_bed.in", "-log", "none", "-var", "N", str(beads), "-var", "warm",
           str(warm_steps), "-var", "steps", str(timed_steps)]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=workdir, env=env).stdout
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", out)
    seconds, steps, atoms = loops[-1]
    return 1e9 * float(seconds) / (int(steps) * int(atoms))


def bench_snapshot(beads, work, reps):
    """Frames per second of tribo_snapshot at 1280x720 on one core (LP_NUM_THREADS=1: Mesa's llvmpipe
    rasterises on one thread), drawing a vibrated bed of `beads` read from a bag."""
    out = os.path.join(work, f"snapshot_{beads}")
    subprocess.run([os.path.join(BIN, "tribo_run"), "--bed-mass", str(beads * BEAD_MASS), "--duration", "0.1",
                    "--quiet", "--set", "bed.settle_time_max=0.3", "--out", out], check=True, capture_output=True)
    fps = []
    for rep in range(reps):
        text = subprocess.run([os.path.join(BIN, "tribo_snapshot"), "--bag", os.path.join(out, "run.bag"), "--out",
                               os.path.join(out, "frame.png"), "--bench", "20"], check=True, capture_output=True,
                              text=True, env=dict(os.environ, LP_NUM_THREADS="1")).stdout
        fps.append(json.loads(text.strip().splitlines()[-1])["frames_per_second"])
    return {"name": f"snapshot_{beads}", "beads": beads, "width": 1280, "height": 720,
            "frames_per_second": round(statistics.median(fps), 3), "repetitions": reps, "threads": 1}


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="shorter runs, 3 repetitions (under 5 minutes)")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "bench.json"))
    ap.add_argument("--cases", default=None,
                    help="comma-separated; default: all, or without the 10^4-bead cases with --quick")
    args = ap.parse_args()
    if args.cases is None:
        # the 10^4-bead bed alone settles for minutes: --quick leaves it out unless asked for
        args.cases = ",".join(["mechanics_95", "mechanics_764"] + ([] if args.quick else ["mechanics_10000"]) +
                              ["full_95", "full_764"] + ([] if args.quick else ["full_10000"]) + ["snapshot_764"])
    if shutil.which("lmp") is None:
        sys.exit("bench: LAMMPS (lmp, Debian package lammps) is not installed")
    dt = 1e-6
    results = []
    with tempfile.TemporaryDirectory() as work:
        for name in args.cases.split(","):
            kind, beads = name.rsplit("_", 1)
            beads = int(beads)
            if kind == "snapshot":
                results.append(bench_snapshot(beads, work, 3 if args.quick else 5))
                log(json.dumps(results[-1]))
                continue
            if kind not in ("mechanics", "full"):
                sys.exit(f"bench: unknown case {name}; cases are mechanics_N, full_N or snapshot_N")
            bed_mass = beads * BEAD_MASS
            big = beads > 2000
            reps = 1 if (big and args.quick) else (3 if (args.quick or big) else 5)
            if big:
                warm_steps, timed_steps = 20000, 10000
            else:
                warm_steps, timed_steps = (200000, 100000) if args.quick else (500000, 200000)
            box = ["--set", f"box.inner_radius={box_radius(beads)}"]
            if big:
                box += ["--set", "bed.settle_time_max=0.3"]
            settled_bed_for_lammps(bed_mass, beads, work, box + ["--settled", os.path.join(work, f"settled_{beads}.ckpt")])
            ours_args = box + (["--set", "charging.enabled=true", "--name", "full"] if kind == "full" else [])
            # every run of every case with these beads starts from one settled bed, settled once (10^4
            # beads take minutes), which LAMMPS gets too
            ours_args += ["--settled", os.path.join(work, f"settled_{beads}.ckpt")]
            ours, theirs, rtf, rss, errors = [], [], [], [], []
            for rep in range(reps):
                log(f"{name}: repetition {rep + 1}/{reps}")
                o = run_ours(bed_mass, warm_steps * dt, timed_steps * dt,
                             ours_args + (["--field-error", "20"] if kind == "full" else []))
                assert o["beads"] == beads, o
                ours.append(o["ns_per_particle_step"])
                rtf.append(o["real_time_factor"])
                rss.append(o["peak_rss_mb"])
                if kind == "full":
                    errors.append(o["field_rms_error"])
                theirs.append(run_lammps(beads, warm_steps, timed_steps, work))
                log(f"  ours {ours[-1]:.2f} ns, LAMMPS {theirs[-1]:.2f} ns per particle-step")
            ratios = [a / b for a, b in zip(ours, theirs)]
            case = {
                "name": name, "beads": beads,
                "ns_per_particle_step": round(statistics.median(ours), 3),
                "lammps_ns_per_particle_step": round(statistics.median(theirs), 3),
                "ratio_vs_lammps": round(statistics.median(ratios), 4),
                "real_time_factor": round(statistics.median(rtf), 4),
                "peak_rss_mb": round(max(rss), 2),
                "repetitions": reps, "timed_steps": timed_steps, "warm_steps": warm_steps,
            }
            if kind == "full":
                # the reference path (direct sum every step and at every contact), a short stretch after
                # the same (production) warm-up
                short = 20 if big else 2000
                log(f"{name}: reference path, {short} steps")
                ref = run_ours(bed_mass, warm_steps * dt, short * dt, ours_args + ["--timed-path", "reference"])
                case["reference_ns_per_particle_step"] = round(ref["ns_per_particle_step"], 3)
                case["field_rms_error"] = max(errors)
                # and from t = 0 of a fresh charging run, through the first impacts (each adds a good part
                # of the bed's charge): 1012 steps between instants
                instants = 20 if big else 100
                log(f"{name}: field error over the first {instants * 1012 * dt:.2f} s of a fresh run")
                fresh = run_ours(bed_mass, 0.0, 1e-6, ours_args + ["--field-error", str(instants)])
                case["fresh_field_rms_error"] = fresh["field_rms_error"]
                case["field_split"] = o["field_split"]
                case["field_threads"] = 2
            results.append(case)
            log(json.dumps(results[-1]))
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump({"cases": results}, f, indent=2)
    print(json.dumps({"cases": results}, indent=2))
    log(f"wrote {args.out}")


if __name__ == "__main__":
    main()
