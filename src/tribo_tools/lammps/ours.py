"""Our core's side of the comparisons with LAMMPS: the runs of tribo_bench and tribo_collide that more
than one tool makes. Every run is given the rig.yaml the tools read (RigValues.source), so that the
bead mass the tools compute is the one the core uses."""
import os
import subprocess

from tribo_tools import UserError
from tribo_tools.lammps.files import read_data
from tribo_tools.rig import executable


def command(name, rig, *args):
    """The command line of one of our executables on `rig`'s rig.yaml."""
    return [executable(name), "--config", rig.source, *args]


def set_args(overrides):
    """--set KEY=VALUE for each of `overrides`."""
    return [word for kv in overrides for word in ("--set", kv)]


def contact_constants(rig, overrides=()):
    """The contact constants our core forms from the rig.yaml (tribo_collide --constants), by name."""
    out = subprocess.run(command("tribo_collide", rig, "--constants", *set_args(overrides)), check=True,
                         capture_output=True, text=True).stdout
    return {k: float(v) for k, v in (line.split() for line in out.splitlines())}


def settled_bed(rig, beads, path, args=()):
    """Our settled bed of `beads` beads as the data file `path` (tribo_bench --export-lammps; made once),
    so that both codes start from the same bed. (The reference's make_bed.py grid puts a 1 g bed in one
    layer of separated beads that bounce in lockstep and never collide.)"""
    if not os.path.exists(path):
        subprocess.run(command("tribo_bench", rig, "--bed-mass", str(rig.mass_of_beads(beads)), "--warm", "0",
                               "--timed", "0.000001", "--export-lammps", path, *args), check=True,
                       capture_output=True)
    made = len(read_data(path).states)
    if made != beads:
        raise UserError("%s has %d beads, not the %d asked for" % (path, made, beads))
    return path
