"""The drilling system's parameter sets, as scenario-file content (validated by the scenario resolver
like any scenario; written into build/DrillingSystem.ssp by :mod:`drillstring.studies.system`)."""

from __future__ import annotations

import tomllib
from pathlib import Path

# the field-test scenario ships with the package; scenarios/field_test.toml in the checkout is a link to it
FIELD_TEST = Path(__file__).resolve().parents[1] / "data" / "scenarios" / "field_test.toml"
# the J60 study's deviated well ships with the package too (scenarios/well_deviated_j60.toml is a link to it)
J60 = FIELD_TEST.parent / "well_deviated_j60.toml"
J60_FIRST_MODE = 1.4356   # [rad/s] the J60 string's first mode (drillstring modes), where its damping ratio is 0.03


def _fig6(mode: str) -> dict:
    """The paper's Fig. 6 case (7.33 rad/s, 40 kN, xi 0.03 with the paper's Rayleigh frequencies,
    Table 3 friction, slip-rate reading of the decay) driven through the top drive."""
    return {"drive": "topdrive", "rotary_speed": {"value": 7.33}, "wob": {"value": 40000.0},
            "damping": {"xi": 0.03}, "friction": {"friction_speed": "slip_rate"}, "topdrive": {"mode": mode}}


def _field_test() -> dict:
    """The field-test scenario (:data:`FIELD_TEST`, i.e. scenarios/field_test.toml: its geometry, damping,
    friction, speed and WOB; slip-rate reading), driven through the stiff top drive."""
    doc = tomllib.loads(FIELD_TEST.read_text())
    for k in ("scenario", "analysis", "observation_points"):
        doc.pop(k, None)
    doc["drive"] = "topdrive"
    doc["friction"]["friction_speed"] = "slip_rate"
    return doc


def _deviated_j60() -> dict:
    """The J60 study (:data:`J60`: five sections, the J profile to 60 deg, the hole), 60 rpm and 60 kN through the
    stiff top drive, slip-rate reading.  A parameter set gives the damping as a ratio (it cannot carry
    damping_from_ratio = false): xi 0.03 at the string's first mode and at the paper's omega_j."""
    doc = tomllib.loads(J60.read_text())
    for k in ("scenario", "analysis", "observation_points", "case", "rotary_speed"):
        doc.pop(k, None)
    doc.update(drive="topdrive", rotary_speed={"value": 6.283}, damping={"xi": 0.03, "omega_i": J60_FIRST_MODE})
    doc["friction"]["friction_speed"] = "slip_rate"
    return doc


PARAMETER_SETS = {
    "fig6_stiff": ("Fig. 6 case (7.33 rad/s, 40 kN, xi 0.03), stiff top drive (kp = J w_c, ki = kp w_c / 5)",
                   lambda: _fig6("stiff")),
    "fig6_soft": ("Fig. 6 case (7.33 rad/s, 40 kN, xi 0.03), soft top drive (kp = pipe impedance, "
                  "ki = (2 pi f_s)^2 J)", lambda: _fig6("soft")),
    "field_test": ("field-test string of scenarios/field_test.toml (3100 m pipe + 100 m BHA, 9.42 rad/s, "
                   "40 kN), stiff top drive", _field_test),
    "deviated_j60": ("deviated well of scenarios/well_deviated_j60.toml (5 sections, J profile to 60 deg, wall "
                     "contact; 6.283 rad/s, 60 kN), stiff top drive", _deviated_j60),
}
