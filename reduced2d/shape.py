"""The rod's shape in the plane: a spherocylinder of diameter d = 1 and total length A_r d.

Also the paper rod's units: lengths in its diameter d = 4.76 mm, times in t0 = sqrt(d / g).
"""
import math

from rods_common.constants import G_M_S2

#: Diameter of the paper's rod (m): the unit of length of the 2D model.
PAPER_DIAMETER_M = 4.76e-3
#: t0 = sqrt(d / g) of the paper's rod (s): the unit of time of the 2D model.
PAPER_T0_S = math.sqrt(PAPER_DIAMETER_M / G_M_S2)


def rod_area(aspect_ratio):
    """Area of a 2D spherocylinder of diameter 1 and total length ``aspect_ratio`` (units d^2)."""
    return (aspect_ratio - 1.0) + math.pi / 4.0
