"""tribo_analyze: the docs/model.md section 6 figures of a run from its bags, simulated or recorded.

t = 0 is when the shaking starts, found in the bag (shaker/drive, else shaker/state), never assumed
to be the first stamp's 0. The specific charge comes from electrometer/reading where there is one (as
in the lab), else from bed/charge. What a bag lacks is said once, with the topic it would have needed.
"""
import argparse
import csv
import math
import os
import shutil
import sys
import tempfile

import numpy as np
import yaml

from tribo_tools import UserError, fits
from tribo_tools.bags import CONTACT_TYPES, read_bags
from tribo_tools.rig import NC_PER_G, RigValues

INITIAL_SEGMENT_MAX = 5.0  # s: Q0dot from t <= min(5 s, tau/4) (docs/model.md section 6)


class Shaking:
    """When the shaking starts (t0) and stops in bag time (s), and how that was found."""

    def __init__(self, start, stop, how):
        self.start, self.stop, self.how = start, stop, how


def find_shaking(data):
    drive, state = data.drive, data.shaker
    if len(drive):
        on = np.nonzero((drive["enabled"] > 0) & (drive["amplitude"] > 0))[0]
        if len(on):
            start = float(drive["t"][on[0]])
            off = np.nonzero((drive["t"] > start) & ((drive["enabled"] == 0) | (drive["amplitude"] == 0)))[0]
            stop = float(drive["t"][off[0]]) if len(off) else None
            return Shaking(start, stop, "shaker/drive: first enabled drive")
    if len(state):
        moving = state["amplitude"] > 0
        on = np.nonzero(moving)[0]
        if len(on):
            start = float(state["t"][on[0]])
            how = ("shaker/state: first sample with a non-zero amplitude" if on[0] > 0 else
                   "shaker/state: shaking from its first sample")
            off = np.nonzero((~moving) & (state["t"] > start))[0]
            stop = float(state["t"][off[0]]) if len(off) else None
            return Shaking(start, stop, how)
    return None


def _series_start(data):
    starts = [s["t"][0] for s in (data.bed_charge, data.electrometer, data.shaker) if len(s)]
    return float(min(starts)) if starts else 0.0


class Analysis:
    def __init__(self, rig):
        self.rig = rig
        self.results = {}
        self.not_computed = {}  # figure -> why (the topic it lacked)
        self.notes = []
        self.tables = {}  # name -> (header, rows) for the CSV files
        self.plots = []   # callables(dir) -> file name

    def lack(self, figure, why):
        self.not_computed[figure] = why


def specific_charge_record(data):
    """(bag time s, Q C/kg, source topic): the electrometer's valid readings where there are any, as in
    the lab, else the simulator's bed/charge over its bed mass."""
    meter = data.electrometer
    if len(meter):
        keep = meter["valid"] > 0
        if not np.any(keep):
            raise UserError("electrometer/reading has no valid reading (every one is flagged invalid: the "
                            "electrometer had no bed/charge)")
        return meter["t"][keep], meter["specific_charge"][keep], "electrometer/reading"
    if len(data.bed_charge):
        bc = data.bed_charge
        if np.any(bc["bed_mass"] <= 0):
            raise UserError("bed/charge carries a bed mass of 0 kg: cannot form the specific charge")
        return bc["t"], bc["bead_charge"] / bc["bed_mass"], "bed/charge"
    raise UserError("no charge topic in the bag(s): need electrometer/reading (an instrument's bag) or "
                    "bed/charge (a simulated one); found: %s" % (", ".join(sorted(data.topics)) or "no rig topic"))


def charge_series(data, start, stop):
    """(t since start s, Q C/kg, source topic) of the run, between the start and the stop of the shaking."""
    t, q, source = specific_charge_record(data)
    t = t - start
    keep = t >= -1e-9
    if stop is not None:
        keep &= t <= stop - start + 1e-9
    return np.maximum(t[keep], 0.0), q[keep], source


def fit_charging(a, t, q, pours=None):
    """Q_inf, tau, Q0dot and Q_inf/Q_max into a.results (nC/g), with the fit's table and plot."""
    q_inf, tau, covariance = fits.saturation(t, q)
    if not q_inf.converged and q_inf.value is None and "too few" in q_inf.reason:
        raise UserError("too few points to fit the charging curve: %s" % q_inf.reason)
    window = INITIAL_SEGMENT_MAX
    if tau.value is not None and tau.converged:
        window = min(INITIAL_SEGMENT_MAX, tau.value / 4.0)
    segment = t <= window + 1e-9
    rate, _intercept = fits.linear(t[segment], q[segment])
    method = "linear fit over t <= %.4g s" % window
    if not rate.converged and q_inf.converged and tau.converged and covariance is not None:
        # too few pour points in the segment: the fitted curve's slope at 0, Q_inf / tau (delta method)
        slope = q_inf.value / tau.value
        gradient = np.array([1.0 / tau.value, -q_inf.value / tau.value ** 2])
        half = 1.96 * math.sqrt(max(float(gradient @ covariance @ gradient), 0.0))
        rate = fits.Fit(slope, slope - half, slope + half)
        method = "slope of the fitted curve at t = 0 (Q_inf/tau): fewer than 3 points in t <= %.4g s" % window
    rate.extra["method"] = method
    c = a.results.setdefault("specific_charge", {})
    c["source"] = a.charge_source
    c["points"] = int(len(t))
    c["record"] = {"value": float(np.max(t)), "unit": "s"}
    c["final"] = {"value": float(q[np.argmax(t)]) * NC_PER_G, "unit": "nC/g"}
    c["saturation"] = q_inf.as_dict("nC/g", NC_PER_G)
    c["time_constant"] = tau.as_dict("s")
    c["initial_rate"] = rate.as_dict("nC g^-1 s^-1", NC_PER_G)
    q_max = a.rig.max_specific_charge
    c["max_specific_charge"] = {"value": q_max * NC_PER_G, "unit": "nC/g",
                                "note": "Q_max, docs/model.md section 6, from rig.yaml's bead"}
    if q_inf.value is not None:
        ratio = fits.Fit(q_inf.value / q_max, None if q_inf.lo is None else q_inf.lo / q_max,
                         None if q_inf.hi is None else q_inf.hi / q_max, q_inf.converged, q_inf.reason)
        c["saturation_over_max"] = ratio.as_dict("1")
    c["fit"] = ("least squares of Q_inf (1 - exp(-t/tau)); 95% intervals from the covariance scaled by "
                "n/n_eff (AR(1) effective sample size of the residuals), Student t")
    if not (q_inf.converged and tau.converged):
        a.notes.append("the charging fit did not converge: %s" % (q_inf.reason or tau.reason))

    curve = None
    if q_inf.value is not None and tau.value is not None:
        curve = q_inf.value * -np.expm1(-t / tau.value)
    rows = [[float(ti), float(qi) * NC_PER_G, "" if curve is None else float(ci) * NC_PER_G]
            for ti, qi, ci in zip(t, q, curve if curve is not None else t)]
    a.tables["specific_charge.csv"] = (["t_s", "specific_charge_nC_per_g", "fit_nC_per_g"], rows)

    def plot(directory):
        from tribo_tools import plots
        return plots.charge_curve(directory, t, q, q_inf, tau, covariance, rate, window, pours,
                                  a.charge_source)
    a.plots.append(plot)
    return tau


def collision_figures(a, data, start, n_beads, tau, steady_from=0.0):
    s = data.collisions
    if not len(s):
        a.lack("collision rates, K_pp, K_pw, impact speeds, charge per collision",
               "no collisions/stats (a real rig's bag has none)")
        return
    t = s["t"]

    def chain(k):
        """The back-to-back windows ending at message k, back to the start."""
        links = []
        while k >= 0:
            links.append(k)
            begin = t[k] - s["window"][k]
            if begin <= start + 1e-9:
                break
            earlier = np.nonzero(np.abs(t[:k] - begin) < 1e-6)[0]
            if not len(earlier):
                break
            k = int(earlier[-1])
        return links

    # the run's totals: the chain ending at the last message; from steady_from on, less the chain ending at
    # the message there (both reach back to the same start)
    terms = [(k, 1.0) for k in chain(len(t) - 1)]
    if steady_from > 0:
        at = np.nonzero(t >= start + steady_from - 1e-6)[0]
        if len(at) and at[0] < len(t) - 1:
            terms += [(k, -1.0) for k in chain(int(at[0]))]
    covered = float(sum(sign * s["window"][k] for k, sign in terms))
    out = {"covered": {"value": covered, "unit": "s", "note": "back-to-back collisions/stats windows"}}
    rates = {}
    for kind in CONTACT_TYPES:
        count = float(sum(sign * s[kind + ".count"][k] for k, sign in terms))
        entry = {"collisions": int(round(count)),
                 "rate": {"value": count / covered if covered > 0 else None, "unit": "1/s"}}
        if count > 0:
            for field, unit, key in (("mean_impact_speed", "m/s", "mean_impact_speed"),
                                     ("charge_transferred", "C", "charge_transferred_per_collision"),
                                     ("charge_relaxed", "C", "charge_relaxed_per_collision")):
                weighted = sum(sign * s[kind + "." + field][k] * s[kind + ".count"][k]
                               for k, sign in terms) / count
                entry[key] = {"value": float(weighted), "unit": unit}
        rates[kind] = count / covered if covered > 0 else 0.0
        out[kind] = entry
    both = rates["bead_bead"] + rates["bead_plate"]
    if both > 0:
        out["K_pp"] = {"value": rates["bead_bead"] / both, "unit": "1"}
        out["K_pw"] = {"value": rates["bead_plate"] / both, "unit": "1"}
    if n_beads and tau is not None and tau.value is not None:
        out["plate_collisions_per_bead_during_tau"] = {
            "value": tau.value * rates["bead_plate"] / n_beads, "unit": "1",
            "note": "tau N_pw / N_p"}
    out["beads"] = n_beads
    a.results["collisions"] = out

    header = ["t_s", "window_s"]
    for kind in CONTACT_TYPES:
        header += [kind + "_rate_per_s", kind + "_mean_impact_speed_m_per_s", kind + "_transferred_C",
                   kind + "_relaxed_C"]
    header.append("K_pw")
    rows = []
    for k in range(len(t)):
        row = [t[k] - start, s["window"][k]]
        for kind in CONTACT_TYPES:
            row += [s[kind + ".rate"][k], s[kind + ".mean_impact_speed"][k], s[kind + ".charge_transferred"][k],
                    s[kind + ".charge_relaxed"][k]]
        pp, pw = s["bead_bead.rate"][k], s["bead_plate.rate"][k]
        row.append(pw / (pp + pw) if pp + pw > 0 else "")
        rows.append(row)
    a.tables["collisions.csv"] = (header, rows)

    def plot(directory):
        from tribo_tools import plots
        return plots.collisions(directory, t - start, s)
    a.plots.append(plot)

    def plot_charge(directory):
        from tribo_tools import plots
        return plots.charge_per_collision(directory, t - start, s)
    a.plots.append(plot_charge)


def height_figures(a, data, start, stop, steady_from=0.0):
    h = data.heights
    if not len(h):
        a.lack("bed heights (H0, mean, p95, max, Delta H) and the charge distribution",
               "no particles/states (a real rig's bag has none)")
        return
    t = h["t"] - start
    settled = t <= 1e-9
    vibrating = t > steady_from + 1e-9  # (t = 0: the settled bed)
    if stop is not None:
        vibrating &= t <= stop - start
    out = {"note": "bead-centre heights above the plate's mean position; p95 is the nearest-rank 95th "
                   "percentile over the beads; time averages over the particles/states during the shaking"}
    if np.any(settled):
        # the settled bed: the last state at or before the start of the shaking
        k = np.nonzero(settled)[0][-1]
        out["H0"] = {"value": float(h["p95"][k]), "unit": "m", "note": "p95 of the settled bed at t = 0"}
        out["settled_mean"] = {"value": float(h["mean"][k]), "unit": "m"}
    else:
        a.lack("H0 and Delta H", "no particles/states at or before the start of the shaking")
    if np.any(vibrating):
        for key in ("mean", "p95", "max"):
            out[key] = {"value": float(np.mean(h[key][vibrating])), "unit": "m"}
        out["samples"] = int(np.count_nonzero(vibrating))
        if "H0" in out:
            out["delta_H"] = {"value": out["p95"]["value"] - out["H0"]["value"], "unit": "m",
                              "note": "time-averaged p95 minus H0"}
    a.results["heights"] = out
    a.tables["heights.csv"] = (["t_s", "mean_m", "p95_m", "max_m"],
                               [[float(t[k]), h["mean"][k], h["p95"][k], h["max"][k]] for k in range(len(t))])

    def plot(directory):
        from tribo_tools import plots
        return plots.heights(directory, t, h, out.get("H0", {}).get("value"))
    a.plots.append(plot)

    last_t, radius, position, q = data.last_states
    z = position[:, 2]
    edges = np.histogram_bin_edges(q, bins=min(40, max(5, int(math.sqrt(len(q))) + 1)))
    counts, edges = np.histogram(q, bins=edges)
    a.results["final_charges"] = {
        "t": {"value": float(last_t - start), "unit": "s"},
        "beads": int(len(q)),
        "mean": {"value": float(np.mean(q)), "unit": "C"},
        "std": {"value": float(np.std(q)), "unit": "C"},
        "min": {"value": float(np.min(q)), "unit": "C"},
        "max": {"value": float(np.max(q)), "unit": "C"},
        "positive_fraction": {"value": float(np.mean(q > 0)), "unit": "1"},
    }
    a.tables["charge_histogram.csv"] = (["charge_lo_C", "charge_hi_C", "beads"],
                                        [[edges[k], edges[k + 1], int(counts[k])] for k in range(len(counts))])
    a.tables["final_charges.csv"] = (["bead", "x_m", "y_m", "z_m", "charge_C"],
                                     [[k, position[k, 0], position[k, 1], z[k], q[k]] for k in range(len(q))])

    def plot_hist(directory):
        from tribo_tools import plots
        return plots.charge_histogram(directory, q, z, last_t - start)
    a.plots.append(plot_hist)


def shaker_figures(a, data, start, stop, gravity):
    s = data.shaker
    if not len(s):
        a.lack("measured frequency, amplitude and Gamma", "no shaker/state")
        return
    t = s["t"]
    keep = t >= start
    if stop is not None:
        keep &= t <= stop
    t, x = t[keep], s["displacement"][keep]
    out = {"nominal_frequency": {"value": float(np.median(s["frequency"][keep])), "unit": "Hz"},
           "nominal_amplitude": {"value": float(np.median(s["amplitude"][keep])), "unit": "m"},
           "nominal_relative_acceleration": {"value": float(np.median(s["gamma"][keep])), "unit": "1"}}
    if len(t) >= 8:
        x = x - np.mean(x)
        up = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
        if len(up) >= 2:
            # up-crossings, interpolated linearly between the samples
            crossings = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
            frequency = (len(crossings) - 1) / (crossings[-1] - crossings[0])
            span = (crossings[0] <= t) & (t < crossings[-1])
            amplitude = math.sqrt(2.0) * float(np.sqrt(np.mean(x[span] ** 2)))
            out["frequency"] = {"value": float(frequency), "unit": "Hz", "note": "from displacement up-crossings"}
            out["amplitude"] = {"value": amplitude, "unit": "m", "note": "sqrt(2) x RMS displacement (a sine's)"}
            out["relative_acceleration"] = {"value": amplitude * (2 * math.pi * frequency) ** 2 / gravity,
                                            "unit": "1", "note": "Gamma = A (2 pi f)^2 / g"}
        else:
            a.lack("measured frequency, amplitude and Gamma", "shaker/state holds fewer than two cycles")
    a.results["shaker"] = out


def _prepare(paths, protocol):
    """Reads the bags: one joined run, or one experiment per bag (the pour protocol)."""
    if protocol == "continuous" or len(paths) == 1:
        return "continuous", [read_bags(paths)]
    each = [read_bags([p]) for p in paths]
    if protocol == "pours":
        return "pours", each
    # the pour protocol: every bag has its own experiment, the shaking starting and stopping in it
    shakings = [find_shaking(d) for d in each]
    if all(s is not None and s.stop is not None and s.how != "shaker/state: shaking from its first sample"
           for s in shakings):
        return "pours", each
    # a resumed run: its bags continue each other
    return "continuous", [_join(each)]


def _join(parts):
    from tribo_tools.bags import BagData, Series
    joined = BagData()
    for part in parts:
        joined.paths += part.paths
        joined.notes += part.notes
        joined.topics |= part.topics
    for name in ("shaker", "drive", "bed_charge", "electrometer", "collisions", "heights"):
        series = [getattr(p, name) for p in parts]
        columns = series[0].columns.keys()
        # a run killed after its last checkpoint leaves messages in its bag past where the resumed bag
        # begins: each part counts only until the next part's first row of the same topic
        starts = sorted((s["t"][0], k) for k, s in enumerate(series) if len(s))
        ends = {k: math.inf for k in range(len(series))}
        for (_start, k), (next_start, _next) in zip(starts, starts[1:]):
            ends[k] = next_start
        series = [Series({c: s[c][s["t"] < ends[k]] for c in columns}) if len(s) else s
                  for k, s in enumerate(series)]
        merged = {c: np.concatenate([s[c] for s in series]) for c in columns}
        order = np.argsort(merged["t"], kind="stable")
        setattr(joined, name, Series({c: v[order] for c, v in merged.items()}))
    states = [p.first_states for p in parts if p.first_states is not None]
    joined.first_states = min(states, key=lambda s: s[0]) if states else None
    states = [p.last_states for p in parts if p.last_states is not None]
    joined.last_states = max(states, key=lambda s: s[0]) if states else None
    return joined


def analyse(paths, rig, protocol="auto", start=None, steady_from=0.0):
    """Runs the analysis; returns an Analysis (results, tables, plots, notes). steady_from (s of shaking):
    the collision rates and time-averaged heights count from then on (the charge from the start)."""
    a = Analysis(rig)
    kind, parts = _prepare(paths, protocol)
    for part in parts:
        a.notes += part.notes
    a.results["bags"] = [os.path.abspath(p) for p in paths]
    a.results["protocol"] = kind
    if kind == "pours":
        _analyse_pours(a, parts, start)
        return a
    data = parts[0]
    shaking = find_shaking(data)
    if start is not None:
        t0, stop, how = float(start), None, "given (--start)"
    elif shaking is not None:
        t0, stop, how = shaking.start, shaking.stop, shaking.how
    else:
        t0, stop, how = _series_start(data), None, "no shaker topic: the first charge sample"
        a.lack("the start of the shaking", "no shaker/state or shaker/drive (t = 0 taken at the first charge sample)")
    a.results["start"] = {"value": t0, "unit": "s (bag time)", "found_by": how}
    if stop is not None:
        a.results["stop"] = {"value": stop, "unit": "s (bag time)"}
    t, q, source = charge_series(data, t0, stop)
    a.charge_source = source
    tau = fit_charging(a, t, q)
    n_beads = 0
    if len(data.bed_charge):
        n_beads = int(data.bed_charge["bead_count"][-1])
    elif data.last_states is not None:
        n_beads = len(data.last_states[3])
    if steady_from > 0:
        a.results["steady_from"] = {"value": float(steady_from), "unit": "s of shaking",
                                    "note": "collision rates and time-averaged heights from then on"}
    collision_figures(a, data, t0, n_beads, tau, steady_from)
    height_figures(a, data, t0, stop, steady_from)
    shaker_figures(a, data, t0, stop, rig.gravity)
    return a


def _analyse_pours(a, parts, start):
    """One point Q(t_v) per bag: t_v the shaking's duration, Q the mean of the readings after it stopped
    (the pours), or the bag's last reading when it never stopped."""
    points = []
    for data in parts:
        path = data.paths[0]
        shaking = find_shaking(data)
        if shaking is None:
            raise UserError("%s: no start of the shaking in shaker/drive or shaker/state: cannot tell its "
                            "vibration time" % path)
        try:
            t, q, _source = specific_charge_record(data)
        except UserError as error:
            raise UserError("%s: %s" % (path, error))
        if shaking.stop is not None and np.any(t >= shaking.stop):
            pour = t >= shaking.stop
            vibration = shaking.stop - shaking.start
        else:
            pour = t == t.max()
            vibration = float(t.max()) - shaking.start
        points.append((vibration, float(np.mean(q[pour])), int(np.count_nonzero(pour)), path))
    points.sort()
    t = np.array([p[0] for p in points])
    q = np.array([p[1] for p in points])
    a.charge_source = "electrometer/reading (pours)" if all(len(d.electrometer) for d in parts) else "bed/charge"
    # repeats: vibration times within 1% (or 0.05 s) of each other are one t_v
    groups = []
    for k, tv in enumerate(t):
        if groups and abs(tv - groups[-1][0]) <= max(0.05, 0.01 * tv):
            groups[-1][1].append(k)
        else:
            groups.append([tv, [k]])
    summary = []
    for tv, members in groups:
        mean, lo, hi = fits.student_interval(q[members])
        summary.append((float(np.mean(t[members])), mean, lo, hi, len(members)))
    fit_charging(a, t, q, pours=summary)
    a.results["pours"] = [{"bag": p[3], "vibration_time": p[0], "specific_charge": p[1] * NC_PER_G,
                           "readings": p[2]} for p in points]
    a.results["pour_points"] = {"unit": "s, nC/g", "points": [
        {"vibration_time": s[0], "specific_charge": s[1] * NC_PER_G,
         "ci95": [None if s[2] is None else s[2] * NC_PER_G, None if s[3] is None else s[3] * NC_PER_G],
         "repeats": s[4]} for s in summary]}
    a.tables["pours.csv"] = (["bag", "vibration_time_s", "specific_charge_nC_per_g", "readings"],
                             [[p[3], p[0], p[1] * NC_PER_G, p[2]] for p in points])
    a.lack("collision rates, heights, charge distribution", "the pour protocol: one point per bag")


def write_outputs(a, out_dir):
    """Writes analysis.yaml, the CSV tables and the plots into out_dir, all or nothing: everything is
    made in a temporary directory beside it and moved in at the end."""
    parent = os.path.dirname(os.path.abspath(out_dir)) or "."
    try:
        os.makedirs(parent, exist_ok=True)
    except OSError as error:
        raise UserError("cannot make %s: %s" % (parent, error.strerror))
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        raise UserError("--out %s exists and is not a directory" % out_dir)
    staging = tempfile.mkdtemp(prefix=".tribo_analyze_", dir=parent)
    try:
        for name, (header, rows) in a.tables.items():
            with open(os.path.join(staging, name), "w", newline="") as f:
                writer = csv.writer(f)
                writer.writerow(header)
                writer.writerows(rows)
        written = []
        for plot in a.plots:
            name = plot(staging)
            if name:
                written.append(name)
        document = dict(a.results)
        document["not_computed"] = a.not_computed
        document["notes"] = a.notes
        document["files"] = sorted(list(a.tables) + written)
        with open(os.path.join(staging, "analysis.yaml"), "w") as f:
            f.write("# tribo_analyze: docs/model.md section 6 figures (unit beside each; ci95 = 95% confidence "
                    "interval)\n")
            yaml.safe_dump(_plain(document), f, sort_keys=False, default_flow_style=None, width=110)
        os.makedirs(out_dir, exist_ok=True)
        for name in os.listdir(staging):
            os.replace(os.path.join(staging, name), os.path.join(out_dir, name))
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _plain(x):
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return None if not np.isfinite(x) else float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    return x


def summary_lines(a):
    c = a.results.get("specific_charge", {})
    lines = []

    def fmt(entry):
        if not entry or entry.get("value") is None:
            return "n/a"
        lo, hi = entry.get("ci95", [None, None])
        ci = "" if lo is None else " [%.4g, %.4g]" % (lo, hi)
        flag = " (the fit did not converge)" if entry.get("converged") is False else ""
        unit = "" if entry["unit"] == "1" else " " + entry["unit"]
        return "%.4g%s%s%s" % (entry["value"], ci, unit, flag)
    lines.append("Q_inf = %s, tau = %s, Q0dot = %s (from %s, %d points)" % (
        fmt(c.get("saturation")), fmt(c.get("time_constant")), fmt(c.get("initial_rate")), c.get("source"),
        c.get("points", 0)))
    col = a.results.get("collisions")
    if col:
        lines.append("N_pp = %.4g /s, N_pw = %.4g /s, side wall %.4g /s, K_pw = %s" % (
            col["bead_bead"]["rate"]["value"], col["bead_plate"]["rate"]["value"],
            col["bead_side_wall"]["rate"]["value"], fmt(col.get("K_pw"))))
    h = a.results.get("heights")
    if h and "p95" in h:
        lines.append("heights: H0 %s, mean %s, p95 %s, max %s, Delta H %s" % tuple(
            fmt(h.get(k)) for k in ("H0", "mean", "p95", "max", "delta_H")))
    s = a.results.get("shaker")
    if s and "frequency" in s:
        lines.append("shaker: %.4g Hz, %.4g m, Gamma %.3f (measured)" % (
            s["frequency"]["value"], s["amplitude"]["value"], s["relative_acceleration"]["value"]))
    return lines


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="tribo_analyze",
        description="docs/model.md section 6 figures of one run from its bag(s), simulated or recorded: "
                    "analysis.yaml, CSV tables and PNG plots in --out. Several bags of one run (a resumed "
                    "run) are joined in time order; several bags each with its own start and stop of the shaking are "
                    "the pour protocol (one point Q(t_v) per bag).")
    parser.add_argument("bags", nargs="+", metavar="BAG")
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory (made; files replaced)")
    parser.add_argument("--config", metavar="FILE", help="rig.yaml for the bead size and density (Q_max) and g "
                                                         "(default: the package's config/rig.yaml)")
    parser.add_argument("--protocol", choices=("auto", "continuous", "pours"), default="auto",
                        help="continuous: one run (bags joined); pours: one vibration time per bag; auto: pours "
                             "when every bag has its own start and stop of the shaking")
    parser.add_argument("--start", type=float, metavar="T",
                        help="bag time (s) at which the shaking starts, if the bag cannot tell")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    try:
        import matplotlib
        matplotlib.use("Agg")
        rig = RigValues(args.config)
        a = analyse(args.bags, rig, args.protocol, args.start)
        write_outputs(a, args.out)
    except UserError as error:
        print("tribo_analyze: %s" % error, file=sys.stderr)
        return 1
    if not args.quiet:
        for note in a.notes:
            print("tribo_analyze: note: %s" % note, file=sys.stderr)
        if a.not_computed:
            print("tribo_analyze: not computed: " + "; ".join(
                "%s (%s)" % (k, v) for k, v in a.not_computed.items()), file=sys.stderr)
        for line in summary_lines(a):
            print(line)
        print("tribo_analyze: wrote %s/analysis.yaml and %d more files" % (args.out, len(a.tables) + len(a.plots)))
    return 0
