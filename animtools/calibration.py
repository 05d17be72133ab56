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

from dataclasses import dataclass

import numpy as np

from . import quaternions
from ._arrays import as_float_array, cross3
from .errors import DegenerateGeometryError, InvalidInputError

__all__ = [
    "CalibrationResult",
    "MIN_POINTS",
    "blender_camera_parameters",
    "calibrate",
    "nearest_rotation_quaternion",
    "project",
]

MIN_POINTS = 6
"""Fewest correspondences the DLT accepts: 11 unknowns, two equations per point."""

# A point set whose third principal extent is below this fraction of its first
# is treated as coplanar: the DLT null space is then (at least) 4-dimensional
# in exact arithmetic, and in floating point the "solution" is noise.
_COPLANAR_RTOL = 1e-7
# Relative gap below which the DLT's two smallest singular values are taken as
# equal, i.e. the camera is not determined by the data.
_NULLSPACE_RTOL = 1e-10


@dataclass(frozen=True)
class CalibrationResult:
    """A calibrated pinhole camera (pixel convention in the module docstring).

    ``K`` (3, 3) intrinsics, ``R`` (3, 3) world-to-camera rotation (det +1),
    ``t`` (3,) translation, so ``Xc = R X + t``.  ``camera_to_world`` (4, 4)
    is the camera's pose in the vision camera frame (x right, y down, z
    forward): its columns are the camera axes and centre in world
    coordinates.  ``errors`` (n,) are the per-point reprojection distances
    in pixels and ``rms`` their root mean square; ``dlt_rms`` is the RMS of
    the linear solution before refinement.  ``width`` and ``height`` are the
    image size in pixels the pixel coordinates refer to.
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

    @property
    def fx(self):
        return float(self.K[0, 0])

    @property
    def fy(self):
        return float(self.K[1, 1])

    @property
    def cx(self):
        return float(self.K[0, 2])

    @property
    def cy(self):
        return float(self.K[1, 2])

    @property
    def skew(self):
        return float(self.K[0, 1])

    @property
    def camera_center(self):
        """Camera centre in world coordinates, ``-R^T t``."""
        return self.camera_to_world[:3, 3].copy()

    @property
    def projection_matrix(self):
        """The 3x4 matrix ``K [R | t]`` (scaled so its (2, 3) block is R's third row)."""
        return self.K @ np.hstack((self.R, self.t[:, None]))


# ----------------------------------------------------------------------------
# Nearest rotation by the quaternion eigenvector method (B.184-B.188)


def _skew(v):
    """Cross-product matrix with ``_skew(a) @ b == a x b`` (B.187 as corrected in ERRATA)."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def nearest_rotation_quaternion(m):
    """Rotation closest to a 3x3 ``m`` in the Frobenius norm, by B.184-B.188.

    Eq. B.184 asks for ``min ||m - R||``; with ``C = I`` and ``D = m``
    (columns ``C_i``, ``D_i``, Eq. B.186) this is ``min sum |R C_i - D_i|^2``
    (Eq. B.185).  For a unit quaternion ``q = (q0, qv)`` of ``R``,
    ``R C_i = D_i`` is ``q C_i = D_i q``, which is linear in ``q``:
    ``B_i q = 0`` with ::

        B_i = [[0,           (C_i - D_i)^T ],
               [D_i - C_i,   [C_i + D_i]_x ]]          (Eq. B.187)

    and ``|B_i q| = |R C_i - D_i|`` exactly.  The book prints the lower
    right block as ``[D_i - C_i]_x``, which is not the quaternion product
    (see the module's errata note); the sum, derived above, is used here.
    The minimiser of ``q^T B q`` with ``B = sum B_i^T B_i`` is the
    eigenvector of the smallest eigenvalue, and ``R`` follows from it by the
    quaternion-to-matrix formula Eq. B.59 (B.188 is garbled, per ERRATA).
    Returns ``(R, q)`` with ``q`` in (w, x, y, z) order and ``w >= 0``.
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
        block[1:, 1:] = _skew(c + d)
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
            raise InvalidInputError(f"{name} must be a positive finite number of pixels, got {value!r}")
    return float(width), float(height)


def _check_correspondences(points_3d, pixels):
    points = as_float_array(points_3d, "points_3d", trailing=(3,))
    image = as_float_array(pixels, "pixels", trailing=(2,))
    if points.ndim != 2:
        raise InvalidInputError(f"points_3d must be (n, 3), got shape {points.shape}")
    if image.ndim != 2:
        raise InvalidInputError(f"pixels must be (n, 2), got shape {image.shape}")
    if image.shape[0] != points.shape[0]:
        raise InvalidInputError(
            f"pixels ({image.shape[0]}) must have one row per 3-D point ({points.shape[0]})")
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


# ----------------------------------------------------------------------------
# Linear solution (Eqs. B.174-B.180, derived afresh)


def _normaliser(points):
    """Similarity taking ``points`` (n, d) to centroid 0, mean distance sqrt(d) (Hartley)."""
    d = points.shape[1]
    centroid = points.mean(axis=0)
    mean_distance = np.mean(np.sqrt(np.sum((points - centroid) ** 2, axis=1)))
    scale = np.sqrt(d) / mean_distance
    transform = np.eye(d + 1)
    transform[:d, :d] *= scale
    transform[:d, d] = -scale * centroid
    return transform


def _homogeneous(points):
    return np.hstack((points, np.ones((points.shape[0], 1))))


def _dlt(points, image):
    """3x4 projection matrix ``P`` (up to scale) from the normalised DLT system.

    With ``P``'s rows ``p1, p2, p3`` and ``X`` homogeneous, ``u = p1.X / p3.X``
    and ``v = p2.X / p3.X`` give the two homogeneous equations
    ``p1.X - u p3.X = 0`` and ``p2.X - v p3.X = 0`` (the content of
    Eq. B.174 with the products of Eq. B.176 as unknowns).  ``P`` is the
    right singular vector of the smallest singular value, so no entry needs
    fixing to 1 (the book's division by ``t_3``, Eq. B.178, fails when the
    world origin lies in the camera's focal plane).
    """
    t3 = _normaliser(points)
    t2 = _normaliser(image)
    x = _homogeneous(points) @ t3.T
    uv = _homogeneous(image) @ t2.T
    n = points.shape[0]
    a = np.zeros((2 * n, 12))
    a[0::2, 0:4] = x
    a[0::2, 8:12] = -uv[:, 0:1] * x
    a[1::2, 4:8] = x
    a[1::2, 8:12] = -uv[:, 1:2] * x
    _, singular, vt = np.linalg.svd(a)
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
        behind = int(np.count_nonzero(depth <= 0))
        raise DegenerateGeometryError(
            f"the best linear camera puts {behind} of {points.shape[0]} points behind it; check that the "
            "pixels match the points and use v pointing down (origin at the top-left corner)")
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


def project(points_3d, result):
    """Pixels ``(u, v)`` (n, 2) of world points (n, 3) through a calibrated camera (Eq. B.173).

    Pixel convention: origin at the image's top-left corner, ``u`` right,
    ``v`` down, top-left pixel centre at (0.5, 0.5).  Points behind the camera
    (``Zc <= 0``) raise :class:`DegenerateGeometryError`, since their
    projection would be mirrored.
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
    angle = float(np.sqrt(dtheta @ dtheta))
    if angle == 0.0:
        return np.eye(3)
    return quaternions.to_matrix(quaternions.from_axis_angle(dtheta / angle, angle))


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
# Public entry point


def _pose(rotation, t):
    pose = np.eye(4)
    pose[:3, :3] = rotation.T
    pose[:3, 3] = -rotation.T @ t
    return pose


def calibrate(points_3d, pixels, width, height, refine=True, skew=False):
    """Calibrate a pinhole camera from 3-D points and their pixels (B.11).

    ``points_3d`` (n, 3) are world positions and ``pixels`` (n, 2) where they
    appear, ``(u, v)`` with the origin at the top-left corner of a
    ``width`` x ``height`` image, ``u`` right and ``v`` down (the top-left
    pixel's centre is (0.5, 0.5)).  ``n >= 6`` and the points must not be
    coplanar.

    The linear solution is the Hartley-normalised DLT (Eqs. B.174-B.180),
    decomposed by RQ into ``K`` and ``R`` with ``fx, fy > 0`` and
    ``det R = +1``; with ``skew=False`` the skew is dropped and ``R`` snapped
    to the nearest rotation by the quaternion eigenvector method
    (B.184-B.188, :func:`nearest_rotation_quaternion`).  With ``refine``,
    Levenberg-Marquardt then minimises the sum of squared pixel distances
    over ``(fx, fy, cx, cy, [skew], R, t)``, accepting only steps that lower
    it, so ``rms <= dlt_rms``.

    Raises :class:`DegenerateGeometryError` for fewer than 6 points,
    repeated, colinear or coplanar points, colinear pixels, a camera the
    data leave undetermined, or a fit that puts points behind the camera;
    :class:`InvalidInputError` for bad shapes, non-finite values or a pixel
    count that does not match the points.
    """
    width, height = _check_size(width, height)
    points, image = _check_correspondences(points_3d, pixels)
    p = _dlt(points, image)
    k, rotation, t = _decompose(p, points, skew)
    dlt_errors = np.linalg.norm(_project(points, k, rotation, t)[0] - image, axis=1)
    dlt_rms = float(np.sqrt(np.mean(dlt_errors ** 2)))
    iterations = 0
    if refine:
        k, rotation, t, iterations = _levenberg_marquardt(points, image, k, rotation, t, skew)
    predicted, _ = _project(points, k, rotation, t)
    errors = np.linalg.norm(predicted - image, axis=1)
    return CalibrationResult(
        K=k, R=rotation, t=t, camera_to_world=_pose(rotation, t), errors=errors,
        rms=float(np.sqrt(np.mean(errors ** 2))), dlt_rms=dlt_rms, refined=bool(refine),
        iterations=iterations, width=width, height=height)


# ----------------------------------------------------------------------------
# Blender camera terms

# Blender's camera frame: x right, y up, looking down -z; the vision frame has
# y down and z forward, so the two differ by a half turn about x.
_VISION_TO_BLENDER = np.diag([1.0, -1.0, -1.0, 1.0])


def blender_camera_parameters(result, width=None, height=None, sensor_width=36.0, skew_tolerance=1e-6):
    """Blender camera and render settings that reproduce a calibrated camera.

    Returns a dict of plain Python numbers:

    ``lens`` (mm), ``sensor_fit`` ('HORIZONTAL' or 'VERTICAL'),
    ``sensor_width``, ``sensor_height`` (mm), ``shift_x``, ``shift_y``,
    ``pixel_aspect_x``, ``pixel_aspect_y``, ``resolution_x``,
    ``resolution_y`` (ints, the image size), and ``matrix_world`` (4x4 tuple
    of tuples, camera-to-world in Blender's camera convention: local -Z is
    the viewing direction, +Y up, +X right).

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
    ``width``/``height`` default to the result's.

    Blender cameras have no skew: a result whose skew exceeds
    ``skew_tolerance * fx`` raises :class:`InvalidInputError`.
    """
    width = result.width if width is None else width
    height = result.height if height is None else height
    width, height = _check_size(width, height)
    if not (np.isfinite(sensor_width) and sensor_width > 0):
        raise InvalidInputError(f"sensor_width must be a positive number of millimetres, got {sensor_width!r}")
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
