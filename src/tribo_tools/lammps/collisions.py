"""Per-collision comparison with the peer: the same few-bead collisions in LAMMPS and in our core,
from the same data file, compared bead by bead once the contact is over.

Each scenario is a head-on, oblique or spinning impact (bead-plate, bead-bead, bead-side wall), on
static walls or on the shaken box, or a bead resting on the shaken plate. The difference is the
largest |v_LAMMPS - v_ours| and R |w_LAMMPS - w_ours| over the beads, relative to the scenario's
impact speed. With the model-matched peer input (peer.py; the default) the two codes compute the same
law, and every difference must stay under --tolerance (1e-3). With --peer reference the shipped input
is run as it is, to show how far its law is from docs/model.md's. With --steppers, LAMMPS is not run:
each scenario runs on our fixed stepper and on the block stepper from the same state, and the two must
agree to --tolerance (default 1e-12 there). Exits 1 if any scenario is over.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

from tribo_tools import UserError
from tribo_tools.lammps import peer, runner
from tribo_tools.lammps.files import Beads, read_dump, write_data
from tribo_tools.lammps.ours import command, set_args
from tribo_tools.rig import RigValues

# m: LAMMPS's box (fixed boundaries), around the cup and above the highest scenario
SCENARIO_BOUNDS = ((-0.03, 0.03), (-0.03, 0.03), (-0.005, 0.06))


def falling_onto_plate(world, radius, v, t_hit):
    """A bead of `radius` m falling at v (m/s, with gravity) that meets the shaken plate at t_hit (s)."""
    z0 = world.plate_height(t_hit) + radius + v * t_hit + 0.5 * world.gravity * t_hit ** 2 + 1.234e-8
    return [(0, 0, z0, 0, 0, -v, 0, 0, 0)], int((t_hit + 4e-4) / world.time_step)


def scenarios(world, radius):
    """(name, beads as (x, y, z, vx, vy, vz, wx, wy, wz) in the rig frame, steps, shaken, speed), for
    beads of `radius` m in `world`."""
    R, dt = radius, world.time_step
    out = []
    for v in (0.01, 0.1, 0.5, 2.0):
        gap = v * 7.3e-6  # about seven steps of approach, not a whole number of them
        out.append((f"bead-plate head-on {v} m/s", [(0, 0, R + gap, 0, 0, -v, 0, 0, 0)], 300 + int(gap / v / dt),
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
    wall = world.cylinder_radius
    out.append(("bead-side wall oblique", [(wall - R - gap, 0, 0.01, 0.5, 0.2, 0, 0, 0, 0)], 200, False, 0.54))
    # the shaken box, with gravity
    for t_hit in (0.003, 0.0155, 0.028, 0.0405):
        beads, steps = falling_onto_plate(world, R, 0.05, t_hit)
        out.append((f"shaken plate, impact at {1e3 * t_hit:.1f} ms", beads, steps, True, 0.3))
    out.append(("shaken side wall, box moving up", [(wall - R - 0.00125 - 1.234e-6, 0, 0.01, 0.1, 0, 0, 0, 0, 0)],
                14000, True, 0.1))
    out.append(("resting on the shaken plate",
                [(0, 0, -world.wiggle_amplitude + R - 1.3e-8, 4.75e-3, 1.15e-3, -8.3e-3, 0, 0, 0)], 800, True, 0.01))
    return out


def scenario_beads(rig, states, z_shift):
    """The rig's beads in `states`, raised by z_shift m (LAMMPS's frame when the box is shaken)."""
    return Beads(diameters=[2 * rig.bead_radius] * len(states), densities=[rig.bead_density] * len(states),
                 states=[(*b[:2], b[2] + z_shift, *b[3:]) for b in states], bounds=SCENARIO_BOUNDS,
                 title="tribo_rig collision scenario")


def collision_input(peer_text, steps, shaken, gravity):
    """The peer input's contact lines around a short run of the scenario's data file, its final
    state dumped to out.dump."""
    keep = [line for line in peer_text.splitlines()
            if not line.startswith(("read_data", "velocity", "run", "thermo", "#"))]
    text = "\n".join(keep)
    if not shaken:
        text = peer.without_wiggle(text)
    if not gravity:
        text = peer.without_gravity(text)
    head, tail = text.split("pair_style", 1)
    return (head + "read_data collision.data\npair_style" + tail +
            f"\ndump d all custom {steps} out.dump id x y z vx vy vz omegax omegay omegaz\n"
            f"dump_modify d sort id format float %.17g\nrun {steps}\n")


def lammps_final(work, rig, world, peer_text, states, steps, shaken, gravity):
    """The beads' final (x, y, z, vx, vy, vz, wx, wy, wz) in LAMMPS, rig frame."""
    shift = world.wiggle_amplitude if shaken else 0.0
    write_data(os.path.join(work, "collision.data"), scenario_beads(rig, states, shift))
    with open(os.path.join(work, "collision.in"), "w") as f:
        f.write(collision_input(peer_text, steps, shaken, gravity))
    runner.run("collision.in", work)
    final = read_dump(os.path.join(work, "out.dump"))[-1]
    return [[*row[1:3], row[3] - shift, *row[4:]] for row in final.rows]  # without the atom id


def ours_states(work, rig, world, states, steps, shaken, gravity, sets, extra=()):
    """{step: the beads' (x, y, z, vx, vy, vz, wx, wy, wz)} printed by our core (tribo_collide), in `world`"""
    data = os.path.join(work, "ours.data")
    write_data(data, scenario_beads(rig, states, 0.0))
    cmd = command("tribo_collide", rig, "--data", data, "--steps", str(steps),
                  *set_args(world.our_overrides(shaken=shaken, gravity=gravity)), *set_args(sets), *extra)
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    by_step = {}
    for line in out.splitlines():
        words = line.split()
        by_step.setdefault(int(words[0]), []).append([float(x) for x in words[2:]])
    return by_step


def ours_final(work, rig, world, states, steps, shaken, gravity, sets, extra=()):
    """The beads' final (x, y, z, vx, vy, vz, wx, wy, wz) in our core (tribo_collide), in `world`."""
    return ours_states(work, rig, world, states, steps, shaken, gravity, sets, extra)[steps]


def first_contact_step(by_step, gravity, time_step):
    """The first step whose velocity change is not free flight (a contact's force), or None."""
    steps = sorted(by_step)
    for before, now in zip(steps, steps[1:]):
        for a, b in zip(by_step[before], by_step[now]):
            expected = (0.0, 0.0, -gravity * time_step)
            if any(abs(b[3 + k] - a[3 + k] - expected[k]) > 1e-9 for k in range(3)) or any(
                    b[6 + k] != a[6 + k] for k in range(3)):
                return now
    return None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--peer", choices=("model", "reference"), default="model",
                    help="LAMMPS with docs/model.md's law (tribo_tools.lammps.peer, default) or the reference "
                         "input as shipped")
    ap.add_argument("--tolerance", type=float, default=None,
                    help="largest allowed relative difference (default 1e-3 against LAMMPS, 1e-12 with --steppers)")
    ap.add_argument("--steppers", action="store_true",
                    help="compare our fixed stepper with the block stepper instead of LAMMPS with ours")
    ap.add_argument("--ours-set", action="append", default=[], metavar="KEY=VALUE",
                    help="a rig.yaml override for our runs only (repeatable)")
    args = ap.parse_args(argv)
    if args.tolerance is None:
        args.tolerance = 1e-12 if args.steppers else 1e-3
    try:
        return compare(args)
    except UserError as error:
        print(f"collisions: {error}", file=sys.stderr)
        return 1


def difference(rig, a, b):
    """max |dv|, R |dw| over the beads of two final states, m/s"""
    worst = 0.0
    for p, q in zip(a, b):
        dv = max(abs(p[k] - q[k]) for k in (3, 4, 5))
        dw = rig.bead_radius * max(abs(p[k] - q[k]) for k in (6, 7, 8))
        worst = max(worst, dv, dw)
    return worst


def compare(args):
    rig = RigValues()
    reference = peer.reference_input()
    world = peer.world(reference)
    if args.steppers:
        print("our fixed stepper against the block stepper (integration.stepper), from the same state; "
              f"difference = max |dv|, R |dw| over the beads / impact speed; tolerance {args.tolerance:g}")
    else:
        peer_text = peer.peer_input(args.peer, reference, rig)
        print(f"peer input: {'the reference as shipped' if args.peer == 'reference' else 'model-matched (peer.py)'}; "
              f"difference = max |dv|, R |dw| over the beads / impact speed; tolerance {args.tolerance:g}")
    if args.steppers:
        print("| scenario | impact speed (m/s) | block from step | difference | within | from the data file |")
        print("|---|---|---|---|---|---|")
    else:
        print("| scenario | impact speed (m/s) | difference | within |")
        print("|---|---|---|---|")
    ok = True
    with tempfile.TemporaryDirectory() as work:
        for name, states, steps, shaken, speed in scenarios(world, rig.bead_radius):
            gravity = shaken
            if args.steppers:
                # the block stepper takes over from the fixed path's state a few steps before the contact: the
                # same pre-contact state (from the data file, the flights' rounding differs: the fixed path
                # accumulates it, ~1e-14 m over 12 000 steps, and a collision amplifies it)
                path = ours_states(work, rig, world, states, steps, shaken, gravity,
                                   args.ours_set + ["integration.stepper=fixed"], ["--every", "1"])
                contact = first_contact_step(path, world.gravity if gravity else 0.0, world.time_step)
                if contact is None:
                    raise UserError(f"{name}: no contact in {steps} steps")
                takeover = max(0, contact - 5)
                first = path[steps]
                # (the active list's kernels: a collision of two beads is all of its bed, and with dense plans
                # the block stepper would step it as the fixed one does)
                block = args.ours_set + ["integration.stepper=block", "integration.block_dense_share=0"]
                second = ours_final(work, rig, world, states, steps, shaken, gravity, block,
                                    ["--fixed-until", str(takeover)])
                from_file = ours_final(work, rig, world, states, steps, shaken, gravity, block)
                rel_file = difference(rig, first, from_file) / speed
            else:
                first = lammps_final(work, rig, world, peer_text, states, steps, shaken, gravity)
                second = ours_final(work, rig, world, states, steps, shaken, gravity, args.ours_set)
            rel = difference(rig, first, second) / speed
            within = rel <= args.tolerance
            ok &= within
            if args.steppers:
                print(f"| {name} | {speed:g} | {takeover} | {rel:.1e} | {'yes' if within else 'NO'} | {rel_file:.1e} |",
                      flush=True)
            else:
                print(f"| {name} | {speed:g} | {rel:.1e} | {'yes' if within else 'NO'} |", flush=True)
    return 0 if ok else 1
