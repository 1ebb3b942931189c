"""Lift parametrisation of the NLP: trigonometric interpolation + periodic box smoothing.

The cam lift over one cam revolution is formed from ``M`` node values ``r_j``
at equally spaced cam angles φ_j = 2πj/M by trigonometric interpolation, and
then smoothed by a periodic moving-average (box) kernel of width ``w``:

.. math::

    s(φ) = \\sum_n H_n(w)\\,[a_n \\cos nφ + b_n \\sin nφ],
    \\qquad H_n(w) = \\frac{\\sin(n w_φ / 2)}{n w_φ / 2},

with (a_n, b_n) the discrete Fourier coefficients of the nodes and w_φ = w / g
the window in cam radians (``w`` is given in crank degrees, like the thesis'
12-point × 10° moving average = 120°). The box kernel's Fourier factor is exact,
so the lift, its derivatives and every constraint are smooth in both the node
values and the window, and periodic by construction (no closure error).

Every map from nodes to (s, s', s'') at fixed angles is linear for a fixed
window; :class:`LiftBasis` holds those matrices and evaluates them with NumPy
arrays or CasADi symbols.
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np

from .._backend import is_symbolic
from ..cam import PeriodicLift, PeriodicSpline, smoothing_factor
from ..cam.lift import trigonometric_series


@dataclasses.dataclass(frozen=True)
class LiftBasis:
    """Linear maps from ``nodes`` lift values to the lift and its derivatives.

    Parameters
    ----------
    nodes : int
        Number of equally spaced nodes over one cam revolution (even).
    phi_rad : ndarray
        Cam angles at which the lift is evaluated [rad].
    """

    nodes: int
    phi_rad: np.ndarray

    @property
    def harmonics(self) -> np.ndarray:
        return np.arange(self.nodes // 2 + 1)

    @property
    def analysis(self) -> np.ndarray:
        """Matrix (2K+1, M): nodes → [a_0..a_K, b_1..b_K] of the trigonometric interpolant."""
        M = self.nodes
        K = M // 2
        j = np.arange(M)
        phij = 2 * np.pi * j / M
        n = np.arange(K + 1)[:, None]
        A = 2.0 / M * np.cos(n * phij)
        A[0] /= 2.0
        A[K] /= 2.0  # Nyquist term of an even-length interpolant
        B = 2.0 / M * np.sin(np.arange(1, K)[:, None] * phij)
        return np.vstack([A, B])

    def synthesis(self, order: int) -> np.ndarray:
        """Matrix (len(phi), 2K+1): coefficients → d^order s / dφ^order at ``phi_rad``."""
        K = self.nodes // 2
        n = np.arange(K + 1)
        m = np.arange(1, K)
        phi = np.asarray(self.phi_rad, dtype=float)[:, None]
        # derivative of cos(nφ) and sin(nφ) of given order
        c = n**order * np.cos(n * phi + order * np.pi / 2)
        s = m**order * np.sin(m * phi + order * np.pi / 2)
        return np.hstack([c, s])

    def kernel(self, window_cam_rad):
        """Fourier factors [H_0..H_K, H_1..H_{K-1}] of the box kernel (:func:`balancecam.cam.smoothing_factor`)."""
        K = self.nodes // 2
        n = np.concatenate([np.arange(K + 1), np.arange(1, K)])
        return smoothing_factor(n, window_cam_rad, "box")

    def evaluate(self, node_values, window_cam_rad=0.0):
        """Lift and its first two derivatives w.r.t. cam angle at ``phi_rad``.

        Parameters
        ----------
        node_values : ndarray (M,) or casadi column (M, 1)
            Raw node lifts [m].
        window_cam_rad : float or casadi expression
            Box kernel width in cam radians (0 = no smoothing).

        Returns
        -------
        s, s_phi, s_phi2 : ndarray or casadi expressions
            [m], [m/rad], [m/rad²].
        """
        F = self.analysis
        if is_symbolic(node_values, window_cam_rad):
            coef = ca.mtimes(ca.DM(F), node_values)
            H = self.kernel(window_cam_rad)
            if not is_symbolic(H):
                H = ca.DM(H)
            hc = H * coef
            return tuple(ca.mtimes(ca.DM(self.synthesis(k)), hc) for k in range(3))
        coef = F @ np.asarray(node_values, dtype=float)
        hc = self.kernel(window_cam_rad) * coef
        return tuple(self.synthesis(k) @ hc for k in range(3))


def fit_nodes(phi_rad, lift_m, nodes):
    """Node values whose trigonometric interpolant best fits a sampled periodic lift (least squares).

    Parameters
    ----------
    phi_rad : ndarray
        Cam angles of the samples [rad].
    lift_m : ndarray
        Lift at those angles [m].
    nodes : int
        Number of nodes.
    """
    basis = LiftBasis(nodes, np.asarray(phi_rad, dtype=float))
    A = basis.synthesis(0) @ basis.analysis
    sol, *_ = np.linalg.lstsq(A, np.asarray(lift_m, dtype=float), rcond=None)
    return sol


@dataclasses.dataclass(frozen=True)
class NodeLift:
    """A numeric lift law from node values and a smoothing window (the NLP's result).

    Calling it returns the lift and its first three derivatives at cam angles
    ``phi`` [rad], as :class:`balancecam.cam.PeriodicLift` does, so the export
    and checking code take either.
    """

    node_values: np.ndarray
    window_cam_rad: float = 0.0

    def coefficients(self):
        """The lift's cosine and sine coefficients a_n, b_n, n = 0..M/2, smoothed by the window [m]."""
        M = len(self.node_values)
        K = M // 2
        basis = LiftBasis(M, np.zeros(1))
        hc = basis.kernel(self.window_cam_rad) * (basis.analysis @ np.asarray(self.node_values, dtype=float))
        return hc[:K + 1], np.concatenate([[0.0], hc[K + 1:], [0.0]])

    def __call__(self, phi):
        return trigonometric_series(*self.coefficients(), phi)


@dataclasses.dataclass(frozen=True)
class ConstructionLift:
    """The lift of the ``construction`` family: the periodic cubic spline through the construction's points.

    The same lift law as ``design-seed``'s (:class:`balancecam.cam.PeriodicLift`
    on :meth:`balancecam.cam.PeriodicSpline.uniform` knots). Calling it returns
    ``(s, s', s'', s''')`` at cam angles ``phi`` [rad, m, m/rad^k].

    Attributes
    ----------
    node_values : ndarray
        The construction's linearly detrended points ``s_i - c i/N`` [m],
        ``i = 0..N-1`` at cam angles ``2 pi i / N`` (named as
        :class:`NodeLift`'s, which records and warm starts read).
    """

    node_values: np.ndarray

    def __call__(self, phi):
        law = PeriodicLift(PeriodicSpline.uniform(len(self.node_values)), np.asarray(self.node_values, dtype=float))
        phi = np.asarray(phi, dtype=float)
        return tuple(np.asarray(v).reshape(phi.shape) for v in law(phi.ravel()))
