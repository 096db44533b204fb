"""Exponential transcription of the first-order mixing states (eq. (3.13)): exact over each interval, L-stable.

τ1 ṗ = p0 − p with τ1 = τ̂1/V is linear in p and much faster than a dive's mesh steps. Hermite–
Simpson is A- but not L-stable, so there the mixing states ring and their bounds 0 ≤ p ≤ 1 turn
active; here p0 is taken piecewise linear in time (p0 = p + τ1 ṗ at the nodes, and with
``midpoint`` at the midpoints too) and τ1 at the interval's mean speed, and each step is solved
exactly: second order, p → p0 as h/τ → ∞, inside [0, 1] whenever p0 is (docs/decisions.md).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: transcription of the mixing states: "exponential" (this module) or "hermite-simpson" (as every other state)
MIXING_TRANSCRIPTIONS = ("exponential", "hermite-simpson")


def exponential_mixing(p_start: Any, p0_start: Any, p0_end: Any, tau: Any, h: Any, s: Any, *, exp: Any = np.exp) -> Any:
    """p(s), 0 ≤ s ≤ h, of τ ṗ = p0(t) − p with p(0) = ``p_start`` and p0 linear from
    ``p0_start`` (t = 0) to ``p0_end`` (t = h): numpy or CasADi arguments, ``exp`` to match."""
    slope = (p0_end - p0_start) / h
    decay = exp(-s / tau)
    return p0_start + slope * s + (p_start - p0_start) * decay - slope * tau * (1.0 - decay)


@dataclass(frozen=True)
class ExponentialMixing:
    """Which states are lags τ̂/V · ṗ = p0 − p, their τ̂ (one per row) and which state is the speed V.

    ``midpoint``: p0 piecewise linear through the midpoint values as well (two exact half steps);
    otherwise from node to node (docs/decisions.md says which phase uses which)."""

    rows: tuple[int, ...]
    speed_row: int
    tau_hat: tuple[float, ...]
    midpoint: bool = False


def exponential_mixing_defects(
    opti: Any, ca: Any, Z: Any, Zm: Any, F: Any, Fm: Any, h: Any, mixing: ExponentialMixing
) -> None:
    """Add the defects of the mixing rows: node states Z, midpoint states Zm, their derivatives
    F and Fm, steps ``h`` (1 × N)."""
    N = Zm.shape[1]
    rows: Sequence[int] = list(mixing.rows)
    tau1_hat = ca.DM(np.asarray(mixing.tau_hat, dtype=float))
    speed = mixing.speed_row
    p, dp = Z[rows, :], F[rows, :]
    p0 = p + ca.mtimes(tau1_hat, 1.0 / Z[speed, :]) * dp
    tau = ca.mtimes(tau1_hat, 1.0 / (0.5 * (Z[speed, :N] + Z[speed, 1:])))
    step = ca.repmat(h, len(rows), 1)
    if not mixing.midpoint:
        args = (p[:, :N], p0[:, :N], p0[:, 1:], tau, step)
        opti.subject_to(Z[rows, 1:] == exponential_mixing(*args, step, exp=ca.exp))
        opti.subject_to(Zm[rows, :] == exponential_mixing(*args, 0.5 * step, exp=ca.exp))
        return
    pm = Zm[rows, :]
    p0m = pm + ca.mtimes(tau1_hat, 1.0 / Zm[speed, :]) * Fm[rows, :]
    half = 0.5 * step
    opti.subject_to(pm == exponential_mixing(p[:, :N], p0[:, :N], p0m, tau, half, half, exp=ca.exp))
    opti.subject_to(Z[rows, 1:] == exponential_mixing(pm, p0m, p0[:, 1:], tau, half, half, exp=ca.exp))
