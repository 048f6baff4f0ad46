"""The error metrics of scripts/study, as plain functions of measured numbers (no files):
the lift-off velocity read from a measured curve and from theory, the dominant frequency of
a pressure signal, the window statistics of a series, and the Pareto front of run time
against error. tests/scripts/test_study_metrics.py checks each on synthetic data with a
known answer."""
import math

from report import bisect, ergun


def fixed_bed(mean, std):
    """Whether a bed was fixed: its gradient steady to 5% (a fixed bed's varies by under 1%,
    a fluidised one's by 20-30%)."""
    return std < 0.05 * abs(mean)


def lift_off_velocity(velocities, gradients, weight, fixed):
    """The inflow velocity at which a measured curve reaches the bed weight, and how it was
    read ("crossing" or "fit"); (None, "") when the curve does not say.

    `fixed[i]` says whether point i is a fixed bed (its gradient steady). Sorted by
    velocity: where a fixed point is followed by one at or above `weight`, the velocity is
    interpolated linearly between the two ("crossing"). A fluidised bed's time-mean
    gradient often stays below the weight (the probes sit in the rain of a slugging bed),
    so the curve need not cross: then the fixed-bed branch (the fixed points before the
    first fluidised one, at least two) is fitted by the Ergun form a v + b v^2 (least
    squares) and solved for the weight, within the last fixed and the first fluidised
    velocity ("fit")."""
    points = sorted(zip(velocities, gradients, fixed))
    for i, (v, g, _) in enumerate(points):
        if g >= weight:
            if i > 0 and points[i - 1][2]:
                v0, g0, _ = points[i - 1]
                return v0 + (v - v0) * (weight - g0) / (g - g0), "crossing"
            break
    branch = []
    for v, g, f in points:
        if not f:
            break
        branch.append((v, g))
    if len(branch) < 2 or len(branch) == len(points):
        return None, ""
    # Least squares of g = a v + b v^2: the normal equations of the two unknowns.
    s2 = sum(v ** 2 for v, _ in branch)
    s3 = sum(v ** 3 for v, _ in branch)
    s4 = sum(v ** 4 for v, _ in branch)
    g1 = sum(g * v for v, g in branch)
    g2 = sum(g * v * v for v, g in branch)
    det = s2 * s4 - s3 * s3
    a, b = (g1 * s4 - g2 * s3) / det, (s2 * g2 - s3 * g1) / det
    v_fit = (-a + math.sqrt(a * a + 4 * b * weight)) / (2 * b) if b > 0 else weight / a
    return min(max(v_fit, branch[-1][0]), points[len(branch)][0]), "fit"


def ergun_lift_off(d, eps, rho_g, eta, weight):
    """The velocity where the Ergun gradient at porosity `eps` equals the bed weight (the
    Ergun / bed-weight intersection of PAPER.md §4; Ergun increases with the velocity)."""
    return bisect(lambda v: ergun(v, d, eps, rho_g, eta) - weight, 1e-9, 100.0)


def window(times, values, start):
    """The samples of a series at or after `start`."""
    return [x for t, x in zip(times, values) if t >= start]


def mean(values):
    return sum(values) / len(values) if values else float("nan")


def dominant_frequency(times, values):
    """The frequency [Hz] of the largest peak of the amplitude spectrum of a uniformly
    sampled signal, its mean removed (the zero frequency is never the answer). None for
    fewer than 8 samples or a constant signal. The resolution is 1 / (the window's length)."""
    import numpy as np
    if len(values) < 8:
        return None
    x = np.asarray(values, dtype=float)
    x = x - x.mean()
    if not np.any(x):
        return None
    dt = (times[-1] - times[0]) / (len(times) - 1)
    amplitude = np.abs(np.fft.rfft(x))
    k = 1 + int(np.argmax(amplitude[1:]))
    return k / (len(x) * dt)


def relative(value, reference):
    """(value - reference) / |reference|, or None when either is missing or the reference is 0."""
    if value is None or reference is None or reference == 0 or math.isnan(value) or math.isnan(reference):
        return None
    return (value - reference) / abs(reference)


def pareto_front(points):
    """The points (error, time, ...) that no other point beats on both: sorted by error, each
    cheaper than every point of smaller error. Errors and times must be numbers."""
    front, best = [], math.inf
    for p in sorted(points, key=lambda p: (p[0], p[1])):
        if p[1] < best:
            front.append(p)
            best = p[1]
    return front
