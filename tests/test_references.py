"""[[reference]] entries: paper values beside flexsim's, calibration kept apart from prediction."""

import pytest
from pydantic import ValidationError

from flexsim.output.report import markdown
from flexsim.results.compare import Reference, compare

RESULTS = {"flutter": [{"step": "UA", "case": "UA", "aero": "QS", "method": "p", "altitude_m": 0.0,
                        "label": "UA", "speed_m_s": 200.0, "frequency_rad_s": 50.0}]}


def test_roles_are_kept_apart_and_calibration_says_what_was_set():
    cal = Reference(step="UA", source="paper Fig. 1", frequency=49.0, role="calibrated",
                    calibrated_by="wing torsion stiffness GJ")
    pred = Reference(step="UA", source="paper Table 1", speed=210.0)
    rows, _ = compare(RESULTS, [cal, pred], [])
    assert [(r["quantity"], r["role"]) for r in rows] == [("frequency", "calibrated"), ("speed", "predicted")]
    assert rows[1]["difference_pct"] == pytest.approx(100 * (200 - 210) / 210)
    with pytest.raises(ValidationError, match="calibrated_by"):
        Reference(step="UA", source="x", speed=1.0, role="calibrated")
    with pytest.raises(ValidationError, match="calibrated_by"):
        Reference(step="UA", source="x", speed=1.0, calibrated_by="GJ")
    md = markdown({**RESULTS, "references": rows, "title": "t"})
    cal_at, pred_at = md.index("calibration (inputs were set"), md.index("predictions (nothing tuned")
    assert cal_at < md.index("wing torsion stiffness GJ") < pred_at < md.index("paper Table 1")
