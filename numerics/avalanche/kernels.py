"""Fused Numba kernels of the A-h avalanche simulator (Eqs. 12-13).

One kernel call per time step: :func:`step_ssprk` (integrating-factor SSPRK(s,2)) or
:func:`step_single` (Lawson-Euler or forward Euler); :func:`rates` gives the per-row
step-limit data of an arbitrary state, :func:`rate_columns` where in a row they peak. Every
kernel takes one :class:`numerics.avalanche.params.KernelConstants` record ``kc`` (grid
spacings, alpha, beta, delta0, the upstream layer depth, the Eq. 12 coefficients, ``a_cap``
and the scheme's switches) and the step dt apart; ``a_old, h_old`` is the state a step
starts from, ``a_new, h_new`` the state it writes.

Per cell, with delta = delta0 - beta h_x entering both lambda and b: the growth rate
lambda = delta - 1 - kappa / h^2 and b = b_slope (b_root - delta) of Eq. 12, the 5-point
Laplacian of A, and the face flux J = alpha h^3 A of Eq. 13 with the upwind (left) depth,
MUSCL-minmod reconstructed in the second-order schemes, and the mean A of the two cells.
Each face flux is computed once and read by both its cells, so h is conserved up to the
rounding of the cell updates. The stages are pipelined by rows and vectorize; the step
also leaves the next step's limit data (the ``rates`` pass fused in).

Floating point: IEEE semantics, no fast-math flag, and no floating-point reduction across
blocks of rows, so a result is bitwise the same whether the code was compiled in this
process or loaded from numba's cache, and for any thread count. The structure of the
kernels, the checks and the choices behind them are described on the documentation's page
of the A-h simulator.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit, prange, types
from numba.extending import intrinsic, overload

TINY = 1e-100  # A below this is flushed to zero: A^2, A^3 >= 1e-300 are never subnormal
ROUND = 1e-13  # negative A above -ROUND * (local A scale) is round-off: clamped to 0
# e^z = 2^k e^r, k = round(z / ln 2), r = (z - k LN2_HI) - k LN2_LO (Cody-Waite: k LN2_HI is
# exact for |k| < 2^21), |r| <= ln(2)/2; e^r by its Taylor polynomial of degree 13 (truncation
# < 4.2e-18 relative) in Estrin's form (5 % faster steps than Horner's, both ~1 ulp); z clamped
# to [EXP_MIN, EXP_MAX], where 2^k stays a normal double
LN2_HI, LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10
INV_LN2 = 1.44269504088896338700e+00
EXP_MIN, EXP_MAX = -708.0, 709.0

# bad-cell codes written into row_bad
OK, NONFINITE_A, NEGATIVE_A, NONFINITE_H, NONPOSITIVE_H, A_CAP = 0, 1, 2, 3, 4, 5

__all__ = ["A_CAP", "NEGATIVE_A", "NONFINITE_A", "NONFINITE_H", "NONPOSITIVE_H", "OK", "ROUND",
           "TINY", "empty_row_buffers", "rate_columns", "rates", "side_buffer", "step_single",
           "step_ssprk"]


# ---------------------------------------------------------------------- cell arithmetic


@intrinsic
def _pow2(typingctx, k):
    """2.0^k for an integer -1022 <= k <= 1023, from its bits (exponent field k + 1023): what
    ldexp does, as two integer operations that vectorize."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        bits = builder.shl(builder.add(args[0], ir.Constant(i64, 1023)), ir.Constant(i64, 52))
        return builder.bitcast(bits, ir.DoubleType())

    return sig, codegen


@njit(error_model="numpy")
def _exp(z):
    """e^z for every double z, branch-free (vectorizes), to round-off (the constants above;
    tests/test_avalanche.py measures it against mpmath). z > EXP_MAX gives e^EXP_MAX (A then
    exceeds a_cap: the checks catch it), z < EXP_MIN e^EXP_MIN (A then flushes to 0); NaN
    gives NaN."""
    z = EXP_MAX if z > EXP_MAX else z
    z = EXP_MIN if z < EXP_MIN else z
    k = math.floor(z * INV_LN2 + 0.5)
    r = (z - k * LN2_HI) - k * LN2_LO
    r2 = r * r
    r4 = r2 * r2
    q0 = 1.0 + r
    q1 = 1.0 / 2.0 + r * (1.0 / 6.0)
    q2 = 1.0 / 24.0 + r * (1.0 / 120.0)
    q3 = 1.0 / 720.0 + r * (1.0 / 5040.0)
    q4 = 1.0 / 40320.0 + r * (1.0 / 362880.0)
    q5 = 1.0 / 3628800.0 + r * (1.0 / 39916800.0)
    q6 = 1.0 / 479001600.0 + r * (1.0 / 6227020800.0)
    p = (q0 + r2 * q1) + r4 * ((q2 + r2 * q3) + r4 * ((q4 + r2 * q5) + r4 * q6))
    return p * _pow2(int(k) if k == k else 0)


@njit(error_model="numpy")
def _lam_b(hm1, hc, hp1, kc):
    """lambda(h, delta) and b(delta) of Eq. (12), delta = delta0 - beta h_x, h_x = (hp1 - hm1)
    kc.slope_scale: the central difference (hm1, hp1 the neighbours' h, scale 1/(2 dx)) or
    the slope over kc.slope_length (hm1, hp1 = h(x -+ ell/2), scale 1/ell; :func:`_sides`)."""
    delta = kc.delta0 - kc.beta * (hp1 - hm1) * kc.slope_scale
    lam = delta - 1.0 - kc.kappa / (hc * hc)
    b = kc.b_slope * (kc.b_root - delta)
    return lam, b


@njit(error_model="numpy")
def _b_only(hm1, hp1, kc):
    """b(delta) of Eq. (12) alone (as in _lam_b)."""
    delta = kc.delta0 - kc.beta * (hp1 - hm1) * kc.slope_scale
    return kc.b_slope * (kc.b_root - delta)


def _local(kc):
    """True for the paper's local slope: kc a KernelConstants, not a LengthSlopeConstants
    (a compile-time constant by the overload below, so that each specialization keeps only its
    own code: a runtime switch, or the local slope read through other arrays, cost 5-15 % per
    step, measured)."""
    return type(kc).__name__ == "KernelConstants"


@overload(_local)
def _local_overload(kc):
    local = kc.instance_class.__name__ == "KernelConstants"
    return lambda kc: local


@njit(error_model="numpy")
def side_buffer(nx, kc):
    """The work row of a slope taken over a length (``_sides``).

    Args:
        nx: cells in x.
        kc: the kernels' constants.

    Returns:
        An empty float64 row, of length 0 for the paper's local slope.
    """
    return np.empty(0 if _local(kc) else 3 * nx + 2 * (kc.slope_k + 1))


@njit(error_model="numpy")
def _sides(hp, buf, nx, kc):
    """For a slope over the length ell = kc.slope_length: buf[:nx] = h(x - ell/2) and
    buf[nx:2 nx] = h(x + ell/2) of each cell of the padded row hp, h linear between cell
    centres (ell/2 = (k + f) dx, k = kc.slope_k, f = kc.slope_f; beyond the row the ghosts of
    _ghosts: inflow the static layer, outflow the last cell, or periodic). Nothing for the
    paper's local slope (the neighbours h_{i-1}, h_{i+1} are read from hp itself)."""
    if _local(kc):
        return
    k, f = kc.slope_k, kc.slope_f
    g = k + 1
    lo, hi, w = buf[:nx], buf[nx:2 * nx], buf[2 * nx:]
    for i in range(nx):
        w[i + g] = hp[i + 2]
    for c in range(g):
        if kc.periodic:
            w[c] = hp[(nx - g + c) % nx + 2]
            w[nx + g + c] = hp[c % nx + 2]
        else:
            w[c] = kc.h_layer
            w[nx + g + c] = hp[nx + 1]
    for i in range(nx):
        j = i + g
        hi[i] = (1.0 - f) * w[j + k] + f * w[j + k + 1]
        lo[i] = (1.0 - f) * w[j - k] + f * w[j - k - 1]


@njit(error_model="numpy")
def _sides_of(hp, sides, i, nx, kc):
    """(h on the uphill side, h on the downhill side) of cell i for the slope in delta."""
    if _local(kc):
        return hp[i + 1], hp[i + 3]
    return sides[i], sides[nx + i]


@njit(error_model="numpy")
def _n_of_a(am1, ac, ap1, ad, au, kc, b):
    """N(A) = lap A + b A^2 - c A^3 (Eq. 12 without the linear term); 5-point Laplacian."""
    lap = (am1 - 2.0 * ac + ap1) * kc.idx2 + (ad - 2.0 * ac + au) * kc.idy2
    return lap + b * ac * ac - kc.cubic * ac * ac * ac


@njit(error_model="numpy")
def _rhs(hp, ap, adn, aup, sides, i, nx, kc):
    """(lambda, N(A), A) of cell i from the padded rows hp, ap (index i + 2 is cell i), the
    unpadded rows below / above (adn, aup) and the slope's sides (:func:`_sides`)."""
    hm, hq = _sides_of(hp, sides, i, nx, kc)
    lam, b = _lam_b(hm, hp[i + 2], hq, kc)
    ac = ap[i + 2]
    n = _n_of_a(ap[i + 1], ac, ap[i + 3], adn[i], aup[i], kc, b)
    return lam, n, ac


@njit(error_model="numpy")
def _check(a_new, h_new, scale, a_cap):
    """Scalar reference of the checks: (A, code) with round-off negatives clamped and
    A < TINY flushed; used to find the first bad cell of a flagged row."""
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


# ---------------------------------------------------------------------- row passes


@njit(error_model="numpy")
def _ghosts(row, nx, periodic, ghost_lo):
    """Fill the two x ghost cells at each end of a padded row (cell i at index i + 2)."""
    if periodic:
        row[0] = row[nx]
        row[1] = row[nx + 1]
        row[nx + 2] = row[2]
        row[nx + 3] = row[3]
    else:
        row[0] = ghost_lo
        row[1] = ghost_lo
        row[nx + 2] = row[nx + 1]
        row[nx + 3] = row[nx + 1]


@njit(error_model="numpy")
def _pad(src, dst, nx, periodic, ghost_lo):
    for i in range(nx):
        dst[i + 2] = src[i]
    _ghosts(dst, nx, periodic, ghost_lo)


@njit(error_model="numpy")
def _fluxes(hp, ap, flux, nx, kc):
    """flux[f] = J at the left face of cell f (f = 0..nx), J = alpha h_L^3 (A_{f-1} + A_f)/2,
    h_L = h_{f-1} (+ 1/2 minmod(h_{f-1} - h_{f-2}, h_f - h_{f-1}) if kc.muscl)."""
    alpha = kc.alpha
    if kc.muscl:
        for f in range(nx + 1):
            hu = hp[f + 1]  # the upwind cell f - 1
            dl = hu - hp[f]
            dr = hp[f + 2] - hu
            m = dl if abs(dl) < abs(dr) else dr
            m = 0.0 if dl * dr <= 0.0 else m
            hl = hu + 0.5 * m
            flux[f] = alpha * hl * hl * hl * (0.5 * (ap[f + 1] + ap[f + 2]))
    else:
        for f in range(nx + 1):
            hl = hp[f + 1]
            flux[f] = alpha * hl * hl * hl * (0.5 * (ap[f + 1] + ap[f + 2]))


@njit(error_model="numpy")
def _ok(an, hn, scale, a_cap):
    """The cell passes the checks (see _check; False for any NaN; scale >= 0, so A >= 0
    passes)."""
    return (an >= -ROUND * scale) & (an <= a_cap) & (hn > 0.0) & (hn < math.inf)


@njit(error_model="numpy")
def _cells_stage(hp, ap, adn, aup, sides, flux, p_in, l0_in, first, p_out, l0_out, araw, aout,
                 hout, nx, kc, tau, tau_dx):
    """An Euler stage of length tau on a row: A' raw into araw and flushed into aout[i + 2],
    h' = h - tau/dx (J+ - J-) into hout[i + 2]. Lawson: A' = E (A + tau N(A)), E = e^{tau
    lam}, the running integrating factor p_out = E (``first``) or p_in E and l0_out = lambda of
    the first stage (lam or l0_in); kc.explicit: A' = A + tau (lam A + N), p_out and l0_out
    untouched. Returns the count of bad cells."""
    a_cap = kc.a_cap
    nbad = 0
    if kc.explicit:
        for i in range(nx):
            lam, n, ac = _rhs(hp, ap, adn, aup, sides, i, nx, kc)
            an = ac + tau * (lam * ac + n)
            hn = hp[i + 2] - tau_dx * (flux[i + 1] - flux[i])
            araw[i] = an
            aout[i + 2] = an if an >= TINY else 0.0
            hout[i + 2] = hn
            nbad += not _ok(an, hn, ac, a_cap)
    else:
        for i in range(nx):
            lam, n, ac = _rhs(hp, ap, adn, aup, sides, i, nx, kc)
            e = _exp(tau * lam)
            p_out[i] = e if first else p_in[i] * e
            l0_out[i] = lam if first else l0_in[i]
            an = e * (ac + tau * n)
            hn = hp[i + 2] - tau_dx * (flux[i + 1] - flux[i])
            araw[i] = an
            aout[i + 2] = an if an >= TINY else 0.0
            hout[i + 2] = hn
            nbad += not _ok(an, hn, ac, a_cap)
    return nbad


@njit(error_model="numpy")
def _cells_final(hp, ap, adn, aup, sides, flux, p_in, l0_in, a_old, h_old, araw, aout, hout,
                 nx, kc, tau, tau_dx, w0, w1):
    """The last stage of IF-SSPRK(s,2) on a row; hp, ap the padded rows of stage s - 1 (A',
    h'), p_in its integrating factor P, l0_in lambda of the first stage, a_old, h_old the row of
    the old state: A_new = e^{z} (w0 P A0 + w1 (A' + tau N(A'))), z = tau (lam' - lam0) / 2, and
    h_new = w0 h0 + w1 (h' - tau/dx (J+ - J-)), w0 = 1/s, w1 = (s-1)/s, evaluated as
    h' + w0 (h0 - h') - w1 tau/dx (J+ - J-): w0 + w1 = 1 only up to rounding for s = 3, 5, and
    in the plain form that rounding would scale the mass by 1 + O(eps) every step (a drift of
    6e-14 in 1500 steps, measured), in this one the sum of h changes only by flux
    differences. Returns the count of bad cells."""
    a_cap = kc.a_cap
    nbad = 0
    for i in range(nx):
        lam, n, ac = _rhs(hp, ap, adn, aup, sides, i, nx, kc)
        ao = a_old[i]
        an = _exp(0.5 * tau * (lam - l0_in[i])) * (w0 * p_in[i] * ao + w1 * (ac + tau * n))
        hc = hp[i + 2]
        hn = hc + w0 * (h_old[i] - hc) - w1 * (tau_dx * (flux[i + 1] - flux[i]))
        araw[i] = an
        aout[i + 2] = an if an >= TINY else 0.0
        hout[i + 2] = hn
        nbad += not _ok(an, hn, ac if ac > ao else ao, a_cap)
    return nbad


@njit(error_model="numpy")
def _first_bad(araw, hout, scale_a, scale_b, nx, a_cap, row_bad, j):
    """Scalar re-scan of a flagged row: (code, column) of its first bad cell."""
    for i in range(nx):
        scale = max(scale_a[i + 2], scale_b[i])
        code = _check(araw[i], hout[i + 2], scale, a_cap)[1]
        if code != OK:
            row_bad[j, 0] = code
            row_bad[j, 1] = i
            return


@njit(error_model="numpy")
def _rates_row(ap, hp, sides, rbuf, sbuf, nx, kc):
    """Step-limit data of each cell of a padded row (state after a step): the reaction-
    diffusion rate 2/dx^2 + 2/dy^2 + max(0, c A^2 - b A) (kc.explicit: - lambda inside the
    max) and the advection speed 3 alpha h^2 max(A_{i-1}, A_i, A_{i+1}); cells where A and both
    x neighbours are 0 contribute (diff, 0). sides: a side_buffer."""
    _sides(hp, sides, nx, kc)
    diff, alpha, c = kc.diffusion_rate, kc.alpha, kc.cubic
    if kc.explicit:
        for i in range(nx):
            am1, ac, ap1 = ap[i + 1], ap[i + 2], ap[i + 3]
            hc = hp[i + 2]
            hm, hq = _sides_of(hp, sides, i, nx, kc)
            lam, b = _lam_b(hm, hc, hq, kc)
            zero = (ac == 0.0) & (am1 == 0.0) & (ap1 == 0.0)
            r = diff + max(0.0, c * ac * ac - b * ac - lam)
            s = 3.0 * alpha * hc * hc * max(ac, max(am1, ap1))
            rbuf[i] = diff if zero else r
            sbuf[i] = 0.0 if zero else s
    else:
        for i in range(nx):
            am1, ac, ap1 = ap[i + 1], ap[i + 2], ap[i + 3]
            hc = hp[i + 2]
            hm, hq = _sides_of(hp, sides, i, nx, kc)
            b = _b_only(hm, hq, kc)
            zero = (ac == 0.0) & (am1 == 0.0) & (ap1 == 0.0)
            r = diff + max(0.0, c * ac * ac - b * ac)
            s = 3.0 * alpha * hc * hc * max(ac, max(am1, ap1))
            rbuf[i] = diff if zero else r
            sbuf[i] = 0.0 if zero else s


@njit(error_model="numpy")
def _row_max(buf, ibuf, nx):
    """max of buf (values >= +0 or NaN; NaN wins) by the integer order of the bit patterns
    (ibuf = buf.view(int64)): a vectorizable integer reduction, exact."""
    m = ibuf[0]
    nnan = 0
    for i in range(nx):
        v = ibuf[i]
        m = v if v > m else m
        nnan += buf[i] != buf[i]
    if nnan > 0:
        return math.nan
    ibuf[nx] = m  # spare slot, read back as float
    return buf[nx]


@njit(error_model="numpy")
def _rates_out(ap, hp, sides, rbuf, sbuf, ribuf, sibuf, nx, kc, rates_out, j):
    if rates_out.shape[0] == 0:
        return
    _rates_row(ap, hp, sides, rbuf, sbuf, nx, kc)
    rates_out[j, 0] = _row_max(rbuf, ribuf, nx)
    rates_out[j, 1] = _row_max(sbuf, sibuf, nx)


@njit(error_model="numpy", forceinline=True)
def _stage_row(hp, ap, adn, aup, p_in, l0_in, first, p_out, l0_out, a_out, h_out, jj, nx, kc,
               tau, tau_dx, flux, araw, sides, zeros, row_bad, row_flux, own):
    """An Euler stage (_cells_stage) of row jj from its padded rows hp, ap and the unpadded
    A rows below / above (adn, aup) into the padded rows a_out, h_out (ghosts filled);
    flags and boundary fluxes into row_bad[jj], row_flux[jj] only if ``own`` (the block
    owns the row)."""
    periodic, h_layer, a_cap = kc.periodic, kc.h_layer, kc.a_cap
    _sides(hp, sides, nx, kc)
    _fluxes(hp, ap, flux, nx, kc)
    nbad = _cells_stage(hp, ap, adn, aup, sides, flux, p_in, l0_in, first, p_out, l0_out, araw,
                        a_out, h_out, nx, kc, tau, tau_dx)
    _ghosts(a_out, nx, periodic, 0.0)
    _ghosts(h_out, nx, periodic, h_layer)
    if own:
        row_bad[jj, 0] = OK
        row_bad[jj, 1] = -1
        if nbad > 0:
            _first_bad(araw, h_out, ap, zeros, nx, a_cap, row_bad, jj)
        row_flux[jj, 0] = flux[0]
        row_flux[jj, 1] = flux[nx]


# ---------------------------------------------------------------------- kernels


@njit(parallel=True, cache=True, error_model="numpy")
def step_single(a_old, h_old, a_new, h_new, dt, kc, row_bad, row_flux, rates_out, nblocks):
    """One single-stage step (a_old, h_old) -> (a_new, h_new).

    Lawson-Euler ``A1 = e^(dt lam0) (A0 + dt N(A0))`` or, with ``kc.explicit``, forward
    Euler ``A1 = A0 + dt (lam0 A0 + N(A0))``; ``h1 = h0 - dt/dx (J+ - J-)``.

    Args:
        a_old: A of the old state, (ny, nx).
        h_old: h of the old state, (ny, nx).
        a_new: A of the new state, written.
        h_new: h of the new state, written.
        dt: the step.
        kc: the kernels' constants.
        row_bad: (ny, 2) int64, written: (code, column) of the first bad cell of each row.
        row_flux: (ny, 2), written: (J at x = 0, J at x = Lx) of each row.
        rates_out: (ny, 2), written: (max rate, max speed) of each row of the new state,
            for the next step's limit; shape (0, 2) skips it.
        nblocks: blocks of rows run in parallel.
    """
    ny, nx = a_old.shape
    dt_dx = dt / kc.dx
    for blk in prange(nblocks):
        r0, r1 = blk * ny // nblocks, (blk + 1) * ny // nblocks
        hp, ap = np.empty(nx + 4), np.empty(nx + 4)
        a_out, h_out = np.empty(nx + 4), np.empty(nx + 4)
        flux, araw, sides = np.empty(nx + 1), np.empty(nx), side_buffer(nx, kc)
        pbuf, lbuf = np.empty(nx), np.empty(nx)
        zeros = np.zeros(nx)
        rbuf, sbuf = np.empty(nx + 1), np.empty(nx + 1)
        ribuf, sibuf = rbuf.view(np.int64), sbuf.view(np.int64)
        for j in range(r0, r1):
            _pad(h_old[j], hp, nx, kc.periodic, kc.h_layer)
            _pad(a_old[j], ap, nx, kc.periodic, 0.0)
            _stage_row(hp, ap, a_old[(j - 1) % ny], a_old[(j + 1) % ny], zeros, zeros, True,
                       pbuf, lbuf, a_out, h_out, j, nx, kc, dt, dt_dx, flux, araw, sides,
                       zeros, row_bad, row_flux, True)
            for i in range(nx):
                a_new[j, i] = a_out[i + 2]
                h_new[j, i] = h_out[i + 2]
            _rates_out(a_out, h_out, sides, rbuf, sbuf, ribuf, sibuf, nx, kc, rates_out, j)


@njit(error_model="numpy")
def _slot(j):
    """Ring slot (0, 1, 2) of row j (j may be negative: halo rows of the first block)."""
    return ((j % 3) + 3) % 3


@njit(parallel=True, cache=True, error_model="numpy")
def step_ssprk(a_old, h_old, a_new, h_new, dt, stages, kc, row_bad, row_flux, rates_out,
               nblocks):
    """One integrating-factor SSPRK(s,2) step (a_old, h_old) -> (a_new, h_new).

    s - 1 Lawson-Euler stages of length ``tau = dt / (s - 1)`` and the final combination,
    pipelined by rows; ``kc.explicit`` must be False.

    Args:
        a_old: A of the old state, (ny, nx).
        h_old: h of the old state, (ny, nx).
        a_new: A of the new state, written.
        h_new: h of the new state, written.
        dt: the step.
        stages: s >= 2.
        kc: the kernels' constants.
        row_bad: (s, ny, 2) int64, written: stage m (1..s) reports the first bad cell of
            each row into ``row_bad[m - 1]``, as in :func:`step_single`.
        row_flux: (s, ny, 2), written: the boundary fluxes of each stage, likewise.
        rates_out: as in :func:`step_single`.
        nblocks: blocks of rows run in parallel.

    Raises:
        ValueError: ``kc.explicit`` or ``stages < 2``.
    """
    if kc.explicit:
        raise ValueError("step_ssprk has Lawson stages only: kc.explicit must be False")
    if stages < 2:
        raise ValueError("step_ssprk needs stages >= 2")
    s = stages
    ny, nx = a_old.shape
    tau = dt / (s - 1)
    tau_dx = tau / kc.dx
    w0, w1 = 1.0 / s, (s - 1.0) / s
    periodic, h_layer, a_cap = kc.periodic, kc.h_layer, kc.a_cap
    for blk in prange(nblocks):
        r0, r1 = blk * ny // nblocks, (blk + 1) * ny // nblocks
        # rings of three padded rows per stage (stage 0: the old state) and, per row, the
        # running integrating factor P and lambda of the first stage
        ra, rh = np.empty((s, 3, nx + 4)), np.empty((s, 3, nx + 4))
        rp, rl = np.ones((s, 3, nx)), np.zeros((s, 3, nx))
        flux, araw, sides = np.empty(nx + 1), np.empty(nx), side_buffer(nx, kc)
        zeros = np.zeros(nx)
        a_out, h_out = np.empty(nx + 4), np.empty(nx + 4)
        rbuf, sbuf = np.empty(nx + 1), np.empty(nx + 1)
        ribuf, sibuf = rbuf.view(np.int64), sbuf.view(np.int64)
        for k in range(r0 - s - 1, r1 + s - 1):
            # stage 0 (the old state): row k + 1; then stage m on row k + 1 - m
            q = _slot(k + 1)
            kq = (k + 1) % ny
            _pad(h_old[kq], rh[0, q], nx, periodic, h_layer)
            _pad(a_old[kq], ra[0, q], nx, periodic, 0.0)
            for m in range(1, s):
                j = k + 1 - m
                if j < r0 - (s - m) or j >= r1 + (s - m):
                    continue
                sj, sm, sp = _slot(j), _slot(j - 1), _slot(j + 1)
                _stage_row(rh[m - 1, sj], ra[m - 1, sj], ra[m - 1, sm, 2:nx + 2],
                           ra[m - 1, sp, 2:nx + 2], rp[m - 1, sj], rl[m - 1, sj], m == 1,
                           rp[m, sj], rl[m, sj], ra[m, sj], rh[m, sj], j % ny, nx, kc, tau,
                           tau_dx, flux, araw, sides, zeros, row_bad[m - 1],
                           row_flux[m - 1], r0 <= j < r1)
            # the final stage on row k + 1 - s
            j = k + 1 - s
            if j < r0 or j >= r1:
                continue
            jj = j % ny
            sj, sm, sp = _slot(j), _slot(j - 1), _slot(j + 1)
            hp, ap = rh[s - 1, sj], ra[s - 1, sj]
            adn, aup = ra[s - 1, sm, 2:nx + 2], ra[s - 1, sp, 2:nx + 2]
            p_in, l0_in = rp[s - 1, sj], rl[s - 1, sj]
            _sides(hp, sides, nx, kc)
            _fluxes(hp, ap, flux, nx, kc)
            nbad = _cells_final(hp, ap, adn, aup, sides, flux, p_in, l0_in, a_old[jj],
                                h_old[jj], araw, a_out, h_out, nx, kc, tau, tau_dx, w0, w1)
            fb, ff = row_bad[s - 1], row_flux[s - 1]
            fb[jj, 0] = OK
            fb[jj, 1] = -1
            if nbad > 0:
                _first_bad(araw, h_out, ap, a_old[jj], nx, a_cap, fb, jj)
            ff[jj, 0] = flux[0]
            ff[jj, 1] = flux[nx]
            _ghosts(a_out, nx, periodic, 0.0)
            _ghosts(h_out, nx, periodic, h_layer)
            for i in range(nx):
                a_new[jj, i] = a_out[i + 2]
                h_new[jj, i] = h_out[i + 2]
            _rates_out(a_out, h_out, sides, rbuf, sbuf, ribuf, sibuf, nx, kc, rates_out, jj)


@njit(parallel=True, cache=True, error_model="numpy")
def rates(a, h, kc, rates_out, nblocks):
    """Per-row step-limit data of an arbitrary state, one read-only pass.

    The same data the step kernels leave for their new state.

    Args:
        a: A, (ny, nx).
        h: h, (ny, nx).
        kc: the kernels' constants.
        rates_out: (ny, 2), written: (max reaction-diffusion rate, max advection speed) of
            each row.
        nblocks: blocks of rows run in parallel.
    """
    ny, nx = a.shape
    for blk in prange(nblocks):
        r0, r1 = blk * ny // nblocks, (blk + 1) * ny // nblocks
        hp, ap = np.empty(nx + 4), np.empty(nx + 4)
        rbuf, sbuf = np.empty(nx + 1), np.empty(nx + 1)
        ribuf, sibuf = rbuf.view(np.int64), sbuf.view(np.int64)
        sides = side_buffer(nx, kc)
        for j in range(r0, r1):
            _pad(h[j], hp, nx, kc.periodic, kc.h_layer)
            _pad(a[j], ap, nx, kc.periodic, 0.0)
            _rates_out(ap, hp, sides, rbuf, sbuf, ribuf, sibuf, nx, kc, rates_out, j)


@njit(cache=True, error_model="numpy")
def rate_columns(a, h, j, kc):
    """Where in row ``j`` the step-limit data peak (for the places of ``DtLimits``).

    Args:
        a: A, (ny, nx).
        h: h, (ny, nx).
        j: the row.
        kc: the kernels' constants.

    Returns:
        (column of the largest rate, column of the largest speed), the first column winning
        ties and column 0 where no cell exceeds the floor.
    """
    nx = a.shape[1]
    hp, ap = np.empty(nx + 4), np.empty(nx + 4)
    rbuf, sbuf = np.empty(nx + 1), np.empty(nx + 1)
    _pad(h[j], hp, nx, kc.periodic, kc.h_layer)
    _pad(a[j], ap, nx, kc.periodic, 0.0)
    _rates_row(ap, hp, side_buffer(nx, kc), rbuf, sbuf, nx, kc)
    rmax, imax_r, smax, imax_s = kc.diffusion_rate, 0, 0.0, 0
    for i in range(nx):
        if rbuf[i] > rmax:
            rmax, imax_r = rbuf[i], i
        if sbuf[i] > smax:
            smax, imax_s = sbuf[i], i
    return imax_r, imax_s


def empty_row_buffers(ny: int, stages: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Allocate the per-row buffers of the step kernels.

    Args:
        ny: rows.
        stages: stages of the scheme.

    Returns:
        (bad flags, boundary fluxes, rate maxima): the first two (ny, 2) for one stage,
        else (stages, ny, 2); the rate maxima (ny, 2).
    """
    shape = (ny, 2) if stages == 1 else (stages, ny, 2)
    return (np.zeros(shape, dtype=np.int64), np.zeros(shape), np.zeros((ny, 2)))
