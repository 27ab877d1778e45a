"""Fused Numba kernels of the A-h avalanche simulator (Eqs. 12-13); driven by numerics.avalanche.

Grid: cell-centred, array index [j, i] = (y row, x column), spacing dx, dy. Periodic in y. In x
either periodic (``periodic=True``) or inflow-outflow: ghost cells upstream (i < 0) hold the
static layer h = h_in, A = 0; downstream (i >= nx) copy the last cell (zero gradient, free
outflow).

Per cell, with delta = delta0 - beta h_x (central difference) entering both lambda and b:
  lambda = delta - 1 - pi^2 / (4 h^2)           (Eq. 12)
  b      = 8 (2 - delta) / (3 pi),  c = 3/4     (Eq. 12)
  N(A)   = lap A + b A^2 - c A^3                (lap: 5-point, 2nd order)
  J      = alpha h^3 A at faces                 (Eq. 13), h_face from a minmod-limited MUSCL
           reconstruction of the upwind (left) cell, A_face = (A_i + A_{i+1}) / 2.
           J >= 0 (flow is downhill, dJ/dh = 3 alpha h^2 A >= 0), so the left state is upwind.

Time stepping: integrating-factor (Lawson) SSP-RK2 -- see numerics.avalanche for the formulas,
the order and the positivity limits. Each stage is ONE pass over the grid that updates A and h
together (kernel ``stage1`` then ``stage2``); ``rates`` is one read-only pass for the step limit.
Both stages share one row driver (``_row``) and one cell update (``_cell``, stage chosen by a
compile-time flag); a row runs left to right and hands each face flux J_{i+1/2} from cell i to
cell i+1 (computed once, so conservation is bitwise); stage 1 stores lambda(h0) in a buffer
that stage 2 reads instead of recomputing it.

Every kernel is ``@njit(parallel=True, fastmath=False, cache=True)`` with ``prange`` over rows.
Per-row outputs (bad-cell flag and position, boundary fluxes) avoid races; the driver reduces
them. Values of A below ``TINY`` are flushed to 0 (no subnormals in the decaying A field).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

TINY = 1e-100  # A below this is flushed to zero: A^2, A^3 >= 1e-300 are never subnormal
ROUND = 1e-13  # negative A above -ROUND * (local A scale) is round-off: clamped to 0
C_CUBIC = 0.75  # cubic coefficient of Eq. (12)
PI = math.pi

# bad-cell codes written into row_bad
OK, NONFINITE_A, NEGATIVE_A, NONFINITE_H, NONPOSITIVE_H, A_CAP = 0, 1, 2, 3, 4, 5


@njit(inline="always")
def _hx(h, j, i, nx, periodic, h_in):
    """h at column i of row j, with the x ghost cells of the boundary condition."""
    if i < 0:
        return h[j, i + nx] if periodic else h_in
    if i >= nx:
        return h[j, i - nx] if periodic else h[j, nx - 1]
    return h[j, i]


@njit(inline="always")
def _ax(a, j, i, nx, periodic):
    """A at column i of row j, with ghosts: 0 upstream (static layer), copy downstream."""
    if i < 0:
        return a[j, i + nx] if periodic else 0.0
    if i >= nx:
        return a[j, i - nx] if periodic else a[j, nx - 1]
    return a[j, i]


@njit(inline="always")
def _exp(z):
    """e^z; for |z| < 1/64 a degree-7 Taylor polynomial (truncation < 2e-19 relative, i.e.
    round-off), cheaper than libm exp -- dt lambda is that small almost everywhere."""
    if abs(z) < 0.015625:
        return 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z * (1.0 / 24.0 + z * (
            1.0 / 120.0 + z * (1.0 / 720.0 + z * (1.0 / 5040.0)))))))
    return math.exp(z)


@njit(inline="always")
def _minmod(p, q):
    if p * q <= 0.0:
        return 0.0
    return p if abs(p) < abs(q) else q


@njit(inline="always")
def _face_flux(hm, h0, hp, a0, ap, alpha, muscl):
    """J = alpha h_L^3 A_face at the face between cells (h0, a0) and (hp, ap); hm left of h0."""
    hl = h0 + 0.5 * _minmod(h0 - hm, hp - h0) if muscl else h0
    return alpha * hl * hl * hl * (0.5 * (a0 + ap))


@njit(inline="always")
def _lam_b(hm1, hc, hp1, inv2dx, beta, delta0):
    """lambda(h, delta) and b(delta) of Eq. (12), delta = delta0 - beta h_x (central h_x)."""
    delta = delta0 - beta * (hp1 - hm1) * inv2dx
    lam = delta - 1.0 - (0.25 * PI * PI) / (hc * hc)
    b = (8.0 / (3.0 * PI)) * (2.0 - delta)
    return lam, b


@njit(inline="always")
def _n_of_a(am1, ac, ap1, ad, au, idx2, idy2, b):
    """N(A) = lap A + b A^2 - c A^3 (Eq. 12 without the linear term); 5-point Laplacian."""
    lap = (am1 - 2.0 * ac + ap1) * idx2 + (ad - 2.0 * ac + au) * idy2
    return lap + b * ac * ac - C_CUBIC * ac * ac * ac


@njit(inline="always")
def _check(a_new, h_new, scale, a_cap):
    """Clamp round-off negatives of A, flush subnormals; return (A, code). The first test is
    the common case (normal positive A, finite positive h), decided by three comparisons that
    are all false for NaN, so every other case takes the full chain below."""
    if TINY <= a_new <= a_cap and 0.0 < h_new < math.inf:
        return a_new, OK
    if not math.isfinite(a_new):
        return a_new, NONFINITE_A
    if not math.isfinite(h_new):
        return a_new, NONFINITE_H
    if a_new < 0.0:
        if a_new >= -ROUND * scale:
            a_new = 0.0
        else:
            return a_new, NEGATIVE_A
    if a_new < TINY:
        a_new = 0.0
    if h_new <= 0.0:
        return a_new, NONPOSITIVE_H
    if a_new > a_cap:
        return a_new, A_CAP
    return a_new, OK


@njit(inline="always")
def _left_face(hs, as_, j, cfg):
    """J at the x = 0 face of row j (between ghost cell -1 and cell 0) of state (as_, hs)."""
    nx, periodic, h_in, alpha, muscl = cfg[0], cfg[1], cfg[2], cfg[8], cfg[11]
    return _face_flux(_hx(hs, j, -2, nx, periodic, h_in), _hx(hs, j, -1, nx, periodic, h_in),
                      hs[j, 0], _ax(as_, j, -1, nx, periodic), as_[j, 0], alpha, muscl)


@njit(inline="always")
def _cell(ab, hb, as_, hs, lam_buf, j, jm, jp, i, f_left, cfg, second, ghost):
    """Update of cell (j, i) in one stage: (A_new, h_new, J_right, code).

    (as_, hs) is the state the right-hand side is evaluated on, (ab, hb) the step's base
    state (the same arrays in stage 1). f_left is J at the left face, i.e. J_right of cell
    i - 1 (each face flux is computed once, so both cells see the same bits: conservation).
    Stage 1 (second=False): A1 = e^{dt lam0} (A0 + dt N(A0)), h1 = h0 - dt/dx (J+ - J-).
    Stage 2: A2 = 1/2 e^{dt (lam0+lam1)/2} A0 + 1/2 e^{dt (lam1-lam0)/2} (A1 + dt N(A1)),
    h2 = 1/2 h0 + 1/2 (h1 - dt/dx (J+ - J-)).
    """
    nx, periodic, h_in, dt, rdx, idx2, idy2, inv2dx = cfg[:8]
    alpha, beta, delta0, muscl, a_cap, explicit = cfg[8:]
    if ghost:
        hm1 = _hx(hs, j, i - 1, nx, periodic, h_in)
        hp1 = _hx(hs, j, i + 1, nx, periodic, h_in)
        ap1 = _ax(as_, j, i + 1, nx, periodic)
    else:
        hm1, hp1, ap1 = hs[j, i - 1], hs[j, i + 1], as_[j, i + 1]
    am1 = _ax(as_, j, i - 1, nx, periodic) if ghost else as_[j, i - 1]
    hc, ac = hs[j, i], as_[j, i]
    lam, b = _lam_b(hm1, hc, hp1, inv2dx, beta, delta0)
    n = _n_of_a(am1, ac, ap1, as_[jm, i], as_[jp, i], idx2, idy2, b)
    f_right = _face_flux(hm1, hc, hp1, ac, ap1, alpha, muscl)
    if not second:
        lam_buf[j, i] = lam
        if explicit:
            an = ac + dt * (lam * ac + n)
        else:
            an = _exp(dt * lam) * (ac + dt * n)
        hn = hc - rdx * (f_right - f_left)
        an, code = _check(an, hn, ac, a_cap)
        return an, hn, f_right, code
    lam0 = lam_buf[j, i]
    e_avg = _exp(0.5 * dt * (lam0 + lam))
    e_dif = _exp(0.5 * dt * (lam - lam0))
    an = 0.5 * e_avg * ab[j, i] + 0.5 * e_dif * (ac + dt * n)
    hn = 0.5 * hb[j, i] + 0.5 * (hc - rdx * (f_right - f_left))
    an, code = _check(an, hn, max(ab[j, i], ac), a_cap)
    return an, hn, f_right, code


@njit(inline="always")
def _flag(row_bad, j, i, code):
    if code != OK and row_bad[j, 0] == OK:
        row_bad[j, 0] = code
        row_bad[j, 1] = i


@njit(inline="always")
def _put(aout, hout, row_bad, j, i, an, hn, code):
    aout[j, i] = an
    hout[j, i] = hn
    _flag(row_bad, j, i, code)


@njit(inline="always")
def _row(ab, hb, as_, hs, aout, hout, lam_buf, j, cfg, second, row_bad, row_flux):
    """One stage on row j, left to right: columns 0, 1, nx-2, nx-1 read ghost cells, the
    interior reads the arrays directly; J_right of a cell is J_left of the next one."""
    ny, nx = as_.shape
    row_bad[j, 0] = OK
    row_bad[j, 1] = -1
    jm = j - 1 if j > 0 else ny - 1
    jp = j + 1 if j < ny - 1 else 0
    f = _left_face(hs, as_, j, cfg)
    row_flux[j, 0] = f
    for i in range(2):
        an, hn, f, code = _cell(ab, hb, as_, hs, lam_buf, j, jm, jp, i, f, cfg, second, True)
        _put(aout, hout, row_bad, j, i, an, hn, code)
    for i in range(2, nx - 2):
        an, hn, f, code = _cell(ab, hb, as_, hs, lam_buf, j, jm, jp, i, f, cfg, second, False)
        _put(aout, hout, row_bad, j, i, an, hn, code)
    for i in range(nx - 2, nx):
        an, hn, f, code = _cell(ab, hb, as_, hs, lam_buf, j, jm, jp, i, f, cfg, second, True)
        _put(aout, hout, row_bad, j, i, an, hn, code)
    row_flux[j, 1] = f


@njit(inline="always")
def _config(nx, dt, dx, dy, alpha, beta, delta0, h_in, periodic, muscl, a_cap, explicit):
    """The per-stage constants as one tuple (read by _cell, _left_face)."""
    return (nx, periodic, h_in, dt, dt / dx, 1.0 / (dx * dx), 1.0 / (dy * dy), 0.5 / dx,
            alpha, beta, delta0, muscl, a_cap, explicit)


@njit(parallel=True, fastmath=False, cache=True)
def stage1(a0, h0, a1, h1, dt, dx, dy, alpha, beta, delta0, h_in, periodic, muscl, a_cap,
           row_bad, row_flux, lam0, explicit=False):
    """Lawson-Euler stage: A1 = e^{dt lam0} (A0 + dt N(A0)), h1 = h0 - dt/dx (J+ - J-);
    with ``explicit`` plain forward Euler A1 = A0 + dt (lam0 A0 + N(A0)) (scheme "euler").

    row_bad[j] = (code, column) of the first (leftmost) bad cell of row j; row_flux[j] = (J at
    x = 0, J at x = Lx) of row j (inflow and outflow through the x boundaries).
    """
    ny, nx = a0.shape
    cfg = _config(nx, dt, dx, dy, alpha, beta, delta0, h_in, periodic, muscl, a_cap, explicit)
    for j in prange(ny):
        _row(a0, h0, a0, h0, a1, h1, lam0, j, cfg, False, row_bad, row_flux)


@njit(parallel=True, fastmath=False, cache=True)
def stage2(a0, h0, a1, h1, a2, h2, dt, dx, dy, alpha, beta, delta0, h_in, periodic, muscl,
           a_cap, row_bad, row_flux, lam0):
    """SSP-RK2 corrector with trapezoidal integrating factor (see numerics.avalanche).

    A2 = 1/2 e^{dt (lam0 + lam1)/2} A0 + 1/2 e^{dt (lam1 - lam0)/2} (A1 + dt N(A1)),
    h2 = 1/2 h0 + 1/2 (h1 - dt/dx (J+(h1, A1) - J-(h1, A1))).
    """
    ny, nx = a0.shape
    cfg = _config(nx, dt, dx, dy, alpha, beta, delta0, h_in, periodic, muscl, a_cap, False)
    for j in prange(ny):
        _row(a0, h0, a1, h1, a2, h2, lam0, j, cfg, True, row_bad, row_flux)


@njit(inline="always")
def _rate_cell(a, h, j, i, cst, ghost):
    """(reaction-diffusion rate, advection speed) of cell (j, i); (-1, -1) where A and both x
    neighbours are 0 (no contribution beyond the diffusive floor)."""
    nx, periodic, h_in, diff, inv2dx, beta, delta0, alpha, explicit = cst
    ac = a[j, i]
    if ghost:
        am1, ap1 = _ax(a, j, i - 1, nx, periodic), _ax(a, j, i + 1, nx, periodic)
    else:
        am1, ap1 = a[j, i - 1], a[j, i + 1]
    if ac == 0.0 and am1 == 0.0 and ap1 == 0.0:
        return -1.0, -1.0
    if ghost:
        hm1, hp1 = _hx(h, j, i - 1, nx, periodic, h_in), _hx(h, j, i + 1, nx, periodic, h_in)
    else:
        hm1, hp1 = h[j, i - 1], h[j, i + 1]
    lam, b = _lam_b(hm1, h[j, i], hp1, inv2dx, beta, delta0)
    if explicit:  # forward Euler: the linear term lam A counts too (|lam| dt bound)
        r = diff + max(0.0, C_CUBIC * ac * ac - b * ac - lam)
    else:
        r = diff + max(0.0, C_CUBIC * ac * ac - b * ac)
    s = 3.0 * alpha * h[j, i] * h[j, i] * max(ac, max(am1, ap1))
    return r, s


@njit(parallel=True, fastmath=False, cache=True)
def rates(a, h, dx, dy, beta, delta0, h_in, periodic, alpha, row_out, explicit=False):
    """Per-row step-limit data, one read-only pass.

    row_out[j] = (max reaction-diffusion rate 2/dx^2 + 2/dy^2 + max(0, c A^2 - b A) (with
    ``explicit``, forward Euler: + max(0, c A^2 - b A - lambda)), its
    column, max advection speed 3 alpha h^2 max(A_{i-1}, A_i, A_{i+1}), its column); the
    first column wins ties. Columns 0 and nx-1 read ghost cells, the rest the arrays.
    """
    ny, nx = a.shape
    diff = 2.0 / (dx * dx) + 2.0 / (dy * dy)
    cst = (nx, periodic, h_in, diff, 0.5 / dx, beta, delta0, alpha, explicit)
    for j in prange(ny):
        rmax, imax_r, smax, imax_s = diff, 0, 0.0, 0
        for i in range(nx):
            if 0 < i < nx - 1:
                r, s = _rate_cell(a, h, j, i, cst, False)
            else:
                r, s = _rate_cell(a, h, j, i, cst, True)
            if r > rmax:
                rmax, imax_r = r, i
            if s > smax:
                smax, imax_s = s, i
        row_out[j, 0] = rmax
        row_out[j, 1] = imax_r
        row_out[j, 2] = smax
        row_out[j, 3] = imax_s


def empty_row_buffers(ny: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Allocate the per-row buffers (bad flags, boundary fluxes, rate data)."""
    return (np.zeros((ny, 2), dtype=np.int64), np.zeros((ny, 2)), np.zeros((ny, 4)))
