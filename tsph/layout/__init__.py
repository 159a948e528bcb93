"""From a validated case to the particles at t = 0, on the host (NumPy): `geometry` lays the water
and the walls, `walls` the boundary particles and mDBC ghost nodes of each polyline, `packing`
relaxes the water beside a slope, `particles` holds the set the solver is built from."""
