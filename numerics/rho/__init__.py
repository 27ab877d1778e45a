"""The rho equation, Eq. 4 of Aranson & Tsimring (2001): rho_t = lap rho + f(rho, delta).

Solved here from the model alone (:mod:`.model`); nothing in this package imports
:mod:`theory`, so its results check the derivations independently. Modules: :mod:`.model`
(f, f', f''), :mod:`.grids` (and Gregory's rule), :mod:`.stencils`, :mod:`.steppers`,
:mod:`.trackers`, :mod:`.newton` (Newton's method, bordered matrices), :mod:`.continuation`
(stationary solves, arclength continuation, folds), :mod:`.scenes` (fronts and chute layers
set up and measured), :mod:`.chute_slab` (the 2D slab), :mod:`.shooting`.
"""

__all__: list[str] = []
