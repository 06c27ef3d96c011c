"""Physical constants shared by the 3D rod (SI), its calibration and the 2D model's units."""

#: standard gravity [m/s^2]
G_M_S2 = 9.81
