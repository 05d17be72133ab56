"""Camera calibration of Parent's Appendix B.11 (pinhole camera, no lens distortion).

From ``n >= 6`` non-coplanar 3-D points and the pixels they image, recover the
intrinsics (focal lengths ``fx``, ``fy`` in pixels, principal point ``cx``,
``cy``, optionally a skew) and the extrinsics (world-to-camera rotation ``R``
and translation ``t``) of the projection of Eqs. B.171-B.173.

Conventions
-----------
Pixel coordinates are those an image viewer shows: ``(u, v)`` with the origin
at the top-left *corner* of the image, ``u`` to the right, ``v`` down, so the
top-left pixel's centre is ``(0.5, 0.5)`` and the image spans
``[0, width] x [0, height]``.

The camera frame is the computer-vision one: ``x`` right, ``y`` down (along
``v``), ``z`` forward along the optical axis.  A world point ``X`` has camera
coordinates ``Xc = R X + t`` (Eq. B.172) and projects to ::

    u = fx * Xc/Zc + skew * Yc/Zc + cx
    v = fy * Yc/Zc + cy                                  (Eq. B.173)

i.e. ``[u, v, 1] ~ K [R | t] [X, 1]`` with ``K = [[fx, skew, cx], [0, fy, cy],
[0, 0, 1]]``.  Points in front of the camera have ``Zc > 0``.

Method
------
The book's linear system (Eqs. B.174-B.180) is the direct linear transform:
with ``P = K [R | t]`` each correspondence gives two equations linear in the
twelve entries of ``P``.  Following the errata (B.173-B.183 swap indices), the
system is derived afresh here, and both point sets are first normalised
(Hartley: centroid to the origin, mean distance sqrt(2) in the image and
sqrt(3) in space) so that the SVD is well conditioned.  The null vector is
``P``; an RQ decomposition of its left 3x3 gives ``K`` and ``R`` with signs
fixed so that ``fx, fy > 0`` and ``det R = +1`` (this replaces B.181-B.183).
When skew is not modelled, ``R`` is re-estimated with ``K``'s skew removed and
snapped to the nearest rotation by the quaternion eigenvector method of
B.184-B.188 (:func:`nearest_rotation_quaternion`).  Finally Levenberg-
Marquardt minimises the reprojection error over ``(fx, fy, cx, cy, [skew],
rotation, t)``.
"""

import dataclasses
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..maths import quaternions, skew_matrix
from .._arrays import as_float_array, cross3, describe
from ..errors import DegenerateGeometryError, InvalidInputError

__all__ = [
    "CalibrationResult",
    "MAX_FOCAL_RSD",
    "MAX_POINTS",
    "MIN_POINTS",
    "WARN_FOCAL_RSD",
    "blender_camera_parameters",
    "calibrate",
    "nearest_rotation_quaternion",
    "project",
]

MIN_POINTS = 6
"""Fewest correspondences the DLT accepts: 11 unknowns, two equations per point."""

MAX_POINTS = 100_000
"""Most correspondences :func:`calibrate` accepts.  A camera has 10 or 11
parameters, and a few hundred well-spread points fix them to the pixel noise;
the cap keeps a runaway input (a whole point cloud, a wrong file) from
running for minutes.  Time and memory are linear in the number of points:
100,000 take about two seconds."""

WARN_FOCAL_RSD = 0.01
"""Relative standard deviation of the focal length above which a camera
comes with a warning: 1 % is about the least a lens change shows."""

MAX_FOCAL_RSD = 0.1
"""Relative standard deviation of the focal length above which a camera is
refused.  Beyond it the data admit focal lengths tens of percent away and
the first-order covariance itself stops describing the error (near-coplanar
points with 0.5 px noise reach it at a thickness of a few percent)."""

# A point set whose third principal extent is below this fraction of its first
# is treated as coplanar: the DLT null space is then (at least) 4-dimensional
# in exact arithmetic, and in floating point the "solution" is noise.
_COPLANAR_RTOL = 1e-7
# Relative gap below which the DLT's two smallest singular values are taken as
# equal, i.e. the camera is not determined by the data.
_NULLSPACE_RTOL = 1e-10
# Thickness (third principal extent over the first) below which messages
# name near-coplanarity as the likely cause; decisions use the covariance.
_THIN = 0.1
# Pixel noise (per coordinate) beyond which a refusal suggests RANSAC:
# tracked or hand-placed pixels are good to a pixel or two.
_OUTLIER_SIGMA = 3.0


@dataclass(frozen=True)
class CalibrationResult:
    """A calibrated pinhole camera, as :func:`calibrate` returns it.

    Pixels follow the module's convention (origin at the image's top-left
    corner, ``u`` right, ``v`` down) and the camera frame is the vision one
    (``x`` right, ``y`` down, ``z`` forward), so a world point ``X`` has
    camera coordinates ``Xc = R X + t`` (Eq. B.172) and pixel
    ``[u, v, 1] ~ K Xc`` (Eq. B.173).

    Attributes
    ----------
    K : (3, 3) numpy.ndarray
        Intrinsics ``[[fx, skew, cx], [0, fy, cy], [0, 0, 1]]`` in pixels.
    R : (3, 3) numpy.ndarray
        World-to-camera rotation, ``det R = +1``.
    t : (3,) numpy.ndarray
        World-to-camera translation in world units.
    camera_to_world : (4, 4) numpy.ndarray
        The camera's pose in the vision frame: its columns are the camera
        axes and centre in world coordinates.
    errors : (n,) numpy.ndarray
        Reprojection distance of every input point in pixels (``inf`` for
        points behind the camera).
    rms : float
        Root mean square of ``errors`` over the inliers.
    dlt_rms : float
        The same for the linear (DLT) camera before refinement.
    refined : bool
        Whether Levenberg-Marquardt refined the linear camera.
    iterations : int
        Levenberg-Marquardt iterations spent (0 without refinement).
    width, height : float
        Image size in pixels the pixel coordinates refer to.
    covariance : (p, p) numpy.ndarray
        First-order covariance ``sigma^2 (J^T J)^-1`` of the parameters
        named in ``parameter_names``, from the Jacobian ``J`` of the
        reprojection residuals at the solution; undetermined parameters
        have infinite variance.
    parameter_names : tuple of str
        ``fx, fy, cx, cy, [skew]`` (pixels), ``rotation_x, _y, _z`` (a small
        camera-frame rotation in radians, ``R <- exp([dtheta]_x) R``) and
        ``tx, ty, tz`` (world units).
    sigma : float
        Per-coordinate pixel noise estimated from the residuals,
        ``sqrt(|r|^2 / (2n - p))``.
    center_covariance : (3, 3) numpy.ndarray
        Covariance of the camera centre's world coordinates.
    inliers : (n,) numpy.ndarray of bool
        The points the camera was fitted to (all of them without RANSAC).
    thickness : float
        Third principal extent of the inliers over their first (0 for
        coplanar points).
    warnings : tuple of str
        Messages about a poorly determined camera; empty when it is well
        determined.

    See Also
    --------
    calibrate, project, blender_camera_parameters

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import camera
    >>> points = np.random.default_rng(0).uniform(-1.0, 1.0, size=(12, 3))
    >>> k = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> seen = (points + [0.0, 0.0, 6.0]) @ k.T
    >>> result = camera.calibrate(points, seen[:, :2] / seen[:, 2:], 640, 480)
    >>> (np.round(result.camera_center, 6) + 0.0).tolist()
    [0.0, 0.0, -6.0]
    >>> result.parameter_names[:4], result.inlier_count, result.warnings
    (('fx', 'fy', 'cx', 'cy'), 12, ())
    """

    K: np.ndarray
    R: np.ndarray
    t: np.ndarray
    camera_to_world: np.ndarray
    errors: np.ndarray
    rms: float
    dlt_rms: float
    refined: bool
    iterations: int
    width: float
    height: float
    covariance: np.ndarray
    parameter_names: tuple[str, ...]
    sigma: float
    center_covariance: np.ndarray
    inliers: np.ndarray
    thickness: float
    warnings: tuple[str, ...] = ()

    @property
    def std(self) -> dict[str, float]:
        """Standard deviation of each parameter, by name (see ``parameter_names``)."""
        return {name: float(np.sqrt(self.covariance[i, i])) for i, name in enumerate(self.parameter_names)}

    @property
    def rotation_std(self) -> np.ndarray:
        """Standard deviations (3,) in radians of the small camera-frame rotations about x, y, z."""
        c = self.parameter_names.index("rotation_x")
        return np.sqrt(np.diag(self.covariance)[c:c + 3])

    @property
    def center_std(self) -> np.ndarray:
        """Standard deviations (3,) of the camera centre's world coordinates."""
        return np.sqrt(np.diag(self.center_covariance))

    @property
    def inlier_count(self) -> int:
        """Number of points the camera was fitted to."""
        return int(np.count_nonzero(self.inliers))

    @property
    def fx(self) -> float:
        """Horizontal focal length in pixels, ``K[0, 0]``."""
        return float(self.K[0, 0])

    @property
    def fy(self) -> float:
        """Vertical focal length in pixels, ``K[1, 1]``."""
        return float(self.K[1, 1])

    @property
    def cx(self) -> float:
        """Principal point's ``u`` in pixels, ``K[0, 2]``."""
        return float(self.K[0, 2])

    @property
    def cy(self) -> float:
        """Principal point's ``v`` in pixels, ``K[1, 2]``."""
        return float(self.K[1, 2])

    @property
    def skew(self) -> float:
        """Skew in pixels, ``K[0, 1]`` (0 unless calibrated with ``skew=True``)."""
        return float(self.K[0, 1])

    @property
    def camera_center(self) -> np.ndarray:
        """Camera centre (3,) in world coordinates, ``-R^T t``."""
        return self.camera_to_world[:3, 3].copy()

    @property
    def projection_matrix(self) -> np.ndarray:
        """The (3, 4) matrix ``K [R | t]`` (scaled so its (2, 3) block is R's third row)."""
        return self.K @ np.hstack((self.R, self.t[:, None]))


# ----------------------------------------------------------------------------
# Nearest rotation by the quaternion eigenvector method (B.184-B.188)


def nearest_rotation_quaternion(m: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Rotation closest to a 3x3 matrix in the Frobenius norm (B.184-B.188).

    Eq. B.184 asks for ``min ||m - R||``; with ``C = I`` and ``D = m``
    (columns ``C_i``, ``D_i``, Eq. B.186) this is ``min sum |R C_i - D_i|^2``
    (Eq. B.185).  For a unit quaternion ``q = (q0, qv)`` of ``R``,
    ``R C_i = D_i`` is ``q C_i = D_i q``, which is linear in ``q``:
    ``B_i q = 0`` with ::

        B_i = [[0,           (C_i - D_i)^T ],
               [D_i - C_i,   [C_i + D_i]_x ]]          (Eq. B.187)

    and ``|B_i q| = |R C_i - D_i|`` exactly.  The book prints the lower
    right block as ``[D_i - C_i]_x``, which is not the quaternion product
    (see ERRATA); the sum, derived above, is used here.  The minimiser of
    ``q^T B q`` with ``B = sum B_i^T B_i`` is the eigenvector of the
    smallest eigenvalue, and ``R`` follows from it by the
    quaternion-to-matrix formula Eq. B.59 (B.188 is garbled, per ERRATA).

    Parameters
    ----------
    m : (3, 3) array_like
        A single matrix, e.g. a rotation estimate spoiled by noise; NaN or
        inf raise InvalidInputError.

    Returns
    -------
    R : (3, 3) numpy.ndarray
        The nearest rotation (``det R = +1``).
    q : (4,) numpy.ndarray
        Its unit quaternion in (w, x, y, z) order with ``w >= 0``.

    Raises
    ------
    InvalidInputError
        If ``m`` is not a single finite 3x3 matrix.

    See Also
    --------
    animtools.maths.nearest_rotation

    Examples
    --------
    A quarter turn about z, scaled by 2 and slightly sheared:

    >>> import numpy as np
    >>> from animtools import camera
    >>> m = [[0.0, -2.0, 0.0], [2.0, 0.1, 0.0], [0.0, 0.0, 2.0]]
    >>> rotation, q = camera.nearest_rotation_quaternion(m)
    >>> (np.round(rotation, 3) + 0.0).tolist()
    [[0.025, -1.0, 0.0], [1.0, 0.025, 0.0], [0.0, 0.0, 1.0]]
    >>> (np.round(q, 4) + 0.0).tolist()
    [0.7159, 0.0, 0.0, 0.6982]
    """
    m = as_float_array(m, "m", trailing=(3, 3))
    if m.shape != (3, 3):
        raise InvalidInputError(f"m must be a single 3x3 matrix, got shape {m.shape}")
    b = np.zeros((4, 4))
    for i in range(3):
        c = np.eye(3)[:, i]
        d = m[:, i]
        block = np.zeros((4, 4))
        block[0, 1:] = c - d
        block[1:, 0] = d - c
        # skew_matrix(a) @ b == a x b: B.187's matrix as corrected in ERRATA.
        block[1:, 1:] = skew_matrix(c + d)
        b += block.T @ block
    _, vectors = np.linalg.eigh(b)
    q = vectors[:, 0]
    if q[0] < 0:
        q = -q
    return quaternions.to_matrix(q), q


# ----------------------------------------------------------------------------
# Input checks


def _check_size(width, height):
    for name, value in (("width", width), ("height", height)):
        if not (np.isscalar(value) and np.isfinite(value) and value > 0):
            raise InvalidInputError(f"{name} must be a positive finite number of pixels, got {describe(value)}")
    return float(width), float(height)


def _check_count(values, name):
    """Refuse more than MAX_POINTS rows before anything copies or sorts them."""
    try:
        count = len(values)
    except TypeError:
        return
    if count > MAX_POINTS:
        raise InvalidInputError(
            f"{name} has {count} rows; calibration takes at most {MAX_POINTS} correspondences "
            "(a few hundred well-spread points determine a camera)")


def _thickness(points):
    """Third principal extent over the first: 0 for coplanar points (scale-free)."""
    extent = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    return float(extent[2] / extent[0]) if extent[0] > 0 else 0.0


def _check_correspondences(points_3d, pixels, width, height):
    _check_count(points_3d, "points_3d")
    _check_count(pixels, "pixels")
    points = as_float_array(points_3d, "points_3d", trailing=(3,))
    image = as_float_array(pixels, "pixels", trailing=(2,))
    if points.ndim != 2:
        raise InvalidInputError(f"points_3d must be (n, 3), got shape {points.shape}")
    if image.ndim != 2:
        raise InvalidInputError(f"pixels must be (n, 2), got shape {image.shape}")
    if image.shape[0] != points.shape[0]:
        raise InvalidInputError(
            f"pixels ({image.shape[0]}) must have one row per 3-D point ({points.shape[0]})")
    _check_pixels_in_view(image, width, height)
    n = points.shape[0]
    if n < MIN_POINTS:
        raise DegenerateGeometryError(
            f"calibration needs at least {MIN_POINTS} points (11 unknowns, 2 equations each), got {n}")
    distinct = np.unique(points, axis=0).shape[0]
    if distinct < n:
        raise DegenerateGeometryError(
            f"points_3d has {n - distinct} repeated point(s); each 3-D point must appear once")
    centred = points - points.mean(axis=0)
    extent = np.linalg.svd(centred, compute_uv=False)
    if extent[0] == 0 or extent[1] <= _COPLANAR_RTOL * extent[0]:
        raise DegenerateGeometryError("points_3d are colinear; calibration needs non-coplanar points")
    if extent[2] <= _COPLANAR_RTOL * extent[0]:
        raise DegenerateGeometryError(
            "points_3d are coplanar; a single view of a plane does not determine the camera "
            "(add points off the plane)")
    spread = np.linalg.svd(image - image.mean(axis=0), compute_uv=False)
    if spread[0] == 0 or spread[1] <= _COPLANAR_RTOL * spread[0]:
        raise DegenerateGeometryError("pixels are colinear (or all equal); they cannot come from a camera")
    return points, image


def _check_pixels_in_view(image, width, height):
    """Pixels must be where a camera could have seen them: in the image, give or take its size."""
    low, high = -np.array([width, height]), 2.0 * np.array([width, height])
    outside = np.any((image < low) | (image > high), axis=1)
    if np.any(outside):
        index = int(np.argmax(outside))
        raise InvalidInputError(
            f"{int(np.count_nonzero(outside))} pixel(s) lie more than an image size outside the "
            f"{width:g} x {height:g} image, the first ({image[index, 0]:g}, {image[index, 1]:g}) at row "
            f"{index + 1}; pixels count from the image's top-left corner")


def _check_options(ransac_threshold, ransac_iterations, warn_focal_rsd, max_focal_rsd):
    if ransac_threshold is not None and not (np.isscalar(ransac_threshold) and np.isfinite(ransac_threshold)
                                             and ransac_threshold > 0):
        raise InvalidInputError(f"ransac_threshold must be a positive number of pixels or None, "
                                f"got {describe(ransac_threshold)}")
    if not (isinstance(ransac_iterations, (int, np.integer)) and 1 <= ransac_iterations <= 1_000_000):
        raise InvalidInputError(f"ransac_iterations must be an integer from 1 to 1000000, got {describe(ransac_iterations)}")
    for name, value in (("warn_focal_rsd", warn_focal_rsd), ("max_focal_rsd", max_focal_rsd)):
        if not (np.isscalar(value) and value > 0) or np.isnan(value):
            raise InvalidInputError(f"{name} must be a positive fraction (inf disables it), got {describe(value)}")


# ----------------------------------------------------------------------------
# Linear solution (Eqs. B.174-B.180, derived afresh)


def _normaliser(points):
    """Similarity taking ``points`` (n, d) to centroid 0, mean distance sqrt(d) (Hartley)."""
    d = points.shape[1]
    centroid = points.mean(axis=0)
    centred = points - centroid
    # Squares of coordinates near 1e200 (or 1e-200) would overflow (underflow).
    largest = np.max(np.abs(centred))
    mean_distance = largest * np.mean(np.sqrt(np.sum((centred / largest) ** 2, axis=1)))
    scale = np.sqrt(d) / mean_distance
    transform = np.eye(d + 1)
    transform[:d, :d] *= scale
    transform[:d, d] = -scale * centroid
    return transform


def _homogeneous(points):
    return np.concatenate((points, np.ones(points.shape[:-1] + (1,))), axis=-1)


def _dlt_system(x, uv):
    """The (..., 2n, 12) DLT matrix of homogeneous points ``x`` (..., n, 4) and pixels ``uv`` (..., n, 3).

    With ``P``'s rows ``p1, p2, p3``, ``u = p1.X / p3.X`` and ``v = p2.X / p3.X``
    give the two homogeneous equations ``p1.X - u p3.X = 0`` and
    ``p2.X - v p3.X = 0`` (the content of Eq. B.174 with the products of
    Eq. B.176 as unknowns).
    """
    shape = x.shape[:-2]
    n = x.shape[-2]
    a = np.zeros(shape + (n, 2, 12))
    a[..., 0, 0:4] = x
    a[..., 0, 8:12] = -uv[..., 0:1] * x
    a[..., 1, 4:8] = x
    a[..., 1, 8:12] = -uv[..., 1:2] * x
    return a.reshape(shape + (2 * n, 12))


def _triangle(a):
    """The triangular factor of ``a = Q R``: ``R`` has ``a``'s singular values and right vectors.

    For a tall ``a`` the SVD of the small ``R`` costs a fraction of a thin
    SVD (which also forms the tall left factor), and unlike ``a^T a`` it
    does not square the condition number.
    """
    return np.linalg.qr(a, mode="r") if a.shape[0] > a.shape[1] else a


def _dlt(points, image):
    """3x4 projection matrix ``P`` (up to scale) from the normalised DLT system.

    ``P`` is the right singular vector of the smallest singular value, so no
    entry needs fixing to 1 (the book's division by ``t_3``, Eq. B.178, fails
    when the world origin lies in the camera's focal plane).  Time and memory
    are linear in the number of points (see :func:`_triangle`).
    """
    t3 = _normaliser(points)
    t2 = _normaliser(image)
    a = _dlt_system(_homogeneous(points) @ t3.T, _homogeneous(image) @ t2.T)
    _, singular, vt = np.linalg.svd(_triangle(a))
    if singular[-2] <= _NULLSPACE_RTOL * singular[0]:
        raise DegenerateGeometryError(
            "the correspondences do not determine a unique camera (the points lie on a critical "
            "configuration, e.g. a twisted cubic through the camera centre)")
    p_normalised = vt[-1].reshape(3, 4)
    return np.linalg.solve(t2, p_normalised @ t3)


def _rq(m):
    """``m = K Q`` with ``K`` upper triangular (positive diagonal) and ``Q`` orthogonal."""
    flip = np.eye(3)[::-1]
    q, r = np.linalg.qr((flip @ m).T)
    k = flip @ r.T @ flip
    rotation = flip @ q.T
    signs = np.sign(np.diag(k))
    signs[signs == 0] = 1.0
    return k * signs, signs[:, None] * rotation


class _BehindCamera(Exception):
    """The linear camera puts points behind it; :func:`_linear_camera` explains why."""

    def __init__(self, behind):
        super().__init__(behind)
        self.behind = behind


def _decompose(p, points, skew):
    """``K, R, t`` from a DLT projection matrix (replaces Eqs. B.180-B.183)."""
    m = p[:, :3]
    singular = np.linalg.svd(m, compute_uv=False)
    if singular[-1] <= 1e-12 * singular[0]:
        raise DegenerateGeometryError("the fitted projection is singular: the pixels do not come from a camera")
    # K has a positive diagonal and R is a proper rotation, so det(M) = det(K)
    # det(R) is positive for the right overall sign of the null vector.
    p = p * np.sign(np.linalg.det(m))
    k, rotation = _rq(p[:, :3])
    scale = k[2, 2]
    # Exact zeros below the diagonal (QR leaves -0.0 there).
    k = np.triu(k / scale) + 0.0
    depth = _homogeneous(points) @ p[2]
    if np.any(depth <= 0):
        raise _BehindCamera(int(np.count_nonzero(depth <= 0)))
    if not skew:
        # The RQ rotation absorbs any skew in the data; without skew in the
        # model the matrix K^-1 M is no longer orthogonal, so it is snapped
        # as B.182-B.184 do for the book's non-orthonormal estimate.
        k[0, 1] = 0.0
        rotation, _ = nearest_rotation_quaternion(np.linalg.solve(k, p[:, :3] / scale))
    t = np.linalg.solve(k, p[:, 3] / scale)
    return k, rotation, t


# ----------------------------------------------------------------------------
# Projection and refinement


def _project(points, k, rotation, t):
    xc = points @ rotation.T + t
    z = xc[:, 2]
    a = xc[:, 0] / z
    b = xc[:, 1] / z
    return np.stack((k[0, 0] * a + k[0, 1] * b + k[0, 2], k[1, 1] * b + k[1, 2]), axis=1), xc


def project(points_3d: npt.ArrayLike, result: CalibrationResult) -> np.ndarray:
    """Pixels of world points seen through a calibrated camera (Eq. B.173).

    ``Xc = R X + t`` and ``[u, v, 1] ~ K Xc``, in the module's pixel
    convention: origin at the image's top-left corner, ``u`` right, ``v``
    down, top-left pixel centre at (0.5, 0.5).

    Parameters
    ----------
    points_3d : (..., 3) array_like
        World positions; NaN or inf raise InvalidInputError.
    result : CalibrationResult
        The camera, from :func:`calibrate`.

    Returns
    -------
    (..., 2) numpy.ndarray
        Pixel coordinates ``(u, v)`` of each point.

    Raises
    ------
    InvalidInputError
        If ``points_3d`` does not end in 3 or holds NaN or inf.
    DegenerateGeometryError
        If a point lies on or behind the camera plane (``Zc <= 0``), where
        its projection would be mirrored.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import camera
    >>> points = np.random.default_rng(0).uniform(-1.0, 1.0, size=(12, 3))
    >>> k = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> seen = (points + [0.0, 0.0, 6.0]) @ k.T
    >>> result = camera.calibrate(points, seen[:, :2] / seen[:, 2:], 640, 480)
    >>> pixels = camera.project([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], result)
    >>> (np.round(pixels, 6) + 0.0).tolist()
    [[320.0, 240.0], [453.333333, 240.0]]
    """
    points = as_float_array(points_3d, "points_3d", trailing=(3,))
    flat = points.reshape(-1, 3)
    pixels, xc = _project(flat, result.K, result.R, result.t)
    if np.any(xc[:, 2] <= 0):
        raise DegenerateGeometryError(
            f"{int(np.count_nonzero(xc[:, 2] <= 0))} point(s) lie on or behind the camera plane")
    return pixels.reshape(points.shape[:-1] + (2,))


def _residuals(points, image, k, rotation, t):
    predicted, _ = _project(points, k, rotation, t)
    return (predicted - image).ravel()


def _jacobian(points, k, rotation, t, skew):
    """d(residuals)/d(fx, fy, cx, cy, [skew], dtheta, t) with ``R <- exp([dtheta]_x) R``."""
    n = points.shape[0]
    rotated = points @ rotation.T
    xc = rotated + t
    x, y, z = xc[:, 0], xc[:, 1], xc[:, 2]
    a, b = x / z, y / z
    fx, s, fy = k[0, 0], k[0, 1], k[1, 1]
    # d(u, v)/d(Xc): rows of the 2x3 projection derivative per point.
    du = np.stack((fx / z, s / z, -(fx * x + s * y) / z ** 2), axis=1)
    dv = np.stack((np.zeros(n), fy / z, -fy * y / z ** 2), axis=1)
    # d(Xc)/d(dtheta) = -[R X]_x, and -du^T [R X]_x is the row (R X) x du.
    du_rot = cross3(rotated, du)
    dv_rot = cross3(rotated, dv)
    columns = 10 + (1 if skew else 0)
    jac = np.zeros((2 * n, columns))
    jac[0::2, 0] = a
    jac[1::2, 1] = b
    jac[0::2, 2] = 1.0
    jac[1::2, 3] = 1.0
    c = 4
    if skew:
        jac[0::2, 4] = b
        c = 5
    jac[0::2, c:c + 3] = du_rot
    jac[1::2, c:c + 3] = dv_rot
    jac[0::2, c + 3:c + 6] = du
    jac[1::2, c + 3:c + 6] = dv
    return jac


def _rotation_step(dtheta):
    """``exp([dtheta]_x)`` by Rodrigues' formula ``I + sin(a) K + (1 - cos(a)) K^2`` (cf. Eq. B.42).

    Written out rather than through the checked quaternion routines: LM
    calls it for every trial step, hundreds of times on hard data.
    """
    angle = float(np.sqrt(dtheta @ dtheta))
    if angle == 0.0:
        return np.eye(3)
    if not np.isfinite(angle):
        # A non-finite trial step: skew_matrix refuses NaN, and Rodrigues'
        # formula would give all NaN, which fails the trial's depth test.
        return np.full((3, 3), np.nan)
    k = skew_matrix(dtheta / angle)
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


def _apply_step(k, rotation, t, step, skew):
    k = k.copy()
    k[0, 0] += step[0]
    k[1, 1] += step[1]
    k[0, 2] += step[2]
    k[1, 2] += step[3]
    c = 4
    if skew:
        k[0, 1] += step[4]
        c = 5
    rotation = _rotation_step(step[c:c + 3]) @ rotation
    return k, rotation, t + step[c + 3:c + 6]


def _levenberg_marquardt(points, image, k, rotation, t, skew, max_iterations=200):
    """Minimise the squared reprojection error; each accepted step lowers it.

    Marquardt's scaling (damping ``diag(J^T J)``) makes the step independent
    of the parameters' units: focal lengths in thousands of pixels sit beside
    rotation angles in radians.  The rotation is updated multiplicatively so
    it stays exactly orthogonal.
    """
    residual = _residuals(points, image, k, rotation, t)
    cost = residual @ residual
    damping = 1e-3
    iterations = 0
    for iterations in range(1, max_iterations + 1):
        jac = _jacobian(points, k, rotation, t, skew)
        normal = jac.T @ jac
        gradient = jac.T @ residual
        if np.max(np.abs(gradient)) <= 1e-14 * max(1.0, cost):
            break
        diagonal = np.maximum(np.diag(normal), 1e-300)
        improved = False
        while damping < 1e16:
            try:
                step = -np.linalg.solve(normal + damping * np.diag(diagonal), gradient)
            except np.linalg.LinAlgError:
                damping *= 10.0
                continue
            trial = _apply_step(k, rotation, t, step, skew)
            predicted, xc = _project(points, *trial)
            if np.all(xc[:, 2] > 0):
                trial_residual = (predicted - image).ravel()
                trial_cost = trial_residual @ trial_residual
                if trial_cost < cost:
                    improved = True
                    break
            damping *= 10.0
        if not improved:
            break
        k, rotation, t = trial
        relative = (cost - trial_cost) / max(cost, 1e-300)
        residual, cost = trial_residual, trial_cost
        damping = max(damping / 10.0, 1e-12)
        if relative < 1e-14 or cost == 0.0:
            break
    return k, rotation, t, iterations


# ----------------------------------------------------------------------------
# Uncertainty


def _parameter_names(skew):
    return ("fx", "fy", "cx", "cy") + (("skew",) if skew else ()) + (
        "rotation_x", "rotation_y", "rotation_z", "tx", "ty", "tz")


def _covariance(points, image, k, rotation, t, skew):
    """Gauss-Newton covariance ``sigma^2 (J^T J)^-1`` of the parameters, and ``sigma``.

    ``J`` is the Jacobian of the stacked residuals at the solution (the one
    the refinement uses) and ``sigma^2 = |r|^2 / (2n - p)`` the unbiased
    estimate of the per-coordinate pixel noise, so the covariance is the
    first-order spread of the least-squares estimate under independent
    Gaussian pixel noise.  Columns are scaled to unit norm before the SVD
    (focal lengths in pixels sit beside angles in radians); directions whose
    singular value falls below 1e-12 of the largest are undetermined, and
    every parameter they touch gets infinite variance.
    """
    jac = _jacobian(points, k, rotation, t, skew)
    residual = _residuals(points, image, k, rotation, t)
    dof = jac.shape[0] - jac.shape[1]
    sigma2 = float(residual @ residual) / dof
    scale = np.linalg.norm(jac, axis=0)
    scale[scale == 0] = 1.0
    _, singular, vt = np.linalg.svd(_triangle(jac / scale))
    determined = singular > 1e-12 * singular[0]
    inverse = (vt[determined].T / singular[determined] ** 2) @ vt[determined]
    covariance = sigma2 * inverse / np.outer(scale, scale)
    if not np.all(determined):
        loose = np.any(np.abs(vt[~determined]) > 1e-8, axis=0)
        covariance[loose, :] = np.inf
        covariance[:, loose] = np.inf
    return covariance, float(np.sqrt(sigma2))


def _center_covariance(covariance, rotation, t, skew):
    """Covariance of the camera centre ``C = -R^T t`` by first-order propagation.

    With ``R <- exp([dtheta]_x) R``, ``C`` moves by ``-R^T [t]_x dtheta - R^T dt``.
    """
    c = 5 if skew else 4
    block = covariance[c:c + 6, c:c + 6]
    # A translation that overflowed to inf (scenes near 1e308 units) leaves
    # the centre unbounded; skew_matrix would refuse it.
    if not (np.all(np.isfinite(block)) and np.all(np.isfinite(t))):
        return np.full((3, 3), np.inf)
    jac = np.hstack((-rotation.T @ skew_matrix(t), -rotation.T))
    return jac @ block @ jac.T


# ----------------------------------------------------------------------------
# Robust estimation (RANSAC)


def _minimal_samples(rng, n, count):
    """``count`` rows of MIN_POINTS distinct indices in ``range(n)``, drawn uniformly."""
    samples = rng.integers(0, n, size=(count, MIN_POINTS))
    while True:
        ordered = np.sort(samples, axis=1)
        repeated = np.any(ordered[:, 1:] == ordered[:, :-1], axis=1)
        if not np.any(repeated):
            return samples
        samples[repeated] = rng.integers(0, n, size=(int(np.count_nonzero(repeated)), MIN_POINTS))


def _ransac(points, image, threshold, iterations, confidence, rng):
    """Inlier mask of the best camera found by RANSAC on minimal DLT sets (MSAC score).

    Each hypothesis is the DLT of MIN_POINTS random correspondences (Hartley
    normalised with the whole set's similarities, so every hypothesis is as
    well conditioned as the full solve).  A point is an inlier when it lies
    in front of the hypothesis and reprojects within ``threshold`` pixels.
    Hypotheses are scored by the truncated squared error (Torr and
    Zisserman's MSAC), which separates cameras with equal inlier counts.
    The number of draws adapts to the best inlier fraction ``w`` found so
    far: ``log(1 - confidence) / log(1 - w^6)``, capped at ``iterations``.
    """
    n = points.shape[0]
    t3, t2 = _normaliser(points), _normaliser(image)
    world = _homogeneous(points)
    x = world @ t3.T
    uv = _homogeneous(image) @ t2.T
    back = np.linalg.inv(t2)
    limit = threshold * threshold
    best_score, best_mask = np.inf, None
    needed, done = iterations, 0
    # Hypotheses are scored in chunks so memory stays near 2e6 points.
    chunk = int(max(1, min(512, 2_000_000 // n)))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        while done < needed:
            m = min(chunk, needed - done)
            samples = _minimal_samples(rng, n, m)
            _, _, vt = np.linalg.svd(_dlt_system(x[samples], uv[samples]))
            p = back @ vt[:, -1].reshape(m, 3, 4) @ t3
            p *= np.sign(np.linalg.det(p[:, :, :3]))[:, None, None]
            h = np.einsum("mij,nj->mni", p, world)
            depth = h[..., 2]
            error2 = np.sum((h[..., :2] / depth[..., None] - image) ** 2, axis=-1)
            inlier = (depth > 0) & (error2 < limit)
            score = np.sum(np.where(inlier, error2, limit), axis=1)
            best = int(np.argmin(score))
            if score[best] < best_score:
                best_score, best_mask = score[best], inlier[best]
            done += m
            fraction = np.count_nonzero(best_mask) / n
            if fraction >= 1.0:
                break
            if fraction > 0.0:
                draws = np.log1p(-confidence) / np.log1p(-fraction ** MIN_POINTS)
                needed = int(min(iterations, max(done, np.ceil(draws))))
    return best_mask


# ----------------------------------------------------------------------------
# Public entry point


def _pose(rotation, t):
    pose = np.eye(4)
    pose[:3, :3] = rotation.T
    pose[:3, 3] = -rotation.T @ t
    return pose


def _fit(points, image, skew, refine):
    """DLT, decomposition and (optionally) refinement: ``k, R, t, iterations, dlt_rms``."""
    k, rotation, t = _decompose(_dlt(points, image), points, skew)
    dlt_errors = np.linalg.norm(_project(points, k, rotation, t)[0] - image, axis=1)
    iterations = 0
    if refine:
        k, rotation, t, iterations = _levenberg_marquardt(points, image, k, rotation, t, skew)
    return k, rotation, t, iterations, float(np.sqrt(np.mean(dlt_errors ** 2)))


def _focal_rsd(covariance, k):
    """Largest standard deviation of ``fx, cx`` over ``fx`` and of ``fy, cy`` over ``fy``.

    Over the focal length, a principal point error is the angle (radians)
    by which it turns the view, so the four figures share one scale: that
    of a relative error of the focal length.  Near-degenerate data often
    leave the principal point far looser than the focal length.
    """
    std = np.sqrt(np.diag(covariance)[:4])
    return float(max(std[0] / k[0, 0], std[1] / k[1, 1], std[2] / k[0, 0], std[3] / k[1, 1]))


def _noise_bound_factor(dof):
    """``sqrt(dof / chi2_0.05(dof))``: the 95 % upper confidence bound of sigma over its estimate.

    The noise ``sigma`` is estimated from ``dof = 2n - p`` residuals, and
    with few of them the fit absorbs part of the noise, so the estimate (and
    every standard deviation scaled by it) can be several times too small.
    Decisions therefore use the bound.  The chi-squared quantile is exact
    for 1 and 2 degrees of freedom and the Wilson-Hilferty cube beyond, whose
    factor errs on the safe side: 3.5 % high at 3, under 0.5 % from 6 on.
    """
    if dof == 1:
        quantile = 0.0039321
    elif dof == 2:
        quantile = -2.0 * np.log(0.95)
    else:
        a = 2.0 / (9.0 * dof)
        quantile = dof * (1.0 - a - 1.6448536 * np.sqrt(a)) ** 3
    return float(np.sqrt(dof / quantile))


def _outlier_hint(sigma, ransac_threshold):
    """A pointer to RANSAC when the residuals are far beyond hand-placed or tracked pixel noise."""
    if ransac_threshold is None and sigma > _OUTLIER_SIGMA:
        return f"; the residuals ({sigma:.2g} px per coordinate) suggest gross outliers: use RANSAC"
    return ""


def _geometry_hint(thickness):
    if thickness < _THIN:
        return (f"the points are nearly coplanar (their thickness is {thickness:.2g} of their extent): "
                "add points well off their plane")
    return "spread the points over more of the image and more depth"


def _fit_or_explain(points, image, skew, refine, height):
    """:func:`_fit`, with a refusal that names the real cause when the linear camera has points behind it.

    Two data sets put points behind the best linear camera: pixels with v
    pointing up (the mirror image of a real view), and correspondences that
    do not determine a camera at all (near-coplanar points, whose DLT null
    space is nearly two-dimensional, or mismatched pixels).  The v axis is
    blamed only when the mirrored pixels give a camera in front of every
    point whose focal length is determined (relative standard deviation
    within MAX_FOCAL_RSD, whatever the caller accepts).
    """
    try:
        return _fit(points, image, skew, refine)
    except _BehindCamera as error:
        behind = error.behind
    n = points.shape[0]
    mirrored = image * (1.0, -1.0) + (0.0, height)
    try:
        k, rotation, t, _, _ = _fit(points, mirrored, skew, True)
        covariance, _ = _covariance(points, mirrored, k, rotation, t, skew)
        factor = _noise_bound_factor(2 * n - covariance.shape[0])
        mirror_fits = _focal_rsd(covariance, k) * factor <= MAX_FOCAL_RSD
    except (_BehindCamera, DegenerateGeometryError, np.linalg.LinAlgError):
        mirror_fits = False
    if mirror_fits:
        raise DegenerateGeometryError(
            f"the best linear camera puts {behind} of {n} points behind it, and the pixels mirrored "
            "top to bottom fit a camera: use v pointing down (origin at the top-left corner)")
    raise DegenerateGeometryError(
        f"the best linear camera puts {behind} of {n} points behind it: the correspondences do not "
        f"determine a camera; {_geometry_hint(_thickness(points))}, and check that each pixel belongs "
        "to its point (gross outliers: use RANSAC)")


def _solver_unit(world):
    """Power of two near the largest coordinate: the unit the camera is solved in.

    Dividing by a power of two is exact, and coordinates near 1 keep depths
    and their squares in the Jacobian far from overflow whatever the scene's
    units; ``Xc = R X + t`` then holds with ``t`` in the same unit.
    """
    return 2.0 ** np.round(np.log2(np.max(np.abs(world))))


def _ransac_inliers(points, image, width, height, ransac_threshold, ransac_iterations, seed):
    """Inlier mask of the RANSAC camera, refused when too few or degenerate points fit it."""
    rng = np.random.default_rng(seed)
    mask = _ransac(points, image, float(ransac_threshold), int(ransac_iterations), 0.999, rng)
    if np.count_nonzero(mask) < MIN_POINTS:
        raise DegenerateGeometryError(
            f"RANSAC found no camera that fits {MIN_POINTS} or more of the {points.shape[0]} points within "
            f"{ransac_threshold:g} px; raise the threshold or check the correspondences")
    _check_correspondences(points[mask], image[mask], width, height)
    return mask


def _settle_inliers(points, image, mask, camera, ransac_threshold, refine, skew):
    """Re-select the inliers with the fitted camera and refit until they no longer change.

    The inliers of the refined camera may differ from those of the minimal
    set that found it; a few rounds at most make them agree.  ``camera`` is
    ``(K, R, t)``; returns the final mask, camera and the refinement
    iterations spent.
    """
    k, rotation, t = camera
    iterations = 0
    for _ in range(10):
        predicted, xc = _project(points, k, rotation, t)
        error = np.linalg.norm(predicted - image, axis=1)
        new_mask = (xc[:, 2] > 0) & (error < ransac_threshold)
        if np.array_equal(new_mask, mask) or np.count_nonzero(new_mask) < MIN_POINTS:
            break
        mask = new_mask
        if refine:
            k, rotation, t, more = _levenberg_marquardt(points[mask], image[mask], k, rotation, t, skew)
            iterations += more
    return mask, (k, rotation, t), iterations


def _translation_in_world_units(covariance, unit):
    """``covariance`` (modified in place) with the translation's rows and columns in world units."""
    translation = slice(covariance.shape[0] - 3, None)
    covariance[translation, :] *= unit
    covariance[:, translation] *= unit
    return covariance


def _judge_conditioning(result, rsd, warn_focal_rsd, max_focal_rsd, ransac_threshold):
    """``result``, refused beyond ``max_focal_rsd`` and given a warning beyond ``warn_focal_rsd``.

    ``rsd`` is the focal length's relative standard deviation at the pixel
    noise's 95 % upper bound (:func:`_focal_rsd`, :func:`_noise_bound_factor`).
    """
    if not rsd <= max_focal_rsd:
        raise DegenerateGeometryError(
            f"the points do not determine the camera: {_describe_uncertainty(result)}; the focal length "
            f"may be {100 * rsd:.2g} % off (1 sigma at the noise's 95 % bound), beyond the "
            f"{100 * max_focal_rsd:g} % the calibration accepts; {_geometry_hint(result.thickness)}"
            f"{_outlier_hint(result.sigma, ransac_threshold)}")
    if not rsd <= warn_focal_rsd:
        message = (f"the camera is poorly determined: {_describe_uncertainty(result)}; the focal length "
                   f"may be {100 * rsd:.2g} % off (1 sigma at the noise's 95 % bound); "
                   f"{_geometry_hint(result.thickness)}")
        result = dataclasses.replace(result, warnings=(message,))
    return result


def calibrate(points_3d: npt.ArrayLike, pixels: npt.ArrayLike, width: float, height: float,
              refine: bool = True, skew: bool = False, *, ransac_threshold: float | None = None,
              ransac_iterations: int = 2000, seed: int | None = 0, warn_focal_rsd: float = WARN_FOCAL_RSD,
              max_focal_rsd: float = MAX_FOCAL_RSD) -> CalibrationResult:
    """Calibrate a pinhole camera from 3-D points and their pixels (B.11).

    The linear solution is the Hartley-normalised DLT (Eqs. B.174-B.180),
    decomposed by RQ into ``K`` and ``R`` with ``fx, fy > 0`` and
    ``det R = +1``; with ``skew=False`` the skew is dropped and ``R`` snapped
    to the nearest rotation by the quaternion eigenvector method
    (B.184-B.188, :func:`nearest_rotation_quaternion`).  With ``refine``,
    Levenberg-Marquardt then minimises the sum of squared pixel distances
    over ``(fx, fy, cx, cy, [skew], R, t)``, accepting only steps that lower
    it, so ``rms <= dlt_rms``.

    Parameters
    ----------
    points_3d : (n, 3) array_like
        World positions, ``6 <= n <= MAX_POINTS``, distinct and not
        coplanar; NaN or inf raise InvalidInputError.
    pixels : (n, 2) array_like
        Where each point appears, ``(u, v)`` with the origin at the image's
        top-left corner, ``u`` right and ``v`` down (the top-left pixel's
        centre is (0.5, 0.5)).
    width, height : float
        Image size in pixels.
    refine : bool, optional
        Refine the linear camera by Levenberg-Marquardt (default True).
    skew : bool, optional
        Model a skew ``K[0, 1]`` (default False: a Blender camera has none).
    ransac_threshold : float or None, optional
        Reprojection distance in pixels within which a point counts as an
        inlier; None (the default) fits every point.
    ransac_iterations : int, optional
        Most RANSAC draws of minimal sets, from 1 to 1,000,000.
    seed : int or None, optional
        Seed of ``numpy.random.default_rng`` for RANSAC, so a result is
        reproducible.
    warn_focal_rsd : float, optional
        Focal length relative standard deviation beyond which the result
        carries a warning (:data:`WARN_FOCAL_RSD`; inf disables it).
    max_focal_rsd : float, optional
        The same beyond which the camera is refused (:data:`MAX_FOCAL_RSD`).

    Returns
    -------
    CalibrationResult
        The camera with its reprojection errors, covariance and warnings.

    Raises
    ------
    DegenerateGeometryError
        For fewer than 6 points, repeated, colinear or coplanar points,
        colinear pixels, a camera the data leave undetermined (including a
        focal length too uncertain), a fit that puts points behind the
        camera, or a RANSAC run that finds fewer than 6 inliers.
    InvalidInputError
        For bad shapes, non-finite values, more than ``MAX_POINTS`` points,
        pixels far outside the image, bad options or a pixel count that does
        not match the points.

    See Also
    --------
    project, blender_camera_parameters, CalibrationResult

    Notes
    -----
    Conditioning: the result carries the covariance ``sigma^2 (J^T J)^-1``
    of its parameters (see :class:`CalibrationResult`).  The focal length's
    relative standard deviation ``std(f) / f`` (the larger of ``fx`` and
    ``fy``, principal point errors over the focal length included, with the
    pixel noise at the 95 % upper confidence bound of its estimate, which
    matters for few points) decides: beyond ``max_focal_rsd`` the camera is
    refused, since the data then admit focal lengths far from the one
    returned (the case of near-coplanar points); beyond ``warn_focal_rsd``
    it is returned with a warning in ``result.warnings`` that states the
    uncertainties.

    Robust mode: with ``ransac_threshold`` the camera is first found by
    RANSAC over minimal sets of 6 points, then fitted to its inliers,
    refined, and the inliers re-selected with the refined camera until they
    no longer change.  ``result.inliers`` marks them; ``rms``, ``dlt_rms``
    and the covariance refer to the inliers, ``errors`` to every point
    (``inf`` for points behind the camera).

    Examples
    --------
    Twelve points seen by a camera with an 800 px focal length, looking down
    +z from 6 units away:

    >>> import numpy as np
    >>> from animtools import camera
    >>> points = np.random.default_rng(0).uniform(-1.0, 1.0, size=(12, 3))
    >>> k = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> seen = (points + [0.0, 0.0, 6.0]) @ k.T
    >>> pixels = seen[:, :2] / seen[:, 2:]
    >>> result = camera.calibrate(points, pixels, 640, 480)
    >>> [round(v, 6) for v in (result.fx, result.fy, result.cx, result.cy)]
    [800.0, 800.0, 320.0, 240.0]
    >>> (np.round(result.t, 6) + 0.0).tolist()
    [0.0, 0.0, 6.0]

    Two mismatched pixels: RANSAC sets them aside.

    >>> wrong = pixels.copy()
    >>> wrong[:2] += [[40.0, -25.0], [-30.0, 50.0]]
    >>> robust = camera.calibrate(points, wrong, 640, 480, ransac_threshold=2.0)
    >>> robust.inlier_count, round(robust.fx, 6)
    (10, 800.0)

    Half-pixel noise on so few points leaves the focal length uncertain to
    about 1 %, and the result says so:

    >>> noisy = pixels + np.random.default_rng(1).normal(scale=0.5, size=pixels.shape)
    >>> rough = camera.calibrate(points, noisy, 640, 480)
    >>> round(rough.fx), round(rough.std["fx"])
    (785, 7)
    >>> rough.warnings[0].split(":")[0]
    'the camera is poorly determined'
    """
    width, height = _check_size(width, height)
    _check_options(ransac_threshold, ransac_iterations, warn_focal_rsd, max_focal_rsd)
    world, image = _check_correspondences(points_3d, pixels, width, height)
    unit = _solver_unit(world)
    points = world / unit
    if ransac_threshold is None:
        mask = np.ones(points.shape[0], dtype=bool)
    else:
        mask = _ransac_inliers(points, image, width, height, ransac_threshold, ransac_iterations, seed)
    k, rotation, t, iterations, dlt_rms = _fit_or_explain(points[mask], image[mask], skew, refine, height)
    if ransac_threshold is not None:
        mask, (k, rotation, t), more = _settle_inliers(points, image, mask, (k, rotation, t), ransac_threshold,
                                                       refine, skew)
        iterations += more
    inlier_points, inlier_image = points[mask], image[mask]
    covariance, sigma = _covariance(inlier_points, inlier_image, k, rotation, t, skew)
    thickness = _thickness(inlier_points)
    t = t * unit
    with np.errstate(over="ignore"):  # variances beyond 1e308 (scenes in 1e150 units) become inf
        covariance = _translation_in_world_units(covariance, unit)
        result = _result(k, rotation, t, world, image, mask, covariance, sigma, thickness, dlt_rms, refine,
                         iterations, width, height, skew, ())
    rsd = _focal_rsd(covariance, k) * _noise_bound_factor(2 * inlier_points.shape[0] - covariance.shape[0])
    return _judge_conditioning(result, rsd, warn_focal_rsd, max_focal_rsd, ransac_threshold)


def _result(k, rotation, t, points, image, mask, covariance, sigma, thickness, dlt_rms, refine, iterations,
            width, height, skew, warnings):
    predicted, xc = _project(points, k, rotation, t)
    errors = np.linalg.norm(predicted - image, axis=1)
    errors[xc[:, 2] <= 0] = np.inf
    return CalibrationResult(
        K=k, R=rotation, t=t, camera_to_world=_pose(rotation, t), errors=errors,
        rms=float(np.sqrt(np.mean(errors[mask] ** 2))), dlt_rms=dlt_rms, refined=bool(refine),
        iterations=iterations, width=width, height=height, covariance=covariance,
        parameter_names=_parameter_names(skew), sigma=sigma,
        center_covariance=_center_covariance(covariance, rotation, t, skew), inliers=mask,
        thickness=thickness, warnings=warnings)


def _describe_uncertainty(result):
    """The 1-sigma uncertainties in words, for warnings and refusals."""
    std = result.std
    center = np.sqrt(np.diag(result.center_covariance))
    rotation = np.degrees(result.rotation_std)
    return (f"fx {result.fx:.4g} \u00b1 {std['fx']:.2g} px ({100 * std['fx'] / result.fx:.2g} %), "
            f"fy {result.fy:.4g} \u00b1 {std['fy']:.2g} px ({100 * std['fy'] / result.fy:.2g} %), "
            f"principal point \u00b1 ({std['cx']:.2g}, {std['cy']:.2g}) px, "
            f"camera position \u00b1 {np.sqrt(np.sum(center ** 2)):.2g} world units, "
            f"rotation \u00b1 {np.sqrt(np.sum(rotation ** 2)):.2g}\u00b0 (1 sigma, pixel noise "
            f"{result.sigma:.2g} px)")


# ----------------------------------------------------------------------------
# Blender camera terms

# Blender's camera frame: x right, y up, looking down -z; the vision frame has
# y down and z forward, so the two differ by a half turn about x.
_VISION_TO_BLENDER = np.diag([1.0, -1.0, -1.0, 1.0])


def blender_camera_parameters(result: CalibrationResult, width: float | None = None, height: float | None = None,
                              sensor_width: float = 36.0, skew_tolerance: float = 1e-6) -> dict:
    """Blender camera and render settings that reproduce a calibrated camera.

    Parameters
    ----------
    result : CalibrationResult
        The camera, from :func:`calibrate`.
    width, height : float or None, optional
        Image size in pixels; default the result's.
    sensor_width : float, optional
        Sensor width in millimetres (Blender's default 36).
    skew_tolerance : float, optional
        Largest skew, as a fraction of ``fx``, taken as none.

    Returns
    -------
    dict
        Plain Python numbers: ``lens`` (mm), ``sensor_fit`` ('HORIZONTAL'
        or 'VERTICAL'), ``sensor_width``, ``sensor_height`` (mm),
        ``shift_x``, ``shift_y``, ``pixel_aspect_x``, ``pixel_aspect_y``,
        ``resolution_x``, ``resolution_y`` (ints, the image size), and
        ``matrix_world`` (4x4 tuple of tuples, camera-to-world in Blender's
        camera convention: local -Z is the viewing direction, +Y up, +X
        right).

    Raises
    ------
    InvalidInputError
        If the size or ``sensor_width`` is not a positive finite number, or
        the camera's skew exceeds ``skew_tolerance * fx`` (Blender cameras
        have no skew).

    Notes
    -----
    Blender's perspective camera (``BKE_camera_params_compute_viewplane``)
    maps a camera-space direction ``(X, Y, -Z)`` to pixels with one focal
    length ``F = lens / sensor_size * viewfac`` in "viewplane units", where
    ``viewfac`` is ``resolution_x`` for a horizontal fit and
    ``ycor * resolution_y`` for a vertical one (``ycor = pixel_aspect_y /
    pixel_aspect_x``); the shift moves the viewplane by ``shift * viewfac``
    units.  In this module's pixel convention that is ::

        fx = F,               cx = width / 2 - shift_x * viewfac
        fy = F / ycor,        cy = height / 2 + shift_y * viewfac / ycor

    so ``pixel_aspect_x / pixel_aspect_y = fy / fx`` (the smaller one is 1,
    as Blender requires both >= 1).  ``shift_x > 0`` moves the image frame
    right and ``shift_y > 0`` moves it up.  The fit is the one Blender's
    'AUTO' would choose (horizontal when ``width >= ycor * height``), so
    ``viewfac = max(width, ycor * height)`` and shifts are in units of the
    larger (aspect-corrected) image dimension.  ``sensor_height`` is
    ``sensor_width * ycor * height / width``, which makes ``lens`` the same
    under an explicit horizontal or vertical fit (not under 'AUTO' for a
    portrait image, where Blender applies ``sensor_width`` to the height).

    Examples
    --------
    An 800 px focal length across a 640 px wide image is a 45 mm lens on a
    36 mm sensor:

    >>> import numpy as np
    >>> from animtools import camera
    >>> points = np.random.default_rng(0).uniform(-1.0, 1.0, size=(12, 3))
    >>> k = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> seen = (points + [0.0, 0.0, 6.0]) @ k.T
    >>> result = camera.calibrate(points, seen[:, :2] / seen[:, 2:], 640, 480)
    >>> settings = camera.blender_camera_parameters(result)
    >>> round(settings["lens"], 6), settings["sensor_fit"], round(settings["shift_x"], 6) + 0.0
    (45.0, 'HORIZONTAL', 0.0)
    >>> settings["resolution_x"], settings["resolution_y"]
    (640, 480)

    The camera sits at z = -6 looking along +z, which is Blender's -Z axis
    turned half round about x:

    >>> (np.round(settings["matrix_world"], 6) + 0.0).tolist()
    [[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, -6.0], [0.0, 0.0, 0.0, 1.0]]
    """
    width = result.width if width is None else width
    height = result.height if height is None else height
    width, height = _check_size(width, height)
    if not (np.isfinite(sensor_width) and sensor_width > 0):
        raise InvalidInputError(f"sensor_width must be a positive number of millimetres, got {describe(sensor_width)}")
    fx, fy, cx, cy = result.fx, result.fy, result.cx, result.cy
    if abs(result.skew) > skew_tolerance * fx:
        raise InvalidInputError(
            f"the camera has skew {result.skew:g} px, which a Blender camera cannot represent; "
            "calibrate with skew=False")
    ratio = fy / fx
    if ratio >= 1.0:
        aspect_x, aspect_y = ratio, 1.0
    else:
        aspect_x, aspect_y = 1.0, 1.0 / ratio
    ycor = aspect_y / aspect_x
    if width >= ycor * height:
        fit, viewfac = "HORIZONTAL", width
    else:
        fit, viewfac = "VERTICAL", ycor * height
    sensor_height = sensor_width * ycor * height / width
    lens = fx * sensor_width / width
    shift_x = (width / 2.0 - cx) / viewfac
    shift_y = (cy - height / 2.0) * ycor / viewfac
    matrix = result.camera_to_world @ _VISION_TO_BLENDER
    return {
        "lens": float(lens),
        "sensor_fit": fit,
        "sensor_width": float(sensor_width),
        "sensor_height": float(sensor_height),
        "shift_x": float(shift_x),
        "shift_y": float(shift_y),
        "pixel_aspect_x": float(aspect_x),
        "pixel_aspect_y": float(aspect_y),
        "resolution_x": int(round(width)),
        "resolution_y": int(round(height)),
        "matrix_world": tuple(tuple(float(v) for v in row) for row in matrix),
    }
