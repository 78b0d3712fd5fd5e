"""Where the package lives, where its executables are, and the rig values the tools need from
config/rig.yaml (never hard-coded here)."""
import math
import os
import shutil
import sys

import yaml

from tribo_tools import UserError

PACKAGE = "tribo_rig"
EPSILON_0 = 8.8541878128e-12  # F/m
NC_PER_G = 1e6  # 1 C/kg = 1e6 nC/g

# docs/model.md section 6: the saturation surface charge density of the source, 2.64e-5 C/m^2 (the
# breakdown limit), on a bead of relative permittivity EPSILON_R_GLASS, sets Q_max.
BREAKDOWN_SURFACE_CHARGE = 2.64e-5  # C/m^2
EPSILON_R_GLASS = 5.0


def package_root():
    """The package's source directory: TRIBO_ROOT, else the tree this file sits in, else rospkg."""
    env = os.environ.get("TRIBO_ROOT")
    if env:
        return os.path.abspath(env)
    here = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", ".."))
    if os.path.isfile(os.path.join(here, "config", "rig.yaml")):
        return here
    try:
        import rospkg
        return rospkg.RosPack().get_path(PACKAGE)
    except Exception as error:  # rospkg raises several kinds
        raise UserError("cannot find the tribo_rig package (set TRIBO_ROOT): %s" % error)


def executable(name):
    """Path of one of the package's executables (tribo_run, tribo_analyze, ...): TRIBO_BIN, the
    directory the calling tool was started from (build/devel/lib/tribo_rig), or the build tree."""
    candidates = []
    if os.environ.get("TRIBO_BIN"):
        candidates.append(os.environ["TRIBO_BIN"])
    candidates.append(os.path.dirname(os.path.abspath(sys.argv[0])))
    candidates.append(os.path.join(package_root(), "build", "devel", "lib", PACKAGE))
    for directory in candidates:
        path = os.path.join(directory, name)
        if os.path.isfile(path) and os.access(path, os.X_OK):
            return path
    found = shutil.which(name)
    if found:
        return found
    raise UserError("cannot find the executable %s (looked in %s); build the package first (scripts/test "
                    "or scripts/run), or set TRIBO_BIN" % (name, ", ".join(candidates)))


def default_rig_file():
    return os.path.join(package_root(), "config", "rig.yaml")


def default_charging_file():
    return os.path.join(package_root(), "config", "charging.yaml")


def field_threads_for(beads, charging_file=None):
    """The threads the production field's sums take for a bed of `beads` beads: charging.yaml's field_threads
    from field_thread_beads beads on, one below (the C++ FieldSolver's rule)."""
    c = _merge(_load_yaml(default_charging_file()), _load_yaml(charging_file) if charging_file else {})
    return int(c["field_threads"]) if beads >= int(c["field_thread_beads"]) else 1


class RigValues:
    """The few rig values the analysis and the LAMMPS tools need, read from a rig.yaml (a key left out keeps the
    package's default, as in the C++ loader)."""

    def __init__(self, rig_file=None):
        rig_file = rig_file or default_rig_file()
        defaults = _load_yaml(default_rig_file())
        given = _load_yaml(rig_file) if os.path.abspath(rig_file) != os.path.abspath(default_rig_file()) else {}
        merged = _merge(defaults, given)
        self.source = rig_file
        self.bead_radius = 0.5 * float(merged["bead"]["diameter"])  # m
        self.bead_density = float(merged["bead"]["material"]["density"])  # kg/m^3
        self.gravity = float(merged["gravity"])  # m/s^2
        self.frequency = float(merged["shaker"]["frequency"])  # Hz
        self.amplitude = float(merged["shaker"]["amplitude"])  # m
        self.bed_mass = float(merged["bed"]["mass"])  # kg
        self.box_radius = float(merged["box"]["inner_radius"])  # m
        self.time_step = float(merged["integration"]["time_step"])  # s

    @property
    def bead_mass(self):
        """kg, one bead"""
        return self.bead_density * 4.0 / 3.0 * math.pi * self.bead_radius ** 3

    def mass_of_beads(self, count):
        """kg: the bed mass that gives `count` beads (the runners' --bed-mass)"""
        return count * self.bead_mass

    @property
    def max_specific_charge(self):
        """Q_max (C/kg): docs/model.md section 6, 2.64e-5 C/m^2 over the bead's surface, times the
        dielectric sphere's field enhancement 3 eps_r/(eps_r + 2), per bead mass."""
        surface = 4.0 * math.pi * self.bead_radius ** 2
        enhancement = 3.0 * EPSILON_R_GLASS / (EPSILON_R_GLASS + 2.0)
        return BREAKDOWN_SURFACE_CHARGE * surface * enhancement / self.bead_mass


def _load_yaml(path):
    try:
        with open(path) as f:
            data = yaml.safe_load(f) or {}
    except OSError as error:
        raise UserError("cannot read the rig configuration %s: %s" % (path, error.strerror))
    except yaml.YAMLError as error:
        raise UserError("the rig configuration %s is not valid YAML: %s" % (path, error))
    if not isinstance(data, dict):
        raise UserError("the rig configuration %s is not a YAML mapping" % path)
    return data


def _merge(base, over):
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out
