"""The correction-curve intersection (Tuzcu 2008 sec. 5) when a potential point lies beyond the correction
table's last Mach number: the segment from the last point inside the table is cut where the potential speed
reaches the table's end and the crossing refined there (flexsim/stability/correction.py)."""

import numpy as np
import pytest

from flexsim.stability.correction import intersect


def _table(V):  # a correction curve that ends at 280 m/s
    return 1.0 + V / 300.0 if V <= 280.0 else float("nan")


def test_crossing_next_to_a_point_beyond_the_table():
    fcs = [1.5, 1.7, 1.9]
    pot = lambda fc: 500.0 / fc  # 333, 294 (both beyond 280 m/s), 263 m/s
    hit = intersect(fcs, [pot(f) for f in fcs], _table, pot)
    fc_exact = (1 + np.sqrt(1 + 20 / 3)) / 2  # fc = 1 + 500 / (300 fc)
    assert hit.fc == pytest.approx(fc_exact, rel=1e-7) and hit.speed == pytest.approx(500 / fc_exact, rel=1e-7)


def test_no_crossing_inside_the_table_stays_none():
    fcs = [1.5, 1.7, 1.9]
    pot = lambda fc: 560.0 / fc  # inside the table only at fc = 1.9 (295 m/s: beyond too) -> no point inside
    hit = intersect(fcs, [pot(f) for f in fcs], _table, pot)
    assert hit.speed is None and hit.note
    pot2 = lambda fc: 400.0 / fc + 100.0  # crosses nowhere: fc - fc(V) < 0 along the part inside the table
    hit2 = intersect(fcs, [pot2(f) for f in fcs], lambda V: 3.0 if V <= 315.0 else float("nan"), pot2)
    assert hit2.speed is None
