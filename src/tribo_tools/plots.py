"""PNG plots of the analysis, the sweep and the calibration (matplotlib, off-screen)."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tribo_tools import fits  # noqa: E402
from tribo_tools.bags import CONTACT_TYPES  # noqa: E402
from tribo_tools.rig import NC_PER_G  # noqa: E402

LABELS = {"bead_bead": "bead–bead", "bead_plate": "bead–plate", "bead_side_wall": "bead–side wall",
          "bead_lid": "bead–lid"}
PC = 1e12  # C -> pC


def _save(fig, directory, name):
    fig.tight_layout()
    fig.savefig(os.path.join(directory, name), dpi=110)
    plt.close(fig)
    return name


def charge_curve(directory, t, q, q_inf, tau, covariance, rate, window, pours, source):
    fig, ax = plt.subplots(figsize=(7, 4.2))
    if pours:
        ax.plot(t, q * NC_PER_G, "o", ms=3, color="0.6", label="each pour")
        tv = np.array([p[0] for p in pours])
        mean = np.array([p[1] for p in pours]) * NC_PER_G
        err = np.array([[0 if p[2] is None else p[1] - p[2], 0 if p[3] is None else p[3] - p[1]] for p in pours]).T
        ax.errorbar(tv, mean, yerr=err * NC_PER_G, fmt="s", color="k", capsize=3, label="mean of repeats (95%)")
    else:
        ax.plot(t, q * NC_PER_G, "-", lw=1, color="0.3", label=source)
    if q_inf.value is not None and tau.value is not None:
        grid = np.linspace(0, max(float(np.max(t)), 1e-9), 400)
        ax.plot(grid, q_inf.value * -np.expm1(-grid / tau.value) * NC_PER_G, "r-", lw=1.5,
                label="fit: Q∞ = %.3g nC/g, τ = %.3g s" % (q_inf.value * NC_PER_G, tau.value))
        if covariance is not None:
            lo, hi = fits.saturation_band(grid, q_inf.value, tau.value, covariance)
            ax.fill_between(grid, lo * NC_PER_G, hi * NC_PER_G, color="r", alpha=0.2, lw=0, label="95% band")
    if rate.value is not None:
        segment = np.linspace(0, window, 20)
        ax.plot(segment, rate.value * segment * NC_PER_G + (q[0] * NC_PER_G if len(q) and not pours else 0), "b--",
                lw=1.2, label="dQ/dt at 0: %.3g nC g⁻¹ s⁻¹" % (rate.value * NC_PER_G))
    ax.set_xlabel("vibration time t (s)")
    ax.set_ylabel("specific charge Q (nC/g)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    return _save(fig, directory, "specific_charge.png")


def collisions(directory, t, s):
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for kind in CONTACT_TYPES:
        rate = s[kind + ".rate"]
        if np.any(rate > 0):
            ax.plot(t, rate, label=LABELS[kind])
    ax.set_ylabel("collision rate (1/s)")
    ax.set_yscale("symlog", linthresh=1)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    pp, pw = s["bead_bead.rate"], s["bead_plate.rate"]
    with np.errstate(invalid="ignore", divide="ignore"):
        kpw = np.where(pp + pw > 0, pw / (pp + pw), np.nan)
    bx.plot(t, kpw, "k-")
    bx.set_ylabel("K_pw = N_pw / (N_pp + N_pw)")
    bx.set_xlabel("vibration time t (s), end of each %.3g s window" % float(np.max(s["window"])))
    bx.grid(alpha=0.3)
    return _save(fig, directory, "collisions.png")


def charge_per_collision(directory, t, s):
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for kind in CONTACT_TYPES:
        if np.any(s[kind + ".count"] > 0):
            ax.plot(t, s[kind + ".charge_transferred"] * PC, label=LABELS[kind])
            bx.plot(t, s[kind + ".charge_relaxed"] * PC, label=LABELS[kind])
    ax.set_ylabel("ΔQ^t per collision (pC)")
    bx.set_ylabel("ΔQ^r per collision (pC)")
    bx.set_xlabel("vibration time t (s)")
    for axis in (ax, bx):
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    return _save(fig, directory, "charge_per_collision.png")


def heights(directory, t, h, h0):
    fig, ax = plt.subplots(figsize=(7, 4))
    for key, style in (("max", "-"), ("p95", "-"), ("mean", "-")):
        ax.plot(t, h[key] * 1e3, style, lw=0.8, label=key)
    if h0 is not None:
        ax.axhline(h0 * 1e3, color="k", ls="--", lw=1, label="H0 (settled p95)")
    ax.set_xlabel("vibration time t (s)")
    ax.set_ylabel("bead height above the plate's mean (mm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, directory, "heights.png")


def charge_histogram(directory, q, z, t):
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9, 3.8))
    ax.hist(q * PC, bins=min(40, max(5, int(np.sqrt(len(q))) + 1)), color="tab:red", alpha=0.8)
    ax.set_xlabel("bead charge (pC)")
    ax.set_ylabel("beads")
    ax.set_title("t = %.3g s" % t, fontsize=9)
    bx.scatter(q * PC, z * 1e3, s=6, color="k")
    bx.set_xlabel("bead charge (pC)")
    bx.set_ylabel("height above the plate's mean (mm)")
    for axis in (ax, bx):
        axis.grid(alpha=0.3)
    return _save(fig, directory, "charge_histogram.png")


# --- sweeps ----------------------------------------------------------------------------------------

def against_parameter(directory, name, label, points, figures):
    """figures: [(key, axis label, scale)]; points: [{'x': x, key: (value, lo, hi)}]."""
    fig, axes = plt.subplots(len(figures), 1, figsize=(6.5, 2.1 * len(figures)), sharex=True)
    axes = np.atleast_1d(axes)
    points = sorted(points, key=lambda p: p["x"])
    x = np.array([p["x"] for p in points], float)
    for axis, (key, ylabel, scale) in zip(axes, figures):
        v = np.array([np.nan if p.get(key) is None or p[key][0] is None else p[key][0] for p in points], float)
        lo = np.array([np.nan if p.get(key) is None or p[key][1] is None else p[key][1] for p in points], float)
        hi = np.array([np.nan if p.get(key) is None or p[key][2] is None else p[key][2] for p in points], float)
        err = np.vstack([np.nan_to_num(v - lo), np.nan_to_num(hi - v)]) * scale
        axis.errorbar(x, v * scale, yerr=err, fmt="o-", capsize=3, ms=4)
        axis.set_ylabel(ylabel, fontsize=8)
        axis.grid(alpha=0.3)
    axes[-1].set_xlabel(label)
    if np.all(x > 0) and x.max() / x.min() > 20:
        axes[-1].set_xscale("log")
    return _save(fig, directory, name)


def master_curve(directory, curves):
    """curves: [(label, t, q, q_inf, tau)]: Q/Q_inf against t/tau."""
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for label, t, q, q_inf, tau in curves:
        if q_inf and tau:
            ax.plot(t / tau, q / q_inf, lw=0.8, label=label)
    grid = np.linspace(0, 6, 200)
    ax.plot(grid, -np.expm1(-grid), "k--", lw=1.5, label="1 − exp(−t/τ)")
    ax.set_xlim(0, 6)
    ax.set_xlabel("t / τ")
    ax.set_ylabel("Q / Q∞")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, directory, "master_curve.png")


def all_curves(directory, curves):
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for label, t, q, _q_inf, _tau in curves:
        ax.plot(t, q * NC_PER_G, lw=0.8, label=label)
    ax.set_xlabel("vibration time t (s)")
    ax.set_ylabel("specific charge Q (nC/g)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, directory, "charge_curves.png")


def calibration_stage(directory, name, x, y, lo, hi, model_x, model_y, chosen, target, xlabel, ylabel):
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.errorbar(x, y, yerr=[np.nan_to_num(y - lo), np.nan_to_num(hi - y)], fmt="o", capsize=3, label="runs (mean of seeds, 95%)")
    ax.plot(model_x, model_y, "r-", label="fit")
    ax.axhline(target, color="k", ls="--", lw=1, label="target %.3g" % target)
    ax.axvline(chosen, color="g", ls=":", lw=1.5, label="chosen %.3g" % chosen)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return _save(fig, directory, name)
