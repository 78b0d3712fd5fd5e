"""Cross-check with the peer: the same settled bed (mechanics only) in LAMMPS and in our core, 2 s of
vibration after 0.5 s of warm-up; the time-averaged mean and 95th-percentile bead-centre heights above
the plate's mean position, with 2-sigma errors from block averages, agree or not."""
import argparse
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench  # noqa: E402  (paths and the bed file maker)


def block_mean(series, blocks=10):
    size = len(series) // blocks
    means = [statistics.fmean(series[b * size:(b + 1) * size]) for b in range(blocks)]
    return statistics.fmean(means), statistics.stdev(means) / math.sqrt(blocks)


def p95(values):
    v = sorted(values)
    return v[min(len(v) - 1, math.ceil(0.95 * len(v)) - 1)]


def lammps_heights(beads, warm_steps, sample_steps, every, work):
    bench.settled_bed_for_lammps(beads * bench.BEAD_MASS, beads, work)
    shutil.copy(os.path.join(bench.LAMMPS_DIR, "vibrated_bed.in"), work)
    shutil.copy(os.path.join(bench.ROOT, "scripts", "lammps_heights.in"), work)
    subprocess.run(["lmp", "-in", "lammps_heights.in", "-log", "none", "-screen", "none", "-var", "N", str(beads),
                    "-var", "warm", str(warm_steps), "-var", "steps", "0", "-var", "every", str(every),
                    "-var", "sample", str(sample_steps)], check=True, cwd=work,
                   env=dict(os.environ, OMP_NUM_THREADS="1"))
    # LAMMPS's wiggle moves the wall as lo + A - A cos(wt) (fix_wall_gran.cpp): it starts at rest at its
    # lowest point and oscillates about +A. Heights above the plate's mean position are z - A.
    amplitude = 1.5e-3
    means, p95s = [], []
    with open(os.path.join(work, "heights.dump")) as f:
        lines = f.read().split("ITEM: TIMESTEP")[2:]  # the first frame is the start of the sample run
    for block in lines:
        rows = block.split("ITEM: ATOMS z")[1].split()
        z = [float(r) - amplitude for r in rows]
        means.append(statistics.fmean(z))
        p95s.append(p95(z))
    return means, p95s


def our_heights(bed_mass, warm_s, sample_s, work):
    path = os.path.join(work, "ours.txt")
    # the same start as LAMMPS's wiggle: phase -pi/2, plate (and the settled bed on it) at rest at -A
    subprocess.run([os.path.join(bench.BIN, "tribo_bench"), "--bed-mass", str(bed_mass), "--warm", str(warm_s),
                    "--timed", str(sample_s), "--heights", path, "--set", "shaker.phase=-1.5707963267948966"],
                   check=True, capture_output=True)
    means, p95s = [], []
    for line in open(path):
        if line.startswith("#"):
            continue
        t, mean, q95, _ = map(float, line.split())
        means.append(mean)
        p95s.append(q95)
    return means, p95s


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="0.5 s sampled instead of 2 s")
    ap.add_argument("--beads", default="95,764")
    args = ap.parse_args()
    warm, sample = 0.5, (0.5 if args.quick else 2.0)
    dt, every = 1e-6, 1000
    print("| beads | quantity | LAMMPS (mm) | tribo_rig (mm) | difference (mm) | 2 sigma (mm) | agree |")
    print("|---|---|---|---|---|---|---|")
    ok = True
    for beads in map(int, args.beads.split(",")):
        with tempfile.TemporaryDirectory() as work:
            bench.log(f"{beads} beads: LAMMPS")
            lm, lp = lammps_heights(beads, int(warm / dt), int(sample / dt), every, work)
            bench.log(f"{beads} beads: tribo_rig")
            om, op = our_heights(beads * bench.BEAD_MASS, warm, sample, work)
        for label, a, b in (("mean height", lm, om), ("95th percentile", lp, op)):
            (ma, ea), (mb, eb) = block_mean(a), block_mean(b)
            sigma2 = 2 * math.hypot(ea, eb)
            agree = abs(ma - mb) <= sigma2
            ok &= agree
            print(f"| {beads} | {label} | {1e3 * ma:.3f} | {1e3 * mb:.3f} | {1e3 * (mb - ma):+.3f} | "
                  f"{1e3 * sigma2:.3f} | {'yes' if agree else 'NO'} |", flush=True)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
