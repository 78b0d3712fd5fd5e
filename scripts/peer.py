"""The peer's input with docs/model.md's contact law: the reference LAMMPS input, its three contact lines
(bead-bead, plate, side wall) rewritten so that Debian 12's LAMMPS (29 Sep 2021) computes the same
forces as our core, collision by collision (scripts/collisions checks that to 1e-3).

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
wall is flat): that changes the contact's duration, not its outcome (collisions.py measures it).
"""
import os
import re
import subprocess

TSUJI = (1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218)  # LAMMPS's polynomial, no sqrt(2)


def tsuji_polynomial(e):
    return sum(c * e ** k for k, c in enumerate(TSUJI))


def lammps_restitution_for(alpha):
    """The e' whose LAMMPS damping prefactor (Tsuji's polynomial, falling in e') is alpha."""
    lo, hi = 0.0, 1.0
    if not tsuji_polynomial(hi) <= alpha <= tsuji_polynomial(lo):
        raise ValueError(f"damping prefactor {alpha} is outside what LAMMPS's Tsuji polynomial can give")
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if tsuji_polynomial(mid) > alpha else (lo, mid)
    return 0.5 * (lo + hi)


def our_constants(bin_dir, sets=()):
    """The contact constants our core forms from config/rig.yaml (tribo_collide --constants)."""
    cmd = [os.path.join(bin_dir, "tribo_collide"), "--constants"]
    for kv in sets:
        cmd += ["--set", kv]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return {k: float(v) for k, v in (line.split() for line in out.splitlines())}


def model_matched_lines(constants, wall_poisson):
    """The three contact lines' coefficients, keyed as in the reference input's lines."""
    return {
        "bead_bead_restitution": lammps_restitution_for(constants["bead_bead.damping_alpha"]),
        "bead_box_restitution": lammps_restitution_for(constants["bead_box.damping_alpha"]),
        "wall_youngs": 2 * (1 - wall_poisson) * constants["bead_box.youngs_eff"],
        "wall_tangential_stiffness": 8 * constants["bead_box.shear_eff"],
    }


def peer_input(kind, reference_text, bin_dir):
    """The peer's input: the reference as shipped ("reference") or with docs/model.md's law ("model")."""
    if kind == "reference":
        return reference_text
    return model_matched_input(reference_text, our_constants(bin_dir))


def side_wall_contact_radius(reference_text):
    """m: zcylinder's contact law takes the wall as a sphere of radius -2 r_c (fix_wall_gran.cpp)."""
    found = re.search(r"zcylinder (\S+)", reference_text)
    if not found:
        raise ValueError("the reference input has no zcylinder side wall")
    return -2 * float(found.group(1))


PAIR = re.compile(r"^(pair_coeff \* \* hertz/material \S+) (\S+) (\S+) (tangential mindlin \S+ \S+ \S+ damping tsuji)\s*$",
                  re.M)
WALL = re.compile(r"^(fix \S+ all wall/gran granular hertz/material) (\S+) (\S+) (\S+) tangential mindlin (\S+) (\S+) (\S+) "
                  r"damping tsuji (.*)$", re.M)


def model_matched_input(reference_text, constants):
    """The reference input with docs/model.md's law; raises if its contact lines are not the expected three."""
    if len(PAIR.findall(reference_text)) != 1 or len(WALL.findall(reference_text)) != 2:
        raise ValueError("the reference input no longer has one pair_coeff hertz/material line and two "
                         "fix wall/gran granular lines of the expected form")
    wall_poisson = {float(m.group(4)) for m in WALL.finditer(reference_text)}
    if len(wall_poisson) != 1:
        raise ValueError("the reference input's two walls have different Poisson ratios")
    c = model_matched_lines(constants, wall_poisson.pop())
    text = PAIR.sub(lambda m: f"{m.group(1)} {c['bead_bead_restitution']:.8f} {m.group(3)} {m.group(4)} limit_damping",
                    reference_text)
    text = WALL.sub(lambda m: f"{m.group(1)} {c['wall_youngs']:.8e} {c['bead_box_restitution']:.8f} {m.group(4)} "
                              f"tangential mindlin {c['wall_tangential_stiffness']:.8e} {m.group(6)} {m.group(7)} "
                              f"damping tsuji limit_damping {m.group(8)}", text)
    return text
