"""Named sentinels and guards of the SPH core."""

FAR = 1e30  # [m, m^2] farther than anything in a scene: where a minimum starts, what "none" reads
NO_WATER = -FAR  # [m] the top of an empty stretch: where a maximum of elevations starts
TINY_ACCELERATION = 1e-12  # [m/s^2] the CFL force limit's floor (still water has a = 0 nowhere exactly)
TIME_EPS = 1e-12  # [s] times closer than this are the same output time
