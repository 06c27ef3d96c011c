"""reduced2d: the dimensionless 2D model of vibrated polar rods (spherocylinders) and its analyses.

Units: length d (rod diameter), mass m (rod mass), time t0 = sqrt(d/g); force in m*g.
"""
