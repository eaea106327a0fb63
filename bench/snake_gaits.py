"""Gait family shared by the snake batch benchmark scripts.

Gait k (k = 0..N-1, N = 1000): alpha1 = B cos t, alpha2 = B cos(t - phase),
B = 0.2 + 0.8 k / (N - 1), phase = pi/2 for even k and pi/3 for odd k,
centred (c1 = c2 = 0), omega = 1, period T = 2 pi.
"""

import math

N_GAITS = 1000
PERIOD = 2.0 * math.pi
RTOL = 1e-9
ATOL = 1e-12


def gait_params(n=N_GAITS):
    """Return a list of (k, B, phase) tuples, in batch-row order."""
    out = []
    for k in range(n):
        amp = 0.2 + 0.8 * k / (n - 1)
        phase = math.pi / 2.0 if k % 2 == 0 else math.pi / 3.0
        out.append((k, amp, phase))
    return out


def result_records(params, displacements):
    """Records in the common output format: list of {k, B, phase, displacement}."""
    return [
        {"k": k, "B": amp, "phase": phase, "displacement": [float(v) for v in disp]}
        for (k, amp, phase), disp in zip(params, displacements)
    ]


def count_nonfinite(displacements):
    return sum(1 for d in displacements if not all(math.isfinite(v) for v in d))
