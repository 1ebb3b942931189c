"""The next catalogue size (issue 24 item 4): which key caps a design and what one size up gives.

Independent facts checked: the stock table's order (the next plate above 12 mm is 15 mm, none above
the table's last), the wire series and the materials' data ranges (balancecam.spring.MATERIALS), and
one property of the re-solve that does not come from its code: the widened problem is a relaxation
of the design's (the same NLP with one bound moved out), so its optimum's objective can be no worse
than the design's. It starts from the design itself, a feasible point of the relaxation, so even a
local solver cannot end above it by more than its tolerance.
"""

import copy
import dataclasses

import numpy as np
import pytest

from balancecam.api import next_size_study
from balancecam.elements.plate import STOCK_THICKNESSES_M, next_stock_thickness
from balancecam.optimize import nlp
from balancecam.optimize import solve as solve_mod
from balancecam.optimize.nextsize import bound_key, next_sizes
from balancecam.report import capping_line
from _coarse import coarse_problem  # noqa: E402  (tests/_coarse.py)


def test_next_stock_thickness_walks_the_table_and_stops_at_its_end():
    mm = np.array(STOCK_THICKNESSES_M) * 1e3
    assert np.all(np.diff(mm) > 0) and mm[0] == pytest.approx(3.0, abs=1e-12) and mm[-1] >= 25.0  # issue 24: to 25 mm
    assert next_stock_thickness(0.012) == pytest.approx(0.015, rel=1e-12)
    assert next_stock_thickness(0.012 * (1 + 1e-9)) == pytest.approx(0.015, rel=1e-12)  # on a size counts as that size
    assert next_stock_thickness(0.011) == pytest.approx(0.012, rel=1e-12)
    assert next_stock_thickness(max(STOCK_THICKNESSES_M)) is None


def test_next_sizes_names_the_key_and_the_part_one_size_up():
    p = coarse_problem()   # chrome-silicon wire (data 1.6-9.5 mm), plate options 4-12 mm
    assert bound_key(p, "plate_thickness_m", "upper") == "mechanism.cam.thickness_options_m"
    assert bound_key(p, "mean_diameter_m", "upper") == "design.variables.mean_diameter_m.upper"
    at = {"plate_thickness_m": {"at": "upper", "bound": 0.012},
          "mean_diameter_m": {"at": "upper", "bound": 0.06},      # no catalogue: no next size, no row
          "free_length_m": {"at": "lower", "bound": 0.05}}        # a lower bound: no row
    rows = next_sizes(p, at)
    assert [r.variable for r in rows] == ["plate_thickness_m"]
    assert rows[0].next_m == pytest.approx(0.015, rel=1e-12)
    widened = rows[0].apply(p)
    assert max(widened.mechanism.cam.thickness_options_m) == pytest.approx(0.015, rel=1e-12)
    assert widened.design == p.design and widened.engine == p.engine   # nothing else moved
    # the wire on chrome-silicon's last size: the material caps it, and a material with larger wire is named
    wire = next_sizes(p, {"wire_diameter_m": {"at": "upper", "bound": 0.0095}})[0]
    assert wire.next_m is None and wire.key == "mechanism.spring.material"
    assert "9.5 mm" in wire.reason and "en10270_2_fdsicr" in wire.reason
    # below the data's end, the user's bound caps it: the next listed size (WIRE_SIZES_M: 8.0, 8.5, 9.0)
    v = p.design.variables
    low = p.replace(design=dataclasses.replace(p.design, variables=dataclasses.replace(
        v, wire_diameter_m=dataclasses.replace(v.wire_diameter_m, upper=0.008))))
    wire = next_sizes(low, {"wire_diameter_m": {"at": "upper", "bound": 0.008}})[0]
    assert wire.key == "design.variables.wire_diameter_m.upper" and wire.next_m == pytest.approx(0.0085, rel=1e-12)
    assert wire.apply(low).design.variables.wire_diameter_m.upper == pytest.approx(0.0085, rel=1e-12)


def test_the_next_plate_is_a_relaxation_and_the_line_says_what_it_gave(coarse_design):
    design = dataclasses.replace(coarse_design, record=copy.deepcopy(coarse_design.record))
    assert design.record["variables_at_bounds"]["plate_thickness_m"]["key"] == "mechanism.cam.thickness_options_m"
    solve_mod.prepare(design.problem)        # the design's prepared NLP, as its own solve left it in the cache
    misses = nlp.SOLVERS.misses
    rows = next_size_study(design)
    assert nlp.SOLVERS.misses == misses      # the wider stock list only moves a bound: no new NLP is built
    plate = next(r for r in rows if r["variable"] == "plate_thickness_m")
    assert plate["status"] == "optimal" and plate["to_m"] == pytest.approx(0.015, rel=1e-12)
    # a relaxation started from the design: no worse than the design beyond IPOPT's relative tolerance (1e-8)
    assert plate["objective"] <= plate["base_objective"] * (1 + 1e-6)
    assert plate["value_m"] > 0.012   # the optimum uses the thicker plate: the cap was real
    design.record["next_size"] = rows
    line = capping_line(design.record)
    assert "(mechanism.cam.thickness_options_m)" in line and "12 mm -> 15 mm" in line
    assert "rad/s" in line and "not checked as built" in line
