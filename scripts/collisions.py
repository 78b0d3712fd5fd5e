"""Per-collision comparison with the peer: the same few-bead collisions in LAMMPS and in our core,
from the same data file, compared bead by bead once the contact is over.

Each scenario is a head-on, oblique or spinning impact (bead-plate, bead-bead, bead-side wall), on
static walls or on the shaken box, or a bead resting on the shaken plate. The difference is the
largest |v_LAMMPS - v_ours| and R |w_LAMMPS - w_ours| over the beads, relative to the scenario's
impact speed. With the model-matched peer input (peer.py; the default) the two codes compute the same
law, and every difference must stay under --tolerance (1e-3). With --peer reference the shipped input
is run as it is, to show how far its law is from docs/model.md's. Exits 1 if any scenario is over.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench  # noqa: E402  (paths)
import peer  # noqa: E402

R = 1e-3              # m, bead radius (config/rig.yaml)
AMPLITUDE = 1.5e-3    # m, the reference input's wiggle amplitude
OMEGA = 2 * math.pi * 20  # rad/s, its wiggle period 0.05 s
G = 9.81


def falling_onto_plate(v, t_hit):
    """A bead falling at v (m/s, with gravity) that meets the shaken plate at t_hit (s)."""
    plate = -AMPLITUDE * math.cos(OMEGA * t_hit)  # rig frame: our phase -pi/2 is LAMMPS's wiggle
    z0 = plate + R + v * t_hit + 0.5 * G * t_hit ** 2 + 1.234e-8
    return [(0, 0, z0, 0, 0, -v, 0, 0, 0)], int((t_hit + 4e-4) / 1e-6)


def scenarios():
    """(name, beads as (x, y, z, vx, vy, vz, wx, wy, wz) in the rig frame, steps, shaken, speed)."""
    out = []
    for v in (0.01, 0.1, 0.5, 2.0):
        gap = v * 7.3e-6  # about seven steps of approach, not a whole number of them
        out.append((f"bead-plate head-on {v} m/s", [(0, 0, R + gap, 0, 0, -v, 0, 0, 0)], 300 + int(gap / v / 1e-6),
                    False, v))
        out.append((f"bead-bead head-on {v} m/s",
                    [(0, 0, 0.01, 0, 0, v / 2, 0, 0, 0), (0, 0, 0.01 + 2 * R + gap, 0, 0, -v / 2, 0, 0, 0)], 300,
                    False, v))
    gap = 1.234e-5
    for vx, vz, wy, what in ((0.05, -0.5, 0, "sticking"), (0.3, -0.5, 0, "stick-slip"), (1.0, -0.2, 0, "sliding"),
                             (0.0, -0.3, 200, "spinning")):
        out.append((f"bead-plate oblique, {what}", [(0, 0, R + gap, vx, 0, vz, 0, wy, 0)], 200, False,
                    math.hypot(vx, vz, R * wy)))
    d = 2 * R + gap
    for angle in (30, 60):
        a = math.radians(angle)
        out.append((f"bead-bead oblique {angle} deg",
                    [(0, 0, 0.01, 0, 0, 0.25, 0, 0, 0), (d * math.sin(a), 0, 0.01 + d * math.cos(a), 0, 0, -0.25, 0, 0, 0)],
                    200, False, 0.5))
    out.append(("bead-bead spinning", [(0, 0, 0.01, 0, 0, 0.25, 0, 100, 0), (0, 0, 0.01 + d, 0, 0, -0.25, 300, 0, 0)],
                200, False, 0.5))
    out.append(("bead-side wall oblique", [(0.025 - R - gap, 0, 0.01, 0.5, 0.2, 0, 0, 0, 0)], 200, False, 0.54))
    # the shaken box, with gravity
    for t_hit in (0.003, 0.0155, 0.028, 0.0405):
        beads, steps = falling_onto_plate(0.05, t_hit)
        out.append((f"shaken plate, impact at {1e3 * t_hit:.1f} ms", beads, steps, True, 0.3))
    out.append(("shaken side wall, box moving up", [(0.025 - R - 0.00125 - 1.234e-6, 0, 0.01, 0.1, 0, 0, 0, 0, 0)],
                14000, True, 0.1))
    out.append(("resting on the shaken plate", [(0, 0, -AMPLITUDE + R - 1.3e-8, 4.75e-3, 1.15e-3, -8.3e-3, 0, 0, 0)],
                800, True, 0.01))
    return out


def write_data(path, beads, z_shift):
    with open(path, "w") as f:
        f.write(f"tribo_rig collision scenario\n\n{len(beads)} atoms\n1 atom types\n-0.03 0.03 xlo xhi\n"
                f"-0.03 0.03 ylo yhi\n-0.005 0.06 zlo zhi\n\nAtoms # sphere\n\n")
        for i, b in enumerate(beads, 1):
            f.write(f"{i} 1 {2 * R!r} 2500 {b[0]!r} {b[1]!r} {b[2] + z_shift!r}\n")
        f.write("\nVelocities\n\n")
        for i, b in enumerate(beads, 1):
            f.write(f"{i} " + " ".join(repr(float(x)) for x in b[3:]) + "\n")


def collision_input(peer_text, steps, shaken):
    """The peer input's contact lines around a short run of the scenario's data file."""
    keep = []
    for line in peer_text.splitlines():
        if line.startswith(("read_data", "velocity", "run", "thermo")) or line.startswith("#"):
            continue
        if not shaken:
            line = line.replace(" wiggle z 0.0015 0.05", "")
        keep.append(line)
    text = "\n".join(keep)
    assert "wiggle z 0.0015 0.05" in text or not shaken, "the reference input's wiggle is not 1.5 mm at 0.05 s"
    head, tail = text.split("pair_style", 1)
    return (head + "read_data collision.data\npair_style" + tail +
            f"\ndump d all custom {steps} out.dump id x y z vx vy vz omegax omegay omegaz\n"
            f"dump_modify d sort id format float %.17g\nrun {steps}\n")


def lammps_final(work, peer_text, beads, steps, shaken, gravity):
    write_data(os.path.join(work, "collision.data"), beads, AMPLITUDE if shaken else 0.0)
    text = collision_input(peer_text, steps, shaken)
    if not gravity:
        assert "fix gravity all gravity 9.81 vector 0 0 -1\n" in text, "the reference input's gravity line changed"
        text = text.replace("fix gravity all gravity 9.81 vector 0 0 -1\n", "")
    with open(os.path.join(work, "collision.in"), "w") as f:
        f.write(text)
    subprocess.run(["lmp", "-in", "collision.in", "-log", "none", "-screen", "none"], check=True, cwd=work,
                   env=dict(os.environ, OMP_NUM_THREADS="1"))
    frames = open(os.path.join(work, "out.dump")).read().split("ITEM: TIMESTEP")[1:]
    rows = frames[-1].split("ITEM: ATOMS")[1].splitlines()[1:]
    shift = AMPLITUDE if shaken else 0.0
    states = []
    for row in rows:
        if row.strip():
            v = [float(x) for x in row.split()[1:]]
            v[2] -= shift
            states.append(v)
    return states


def ours_final(work, beads, steps, shaken, gravity, sets):
    write_data(os.path.join(work, "ours.data"), beads, 0.0)
    cmd = [os.path.join(bench.BIN, "tribo_collide"), "--data", os.path.join(work, "ours.data"), "--steps", str(steps),
           "--set", f"gravity={G if gravity else 0}", "--set", f"shaker.enabled={'true' if shaken else 'false'}",
           "--set", "shaker.phase=-1.5707963267948966"]
    for kv in sets:
        cmd += ["--set", kv]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return [[float(x) for x in line.split()[2:]] for line in out.splitlines()]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--peer", choices=("model", "reference"), default="model",
                    help="LAMMPS with docs/model.md's law (peer.py, default) or the reference input as shipped")
    ap.add_argument("--tolerance", type=float, default=1e-3, help="largest allowed relative difference")
    ap.add_argument("--ours-set", action="append", default=[], metavar="KEY=VALUE",
                    help="a rig.yaml override for our runs only (repeatable)")
    args = ap.parse_args()
    peer_text = peer.peer_input(args.peer, bench.reference_input(), bench.BIN)
    print(f"peer input: {'the reference as shipped' if args.peer == 'reference' else 'model-matched (peer.py)'}; "
          f"difference = max |dv|, R |dw| over the beads / impact speed; tolerance {args.tolerance:g}")
    print("| scenario | impact speed (m/s) | difference | within |")
    print("|---|---|---|---|")
    ok = True
    with tempfile.TemporaryDirectory() as work:
        for name, beads, steps, shaken, speed in scenarios():
            gravity = shaken
            lm = lammps_final(work, peer_text, beads, steps, shaken, gravity)
            us = ours_final(work, beads, steps, shaken, gravity, args.ours_set)
            worst = 0.0
            for a, b in zip(lm, us):
                dv = max(abs(a[k] - b[k]) for k in (3, 4, 5))
                dw = R * max(abs(a[k] - b[k]) for k in (6, 7, 8))
                worst = max(worst, dv, dw)
            rel = worst / speed
            within = rel <= args.tolerance
            ok &= within
            print(f"| {name} | {speed:g} | {rel:.1e} | {'yes' if within else 'NO'} |", flush=True)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
