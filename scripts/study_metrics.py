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
    read ("fit" or "crossing"); (None, "") when the curve does not say.

    `fixed[i]` says whether point i is a fixed bed (its gradient steady). Sorted by
    velocity, the fixed-bed branch is the fixed points before the first fluidised one or
    the first at or above `weight`. With two or more, the branch is fitted by the Ergun
    form a v + b v^2 (least squares) and solved for the weight ("fit"), within the last
    fixed velocity and the next one: that follows the curve's bend, where a straight line
    from the last fixed point to a fluidised one cuts the corner (and a slugging bed's
    time-mean gradient, the probes in its rain, may stay below the weight). With one fixed
    point followed by one at or above the weight, the two are interpolated linearly
    ("crossing")."""
    points = sorted(zip(velocities, gradients, fixed))
    branch = []
    for v, g, f in points:
        if not f or g >= weight:
            break
        branch.append((v, g))
    if len(branch) == len(points) or not branch:
        return None, ""
    after = points[len(branch)]
    if len(branch) == 1:
        if after[1] < weight:
            return None, ""
        (v0, g0), (v1, g1) = branch[0], after[:2]
        return v0 + (v1 - v0) * (weight - g0) / (g1 - g0), "crossing"
    # Least squares of g = a v + b v^2: the normal equations of the two unknowns.
    s2 = sum(v ** 2 for v, _ in branch)
    s3 = sum(v ** 3 for v, _ in branch)
    s4 = sum(v ** 4 for v, _ in branch)
    g1 = sum(g * v for v, g in branch)
    g2 = sum(g * v * v for v, g in branch)
    det = s2 * s4 - s3 * s3
    a, b = (g1 * s4 - g2 * s3) / det, (s2 * g2 - s3 * g1) / det
    v_fit = (-a + math.sqrt(a * a + 4 * b * weight)) / (2 * b) if b > 0 else weight / a
    return min(max(v_fit, branch[-1][0]), after[0]), "fit"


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
