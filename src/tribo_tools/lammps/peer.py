"""The peer's input: where the reference LAMMPS input is, the world it sets up besides the contact law
(read from its lines, so that our core can be told the same), the edits the tools make to it, and its
three contact lines (bead-bead, plate, side wall) rewritten so that Debian 12's LAMMPS (29 Sep 2021)
computes the same forces as our core, collision by collision (scripts/collisions checks that to 1e-3).

The reference input, as shipped, differs from docs/model.md §2 in four ways on this LAMMPS version:
- no `limit_damping`: the damped normal force turns attractive as the bodies part, and the friction
  limit is mu |F_n| through that tail too; docs/model.md clamps F_n >= 0. A sliding impact then takes
  about 5% more friction impulse than docs/model.md's law gives.
- Tsuji's alpha without the sqrt(2) of docs/model.md (and without the clamp): the e' it is given is not the
  e a collision produces. Here e' is chosen so that LAMMPS's alpha(e') equals the alpha our core uses
  for the configured e (which includes the clamp).
- fix wall/gran's hertz/material forms the wall's stiffness as E/(2(1-nu)) of the wall's own values
  (fix_wall_gran.cpp), not the glass-PP E_eff; E below is chosen so that this equals our E_eff.
- fix wall/gran's Mindlin stiffness with NULL is not the glass-PP G_eff; the explicit coefficient
  below is k_t / a = 8 G_eff.
The side wall stays LAMMPS's `zcylinder`, whose contact law is curved (R_eff = 1.02 R; docs/model.md's
wall is flat): that changes the contact's duration, not its outcome (the collisions tool measures it).
"""
import math
import os
import re
from dataclasses import dataclass

from tribo_tools import UserError
from tribo_tools.lammps.ours import contact_constants
from tribo_tools.rig import package_root

# the reference input's own name: heights.in includes it by that name, so its working copy keeps it
REFERENCE_NAME = "vibrated_bed.in"
HEIGHTS_NAME = "heights.in"  # the reference input, then bead heights dumped (the bed cross-check)


def input_path(name):
    """One of the project's LAMMPS inputs (scripts/lammps/)."""
    return os.path.join(package_root(), "scripts", "lammps", name)


def reference_input_path():
    """The peer's input: scripts/lammps/vibrated_bed.in, or the file TRIBO_LAMMPS_INPUT names."""
    return os.environ.get("TRIBO_LAMMPS_INPUT") or input_path(REFERENCE_NAME)


def read_input(path):
    """A LAMMPS input, as text."""
    try:
        with open(path) as f:
            return f.read()
    except OSError as error:
        raise UserError("cannot read the LAMMPS input %s: %s" % (path, error.strerror))


def reference_input():
    """The peer's input, as text."""
    return read_input(reference_input_path())


def bed_data_name(beads):
    """The data file the reference input reads (read_data beads_${N}.data)."""
    return f"beads_{beads}.data"


def _commands(text):
    """The input with its comment lines blanked: what LAMMPS reads."""
    return "\n".join("" if line.lstrip().startswith("#") else line for line in text.splitlines())


def _only(pattern, text, what):
    found = re.findall(pattern, _commands(text), re.M)
    if len(found) != 1:
        raise UserError("the LAMMPS input has %d %s lines, the tools expect one" % (len(found), what))
    return found[0]


@dataclass(frozen=True)
class World:
    """What a LAMMPS input sets up besides the contact law, read from its lines. It is the reference
    scenario's (today the same values as config/rig.yaml's), so the cross-checks tell our core the same
    (our_overrides) rather than rely on rig.yaml's: the two codes then differ only in the code."""
    time_step: float  # s
    gravity: float  # m/s^2, along -z
    wiggle_amplitude: float  # m, the plate's and side wall's
    wiggle_period: float  # s
    cylinder_radius: float  # m, the side wall (zcylinder)

    @property
    def wiggle_frequency(self):
        """Hz"""
        return 1.0 / self.wiggle_period

    @property
    def wiggle_angular_frequency(self):
        """rad/s"""
        return 2 * math.pi * self.wiggle_frequency

    def plate_height(self, t):
        """m above the plate's mean position at t s. LAMMPS's wiggle moves the wall as lo + A - A cos(wt)
        (fix_wall_gran.cpp, not A sin(wt)): it starts at rest at its lowest point and oscillates about
        +A, so LAMMPS's z is ours (the rig frame) plus wiggle_amplitude."""
        return -self.wiggle_amplitude * math.cos(self.wiggle_angular_frequency * t)

    def our_overrides(self, shaken=True, gravity=True):
        """rig.yaml overrides (KEY=VALUE) that put our core in this world: its step, gravity, cup and
        drive, the drive started as the wiggle starts (our phase -pi/2: the plate at rest, lowest)."""
        return [f"integration.time_step={self.time_step!r}", f"gravity={self.gravity if gravity else 0.0!r}",
                f"box.inner_radius={self.cylinder_radius!r}", f"shaker.enabled={'true' if shaken else 'false'}",
                f"shaker.amplitude={self.wiggle_amplitude!r}", f"shaker.frequency={self.wiggle_frequency!r}",
                f"shaker.phase={-0.5 * math.pi!r}"]


WIGGLE = r"wiggle z (\S+) (\S+)"
GRAVITY = r"^fix \S+ all gravity (\S+) vector 0 0 -1[ \t]*$"


def world(text):
    """The World a LAMMPS input sets up; raises UserError if its lines are not of the expected form."""
    wiggles = set(re.findall(WIGGLE, _commands(text)))
    if len(wiggles) != 1:
        raise UserError("the LAMMPS input's walls should wiggle alike (wiggle z A PERIOD), found: %s"
                        % (sorted(wiggles) or "no wiggle"))
    amplitude, period = wiggles.pop()
    return World(time_step=float(_only(r"^timestep (\S+)[ \t]*$", text, "timestep")),
                 gravity=float(_only(GRAVITY, text, "fix gravity … vector 0 0 -1")),
                 wiggle_amplitude=float(amplitude), wiggle_period=float(period),
                 cylinder_radius=float(_only(r"zcylinder (\S+)", text, "zcylinder")))


def side_wall_contact_radius(text):
    """m: zcylinder's contact law takes the wall as a sphere of radius -2 r_c (fix_wall_gran.cpp)."""
    return -2 * world(text).cylinder_radius


def _edit(text, pattern, replacement, count, what):
    """The input with `pattern` replaced in its command lines, where it must occur `count` times."""
    lines = text.splitlines(keepends=True)
    found = 0
    for k, line in enumerate(lines):
        if not line.lstrip().startswith("#"):
            lines[k], n = re.subn(pattern, replacement, line)
            found += n
    if found != count:
        raise UserError("the LAMMPS input has %d %s, the tools expect %d" % (found, what, count))
    return "".join(lines)


def with_cylinder_radius(text, radius):
    """The input with its side wall at `radius` m."""
    return _edit(text, r"zcylinder \S+", f"zcylinder {radius}", 1, "zcylinder side walls")


def without_wiggle(text):
    """The input with plate and side wall at rest."""
    return _edit(text, " " + WIGGLE, "", 2, "wiggling walls")


def without_gravity(text):
    """The input without its gravity fix."""
    return _edit(text, GRAVITY + "\n?", "", 1, "fix gravity lines")


def keeping_data_velocities(text):
    """The input without its `velocity all set 0 0 0`: the beads keep the data file's velocities."""
    return _edit(text, r"^velocity all set 0 0 0[ \t]*\n?", "", 1, "'velocity all set 0 0 0' lines")


def with_held_forces(text, atomfiles):
    """The input with a force held on each atom (fix addforce; `atomfiles`: the three files of its x, y and z
    components, N, as files.write_atomfile writes them), the beads keeping the data file's velocities: a
    charged bed's Coulomb forces frozen, at the cost of mechanics alone."""
    text = keeping_data_velocities(text)
    # atomfile variables look atoms up by id
    text = _edit(text, r"^atom_style sphere[ \t]*$", "atom_style sphere\natom_modify map array", 1,
                 "'atom_style sphere' lines")
    held = "".join(f"variable held_f{axis} atomfile {name}\n" for axis, name in zip("xyz", atomfiles))
    held += "fix held_forces all addforce v_held_fx v_held_fy v_held_fz\n"
    return _edit(text, r"^(fix \S+ all gravity .*\n)", "\\1" + held, 1, "fix gravity lines")


def with_held_charges(text, cutoff):
    """The input with a charge on each atom (the data file's, atom_style hybrid sphere charge, as
    files.write_data writes it with charges) and their Coulomb forces, every pair within `cutoff` m
    (pair coul/cut, beside the contact law), the beads keeping the data file's velocities."""
    text = keeping_data_velocities(text)
    text = _edit(text, r"^atom_style sphere[ \t]*$", "atom_style hybrid sphere charge", 1, "'atom_style sphere' lines")
    text = _edit(text, r"^pair_style granular[ \t]*$", f"pair_style hybrid/overlay granular coul/cut {cutoff!r}", 1,
                 "'pair_style granular' lines")
    return _edit(text, r"^pair_coeff \* \* (.*\n)", "pair_coeff * * granular \\1pair_coeff * * coul/cut\n", 1,
                 "'pair_coeff * *' lines")


def peer_input(kind, reference_text, rig):
    """The peer's input: the reference as shipped ("reference") or with docs/model.md's law ("model",
    the contact constants our core forms from `rig`'s rig.yaml)."""
    if kind == "reference":
        return reference_text
    return model_matched_input(reference_text, contact_constants(rig))


TSUJI = (1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218)  # LAMMPS's polynomial, no sqrt(2)


def tsuji_polynomial(e):
    return sum(c * e ** k for k, c in enumerate(TSUJI))


def lammps_restitution_for(alpha):
    """The e' whose LAMMPS damping prefactor (Tsuji's polynomial, falling in e') is alpha."""
    lo, hi = 0.0, 1.0
    if not tsuji_polynomial(hi) <= alpha <= tsuji_polynomial(lo):
        raise UserError(f"damping prefactor {alpha} is outside what LAMMPS's Tsuji polynomial can give")
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if tsuji_polynomial(mid) > alpha else (lo, mid)
    return 0.5 * (lo + hi)


def model_matched_lines(constants, wall_poisson):
    """The three contact lines' coefficients, keyed as in the reference input's lines."""
    return {
        "bead_bead_restitution": lammps_restitution_for(constants["bead_bead.damping_alpha"]),
        "bead_box_restitution": lammps_restitution_for(constants["bead_box.damping_alpha"]),
        "wall_youngs": 2 * (1 - wall_poisson) * constants["bead_box.youngs_eff"],
        "wall_tangential_stiffness": 8 * constants["bead_box.shear_eff"],
    }


PAIR = re.compile(r"^(pair_coeff \* \* hertz/material \S+) (\S+) (\S+) (tangential mindlin \S+ \S+ \S+ damping tsuji)\s*$",
                  re.M)
WALL = re.compile(r"^(fix \S+ all wall/gran granular hertz/material) (\S+) (\S+) (\S+) tangential mindlin (\S+) (\S+) (\S+) "
                  r"damping tsuji (.*)$", re.M)


def model_matched_input(reference_text, constants):
    """The reference input with docs/model.md's law; raises if its contact lines are not the expected three."""
    if len(PAIR.findall(reference_text)) != 1 or len(WALL.findall(reference_text)) != 2:
        raise UserError("the reference input no longer has one pair_coeff hertz/material line and two "
                        "fix wall/gran granular lines of the expected form")
    wall_poisson = {float(m.group(4)) for m in WALL.finditer(reference_text)}
    if len(wall_poisson) != 1:
        raise UserError("the reference input's two walls have different Poisson ratios")
    c = model_matched_lines(constants, wall_poisson.pop())
    text = PAIR.sub(lambda m: f"{m.group(1)} {c['bead_bead_restitution']:.8f} {m.group(3)} {m.group(4)} limit_damping",
                    reference_text)
    text = WALL.sub(lambda m: f"{m.group(1)} {c['wall_youngs']:.8e} {c['bead_box_restitution']:.8f} {m.group(4)} "
                              f"tangential mindlin {c['wall_tangential_stiffness']:.8e} {m.group(6)} {m.group(7)} "
                              f"damping tsuji limit_damping {m.group(8)}", text)
    return text
