"""LAMMPS files: data files (atom_style sphere), which both codes read (LAMMPS's read_data, our
tribo_collide --data), written and read back here, and written with charges (atom_style hybrid sphere
charge); per-atom value files (`variable … atomfile`); tribo_bench --export-coulomb's charges and forces,
read; and `dump custom` files, read. SI units."""
from dataclasses import dataclass

from tribo_tools import UserError

AXES = ("x", "y", "z")


@dataclass
class Beads:
    """Beads as a data file holds them, one atom type."""
    diameters: list  # m, per bead
    densities: list  # kg/m^3, per bead
    states: list  # per bead (x, y, z, vx, vy, vz, wx, wy, wz): m, m/s, rad/s
    bounds: tuple  # ((xlo, xhi), (ylo, yhi), (zlo, zhi)), m: LAMMPS's box, which every bead must stay in
    title: str = "tribo_rig beads"


def write_data(path, beads, charges=None):
    """Writes `beads` as a data file; repr keeps every digit, so both codes start from the same state.
    With `charges` (C, per bead) the file is for atom_style hybrid sphere charge (LAMMPS only)."""
    if charges is not None and len(charges) != len(beads.states):
        raise UserError("%d charges for %d beads" % (len(charges), len(beads.states)))
    with open(path, "w") as f:
        f.write(f"{beads.title}\n\n{len(beads.states)} atoms\n1 atom types\n")
        for axis, (lo, hi) in zip(AXES, beads.bounds):
            f.write(f"{lo!r} {hi!r} {axis}lo {axis}hi\n")
        if charges is None:
            f.write("\nAtoms # sphere\n\n")  # id type diameter density x y z
            for i, (diameter, density, state) in enumerate(zip(beads.diameters, beads.densities, beads.states), 1):
                f.write(f"{i} 1 {diameter!r} {density!r} " + " ".join(repr(float(x)) for x in state[:3]) + "\n")
        else:
            f.write("\nAtoms # hybrid\n\n")  # id type x y z diameter density q
            for i, (diameter, density, state, q) in enumerate(zip(beads.diameters, beads.densities, beads.states,
                                                                  charges), 1):
                f.write(f"{i} 1 " + " ".join(repr(float(x)) for x in state[:3]) + f" {diameter!r} {density!r} {q!r}\n")
        f.write("\nVelocities\n\n")  # id vx vy vz wx wy wz
        for i, state in enumerate(beads.states, 1):
            f.write(f"{i} " + " ".join(repr(float(x)) for x in state[3:]) + "\n")


def read_data(path):
    """The Beads of a data file as write_data and tribo_bench --export-lammps write them (atom ids 1..N,
    no velocity: at rest). Raises UserError naming the file and line of anything else."""
    header = {"bounds": {}}
    rows = {"Atoms": {}, "Velocities": {}}
    section = None
    try:
        with open(path) as f:
            lines = f.read().splitlines()
    except OSError as error:
        raise UserError("cannot read the LAMMPS data file %s: %s" % (path, error.strerror))

    def fail(number, why):
        raise UserError("%s:%d: %s" % (path, number, why))

    for number, line in enumerate(lines[1:], 2):  # the first line is the title
        words = line.split("#", 1)[0].split()
        if not words:
            continue
        if words[0] in rows:
            section = words[0]
            continue
        if section is None:  # the header: counts and box
            if words[1:] == ["atoms"]:
                header["atoms"] = int(words[0])
            elif len(words) == 4 and words[2:] in [[a + "lo", a + "hi"] for a in AXES]:
                header["bounds"][words[2][0]] = (float(words[0]), float(words[1]))
            elif words[1:] != ["atom", "types"]:
                fail(number, "not a header line this reader knows: %s" % line.strip())
            continue
        if words[0][0].isalpha():
            fail(number, "a section this reader does not know: %s" % words[0])
        want = 7  # Atoms: id type diameter density x y z; Velocities: id vx vy vz wx wy wz
        if len(words) != want:
            fail(number, "this %s line needs %d numbers, has %d" % (section, want, len(words)))
        if int(words[0]) in rows[section]:
            fail(number, "atom %s is listed twice in %s" % (words[0], section))
        rows[section][int(words[0])] = [float(w) for w in words[1:]]
    count = header.get("atoms")
    if count is None or sorted(header["bounds"]) != list(AXES):
        raise UserError("%s: the header needs 'N atoms' and the three box bounds" % path)
    ids = list(range(1, count + 1))
    if sorted(rows["Atoms"]) != ids or not set(rows["Velocities"]) <= set(ids):
        raise UserError("%s: %d atoms in the header, but Atoms (or Velocities) lists other ids" % (path, count))
    atoms = [rows["Atoms"][i] for i in ids]
    still = [0.0] * 6
    return Beads(diameters=[a[1] for a in atoms], densities=[a[2] for a in atoms],
                 states=[tuple(a[3:] + rows["Velocities"].get(i, still)) for i, a in zip(ids, atoms)],
                 bounds=tuple(header["bounds"][a] for a in AXES), title=lines[0].strip())


def write_atomfile(path, values, what):
    """Writes one value per atom (ids 1..N) as a file `variable NAME atomfile` reads; `what` says what it holds."""
    with open(path, "w") as f:
        f.write(f"# {what}\n{len(values)}\n")
        for i, value in enumerate(values, 1):
            f.write(f"{i} {float(value)!r}\n")


@dataclass
class Coulomb:
    """tribo_bench --export-coulomb's file: each bead's charge and the Coulomb force on it from the others."""
    charges: list  # C, per bead
    forces: list  # N, per bead (fx, fy, fz)


def read_coulomb(path, beads):
    """The Coulomb file of a bed of `beads` beads (lines: id charge fx fy fz, ids 1..N in order)."""
    charges, forces = [], []
    with open(path) as f:
        for number, line in enumerate(f, 1):
            words = line.split("#", 1)[0].split()
            if not words:
                continue
            try:
                values = [float(w) for w in words]
            except ValueError:
                values = []
            if len(values) != 5 or values[0] != len(charges) + 1:
                raise UserError("%s:%d: expected 'id charge fx fy fz' for atom %d" % (path, number, len(charges) + 1))
            charges.append(values[1])
            forces.append(tuple(values[2:]))
    if len(charges) != beads:
        raise UserError("%s holds %d beads, not %d" % (path, len(charges), beads))
    return Coulomb(charges=charges, forces=forces)


@dataclass
class DumpFrame:
    """One frame of a `dump custom`: the step and, per atom, its columns' values."""
    step: int
    columns: list  # the names after ITEM: ATOMS
    rows: list  # per atom, floats in the order of `columns`

    def column(self, name):
        k = self.columns.index(name)
        return [row[k] for row in self.rows]


def read_dump(path):
    """Every frame of a `dump custom` file, in order."""
    with open(path) as f:
        blocks = f.read().split("ITEM: TIMESTEP")[1:]
    frames = []
    for block in blocks:
        lines = block.strip().splitlines()
        at = next(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
        frames.append(DumpFrame(step=int(lines[0]), columns=lines[at].split()[2:],
                                rows=[[float(x) for x in line.split()] for line in lines[at + 1:] if line.strip()]))
    return frames
