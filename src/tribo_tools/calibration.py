"""tribo_calibrate: docs/model.md section 7 in one command.

Stage 1, with K_r fixed: sweep the tunnelling distance delta_c; the initial rate falls as a power law
of delta_c (docs/model.md: Q0dot ~ 1/delta_c); pick the delta_c that gives the target Q0dot. Stage 2, at
that delta_c: sweep K_r; Q_inf falls as a power law of K_r; pick the K_r that gives the target Q_inf.
Each stage is a tribo_sweep (resumable, local or Slurm) in DIR/rate and DIR/saturation. The value is
read off a power law in log-log through every run (seeds included) of the two swept values whose
mean figures enclose the target (the whole sweep's power law is reported beside it: Q_inf against
K_r bends as K_r -> 0); its 95% interval comes from that fit's covariance (delta method, Student t on
the residual degrees of freedom).
"""
import argparse
import datetime
import math
import os
import re
import sys

import numpy as np
from scipy import stats

from tribo_tools import UserError, fits
from tribo_tools.rig import default_charging_file, default_rig_file, package_root
from tribo_tools.sweep import Spec, add_engine_options, execute, parse_list, slurm_options

DELTA_C_KEY = "charging.tunnelling_distance"
RELAXATION_KEY = "charging.relaxation_fraction"
TARGET_RATE = 0.75  # nC g^-1 s^-1, the experiment's Q0dot (docs/model.md section 7)
TARGET_SATURATION = 21.4  # nC/g, the experiment's Q_inf


class Stage:
    """One stage's runs, power-law fit and chosen value."""

    def __init__(self, name, key, figure, target, rows):
        self.name, self.key, self.figure, self.target = name, key, figure, target
        done = [r for r in rows if r["kind"] == "run" and r["status"] == "done" and r.get(figure) is not None]
        self.runs = done
        self.failed = [r for r in rows if r["kind"] == "run" and r["status"] != "done"]
        self.points = [r for r in rows if r["kind"] == "point"]
        self.x = np.array([float(r[key]) for r in done])
        self.y = np.array([float(r[figure]) for r in done])
        if len(set(self.x)) < 2:
            raise UserError("%s: fewer than two swept values finished: cannot fit (failed runs: %s)" % (
                name, ", ".join("%s %s" % (r["point"], r["reason"]) for r in self.failed) or "none"))
        # the global power law over the whole sweep, reported; the value is read off the local one through
        # the two swept values whose mean figures enclose the target (the law bends near K_r -> 0)
        self.global_b, self.global_p, _cov, _dof = fits.power_law(self.x, self.y)
        values = sorted(set(self.x))
        means = [float(np.mean(self.y[self.x == v])) for v in values]
        self.local = None
        for k in range(len(values) - 1):
            if (means[k] - target) * (means[k + 1] - target) <= 0:
                self.local = (values[k], values[k + 1])
                break
        use = np.ones(len(self.x), bool) if self.local is None else np.isin(self.x, self.local)
        self.b, self.p, self.covariance, self.dof = fits.power_law(self.x[use], self.y[use])
        # x at which b x^p = target, and its interval by the delta method on (log b, p)
        log_x = (math.log(target) - math.log(self.b)) / self.p
        gradient = np.array([-1.0 / self.p, -log_x / self.p])
        sd = math.sqrt(max(float(gradient @ self.covariance @ gradient), 0.0))
        self.value = math.exp(log_x)
        self.lo = self.hi = None  # two runs leave no residual to estimate an interval from
        if self.dof > 0:
            quantile = stats.t.ppf(0.975, self.dof)
            self.lo, self.hi = math.exp(log_x - quantile * sd), math.exp(log_x + quantile * sd)
        self.bracketed = self.x.min() <= self.value <= self.x.max()

    def model(self, x):
        return self.b * np.power(x, self.p)


def _sig(x, digits=3):
    return float("%.*g" % (digits, x))


def write_charging(path, delta_c, relaxation, note):
    """Sets tunnelling_distance and relaxation_fraction in a charging.yaml, keeping its comments."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError as error:
        raise UserError("cannot read %s: %s" % (path, error.strerror))
    for key, value in (("tunnelling_distance", delta_c), ("relaxation_fraction", relaxation)):
        pattern = re.compile(r"^(%s:\s*)([^\s#]+)" % key, re.M)
        if not pattern.search(text):
            raise UserError("%s has no line '%s:' to set" % (path, key))
        text = pattern.sub(lambda m: m.group(1) + ("%.3g" % value), text, count=1)
    text = re.sub(r"^# calibrated: .*\n", "", text, flags=re.M)
    text = "# calibrated: %s\n" % note + text
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


def write_calibrated_header(path, delta_c, relaxation, note):
    """Sets the calibrated constants in src/core/calibrated.h, where the code's defaults, the configuration
    schema and the generated charging.yaml take them from (a rebuild follows)."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError as error:
        raise UserError("cannot read %s: %s" % (path, error.strerror))
    for name, value in (("TRIBO_CALIBRATED_TUNNELLING_DISTANCE", delta_c),
                        ("TRIBO_CALIBRATED_RELAXATION_FRACTION", relaxation)):
        pattern = re.compile(r"^(#define %s )(\S+)" % name, re.M)
        if not pattern.search(text):
            raise UserError("%s has no '#define %s' to set" % (path, name))
        text = pattern.sub(lambda m: m.group(1) + ("%.3g" % value), text, count=1)
    pattern = re.compile(r'^(#define TRIBO_CALIBRATION_NOTE \\\n  )".*"$', re.M)
    if not pattern.search(text):
        raise UserError("%s has no TRIBO_CALIBRATION_NOTE to set" % path)
    text = pattern.sub(lambda m: m.group(1) + '"%s"' % note.replace("\\", "\\\\").replace('"', '\\"'), text, count=1)
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


def report(out, stage_rate, stage_saturation, fixed_relaxation, args, command):
    from tribo_tools import plots
    lines = ["# Calibration (docs/model.md section 7)", "",
             "Command: `%s`  " % command,
             "Date: %s  " % datetime.date.today().isoformat(),
             "Bed: %g kg, seeds %d per point." % (args.bed_mass, args.seeds), ""]
    for stage, unit, xname, fixed in ((stage_rate, "nC g⁻¹ s⁻¹", "δc (m)", "K_r = %g" % fixed_relaxation),
                                      (stage_saturation, "nC/g", "K_r", "δc = %.3g m" % stage_rate.value)):
        lines += ["## %s: %s against %s (%s fixed)" % (stage.name, stage.figure, xname, fixed), "",
                  "Power law over every run: %s = %.4g × x^%.4f. %s: %s = %.4g × x^%.4f (%d residual "
                  "degrees of freedom)." % (
                      stage.figure, stage.global_b, stage.global_p,
                      "Through the two values that enclose the target, %.3g and %.3g (every seed)" % stage.local
                      if stage.local else "The target is not enclosed; the value comes from the whole sweep",
                      stage.figure, stage.b, stage.p, stage.dof),
                  "Target %.4g %s → **%s = %.4g** (95%%: %s)%s." % (
                      stage.target, unit, xname, stage.value, _range(stage),
                      "" if stage.bracketed else " — outside the swept range: an extrapolation"), "",
                  "| point | %s | seed | Q̇0 (nC g⁻¹ s⁻¹) | Q∞ (nC/g) | τ (s) | K_pw |" % xname,
                  "|---|---|---|---|---|---|---|"]
        for r in stage.runs:
            lines.append("| %s | %s | %s | %s | %s | %s | %s |" % (
                r["point"], r[stage.key], r["seed"], _ci(r, "initial_rate_nC_per_g_s"), _ci(r, "saturation_nC_per_g"),
                _ci(r, "time_constant_s"), _fmt(r.get("K_pw"))))
        for r in stage.failed:
            lines.append("| %s | %s | %s | %s: %s | | | |" % (r["point"], r[stage.key], r["seed"], r["status"],
                                                           r["reason"]))
        lines.append("")
    name_rate = plots.calibration_stage(out, "calibration_rate.png", stage_rate.x, stage_rate.y, *_bars(stage_rate),
                                        *_model(stage_rate), stage_rate.value, stage_rate.target,
                                        "tunnelling distance δc (m)", "dQ/dt at 0 (nC g⁻¹ s⁻¹)")
    name_sat = plots.calibration_stage(out, "calibration_saturation.png", stage_saturation.x, stage_saturation.y,
                                       *_bars(stage_saturation), *_model(stage_saturation), stage_saturation.value,
                                       stage_saturation.target, "relaxation fraction K_r (per 1 µs)", "Q∞ (nC/g)")
    lines += ["![%s](%s)" % (name_rate, name_rate), "", "![%s](%s)" % (name_sat, name_sat), "",
              "Each stage's runs, bags and analyses: `rate/` and `saturation/` (tribo_sweep directories, "
              "`sweep.csv` in each).", ""]
    with open(os.path.join(out, "calibration.md"), "w") as f:
        f.write("\n".join(lines))


def _range(stage):
    return "none: no residual degrees of freedom" if stage.lo is None else "%.4g – %.4g" % (stage.lo, stage.hi)


def _bars(stage):
    lo = np.array([float(r.get(stage.figure + "_lo") if r.get(stage.figure + "_lo") is not None else r[stage.figure])
                   for r in stage.runs])
    hi = np.array([float(r.get(stage.figure + "_hi") if r.get(stage.figure + "_hi") is not None else r[stage.figure])
                   for r in stage.runs])
    return lo, hi


def _model(stage):
    grid = np.geomspace(min(stage.x.min(), stage.value), max(stage.x.max(), stage.value), 100)
    return grid, stage.model(grid)


def _fmt(v):
    return "" if v is None else "%.4g" % v


def _ci(r, name):
    if r.get(name) is None:
        return ""
    if r.get(name + "_lo") is None:
        return "%.4g" % r[name]
    return "%.4g [%.4g, %.4g]" % (r[name], r[name + "_lo"], r[name + "_hi"])


def _read_relaxation(charging_file):
    import yaml
    try:
        with open(charging_file) as f:
            return float((yaml.safe_load(f) or {}).get("relaxation_fraction", 6e-7))
    except (OSError, ValueError, TypeError) as error:
        raise UserError("cannot read relaxation_fraction from %s: %s" % (charging_file, error))


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="tribo_calibrate",
        description="docs/model.md section 7: the delta_c sweep (K_r fixed) to the target initial rate, then the "
                    "K_r sweep at that delta_c to the target saturation; fits, plots and calibration.md in "
                    "--out; --write puts the result in the charging file. Resumable, like tribo_sweep.")
    parser.add_argument("--out", required=True, metavar="DIR")
    parser.add_argument("--delta-c", default="1e-7,1.5e-7,2e-7,3e-7", metavar="M,M,...",
                        help="tunnelling distances to sweep, m (default 1e-7,1.5e-7,2e-7,3e-7)")
    parser.add_argument("--relaxation", default="5e-8,1e-7,2e-7,4e-7", metavar="K,K,...",
                        help="K_r values to sweep at the chosen delta_c (default 5e-8,1e-7,2e-7,4e-7)")
    parser.add_argument("--fixed-relaxation", type=float,
                        help="K_r held during the delta_c sweep (default: the charging file's)")
    parser.add_argument("--target-rate", type=float, default=TARGET_RATE,
                        help="Q0dot to match, nC g^-1 s^-1 (default %g, the experiment)" % TARGET_RATE)
    parser.add_argument("--target-saturation", type=float, default=TARGET_SATURATION,
                        help="Q_inf to match, nC/g (default %g, the experiment)" % TARGET_SATURATION)
    parser.add_argument("--rate-duration", type=float, default=10.0,
                        help="s of vibration per run of the delta_c sweep (default 10: Q0dot needs t <= min(5 s, tau/4))")
    parser.add_argument("--saturation-duration", type=float, default=60.0,
                        help="s of vibration per run of the K_r sweep (default 60, several tau)")
    parser.add_argument("--seeds", type=int, default=2, help="seeds per point (default 2)")
    parser.add_argument("--bed-mass", type=float, default=1e-3, help="kg (default 0.001, the 1 g bed of the source)")
    parser.add_argument("--config", metavar="FILE", help="rig.yaml (default: the package's)")
    parser.add_argument("--charging", metavar="FILE", help="charging.yaml (default: the package's; --write writes it)")
    parser.add_argument("--write", action="store_true", help="write the calibrated delta_c and K_r into the charging file")
    add_engine_options(parser)
    args = parser.parse_args(argv)
    command = "tribo_calibrate " + " ".join(sys.argv[1:] if argv is None else argv)
    try:
        rig_file = os.path.abspath(args.config or default_rig_file())
        charging_file = os.path.abspath(args.charging or default_charging_file())
        deltas = parse_list(args.delta_c, "--delta-c")
        relaxations = parse_list(args.relaxation, "--relaxation")
        for v in deltas + relaxations:
            try:
                if not float(v) > 0:
                    raise ValueError
            except ValueError:
                raise UserError("'%s' is not a positive number" % v)
        if args.seeds < 1:
            raise UserError("--seeds must be at least 1")
        if not (args.target_rate > 0 and args.target_saturation > 0):
            raise UserError("the targets must be > 0")
        fixed_relaxation = args.fixed_relaxation if args.fixed_relaxation is not None else _read_relaxation(charging_file)
        slurm = slurm_options(args)
        os.makedirs(args.out, exist_ok=True)
        seeds = list(range(1, args.seeds + 1))
        mass = [("bed.mass", "%g" % args.bed_mass)]

        def stage(name, key, values, duration, held, figure, target, directory):
            """One sweep of `key` with `held` fixed, and the power-law fit of `figure` to `target`."""
            print("[tribo_calibrate] %s: %s = %s, %s = %s, %g s runs" % (
                name, key, ", ".join(values), held[0], held[1], duration), flush=True)
            spec = Spec([(key, values)], seeds, duration, rig_file, charging_file, mass + [held])
            rows, _failed, complete = execute(spec, os.path.join(args.out, directory), args.jobs, slurm)
            if not complete:
                return None, 0 if complete is None else 130
            fitted = Stage(name, key, figure, target, rows)
            print("[tribo_calibrate] %s = %.4g x %s^%.3f: %s = %.4g (95%%: %s) for %g" % (
                figure, fitted.b, key, fitted.p, key, fitted.value, _range(fitted), target), flush=True)
            return fitted, 0

        rate, status = stage("Stage 1", DELTA_C_KEY, deltas, args.rate_duration,
                             (RELAXATION_KEY, "%g" % fixed_relaxation), "initial_rate_nC_per_g_s", args.target_rate,
                             "rate")
        if rate is None:
            return status
        delta_c = _sig(rate.value)
        saturation, status = stage("Stage 2", RELAXATION_KEY, relaxations, args.saturation_duration,
                                   (DELTA_C_KEY, "%g" % delta_c), "saturation_nC_per_g", args.target_saturation,
                                   "saturation")
        if saturation is None:
            return status
        relaxation = _sig(saturation.value)
        report(args.out, rate, saturation, fixed_relaxation, args, command)
        for stage in (rate, saturation):
            if not stage.bracketed:
                print("[tribo_calibrate] warning: %s's value %.4g is outside the swept range %.4g - %.4g: widen the "
                      "grid" % (stage.name, stage.value, stage.x.min(), stage.x.max()), file=sys.stderr)
        if args.write:
            if not (rate.bracketed and saturation.bracketed):
                raise UserError("not written: a chosen value lies outside its swept range (see above)")
            note = "tunnelling_distance %.3g m, relaxation_fraction %.3g by `%s` on %s (report: %s)" % (
                delta_c, relaxation, command, datetime.date.today().isoformat(), os.path.join(args.out, "calibration.md"))
            write_charging(charging_file, delta_c, relaxation, note)
            header = os.path.join(package_root(), "src", "core", "calibrated.h")
            if os.path.abspath(charging_file) == os.path.join(package_root(), "config", "charging.yaml") and \
                    os.path.isfile(header):
                # the package's own defaults: the code and the schema take them from calibrated.h
                write_calibrated_header(header, delta_c, relaxation, note)
                print("[tribo_calibrate] wrote them into %s too: rebuild (scripts/run or scripts/test build) so "
                      "the code's defaults follow" % header)
            print("[tribo_calibrate] wrote tunnelling_distance = %.3g m, relaxation_fraction = %.3g into %s" % (
                delta_c, relaxation, charging_file))
        print("[tribo_calibrate] report: %s" % os.path.join(os.path.abspath(args.out), "calibration.md"))
    except UserError as error:
        print("tribo_calibrate: %s" % error, file=sys.stderr)
        return 1
    return 0
