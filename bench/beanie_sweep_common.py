"""Frequency sweep shared by the beanie benchmark scripts.

A Chaplygin beanie (mass m, rotor inertia B, cart inertia C, rotor spring k,
CM-to-wheel distance a, all 1) rides a platform whose position is prescribed,
(x_p, y_p) = Rot(theta) (0, A sin(omega t)) with A = 1. For each of 100 platform
frequencies omega = 0.3 + 1.7 i/99 (i = 0..99) the beanie starts at rest relative
to the platform (all free coordinates and velocities zero) and is integrated on
[0, T], T = 300. The metric is the mean forward momentum
J_LT = m ((x' + x_p') cos theta + (y' + y_p') sin theta) over the final three forcing
periods [T - 3P, T], P = 2 pi/omega, by Simpson's rule on 600 equal intervals.
"""

import math

N_FREQ = 100
OMEGA_LO = 0.3
OMEGA_HI = 2.0
T_END = 300.0
AMPLITUDE = 1.0
RTOL = 1e-8
ATOL = 1e-10
WINDOW_PERIODS = 3
WINDOW_INTERVALS = 600  # Simpson intervals over the window (200 per period, even)

# beanie parameters: m, B, C, k, a
PARAMS = {"m": 1.0, "B": 1.0, "C": 1.0, "k": 1.0, "a": 1.0}


def omega_nat(p=PARAMS):
    """Natural frequency of the rotor on a fixed cart: sqrt(k/B)."""
    return math.sqrt(p["k"] / p["B"])


def omega_mod(p=PARAMS):
    """Modal frequency of the body-rotor couple in free space: sqrt(k (B + C) / (B C))."""
    return math.sqrt(p["k"] * (p["B"] + p["C"]) / (p["B"] * p["C"]))


def frequencies(n=N_FREQ, lo=OMEGA_LO, hi=OMEGA_HI):
    """n evenly spaced frequencies from lo to hi, both endpoints included exactly."""
    if n == 1:
        return [lo]
    return [hi if i == n - 1 else lo + (hi - lo) * i / (n - 1) for i in range(n)]


def window_times(omega, t_end=T_END):
    """The WINDOW_INTERVALS + 1 Simpson nodes of [T - 3P, T]; the last one is exactly T."""
    period = 2.0 * math.pi / omega
    window = WINDOW_PERIODS * period
    t0 = t_end - window
    n = WINDOW_INTERVALS
    return [t_end if k == n else t0 + window * k / n for k in range(n + 1)]


def simpson_mean(values, omega):
    """Mean of the samples over the window by Simpson's rule (len(values) = WINDOW_INTERVALS + 1)."""
    n = WINDOW_INTERVALS
    if len(values) != n + 1:
        raise ValueError(f"expected {n + 1} samples, got {len(values)}")
    window = WINDOW_PERIODS * 2.0 * math.pi / omega
    h = window / n
    acc = values[0] + values[n]
    for k in range(1, n):
        acc += (4.0 if k % 2 == 1 else 2.0) * values[k]
    return acc * h / 3.0 / window


def result_records(omegas, means):
    return [{"omega": float(w), "mean_J_LT": float(j)} for w, j in zip(omegas, means)]


def count_nonfinite(values):
    return sum(1 for v in values if not math.isfinite(v))
