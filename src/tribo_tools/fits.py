"""The fits of docs/model.md sections 6-7, each with a 95% confidence interval.

Intervals are Student-t intervals on the least-squares covariance, the residual variance estimated
from the fit. A charging curve sampled densely in time has serially correlated residuals (the bed's
own fluctuation lasts longer than the sampling interval), which would make the plain intervals far
too narrow; so the covariance is scaled by n / n_eff with n_eff = n (1 - r1) / (1 + r1), r1 the lag-1
autocorrelation of the residuals (the AR(1) effective sample size), and the t quantile uses n_eff - p
degrees of freedom. For independent residuals r1 is near 0 and the intervals are the textbook ones.
A simulated run's residuals are mostly the curve's own departure from an exponential, the same from
seed to seed, so its single-run intervals are wide where the seeds agree closely: the sweep's
intervals over seeds say how reproducible a figure is, a run's own say how well the exponential fits.
The time constant's interval is taken in log tau, so that it stays positive.
"""
import math
import warnings

import numpy as np
from scipy import optimize, stats


class Fit:
    """One fitted figure: value and 95% interval, or why there is none."""

    def __init__(self, value=None, lo=None, hi=None, converged=True, reason="", **extra):
        self.value, self.lo, self.hi = value, lo, hi
        self.converged = converged
        self.reason = reason
        self.extra = extra

    def as_dict(self, unit, scale=1.0):
        out = {"value": _num(self.value, scale), "ci95": [_num(self.lo, scale), _num(self.hi, scale)],
               "unit": unit}
        if not self.converged:
            out["converged"] = False
            out["reason"] = self.reason
        for key, value in self.extra.items():
            out[key] = value
        return out


def _num(x, scale):
    return None if x is None or not np.isfinite(x) else float(x) * scale


def effective_samples(residuals):
    """AR(1) effective sample size of a residual series (at most n, at least 2)."""
    n = len(residuals)
    if n < 3:
        return float(n)
    r = residuals - residuals.mean()
    denominator = float(np.dot(r, r))
    if denominator <= 0:
        return float(n)
    r1 = float(np.dot(r[:-1], r[1:])) / denominator
    r1 = min(max(r1, 0.0), 0.999)
    return max(2.0, n * (1.0 - r1) / (1.0 + r1))


def _interval(values, covariance, residuals, parameters):
    n = len(residuals)
    n_eff = effective_samples(residuals)
    dof = max(1.0, n_eff - parameters)
    scale = n / n_eff
    quantile = stats.t.ppf(0.975, dof)
    errors = np.sqrt(np.maximum(np.diag(covariance) * scale, 0.0))
    return quantile * errors, scale, n_eff


def saturation(t, q, weights=None):
    """Q(t) = Q_inf (1 - exp(-t / tau)) by least squares. Returns (Fit Q_inf, Fit tau, covariance of
    (Q_inf, tau) as used for the intervals, or None)."""
    t = np.asarray(t, float)
    q = np.asarray(q, float)
    if len(t) < 4 or np.ptp(t) <= 0:
        reason = "too few points to fit (%d; at least 4 at different times are needed)" % len(t)
        return Fit(converged=False, reason=reason), Fit(converged=False, reason=reason), None
    # start: Q_inf from the last tenth, tau from where the curve passes 63% of it
    tail = q[t >= t.min() + 0.9 * np.ptp(t)]
    q_guess = float(np.mean(tail)) if len(tail) else float(q[-1])
    if q_guess == 0:
        q_guess = float(q[-1]) or 1e-12
    crossing = np.nonzero(np.abs(q) >= 0.632 * abs(q_guess))[0]
    tau_guess = float(t[crossing[0]]) if len(crossing) and t[crossing[0]] > 0 else 0.3 * float(np.ptp(t))
    tau_guess = max(tau_guess, 1e-3 * float(np.ptp(t)))

    def model(x, q_inf, tau):
        return q_inf * -np.expm1(-x / tau)

    sigma = None if weights is None else 1.0 / np.sqrt(np.asarray(weights, float))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            values, covariance = optimize.curve_fit(model, t, q, p0=(q_guess, tau_guess), sigma=sigma,
                                                    bounds=([-np.inf, 1e-9], [np.inf, np.inf]),
                                                    maxfev=20000)
    except (RuntimeError, ValueError, optimize.OptimizeWarning) as error:
        reason = "the fit did not converge: %s" % error
        return Fit(converged=False, reason=reason), Fit(converged=False, reason=reason), None
    residuals = q - model(t, *values)
    if not np.all(np.isfinite(covariance)):
        reason = ("the fit did not converge to a defined minimum (the data do not bend over within the "
                  "record: run longer than the time constant)")
        return (Fit(values[0], converged=False, reason=reason), Fit(values[1], converged=False, reason=reason),
                None)
    half, scale, n_eff = _interval(values, covariance, residuals, 2)
    record = float(np.max(t))
    steps = np.diff(np.unique(t))
    reason = None
    if values[1] < (steps.min() if len(steps) else 0):
        reason = ("the time constant (%.3g s) is shorter than the sampling interval: the data hold no "
                  "charging curve" % values[1])
    elif values[1] > 20 * record:
        reason = ("the time constant (%.3g s) is over 20 times the record (%.3g s): the data do not bend "
                  "over; run longer" % (values[1], record))
    elif not half[1] > 0:
        reason = "the fit is degenerate (a zero-width interval for the time constant)"
    if reason:
        return (Fit(values[0], converged=False, reason=reason), Fit(values[1], converged=False, reason=reason),
                None)
    q_fit = Fit(values[0], values[0] - half[0], values[0] + half[0], n_eff=round(n_eff, 1))
    # tau > 0: its interval is taken in log tau (the same width to first order, never below zero)
    spread = half[1] / values[1]
    tau_fit = Fit(values[1], values[1] * math.exp(-spread), values[1] * math.exp(spread), n_eff=round(n_eff, 1))
    if values[1] > record:
        note = ("the time constant (%.3g s) is longer than the record (%.3g s): Q_inf is an "
                "extrapolation" % (values[1], record))
        q_fit.extra["warning"] = note
        tau_fit.extra["warning"] = note
    return q_fit, tau_fit, covariance * scale


def saturation_band(t, q_inf, tau, covariance, quantile=1.96):
    """The fit's 95% band at times t, by the delta method on (Q_inf, tau)."""
    t = np.asarray(t, float)
    e = -np.expm1(-t / tau)
    d_q = e
    d_tau = -q_inf * t / tau ** 2 * np.exp(-t / tau)
    var = d_q ** 2 * covariance[0, 0] + 2 * d_q * d_tau * covariance[0, 1] + d_tau ** 2 * covariance[1, 1]
    centre = q_inf * e
    half = quantile * np.sqrt(np.maximum(var, 0))
    return centre - half, centre + half


def linear(t, q):
    """Q = c + rate t by least squares. Returns (Fit rate, intercept)."""
    t = np.asarray(t, float)
    q = np.asarray(q, float)
    if len(t) < 3 or np.ptp(t) <= 0:
        return Fit(converged=False, reason="too few points in the initial segment (%d; at least 3)" % len(t)), None
    design = np.vstack([np.ones_like(t), t]).T
    coefficients, _res, _rank, _sv = np.linalg.lstsq(design, q, rcond=None)
    residuals = q - design @ coefficients
    dof = max(1, len(t) - 2)
    variance = float(np.dot(residuals, residuals)) / dof
    covariance = variance * np.linalg.inv(design.T @ design)
    half, _scale, n_eff = _interval(coefficients, covariance, residuals, 2)
    rate = coefficients[1]
    return Fit(rate, rate - half[1], rate + half[1], n_eff=round(n_eff, 1)), float(coefficients[0])


def power_law(x, y):
    """y = b x^p, fitted as a line in log-log. Returns (b, p, covariance of (log b, p), residual dof)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    keep = (x > 0) & (y > 0)
    lx, ly = np.log(x[keep]), np.log(y[keep])
    if len(lx) < 2 or np.ptp(lx) <= 0:
        raise ValueError("a power law needs at least two positive points at different x")
    design = np.vstack([np.ones_like(lx), lx]).T
    coefficients, _res, _rank, _sv = np.linalg.lstsq(design, ly, rcond=None)
    residuals = ly - design @ coefficients
    dof = len(lx) - 2
    variance = float(np.dot(residuals, residuals)) / dof if dof > 0 else 0.0
    covariance = variance * np.linalg.inv(design.T @ design)
    return math.exp(coefficients[0]), float(coefficients[1]), covariance, dof


def student_interval(values):
    """Mean and 95% interval of independent repeats (None for the interval from one)."""
    values = np.asarray([v for v in values if v is not None and np.isfinite(v)], float)
    if len(values) == 0:
        return None, None, None
    mean = float(values.mean())
    if len(values) < 2:
        return mean, None, None
    half = stats.t.ppf(0.975, len(values) - 1) * values.std(ddof=1) / math.sqrt(len(values))
    return mean, mean - half, mean + half
