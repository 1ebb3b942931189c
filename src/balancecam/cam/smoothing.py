"""Operators on one period of equally spaced samples: continuous-kernel smoothing, MATLAB's movmean, resampling.

:func:`smooth_periodic` (and its circulant :func:`smoothing_matrix`) applies a
box or Gaussian kernel to the trigonometric interpolant exactly, in the
Fourier domain (:func:`smoothing_factor`), smooth in the kernel width, which
may be a CasADi symbol. :func:`moving_average` is MATLAB's ``movmean``
(:func:`moving_average_matrix`); :func:`smooth_moving_average` is the same
periodic moving average with a continuous window length
(:func:`moving_average_factor`), the smoothing of the NLP's ``construction``
lift family. :func:`resample_periodic` puts samples onto a new periodic grid.
Widths and shifts are in the unit of ``period`` (``docs/cam.md``, Smoothing).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from .._backend import is_symbolic, ops
from ..errors import UserError
from .geometry import TWO_PI
from .lift import _matvec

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
    """Periodic linear interpolation of ``values(angle)`` at ``new_angle`` (same unit as ``period``).

    A closing sample (the last angle one period after the first) repeats the
    first and is dropped, so it does not stand beside it at the same angle.
    """
    angle = np.asarray(angle, dtype=float)
    values = np.asarray(values, dtype=float)
    if angle.size > 1 and np.isclose(angle[-1] - angle[0], period):
        angle, values = angle[:-1], values[:-1]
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
