"""One direct-collocation phase: Hermite–Simpson, separated form, on normalised time τ ∈ [0, 1], free t_f.

A phase knows its states and controls by name (:class:`Layout`), its mesh (:func:`graded_mesh`,
or any mesh a refinement returns), the defects, the exponential treatment of lag states
(:mod:`perchpipe.ocp.mixing`), the initial guess and the reconstruction of the trajectory. It
knows nothing of the vehicle: the problem hands it a ``dynamics(Z, U)`` callable and adds the
boundary conditions, bounds and cost (:mod:`perchpipe.ocp.point_mass`, :mod:`perchpipe.ocp.aircraft`).

Variables (in this order in the NLP): node states Z (n_x × N+1), midpoint states Zm (n_x × N),
node controls per control group, t_f. Controls are continuous and piecewise linear (the midpoint
control is the mean of the ends: a free midpoint control is only weakly determined and chatters).
Defects, per interval k with step h_k = Δτ_k t_f::

    Zm_k = (Z_k + Z_{k+1})/2 + h_k/8 (F_k − F_{k+1}),   Z_{k+1} = Z_k + h_k/6 (F_k + 4 Fm_k + F_{k+1}).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from perchpipe.ocp.mixing import ExponentialMixing, exponential_mixing_defects

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Layout:
    """Names of the rows of a state or control matrix: ``layout["h"]`` is the row of h."""

    names: tuple[str, ...]

    def __getitem__(self, name: str) -> int:
        return self.names.index(name)

    def __len__(self) -> int:
        return len(self.names)

    def rows(self, *names: str) -> list[int]:
        return [self.names.index(n) for n in names]

    def without(self, *names: str) -> list[int]:
        """Rows of every name but ``names`` (in layout order)."""
        return [i for i, n in enumerate(self.names) if n not in names]


def graded_mesh(n_intervals: int, grading: float) -> FloatArray:
    """Normalised mesh τ_k ∈ [0, 1], refined toward τ = 1: τ = (1−g) s + g (1 − (1−s)²).

    The last interval is (1−g)/(1+g) times the first (g = 0: uniform).
    """
    if not 0.0 <= grading < 1.0:
        raise ValueError("grading must be in [0, 1)")
    s = np.linspace(0.0, 1.0, n_intervals + 1)
    return (1.0 - grading) * s + grading * (1.0 - (1.0 - s) ** 2)


def midpoints(tau: FloatArray) -> FloatArray:
    return 0.5 * (tau[:-1] + tau[1:])


def interleave(nodes: FloatArray, mids: FloatArray) -> FloatArray:
    """Node and midpoint samples (rows) interleaved: node 0, mid 0, node 1, …, node N."""
    out = np.empty((nodes.shape[0] + mids.shape[0], *nodes.shape[1:]))
    out[0::2], out[1::2] = nodes, mids
    return out


@dataclass(frozen=True)
class PhaseSolution:
    """One phase's values from a solve: nodes and midpoints interleaved (τ and t), by name."""

    states_layout: Layout
    controls_layout: Layout
    tau: FloatArray  # (2N+1,) normalised sample times
    t_final: float
    states: FloatArray  # (2N+1, n_x)
    controls: FloatArray  # (2N+1, n_u)
    nodes: FloatArray  # the mesh (N+1,)

    @property
    def t(self) -> FloatArray:
        return self.tau * self.t_final

    def state(self, name: str) -> FloatArray:
        return self.states[:, self.states_layout[name]]

    def control(self, name: str) -> FloatArray:
        return self.controls[:, self.controls_layout[name]]


class CollocationPhase:
    """Hermite–Simpson variables and defects of one phase in an ``Opti`` (see the module docstring).

    ``control_groups`` are the names of each control variable in creation order; a group in
    ``fixed_zero`` is the constant 0 instead (e.g. the thrust of a glider). ``uniform_step``
    uses h = t_f/N for every interval (the point-mass dive's form) instead of Δτ_k t_f.
    ``mixing`` transcribes those rows exponentially instead of by Hermite–Simpson.
    """

    def __init__(
        self,
        opti: Any,
        states: Layout,
        control_groups: Sequence[tuple[str, ...]],
        tau: FloatArray,
        dynamics: Callable[[Any, Any], Any],
        *,
        fixed_zero: Sequence[tuple[str, ...]] = (),
        uniform_step: bool = False,
        mixing: ExponentialMixing | None = None,
    ):
        import casadi as ca

        self.opti, self.ca = opti, ca
        self.tau = np.asarray(tau, dtype=float)
        self.N = N = self.tau.size - 1
        self.states = states
        self.controls = Layout(tuple(n for g in control_groups for n in g))
        self.nx, self.nu = len(states), len(self.controls)
        dtau = ca.DM(np.diff(self.tau)).T
        self.dtau = dtau
        self.Z, self.Zm = opti.variable(self.nx, N + 1), opti.variable(self.nx, N)
        self.groups: list[tuple[tuple[str, ...], Any, bool]] = []  # (names, matrix, is a variable)
        for names in control_groups:
            free = tuple(names) not in {tuple(g) for g in fixed_zero}
            self.groups.append(
                (tuple(names), opti.variable(len(names), N + 1) if free else ca.DM.zeros(len(names), N + 1), free)
            )
        self.tf = opti.variable()
        mats = [m for _, m, _ in self.groups]
        self.W = mats[0] if len(mats) == 1 else ca.vertcat(*mats)
        self.Wm = 0.5 * (self.W[:, :N] + self.W[:, 1:])
        Z, Zm = self.Z, self.Zm
        self.F, self.Fm = F, Fm = dynamics(Z, self.W), dynamics(Zm, self.Wm)
        H = self.tf / N if uniform_step else ca.repmat(dtau, self.nx, 1) * self.tf
        hs = list(range(self.nx)) if mixing is None else [i for i in range(self.nx) if i not in mixing.rows]
        mid = 0.5 * (Z[:, :N] + Z[:, 1:]) + H / 8 * (F[:, :N] - F[:, 1:])
        end = Z[:, :N] + H / 6 * (F[:, :N] + 4 * Fm + F[:, 1:])
        if mixing is None:
            opti.subject_to(Zm == mid)
            opti.subject_to(Z[:, 1:] == end)
        else:
            opti.subject_to(Zm[hs, :] == mid[hs, :])
            opti.subject_to(Z[hs, 1:] == end[hs, :])
            exponential_mixing_defects(opti, ca, Z, Zm, F, Fm, self.tf * dtau, mixing)

    # --- named access ------------------------------------------------------------------------
    def state(self, name: str) -> Any:
        """Node values of a state (1 × N+1)."""
        return self.Z[self.states[name], :]

    def state_mid(self, name: str) -> Any:
        """Midpoint values of a state (1 × N)."""
        return self.Zm[self.states[name], :]

    def control(self, name: str) -> Any:
        """Node values of a control (1 × N+1; a constant for a fixed group; the variable itself
        for a group of one)."""
        for names, mat, _ in self.groups:
            if name in names:
                return mat if len(names) == 1 else mat[names.index(name), :]
        raise KeyError(name)

    def is_free(self, name: str) -> bool:
        return any(name in names and free for names, _, free in self.groups)

    # --- initial guess -----------------------------------------------------------------------
    def set_initial(self, tau_g: FloatArray, states_g: FloatArray, controls_g: FloatArray, tf_g: float) -> None:
        """Interpolate a guess sampled at normalised times ``tau_g`` (rows: samples; columns:
        the layouts' order) onto the nodes and midpoints."""
        taum = midpoints(self.tau)
        for var, grid in ((self.Z, self.tau), (self.Zm, taum)):
            self.opti.set_initial(var, np.array([np.interp(grid, tau_g, states_g[:, i]) for i in range(self.nx)]))
        for names, mat, free in self.groups:
            if free:
                cols = self.controls.rows(*names)
                self.opti.set_initial(mat, np.array([np.interp(self.tau, tau_g, controls_g[:, i]) for i in cols]))
        self.opti.set_initial(self.tf, tf_g)

    def set_initial_values(self, nodes: FloatArray, mids: FloatArray, controls: FloatArray, tf_g: float) -> None:
        """Set the guess directly: node states (n_x × N+1), midpoint states (n_x × N), node controls (n_u × N+1)."""
        self.opti.set_initial(self.Z, nodes)
        self.opti.set_initial(self.Zm, mids)
        for names, mat, free in self.groups:
            if free:
                self.opti.set_initial(mat, controls[self.controls.rows(*names), :])
        self.opti.set_initial(self.tf, tf_g)

    # --- reconstruction ----------------------------------------------------------------------
    def values(self, sol: Any) -> tuple[FloatArray, FloatArray, FloatArray, float]:
        """Node states, midpoint states, node controls (rows: layouts) and t_f of a solution."""
        Z = np.atleast_2d(np.array(sol.value(self.Z), dtype=float))
        Zm = np.atleast_2d(np.array(sol.value(self.Zm), dtype=float))
        rows = []
        for names, mat, free in self.groups:
            rows.append(
                np.atleast_2d(np.array(sol.value(mat), dtype=float)) if free else np.zeros((len(names), self.N + 1))
            )
        return Z, Zm, np.vstack(rows), float(sol.value(self.tf))

    def solution(self, Z: FloatArray, Zm: FloatArray, W: FloatArray, tf: float) -> PhaseSolution:
        """The interleaved trajectory of node/midpoint values (midpoint controls: the means)."""
        return PhaseSolution(
            self.states,
            self.controls,
            interleave(self.tau, midpoints(self.tau)),
            tf,
            interleave(Z.T, Zm.T),
            interleave(W.T, 0.5 * (W[:, :-1] + W[:, 1:]).T),
            self.tau,
        )
