"""The packing of the model's scalars into the ``coef`` array that every kernel takes: one
index per coefficient, shared by the reference kernels, the production engine, placement and
:func:`reduced2d.simulation.coefficients` (which fills it from the parameters' declarations,
:func:`reduced2d.params.kernel_sources`).

``C_<NAME>`` is the index of each name of :data:`COEFFICIENTS`, a module-level integer
made here, before any kernel is compiled, so numba sees constants.
"""

#: The kernels' coefficients, in the order of the array (units: lengths d, times t0, forces m g).
COEFFICIENTS = (
    "HALF_CORE",        # (A_r - 1) / 2, d
    "RADIUS",           # container radius R, d
    "STIFFNESS",        # Hertz stiffness k_n, m g d^-3/2
    "DAMPING",          # Hertz damping g_n, m g t0 d^-3/2
    "MU",               # rod-rod Coulomb coefficient
    "TANGENTIAL",       # tangential regularisation g_t, m g t0 / d
    "WALL_STIFFNESS",   # wall Hertz stiffness, m g d^-3/2
    "DRIVE",            # mean axial drive F, m g
    "DRIVE_STD",        # sqrt(V), m g
    "PERP_STD",         # std of the perpendicular drive, m g
    "TORQUE_STD",       # std of the random torque, m g d
    "FRICTION_PAR",     # substrate friction along the axis, m / t0
    "FRICTION_PERP",    # substrate friction across the axis, m / t0
    "FRICTION_ROT",     # rotational substrate friction, m d^2 / t0
    "INERTIA",          # moment of inertia, m d^2
    "DT",               # time step, t0
    "SKIN",             # Verlet skin, d
    "WALL_MU",          # wall Coulomb coefficient
    "BOUNDARY",         # the wall: 0 circle of radius R, 1 straight wall x = R, 2 none (forces.CIRCLE, ...)
)
globals().update({f"C_{name}": index for index, name in enumerate(COEFFICIENTS)})
N_COEF = len(COEFFICIENTS)
