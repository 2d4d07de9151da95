"""Compiled core of LWPR: receptive-field storage and the update and prediction loops.

The estimator in :mod:`exogen.models.lwpr` owns the scikit-learn side (validation,
normalisation, passes, pickling); this module owns the numerics, written for numba so
that one update costs about what it costs in C.

Storage. The receptive fields of one output dimension live in a :class:`Fields` tuple of
preallocated arrays whose first axis is the field index (capacity ``K``); ``size[0]`` says
how many are in use. Projection-indexed arrays have ``n_in`` rows (LWPR never uses more
projections than inputs), of which ``n_reg[k]`` are in use. A metric ``M`` is the upper
triangular Cholesky factor of the distance metric, ``D = M'M``; with ``diag_only`` only
the diagonals of ``M``, ``D``, ``alpha``, ``b`` and ``h`` are read or written, and the
distance uses the diagonal ``Ddiag`` alone.

The equations follow Vijayakumar, D'Souza & Schaal (2005) and the reference library's
manual (Klanke & Vijayakumar, ``doc/lwpr_doc.tex``), including its numerical safety
heuristics; see ``docs/lwpr.md`` for the list and for where ours differ.

Growth and pruning are left to Python: :func:`train` stops and reports when it needs a
free slot or when a field must be removed, the caller fixes the arrays and resumes.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

GAUSSIAN = 0
BISQUARE = 1

#: Compiled once to disk. Two options make these kernels about 10x faster than numba's
#: defaults: numpy's error model (x/0 -> inf, no ZeroDivisionError checks; every division
#: below is guarded or safe by construction), and no reference counting (``_nrt=False``,
#: numba's own flag for its allocation-free helpers): with it, every call that receives the
#: 28-array Fields tuple would pay atomic increments and decrements for each array. The
#: price is that no kernel may allocate: callers pass every array, scratch included.
_JIT = {"cache": True, "error_model": "numpy", "_nrt": False}

#: a field is updated by a sample only when its activation exceeds this (library value)
UPDATE_MIN_W = 0.001
#: train() status codes
DONE = 0
NEED_CAPACITY = 1
PRUNE = 2


class Fields(NamedTuple):
    """Receptive fields of one output dimension (first axis: field; see module docstring)."""

    size: np.ndarray  # int64[1]: number of fields in use
    c: np.ndarray  # (K, N) centre
    M: np.ndarray  # (K, N, N) upper-triangular Cholesky factor of D
    D: np.ndarray  # (K, N, N) distance metric (diagonal only with diag_only)
    Ddiag: np.ndarray  # (K, N) diagonal of D, for the cheap distance and the trace
    alpha: np.ndarray  # (K, N, N) learning rates of M
    b: np.ndarray  # (K, N, N) log learning rates (meta learning)
    hm: np.ndarray  # (K, N, N) IDBD memory traces (meta learning)
    mean_x: np.ndarray  # (K, N) weighted mean of the inputs seen
    var_x: np.ndarray  # (K, N) weighted variance of the inputs seen
    beta0: np.ndarray  # (K,) intercept: weighted mean of the outputs seen
    n_reg: np.ndarray  # (K,) int64: projections in use
    trustworthy: np.ndarray  # (K,) bool: has seen more than 2 N (discounted) samples
    beta: np.ndarray  # (K, R) regression coefficients on the projections
    SXresYres: np.ndarray  # (K, R, N) statistics of the projection directions U
    SSs2: np.ndarray  # (K, R) weighted sum of squared projections
    SSYres: np.ndarray  # (K, R) weighted sum of projection x residual target
    SSXres: np.ndarray  # (K, R, N) statistics of the input-reduction directions P
    U: np.ndarray  # (K, R, N) unit projection directions
    P: np.ndarray  # (K, R, N) input-reduction (loading) directions
    H: np.ndarray  # (K, R) memory term of the metric gradient
    r: np.ndarray  # (K, R) memory term of the metric gradient
    sum_w: np.ndarray  # (K, R) discounted sum of activations
    sum_e_cv2: np.ndarray  # (K, R) discounted leave-one-out error per projection stage
    sum_e2: np.ndarray  # (K,) discounted training error (transient multiplier)
    n_data: np.ndarray  # (K, R) discounted number of samples
    lam: np.ndarray  # (K, R) forgetting factor
    SSp: np.ndarray  # (K,) statistics of the confidence bounds


class Params(NamedTuple):
    """Learning parameters shared by every field of a model (see the estimator's docs)."""

    w_gen: float
    w_prune: float
    penalty: float  # already divided by the input dimension, as the library does
    init_lambda: float
    final_lambda: float
    tau_lambda: float
    init_S2: float
    add_threshold: float
    meta_rate: float
    kernel: int
    diag_only: bool
    update_D: bool
    meta: bool
    #: squared distance from which a field is too weakly activated to be updated, to
    #: generate a field from or to be pruned (:func:`negligible_distance`)
    q_negligible: float


class Workspace(NamedTuple):
    """Scratch vectors of one update, allocated once per call of :func:`train`."""

    d: np.ndarray  # (N,) x - c
    xmz: np.ndarray  # (N,) x - mean_x
    z: np.ndarray  # (N,) residual input during projection
    xres: np.ndarray  # (R, N) residual input at each projection stage
    s: np.ndarray  # (R,) projections
    ytarget: np.ndarray  # (R,) residual target at each stage (before it)
    e_cv: np.ndarray  # (R,) residual after each stage, with the parameters before update
    unorm: np.ndarray  # (R,)
    Ps: np.ndarray  # (R,) s / SSs2, zero where the projection lacks data
    Md: np.ndarray  # (N,) M d
    dM: np.ndarray  # (N, N) step of M
    near: np.ndarray  # (K,) int64: the fields within the distance bound, in index order
    q_near: np.ndarray  # (K,) their squared distances


def empty_fields(capacity: int, n_in: int) -> Fields:
    """Storage for ``capacity`` fields of ``n_in`` inputs, none in use."""
    k, n = capacity, n_in
    return Fields(
        size=np.zeros(1, dtype=np.int64),
        c=np.zeros((k, n)),
        M=np.zeros((k, n, n)),
        D=np.zeros((k, n, n)),
        Ddiag=np.zeros((k, n)),
        alpha=np.zeros((k, n, n)),
        b=np.zeros((k, n, n)),
        hm=np.zeros((k, n, n)),
        mean_x=np.zeros((k, n)),
        var_x=np.zeros((k, n)),
        beta0=np.zeros(k),
        n_reg=np.zeros(k, dtype=np.int64),
        trustworthy=np.zeros(k, dtype=np.bool_),
        beta=np.zeros((k, n)),
        SXresYres=np.zeros((k, n, n)),
        SSs2=np.zeros((k, n)),
        SSYres=np.zeros((k, n)),
        SSXres=np.zeros((k, n, n)),
        U=np.zeros((k, n, n)),
        P=np.zeros((k, n, n)),
        H=np.zeros((k, n)),
        r=np.zeros((k, n)),
        sum_w=np.zeros((k, n)),
        sum_e_cv2=np.zeros((k, n)),
        sum_e2=np.zeros(k),
        n_data=np.zeros((k, n)),
        lam=np.zeros((k, n)),
        SSp=np.zeros(k),
    )


def resized(fields: Fields, capacity: int) -> Fields:
    """A copy of ``fields`` with room for ``capacity`` fields (at least the ones in use)."""
    used = int(fields.size[0])
    fresh = empty_fields(max(capacity, used), fields.c.shape[1])
    for name in Fields._fields:
        if name == "size":
            fresh.size[0] = used
        else:
            getattr(fresh, name)[:used] = getattr(fields, name)[:used]
    return fresh


def remove_field(fields: Fields, k: int) -> None:
    """Remove field ``k`` in place (the last field takes its slot)."""
    last = int(fields.size[0]) - 1
    if k != last:
        for name in Fields._fields[1:]:
            array = getattr(fields, name)
            array[k] = array[last]
    fields.size[0] = last


def workspace(n_in: int, capacity: int) -> Workspace:
    """Scratch for fields of ``n_in`` inputs and storage for ``capacity`` of them."""
    n = n_in
    sized = ("xres", "dM", "near", "q_near")
    vectors = {name: np.zeros(n) for name in Workspace._fields if name not in sized}
    return Workspace(
        xres=np.zeros((n, n)),
        dM=np.zeros((n, n)),
        near=np.zeros(capacity, dtype=np.int64),
        q_near=np.zeros(capacity),
        **vectors,
    )


def negligible_distance(w_gen: float, w_prune: float, kernel: int) -> float:
    """Squared distance from which on a field plays no part in an update.

    Such a field is not updated (w <= UPDATE_MIN_W), cannot be the template of a new
    field (w <= 0.1 w_gen) and is not one of two fields above w_prune; skipping it, and
    its exp, changes no number.
    """
    return float(distance_bound(min(UPDATE_MIN_W, 0.1 * w_gen, w_prune), kernel))


# ----------------------------------------------------------------------------- kernels


@njit(inline="always", **_JIT)
def activation(q: float, kernel: int) -> tuple[float, float, float]:
    """Activation w at squared distance q = d'Dd, and dw/dq, d2w/dq2.

    Gaussian: exp(-q/2). Bisquare: (1 - q/4)^2 for q < 4, else 0 (same slope at q = 0).
    """
    if kernel == BISQUARE:
        e = 1.0 - 0.25 * q
        if e <= 0.0:
            return 0.0, 0.0, 0.0
        return e * e, -0.5 * e, 0.125
    w = math.exp(-0.5 * q)
    return w, -0.5 * w, 0.25 * w


@njit(inline="always", **_JIT)
def distance(f: Fields, k: int, x: np.ndarray, diag_only: bool) -> float:
    """Squared distance (x - c)' D (x - c) of x from field k; diagonal D is O(N)."""
    n = x.shape[0]
    q = 0.0
    if diag_only:
        for i in range(n):
            d = x[i] - f.c[k, i]
            q += f.Ddiag[k, i] * d * d
        return q
    for i in range(n):
        di = x[i] - f.c[k, i]
        row = 0.0
        for j in range(n):
            row += f.D[k, i, j] * (x[j] - f.c[k, j])
        q += di * row
    return q


@njit(**_JIT)
def distance_bound(w: float, kernel: int) -> float:
    """A squared distance q from which on the activation is at most w (w in [0, 1)).

    The margin (1e-9 in q) is far above the rounding of exp, so no activation above w
    is ever skipped.
    """
    if kernel == BISQUARE:
        return 4.0 * (1.0 - math.sqrt(w)) + 1e-9 if w > 0.0 else 4.0
    return -2.0 * math.log(w) + 1e-9 if w > 0.0 else np.inf


@njit(inline="always", **_JIT)
def near_fields(f: Fields, x: np.ndarray, diag_only: bool, q_bound: float, ws: Workspace) -> int:
    """Collect the fields closer to x than q_bound into ws.near / ws.q_near; their count.

    One tight pass that reads only the centres and metrics. With a diagonal metric the
    sum stops as soon as it reaches the bound; a field that is kept has the very q of
    :func:`distance` (same terms, same order).
    """
    n = x.shape[0]
    count = 0
    for k in range(f.size[0]):
        if diag_only:
            q = 0.0
            for i in range(n):
                d = x[i] - f.c[k, i]
                q += f.Ddiag[k, i] * d * d
                if q >= q_bound:
                    break
        else:
            q = distance(f, k, x, False)
        if q < q_bound:
            ws.near[count] = k
            ws.q_near[count] = q
            count += 1
    return count


@njit(inline="always", **_JIT)
def project(f: Fields, k: int, xmz: np.ndarray, s: np.ndarray, z: np.ndarray) -> None:
    """PLS projections s of the mean-centred input xmz with field k's current axes.

    The last projection is zeroed while it has seen at most 2 N samples (library
    heuristic: a fresh projection does not contribute to predictions).
    """
    n = xmz.shape[0]
    n_reg = f.n_reg[k]
    for i in range(n):
        z[i] = xmz[i]
    for r in range(n_reg):
        sr = 0.0
        for i in range(n):
            sr += f.U[k, r, i] * z[i]
        s[r] = sr
        for i in range(n):
            z[i] -= f.P[k, r, i] * sr
    if f.n_data[k, n_reg - 1] <= 2 * n:
        s[n_reg - 1] = 0.0


@njit(inline="always", **_JIT)
def local_prediction(f: Fields, k: int, s: np.ndarray) -> float:
    """Output of field k's local linear model from its projections s."""
    y = f.beta0[k]
    for r in range(f.n_reg[k]):
        y += f.beta[k, r] * s[r]
    return y


@njit(inline="always", **_JIT)
def init_field(
    f: Fields,
    x: np.ndarray,
    y: float,
    template: int,
    p: Params,
    init_M: np.ndarray,
    init_D: np.ndarray,
    init_alpha: np.ndarray,
) -> None:
    """Append a field centred on x; its metric is init_D, or the template field's."""
    k = f.size[0]
    n = x.shape[0]
    n_reg = 2 if n > 1 else 1
    for i in range(n):
        for j in range(n):
            if template >= 0:
                f.M[k, i, j] = f.M[template, i, j]
                f.D[k, i, j] = f.D[template, i, j]
                f.alpha[k, i, j] = f.alpha[template, i, j]
            else:
                f.M[k, i, j] = init_M[i, j]
                f.D[k, i, j] = init_D[i, j]
                f.alpha[k, i, j] = init_alpha[i, j]
            upper = j >= i and (j == i or not p.diag_only)
            f.b[k, i, j] = math.log(f.alpha[k, i, j] + 1e-10) if upper else 0.0
            f.hm[k, i, j] = 0.0
            f.SXresYres[k, i, j] = 0.0
            f.SSXres[k, i, j] = 0.0
            f.U[k, i, j] = 1.0 if i == j and i < n_reg else 0.0
            f.P[k, i, j] = f.U[k, i, j]
        f.Ddiag[k, i] = f.D[k, i, i]
        f.c[k, i] = x[i]
        f.mean_x[k, i] = 0.0
        f.var_x[k, i] = 0.0
        f.beta[k, i] = 0.0
        f.SSs2[k, i] = p.init_S2
        f.SSYres[k, i] = 0.0
        f.H[k, i] = 0.0
        f.r[k, i] = 0.0
        f.sum_w[k, i] = 1e-10
        f.sum_e_cv2[k, i] = 0.0
        f.n_data[k, i] = 1e-10
        f.lam[k, i] = p.init_lambda
    f.beta0[k] = y
    f.n_reg[k] = n_reg
    f.trustworthy[k] = False
    f.sum_e2[k] = 0.0
    f.SSp[k] = 0.0
    f.size[0] = k + 1


@njit(inline="always", **_JIT)
def _update_regression(f: Fields, k: int, w: float, ws: Workspace) -> tuple[float, float]:
    """Incremental weighted PLS step of field k on the centred sample in ws.xmz, ws.ytarget[0].

    Returns (e_cv, e): the residual of the full model before the update (a leave-one-out
    error) and after it. Leaves the updated projections in ws.s.
    """
    n = ws.xmz.shape[0]
    n_reg = f.n_reg[k]
    # projections and residual inputs with the axes before this sample
    for i in range(n):
        ws.z[i] = ws.xmz[i]
    for r in range(n_reg):
        sr = 0.0
        for i in range(n):
            ws.xres[r, i] = ws.z[i]
            sr += f.U[k, r, i] * ws.z[i]
        ws.s[r] = sr
        for i in range(n):
            ws.z[i] -= f.P[k, r, i] * sr
    # residual targets: ytarget[r] enters stage r, e_cv[r] leaves it
    res = ws.ytarget[0]
    for r in range(n_reg):
        ws.ytarget[r] = res
        res -= f.beta[k, r] * ws.s[r]
        ws.e_cv[r] = res
    # projection directions: U is SXresYres normalised, forgotten more slowly
    all_long = True
    for r in range(n_reg):
        slow = 0.9 + 0.1 * f.lam[k, r]
        norm2 = 0.0
        for i in range(n):
            v = slow * f.SXresYres[k, r, i] + w * ws.ytarget[r] * ws.xres[r, i]
            f.SXresYres[k, r, i] = v
            norm2 += v * v
        ws.unorm[r] = math.sqrt(norm2)
        if ws.unorm[r] <= 1e-12:
            all_long = False
    if all_long:
        for r in range(n_reg):
            for i in range(n):
                f.U[k, r, i] = f.SXresYres[k, r, i] / ws.unorm[r]
    # univariate regressions on the projections, and the input reductions
    sum_p = 0.0
    for r in range(n_reg):
        lam = f.lam[k, r]
        sr = ws.s[r]
        f.SSs2[k, r] = lam * f.SSs2[k, r] + w * sr * sr
        f.SSYres[k, r] = lam * f.SSYres[k, r] + w * ws.ytarget[r] * sr
        inv = 1.0 / f.SSs2[k, r]
        f.beta[k, r] = f.SSYres[k, r] * inv
        for i in range(n):
            f.SSXres[k, r, i] = lam * f.SSXres[k, r, i] + w * sr * ws.xres[r, i]
            f.P[k, r, i] = f.SSXres[k, r, i] * inv
        sum_p += sr * sr * inv
    f.SSp[k] = f.lam[k, n_reg - 1] * f.SSp[k] + w * w * sum_p
    # fitted residual with the updated model
    project(f, k, ws.xmz, ws.s, ws.z)
    e = ws.ytarget[0] - (local_prediction(f, k, ws.s) - f.beta0[k])
    if f.n_data[k, 0] * (1.0 - f.lam[k, 0]) > 0.1:
        for r in range(n_reg):
            f.sum_e_cv2[k, r] = f.lam[k, r] * f.sum_e_cv2[k, r] + w * ws.e_cv[r] ** 2
        f.sum_e2[k] = f.sum_e2[k] * f.lam[k, n_reg - 1] + w * e * e
    if f.n_data[k, 0] > 2 * n:
        f.trustworthy[k] = True
    return ws.e_cv[n_reg - 1], e


@njit(inline="always", **_JIT)
def _update_metric(
    f: Fields,
    k: int,
    w: float,
    dwdq: float,
    d2wdq2: float,
    e_cv: float,
    e: float,
    p: Params,
    ws: Workspace,
) -> None:
    """One gradient step on M = chol(D) for the penalised leave-one-out cost of field k.

    Uses ws.d = x - c and the updated projections ws.s. The stochastic gradient is
    dJ/dM = dJ1/dw dw/dM + (w/W) dJ2/dM with the PLS approximation of dJ1/dw through the
    memory terms H and r; with ``meta`` the learning rates follow IDBD.
    """
    n = ws.d.shape[0]
    n_reg = f.n_reg[k]
    if not f.n_data[k, 0] * (1.0 - f.lam[k, 0]) > 0.1:
        return
    h = 0.0
    for r in range(n_reg):
        if f.n_data[k, r] * (1.0 - f.lam[k, r]) > 0.1:
            ws.Ps[r] = ws.s[r] / f.SSs2[k, r]
            h += ws.Ps[r] * ws.s[r]
        else:
            ws.Ps[r] = 0.0
    h *= w
    W = f.sum_w[k, 0] * f.lam[k, 0] + w
    E = f.sum_e_cv2[k, n_reg - 1]
    tm = min(1.0, (f.sum_e2[k] / (E + 1e-10)) ** 4)  # transient multiplier
    A = e_cv * e_cv
    for r in range(n_reg):
        A -= 2.0 * ws.Ps[r] * e * f.H[k, r] + 2.0 * ws.Ps[r] ** 2 * f.r[k, r]
    dJ1dw = -E / (W * W) + A / W
    d2J1dw2 = 0.0
    if p.meta:
        d2J1dw2 = _second_derivative_J1(f, k, w, h, e_cv, e, E, W, A, ws)
    # M d and the largest |M| (for the step-size guard), from the metric before the step
    max_m = 0.0
    for a in range(n):
        md = 0.0
        for i in range(a, n):
            if p.diag_only and i != a:
                continue
            md += f.M[k, a, i] * ws.d[i]
            max_m = max(max_m, abs(f.M[k, a, i]))
        ws.Md[a] = md
    ratio = w / W
    for a in range(n):
        for m in range(a, n):
            if p.diag_only and m != a:
                continue
            dq = 2.0 * ws.Md[a] * ws.d[m]  # dq/dM_am
            MD = 0.0  # (M D)_am; dJ2/dM_am = 4 penalty (M D)_am
            if p.diag_only:
                MD = f.M[k, a, a] * f.Ddiag[k, a]
            else:
                for i in range(a, n):
                    MD += f.M[k, a, i] * f.D[k, i, m]
            grad = dwdq * dq * dJ1dw + ratio * 4.0 * p.penalty * MD
            if p.meta:
                row2 = 0.0
                for i in range(a, n):
                    if not p.diag_only or i == a:
                        row2 += f.M[k, a, i] ** 2
                d2J2 = 4.0 * p.penalty * (f.Ddiag[k, m] + row2 + f.M[k, a, m] ** 2)
                d2w = d2wdq2 * dq * dq + dwdq * 2.0 * ws.d[m] ** 2
                curv = d2w * dJ1dw + (dwdq * dq) ** 2 * d2J1dw2 + ratio * d2J2
                step = p.meta_rate * tm * grad * f.hm[k, a, m]
                step = min(0.1, max(-0.1, step))
                f.b[k, a, m] = min(10.0, max(-10.0, f.b[k, a, m] - step))
                f.alpha[k, a, m] = math.exp(f.b[k, a, m])
                decay = max(0.0, 1.0 - f.alpha[k, a, m] * curv * tm)
                f.hm[k, a, m] = f.hm[k, a, m] * decay - f.alpha[k, a, m] * grad * tm
            delta = f.alpha[k, a, m] * grad * tm
            if delta > 0.1 * max_m:  # too large a widening step: halve the rate, skip
                f.alpha[k, a, m] *= 0.5
                f.b[k, a, m] -= math.log(2.0)
                delta = 0.0
            ws.dM[a, m] = delta
    for a in range(n):
        for m in range(a, n):
            if not p.diag_only or m == a:
                f.M[k, a, m] -= ws.dM[a, m]
    _metric_from_cholesky(f, k, p.diag_only)
    # memory terms of the gradient, for the projections with enough data
    for r in range(n_reg):
        if f.n_data[k, r] * (1.0 - f.lam[k, r]) > 0.1:
            lam = f.lam[k, r]
            f.H[k, r] = lam * f.H[k, r] + (w / (1.0 - h)) * ws.s[r] * e_cv * tm
            f.r[k, r] = lam * f.r[k, r] + (w * w * e_cv * e_cv / (1.0 - h)) * ws.s[r] ** 2 * tm


@njit(inline="always", **_JIT)
def _second_derivative_J1(
    f: Fields,
    k: int,
    w: float,
    h: float,
    e_cv: float,
    e: float,
    E: float,
    W: float,
    A: float,
    ws: Workspace,
) -> float:
    """d2J1/dw2 for meta learning: the derivative of dJ1/dw = -E/W^2 + A/W in w.

    Our own derivation, holding the memory terms H, r and e_cv fixed: dW/dw = 1,
    dE/dw = e_cv^2, d(s/SSs2)/dw = -(s/SSs2)^2 s, de/dw = -(h/w) e.
    """
    n_reg = f.n_reg[k]
    h_over_w = h / w if w > 0.0 else 0.0
    dA = 0.0
    for r in range(n_reg):
        ps = ws.Ps[r]
        dps = -ps * ps * ws.s[r]
        d_pse = dps * e - ps * h_over_w * e
        dA -= 2.0 * f.H[k, r] * d_pse + 4.0 * f.r[k, r] * ps * dps
    return -e_cv * e_cv / (W * W) + 2.0 * E / W**3 - A / (W * W) + dA / W


@njit(inline="always", **_JIT)
def _metric_from_cholesky(f: Fields, k: int, diag_only: bool) -> None:
    """D = M'M for field k (its diagonal only with diag_only)."""
    n = f.M.shape[1]
    if diag_only:
        for i in range(n):
            f.D[k, i, i] = f.M[k, i, i] ** 2
            f.Ddiag[k, i] = f.D[k, i, i]
        return
    for i in range(n):
        for j in range(i, n):
            v = 0.0
            for a in range(i + 1):  # M upper triangular: M_ai = 0 for a > i
                v += f.M[k, a, i] * f.M[k, a, j]
            f.D[k, i, j] = v
            f.D[k, j, i] = v
        f.Ddiag[k, i] = f.D[k, i, i]


@njit(inline="always", **_JIT)
def _maybe_add_projection(f: Fields, k: int, p: Params) -> None:
    """Add a PLS projection when the last one cut the CV error by enough, on enough data."""
    n = f.c.shape[1]
    n_reg = f.n_reg[k]
    if n_reg >= n:
        return
    mse_last = f.sum_e_cv2[k, n_reg - 1] / f.sum_w[k, n_reg - 1] + 1e-10
    mse_prev = f.sum_e_cv2[k, n_reg - 2] / f.sum_w[k, n_reg - 2] + 1e-10
    if (
        mse_last / mse_prev < p.add_threshold
        and f.n_data[k, n_reg - 1] / f.n_data[k, 0] > 0.99
        and f.n_data[k, n_reg - 1] * (1.0 - f.lam[k, n_reg - 1]) > 0.5
    ):
        f.beta[k, n_reg] = 0.0
        f.SSs2[k, n_reg] = p.init_S2
        f.SSYres[k, n_reg] = 0.0
        for i in range(n):
            f.SXresYres[k, n_reg, i] = 0.0
            f.SSXres[k, n_reg, i] = 0.0
            f.U[k, n_reg, i] = 1.0 if i == n_reg else 0.0
            f.P[k, n_reg, i] = f.U[k, n_reg, i]
        f.H[k, n_reg] = 0.0
        f.r[k, n_reg] = 0.0
        f.sum_w[k, n_reg] = 1e-10
        f.sum_e_cv2[k, n_reg] = 0.0
        f.n_data[k, n_reg] = 0.0
        f.lam[k, n_reg] = p.init_lambda
        f.SSp[k] = 0.0
        f.n_reg[k] = n_reg + 1


@njit(inline="always", **_JIT)
def update_field(
    f: Fields,
    k: int,
    x: np.ndarray,
    y: float,
    w: float,
    dwdq: float,
    d2wdq2: float,
    p: Params,
    ws: Workspace,
) -> float:
    """The whole update of one field by one sample (x, y) at activation w.

    Order as in the library: weighted means, PLS regression, distance metric, a possible
    new projection, then the discounted counts and the annealed forgetting factor.
    Returns the field's prediction for x after the update.
    """
    n = x.shape[0]
    swl = f.sum_w[k, 0] * f.lam[k, 0]
    total = swl + w
    for i in range(n):
        f.mean_x[k, i] = (swl * f.mean_x[k, i] + w * x[i]) / total
        dx = x[i] - f.mean_x[k, i]
        f.var_x[k, i] = (swl * f.var_x[k, i] + w * dx * dx) / total
        ws.xmz[i] = dx
        ws.d[i] = x[i] - f.c[k, i]
    f.beta0[k] = (swl * f.beta0[k] + w * y) / total
    ws.ytarget[0] = y - f.beta0[k]
    e_cv, e = _update_regression(f, k, w, ws)
    yp = local_prediction(f, k, ws.s)
    if p.update_D:
        _update_metric(f, k, w, dwdq, d2wdq2, e_cv, e, p, ws)
    _maybe_add_projection(f, k, p)
    for r in range(f.n_reg[k]):
        lam = f.lam[k, r]
        f.sum_w[k, r] = f.sum_w[k, r] * lam + w
        f.n_data[k, r] = f.n_data[k, r] * lam + 1.0
        f.lam[k, r] = p.tau_lambda * lam + p.final_lambda * (1.0 - p.tau_lambda)
    return yp


@njit(inline="always", **_JIT)
def update_sample(
    f: Fields,
    x: np.ndarray,
    y: float,
    p: Params,
    init_M: np.ndarray,
    init_D: np.ndarray,
    init_alpha: np.ndarray,
    ws: Workspace,
) -> tuple[float, int]:
    """Train the fields of one output on one sample; needs one free slot.

    Returns (prediction for x from the trustworthy fields after their update, index of a
    field to prune or -1). A new field is centred on x when no activation exceeds w_gen.
    Fields beyond p.q_negligible are skipped: they would change nothing.
    """
    if f.size[0] == 0:
        init_field(f, x, y, -1, p, init_M, init_D, init_alpha)
        return 0.0, -1
    w_max, k_max, w_2nd, k_2nd = 0.0, -1, 0.0, -1
    yp, sum_w = 0.0, 0.0
    for j in range(near_fields(f, x, p.diag_only, p.q_negligible, ws)):
        k = ws.near[j]
        w, dwdq, d2wdq2 = activation(ws.q_near[j], p.kernel)
        if w > w_max:
            w_2nd, k_2nd = w_max, k_max
            w_max, k_max = w, k
        elif w > w_2nd:
            w_2nd, k_2nd = w, k
        if w > UPDATE_MIN_W:
            yk = update_field(f, k, x, y, w, dwdq, d2wdq2, p, ws)
            if f.trustworthy[k]:
                yp += w * yk
                sum_w += w
    if w_max <= p.w_gen:
        template = k_max if w_max > 0.1 * p.w_gen and f.trustworthy[k_max] else -1
        init_field(f, x, y, template, p, init_M, init_D, init_alpha)
    prune = -1
    if w_2nd > p.w_prune:  # remove the narrower of the two: the larger trace of D
        trace_max, trace_2nd = 0.0, 0.0
        for i in range(x.shape[0]):
            trace_max += f.Ddiag[k_max, i]
            trace_2nd += f.Ddiag[k_2nd, i]
        prune = k_2nd if trace_2nd > trace_max else k_max
    return (yp / sum_w if sum_w > 0.0 else 0.0), prune


@njit(**_JIT)
def train(
    f: Fields,
    X: np.ndarray,
    y: np.ndarray,
    start: int,
    p: Params,
    init_M: np.ndarray,
    init_D: np.ndarray,
    init_alpha: np.ndarray,
    ws: Workspace,
) -> tuple[int, int, int]:
    """Train on rows start.. of (X, y) in order until done or the caller must act.

    Returns (status, next row, field to prune): DONE; NEED_CAPACITY before the row whose
    update may need a new slot; PRUNE after the row that asked for a removal.
    """
    capacity = f.c.shape[0]
    for t in range(start, X.shape[0]):
        if f.size[0] >= capacity:
            return NEED_CAPACITY, t, -1
        _, prune = update_sample(f, X[t], y[t], p, init_M, init_D, init_alpha, ws)
        if prune >= 0:
            return PRUNE, t + 1, prune
    return DONE, X.shape[0], -1


@njit(**_JIT)
def predict(
    f: Fields,
    X: np.ndarray,
    cutoff: float,
    diag_only: bool,
    kernel: int,
    with_conf: bool,
    out: np.ndarray,
    conf: np.ndarray,
    max_w: np.ndarray,
    n_active: np.ndarray,
    ws: Workspace,
) -> None:
    """Activation-weighted mean of the trustworthy local models with w > cutoff, per row.

    Rows with no such field (n_active 0) get 0, as the library, and conf = inf; max_w is
    the largest activation of any field, 0 if none exceeds the cutoff (the exp is skipped
    where q alone puts w below it). conf is only computed with with_conf.
    """
    n_rows, n = X.shape
    s, z, xmz = ws.s, ws.z, ws.xmz
    q_cut = distance_bound(cutoff, kernel)
    for t in range(n_rows):
        x = X[t]
        yp, sum_w, sum_conf, sum_wyy, best = 0.0, 0.0, 0.0, 0.0, 0.0
        active = 0
        for j in range(near_fields(f, x, diag_only, q_cut, ws)):
            k = ws.near[j]
            w = activation(ws.q_near[j], kernel)[0]
            best = max(best, w)
            if not (w > cutoff and f.trustworthy[k]):
                continue
            for i in range(n):
                xmz[i] = x[i] - f.mean_x[k, i]
            project(f, k, xmz, s, z)
            yk = local_prediction(f, k, s)
            yp += w * yk
            sum_w += w
            active += 1
            if with_conf:
                n_reg = f.n_reg[k]
                spread = 0.0
                for r in range(n_reg):
                    spread += s[r] * s[r] / f.SSs2[k, r]
                sigma2 = f.sum_e_cv2[k, n_reg - 1] / (f.sum_w[k, n_reg - 1] - f.SSp[k])
                sum_conf += w * sigma2 * (1.0 + w * spread)
                sum_wyy += w * yk * yk
        max_w[t] = best if best > cutoff else 0.0
        n_active[t] = active
        conf[t] = 0.0
        if sum_w > 0.0:
            out[t] = yp / sum_w
            if with_conf:
                conf[t] = math.sqrt(abs(sum_conf + sum_wyy - sum_w * out[t] ** 2)) / sum_w
        else:
            out[t] = 0.0
            conf[t] = np.inf
