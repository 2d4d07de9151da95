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
#: storage tuple would pay atomic increments and decrements for each array. The
#: price is that no kernel may allocate: callers pass every array, scratch included.
_JIT = {"cache": True, "error_model": "numpy", "_nrt": False}

#: a field is updated by a sample only when its activation exceeds this (library value)
UPDATE_MIN_W = 0.001
#: train() status codes
DONE = 0
NEED_CAPACITY = 1
PRUNE = 2


class Fields(NamedTuple):
    """Receptive fields of one output dimension (first axis: field; see module docstring).

    Every float quantity of field k lives in one row ``buf[k]``, side by side like a C
    struct, and the kernels read it there (:func:`at`): one base pointer per field
    instead of 25 arrays keeps the compiled update in registers. The named arrays below
    are views of ``buf`` for Python (tests, inspection); they pickle through ``buf``.
    """

    size: np.ndarray  # int64[1]: number of fields in use
    n_reg: np.ndarray  # (K,) int64: projections in use
    trustworthy: np.ndarray  # (K,) bool: has seen more than 2 N (discounted) samples
    buf: np.ndarray  # (K, row_length(N)): the quantities below, field by field
    M: np.ndarray  # (K, N, N) upper-triangular Cholesky factor of D
    D: np.ndarray  # (K, N, N) distance metric (diagonal only with diag_only)
    alpha: np.ndarray  # (K, N, N) learning rates of M
    b: np.ndarray  # (K, N, N) log learning rates (meta learning)
    hm: np.ndarray  # (K, N, N) IDBD memory traces (meta learning)
    SXresYres: np.ndarray  # (K, R, N) statistics of the projection directions U
    SSXres: np.ndarray  # (K, R, N) statistics of the input-reduction directions P
    U: np.ndarray  # (K, R, N) unit projection directions
    P: np.ndarray  # (K, R, N) input-reduction (loading) directions
    c: np.ndarray  # (K, N) centre
    Ddiag: np.ndarray  # (K, N) diagonal of D, for the cheap distance and the trace
    mean_x: np.ndarray  # (K, N) weighted mean of the inputs seen
    var_x: np.ndarray  # (K, N) weighted variance of the inputs seen
    beta: np.ndarray  # (K, R) regression coefficients on the projections
    SSs2: np.ndarray  # (K, R) weighted sum of squared projections
    SSYres: np.ndarray  # (K, R) weighted sum of projection x residual target
    H: np.ndarray  # (K, R) memory term of the metric gradient
    r: np.ndarray  # (K, R) memory term of the metric gradient
    sum_w: np.ndarray  # (K, R) discounted sum of activations
    sum_e_cv2: np.ndarray  # (K, R) discounted leave-one-out error per projection stage
    n_data: np.ndarray  # (K, R) discounted number of samples
    lam: np.ndarray  # (K, R) forgetting factor
    beta0: np.ndarray  # (K,) intercept: weighted mean of the outputs seen
    sum_e2: np.ndarray  # (K,) discounted training error (transient multiplier)
    SSp: np.ndarray  # (K,) statistics of the confidence bounds

    def slots(self) -> Slots:
        """The storage the kernels read and write (the same arrays, not copies)."""
        return Slots(self.size, self.n_reg, self.trustworthy, self.buf, self.c.shape[1])

    def __reduce__(self) -> tuple:
        """Pickle (and deep-copy) through ``buf``, so that the views stay views."""
        used = int(self.size[0])
        return (_rebuild, (self.buf, self.n_reg, self.trustworthy, self.c.shape[1], used))


class Slots(NamedTuple):
    """What the kernels see of a :class:`Fields` tuple: its storage, not its named views.

    Numba types each argument by its arrays' layouts, and the views are C-contiguous with
    at most one field but strided with more, so taking Fields compiled every kernel twice;
    four arrays and an int also type far faster than 28 arrays. Together they cut the first
    compile from 83 s to 38 s of wall time, quiet (benchmarks/lwpr_compile_bench.py).
    """

    size: np.ndarray  # int64[1]: number of fields in use
    n_reg: np.ndarray  # (K,) int64: projections in use
    trustworthy: np.ndarray  # (K,) bool
    buf: np.ndarray  # (K, row_length(n_in)), C-contiguous
    n_in: int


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


#: the float quantities of a field, in the order they sit in its row of ``Fields.buf``
MATRICES = ("M", "D", "alpha", "b", "hm", "SXresYres", "SSXres", "U", "P")  # (N, N) each
VECTORS = (
    "c",
    "Ddiag",
    "mean_x",
    "var_x",
    "beta",
    "SSs2",
    "SSYres",
    "H",
    "r",
    "sum_w",
    "sum_e_cv2",
    "n_data",
    "lam",
)  # (N,) each
SCALARS = ("beta0", "sum_e2", "SSp")
# slot numbers of the quantities above, for :func:`at` in the kernels
(_M, _D, _alpha, _b, _hm, _SXresYres, _SSXres, _U, _P) = range(9)
(_c, _Ddiag, _mean_x, _var_x, _beta, _SSs2, _SSYres) = range(9, 16)
(_H, _r, _sum_w, _sum_e_cv2, _n_data, _lam) = range(16, 22)
(_beta0, _sum_e2, _SSp) = range(22, 25)


def row_length(n_in: int) -> int:
    """Floats per field in ``Fields.buf``."""
    return len(MATRICES) * n_in * n_in + len(VECTORS) * n_in + len(SCALARS)


def empty_fields(capacity: int, n_in: int) -> Fields:
    """Storage for ``capacity`` fields of ``n_in`` inputs, none in use."""
    return fields_over(
        np.zeros((capacity, row_length(n_in))),
        np.zeros(capacity, dtype=np.int64),
        np.zeros(capacity, dtype=np.bool_),
        n_in,
        0,
    )


def fields_over(
    buf: np.ndarray, n_reg: np.ndarray, trustworthy: np.ndarray, n_in: int, used: int
) -> Fields:
    """Fields whose named arrays are views of the rows of ``buf`` (see :class:`Fields`)."""
    k, n = buf.shape[0], n_in
    views: dict[str, np.ndarray] = {}
    offset = 0
    for names, shape in ((MATRICES, (n, n)), (VECTORS, (n,)), (SCALARS, ())):
        step = int(np.prod(shape))
        for name in names:
            block = buf[:, offset : offset + step]
            views[name] = block.reshape((k, *shape))
            offset += step
    size = np.array([used], dtype=np.int64)
    return Fields(size=size, n_reg=n_reg, trustworthy=trustworthy, buf=buf, **views)


def _rebuild(
    buf: np.ndarray, n_reg: np.ndarray, trustworthy: np.ndarray, n_in: int, used: int
) -> Fields:
    return fields_over(buf, n_reg, trustworthy, n_in, used)


def resized(fields: Fields, capacity: int) -> Fields:
    """A copy of ``fields`` with room for ``capacity`` fields (at least the ones in use)."""
    used = int(fields.size[0])
    fresh = empty_fields(max(capacity, used), fields.c.shape[1])
    fresh.size[0] = used
    for name in ("buf", "n_reg", "trustworthy"):
        getattr(fresh, name)[:used] = getattr(fields, name)[:used]
    return fresh


def remove_field(fields: Fields, k: int) -> None:
    """Remove field ``k`` in place (the last field takes its slot)."""
    last = int(fields.size[0]) - 1
    if k != last:
        for name in ("buf", "n_reg", "trustworthy"):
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


@njit(**_JIT)
def at(slot: int, n: int) -> int:
    """Offset of quantity ``slot`` (``_M`` .. ``_SSp``) in a field's row of ``Fields.buf``."""
    n_mat, n_vec = len(MATRICES), len(VECTORS)
    if slot < n_mat:
        return slot * n * n
    if slot < n_mat + n_vec:
        return n_mat * n * n + (slot - n_mat) * n
    return n_mat * n * n + n_vec * n + slot - n_mat - n_vec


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
def distance(f: Slots, k: int, x: np.ndarray, diag_only: bool) -> float:
    """Squared distance (x - c)' D (x - c) of x from field k; diagonal D is O(N)."""
    n = x.shape[0]
    q = 0.0
    if diag_only:
        for i in range(n):
            d = x[i] - f.buf[k, at(_c, n) + i]
            q += f.buf[k, at(_Ddiag, n) + i] * d * d
        return q
    for i in range(n):
        di = x[i] - f.buf[k, at(_c, n) + i]
        row = 0.0
        for j in range(n):
            row += f.buf[k, at(_D, n) + i * n + j] * (x[j] - f.buf[k, at(_c, n) + j])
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
def near_fields(f: Slots, x: np.ndarray, diag_only: bool, q_bound: float, ws: Workspace) -> int:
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
                d = x[i] - f.buf[k, at(_c, n) + i]
                q += f.buf[k, at(_Ddiag, n) + i] * d * d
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
def project(f: Slots, k: int, xmz: np.ndarray, s: np.ndarray, z: np.ndarray) -> None:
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
            sr += f.buf[k, at(_U, n) + r * n + i] * z[i]
        s[r] = sr
        for i in range(n):
            z[i] -= f.buf[k, at(_P, n) + r * n + i] * sr
    if f.buf[k, at(_n_data, n) + n_reg - 1] <= 2 * n:
        s[n_reg - 1] = 0.0


@njit(inline="always", **_JIT)
def local_prediction(f: Slots, k: int, s: np.ndarray) -> float:
    """Output of field k's local linear model from its projections s."""
    n = f.n_in
    y = f.buf[k, at(_beta0, n)]
    for r in range(f.n_reg[k]):
        y += f.buf[k, at(_beta, n) + r] * s[r]
    return y


@njit(inline="always", **_JIT)
def init_field(
    f: Slots,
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
                f.buf[k, at(_M, n) + i * n + j] = f.buf[template, at(_M, n) + i * n + j]
                f.buf[k, at(_D, n) + i * n + j] = f.buf[template, at(_D, n) + i * n + j]
                f.buf[k, at(_alpha, n) + i * n + j] = f.buf[template, at(_alpha, n) + i * n + j]
            else:
                f.buf[k, at(_M, n) + i * n + j] = init_M[i, j]
                f.buf[k, at(_D, n) + i * n + j] = init_D[i, j]
                f.buf[k, at(_alpha, n) + i * n + j] = init_alpha[i, j]
            upper = j >= i and (j == i or not p.diag_only)
            f.buf[k, at(_b, n) + i * n + j] = (
                math.log(f.buf[k, at(_alpha, n) + i * n + j] + 1e-10) if upper else 0.0
            )
            f.buf[k, at(_hm, n) + i * n + j] = 0.0
            f.buf[k, at(_SXresYres, n) + i * n + j] = 0.0
            f.buf[k, at(_SSXres, n) + i * n + j] = 0.0
            f.buf[k, at(_U, n) + i * n + j] = 1.0 if i == j and i < n_reg else 0.0
            f.buf[k, at(_P, n) + i * n + j] = f.buf[k, at(_U, n) + i * n + j]
        f.buf[k, at(_Ddiag, n) + i] = f.buf[k, at(_D, n) + i * n + i]
        f.buf[k, at(_c, n) + i] = x[i]
        f.buf[k, at(_mean_x, n) + i] = 0.0
        f.buf[k, at(_var_x, n) + i] = 0.0
        f.buf[k, at(_beta, n) + i] = 0.0
        f.buf[k, at(_SSs2, n) + i] = p.init_S2
        f.buf[k, at(_SSYres, n) + i] = 0.0
        f.buf[k, at(_H, n) + i] = 0.0
        f.buf[k, at(_r, n) + i] = 0.0
        f.buf[k, at(_sum_w, n) + i] = 1e-10
        f.buf[k, at(_sum_e_cv2, n) + i] = 0.0
        f.buf[k, at(_n_data, n) + i] = 1e-10
        f.buf[k, at(_lam, n) + i] = p.init_lambda
    f.buf[k, at(_beta0, n)] = y
    f.n_reg[k] = n_reg
    f.trustworthy[k] = False
    f.buf[k, at(_sum_e2, n)] = 0.0
    f.buf[k, at(_SSp, n)] = 0.0
    f.size[0] = k + 1


@njit(inline="always", **_JIT)
def _update_regression(f: Slots, k: int, w: float, ws: Workspace) -> tuple[float, float]:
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
            sr += f.buf[k, at(_U, n) + r * n + i] * ws.z[i]
        ws.s[r] = sr
        for i in range(n):
            ws.z[i] -= f.buf[k, at(_P, n) + r * n + i] * sr
    # residual targets: ytarget[r] enters stage r, e_cv[r] leaves it
    res = ws.ytarget[0]
    for r in range(n_reg):
        ws.ytarget[r] = res
        res -= f.buf[k, at(_beta, n) + r] * ws.s[r]
        ws.e_cv[r] = res
    # projection directions: U is SXresYres normalised, forgotten more slowly
    all_long = True
    for r in range(n_reg):
        slow = 0.9 + 0.1 * f.buf[k, at(_lam, n) + r]
        norm2 = 0.0
        for i in range(n):
            v = slow * f.buf[k, at(_SXresYres, n) + r * n + i] + w * ws.ytarget[r] * ws.xres[r, i]
            f.buf[k, at(_SXresYres, n) + r * n + i] = v
            norm2 += v * v
        ws.unorm[r] = math.sqrt(norm2)
        if ws.unorm[r] <= 1e-12:
            all_long = False
    if all_long:
        for r in range(n_reg):
            for i in range(n):
                f.buf[k, at(_U, n) + r * n + i] = (
                    f.buf[k, at(_SXresYres, n) + r * n + i] / ws.unorm[r]
                )
    # univariate regressions on the projections, and the input reductions
    sum_p = 0.0
    for r in range(n_reg):
        lam = f.buf[k, at(_lam, n) + r]
        sr = ws.s[r]
        f.buf[k, at(_SSs2, n) + r] = lam * f.buf[k, at(_SSs2, n) + r] + w * sr * sr
        f.buf[k, at(_SSYres, n) + r] = lam * f.buf[k, at(_SSYres, n) + r] + w * ws.ytarget[r] * sr
        inv = 1.0 / f.buf[k, at(_SSs2, n) + r]
        f.buf[k, at(_beta, n) + r] = f.buf[k, at(_SSYres, n) + r] * inv
        for i in range(n):
            f.buf[k, at(_SSXres, n) + r * n + i] = (
                lam * f.buf[k, at(_SSXres, n) + r * n + i] + w * sr * ws.xres[r, i]
            )
            f.buf[k, at(_P, n) + r * n + i] = f.buf[k, at(_SSXres, n) + r * n + i] * inv
        sum_p += sr * sr * inv
    f.buf[k, at(_SSp, n)] = (
        f.buf[k, at(_lam, n) + n_reg - 1] * f.buf[k, at(_SSp, n)] + w * w * sum_p
    )
    # fitted residual with the updated model
    project(f, k, ws.xmz, ws.s, ws.z)
    e = ws.ytarget[0] - (local_prediction(f, k, ws.s) - f.buf[k, at(_beta0, n)])
    if f.buf[k, at(_n_data, n)] * (1.0 - f.buf[k, at(_lam, n)]) > 0.1:
        for r in range(n_reg):
            f.buf[k, at(_sum_e_cv2, n) + r] = (
                f.buf[k, at(_lam, n) + r] * f.buf[k, at(_sum_e_cv2, n) + r] + w * ws.e_cv[r] ** 2
            )
        f.buf[k, at(_sum_e2, n)] = (
            f.buf[k, at(_sum_e2, n)] * f.buf[k, at(_lam, n) + n_reg - 1] + w * e * e
        )
    if f.buf[k, at(_n_data, n)] > 2 * n:
        f.trustworthy[k] = True
    return ws.e_cv[n_reg - 1], e


@njit(inline="always", **_JIT)
def _update_metric(
    f: Slots,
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
    if not f.buf[k, at(_n_data, n)] * (1.0 - f.buf[k, at(_lam, n)]) > 0.1:
        return
    h = 0.0
    for r in range(n_reg):
        if f.buf[k, at(_n_data, n) + r] * (1.0 - f.buf[k, at(_lam, n) + r]) > 0.1:
            ws.Ps[r] = ws.s[r] / f.buf[k, at(_SSs2, n) + r]
            h += ws.Ps[r] * ws.s[r]
        else:
            ws.Ps[r] = 0.0
    h *= w
    W = f.buf[k, at(_sum_w, n)] * f.buf[k, at(_lam, n)] + w
    E = f.buf[k, at(_sum_e_cv2, n) + n_reg - 1]
    tm = min(1.0, (f.buf[k, at(_sum_e2, n)] / (E + 1e-10)) ** 4)  # transient multiplier
    A = e_cv * e_cv
    for r in range(n_reg):
        A -= (
            2.0 * ws.Ps[r] * e * f.buf[k, at(_H, n) + r]
            + 2.0 * ws.Ps[r] ** 2 * f.buf[k, at(_r, n) + r]
        )
    dJ1dw = -E / (W * W) + A / W
    d2J1dw2 = 0.0
    if p.meta:
        d2J1dw2 = _second_derivative_J1(f, k, w, h, e_cv, e, E, W, A, ws)
    # M d and the largest |M| (for the step-size guard), from the metric before the step
    # the upper triangle of row a, or its diagonal element alone with diag_only
    max_m = 0.0
    for a in range(n):
        md = 0.0
        for i in range(a, a + 1 if p.diag_only else n):
            md += f.buf[k, at(_M, n) + a * n + i] * ws.d[i]
            max_m = max(max_m, abs(f.buf[k, at(_M, n) + a * n + i]))
        ws.Md[a] = md
    ratio = w / W
    for a in range(n):
        for m in range(a, a + 1 if p.diag_only else n):
            dq = 2.0 * ws.Md[a] * ws.d[m]  # dq/dM_am
            MD = 0.0  # (M D)_am; dJ2/dM_am = 4 penalty (M D)_am
            if p.diag_only:
                MD = f.buf[k, at(_M, n) + a * n + a] * f.buf[k, at(_Ddiag, n) + a]
            else:
                for i in range(a, n):
                    MD += f.buf[k, at(_M, n) + a * n + i] * f.buf[k, at(_D, n) + i * n + m]
            grad = dwdq * dq * dJ1dw + ratio * 4.0 * p.penalty * MD
            if p.meta:
                row2 = 0.0
                for i in range(a, a + 1 if p.diag_only else n):
                    row2 += f.buf[k, at(_M, n) + a * n + i] ** 2
                d2J2 = (
                    4.0
                    * p.penalty
                    * (f.buf[k, at(_Ddiag, n) + m] + row2 + f.buf[k, at(_M, n) + a * n + m] ** 2)
                )
                d2w = d2wdq2 * dq * dq + dwdq * 2.0 * ws.d[m] ** 2
                curv = d2w * dJ1dw + (dwdq * dq) ** 2 * d2J1dw2 + ratio * d2J2
                step = p.meta_rate * tm * grad * f.buf[k, at(_hm, n) + a * n + m]
                step = min(0.1, max(-0.1, step))
                f.buf[k, at(_b, n) + a * n + m] = min(
                    10.0, max(-10.0, f.buf[k, at(_b, n) + a * n + m] - step)
                )
                f.buf[k, at(_alpha, n) + a * n + m] = math.exp(f.buf[k, at(_b, n) + a * n + m])
                decay = max(0.0, 1.0 - f.buf[k, at(_alpha, n) + a * n + m] * curv * tm)
                f.buf[k, at(_hm, n) + a * n + m] = (
                    f.buf[k, at(_hm, n) + a * n + m] * decay
                    - f.buf[k, at(_alpha, n) + a * n + m] * grad * tm
                )
            delta = f.buf[k, at(_alpha, n) + a * n + m] * grad * tm
            if delta > 0.1 * max_m:  # too large a widening step: halve the rate, skip
                f.buf[k, at(_alpha, n) + a * n + m] *= 0.5
                f.buf[k, at(_b, n) + a * n + m] -= math.log(2.0)
                delta = 0.0
            ws.dM[a, m] = delta
    for a in range(n):
        for m in range(a, a + 1 if p.diag_only else n):
            f.buf[k, at(_M, n) + a * n + m] -= ws.dM[a, m]
    _metric_from_cholesky(f, k, p.diag_only)
    # memory terms of the gradient, for the projections with enough data
    for r in range(n_reg):
        if f.buf[k, at(_n_data, n) + r] * (1.0 - f.buf[k, at(_lam, n) + r]) > 0.1:
            lam = f.buf[k, at(_lam, n) + r]
            f.buf[k, at(_H, n) + r] = (
                lam * f.buf[k, at(_H, n) + r] + (w / (1.0 - h)) * ws.s[r] * e_cv * tm
            )
            f.buf[k, at(_r, n) + r] = (
                lam * f.buf[k, at(_r, n) + r]
                + (w * w * e_cv * e_cv / (1.0 - h)) * ws.s[r] ** 2 * tm
            )


@njit(inline="always", **_JIT)
def _second_derivative_J1(
    f: Slots,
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
    n = f.n_in
    n_reg = f.n_reg[k]
    h_over_w = h / w if w > 0.0 else 0.0
    dA = 0.0
    for r in range(n_reg):
        ps = ws.Ps[r]
        dps = -ps * ps * ws.s[r]
        d_pse = dps * e - ps * h_over_w * e
        dA -= 2.0 * f.buf[k, at(_H, n) + r] * d_pse + 4.0 * f.buf[k, at(_r, n) + r] * ps * dps
    return -e_cv * e_cv / (W * W) + 2.0 * E / W**3 - A / (W * W) + dA / W


@njit(inline="always", **_JIT)
def _metric_from_cholesky(f: Slots, k: int, diag_only: bool) -> None:
    """D = M'M for field k (its diagonal only with diag_only)."""
    n = f.n_in
    if diag_only:
        for i in range(n):
            f.buf[k, at(_D, n) + i * n + i] = f.buf[k, at(_M, n) + i * n + i] ** 2
            f.buf[k, at(_Ddiag, n) + i] = f.buf[k, at(_D, n) + i * n + i]
        return
    for i in range(n):
        for j in range(i, n):
            v = 0.0
            for a in range(i + 1):  # M upper triangular: M_ai = 0 for a > i
                v += f.buf[k, at(_M, n) + a * n + i] * f.buf[k, at(_M, n) + a * n + j]
            f.buf[k, at(_D, n) + i * n + j] = v
            f.buf[k, at(_D, n) + j * n + i] = v
        f.buf[k, at(_Ddiag, n) + i] = f.buf[k, at(_D, n) + i * n + i]


@njit(inline="always", **_JIT)
def _maybe_add_projection(f: Slots, k: int, p: Params) -> None:
    """Add a PLS projection when the last one cut the CV error by enough, on enough data."""
    n = f.n_in
    n_reg = f.n_reg[k]
    if n_reg >= n:
        return
    mse_last = f.buf[k, at(_sum_e_cv2, n) + n_reg - 1] / f.buf[k, at(_sum_w, n) + n_reg - 1] + 1e-10
    mse_prev = f.buf[k, at(_sum_e_cv2, n) + n_reg - 2] / f.buf[k, at(_sum_w, n) + n_reg - 2] + 1e-10
    if (
        mse_last / mse_prev < p.add_threshold
        and f.buf[k, at(_n_data, n) + n_reg - 1] / f.buf[k, at(_n_data, n)] > 0.99
        and f.buf[k, at(_n_data, n) + n_reg - 1] * (1.0 - f.buf[k, at(_lam, n) + n_reg - 1]) > 0.5
    ):
        f.buf[k, at(_beta, n) + n_reg] = 0.0
        f.buf[k, at(_SSs2, n) + n_reg] = p.init_S2
        f.buf[k, at(_SSYres, n) + n_reg] = 0.0
        for i in range(n):
            f.buf[k, at(_SXresYres, n) + n_reg * n + i] = 0.0
            f.buf[k, at(_SSXres, n) + n_reg * n + i] = 0.0
            f.buf[k, at(_U, n) + n_reg * n + i] = 1.0 if i == n_reg else 0.0
            f.buf[k, at(_P, n) + n_reg * n + i] = f.buf[k, at(_U, n) + n_reg * n + i]
        f.buf[k, at(_H, n) + n_reg] = 0.0
        f.buf[k, at(_r, n) + n_reg] = 0.0
        f.buf[k, at(_sum_w, n) + n_reg] = 1e-10
        f.buf[k, at(_sum_e_cv2, n) + n_reg] = 0.0
        f.buf[k, at(_n_data, n) + n_reg] = 0.0
        f.buf[k, at(_lam, n) + n_reg] = p.init_lambda
        f.buf[k, at(_SSp, n)] = 0.0
        f.n_reg[k] = n_reg + 1


@njit(inline="always", **_JIT)
def update_field(
    f: Slots,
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
    swl = f.buf[k, at(_sum_w, n)] * f.buf[k, at(_lam, n)]
    total = swl + w
    for i in range(n):
        f.buf[k, at(_mean_x, n) + i] = (swl * f.buf[k, at(_mean_x, n) + i] + w * x[i]) / total
        dx = x[i] - f.buf[k, at(_mean_x, n) + i]
        f.buf[k, at(_var_x, n) + i] = (swl * f.buf[k, at(_var_x, n) + i] + w * dx * dx) / total
        ws.xmz[i] = dx
        ws.d[i] = x[i] - f.buf[k, at(_c, n) + i]
    f.buf[k, at(_beta0, n)] = (swl * f.buf[k, at(_beta0, n)] + w * y) / total
    ws.ytarget[0] = y - f.buf[k, at(_beta0, n)]
    e_cv, e = _update_regression(f, k, w, ws)
    yp = local_prediction(f, k, ws.s)
    if p.update_D:
        _update_metric(f, k, w, dwdq, d2wdq2, e_cv, e, p, ws)
    _maybe_add_projection(f, k, p)
    for r in range(f.n_reg[k]):
        lam = f.buf[k, at(_lam, n) + r]
        f.buf[k, at(_sum_w, n) + r] = f.buf[k, at(_sum_w, n) + r] * lam + w
        f.buf[k, at(_n_data, n) + r] = f.buf[k, at(_n_data, n) + r] * lam + 1.0
        f.buf[k, at(_lam, n) + r] = p.tau_lambda * lam + p.final_lambda * (1.0 - p.tau_lambda)
    return yp


@njit(inline="always", **_JIT)
def update_sample(
    f: Slots,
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
        n = x.shape[0]
        for i in range(n):
            trace_max += f.buf[k_max, at(_Ddiag, n) + i]
            trace_2nd += f.buf[k_2nd, at(_Ddiag, n) + i]
        prune = k_2nd if trace_2nd > trace_max else k_max
    return (yp / sum_w if sum_w > 0.0 else 0.0), prune


@njit(**_JIT)
def train(
    f: Slots,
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
    capacity = f.buf.shape[0]
    for t in range(start, X.shape[0]):
        if f.size[0] >= capacity:
            return NEED_CAPACITY, t, -1
        _, prune = update_sample(f, X[t], y[t], p, init_M, init_D, init_alpha, ws)
        if prune >= 0:
            return PRUNE, t + 1, prune
    return DONE, X.shape[0], -1


@njit(**_JIT)
def predict(
    f: Slots,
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
                xmz[i] = x[i] - f.buf[k, at(_mean_x, n) + i]
            project(f, k, xmz, s, z)
            yk = local_prediction(f, k, s)
            yp += w * yk
            sum_w += w
            active += 1
            if with_conf:
                n_reg = f.n_reg[k]
                spread = 0.0
                for r in range(n_reg):
                    spread += s[r] * s[r] / f.buf[k, at(_SSs2, n) + r]
                sigma2 = f.buf[k, at(_sum_e_cv2, n) + n_reg - 1] / (
                    f.buf[k, at(_sum_w, n) + n_reg - 1] - f.buf[k, at(_SSp, n)]
                )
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
