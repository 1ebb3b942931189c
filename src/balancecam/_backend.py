"""One namespace for the math functions that NumPy and CasADi both provide.

Physics functions are written with plain operators and call ``ops(x).sin`` etc.,
so the same function evaluates NumPy arrays and builds CasADi expressions
without branching on type inside the physics.

Smooth forms used inside the NLP (no ``max``, ``abs`` or ``if`` on decision
variables) are also here: :func:`smooth_abs`, :func:`smooth_max`,
:func:`smooth_min`, :func:`smooth_sign`.
"""

from __future__ import annotations

import types

import casadi as ca
import numpy as np

_CASADI_TYPES: tuple = (ca.SX, ca.MX, ca.DM)

_NUMPY = types.SimpleNamespace(
    name="numpy",
    sin=np.sin, cos=np.cos, tan=np.tan, sqrt=np.sqrt, exp=np.exp, log=np.log,
    tanh=np.tanh, arctan=np.arctan, arctan2=np.arctan2, arcsin=np.arcsin,
    arccos=np.arccos, abs=np.abs, fmax=np.fmax, fmin=np.fmin, power=np.power,
)

_CASADI = types.SimpleNamespace(
    name="casadi",
    sin=ca.sin, cos=ca.cos, tan=ca.tan, sqrt=ca.sqrt, exp=ca.exp, log=ca.log,
    tanh=ca.tanh, arctan=ca.atan, arctan2=ca.atan2, arcsin=ca.asin,
    arccos=ca.acos, abs=ca.fabs, fmax=ca.fmax, fmin=ca.fmin, power=ca.power,
)


def is_symbolic(*xs) -> bool:
    """True if any argument is a CasADi SX/MX/DM object."""
    return any(isinstance(x, _CASADI_TYPES) for x in xs)


def ops(*xs):
    """Return the math namespace (NumPy or CasADi) that fits the arguments."""
    return _CASADI if is_symbolic(*xs) else _NUMPY


def smooth_abs(x, eps):
    r"""Smooth absolute value :math:`\sqrt{x^2 + \varepsilon^2} - \varepsilon`.

    Exact at 0, within ``eps`` of ``|x|`` everywhere, infinitely differentiable.

    Parameters
    ----------
    x : array_like or casadi expression
    eps : float
        Smoothing width, in the units of ``x``.
    """
    return ops(x).sqrt(x * x + eps * eps) - eps


def smooth_sign(x, eps):
    r"""Smooth sign :math:`x / \sqrt{x^2 + \varepsilon^2}`."""
    return x / ops(x).sqrt(x * x + eps * eps)


def smooth_max(a, b, eps):
    r"""Smooth maximum :math:`\tfrac12(a + b + \sqrt{(a-b)^2 + \varepsilon^2})`.

    Never below ``max(a, b)`` and at most ``eps/2`` above it.
    """
    d = a - b
    return 0.5 * (a + b + ops(d).sqrt(d * d + eps * eps))


def smooth_min(a, b, eps):
    r"""Smooth minimum, the mirror of :func:`smooth_max` (at most ``eps/2`` below)."""
    d = a - b
    return 0.5 * (a + b - ops(d).sqrt(d * d + eps * eps))
