"""Plate-cam geometry for a translating roller follower, its lift laws and periodic smoothing.

Pure functions over NumPy arrays; every function the NLP uses (pitch curve,
pressure angle, curvature, cam surface, the lift-law matrices, the smoothing
operator) also accepts CasADi SX/MX through :func:`balancecam._backend.ops`.
The thesis' cam construction (Eq. 102-111) that uses them is
:mod:`balancecam.construction`.

Conventions (see ``docs/cam.md``)
---------------------------------
* Cam angle ``phi`` [rad] = crank angle ``theta`` / ``gear_ratio``; ``phi = 0``
  is the crank's 0 (TDC at the start of intake).
* Kinematic inversion (thesis Eq. 108-109): in the cam's own frame the follower
  axis for cam angle ``phi`` points along the polar angle ``phi``,
  ``u(phi) = (cos phi, sin phi)``; ``v(phi) = (-sin phi, cos phi)`` is ``u``
  turned +90 deg. The follower therefore meets increasing polar angles of the
  cam: seen from the face drawn in the cam frame, the cam turns clockwise.
* Lift ``s(phi)`` [m] is measured along the follower axis from the position at
  which the pitch radius equals the base pitch radius ``R0`` (lift may be
  negative: the thesis' cam dips below its initial radius). With offset ``e``
  (the follower axis passes at distance ``e`` from the cam centre, ``e > 0``
  towards ``+v``), the roller centre (pitch point) is
  ``P = d u + e v`` with ``d = sqrt(R0^2 - e^2) + s``.
* Derivatives ``s1, s2, s3`` are d/dphi, d2/dphi2, d3/dphi3 [m/rad^k].
* Curvatures are signed: positive where the curve is convex (bulges outward).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ._backend import ops, is_symbolic
from .errors import UserError

try:
    import casadi as ca
except ImportError:  # pragma: no cover - casadi is a dependency
    ca = None

TWO_PI = 2.0 * math.pi

# ---------------------------------------------------------------------------
# angle conventions
# ---------------------------------------------------------------------------


def cam_angle(crank_angle, gear_ratio):
    """Cam angle from crank angle, ``phi = theta / gear_ratio``.

    Parameters
    ----------
    crank_angle : array_like
        Crank angle [rad], 0 = TDC at the start of intake.
    gear_ratio : float
        Crank turns per cam turn [-] (2 for a four-stroke).

    Returns
    -------
    array_like
        Cam angle [rad].
    """
    return crank_angle / gear_ratio


def crank_angle(cam_angle_, gear_ratio):
    """Crank angle from cam angle, ``theta = gear_ratio * phi`` [rad]."""
    return cam_angle_ * gear_ratio


def _along(base_radius, offset):
    """Distance ``sqrt(R0^2 - e^2)`` of the zero-lift pitch point along the axis [m]."""
    return ops(base_radius, offset).sqrt(base_radius * base_radius - offset * offset)


# ---------------------------------------------------------------------------
# pitch curve, pressure angle, curvature, cam surface
# ---------------------------------------------------------------------------


def pitch_point(phi, s, base_radius, offset=0.0):
    r"""Roller-centre (pitch-curve) point in the cam frame.

    Parameters
    ----------
    phi : array_like or casadi
        Cam angle [rad].
    s : array_like or casadi
        Lift [m].
    base_radius : float or casadi
        Base pitch radius ``R0``: pitch radius at zero lift [m].
    offset : float, default 0
        Follower offset ``e`` [m]; ``|e| < R0``.

    Returns
    -------
    x, y : array_like or casadi
        Pitch point [m].

    Notes
    -----
    :math:`P = d\,u(\varphi) + e\,v(\varphi)`, :math:`d = \sqrt{R_0^2-e^2} + s`.
    For ``e = 0`` this is thesis Eq. 108-109 with ``r_cam = R0 + s`` and
    :math:`\varphi = \theta_{crank}/2`.
    """
    o = ops(phi, s, base_radius, offset)
    d = _along(base_radius, offset) + s
    c, sn = o.cos(phi), o.sin(phi)
    return d * c - offset * sn, d * sn + offset * c


def pitch_radius(s, base_radius, offset=0.0):
    r"""Distance of the roller centre from the cam centre [m].

    Parameters
    ----------
    s : array_like or casadi
        Lift [m].
    base_radius : float
        Base pitch radius ``R0`` [m].
    offset : float, default 0
        Follower offset ``e`` [m].

    Returns
    -------
    array_like or casadi
        :math:`R = \sqrt{d^2 + e^2}` [m]; equals ``R0 + s`` for a radial follower
        (the thesis' ``r_cam``).
    """
    d = _along(base_radius, offset) + s
    return ops(d, offset).sqrt(d * d + offset * offset)


def pressure_angle(s, s1, base_radius, offset=0.0):
    r"""Pressure angle of a translating roller follower [rad], signed.

    Parameters
    ----------
    s : array_like or casadi
        Lift [m].
    s1 : array_like or casadi
        ds/dphi [m/rad].
    base_radius : float
        Base pitch radius ``R0`` [m].
    offset : float, default 0
        Follower offset ``e`` [m], positive towards ``+v`` (the direction in
        which the contact travels over the cam), which lowers the pressure
        angle while rising.

    Returns
    -------
    array_like or casadi
        :math:`\psi`, positive while the follower rises (s1 > e) [rad].

    Notes
    -----
    Norton, *Design of Machinery*, ch. 8 (pressure angle of an offset
    translating roller follower):

    .. math:: \tan\psi = \frac{s' - e}{\sqrt{R_0^2 - e^2} + s}

    For ``e = 0`` this is :math:`\tan\psi = s'/r_{cam}`, the thesis' Eq. 104
    with :math:`T_{cam} = F_s\,s'` (virtual work).
    """
    d = _along(base_radius, offset) + s
    return ops(s, s1).arctan2(s1 - offset, d)


def pitch_curvature(s, s1, s2, base_radius, offset=0.0):
    r"""Signed curvature of the pitch curve [1/m], positive where convex.

    Parameters
    ----------
    s, s1, s2 : array_like or casadi
        Lift [m] and its first two derivatives [m/rad, m/rad^2].
    base_radius : float
        Base pitch radius ``R0`` [m].
    offset : float, default 0
        Follower offset ``e`` [m].

    Returns
    -------
    array_like or casadi
        :math:`\kappa_p` [1/m]. Smooth everywhere (no division by zero at
        inflections), so it is the form to constrain in an NLP.

    Notes
    -----
    With :math:`P' = (s'-e)\,u + d\,v` and :math:`P'' = (s''-d)\,u + (2s'-e)\,v`,

    .. math:: \kappa_p = \frac{d^2 + (s'-e)(2s'-e) - d\,s''}{\left((s'-e)^2 + d^2\right)^{3/2}}

    For ``e = 0`` this is the polar-curve formula
    :math:`\kappa = (r^2 + 2r'^2 - r r'')/(r^2 + r'^2)^{3/2}`.
    """
    d = _along(base_radius, offset) + s
    a = s1 - offset
    num = d * d + a * (2.0 * s1 - offset) - d * s2
    den2 = a * a + d * d
    return num / (den2 * ops(den2).sqrt(den2))


def pitch_curvature_radius(s, s1, s2, base_radius, offset=0.0):
    """Signed radius of curvature of the pitch curve, ``1/kappa_p`` [m].

    Infinite at inflections; use :func:`pitch_curvature` or
    :func:`undercut_margin` inside an NLP. Parameters as :func:`pitch_curvature`.
    """
    return 1.0 / pitch_curvature(s, s1, s2, base_radius, offset)


def surface_curvature_radius(s, s1, s2, base_radius, roller_radius, offset=0.0):
    r"""Signed radius of curvature of the cam surface [m].

    Parameters
    ----------
    s, s1, s2 : array_like or casadi
        Lift [m] and derivatives [m/rad, m/rad^2].
    base_radius : float
        Base pitch radius ``R0`` [m].
    roller_radius : float
        Roller radius [m].
    offset : float, default 0
        Follower offset ``e`` [m].

    Returns
    -------
    array_like or casadi
        :math:`\rho_s = \rho_p - r_r` [m]. Positive: convex surface with that
        radius. Negative with :math:`\rho_p < 0`: concave, radius
        :math:`|\rho_s| = |\rho_p| + r_r` (the roller always fits). Negative with
        :math:`\rho_p > 0` (``0 < rho_p < r_r``): the offset curve has a cusp
        or loop, i.e. the cam is undercut (see :func:`undercut_margin`).
    """
    return pitch_curvature_radius(s, s1, s2, base_radius, offset) - roller_radius


def undercut_margin(s, s1, s2, base_radius, roller_radius, offset=0.0, min_radius=0.0):
    r"""Smooth undercut constraint value, ``>= 0`` means no undercut [-].

    Parameters
    ----------
    s, s1, s2 : array_like or casadi
        Lift [m] and derivatives.
    base_radius : float
        Base pitch radius ``R0`` [m].
    roller_radius : float
        Roller radius [m].
    offset : float, default 0
        Follower offset ``e`` [m].
    min_radius : float, default 0
        Smallest convex cam-surface radius of curvature wanted [m].

    Returns
    -------
    array_like or casadi
        :math:`g = 1 - (r_r + \rho_{min})\,\kappa_p`.

    Notes
    -----
    Where the pitch curve is convex, :math:`\rho_s = \rho_p - r_r \ge \rho_{min}`
    is :math:`\kappa_p (r_r + \rho_{min}) \le 1`; where it is concave
    (:math:`\kappa_p \le 0`) the condition holds automatically. The form has no
    division and stays smooth through inflections.
    """
    k = pitch_curvature(s, s1, s2, base_radius, offset)
    return 1.0 - (roller_radius + min_radius) * k


def cam_surface(phi, s, s1, base_radius, roller_radius, offset=0.0):
    r"""Cam-surface (contact) point in the cam frame [m].

    Parameters
    ----------
    phi : array_like or casadi
        Cam angle [rad].
    s, s1 : array_like or casadi
        Lift [m] and ds/dphi [m/rad].
    base_radius : float
        Base pitch radius ``R0`` [m].
    roller_radius : float
        Roller radius [m].
    offset : float, default 0
        Follower offset ``e`` [m].

    Returns
    -------
    x, y : array_like or casadi
        Contact point [m]: the pitch point moved by ``roller_radius`` along the
        inward unit normal of the pitch curve.

    Notes
    -----
    The outward normal is :math:`N = d\,u - (s'-e)\,v`, which makes the angle
    :math:`-\psi` with the follower axis, so

    .. math:: C = P - r_r\,(\cos(\varphi - \psi), \sin(\varphi - \psi))

    which for ``e = 0`` is thesis Eq. 110-111 (with :math:`\varphi = \theta/2`).
    """
    o = ops(phi, s, s1)
    psi = pressure_angle(s, s1, base_radius, offset)
    px, py = pitch_point(phi, s, base_radius, offset)
    return (px - roller_radius * o.cos(phi - psi),
            py - roller_radius * o.sin(phi - psi))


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


# ---------------------------------------------------------------------------
# profile check (numbers)
# ---------------------------------------------------------------------------


def profile_check(lift, base_radius, roller_radius, offset=0.0, gear_ratio=2.0, n_samples=3600):
    """Every geometric constraint value of a cam, from a lift law sampled finely.

    Parameters
    ----------
    lift : callable
        ``lift(phi) -> (s, s1, s2, ...)`` [m, m/rad, m/rad^2], e.g. :class:`PeriodicLift`.
    base_radius : float
        Base pitch radius ``R0`` [m].
    roller_radius : float
        Roller radius [m].
    offset : float, default 0
        Follower offset ``e`` [m].
    gear_ratio : float, default 2
        Crank turns per cam turn [-], only for reporting crank angles.
    n_samples : int, default 3600
        Samples per cam turn.

    Returns
    -------
    dict
        ``max_abs_pressure_angle_deg`` and its ``..._at_cam_deg``;
        ``min_pitch_radius_m`` (prime circle) and ``max_pitch_radius_m``;
        ``base_circle_radius_m`` (smallest cam-surface radius) with its cam and
        crank angle, ``outer_radius_m``; ``min_convex_surface_curvature_radius_m``
        (over convex parts; ``inf`` if none); ``min_concave_surface_curvature_radius_m``;
        ``min_undercut_margin`` (:func:`undercut_margin`, must be > 0);
        ``undercut`` (bool); ``lift_min_m``, ``lift_max_m``, ``min_along_axis_m``
        (``d``, must stay > 0).
    """
    phi = TWO_PI * np.arange(int(n_samples)) / int(n_samples)
    s, s1, s2 = (np.asarray(v, dtype=float) for v in lift(phi)[:3])
    psi = pressure_angle(s, s1, base_radius, offset)
    kp = pitch_curvature(s, s1, s2, base_radius, offset)
    margin = 1.0 - roller_radius * kp
    rp = pitch_radius(s, base_radius, offset)
    cx, cy = cam_surface(phi, s, s1, base_radius, roller_radius, offset)
    rc = np.hypot(cx, cy)
    convex = kp > 0
    with np.errstate(divide="ignore"):
        rho_s = 1.0 / kp - roller_radius
    i_psi = int(np.argmax(np.abs(psi)))
    i_min = int(np.argmin(rc))
    return {
        "max_abs_pressure_angle_deg": float(np.degrees(np.abs(psi[i_psi]))),
        "max_abs_pressure_angle_at_cam_deg": float(np.degrees(phi[i_psi])),
        "min_pitch_radius_m": float(rp.min()),
        "max_pitch_radius_m": float(rp.max()),
        "base_circle_radius_m": float(rc[i_min]),
        "base_circle_at_cam_deg": float(np.degrees(phi[i_min])),
        "base_circle_at_crank_deg": float(np.degrees(phi[i_min]) * gear_ratio),
        "outer_radius_m": float(rc.max()),
        "min_convex_surface_curvature_radius_m": float(rho_s[convex & (margin > 0)].min())
        if np.any(convex & (margin > 0)) else math.inf,
        "min_concave_surface_curvature_radius_m": float(np.abs(rho_s[~convex]).min())
        if np.any(~convex) else math.inf,
        "min_undercut_margin": float(margin.min()),
        "undercut": bool(margin.min() <= 0.0 or (_along(base_radius, offset) + s).min() <= 0.0),
        "lift_min_m": float(s.min()),
        "lift_max_m": float(s.max()),
        "min_along_axis_m": float((_along(base_radius, offset) + s).min()),
    }


# ---------------------------------------------------------------------------
# periodic smoothing
# ---------------------------------------------------------------------------

SMOOTHING_KINDS = ("box", "gaussian")


def smoothing_factor(harmonic, width, kind="box", period=TWO_PI):
    r"""Fourier multiplier of the continuous periodic smoothing kernel.

    Parameters
    ----------
    harmonic : array_like
        Harmonic number ``n >= 1`` (cycles per ``period``) [-].
    width : float or casadi
        Kernel width [same unit as ``period``, e.g. crank rad]: the box length,
        or for ``"gaussian"`` the box width of equal variance
        (:math:`\sigma = w/\sqrt{12}`). May be 0 (no smoothing): near
        :math:`k w/2 = 0` the box factor uses its series
        :math:`1 - a^2/6 + a^4/120` (equal to sin(a)/a to 1e-16 below
        :math:`|a| = 10^{-3}`), so the expression stays finite and smooth.
    kind : {"box", "gaussian"}
        Kernel.
    period : float, default 2*pi
        Period of the sequence [same unit as ``width``].

    Returns
    -------
    array_like or casadi
        Box: :math:`\sin(k w/2)/(k w/2)`; Gaussian: :math:`\exp(-(k\sigma)^2/2)`,
        with :math:`k = 2\pi n/P`.
    """
    if kind not in SMOOTHING_KINDS:
        raise UserError(f"smoothing kind: {kind!r} is not one of {SMOOTHING_KINDS}")
    k = TWO_PI * np.asarray(harmonic, dtype=float) / period
    o = ops(width)
    if kind == "box":
        a = 0.5 * k * width
        series = 1.0 - a * a / 6.0 + a**4 / 120.0
        if o.name == "casadi":
            import casadi as ca
            return ca.if_else(ca.fabs(a) < 1e-3, series, o.sin(a) / a)
        a = np.asarray(a, dtype=float)
        big = np.abs(a) >= 1e-3
        return np.where(big, np.sin(a) / np.where(big, a, 1.0), series)
    sigma = width / math.sqrt(12.0)
    return o.exp(-0.5 * (k * sigma) ** 2)


def smoothing_matrix(n_samples, width, kind="box", period=TWO_PI, shift=0.0):
    r"""Circulant matrix that smooths a periodic sequence of ``n_samples`` equally spaced values.

    Parameters
    ----------
    n_samples : int
        Samples per period [-].
    width : float or casadi
        Kernel width [unit of ``period``], see :func:`smoothing_factor`.
    kind : {"box", "gaussian"}
    period : float, default 2*pi
    shift : float, default 0
        Kernel centre relative to the output sample [unit of ``period``]:
        ``y(t) = mean of x over [t + shift - w/2, t + shift + w/2]`` for the
        box. MATLAB's even ``movmean`` window is centred at ``shift = -step/2``.

    Returns
    -------
    ndarray or casadi
        ``S`` with ``y = S @ x``: the trigonometric interpolant of ``x``
        convolved exactly with the continuous kernel and resampled. Smooth in
        ``width`` (a CasADi ``width`` gives a symbolic matrix).

    Notes
    -----
    :math:`S_{jk} = \frac1N\sum_n c_n H_n(w)\cos(k_n(t_j - t_k + \delta))`,
    :math:`k_n = 2\pi n/P`, with :math:`c_0 = 1`, :math:`c_n = 2` for
    :math:`0<n<N/2` and :math:`c_{N/2} = 1`.
    """
    n = int(n_samples)
    idx = np.arange(n)
    lag = TWO_PI * (idx[:, None] - idx[None, :]) / n + TWO_PI * shift / period
    sym = is_symbolic(width)
    s = np.full((n, n), 1.0 / n)
    if sym:
        s = ca.DM(s)
    for h in range(1, n // 2 + 1):
        c = 1.0 if (n % 2 == 0 and h == n // 2) else 2.0
        base = c / n * np.cos(h * lag)
        s = s + (ca.DM(base) if sym else base) * smoothing_factor(h, width, kind, period)
    return s


def smooth_periodic(x, width, kind="box", period=TWO_PI, shift=0.0):
    """Smooth a periodic sequence with a continuous box or Gaussian kernel.

    Parameters
    ----------
    x : array_like or casadi
        One period of equally spaced samples (no duplicated endpoint).
    width : float or casadi
        Kernel width [unit of ``period``]; e.g. the thesis' 12 points at 10 deg
        crank steps is ``width = radians(120)`` with ``period = radians(720)``.
    kind : {"box", "gaussian"}
    period : float, default 2*pi
    shift : float, default 0
        Kernel centre offset [unit of ``period``], see :func:`smoothing_matrix`.

    Returns
    -------
    ndarray or casadi
        Smoothed samples (FFT for numbers; :func:`smoothing_matrix` for symbols).
    """
    if is_symbolic(x, width):
        n = x.shape[0] if hasattr(x, "shape") else len(x)
        return _matvec(smoothing_matrix(n, width, kind, period, shift), x)
    x = np.asarray(x, dtype=float)
    if not width > 0:
        raise UserError(f"smoothing width: must be > 0, got {width}")
    spec = np.fft.rfft(x)
    harm = np.arange(spec.size)
    h = np.ones(spec.size, dtype=complex)
    h[1:] = smoothing_factor(harm[1:], width, kind, period)
    h *= np.exp(1j * TWO_PI * harm * shift / period)
    if x.size % 2 == 0:  # the Nyquist term of real samples keeps only its cosine part
        h[-1] = h[-1].real
    return np.fft.irfft(spec * h, n=x.size)


def equivalent_points(width, step):
    """Moving-average point count equivalent to a box of ``width`` at sample ``step`` [-].

    Both in the same angle unit; e.g. ``equivalent_points(120, 10) == 12``.
    """
    return width / step


MOVING_AVERAGE_ENDPOINTS = ("periodic", "shrink")


def moving_average_matrix(n_samples, n_points, endpoints="periodic"):
    """Matrix of MATLAB's ``movmean(x, n_points)`` on ``n_samples`` values.

    Parameters
    ----------
    n_samples : int
        Sequence length [-].
    n_points : int
        Window length [-]. MATLAB's convention: an odd window is centred; an
        even window ``k`` covers ``k/2`` samples before and ``k/2 - 1`` after
        the current one, i.e. it is centred half a step *before* the sample.
    endpoints : {"periodic", "shrink"}
        ``"periodic"`` wraps around (one period of a periodic signal);
        ``"shrink"`` is MATLAB's default (the window is cut at the ends and the
        mean taken over what is left).

    Returns
    -------
    ndarray, shape (n_samples, n_samples)
    """
    if endpoints not in MOVING_AVERAGE_ENDPOINTS:
        raise UserError(f"moving average endpoints: {endpoints!r} is not one of {MOVING_AVERAGE_ENDPOINTS}")
    n, k = int(n_samples), int(n_points)
    if k < 1:
        raise UserError(f"moving average window: must be >= 1 point, got {n_points}")
    before = k // 2
    after = k - 1 - before
    m = np.zeros((n, n))
    for i in range(n):
        idx = np.arange(i - before, i + after + 1)
        if endpoints == "periodic":
            np.add.at(m[i], idx % n, 1.0 / k)
        else:
            idx = idx[(idx >= 0) & (idx < n)]
            m[i, idx] = 1.0 / idx.size
    return m


def moving_average(x, n_points, endpoints="periodic"):
    """MATLAB ``movmean(x, n_points)`` (see :func:`moving_average_matrix`); NumPy or CasADi ``x``."""
    n = x.shape[0] if hasattr(x, "shape") else len(x)
    return _matvec(moving_average_matrix(n, n_points, endpoints), x)


# ---------------------------------------------------------------------------
# periodic resampling
# ---------------------------------------------------------------------------


def resample_periodic(angle, values, new_angle, period):
    """Periodic linear interpolation of ``values(angle)`` at ``new_angle`` (same unit as ``period``)."""
    angle = np.asarray(angle, dtype=float)
    values = np.asarray(values, dtype=float)
    return np.interp(np.mod(new_angle, period), np.mod(angle, period), values, period=period)


# ---------------------------------------------------------------------------
# moving average with a continuous window (the NLP's `construction` lift family)
# ---------------------------------------------------------------------------


def moving_average_factor(harmonic, n_points, n_samples):
    r"""Fourier factor of a ``n_points`` moving average on ``n_samples`` periodic samples, continuous in ``n_points``.

    Parameters
    ----------
    harmonic : int
        Harmonic number ``1 <= n <= n_samples/2`` (cycles per period) [-].
    n_points : float or casadi
        Window length [samples], ``>= 1`` (1 = no smoothing). Need not be an integer.
    n_samples : int
        Samples per period ``N`` [-].

    Returns
    -------
    float or casadi
        :math:`D_n(p) = \dfrac{\sin(p\,a_n/2)}{p\,\sin(a_n/2)}`, :math:`a_n = 2\pi n/N`.

    Notes
    -----
    For an integer ``p`` this is exactly the eigenvalue (magnitude) of the
    circulant ``movmean`` of :func:`moving_average_matrix`, the thesis'
    moving average of 12 values (§4.3.1); an even ``p`` also shifts the
    result half a step early, which :func:`smooth_moving_average` applies for
    every ``p``. Equivalently :math:`D_n(p) = H_n(p\Delta)/H_n(\Delta)`, the box
    kernel of width ``p`` steps (:func:`smoothing_factor`) divided by the
    one-step box: a smooth periodic kernel whose width is the variable.
    """
    a = TWO_PI * float(harmonic) / int(n_samples)
    return ops(n_points).sin(0.5 * a * n_points) / (n_points * math.sin(0.5 * a))


def smooth_moving_average(x, n_points, shift_steps=-0.5):
    r"""Periodic moving average of ``x`` with a continuous window length (NumPy or CasADi ``n_points``).

    Parameters
    ----------
    x : array_like
        One period of equally spaced numeric samples (no duplicated endpoint).
    n_points : float or casadi
        Window length [samples] (``>= 1``), see :func:`moving_average_factor`.
    shift_steps : float, default -0.5
        Centre of the window relative to the output sample [samples]. MATLAB's
        ``movmean`` centres an even window (the thesis' 12) half a step early,
        so the default makes the result equal ``moving_average(x, p)`` for
        every even integer ``p`` (an odd ``p`` is then shifted by half a step).

    Returns
    -------
    ndarray or casadi column
        Smoothed samples; the Nyquist term of an even ``N`` is dropped (its
        factor is 0 for an even window, and its half-step-shifted samples are 0).
    """
    x = np.asarray(x, dtype=float).ravel()
    n = x.size
    spec = np.fft.rfft(x) / n
    idx = np.arange(n) + shift_steps
    top = (n - 1) // 2
    terms_c, factors = [], []
    for h in range(1, top + 1):
        ang = TWO_PI * h * idx / n
        c = 2.0 * spec[h]
        terms_c.append(c.real * np.cos(ang) - c.imag * np.sin(ang))
        factors.append(moving_average_factor(h, n_points, n))
    basis = np.column_stack(terms_c) if terms_c else np.zeros((n, 0))
    mean = spec[0].real
    if is_symbolic(n_points):
        return mean + ca.mtimes(ca.DM(basis), ca.vertcat(*factors))
    return mean + basis @ np.asarray(factors, dtype=float)
