"""The compiled step loop of the native Radau IIA (numba; the Python handle and the records
are in :mod:`tetherdyn.numerics.radau`).

Radau IIA of order 5 (Hairer & Wanner, Solving ODEs II, IV.8; the constants, collocation
Newton iteration, error estimate and dense output are those of RADAU5 and of SciPy's
``Radau``), specialised to the model's structure:

* y = [q, q'], dy/dt = [q', a(t, q, q')]: the Jacobian is [[0, I], [A_q, A_v]], so every
  linear system (s I - J) x = b of the method (s = mu / h, real or complex) reduces to one
  of the size of q, (s^2 I - s A_v - A_q) x1 = b2 + (s I - A_v) b1, x2 = s x1 - b1;
* A_q, A_v are bands (nodes couple to neighbours), from the analytic
  :func:`tetherdyn.numerics.jacobian.acceleration_jacobian_analytic`, factorised by the banded
  LU of :mod:`tetherdyn.numerics.banded`: O(N) per step, no allocation in the step loop;
* the whole step loop, the sampling at the output times
  (:func:`tetherdyn.numerics.samples.record_sample`) and the state checks run in compiled
  code; Python is entered only at segment boundaries and every chunk of work.

The kernels take the named records of :mod:`tetherdyn.numerics.radau`: ``p``
(``RadauParams``), ``st`` (``RadauState``: what carries the integrator from one step to the
next), ``wk`` (``RadauWork``: scratch), ``rec`` (:class:`tetherdyn.numerics.samples.Recording`)
and the model's kernel record ``args``.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from tetherdyn.model.extensible import evaluate
from tetherdyn.numerics.banded import band_lu_factor, band_lu_solve
from tetherdyn.numerics.jacobian import acceleration_jacobian_analytic
from tetherdyn.numerics.samples import record_sample

_S6 = 6.0 ** 0.5
RADAU_C = np.array([(4.0 - _S6) / 10.0, (4.0 + _S6) / 10.0, 1.0])
RADAU_E = np.array([-13.0 - 7.0 * _S6, -13.0 + 7.0 * _S6, -1.0]) / 3.0
RADAU_MU_REAL = 3.0 + 3.0 ** (2.0 / 3.0) - 3.0 ** (1.0 / 3.0)
RADAU_MU_COMPLEX = complex(3.0 + 0.5 * (3.0 ** (1.0 / 3.0) - 3.0 ** (2.0 / 3.0)),
                           -0.5 * (3.0 ** (5.0 / 6.0) + 3.0 ** (7.0 / 6.0)))
RADAU_T = np.array([
    [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
    [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
    [1.0, 1.0, 0.0]])
RADAU_TI = np.array([
    [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
    [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
    [0.50287263494578682, -2.57192694985560522, 0.59603920482822492]])
RADAU_P = np.array([
    [13.0 / 3.0 + 7.0 * _S6 / 3.0, -23.0 / 3.0 - 22.0 * _S6 / 3.0, 10.0 / 3.0 + 5.0 * _S6],
    [13.0 / 3.0 - 7.0 * _S6 / 3.0, -23.0 / 3.0 + 22.0 * _S6 / 3.0, 10.0 / 3.0 - 5.0 * _S6],
    [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0]])
NEWTON_MAXITER = 7  # collocation Newton iterations per attempt (RADAU5's NIT)
# Newton contraction above which the Jacobian is renewed: RADAU5's THET, raised from its default
# 1e-3 as its manual advises when a Jacobian costs many evaluations (ours ~13): the chain at
# rtol 1e-11 takes 4.6x fewer Jacobians and 4x fewer LUs for 7 % more steps.
JACOBIAN_RATE = 1e-2
THETA_GROW = 0.15  # Newton contraction the step is grown to at most (about h^3: stiff elements turning)
KEEP_STEP_LOW = 1.0  # keep h (and the LU) when the proposed change is within [this, 1.2]

# indices into the float state ``sf`` and the integer state ``si`` of the native integrator
SF_T, SF_H, SF_H_ACC, SF_ERR_ACC, SF_T_OLD, SF_H_LU, SF_FACCON, SF_THETA, SF_T_FAIL = range(9)
N_SF = 9
(SI_HAVE_DENSE, SI_JAC_CURRENT, SI_LU_VALID, SI_NFEV, SI_NJEV, SI_NLU, SI_STEPS, SI_REJECTED,
 SI_NEWTON_FAILS, SI_SAMPLE, SI_ACCEPTED, SI_FIRST, SI_FAIL_ELEMENT) = range(13)
N_SI = 13
NATIVE_DONE, NATIVE_CHUNK_END = 0, 1
NATIVE_STEP_TOO_SMALL, NATIVE_NOT_FINITE, NATIVE_STRAIN, NATIVE_COLLAPSE = -1, -2, -3, -4


@njit(cache=True)
def _rms(x, scale):
    acc = 0.0
    for a in range(x.shape[0]):
        e = x[a] / scale[a]
        acc += e * e
    return math.sqrt(acc / max(x.shape[0], 1))


@njit(cache=True)
def _factor_shifted(s, jac_q, jac_v, kb, lu, piv):
    """LU of s^2 I - s A_v - A_q (band half-width kb) into ``lu`` (n, 3 kb + 1)."""
    n = jac_q.shape[0]
    width = lu.shape[1]
    for i in range(n):
        for o in range(width):
            lu[i, o] = 0.0
        for j in range(max(0, i - kb), min(n, i + kb + 1)):
            o = j - i + kb
            val = -s * jac_v[i, o] - jac_q[i, o]
            if j == i:
                val += s * s
            lu[i, o] = val
    return band_lu_factor(lu, kb, kb, piv)


@njit(cache=True)
def _solve_shifted(lu, piv, kb, s, jac_v, b, x1, out):
    """x = (s I - J)^-1 b for J = [[0, I], [A_q, A_v]] with the factors of :func:`_factor_shifted`."""
    n = x1.shape[0]
    for i in range(n):
        acc = b[n + i] + s * b[i]
        for j in range(max(0, i - kb), min(n, i + kb + 1)):
            acc -= jac_v[i, j - i + kb] * b[j]
        x1[i] = acc
    band_lu_solve(lu, kb, kb, piv, x1)
    for i in range(n):
        out[i] = x1[i]
        out[n + i] = s * x1[i] - b[i]


@njit(cache=True)
def _collocation(t, h, faccon, args, p, st, wk):
    """Simplified Newton iteration on the collocation system, in the transformed variables
    W = T^-1 Z (RADAU5): one real and one complex linear system per iteration.

    Returns (converged, iterations, theta, faccon, dyth): ``theta`` the contraction rate
    (-1 if fewer than two iterations), ``dyth`` the predicted distance from convergence at
    the last allowed iteration (for the step reduction after a divergence).
    """
    y, si, jac_v = st.y, st.si, st.jac_v
    tol, kb, scale = p.tol, p.kb, wk.scale
    lur, pivr, luc, pivc = wk.lur, wk.pivr, wk.luc, wk.pivc
    Z0, Z, W, F, dW, ytmp = wk.Z0, wk.Z, wk.W, wk.F, wk.dW, wk.ytmp
    breal, bcplx, outr, outc, x1r, x1c = wk.breal, wk.bcplx, wk.outr, wk.outc, wk.x1r, wk.x1c
    m = y.shape[0]
    mr = RADAU_MU_REAL / h
    mc = RADAU_MU_COMPLEX / h
    for i in range(3):
        for a in range(m):
            W[i, a] = RADAU_TI[i, 0] * Z0[0, a] + RADAU_TI[i, 1] * Z0[1, a] + RADAU_TI[i, 2] * Z0[2, a]
            Z[i, a] = Z0[i, a]
    tr0, tr1, tr2 = RADAU_TI[0, 0], RADAU_TI[0, 1], RADAU_TI[0, 2]
    tc0 = complex(RADAU_TI[1, 0], RADAU_TI[2, 0])
    tc1 = complex(RADAU_TI[1, 1], RADAU_TI[2, 1])
    tc2 = complex(RADAU_TI[1, 2], RADAU_TI[2, 2])
    dyno_old = 1.0
    theta = -1.0
    thq_old = 1.0
    for k in range(NEWTON_MAXITER):
        for i in range(3):
            for a in range(m):
                ytmp[a] = y[a] + Z[i, a]
            evaluate(t + RADAU_C[i] * h, ytmp, args, F[i])
        si[SI_NFEV] += 3
        for i in range(3):
            for a in range(m):
                if not math.isfinite(F[i, a]):
                    return False, k + 1, theta, faccon, 1e10
        for a in range(m):
            f0, f1, f2 = F[0, a], F[1, a], F[2, a]
            breal[a] = tr0 * f0 + tr1 * f1 + tr2 * f2 - mr * W[0, a]
            bcplx[a] = tc0 * f0 + tc1 * f1 + tc2 * f2 - mc * complex(W[1, a], W[2, a])
        _solve_shifted(lur, pivr, kb, mr, jac_v, breal, x1r, outr)
        _solve_shifted(luc, pivc, kb, mc, jac_v, bcplx, x1c, outc)
        acc = 0.0
        for a in range(m):
            d0 = outr[a]
            d1 = outc[a].real
            d2 = outc[a].imag
            dW[0, a] = d0
            dW[1, a] = d1
            dW[2, a] = d2
            sa = scale[a]
            acc += (d0 / sa) ** 2 + (d1 / sa) ** 2 + (d2 / sa) ** 2
        dyno = math.sqrt(acc / (3 * m))
        if k >= 1:
            thq = dyno / dyno_old
            theta = thq if k == 1 else math.sqrt(thq * thq_old)
            thq_old = thq
            if theta < 0.99:
                faccon = theta / (1.0 - theta)
                dyth = faccon * dyno * theta ** (NEWTON_MAXITER - 1 - k) / tol
                if dyth >= 1.0:
                    return False, k + 1, theta, faccon, dyth
            else:
                return False, k + 1, theta, faccon, 1e10
        dyno_old = max(dyno, 1e-300)
        for i in range(3):
            for a in range(m):
                W[i, a] += dW[i, a]
        for i in range(3):
            for a in range(m):
                Z[i, a] = RADAU_T[i, 0] * W[0, a] + RADAU_T[i, 1] * W[1, a] + RADAU_T[i, 2] * W[2, a]
        if faccon * dyno <= tol:
            return True, k + 1, theta, faccon, 0.0
    return False, NEWTON_MAXITER, theta, faccon, 1e10


@njit(cache=True)
def _dense(t, t_old, h_old, y_old, Q, out):
    x = (t - t_old) / h_old
    x2 = x * x
    x3 = x2 * x
    for a in range(out.shape[0]):
        out[a] = y_old[a] + Q[a, 0] * x + Q[a, 1] * x2 + Q[a, 2] * x3


@njit(cache=True)
def initial_step(t0, t_bound, max_step, args, p, st, wk):
    """First step [s] (SciPy's ``select_initial_step`` for an error estimate of order 3)."""
    rtol, atol, y, f, si = p.rtol, p.atol, st.y, st.f, st.si
    ytmp, ftmp = wk.ytmp, wk.ftmp
    interval = t_bound - t0
    if interval <= 0.0:
        return 0.0
    m = y.shape[0]
    acc0 = 0.0
    acc1 = 0.0
    for a in range(m):
        sc = atol[a] + abs(y[a]) * rtol
        acc0 += (y[a] / sc) ** 2
        acc1 += (f[a] / sc) ** 2
    d0 = math.sqrt(acc0 / m)
    d1 = math.sqrt(acc1 / m)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for a in range(m):
        ytmp[a] = y[a] + h0 * f[a]
    evaluate(t0 + h0, ytmp, args, ftmp)
    si[SI_NFEV] += 1
    acc2 = 0.0
    for a in range(m):
        sc = atol[a] + abs(y[a]) * rtol
        acc2 += ((ftmp[a] - f[a]) / sc) ** 2
    d2 = math.sqrt(acc2 / m) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.25
    return min(100.0 * h0, h1, interval, max_step)


@njit(cache=True)
def advance(args, p, st, wk, rec, max_step, t_stop, max_work):
    """Integrate from sf[SF_T] towards ``t_stop`` (landing on it exactly), for about
    ``max_work`` right-hand-side evaluations (a recorded sample counts as one). Samples at
    ``sample_t[si[SI_SAMPLE]:]`` up to the last accepted step are recorded from its dense
    output (a chunk may end between them: the next call records the rest first). Returns
    NATIVE_DONE (t_stop reached), NATIVE_CHUNK_END, or a failure code (state in ``y_new``
    at sf[SF_T_FAIL])."""
    dof, reach, kb, l0, rtol, atol = p.dof, p.reach, p.kb, p.l0, p.rtol, p.atol
    max_ratio, min_ratio, jac_rate, theta_grow, keep_low = (p.max_ratio, p.min_ratio, p.jac_rate,
                                                            p.theta_grow, p.keep_low)
    sf, si, y, f, y_old, Q, jac_q, jac_v = st
    y_new, scale, err, ytmp, ftmp, outr, breal, x1r = (wk.y_new, wk.scale, wk.err, wk.ytmp,
                                                       wk.ftmp, wk.outr, wk.breal, wk.x1r)
    Z0, Z, lur, pivr, luc, pivc, jwork = wk.Z0, wk.Z, wk.lur, wk.pivr, wk.luc, wk.pivc, wk.jac
    sample_t = rec.sample_t
    m = y.shape[0]
    n_el = l0.shape[0]
    length = args.work.length
    nfev0 = si[SI_NFEV]
    recorded = 0
    while True:
        t = sf[SF_T]
        k = si[SI_SAMPLE]
        while k < sample_t.shape[0] and sample_t[k] <= t:
            if si[SI_NFEV] - nfev0 + recorded >= max_work:
                return NATIVE_CHUNK_END
            ts = sample_t[k]
            if ts >= t:
                for a in range(m):
                    ytmp[a] = y[a]
            else:
                _dense(ts, sf[SF_T_OLD], t - sf[SF_T_OLD], y_old, Q, ytmp)
            record_sample(ts, ytmp, args, outr, rec, k)
            k += 1
            recorded += 1
            si[SI_SAMPLE] = k
        if t >= t_stop:
            return NATIVE_DONE
        if si[SI_NFEV] - nfev0 + recorded >= max_work:
            return NATIVE_CHUNK_END
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        h_abs = sf[SF_H]
        if not h_abs > 0.0:  # NaN (a non-finite derivative at the start) or collapsed
            sf[SF_T_FAIL] = t
            for a in range(m):
                y_new[a] = y[a]
            return NATIVE_NOT_FINITE
        h_abs = min(h_abs, max_step)
        if h_abs < min_step:
            h_abs = min_step
        for a in range(m):
            scale[a] = atol[a] + abs(y[a]) * rtol
        faccon = max(sf[SF_FACCON], 2.220446049250313e-16) ** 0.8
        rejected = False
        while True:  # attempts at this step
            if not h_abs >= min_step:  # written so that a NaN step fails too
                sf[SF_T_FAIL] = t
                for a in range(m):
                    y_new[a] = y[a]
                return NATIVE_STEP_TOO_SMALL
            t_new = t + h_abs
            if t_new >= t_stop or t_stop - t_new < 1e-3 * h_abs:
                t_new = t_stop
            h = t_new - t
            if si[SI_HAVE_DENSE] == 1:
                h_old = t - sf[SF_T_OLD]
                for i in range(3):
                    _dense(t + RADAU_C[i] * h, sf[SF_T_OLD], h_old, y_old, Q, ytmp)
                    for a in range(m):
                        Z0[i, a] = ytmp[a] - y[a]
            else:
                for i in range(3):
                    for a in range(m):
                        Z0[i, a] = 0.0
            converged = False
            dyth = 0.0
            n_iter = 0
            theta = -1.0
            singular = False
            while True:
                if si[SI_LU_VALID] == 0 or sf[SF_H_LU] != h:
                    if (_factor_shifted(RADAU_MU_REAL / h, jac_q, jac_v, kb, lur, pivr) != 0
                            or _factor_shifted(RADAU_MU_COMPLEX / h, jac_q, jac_v, kb, luc, pivc) != 0):
                        singular = True
                        si[SI_LU_VALID] = 0
                        break
                    si[SI_NLU] += 1
                    si[SI_LU_VALID] = 1
                    sf[SF_H_LU] = h
                converged, n_iter, theta, faccon, dyth = _collocation(t, h, faccon, args, p, st,
                                                                      wk)
                if converged or si[SI_JAC_CURRENT] == 1:
                    break
                si[SI_NFEV] += acceleration_jacobian_analytic(t, y, args, dof, reach, kb, jwork)
                si[SI_NJEV] += 1
                si[SI_JAC_CURRENT] = 1
                si[SI_LU_VALID] = 0
            if not converged:
                si[SI_NEWTON_FAILS] += 1
                if singular or dyth <= 0.0 or dyth >= 1e9:
                    h_abs *= 0.5
                else:
                    q = max(1e-4, min(20.0, dyth))
                    h_abs *= 0.8 * q ** (-1.0 / (4.0 + NEWTON_MAXITER - 1 - n_iter))
                rejected = True
                faccon = 1.0
                continue
            # error estimate: (mu_real/h I - J)^-1 (f + sum_i e_i Z_i / h)
            for a in range(m):
                ze = (RADAU_E[0] * Z[0, a] + RADAU_E[1] * Z[1, a] + RADAU_E[2] * Z[2, a]) / h
                ftmp[a] = ze
                breal[a] = f[a] + ze
                y_new[a] = y[a] + Z[2, a]
            _solve_shifted(lur, pivr, kb, RADAU_MU_REAL / h, jac_v, breal, x1r, err)
            for a in range(m):
                scale[a] = atol[a] + max(abs(y[a]), abs(y_new[a])) * rtol
            err_norm = _rms(err, scale)
            if err_norm >= 1.0 and (rejected or si[SI_FIRST] == 1):
                for a in range(m):
                    ytmp[a] = y[a] + err[a]
                evaluate(t, ytmp, args, outr)
                si[SI_NFEV] += 1
                for a in range(m):
                    breal[a] = outr[a] + ftmp[a]
                _solve_shifted(lur, pivr, kb, RADAU_MU_REAL / h, jac_v, breal, x1r, err)
                err_norm = _rms(err, scale)
            if not err_norm < math.inf:  # NaN or inf error estimate: retry with half the step
                h_abs *= 0.5
                rejected = True
                continue
            err_norm = max(err_norm, 1e-10)
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            quot = max(1.0 / 8.0, min(5.0, err_norm ** 0.25 / safety))
            h_new = h / quot
            if err_norm >= 1.0:
                si[SI_REJECTED] += 1
                if si[SI_FIRST] == 1 and si[SI_ACCEPTED] == 0:
                    h_abs = 0.1 * h
                else:
                    h_abs = h_new
                rejected = True
                for a in range(m):
                    scale[a] = atol[a] + abs(y[a]) * rtol
                continue
            break
        # ---- accepted: Gustafsson's predictive controller
        if si[SI_ACCEPTED] >= 1:
            facgus = (sf[SF_H_ACC] / h) * (err_norm * err_norm / sf[SF_ERR_ACC]) ** 0.25 / safety
            facgus = max(1.0 / 8.0, min(5.0, facgus))
            quot = max(quot, facgus)
            h_new = h / quot
        sf[SF_H_ACC] = h
        sf[SF_ERR_ACC] = max(1e-2, err_norm)
        if rejected:
            h_new = min(h_new, h)
        h_new = min(h_new, max_step)
        evaluate(t_new, y_new, args, ftmp)
        si[SI_NFEV] += 1
        # ---- state checks (as _state_ok): finite, no torn or collapsed element
        for a in range(m):
            if not (math.isfinite(y_new[a]) and math.isfinite(ftmp[a])):
                sf[SF_T_FAIL] = t_new
                return NATIVE_NOT_FINITE
        for j in range(n_el):
            ratio = length[j] / l0[j]
            if ratio > max_ratio or ratio < min_ratio:
                sf[SF_T_FAIL] = t_new
                si[SI_FAIL_ELEMENT] = j
                return NATIVE_STRAIN if ratio > max_ratio else NATIVE_COLLAPSE
        # ---- dense output of the step, samples inside it
        for a in range(m):
            Q[a, 0] = Z[0, a] * RADAU_P[0, 0] + Z[1, a] * RADAU_P[1, 0] + Z[2, a] * RADAU_P[2, 0]
            Q[a, 1] = Z[0, a] * RADAU_P[0, 1] + Z[1, a] * RADAU_P[1, 1] + Z[2, a] * RADAU_P[2, 1]
            Q[a, 2] = Z[0, a] * RADAU_P[0, 2] + Z[1, a] * RADAU_P[1, 2] + Z[2, a] * RADAU_P[2, 2]
            y_old[a] = y[a]
            y[a] = y_new[a]
            f[a] = ftmp[a]
        sf[SF_T_OLD] = t
        sf[SF_T] = t_new
        si[SI_HAVE_DENSE] = 1
        si[SI_ACCEPTED] += 1
        si[SI_FIRST] = 0
        si[SI_STEPS] += 1
        # ---- next step: keep h (and the LU) when it would change little
        sf[SF_THETA] = theta
        sf[SF_FACCON] = faccon
        renew_jac = theta > jac_rate
        if theta > 0.0:
            # the contraction grows about as h^3 here (stiff elements turning over the step):
            # do not grow the step beyond the one predicted to contract by theta_grow
            h_new = min(h_new, h * max(0.5, (theta_grow / theta) ** (1.0 / 3.0)))
        qt = h_new / h
        if not renew_jac and keep_low <= qt <= 1.2:
            sf[SF_H] = h
        else:
            sf[SF_H] = h_new
        if renew_jac:
            si[SI_NFEV] += acceleration_jacobian_analytic(t_new, y, args, dof, reach, kb, jwork)
            si[SI_NJEV] += 1
            si[SI_JAC_CURRENT] = 1
            si[SI_LU_VALID] = 0
        else:
            si[SI_JAC_CURRENT] = 0
