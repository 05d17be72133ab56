"""Linear algebra of Appendix B.1: LU decomposition, substitution, inverse,
determinant, and least squares by SVD.

Every routine works on stacks of matrices ``(..., n, n)``.  Internally a stack
is laid out "structure of arrays" as ``(n, n, batch)``, so each elimination
step is a handful of numpy operations on contiguous rows of length ``batch``;
that is what makes a million 4x4 inverses cheap.  The mathematics is that of
Fig. B.2: row-scaled ("implicit") partial pivoting, L with a unit diagonal
stored below U in one array (Fig. B.1), and the row swaps recorded as in
``rowswaps``.
"""

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe, row_blocks
from ..errors import InvalidInputError, SingularMatrixError

__all__ = [
    "DEFAULT_RTOL",
    "determinant",
    "inverse",
    "LeastSquaresSolution",
    "lstsq_svd",
    "lu_factor",
    "lu_solve",
    "LUFactorization",
    "nearest_rotation",
    "solve",
]

#: A matrix whose best row-scaled pivot falls below this is treated as
#: singular.  Rows are scaled so their largest entry is 1, so the pivot is
#: dimensionless; 1e-12 flags matrices with a condition number of order 1e12,
#: where float64 solutions keep fewer than four correct digits.
DEFAULT_RTOL = 1e-12

_ON_SINGULAR = ("raise", "nan")


class LUFactorization(NamedTuple):
    """The result of :func:`lu_factor`: L and U in one array, the row swaps and their parity (Fig. B.1).

    Attributes
    ----------
    lu : (..., n, n) ndarray
        U on and above the diagonal and L (unit diagonal, not stored) below
        it, rows in pivoted order (Fig. B.1).
    pivots : (..., n) ndarray of int
        ``pivots[j]`` is the row swapped with row ``j`` at step ``j`` (the
        book's ``rowswaps``, the same convention as LAPACK and
        ``scipy.linalg.lu_factor``).
    parity : (...) ndarray
        +1 or -1 for an even or odd number of swaps (the book's ``val``).
    singular : (...) ndarray of bool
        Matrices whose best row-scaled pivot fell below ``rtol``; their other
        fields are meaningless.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> factorization = maths.lu_factor([[1, 2], [3, 4]])
    >>> np.round(factorization.lu, 6).tolist()
    [[3.0, 4.0], [0.333333, 0.666667]]
    >>> factorization.pivots.tolist(), float(factorization.parity), bool(factorization.singular)
    ([1, 1], -1.0, False)
    """

    lu: np.ndarray
    pivots: np.ndarray
    parity: np.ndarray
    singular: np.ndarray


class LeastSquaresSolution(NamedTuple):
    """The result of :func:`lstsq_svd`: the solution and what it says about the conditioning (B.1.2).

    Attributes
    ----------
    x : (..., n) or (..., n, k) ndarray
        The minimum-norm least-squares solution, shaped like ``b`` with
        ``n`` rows.
    singular_values : (..., min(m, n)) ndarray
        All singular values of ``a``, largest first, before thresholding, so
        callers can judge the conditioning themselves.
    rank : (...) ndarray of int
        How many singular values were kept.
    residual : (...) or (..., k) ndarray
        The Euclidean norm of ``a @ x - b`` (per column of ``b``).

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> result = maths.lstsq_svd([[1, 1], [1, 1]], [2, 4])
    >>> np.round(result.x, 6).tolist(), int(result.rank), round(float(result.residual), 6)
    ([1.5, 1.5], 1, 1.414214)
    >>> np.round(result.singular_values, 6).tolist()
    [2.0, 0.0]
    """

    x: np.ndarray
    singular_values: np.ndarray
    rank: np.ndarray
    residual: np.ndarray


def _square_stack(a, name="a"):
    a = as_float_array(a, name, trailing=(None, None))
    if a.ndim < 2 or a.shape[-1] != a.shape[-2]:
        raise InvalidInputError(f"{name} must be a square matrix or a stack of them, got shape {a.shape}")
    if a.shape[-1] == 0:
        raise InvalidInputError(f"{name} must not be empty, got shape {a.shape}")
    return a


def _columns_last(block):
    """(batch, n, m) -> a fresh C-contiguous (n, m, batch) copy.

    Always a copy: elimination works in place and must never write into the
    caller's array.
    """
    return np.array(np.moveaxis(block, 0, -1), order="C", copy=True)


def _swap_rows(rows, j, pivot):
    """Swap row ``j`` with row ``pivot[b]`` for every batch member ``b``.

    ``rows`` is a C-contiguous (n, ..., batch) array.  Rows are exchanged
    whole, which is how the book both pivots A and keeps ``rowscale`` in step
    with it.  The exchange is one gather and one scatter on the flat buffer.
    """
    flat = rows.reshape(-1)
    batch = rows.shape[-1]
    row_size = flat.size // rows.shape[0]
    offsets = np.arange(row_size).reshape(-1, batch)
    pivot_index = (pivot * row_size + offsets).reshape(-1)
    row_j = rows[j].copy()
    rows[j] = flat[pivot_index].reshape(row_j.shape)
    flat[pivot_index] = row_j.reshape(-1)


def _singular_error(singular, worst, batch_shape, rtol):
    first = int(np.argmax(singular))
    message = (
        "matrix is singular or too close to singular to factor: its best "
        f"row-scaled pivot is {worst[first]:.3g}, at or below rtol={rtol:g}"
    )
    where = []
    if batch_shape:
        where = [tuple(int(i) for i in row) for row in np.argwhere(singular.reshape(batch_shape))]
        message += (
            f" (first at index {where[0]}; {int(singular.sum())} singular in a batch of "
            f"{singular.size}). Pass on_singular='nan' to get NaN for those matrices instead."
        )
    return SingularMatrixError(message, indices=where)


def _factor_block(a, rtol):
    """LU-factor ``a`` (n, n, batch) in place; returns pivots, parity, singular, worst pivot.

    Eq. B.15 computed in outer-product order: after choosing the pivot for
    column ``j`` the multipliers L[i, j] are formed and the trailing block is
    updated at once.  The values compared for pivoting are exactly those the
    book's column-by-column (Crout) loop compares, so the pivots agree.
    """
    n, _, batch = a.shape
    row_max = np.abs(a).max(axis=1)
    zero_row = row_max == 0.0
    # Implicit pivoting: compare candidates as if each row were scaled so its
    # largest coefficient is 1 (Fig. B.2, rowscale).  Dividing by the row's
    # largest entry, rather than multiplying by the book's reciprocal, cannot
    # overflow for subnormal rows.
    row_max[zero_row] = 1.0
    singular = zero_row.any(axis=0)
    worst_pivot = np.where(singular, 0.0, np.inf)
    pivots = np.empty((n, batch), dtype=np.int64)
    parity = np.ones(batch)
    for j in range(n):
        scaled = np.abs(a[j:, j]) / row_max[j:]
        pivot = j + np.argmax(scaled, axis=0)
        best = np.take_along_axis(scaled, (pivot - j)[None], axis=0)[0]
        pivots[j] = pivot
        parity[pivot != j] *= -1.0
        _swap_rows(a, j, pivot)
        _swap_rows(row_max, j, pivot)
        worst_pivot = np.minimum(worst_pivot, best)
        singular |= best <= rtol
        if j + 1 < n:
            # A singular member still runs through the arithmetic (its
            # result is discarded), so give it a harmless divisor rather
            # than the book's epsilon.
            divisor = np.where(singular | (a[j, j] == 0.0), 1.0, a[j, j])
            a[j + 1:, j] /= divisor
            a[j + 1:, j + 1:] -= a[j + 1:, j, None] * a[j, None, j + 1:]
    return pivots, parity, singular, worst_pivot


def _substitute_block(lu, pivots, singular, b):
    """Solve in place for ``b`` (n, k, batch) given a factorisation (n, n, batch).

    First the recorded row swaps, then forward substitution with the unit
    lower triangle (Eq. B.12, with the third row as corrected in the errata:
    y3 = (b3 - L31 y1 - L32 y2) / L33), then back substitution with U.
    Members flagged singular come out as NaN.
    """
    n = lu.shape[0]
    for j in range(n):
        _swap_rows(b, j, pivots[j])
    for j in range(n - 1):
        b[j + 1:] -= lu[j + 1:, j, None] * b[j]
    for j in range(n - 1, -1, -1):
        b[j] /= np.where(singular, 1.0, lu[j, j])
        if j:
            b[:j] -= lu[:j, j, None] * b[j]
    b[..., singular] = np.nan
    return b


def _check_on_singular(on_singular):
    if on_singular not in _ON_SINGULAR:
        raise InvalidInputError(f"on_singular must be one of {_ON_SINGULAR}, got {describe(on_singular)}")


def lu_factor(a: npt.ArrayLike, rtol: float = DEFAULT_RTOL, on_singular: str = "raise") -> LUFactorization:
    """LU decomposition with implicit partial pivoting (Eqs. B.13-B.15, Fig. B.2).

    Each candidate pivot is compared as if its row were scaled so its
    largest entry is 1 (the book's ``rowscale``); L has a unit diagonal and
    is stored below U in one array (Fig. B.1).

    Parameters
    ----------
    a : (n, n) or (..., n, n) array_like
        One square matrix or a stack of them.
    rtol : float, optional
        A matrix is singular when its best row-scaled pivot is at most
        ``rtol`` (default :data:`DEFAULT_RTOL`, 1e-12).
    on_singular : {'raise', 'nan'}, optional
        Raise for a singular matrix, or only flag it in the result's
        ``singular`` mask.

    Returns
    -------
    LUFactorization
        ``lu`` (..., n, n), ``pivots`` (..., n), ``parity`` (...) and
        ``singular`` (...), ready for :func:`lu_solve`.

    Raises
    ------
    InvalidInputError
        If ``a`` is not square, is empty or holds NaN or infinity, or
        ``on_singular`` is neither 'raise' nor 'nan'.
    SingularMatrixError
        With ``on_singular='raise'``, if a matrix is singular; the message
        names the first and ``indices`` lists them all.

    Examples
    --------
    >>> from animtools import maths
    >>> factorization = maths.lu_factor([[[1, 2], [2, 4]], [[1, 0], [0, 1]]], on_singular="nan")
    >>> factorization.singular.tolist()
    [True, False]
    """
    _check_on_singular(on_singular)
    a = _square_stack(a)
    n, batch_shape = a.shape[-1], a.shape[:-2]
    flat = a.reshape(-1, n, n)
    lu = np.empty_like(flat)
    pivots = np.empty(flat.shape[:2], dtype=np.int64)
    parity = np.empty(flat.shape[0])
    singular = np.empty(flat.shape[0], dtype=bool)
    worst = np.empty(flat.shape[0])
    for block in row_blocks(flat.shape[0], n * n):
        work = _columns_last(flat[block])
        block_pivots, parity[block], singular[block], worst[block] = _factor_block(work, rtol)
        lu[block] = np.moveaxis(work, -1, 0)
        pivots[block] = block_pivots.T
    if on_singular == "raise" and singular.any():
        raise _singular_error(singular, worst, batch_shape, rtol)
    return LUFactorization(
        lu=lu.reshape(a.shape),
        pivots=pivots.reshape(batch_shape + (n,)),
        parity=parity.reshape(batch_shape),
        singular=singular.reshape(batch_shape),
    )


def lu_solve(factorization: LUFactorization, b: npt.ArrayLike) -> np.ndarray:
    """Solve ``A x = b`` reusing a factorisation from :func:`lu_factor` (Eq. B.11).

    The recorded row swaps, then forward substitution with L (Eq. B.12, the
    third row as corrected in the errata), then back substitution with U.

    Parameters
    ----------
    factorization : LUFactorization
        The factorisation of ``A`` (n, n) or of a stack (..., n, n).
    b : (..., n) or (..., n, k) array_like
        One right-hand side per matrix, or k of them as columns, with the
        factorisation's batch shape (or one that broadcasts to it).

    Returns
    -------
    (..., n) or (..., n, k) ndarray
        The solutions, shaped like ``b`` after broadcasting; those of
        matrices flagged singular are NaN.

    Raises
    ------
    InvalidInputError
        If ``b`` holds NaN or infinity or its shape does not fit the
        factorisation.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> factorization = maths.lu_factor([[1, 2], [3, 4]])
    >>> np.round(maths.lu_solve(factorization, [5, 11]), 6).tolist()
    [1.0, 2.0]
    >>> np.round(maths.lu_solve(factorization, [[5, 1], [11, 3]]), 6).tolist()
    [[1.0, 1.0], [2.0, 0.0]]
    """
    lu = np.asarray(factorization.lu)
    batch_shape, n = lu.shape[:-2], lu.shape[-1]
    b = as_float_array(b, "b")
    vector = b.ndim == lu.ndim - 1
    if vector:
        b = b[..., None]
    if b.ndim != lu.ndim or b.shape[-2] != n:
        raise InvalidInputError(
            f"b must have shape {batch_shape + (n,)} or {batch_shape + (n, 'k')}, got {b.shape}"
        )
    try:
        b = np.broadcast_to(b, batch_shape + b.shape[-2:])
    except ValueError:
        raise InvalidInputError(
            f"b's batch shape {b.shape[:-2]} does not match the matrices' {batch_shape}"
        ) from None
    lu_flat = lu.reshape(-1, n, n)
    b_flat = b.reshape((-1,) + b.shape[-2:])
    pivots = np.asarray(factorization.pivots).reshape(-1, n)
    singular = np.asarray(factorization.singular).reshape(-1)
    x = np.empty(b_flat.shape)
    for block in row_blocks(lu_flat.shape[0], n * n):
        solved = _substitute_block(
            _columns_last(lu_flat[block]), pivots[block].T, singular[block], _columns_last(b_flat[block])
        )
        x[block] = np.moveaxis(solved, -1, 0)
    x = x.reshape(batch_shape + b.shape[-2:])
    return x[..., 0] if vector else x


def solve(a: npt.ArrayLike, b: npt.ArrayLike, rtol: float = DEFAULT_RTOL) -> np.ndarray:
    """Solve ``A x = b`` by LU decomposition and substitution (Eqs. B.10-B.12).

    :func:`lu_factor` followed by :func:`lu_solve`.

    Parameters
    ----------
    a : (n, n) or (..., n, n) array_like
        One square matrix or a stack of them.
    b : (..., n) or (..., n, k) array_like
        One right-hand side per matrix, or k of them as columns.
    rtol : float, optional
        Singularity threshold on the best row-scaled pivot, as in
        :func:`lu_factor`.

    Returns
    -------
    (..., n) or (..., n, k) ndarray
        The solutions ``x``, shaped like ``b``.

    Raises
    ------
    InvalidInputError
        If ``a`` is not square or empty, ``b`` does not fit it, or either
        holds NaN or infinity.
    SingularMatrixError
        If a matrix is singular within ``rtol``.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> np.round(maths.solve([[2, 1], [1, 3]], [3, 5]), 6).tolist()
    [0.8, 1.4]
    """
    return lu_solve(lu_factor(a, rtol=rtol), b)


def inverse(a: npt.ArrayLike, rtol: float = DEFAULT_RTOL, on_singular: str = "raise") -> np.ndarray:
    """Inverse by LU, solved column by column against the identity (B.1.1, Fig. B.12).

    Works on one matrix or a stack; for a stack of small matrices (a million
    4x4 transforms) it runs block-wise in numpy.

    Parameters
    ----------
    a : (n, n) or (..., n, n) array_like
        One square matrix or a stack of them.
    rtol : float, optional
        Singularity threshold on the best row-scaled pivot, as in
        :func:`lu_factor`.
    on_singular : {'raise', 'nan'}, optional
        Raise for a singular matrix, or return NaN for it.

    Returns
    -------
    (..., n, n) ndarray
        The inverses.

    Raises
    ------
    InvalidInputError
        If ``a`` is not square, is empty or holds NaN or infinity, or
        ``on_singular`` is neither 'raise' nor 'nan'.
    SingularMatrixError
        With ``on_singular='raise'``, if a matrix is singular; the message
        names the first and ``indices`` lists them all.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> maths.inverse([[2, 0], [0, 4]]).tolist()
    [[0.5, 0.0], [0.0, 0.25]]
    >>> bool(np.isnan(maths.inverse([[1, 2], [2, 4]], on_singular="nan")).all())
    True
    """
    _check_on_singular(on_singular)
    a = _square_stack(a)
    n, batch_shape = a.shape[-1], a.shape[:-2]
    flat = a.reshape(-1, n, n)
    result = np.empty_like(flat)
    singular = np.zeros(flat.shape[0], dtype=bool)
    worst = np.empty(flat.shape[0])
    for block in row_blocks(flat.shape[0], n * n):
        work = _columns_last(flat[block])
        pivots, _, singular[block], worst[block] = _factor_block(work, rtol)
        identity = np.zeros(work.shape)
        identity[np.arange(n), np.arange(n)] = 1.0
        result[block] = np.moveaxis(_substitute_block(work, pivots, singular[block], identity), -1, 0)
    if on_singular == "raise" and singular.any():
        raise _singular_error(singular, worst, batch_shape, rtol)
    return result.reshape(a.shape)


def _cofactor_determinant(a):
    """Determinants of a block (n, n, batch), n <= 4, by cofactor expansion (Eq. B.8).

    For n = 4 the expansion along the first two rows uses the six 2x2 minors
    of each row pair (Laplace), which is Eq. B.8's recursion with the shared
    sub-determinants computed once.
    """
    n, e = a.shape[0], a
    if n == 1:
        return e[0][0].copy()
    if n == 2:
        return e[0][0] * e[1][1] - e[0][1] * e[1][0]
    if n == 3:
        return (e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1])
                - e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0])
                + e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]))
    total = 0.0
    # Pairs of columns (j, k) of rows 0-1 against the complementary pair of rows 2-3.
    for (j, k), (l, m), sign in (((0, 1), (2, 3), 1), ((0, 2), (1, 3), -1), ((0, 3), (1, 2), 1),
                                 ((1, 2), (0, 3), 1), ((1, 3), (0, 2), -1), ((2, 3), (0, 1), 1)):
        upper = e[0][j] * e[1][k] - e[0][k] * e[1][j]
        lower = e[2][l] * e[3][m] - e[2][m] * e[3][l]
        total = total + sign * upper * lower
    return total


def determinant(a: npt.ArrayLike) -> np.ndarray:
    """Determinant of one matrix or a stack (Eq. B.8).

    Up to 4x4, the cofactor expansion of Eq. B.8; larger matrices use the
    product of U's diagonal times the swap parity of the LU decomposition
    (Fig. B.2 ``val``).  Never raises for singular input: an exactly
    singular matrix gives 0.

    Parameters
    ----------
    a : (n, n) or (..., n, n) array_like
        One square matrix or a stack of them.

    Returns
    -------
    (...) ndarray
        One determinant per matrix.

    Raises
    ------
    InvalidInputError
        If ``a`` is not square, is empty or holds NaN or infinity.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> float(maths.determinant([[2, 0], [0, 3]]))
    6.0
    >>> maths.determinant(np.stack([2 * np.eye(4), np.eye(4)])).tolist()
    [16.0, 1.0]
    """
    a = _square_stack(a)
    n = a.shape[-1]
    flat = a.reshape(-1, n, n)
    result = np.empty(flat.shape[0])
    for block in row_blocks(flat.shape[0], n * n):
        if n <= 4:
            result[block] = _cofactor_determinant(_columns_last(flat[block]))
            continue
        work = _columns_last(flat[block])
        # Entries near the bottom of float64's range (subnormals) can leave a
        # tiny pivot that overflows the multipliers; the product is then
        # inf or NaN, as LAPACK's would be, without a warning.
        with np.errstate(over="ignore", invalid="ignore"):
            _, parity, singular, _ = _factor_block(work, rtol=0.0)
        diagonal = work[np.arange(n), np.arange(n)]
        result[block] = np.where(singular, 0.0, parity * np.prod(diagonal, axis=0))
    return result.reshape(a.shape[:-2])


def lstsq_svd(
    a: npt.ArrayLike, b: npt.ArrayLike, rcond: float | None = None, threshold: float | None = None
) -> LeastSquaresSolution:
    """Least squares ``min |A x - b|`` by singular value decomposition (Eq. B.16).

    Singular values ``w`` below the cut-off are zeroed before
    back-substitution, as B.1.2 asks the user to do, so the result is the
    minimum-norm solution among those the kept singular values allow.

    Parameters
    ----------
    a : (..., m, n) array_like
        Matrices of any shape.
    b : (..., m) or (..., m, k) array_like
        One right-hand side per matrix, or k of them as columns.
    rcond : float, optional
        Relative cut-off: singular values up to ``rcond * max(w)`` are
        dropped.  Defaults to ``max(m, n) * eps``.
    threshold : float, optional
        Absolute cut-off instead of ``rcond``.

    Returns
    -------
    LeastSquaresSolution
        ``x`` (..., n) or (..., n, k), all ``singular_values``, the ``rank``
        kept and the ``residual`` norm.

    Raises
    ------
    InvalidInputError
        If ``b`` has not ``m`` rows, an input holds NaN or infinity, both
        ``rcond`` and ``threshold`` are given, or either is negative.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> line = maths.lstsq_svd([[1, 0], [1, 1], [1, 2]], [1, 3, 5])
    >>> np.round(line.x, 6).tolist(), int(line.rank), round(float(line.residual), 6)
    ([1.0, 2.0], 2, 0.0)
    """
    a = as_float_array(a, "a", trailing=(None, None))
    m, n = a.shape[-2:]
    b = as_float_array(b, "b")
    vector = b.ndim == a.ndim - 1
    if vector:
        b = b[..., None]
    if b.ndim != a.ndim or b.shape[-2] != m:
        raise InvalidInputError(f"b must have {m} rows to match a of shape {a.shape}, got shape {b.shape}")
    if rcond is not None and threshold is not None:
        raise InvalidInputError("give rcond (relative) or threshold (absolute), not both")
    u, w, vt = np.linalg.svd(a, full_matrices=False)
    if threshold is not None:
        if threshold < 0:
            raise InvalidInputError(f"threshold must be non-negative, got {describe(threshold)}")
        cutoff = np.full(w.shape[:-1], float(threshold))
    else:
        rcond = max(m, n) * np.finfo(np.float64).eps if rcond is None else rcond
        if rcond < 0:
            raise InvalidInputError(f"rcond must be non-negative, got {describe(rcond)}")
        cutoff = rcond * w[..., :1].max(axis=-1, initial=0.0)
    keep = w > cutoff[..., None]
    inverse_w = np.where(keep, 1.0 / np.where(keep, w, 1.0), 0.0)
    coefficients = np.swapaxes(u, -1, -2) @ b
    x = np.swapaxes(vt, -1, -2) @ (inverse_w[..., None] * coefficients)
    residual = np.linalg.norm(a @ x - b, axis=-2)
    if vector:
        x, residual = x[..., 0], residual[..., 0]
    return LeastSquaresSolution(x=x, singular_values=w, rank=keep.sum(axis=-1), residual=residual)


def nearest_rotation(m: npt.ArrayLike) -> np.ndarray:
    """The rotation matrix closest to ``m`` in the Frobenius norm, by SVD (Eq. B.16).

    With ``m = U W V^T`` it is ``U D V^T``, ``D = diag(1, 1, det(U V^T))`` so
    the result is a proper rotation (det +1) even when ``m`` reflects.  This
    strips scale and shear from a transform's 3x3 part and snaps a noisy
    estimate (as in camera calibration) to a rotation.

    Parameters
    ----------
    m : (..., 3, 3) or (..., 4, 4) array_like
        Matrices; of a 4x4 only the upper-left 3x3 is used.

    Returns
    -------
    (..., 3, 3) ndarray
        Rotation matrices.

    Raises
    ------
    InvalidInputError
        If ``m`` is not (..., 3, 3) or (..., 4, 4) or holds NaN or infinity.
    SingularMatrixError
        If a matrix has rank below 3, so that no rotation is defined.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import maths
    >>> scaled_quarter_turn = [[0, -2, 0], [2, 0, 0], [0, 0, 2]]
    >>> np.round(maths.nearest_rotation(scaled_quarter_turn), 6).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    m = as_float_array(m, "m", trailing=(None, None))
    if m.shape[-2:] not in ((3, 3), (4, 4)):
        raise InvalidInputError(f"m must be (..., 3, 3) or (..., 4, 4), got shape {m.shape}")
    m = m[..., :3, :3]
    u, w, vt = np.linalg.svd(m)
    if np.any(w[..., -1] <= np.finfo(np.float64).eps * w[..., 0] * 8):
        raise SingularMatrixError(
            "matrix has rank below 3 (an axis is scaled to zero), so it has no defined rotation"
        )
    sign = np.sign(np.linalg.det(u @ vt))
    u = u.copy()
    u[..., :, 2] *= sign[..., None]
    return u @ vt
