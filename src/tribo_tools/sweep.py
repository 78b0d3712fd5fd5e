"""tribo_sweep: independent tribo_run runs over bed masses or any configuration keys, several seeds
each, analysed one by one, then summarised (sweep.csv and plots).

Every run lives in DIR/runs/<id>/ (run.bag, summary.yaml, run.log, analysis/, status.yaml). A run is
done once its status says so; a sweep started again redoes nothing that is done and reruns what failed
or was interrupted. Runs go to parallel processes on this machine, or to Slurm as one job array.
"""
import argparse
import csv
import itertools
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import yaml

from tribo_tools import UserError, fits
from tribo_tools.rig import NC_PER_G, default_charging_file, default_rig_file, executable

DEFAULT_MASSES = [1e-4, 2.5e-4, 5e-4, 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 7e-3, 8e-3]  # kg
FIELD_THREADS_KEY = "charging.field_threads"

# sweep.csv: (column, where in analysis.yaml, scale); intervals get _lo and _hi columns
FIGURES = [
    ("saturation_nC_per_g", ("specific_charge", "saturation"), 1.0, True),
    ("time_constant_s", ("specific_charge", "time_constant"), 1.0, True),
    ("initial_rate_nC_per_g_s", ("specific_charge", "initial_rate"), 1.0, True),
    ("saturation_over_max", ("specific_charge", "saturation_over_max"), 1.0, True),
    ("final_nC_per_g", ("specific_charge", "final"), 1.0, False),
    ("N_pp_per_s", ("collisions", "bead_bead", "rate"), 1.0, False),
    ("N_pw_per_s", ("collisions", "bead_plate", "rate"), 1.0, False),
    ("N_side_wall_per_s", ("collisions", "bead_side_wall", "rate"), 1.0, False),
    ("N_lid_per_s", ("collisions", "bead_lid", "rate"), 1.0, False),
    ("K_pp", ("collisions", "K_pp"), 1.0, False),
    ("K_pw", ("collisions", "K_pw"), 1.0, False),
    ("plate_impact_speed_m_per_s", ("collisions", "bead_plate", "mean_impact_speed"), 1.0, False),
    ("plate_collisions_per_bead_during_tau", ("collisions", "plate_collisions_per_bead_during_tau"), 1.0, False),
    ("H0_mm", ("heights", "H0"), 1e3, False),
    ("height_mean_mm", ("heights", "mean"), 1e3, False),
    ("height_p95_mm", ("heights", "p95"), 1e3, False),
    ("height_max_mm", ("heights", "max"), 1e3, False),
    ("delta_H_mm", ("heights", "delta_H"), 1e3, False),
]


def parse_list(text, what):
    values = [v.strip() for v in text.split(",")]
    if not values or any(v == "" for v in values):
        raise UserError("%s takes a comma-separated list, got '%s'" % (what, text))
    return values


def parse_set(text):
    if "=" not in text or text.startswith("="):
        raise UserError("--set takes KEY=v1,v2,..., got '%s'" % text)
    key, values = text.split("=", 1)
    return key.strip(), parse_list(values, "--set %s" % key)


class Spec:
    """What a sweep runs: points (each a list of (key, value) overrides), seeds, duration, files."""

    def __init__(self, axes, seeds, duration, rig_file, charging_file, fixed=None):
        self.axes = axes  # [(key, [values as strings])]; the grid is their product
        self.seeds = seeds
        self.duration = duration
        self.rig_file = os.path.abspath(rig_file)
        self.charging_file = os.path.abspath(charging_file)
        self.fixed = fixed or []  # [(key, value)] applied to every run
        self.points = [list(zip([k for k, _ in axes], combo)) for combo in
                       itertools.product(*[values for _, values in axes])] if axes else [[]]

    def runs(self):
        for k, point in enumerate(self.points):
            for seed in self.seeds:
                yield "p%02d_s%d" % (k, seed), k, point, seed

    def as_dict(self):
        return {"axes": [{"key": k, "values": v} for k, v in self.axes], "seeds": self.seeds,
                "duration": self.duration, "rig_file": self.rig_file, "charging_file": self.charging_file,
                "fixed": [{"key": k, "value": v} for k, v in self.fixed],
                "points": [{"id": "p%02d" % k, "set": {key: value for key, value in p}}
                           for k, p in enumerate(self.points)]}

    @staticmethod
    def from_dict(d):
        return Spec([(a["key"], a["values"]) for a in d["axes"]], d["seeds"], d["duration"], d["rig_file"],
                    d["charging_file"], [(f["key"], f["value"]) for f in d.get("fixed", [])])

    def field_threads(self):
        for key, value in self.fixed:
            if key == FIELD_THREADS_KEY:
                return int(value)
        return 1


def run_arguments(spec, point, seed, run_dir):
    args = [executable("tribo_run"), "--config", spec.rig_file, "--charging", spec.charging_file,
            "--seed", str(seed), "--out", run_dir]
    if spec.duration is not None:
        args += ["--duration", str(spec.duration)]
    overrides = list(spec.fixed)
    if not any(k == FIELD_THREADS_KEY for k, _ in overrides):
        # one field thread per run: the same result bit for bit as two, and the cores go to parallel runs
        overrides.append((FIELD_THREADS_KEY, "1"))
    for key, value in overrides + list(point):
        if key == "bed.mass":
            args += ["--bed-mass", value]
        else:
            args += ["--set", "%s=%s" % (key, value)]
    return args


class Layout:
    def __init__(self, out):
        self.out = os.path.abspath(out)
        self.runs = os.path.join(self.out, "runs")
        self.spec = os.path.join(self.out, "sweep.yaml")
        self.slurm = os.path.join(self.out, "slurm")

    def run_dir(self, run_id):
        return os.path.join(self.runs, run_id)

    def status(self, run_id):
        path = os.path.join(self.run_dir(run_id), "status.yaml")
        try:
            with open(path) as f:
                return yaml.safe_load(f) or {}
        except (OSError, yaml.YAMLError):
            return {}

    def is_done(self, run_id):
        return (self.status(run_id).get("state") == "done" and
                os.path.isfile(os.path.join(self.run_dir(run_id), "analysis", "analysis.yaml")))


def write_status(run_dir, **fields):
    path = os.path.join(run_dir, "status.yaml")
    with open(path + ".tmp", "w") as f:
        yaml.safe_dump(fields, f, sort_keys=False)
    os.replace(path + ".tmp", path)


def _digest(path):
    import hashlib
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def prepare(spec, layout):
    """Makes DIR and its sweep.yaml; a DIR that holds another sweep is refused. The configuration files'
    digests are kept beside it: a file edited since the sweep began is said (its finished runs used the
    old contents), not refused, since calibrating rewrites the charging file its own stages name."""
    for path in (spec.rig_file, spec.charging_file):
        if not os.path.isfile(path):
            raise UserError("no configuration file %s" % path)
    os.makedirs(layout.runs, exist_ok=True)
    document = spec.as_dict()
    digests = {path: _digest(path) for path in (spec.rig_file, spec.charging_file)}
    digest_file = os.path.join(layout.out, "config_digests.yaml")
    if os.path.isfile(layout.spec):
        with open(layout.spec) as f:
            old = yaml.safe_load(f)
        try:
            with open(digest_file) as f:
                before = yaml.safe_load(f) or {}
        except OSError:
            before = {}
        for path, digest in digests.items():
            if before.get(path) not in (None, digest):
                print("[tribo_sweep] note: %s has changed since this sweep began; its finished runs used the "
                      "earlier contents (give a new --out to run them all with the new one)" % path, file=sys.stderr)
        if old != yaml.safe_load(yaml.safe_dump(document)):
            raise UserError("%s holds another sweep (its sweep.yaml differs from this command's points, seeds, "
                            "duration or files); give another --out, or the same options to resume it" % layout.out)
    else:
        with open(layout.spec + ".tmp", "w") as f:
            f.write("# tribo_sweep: what this directory's runs are (the points' ids name runs/<id>_s<seed>)\n")
            yaml.safe_dump(document, f, sort_keys=False)
        os.replace(layout.spec + ".tmp", layout.spec)
        with open(digest_file, "w") as f:
            yaml.safe_dump(digests, f)


def load_spec(layout):
    try:
        with open(layout.spec) as f:
            return Spec.from_dict(yaml.safe_load(f))
    except OSError:
        raise UserError("%s has no sweep.yaml: not a sweep directory" % layout.out)


# --- one run: tribo_run, then the analysis (the local workers and the Slurm tasks both call this) -------

_child = None


def _forward(signum, _frame):
    if _child is not None and _child.poll() is None:
        _child.send_signal(signal.SIGTERM)


def run_one(layout, run_id):
    global _child
    spec = load_spec(layout)
    found = [r for r in spec.runs() if r[0] == run_id]
    if not found:
        raise UserError("no run %s in %s" % (run_id, layout.spec))
    _id, _k, point, seed = found[0]
    run_dir = layout.run_dir(run_id)
    checkpoint = run_checkpoint(run_dir)
    if checkpoint:
        # an interrupted (or killed) run goes on from its last checkpoint into another bag
        args = [executable("tribo_run"), "--resume", checkpoint, "--out", run_dir]
    else:
        if os.path.isdir(run_dir):
            shutil.rmtree(run_dir)  # a run with no checkpoint starts again from zero
        os.makedirs(run_dir)
        args = run_arguments(spec, point, seed, run_dir)
    write_status(run_dir, state="running", command=" ".join(args), host=os.uname().nodename)
    signal.signal(signal.SIGTERM, _forward)
    signal.signal(signal.SIGINT, _forward)
    started = time.time()
    with open(os.path.join(run_dir, "run.log"), "a" if checkpoint else "w") as log:
        _child = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        code = _child.wait()
    wall = time.time() - started
    if code == 130:
        write_status(run_dir, state="interrupted", reason="interrupted (SIGINT/SIGTERM)", exit_status=code,
                     wall_time=wall)
        return 130
    if code != 0:
        write_status(run_dir, state="failed", reason="tribo_run exited %d: %s" % (code, _last_line(run_dir)),
                     exit_status=code, wall_time=wall)
        return 1
    from tribo_tools import analysis
    from tribo_tools.rig import RigValues
    try:
        result = analysis.analyse(run_bags(run_dir), RigValues(spec.rig_file), protocol="continuous")
        analysis.write_outputs(result, os.path.join(run_dir, "analysis"))
    except UserError as error:
        write_status(run_dir, state="failed", reason="analysis: %s" % error, exit_status=1, wall_time=wall)
        return 1
    write_status(run_dir, state="done", wall_time=wall)
    return 0


def run_checkpoint(run_dir):
    """The run's checkpoint to resume from (tribo_run writes DIR/checkpoint, keeping the one before as
    checkpoint.previous until the new one is whole), or None."""
    for name in ("checkpoint", "checkpoint.previous"):
        path = os.path.join(run_dir, name)
        if os.path.isfile(path):
            return path
    return None


def run_bags(run_dir):
    """The run's bags in order: run.bag, then run_2.bag, run_3.bag, ... of its resumed parts."""
    parts = [name for name in os.listdir(run_dir) if name == "run.bag" or
             (name.startswith("run_") and name.endswith(".bag") and name[4:-4].isdigit())]
    return [os.path.join(run_dir, name) for name in sorted(parts, key=lambda n: int(n[4:-4]) if n != "run.bag" else 1)]


def _last_line(run_dir):
    try:
        with open(os.path.join(run_dir, "run.log")) as f:
            lines = [line.strip() for line in f if line.strip()]
        return lines[-1] if lines else "(no output)"
    except OSError:
        return "(no run.log)"


# --- local: parallel processes ---------------------------------------------------------------------------

class Progress:
    def __init__(self, total, already):
        self.total, self.done, self.failed = total, already, 0
        self.started = time.time()
        self.finished_here = 0

    def line(self, run_id, status, layout):
        self.done += 1
        self.finished_here += 1
        if status.get("state") != "done":
            self.failed += 1
        elapsed = time.time() - self.started
        left = self.total - self.done
        eta = elapsed / self.finished_here * left
        what = status.get("state", "?")
        if what == "done":
            what = "done: " + _brief(layout, run_id)
        else:
            what = "%s: %s" % (what, status.get("reason", ""))
        print("[tribo_sweep] %d/%d  %s %s  (%d failed; ETA %s)" % (
            self.done, self.total, run_id, what, self.failed, _duration(eta)), flush=True)


def _brief(layout, run_id):
    try:
        with open(os.path.join(layout.run_dir(run_id), "analysis", "analysis.yaml")) as f:
            a = yaml.safe_load(f)
        c = a["specific_charge"]
        return "Q_inf %.4g nC/g, tau %.4g s, Q0dot %.4g nC/g/s" % tuple(
            float("nan") if c[k]["value"] is None else c[k]["value"]
            for k in ("saturation", "time_constant", "initial_rate"))
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        return ""


def _duration(seconds):
    if seconds < 90:
        return "%.0f s" % seconds
    if seconds < 5400:
        return "%.0f min" % (seconds / 60)
    return "%.1f h" % (seconds / 3600)


def run_local(layout, pending, jobs, progress):
    """Runs `pending` run ids, `jobs` at a time. SIGINT/SIGTERM: every run is stopped (its bag closed and
    its status 'interrupted'), and the sweep exits 130; started again, it reruns those."""
    script = executable("tribo_sweep")
    queue = list(pending)
    running = {}
    stop = {"now": False}

    def on_signal(signum, _frame):
        stop["now"] = True
        for process in running.values():
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
    old = (signal.signal(signal.SIGINT, on_signal), signal.signal(signal.SIGTERM, on_signal))
    try:
        while queue or running:
            while queue and len(running) < jobs and not stop["now"]:
                run_id = queue.pop(0)
                running[run_id] = subprocess.Popen([sys.executable, script, "--run-one", layout.out, run_id],
                                                   stdin=subprocess.DEVNULL)
            if stop["now"] and not running:
                break
            time.sleep(0.2)
            for run_id, process in list(running.items()):
                if process.poll() is not None:
                    del running[run_id]
                    if layout.status(run_id).get("state") not in ("done", "failed", "interrupted"):
                        os.makedirs(layout.run_dir(run_id), exist_ok=True)
                        if stop["now"]:
                            write_status(layout.run_dir(run_id), state="interrupted", reason="stopped as it started")
                        else:
                            write_status(layout.run_dir(run_id), state="failed",
                                         reason="the worker exited %d before the run's end" % process.returncode)
                    progress.line(run_id, layout.status(run_id), layout)
    finally:
        signal.signal(signal.SIGINT, old[0])
        signal.signal(signal.SIGTERM, old[1])
    return not stop["now"]


# --- summary: sweep.csv and the plots ----------------------------------------------------------------------

def _get(document, path):
    for key in path:
        if not isinstance(document, dict) or key not in document:
            return None
        document = document[key]
    return document


def _figure(document, path, scale):
    entry = _get(document, path)
    if not isinstance(entry, dict) or entry.get("value") is None:
        return None, None, None
    lo, hi = (entry.get("ci95") or [None, None])[:2]
    s = lambda v: None if v is None else v * scale
    return s(entry["value"]), s(lo), s(hi)


def summarise(spec, layout):
    """sweep.csv (a row per run, then a row per point: the mean over its seeds with a 95% interval from
    their spread, or the one run's own interval) and the plots. Returns (rows, failed run ids)."""
    keys = [k for k, _ in spec.axes]
    header = ["kind", "point", "seed", "status", "reason"] + keys
    for name, _path, _scale, _interval in FIGURES:
        header += [name, name + "_lo", name + "_hi"]
    run_rows, point_rows, failed, curves, plot_points = [], [], [], [], []
    for k, point in enumerate(spec.points):
        values = {key: value for key, value in point}
        per_seed = []
        for seed in spec.seeds:
            run_id = "p%02d_s%d" % (k, seed)
            status = layout.status(run_id)
            state = status.get("state", "not run")
            row = {"kind": "run", "point": "p%02d" % k, "seed": seed, "status": state,
                   "reason": status.get("reason", "")}
            row.update(values)
            if state == "done" and layout.is_done(run_id):
                with open(os.path.join(layout.run_dir(run_id), "analysis", "analysis.yaml")) as f:
                    document = yaml.safe_load(f)
                figures = {}
                for name, path, scale, _interval in FIGURES:
                    figures[name] = _figure(document, path, scale)
                    row[name], row[name + "_lo"], row[name + "_hi"] = figures[name]
                per_seed.append(figures)
                if seed == spec.seeds[0]:
                    curves.append((_label(point) or "p%02d" % k, *_curve(layout, run_id, figures)))
            else:
                failed.append((run_id, state, status.get("reason", "")))
            run_rows.append(row)
        row = {"kind": "point", "point": "p%02d" % k, "seed": "", "reason": "",
               "status": "done" if len(per_seed) == len(spec.seeds) else "%d of %d runs done" % (
                   len(per_seed), len(spec.seeds))}
        row.update(values)
        summary = {"x": _x(point, k)}
        for name, _path, _scale, _interval in FIGURES:
            if len(per_seed) == 1:
                v, lo, hi = per_seed[0][name]
            else:
                v, lo, hi = fits.student_interval([s[name][0] for s in per_seed])
            row[name], row[name + "_lo"], row[name + "_hi"] = v, lo, hi
            summary[name] = (v, lo, hi)
        point_rows.append(row)
        plot_points.append(summary)
    rows = run_rows + point_rows
    path = os.path.join(layout.out, "sweep.csv")
    with open(path + ".tmp", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=header)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _cell(row.get(k)) for k in header})
    os.replace(path + ".tmp", path)
    _plots(spec, layout, plot_points, curves)
    return rows, failed


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "%.6g" % v
    return v


def _label(point):
    return ", ".join(("m_b = %g g" % (1e3 * float(v))) if k == "bed.mass" else "%s = %s" % (k.split(".")[-1], v)
                     for k, v in point)


def _x(point, k):
    try:
        return float(point[0][1]) * (1e3 if point[0][0] == "bed.mass" else 1.0)
    except (IndexError, ValueError):
        return float(k)


def _curve(layout, run_id, figures):
    t, q = [], []
    try:
        with open(os.path.join(layout.run_dir(run_id), "analysis", "specific_charge.csv")) as f:
            reader = csv.reader(f)
            next(reader)
            for row in reader:
                t.append(float(row[0]))
                q.append(float(row[1]) / NC_PER_G)
    except (OSError, StopIteration, ValueError):
        pass
    q_inf = figures["saturation_nC_per_g"][0]
    return np.array(t), np.array(q), None if q_inf is None else q_inf / NC_PER_G, figures["time_constant_s"][0]


def _plots(spec, layout, points, curves):
    from tribo_tools import plots
    if not any(p["saturation_nC_per_g"][0] is not None for p in points):
        return
    if spec.axes:
        key = spec.axes[0][0]
        label = "bed mass (g)" if key == "bed.mass" else key
    else:
        label = "point"
    plots.against_parameter(layout.out, "sweep_figures.png", label, points, [
        ("saturation_nC_per_g", "Q∞ (nC/g)", 1.0), ("time_constant_s", "τ (s)", 1.0),
        ("initial_rate_nC_per_g_s", "dQ/dt(0) (nC/g/s)", 1.0), ("K_pw", "K_pw", 1.0), ("K_pp", "K_pp", 1.0),
        ("delta_H_mm", "ΔH (mm)", 1.0)])
    curves = [c for c in curves if len(c[1])]
    if curves:
        plots.master_curve(layout.out, curves)
        plots.all_curves(layout.out, curves)


# --- the command ---------------------------------------------------------------------------------------------

def default_jobs(spec):
    return max(1, (os.cpu_count() or 1) // max(1, spec.field_threads()))


def execute(spec, out, jobs=None, slurm=None, quiet=False):
    """Runs what is not done yet (locally or on Slurm), then summarises. Returns (rows, failed, complete)."""
    layout = Layout(out)
    prepare(spec, layout)
    all_runs = [r[0] for r in spec.runs()]
    pending = [r for r in all_runs if not layout.is_done(r)]
    if not quiet:
        print("[tribo_sweep] %d runs (%d points x %d seeds) in %s: %d done before, %d to run%s" % (
            len(all_runs), len(spec.points), len(spec.seeds), layout.out, len(all_runs) - len(pending),
            len(pending), "" if slurm else " (%d at a time)" % (jobs or default_jobs(spec))), flush=True)
    progress = Progress(len(all_runs), len(all_runs) - len(pending))
    complete = True
    if pending:
        if slurm is not None:
            from tribo_tools import slurm as slurm_engine
            complete = slurm_engine.run(layout, pending, slurm, progress, spec.field_threads())
        else:
            complete = run_local(layout, pending, jobs or default_jobs(spec), progress)
    if complete is None:  # submitted to Slurm, not waiting
        return [], [], None
    rows, failed = summarise(spec, layout)
    return rows, failed, complete


def build_spec(args):
    axes = []
    if args.bed_mass:
        axes.append(("bed.mass", parse_list(args.bed_mass, "--bed-mass")))
    fixed = []
    for text in args.set or []:
        key, values = parse_set(text)
        if key in ("bed.mass", "bed.seed", "run.duration"):
            raise UserError("--set %s: use --bed-mass, --seeds or --duration" % key)
        if len(values) == 1:
            fixed.append((key, values[0]))
        else:
            axes.append((key, values))
    if not axes and not args.bed_mass:
        axes.append(("bed.mass", ["%g" % m for m in DEFAULT_MASSES]))
    for key, values in axes:
        for v in values:
            try:
                float(v)
            except ValueError:
                if v not in ("true", "false"):
                    raise UserError("--set %s: '%s' is not a number" % (key, v))
    if args.seeds < 1:
        raise UserError("--seeds must be at least 1, got %d" % args.seeds)
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    if args.duration is not None and not args.duration > 0:
        raise UserError("--duration must be > 0 s, got %g" % args.duration)
    return Spec(axes, seeds, args.duration, args.config or default_rig_file(),
                args.charging or default_charging_file(), fixed)


def add_engine_options(parser):
    parser.add_argument("--jobs", type=int, help="runs at a time on this machine (default: cores / field threads)")
    parser.add_argument("--slurm", action="store_true", help="submit the runs to Slurm as one job array (sbatch)")
    parser.add_argument("--partition", help="Slurm partition (default: the cluster's default)")
    parser.add_argument("--time", help="Slurm time limit per run, e.g. 2:00:00 (default: the partition's)")
    parser.add_argument("--no-wait", action="store_true",
                        help="with --slurm: submit and return; the same command later collects")


def slurm_options(args):
    if not args.slurm:
        if args.partition or args.time or args.no_wait:
            raise UserError("--partition, --time and --no-wait go with --slurm")
        return None
    from tribo_tools.slurm import SlurmOptions
    return SlurmOptions(args.partition, args.time, not args.no_wait)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--run-one"]:
        if len(argv) != 3:
            print("usage: tribo_sweep --run-one DIR RUN_ID", file=sys.stderr)
            return 2
        try:
            return run_one(Layout(argv[1]), argv[2])
        except UserError as error:
            print("tribo_sweep: %s" % error, file=sys.stderr)
            return 1
    if argv[:1] == ["--run-task"]:
        from tribo_tools import slurm
        return slurm.run_task(argv[1:])
    parser = argparse.ArgumentParser(
        prog="tribo_sweep",
        description="Independent tribo_run runs over bed masses and/or configuration keys (a grid), several "
                    "seeds each, each analysed (tribo_analyze), then sweep.csv and plots in --out. Started again "
                    "with the same options it redoes nothing that finished and reruns what failed or was "
                    "interrupted.")
    parser.add_argument("--bed-mass", metavar="KG,KG,...",
                        help="bed masses in kg (default, when no --set is swept either: 0.1, 0.25, 0.5, 1, 2, ..., 8 g)")
    parser.add_argument("--set", action="append", metavar="KEY=v1,v2,...",
                        help="a rig.yaml key, or charging.KEY; several values are swept (a grid with the other "
                             "swept keys), one value applies to every run")
    parser.add_argument("--seeds", type=int, default=2, help="seeds per point (default 2)")
    parser.add_argument("--first-seed", type=int, default=1, help="the first seed (default 1)")
    parser.add_argument("--duration", type=float, help="s of vibration per run (default: rig.yaml run.duration)")
    parser.add_argument("--config", metavar="FILE", help="rig.yaml (default: the package's)")
    parser.add_argument("--charging", metavar="FILE", help="charging.yaml (default: the package's)")
    parser.add_argument("--out", required=True, metavar="DIR")
    add_engine_options(parser)
    args = parser.parse_args(argv)
    try:
        spec = build_spec(args)
        if args.jobs is not None and args.jobs < 1:
            raise UserError("--jobs must be at least 1")
        rows, failed, complete = execute(spec, args.out, args.jobs, slurm_options(args))
    except UserError as error:
        print("tribo_sweep: %s" % error, file=sys.stderr)
        return 1
    out = os.path.abspath(args.out)
    if complete is None:
        return 0
    if not complete:
        print("[tribo_sweep] stopped; started again with the same options, it reruns what did not finish",
              file=sys.stderr)
        return 130
    for run_id, state, reason in failed:
        print("[tribo_sweep] %s %s: %s" % (run_id, state, reason), file=sys.stderr)
    print("[tribo_sweep] %s/sweep.csv: %d runs, %d failed" % (out, sum(r["kind"] == "run" for r in rows), len(failed)))
    return 1 if failed else 0
