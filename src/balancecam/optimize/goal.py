"""What the NLP minimises besides the speed, and the flywheel it may add: ``[design.targets]`` and ``[flywheel]``.

:func:`nlp_goal` turns the problem's targets into the :class:`Goal` the NLP's
objective step reads (:func:`balancecam.optimize.nlp.build`); with the
default objective (``speed``) and no target it is ``None`` and the NLP is the
speed-variance design it always was. :func:`flywheel_bounds` derives the
bounds of ``design.variables.flywheel_inertia_kg_m2`` from ``[flywheel]``
(radius, width, material, overspeed) instead of taking them as typed.
"""

from __future__ import annotations

import dataclasses
import math

from .. import flywheel as fw
from ..errors import UserError
from ..flywheel_study import fixed_parts_mass, flywheel_mass_factor, flywheel_radius, own_flywheel_inertia

#: Scale of each objective in the NLP (the objective is value / scale: O(1) for IPOPT).
OBJECTIVE_SCALES = {"added_mass": 1.0, "added_inertia": 1e-2, "friction_power": 10.0}


@dataclasses.dataclass(frozen=True)
class Goal:
    """The NLP's objective and speed targets (from ``[design.targets]`` and ``[flywheel]``).

    Attributes
    ----------
    objective : str
        ``speed``, ``added_mass``, ``added_inertia`` or ``friction_power``.
    max_velocity_std_rad_s : float
        Residual speed std at every operating point at most [rad/s] (inf: none).
    max_speed_fluctuation : float
        δ = (ω_max − ω_min)/ω_mean at every operating point at most [-] (inf: none).
    flywheel_mass_per_inertia_kg_per_kg_m2 : float
        Mass of a flywheel change per unit of inertia: 1/r² (rim) or 2/r² (disc)
        at the flywheel radius [kg/(kg m²)].
    fixed_mass_kg : float
        The mechanism's parts the NLP does not size: follower, gears, camshaft,
        housing [kg] (:func:`balancecam.flywheel_study.fixed_parts_mass`).
    scale : float
        The objective's scale (:data:`OBJECTIVE_SCALES`) [objective unit].
    """

    objective: str
    max_velocity_std_rad_s: float
    max_speed_fluctuation: float
    flywheel_mass_per_inertia_kg_per_kg_m2: float
    fixed_mass_kg: float
    scale: float

    def structure(self) -> "Goal":
        """The goal as :func:`balancecam.optimize.nlp.structure_key` sees it: which targets exist, not their values.

        A target's value is only a row bound, so one prepared NLP serves every
        value (the levels of a family front).
        """
        on = lambda v: 1.0 if math.isfinite(v) else math.inf  # noqa: E731
        return dataclasses.replace(self, max_velocity_std_rad_s=on(self.max_velocity_std_rad_s),
                                   max_speed_fluctuation=on(self.max_speed_fluctuation))


def flywheel_bounds(problem) -> tuple[float, float]:
    """Derived bounds of ``flywheel_inertia_kg_m2`` [kg m²]: what may be removed, what fits.

    Lower: −``removable_fraction`` × the engine's own flywheel inertia
    (``engine.inertia``, with ``flywheel_scale``). Upper: a solid disc filling
    the flywheel radius (:func:`balancecam.flywheel_study.flywheel_radius`) and ``max_width_m``
    (:func:`balancecam.flywheel.envelope_inertia`): no flywheel inside that
    space holds more, and none at that radius breaks at top speed × overspeed.
    """
    f = problem.flywheel
    geo = flywheel_radius(problem)
    lower = -f.removable_fraction * own_flywheel_inertia(problem)
    upper = fw.envelope_inertia(geo["density_kg_m3"], geo["radius_m"], f.max_width_m)
    return lower, upper


def nlp_goal(problem) -> Goal | None:
    """The NLP's :class:`Goal`, or None for the speed objective without a target (the default design)."""
    t = problem.design.targets
    delta = t.speed_fluctuation_limit
    if t.objective == "speed" and not math.isfinite(t.max_velocity_std_rad_s) and not math.isfinite(delta):
        return None
    fixed = fixed_parts_mass(problem)["total_kg"] if problem.mechanism is not None else 0.0
    return Goal(t.objective, t.max_velocity_std_rad_s, delta, flywheel_mass_factor(problem), fixed,
                OBJECTIVE_SCALES.get(t.objective, 1.0))


def flywheel_variable(problem, var):
    """``design.variables.flywheel_inertia_kg_m2`` (a :class:`~balancecam.optimize.nlp.Variable`) held inside :func:`flywheel_bounds`.

    Raises
    ------
    UserError
        The typed bounds or the fixed value lie outside what ``[flywheel]`` allows.
    """
    lo, hi = flywheel_bounds(problem)
    lower, upper = max(var.lower, lo), min(var.upper, hi)
    key = "design.variables.flywheel_inertia_kg_m2"
    if lower > upper:
        raise UserError(f"{key}: bounds [{var.lower:g}, {var.upper:g}] kg m² miss what [flywheel] allows "
                        f"[{lo:.4g}, {hi:.4g}] kg m² (removable_fraction of the engine's flywheel; a disc of "
                        f"max_radius_m and max_width_m)")
    if var.fixed and not lower <= var.value <= upper:
        raise UserError(f"{key}: value {var.value:g} kg m² lies outside what [flywheel] allows [{lo:.4g}, {hi:.4g}]")
    return dataclasses.replace(var, lower=lower, upper=upper, value=min(max(var.value, lower), upper))
