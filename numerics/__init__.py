"""Numerics: finite-difference simulators and independent solvers that check :mod:`theory`.

- :mod:`numerics.rho`        Eq. (4), the order parameter rho (never imports theory)
- :mod:`numerics.avalanche`  Eqs. (12)-(13), the A-h avalanche system in 2D
- :mod:`numerics.support`    atomic files, JSON, progress bars, observed orders (both use it)
"""

# the package defines no names of its own: its subpackages are imported where they are used
__all__: list[str] = []
