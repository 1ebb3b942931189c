"""Periodic C2 lift laws s(phi): a periodic cubic spline and a Fourier series, and a numeric lift law.

Each basis is linear in its parameters: ``matrices(phi)`` gives ``M0..M3``
with ``[s, s', s'', s'''] = M_k @ params`` at fixed sample angles, so the same
law evaluates NumPy parameters and CasADi decision variables (the NLP's).
:class:`PeriodicLift` is a basis with numeric parameters, callable like any
lift law. Cam angle ``phi`` [rad], lift [m]; conventions as
:mod:`balancecam.cam.geometry`.
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np

from .._backend import is_symbolic
from ..errors import UserError
from .geometry import TWO_PI

# ---------------------------------------------------------------------------
# linear algebra helper valid for numpy and casadi
# ---------------------------------------------------------------------------


def _matvec(m, x):
    """``m @ x`` for a NumPy matrix and a NumPy or CasADi vector."""
    if is_symbolic(m, x):
        return ca.mtimes(ca.DM(m) if isinstance(m, np.ndarray) else m, x)
    return np.asarray(m) @ np.asarray(x)


# ---------------------------------------------------------------------------
# periodic C2 lift laws
# ---------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class PeriodicSpline:
    """Periodic cubic interpolating spline on knots in [0, 2*pi) (a lift-law basis).

    The parameters are the lift values at the knots [m]; the spline is C2 and
    2*pi-periodic. Everything is linear in the knot values, so
    :meth:`matrices` gives ``M0..M3`` with ``[s, s', s'', s'''] = M_k @ values``
    at fixed sample angles, valid for NumPy and CasADi ``values``.

    Parameters
    ----------
    knots : tuple of float
        Strictly increasing knot angles in ``[0, 2*pi)`` [rad]. Use
        :meth:`uniform` for ``n`` equally spaced knots starting at 0.

    Notes
    -----
    The second derivatives ``m`` at the knots solve the periodic tridiagonal
    system (de Boor, *A Practical Guide to Splines*, ch. IV)
    ``h[j-1] m[j-1] + 2 (h[j-1] + h[j]) m[j] + h[j] m[j+1]
    = 6 ((y[j+1]-y[j])/h[j] - (y[j]-y[j-1])/h[j-1])``; on each interval the
    spline is the usual cubic in ``t = (phi - phi_j)/h_j``.
    """

    knots: tuple

    def __post_init__(self):
        k = np.asarray(self.knots, dtype=float)
        if k.ndim != 1 or k.size < 3:
            raise UserError(f"PeriodicSpline knots: need at least 3 knots, got {k.size}")
        if np.any(np.diff(k) <= 0) or k[0] < 0 or k[-1] >= TWO_PI or not np.all(np.isfinite(k)):
            raise UserError("PeriodicSpline knots: must be strictly increasing within [0, 2*pi)")
        object.__setattr__(self, "knots", tuple(float(x) for x in k))

    @classmethod
    def uniform(cls, n):
        """``n`` equally spaced knots ``2*pi*j/n``, ``j = 0..n-1``."""
        return cls(tuple(TWO_PI * np.arange(int(n)) / int(n)))

    @property
    def n_params(self):
        """Number of parameters (knot values)."""
        return len(self.knots)

    def _second_derivative_operator(self):
        """The knot second derivatives as a matrix on the knot values: ``m = A⁻¹ C y``."""
        a, b = self.knot_system()
        return np.linalg.solve(a, b)

    def _locate(self, phi):
        """For each angle: its knot interval ``j``, the next knot ``jp``, the interval's width ``hj`` and position ``t`` in it."""
        k = np.asarray(self.knots)
        n = k.size
        h = np.diff(np.append(k, k[0] + TWO_PI))
        p = np.asarray(phi, dtype=float)
        pw = np.mod(p - k[0], TWO_PI) + k[0]
        j = np.clip(np.searchsorted(k, pw, side="right") - 1, 0, n - 1)
        return j, (j + 1) % n, h[j], (pw - k[j]) / h[j]

    def local_matrices(self, phi):
        """Sparse form of :meth:`matrices`: the k-th derivative is ``Y[k] @ values + Q[k] @ m``.

        Parameters
        ----------
        phi : array_like
            Sample cam angles [rad].

        Returns
        -------
        Y, Q : tuple of 4 ndarray, each of shape (len(phi), n_params)
            Coefficients of the lift and its first three derivatives on the
            knot values [m] and on the knot second derivatives ``m``
            [m/rad^2] (at most two non-zeros a row); ``m`` solves
            ``A m = C values`` with ``A, C`` from :meth:`knot_system`.
        """
        n = len(self.knots)
        p = np.atleast_1d(np.asarray(phi, dtype=float))
        j, jp, hj, t = self._locate(p)
        rows = np.arange(p.size)
        Y = [np.zeros((p.size, n)) for _ in range(4)]
        Q = [np.zeros((p.size, n)) for _ in range(4)]
        np.add.at(Y[0], (rows, j), 1.0 - t)
        np.add.at(Y[0], (rows, jp), t)
        np.add.at(Q[0], (rows, j), hj**2 / 6.0 * ((1.0 - t) ** 3 - (1.0 - t)))
        np.add.at(Q[0], (rows, jp), hj**2 / 6.0 * (t**3 - t))
        np.add.at(Y[1], (rows, j), -1.0 / hj)
        np.add.at(Y[1], (rows, jp), 1.0 / hj)
        np.add.at(Q[1], (rows, j), -hj / 6.0 * (3.0 * (1.0 - t) ** 2 - 1.0))
        np.add.at(Q[1], (rows, jp), hj / 6.0 * (3.0 * t**2 - 1.0))
        np.add.at(Q[2], (rows, j), 1.0 - t)
        np.add.at(Q[2], (rows, jp), t)
        np.add.at(Q[3], (rows, j), -1.0 / hj)
        np.add.at(Q[3], (rows, jp), 1.0 / hj)
        return tuple(Y), tuple(Q)

    def knot_system(self):
        """``(A, C)`` of the periodic tridiagonal system ``A m = C y`` for the knot second derivatives (de Boor, ch. IV)."""
        k = np.asarray(self.knots)
        n = k.size
        h = np.diff(np.append(k, k[0] + TWO_PI))
        a = np.zeros((n, n))
        b = np.zeros((n, n))
        for j in range(n):
            jm, jp = (j - 1) % n, (j + 1) % n
            a[j, jm] += h[jm]
            a[j, j] += 2.0 * (h[jm] + h[j])
            a[j, jp] += h[j]
            b[j, jp] += 6.0 / h[j]
            b[j, j] -= 6.0 / h[j] + 6.0 / h[jm]
            b[j, jm] += 6.0 / h[jm]
        return a, b

    def matrices(self, phi):
        """Evaluation matrices at fixed sample angles.

        Parameters
        ----------
        phi : array_like
            Sample cam angles [rad] (numbers, any range; wrapped periodically).

        Returns
        -------
        M0, M1, M2, M3 : ndarray, shape (len(phi), n_params)
            ``s = M0 @ y`` [m], ``s' = M1 @ y`` [m/rad], ``s'' = M2 @ y``,
            ``s''' = M3 @ y`` (piecewise constant: the spline is C2, not C3).
        """
        Y, Q = self.local_matrices(phi)
        kop = self._second_derivative_operator()
        return tuple(y + q @ kop for y, q in zip(Y, Q))

    def evaluate(self, values, phi):
        """Lift and derivatives ``(s, s', s'', s''')`` at ``phi`` for knot ``values``.

        ``values`` may be a NumPy vector or a CasADi column; ``phi`` is numeric.
        Numeric values take a direct path (no dense matrices), same numbers.
        """
        if is_symbolic(values):
            return tuple(_matvec(m, values) for m in self.matrices(phi))
        y = np.asarray(values, dtype=float).ravel()
        kop = self._second_derivative_operator()
        m = kop @ y
        j, jp, hj, t = self._locate(phi)
        u = 1.0 - t
        s = u * y[j] + t * y[jp] + hj**2 / 6.0 * ((u**3 - u) * m[j] + (t**3 - t) * m[jp])
        s1 = (y[jp] - y[j]) / hj + hj / 6.0 * (-(3.0 * u**2 - 1.0) * m[j] + (3.0 * t**2 - 1.0) * m[jp])
        s2 = u * m[j] + t * m[jp]
        s3 = (m[jp] - m[j]) / hj
        return s, s1, s2, s3

    def fit(self, phi, s):
        """Knot values of the spline that interpolates (or least-squares fits) ``s(phi)`` [m]."""
        m0 = self.matrices(phi)[0]
        return np.linalg.lstsq(m0, np.asarray(s, dtype=float), rcond=None)[0]


@dataclasses.dataclass(frozen=True)
class FourierSeries:
    """Trigonometric lift-law basis with ``n_harmonics`` harmonics per cam turn.

    Parameters (coefficients) are ``[a0, a1..aK, b1..bK]`` [m]:
    ``s = a0 + sum_n a_n cos(n phi) + b_n sin(n phi)``. Infinitely smooth and
    periodic; :meth:`matrices` gives the linear operator form.
    """

    n_harmonics: int

    def __post_init__(self):
        if int(self.n_harmonics) < 1:
            raise UserError(f"FourierSeries n_harmonics: must be >= 1, got {self.n_harmonics}")

    @property
    def n_params(self):
        """Number of coefficients, ``2 K + 1``."""
        return 2 * int(self.n_harmonics) + 1

    def matrices(self, phi):
        """``M0..M3`` with ``[s, s', s'', s'''] = M_k @ coefficients`` at ``phi`` [rad]."""
        p = np.atleast_1d(np.asarray(phi, dtype=float))[:, None]
        n = np.arange(1, int(self.n_harmonics) + 1)[None, :]
        c, sn = np.cos(n * p), np.sin(n * p)
        one, zero = np.ones((p.size, 1)), np.zeros((p.size, 1))
        return (np.hstack([one, c, sn]),
                np.hstack([zero, -n * sn, n * c]),
                np.hstack([zero, -n**2 * c, -n**2 * sn]),
                np.hstack([zero, n**3 * sn, -n**3 * c]))

    def evaluate(self, coefficients, phi):
        """Lift and derivatives ``(s, s', s'', s''')`` at ``phi`` (NumPy or CasADi coefficients)."""
        return tuple(_matvec(m, coefficients) for m in self.matrices(phi))

    def fit(self, phi, s):
        """Least-squares coefficients of ``s(phi)`` [m] (exact interpolation when
        the samples are ``2K+1`` or more equally spaced points of a band-limited law)."""
        m0 = self.matrices(phi)[0]
        return np.linalg.lstsq(m0, np.asarray(s, dtype=float), rcond=None)[0]


@dataclasses.dataclass(frozen=True)
class PeriodicLift:
    """A numeric lift law: a basis (:class:`PeriodicSpline` or :class:`FourierSeries`) and its parameters.

    Calling it returns ``(s, s', s'', s''')`` at cam angles ``phi`` [rad].
    """

    basis: object
    params: np.ndarray

    def __call__(self, phi):
        return tuple(np.asarray(v, dtype=float) for v in self.basis.evaluate(self.params, phi))

    @classmethod
    def from_samples(cls, phi, s, basis=None):
        """Periodic lift law through samples ``s(phi)``.

        Parameters
        ----------
        phi : array_like
            Distinct cam angles [rad] covering one turn, without a duplicated
            endpoint (``2*pi`` is the same angle as ``0``).
        s : array_like
            Lift [m].
        basis : PeriodicSpline or FourierSeries, optional
            Default: a periodic cubic spline with a knot at every sample
            (interpolating).
        """
        phi = np.asarray(phi, dtype=float)
        s = np.asarray(s, dtype=float)
        order = np.argsort(np.mod(phi, TWO_PI))
        phi, s = np.mod(phi, TWO_PI)[order], s[order]
        if basis is None:
            basis = PeriodicSpline(tuple(phi))
        return cls(basis, basis.fit(phi, s))


@dataclasses.dataclass(frozen=True)
class PerturbedLift:
    """A lift law plus a trigonometric error: a cut profile off its drawing.

    Calling it returns ``(s + e, s' + e', s'' + e'', s''' + e''')`` at cam angles
    ``phi`` [rad], with ``e = Σ a_n cos nφ + b_n sin nφ`` (:class:`FourierSeries`
    with coefficients ``[0, a_1..a_N, b_1..b_N]``).

    Attributes
    ----------
    base : callable
        The drawn lift law, ``base(phi) -> (s, s', s'', s''')``.
    error_coefficients : ndarray, shape (2N + 1,)
        The error's coefficients [m] (the first, the mean, is 0: a uniform offset
        of the track is taken up by the preload adjuster).

    Notes
    -----
    The error is applied to the lift, i.e. along the follower. A profile error
    normal to the cam surface moves the roller by e / cos ψ along it; at the
    design's pressure angles (|ψ| ≤ 30°) the difference is at most 15 % of an
    error that is itself a tolerance band.
    """

    base: object
    error_coefficients: np.ndarray
    _cache: dict = dataclasses.field(default_factory=dict, compare=False, repr=False)

    def __call__(self, phi):
        key = np.ascontiguousarray(phi, dtype=float).tobytes() + bytes(str(np.shape(phi)), "ascii")
        if key not in self._cache:
            if len(self._cache) >= 8:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = self._evaluate(phi)
        return self._cache[key]

    def _evaluate(self, phi):
        c = np.asarray(self.error_coefficients, dtype=float)
        n = (c.size - 1) // 2
        a = np.concatenate([[0.0], c[1:n + 1]])
        b = np.concatenate([[0.0], c[n + 1:]])
        if hasattr(self.base, "coefficients"):  # a trigonometric base: one series of both
            a0, b0 = self.base.coefficients()
            size = max(a.size, a0.size)
            a = np.pad(a, (0, size - a.size)) + np.pad(a0, (0, size - a0.size))
            b = np.pad(b, (0, size - b.size)) + np.pad(b0, (0, size - b0.size))
            return trigonometric_series(a, b, phi)
        err = trigonometric_series(a, b, phi)
        return tuple(np.asarray(v, dtype=float) + e for v, e in zip(self.base(phi)[:4], err))


def trigonometric_series(a, b, phi, derivatives: int = 3):
    """``s = Σ_{n=0}^{K} a_n cos nφ + b_n sin nφ`` and its first ``derivatives`` φ-derivatives at ``phi``.

    Parameters
    ----------
    a, b : array_like, shape (K + 1,)
        Cosine and sine coefficients, n = 0..K (b_0 is ignored) [m].
    phi : array_like
        Cam angles [rad].
    derivatives : int
        Number of derivatives (3 gives s and its first three derivatives).

    Returns
    -------
    tuple of ndarray, the shape of ``phi``

    Notes
    -----
    One cos/sin table serves every derivative: d/dφ [a cos nφ + b sin nφ] = n [b cos nφ − a sin nφ].
    The table is e^{inφ} = (e^{iφ})ⁿ by a running product (a third of the time of cos and sin of every nφ;
    after 64 products the table is within 4e-14 of them).
    """
    phi = np.asarray(phi, dtype=float)
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n = np.arange(a.size)
    table = np.empty((phi.size, n.size), dtype=complex)
    table[:, 0] = 1.0
    table[:, 1:] = np.exp(1j * phi.ravel())[:, None]
    np.cumprod(table, axis=1, out=table)
    c, s = table.real, table.imag
    out = []
    for _ in range(derivatives + 1):
        out.append((c @ a + s @ b).reshape(phi.shape))
        a, b = n * b, -n * a
    return tuple(out)
