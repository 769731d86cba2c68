"""The pure physics core of flightsim.

Models, integrators, control channels and the simulation loop. This package imports only the standard
library and numpy: no file formats, no plotting, no command line. ``tests/test_core_independence.py`` checks it.
Everything inside is SI: metres, seconds, kilograms, newtons, radians.
"""
