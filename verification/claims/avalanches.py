"""Claims about 2D avalanches of the A-h system (Eqs. 12-13). They need the A-h simulator
of issue #4, so they stay open here; each note says what will judge it."""

from ..registry import open_claim

_WAIT = "Needs the 2D A-h simulator (issue #4); not judged yet."

open_claim(
    "avalanche-triangular", "Fig. 3, point A",
    "Near the h_s line (alpha=0.15, beta=0.25, delta=1.2, h0=3) avalanches propagate only "
    "downhill and leave a triangular trace in which h is below h0.",
    "simulation", _WAIT,
)
open_claim(
    "avalanche-uphill", "Fig. 4, point B",
    "For larger delta or thicker layers (alpha=0.05, beta=0.25, delta=1.07, h0=5.5) the "
    "avalanche also propagates uphill, the whole zone is in motion, and small secondary "
    "avalanches can appear in the wake.",
    "simulation", _WAIT,
)
open_claim(
    "front-thickening", "text before Fig. 3",
    "At the front of the avalanche the layer depth is increased with respect to h0.",
    "simulation", _WAIT,
)
open_claim(
    "opening-angle", "Fig. 2 inset",
    "The opening angle psi of the triangular trace depends on delta as in the inset of "
    "Fig. 2 (alpha=0.15, beta=0.25).",
    "simulation", _WAIT,
)
open_claim(
    "avalanche-type-transition", "text after Fig. 3",
    "Triangular (downhill-only) avalanches occur close to the h_s line; for larger delta "
    "(close to the h_c line) or thicker layers, avalanches of the uphill type appear.",
    "simulation", _WAIT,
)
