"""Every scaled row of the report's spring and cam tables shows its record value in the unit it names.

Independent values: the SI definitions of the display units (1 mm = 1e-3 m, 1 g = 1e-3 kg, 1 MPa = 1e6 Pa,
1 N/mm = 1e3 N/m, 1 g mm = 1e-6 kg m, kg m² itself). The record's key names its SI unit by its suffix
(docs/architecture.md's convention). Issue 24 found "added inertia 769.8 g m²" for 7.7e-4 kg m²: a factor 1e6
labelled as g m² (which is 1e3); this test fails on that row.
"""

import pytest

from balancecam.report import CAM_ROWS, SPRING_ROWS

#: record key suffix -> SI unit (longest suffix first)
SUFFIX_UNITS = (("_kg_m2", "kg m2"), ("_kg_m", "kg m"), ("_N_per_m", "N/m"), ("_Pa", "Pa"), ("_Hz", "Hz"),
                ("_kg", "kg"), ("_deg", "deg"), ("_N", "N"), ("_J", "J"), ("_m", "m"))
#: display unit -> (its value in SI, the SI unit)
DISPLAY_UNITS = {"mm": (1e-3, "m"), "g": (1e-3, "kg"), "kg m²": (1.0, "kg m2"), "g mm": (1e-6, "kg m"),
                 "MPa": (1e6, "Pa"), "N": (1.0, "N"), "N/mm": (1e3, "N/m"), "Hz": (1.0, "Hz"), "J": (1.0, "J"),
                 "deg": (1.0, "deg"), "deg crank": (1.0, "deg")}


def _si(key):
    return next((unit for suffix, unit in SUFFIX_UNITS if key.endswith(suffix)), None)


@pytest.mark.parametrize("key, label, scale, unit", [r for r in SPRING_ROWS + CAM_ROWS if r[2] is not None
                                                     and _si(r[0]) is not None])
def test_scale_is_the_display_unit_in_si(key, label, scale, unit):
    value, si = DISPLAY_UNITS[unit]
    assert si == _si(key), f"{key} shown in {unit}"
    assert scale * value == pytest.approx(1.0, rel=1e-12), f"{label}: x{scale:g} {unit}"


def test_every_scaled_row_with_an_si_key_is_checked():
    # the rows with a dimension in their key: none may slip past the table above (a unit it does not know)
    rows = [r for r in SPRING_ROWS + CAM_ROWS if r[2] is not None and _si(r[0]) is not None]
    assert len(rows) > 30
    assert all(r[3] in DISPLAY_UNITS for r in rows), [r[3] for r in rows if r[3] not in DISPLAY_UNITS]
