"""The potential-flow added mass (`emps.added_mass`), the reference of the incline's acceleration
at release, against the classical value for a square cylinder."""

from __future__ import annotations

import math

import numpy as np

from emps.added_mass import added_mass


def test_a_square_far_from_walls_has_the_classical_added_mass():
    # A square of side 2a in unbounded fluid: m_a = 1.51 π ρ a² (Sedov's conformal-mapping value,
    # DNV-RP-C205 Table A-1). Here a = 10 mm, ten cells of 1 mm, in a box 20 a across (walls
    # and free surface 9 a away, their effect ~ (a/9a)² ≈ 1 %); the finite volumes under-read
    # the corners' singular flow at first order (−1.0 % at 20 cells, −2.2 % at 10 measured on
    # this grid family): within 4 %.
    box, a = 0.2, 0.01
    m = added_mass(box, lambda x: np.full_like(x, box), (box / 2 - a, box / 2 + a, box / 2 - a, box / 2 + a), 1000.0, 1.0e-3)
    classical = 1.51 * math.pi * 1000.0 * a * a
    assert abs(m - classical) < 0.04 * classical, f"m_a = {m:.4f} kg/m against {classical:.4f}"
