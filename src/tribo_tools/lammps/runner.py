"""Running LAMMPS (lmp, the Debian package lammps) and reading what it prints."""
import os
import re
import shutil
import subprocess

from tribo_tools import UserError

LOOP_TIME = re.compile(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms")


def lmp():
    """Path of lmp: the one on PATH (Debian installs it as /usr/bin/lmp)."""
    found = shutil.which("lmp")
    if found is None:
        raise UserError("LAMMPS (lmp, Debian package lammps) is not installed")
    return found


def run(input_name, workdir, variables=None):
    """Runs lmp on workdir/input_name in workdir, with -var NAME VALUE for each of `variables`, and
    returns what it printed. One thread: the benchmark compares the peer's cost on one core."""
    cmd = [lmp(), "-in", input_name, "-log", "none"]
    for name, value in (variables or {}).items():
        cmd += ["-var", name, str(value)]
    done = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True,
                          env=dict(os.environ, OMP_NUM_THREADS="1"))
    if done.returncode != 0:
        # LAMMPS says why on its screen output, in the last lines
        last = (done.stdout + done.stderr).strip().splitlines()[-5:]
        raise UserError("%s failed (exit status %d) in %s:\n  %s"
                        % (" ".join(cmd), done.returncode, workdir, "\n  ".join(last)))
    return done.stdout


def ns_per_particle_step(output):
    """ns per particle-step of the last run command in lmp's output: its Loop time over steps x atoms."""
    loops = LOOP_TIME.findall(output)
    if not loops:
        raise UserError("lmp printed no 'Loop time of …' line: no run command completed")
    seconds, steps, atoms = loops[-1]
    return 1e9 * float(seconds) / (int(steps) * int(atoms))
