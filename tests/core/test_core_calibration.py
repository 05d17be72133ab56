"""Camera calibration of B.11: synthetic cameras recovered exactly without
noise, bounded errors with noise, scipy.optimize.least_squares as an
independent refinement oracle, the quaternion snapping of B.184-B.188 against
the SVD polar rotation, Blender's camera model written out from its source,
and the degenerate inputs."""

import numpy as np
import pytest
import scipy.optimize
import scipy.stats
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from animtools.camera import _calibration as calibration
from animtools.errors import DegenerateGeometryError, InvalidInputError
from animtools.maths import nearest_rotation

WIDTH, HEIGHT = 1920, 1080


def look_at(center, target, roll):
    """World-to-camera rotation (vision frame: x right, y down, z forward)."""
    z = target - center
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    rotation = np.stack((x, y, z))
    c, s = np.cos(roll), np.sin(roll)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]) @ rotation


def synthetic_camera(seed, n=50, fx=1500.0, fy=1420.0, cx=1010.0, cy=510.0, skew=0.0):
    rng = np.random.default_rng(seed)
    target = rng.uniform(-1, 1, 3)
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    center = target + rng.uniform(6, 9) * direction
    rotation = look_at(center, target, rng.uniform(-np.pi, np.pi))
    t = -rotation @ center
    k = np.array([[fx, skew, cx], [0, fy, cy], [0, 0, 1.0]])
    points = target + rng.uniform(-1.5, 1.5, (n, 3))
    xc = points @ rotation.T + t
    assert np.all(xc[:, 2] > 0)
    h = xc @ k.T
    return points, h[:, :2] / h[:, 2:], k, rotation, t


def true_rms(points, pixels, k, rotation, t):
    h = (points @ rotation.T + t) @ k.T
    return np.sqrt(np.mean(np.sum((h[:, :2] / h[:, 2:] - pixels) ** 2, axis=1)))


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("refine", [False, True])
def test_noise_free_camera_is_recovered(seed, refine):
    points, pixels, k, rotation, t = synthetic_camera(seed)
    result = calibration.calibrate(points, pixels, WIDTH, HEIGHT, refine=refine)
    np.testing.assert_allclose(result.K, k, rtol=1e-9, atol=1e-8)
    np.testing.assert_allclose(result.R, rotation, atol=1e-10)
    np.testing.assert_allclose(result.t, t, atol=1e-9)
    assert result.skew == 0.0
    assert np.linalg.det(result.R) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(result.R @ result.R.T, np.eye(3), atol=1e-13)
    assert result.rms < 1e-8
    np.testing.assert_allclose(result.camera_center, -rotation.T @ t, atol=1e-9)
    np.testing.assert_allclose(result.camera_to_world[:3, :3], rotation.T, atol=1e-10)
    np.testing.assert_allclose(calibration.project(points, result), pixels, atol=1e-8)


def test_minimum_six_points_suffice():
    points, pixels, k, rotation, t = synthetic_camera(11, n=6)
    result = calibration.calibrate(points, pixels, WIDTH, HEIGHT)
    np.testing.assert_allclose(result.K, k, rtol=1e-7)
    np.testing.assert_allclose(result.R, rotation, atol=1e-8)


def test_skewed_camera_is_recovered_when_skew_is_modelled():
    points, pixels, k, rotation, t = synthetic_camera(3, skew=4.0)
    result = calibration.calibrate(points, pixels, WIDTH, HEIGHT, skew=True)
    np.testing.assert_allclose(result.K, k, rtol=1e-9, atol=1e-8)
    np.testing.assert_allclose(result.R, rotation, atol=1e-10)
    # Without skew in the model the fit is not exact, but close.
    plain = calibration.calibrate(points, pixels, WIDTH, HEIGHT, skew=False)
    assert plain.skew == 0.0
    assert 1e-3 < plain.rms < 5.0


@pytest.mark.parametrize("seed", range(4))
def test_noisy_pixels_bounded_errors_and_refinement_helps(seed):
    points, pixels, k, rotation, t = synthetic_camera(seed)
    rng = np.random.default_rng(100 + seed)
    noisy = pixels + rng.normal(0.0, 0.5, pixels.shape)
    result = calibration.calibrate(points, noisy, WIDTH, HEIGHT)
    linear = calibration.calibrate(points, noisy, WIDTH, HEIGHT, refine=False)
    assert result.dlt_rms == pytest.approx(linear.rms, rel=1e-12)
    assert result.rms < linear.rms
    # Least squares beats the true camera on its own data; both near the
    # expected 0.5 * sqrt(2 (2n - 10) / (2n)) px.
    assert result.rms <= true_rms(points, noisy, k, rotation, t)
    assert 0.5 < result.rms < 0.85
    np.testing.assert_allclose(result.rms, np.sqrt(np.mean(result.errors ** 2)))
    assert result.errors.shape == (50,)
    np.testing.assert_allclose([result.fx, result.fy], [k[0, 0], k[1, 1]], rtol=0.03)
    np.testing.assert_allclose([result.cx, result.cy], [k[0, 2], k[1, 2]], atol=25.0)
    assert np.degrees(Rotation.from_matrix(result.R @ rotation.T).magnitude()) < 1.0
    assert np.linalg.norm(result.camera_center - (-rotation.T @ t)) < 0.15


def test_refinement_agrees_with_scipy_least_squares():
    points, pixels, k, rotation, t = synthetic_camera(7)
    noisy = pixels + np.random.default_rng(5).normal(0.0, 0.5, pixels.shape)
    start = calibration.calibrate(points, noisy, WIDTH, HEIGHT, refine=False)

    def residuals(p):
        kk = np.array([[p[0], 0, p[2]], [0, p[1], p[3]], [0, 0, 1.0]])
        rr = Rotation.from_rotvec(p[4:7]).as_matrix()
        h = (points @ rr.T + p[7:10]) @ kk.T
        return (h[:, :2] / h[:, 2:] - noisy).ravel()

    p0 = np.concatenate(([start.fx, start.fy, start.cx, start.cy],
                         Rotation.from_matrix(start.R).as_rotvec(), start.t))
    oracle = scipy.optimize.least_squares(residuals, p0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    ours = calibration.calibrate(points, noisy, WIDTH, HEIGHT)
    oracle_rms = np.sqrt(np.mean(oracle.fun.reshape(-1, 2) ** 2) * 2)
    assert ours.rms == pytest.approx(oracle_rms, rel=1e-9)
    np.testing.assert_allclose([ours.fx, ours.fy, ours.cx, ours.cy], oracle.x[:4], rtol=1e-6)
    np.testing.assert_allclose(ours.R, Rotation.from_rotvec(oracle.x[4:7]).as_matrix(), atol=1e-8)
    np.testing.assert_allclose(ours.t, oracle.x[7:], atol=1e-7)


def test_origin_in_focal_plane_is_fine():
    # The book divides by t_3 (Eq. B.178), which fails when the world origin
    # lies in the camera's focal plane; the SVD null vector does not.
    points, pixels, k, rotation, t = synthetic_camera(2)
    shift = -rotation.T @ t  # camera centre: move it to the origin's plane
    offset = shift + rotation[0] * 3.0  # a point on the focal plane, off the centre
    moved = points - offset
    result = calibration.calibrate(moved, pixels, WIDTH, HEIGHT)
    np.testing.assert_allclose(result.K, k, rtol=1e-9, atol=1e-8)
    assert abs(result.t[2]) < 1e-9


# --- quaternion eigenvector snapping (B.184-B.188) --------------------------


@settings(deadline=None, max_examples=50)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 0.3))
def test_quaternion_snapping_matches_svd_polar(seed, noise):
    rng = np.random.default_rng(seed)
    rotation = Rotation.random(random_state=rng).as_matrix()
    perturbed = rotation + noise * rng.normal(size=(3, 3))
    snapped, q = calibration.nearest_rotation_quaternion(perturbed)
    np.testing.assert_allclose(snapped, nearest_rotation(perturbed), atol=1e-9)
    assert q[0] >= 0 and np.linalg.norm(q) == pytest.approx(1.0)


def test_quaternion_snapping_keeps_a_rotation():
    rotation = Rotation.from_rotvec([0.3, -1.2, 2.0]).as_matrix()
    snapped, q = calibration.nearest_rotation_quaternion(rotation)
    np.testing.assert_allclose(snapped, rotation, atol=1e-14)
    np.testing.assert_allclose(Rotation.from_quat(np.roll(q, -1)).as_matrix(), rotation, atol=1e-14)


def test_printed_b187_block_is_not_the_quaternion_product():
    # Errata evidence: with [D_i - C_i]_x as printed, q^T B q no longer equals
    # sum |R C_i - D_i|^2 and the eigenvector is not the nearest rotation.
    rotation = Rotation.from_rotvec([0.4, 0.2, -0.7]).as_matrix()
    b = np.zeros((4, 4))
    for i in range(3):
        c, d = np.eye(3)[:, i], rotation[:, i]
        e = d - c
        block = np.zeros((4, 4))
        block[0, 1:] = c - d
        block[1:, 0] = d - c
        block[1:, 1:] = [[0, -e[2], e[1]], [e[2], 0, -e[0]], [-e[1], e[0], 0]]
        b += block.T @ block
    q = np.linalg.eigh(b)[1][:, 0]
    printed = Rotation.from_quat(np.roll(q, -1)).as_matrix()
    assert np.abs(printed - rotation).max() > 0.1


# --- Blender camera terms --------------------------------------------------


def blender_render_pixels(params, points):
    """Project world points as Blender's BKE_camera_params_compute_viewplane does.

    Written out from Blender's source: pixel size at the near plane is
    sensor_size * clip_start / lens / viewfac, the viewplane is centred
    (+- winx/2, +- ycor*winy/2) and moved by shift * viewfac.  Pixels are
    returned with v down from the top edge, as calibrate takes them.
    """
    winx, winy = params["resolution_x"], params["resolution_y"]
    aspx, aspy = params["pixel_aspect_x"], params["pixel_aspect_y"]
    ycor = aspy / aspx
    fit = params["sensor_fit"]
    sensor_size = params["sensor_height"] if fit == "VERTICAL" else params["sensor_width"]
    if fit == "AUTO":
        fit = "HORIZONTAL" if aspx * winx >= aspy * winy else "VERTICAL"
    viewfac = winx if fit == "HORIZONTAL" else ycor * winy
    clip_start = 0.1
    pixsize = sensor_size * clip_start / params["lens"] / viewfac
    dx, dy = params["shift_x"] * viewfac, params["shift_y"] * viewfac
    xmin, xmax = (-0.5 * winx + dx) * pixsize, (0.5 * winx + dx) * pixsize
    ymin, ymax = (-0.5 * ycor * winy + dy) * pixsize, (0.5 * ycor * winy + dy) * pixsize
    world_to_camera = np.linalg.inv(np.array(params["matrix_world"]))
    local = np.hstack((points, np.ones((len(points), 1)))) @ world_to_camera.T
    assert np.all(local[:, 2] < 0), "Blender cameras look down -Z"
    near = local[:, :2] * (clip_start / -local[:, 2:3])
    u = (near[:, 0] - xmin) / (xmax - xmin) * winx
    v_up = (near[:, 1] - ymin) / (ymax - ymin) * winy
    return np.stack((u, winy - v_up), axis=1)


@pytest.mark.parametrize(
    "size, fx, fy, cx, cy, fit",
    [
        ((1920, 1080), 1500.0, 1420.0, 1010.0, 510.0, "HORIZONTAL"),  # fy < fx
        ((1920, 1080), 1400.0, 1520.0, 900.0, 600.0, "HORIZONTAL"),   # fy > fx
        ((1080, 1920), 1700.0, 1650.0, 560.0, 1000.0, "VERTICAL"),    # portrait
        ((720, 486), 800.0, 880.0, 350.0, 250.0, "HORIZONTAL"),       # NTSC-like
    ],
)
def test_blender_parameters_reproduce_the_projection(size, fx, fy, cx, cy, fit):
    width, height = size
    points, pixels, k, rotation, t = synthetic_camera(4, fx=fx, fy=fy, cx=cx, cy=cy)
    result = calibration.calibrate(points, pixels, width, height)
    params = calibration.blender_camera_parameters(result)
    assert params["sensor_fit"] == fit
    assert min(params["pixel_aspect_x"], params["pixel_aspect_y"]) == 1.0
    assert params["pixel_aspect_x"] / params["pixel_aspect_y"] == pytest.approx(fy / fx)
    assert (params["resolution_x"], params["resolution_y"]) == (width, height)
    assert isinstance(params["lens"], float) and isinstance(params["matrix_world"][0][0], float)
    np.testing.assert_allclose(blender_render_pixels(params, points), calibration.project(points, result),
                               atol=1e-7)
    np.testing.assert_allclose(blender_render_pixels(params, points), pixels, atol=1e-7)
    # Changing to AUTO fit changes nothing for landscape images.
    if width >= height:
        auto = dict(params, sensor_fit="AUTO")
        np.testing.assert_allclose(blender_render_pixels(auto, points), pixels, atol=1e-7)


def test_blender_shift_signs_and_lens():
    # The optical axis lands right of and above the image centre (smaller v),
    # so the frame sits left of and below the axis: shift_x < 0, shift_y < 0.
    points, pixels, *_ = synthetic_camera(1, fx=1600.0, fy=1600.0, cx=1060.0, cy=440.0)
    params = calibration.blender_camera_parameters(calibration.calibrate(points, pixels, WIDTH, HEIGHT))
    assert params["shift_x"] == pytest.approx(-100.0 / 1920)
    assert params["shift_y"] == pytest.approx(-100.0 / 1920)
    assert params["lens"] == pytest.approx(1600.0 * 36.0 / 1920)
    assert params["pixel_aspect_x"] == pytest.approx(1.0) and params["pixel_aspect_y"] == pytest.approx(1.0)
    assert params["sensor_height"] == pytest.approx(36.0 * 1080 / 1920)


def test_blender_parameters_refuse_skew():
    points, pixels, *_ = synthetic_camera(3, skew=4.0)
    result = calibration.calibrate(points, pixels, WIDTH, HEIGHT, skew=True)
    with pytest.raises(InvalidInputError, match="skew"):
        calibration.blender_camera_parameters(result)


# --- bad input ---------------------------------------------------------------


def test_coplanar_points_raise():
    points, pixels, *_ = synthetic_camera(0)
    flat = points.copy()
    flat[:, 2] = 0.25
    with pytest.raises(DegenerateGeometryError, match="coplanar"):
        calibration.calibrate(flat, pixels, WIDTH, HEIGHT)
    # A tilted plane too.
    tilted = points @ Rotation.from_rotvec([0.3, 0.5, 0.1]).as_matrix().T
    tilted[:, 2] = 0.0
    with pytest.raises(DegenerateGeometryError, match="coplanar"):
        calibration.calibrate(tilted @ Rotation.from_rotvec([0.3, 0.5, 0.1]).as_matrix(), pixels, WIDTH, HEIGHT)


def test_colinear_points_raise():
    points = np.outer(np.linspace(0, 1, 10), [1.0, 2.0, 3.0])
    pixels = np.random.default_rng(0).uniform(0, 1000, (10, 2))
    with pytest.raises(DegenerateGeometryError, match="colinear"):
        calibration.calibrate(points, pixels, WIDTH, HEIGHT)


def test_too_few_and_repeated_points_raise():
    points, pixels, *_ = synthetic_camera(0, n=10)
    with pytest.raises(DegenerateGeometryError, match="at least 6"):
        calibration.calibrate(points[:5], pixels[:5], WIDTH, HEIGHT)
    repeated = points.copy()
    repeated[3] = repeated[7]
    with pytest.raises(DegenerateGeometryError, match="repeated"):
        calibration.calibrate(repeated, pixels, WIDTH, HEIGHT)


def test_colinear_pixels_raise():
    points, pixels, *_ = synthetic_camera(0, n=10)
    line = np.stack((np.linspace(0, 1000, 10), np.full(10, 500.0)), axis=1)
    with pytest.raises(DegenerateGeometryError, match="pixels are colinear"):
        calibration.calibrate(points, line, WIDTH, HEIGHT)


def test_mirrored_pixels_report_points_behind_camera():
    points, pixels, *_ = synthetic_camera(5)
    flipped = pixels.copy()
    flipped[:, 1] = HEIGHT - flipped[:, 1]
    with pytest.raises(DegenerateGeometryError, match="behind.*v pointing down"):
        calibration.calibrate(points, flipped, WIDTH, HEIGHT)


def test_bad_shapes_and_values_raise():
    points, pixels, *_ = synthetic_camera(0, n=10)
    with pytest.raises(InvalidInputError, match="one row per"):
        calibration.calibrate(points, pixels[:9], WIDTH, HEIGHT)
    with pytest.raises(InvalidInputError):
        calibration.calibrate(points[:, :2], pixels, WIDTH, HEIGHT)
    with pytest.raises(InvalidInputError):
        calibration.calibrate(points, np.hstack((pixels, pixels[:, :1])), WIDTH, HEIGHT)
    bad = pixels.copy()
    bad[2, 0] = np.nan
    with pytest.raises(InvalidInputError, match="NaN"):
        calibration.calibrate(points, bad, WIDTH, HEIGHT)
    with pytest.raises(InvalidInputError, match="width"):
        calibration.calibrate(points, pixels, 0, HEIGHT)
    with pytest.raises(InvalidInputError):
        calibration.calibrate(points[None], pixels[None], WIDTH, HEIGHT)


def test_project_rejects_points_behind_camera():
    points, pixels, k, rotation, t = synthetic_camera(0)
    result = calibration.calibrate(points, pixels, WIDTH, HEIGHT)
    behind = -rotation.T @ t - 2.0 * rotation[2]
    with pytest.raises(DegenerateGeometryError, match="behind"):
        calibration.project(behind[None], result)


# --- conditioning: uncertainties, near-planar points, RANSAC, size ----------


def thin_camera(seed, n=30, thickness=1e-3, noise=0.5, f=1200.0):
    """A camera 8 units from a 3 x 3 x (3 thickness) slab of points, pixels with Gaussian noise."""
    rng = np.random.default_rng(seed)
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    center = 8.0 * direction
    rotation = look_at(center, np.zeros(3), rng.uniform(-np.pi, np.pi))
    t = -rotation @ center
    k = np.array([[f, 0, 960.0], [0, f, 540.0], [0, 0, 1.0]])
    points = rng.uniform(-1.5, 1.5, (n, 3)) * (1.0, 1.0, thickness)
    h = (points @ rotation.T + t) @ k.T
    return points, h[:, :2] / h[:, 2:] + rng.normal(0.0, noise, (n, 2)), k, rotation, t


def test_standard_deviations_match_the_actual_errors():
    # Across seeds the errors of fx, cx and of the camera centre, divided by
    # their reported standard deviations, are standard normal: mean square
    # near 1 and no value beyond 4.
    z = {"fx": [], "cx": [], "center": []}
    for seed in range(24):
        points, pixels, k, rotation, t = synthetic_camera(seed, n=40)
        noisy = pixels + np.random.default_rng(seed + 500).normal(0.0, 0.5, pixels.shape)
        result = calibration.calibrate(points, noisy, WIDTH, HEIGHT)
        std = result.std
        z["fx"].append((result.fx - k[0, 0]) / std["fx"])
        z["cx"].append((result.cx - k[0, 2]) / std["cx"])
        axis = np.argmax(result.center_std)
        z["center"].append((result.camera_center - (-rotation.T @ t))[axis] / result.center_std[axis])
        assert result.sigma == pytest.approx(0.5, rel=0.3)
        assert result.inlier_count == 40 and result.inliers.all()
    for name, values in z.items():
        values = np.asarray(values)
        assert np.all(np.abs(values) < 4.0), name
        assert 0.35 < np.mean(values ** 2) < 2.5, name


def test_intrinsic_covariance_matches_scipy_jacobian():
    # The intrinsics' block of sigma^2 (J^T J)^-1 does not depend on how the
    # pose is parametrised, so scipy's rotation-vector Jacobian is an oracle.
    points, pixels, *_ = synthetic_camera(7)
    noisy = pixels + np.random.default_rng(5).normal(0.0, 0.5, pixels.shape)
    ours = calibration.calibrate(points, noisy, WIDTH, HEIGHT)

    def residuals(p):
        kk = np.array([[p[0], 0, p[2]], [0, p[1], p[3]], [0, 0, 1.0]])
        h = (points @ Rotation.from_rotvec(p[4:7]).as_matrix().T + p[7:10]) @ kk.T
        return (h[:, :2] / h[:, 2:] - noisy).ravel()

    p0 = np.concatenate(([ours.fx, ours.fy, ours.cx, ours.cy], Rotation.from_matrix(ours.R).as_rotvec(), ours.t))
    fit = scipy.optimize.least_squares(residuals, p0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    sigma2 = fit.fun @ fit.fun / (fit.fun.size - 10)
    oracle = sigma2 * np.linalg.inv(fit.jac.T @ fit.jac)
    np.testing.assert_allclose(ours.covariance[:4, :4], oracle[:4, :4], rtol=1e-4)
    assert ours.parameter_names[:4] == ("fx", "fy", "cx", "cy")
    # The centre's covariance: C = -R^T t, propagated from scipy's parameters.
    eps = 1e-6
    jac = np.empty((3, 10))
    for i in range(10):
        step = np.zeros(10)
        step[i] = eps
        centers = [-Rotation.from_rotvec(q[4:7]).as_matrix().T @ q[7:] for q in (fit.x + step, fit.x - step)]
        jac[:, i] = (centers[0] - centers[1]) / (2 * eps)
    np.testing.assert_allclose(ours.center_covariance, jac @ oracle @ jac.T, rtol=1e-3, atol=1e-12)


def test_noise_bound_factor_matches_the_chi_squared_quantile():
    for dof in (1, 2, 3, 6, 14, 50, 190):
        exact = np.sqrt(dof / scipy.stats.chi2.ppf(0.05, dof))
        factor = calibration._noise_bound_factor(dof)
        assert exact * (1 - 1e-4) <= factor <= exact * 1.04


@pytest.mark.parametrize("thickness", [3e-2, 1e-2, 1e-3, 1e-4])
def test_near_planar_points_are_refused_or_warned_never_silently_wrong(thickness):
    # The audit's case: 30 points, 0.5 px noise, thickness 1e-4 to 1e-2 of
    # the extent returned fx = 16 px for a true 1200 with RMS 0.64 px.
    outcomes = set()
    for seed in range(4):
        points, pixels, k, *_ = thin_camera(seed, thickness=thickness)
        try:
            result = calibration.calibrate(points, pixels, WIDTH, HEIGHT)
        except DegenerateGeometryError as error:
            assert "coplanar" in str(error) and "v pointing down" not in str(error)
            outcomes.add("refused")
            continue
        if result.warnings:
            assert "poorly determined" in result.warnings[0] and "\u00b1" in result.warnings[0]
            outcomes.add("warned")
        else:
            assert abs(result.fx - 1200.0) < 0.05 * 1200.0
            outcomes.add("silent")
    if thickness <= 1e-2:
        assert outcomes == {"refused"}


def test_points_behind_a_near_planar_camera_do_not_blame_the_v_axis():
    # This slab's linear camera has every point behind it; before the fix the
    # message told the user to flip v, which would not help.
    points, pixels, *_ = thin_camera(7, thickness=1e-3)
    with pytest.raises(DegenerateGeometryError, match="behind") as error:
        calibration.calibrate(points, pixels, WIDTH, HEIGHT)
    assert "nearly coplanar" in str(error.value) and "v pointing down" not in str(error.value)


def test_noise_free_near_planar_points_are_still_exact():
    # Degeneracy is relative to the noise: without noise a thin slab
    # determines the camera, and no warning is raised.
    points, pixels, k, rotation, t = thin_camera(1, thickness=1e-3, noise=0.0)
    result = calibration.calibrate(points, pixels, WIDTH, HEIGHT)
    np.testing.assert_allclose(result.K, k, rtol=1e-6, atol=1e-5)
    assert result.warnings == ()


def test_a_thin_but_usable_set_is_returned_with_its_uncertainty():
    points, pixels, k, *_ = thin_camera(3, thickness=0.1)
    result = calibration.calibrate(points, pixels, WIDTH, HEIGHT)
    (warning,) = result.warnings
    assert f"fx {result.fx:.4g} \u00b1 {result.std['fx']:.2g} px" in warning
    assert abs(result.fx - k[0, 0]) < 4 * result.std["fx"]
    # The thresholds are the caller's: a strict one refuses, a loose one is silent.
    with pytest.raises(DegenerateGeometryError, match="beyond the 0.5 %"):
        calibration.calibrate(points, pixels, WIDTH, HEIGHT, max_focal_rsd=0.005)
    assert calibration.calibrate(points, pixels, WIDTH, HEIGHT, warn_focal_rsd=np.inf).warnings == ()


def gross_outliers(seed, n=60, fraction=0.3):
    points, pixels, k, rotation, t = synthetic_camera(seed, n=n)
    rng = np.random.default_rng(seed + 900)
    noisy = pixels + rng.normal(0.0, 0.5, pixels.shape)
    bad = rng.permutation(n)[:int(fraction * n)]
    noisy[bad] += rng.uniform(30.0, 300.0, (bad.size, 2)) * rng.choice([-1.0, 1.0], (bad.size, 2))
    inliers = np.ones(n, dtype=bool)
    inliers[bad] = False
    return points, noisy, k, inliers


@pytest.mark.parametrize("seed", range(3))
def test_ransac_recovers_the_camera_and_flags_the_outliers(seed):
    points, noisy, k, truth = gross_outliers(seed)
    result = calibration.calibrate(points, noisy, WIDTH, HEIGHT, ransac_threshold=3.0, seed=seed)
    np.testing.assert_array_equal(result.inliers, truth)
    assert result.inlier_count == 42 and result.warnings == ()
    np.testing.assert_allclose([result.fx, result.fy], [k[0, 0], k[1, 1]], rtol=0.02)
    assert 0.4 < result.rms < 0.9
    assert np.all(result.errors[~truth] > 3.0)
    # Reproducible: the same seed gives the same camera, bit for bit.
    again = calibration.calibrate(points, noisy, WIDTH, HEIGHT, ransac_threshold=3.0, seed=seed)
    np.testing.assert_array_equal(again.K, result.K)
    # Without RANSAC the outliers are not hidden: refused, pointing to RANSAC.
    with pytest.raises(DegenerateGeometryError, match="RANSAC"):
        calibration.calibrate(points, noisy, WIDTH, HEIGHT)


def test_ransac_without_enough_agreement_raises():
    points, pixels, *_ = synthetic_camera(0, n=12)
    scrambled = np.random.default_rng(0).uniform(0, 1000, pixels.shape)
    with pytest.raises(DegenerateGeometryError, match="RANSAC found no camera"):
        calibration.calibrate(points, scrambled, WIDTH, HEIGHT, ransac_threshold=0.5, ransac_iterations=50)
    with pytest.raises(InvalidInputError, match="ransac_threshold"):
        calibration.calibrate(points, pixels, WIDTH, HEIGHT, ransac_threshold=-1.0)
    with pytest.raises(InvalidInputError, match="ransac_iterations"):
        calibration.calibrate(points, pixels, WIDTH, HEIGHT, ransac_threshold=1.0, ransac_iterations=0)


def test_too_many_points_are_refused_before_any_work():
    count = calibration.MAX_POINTS + 1
    with pytest.raises(InvalidInputError, match=f"at most {calibration.MAX_POINTS}"):
        calibration.calibrate(np.zeros((count, 3)), np.zeros((count, 2)), WIDTH, HEIGHT)


def test_many_points_take_linear_memory():
    # The DLT once took the full SVD of its (2n, 12) matrix, whose (2n, 2n)
    # left factor needs 12.8 GB for 20,000 points.
    points, pixels, k, *_ = synthetic_camera(2, n=20_000)
    result = calibration.calibrate(points, pixels, WIDTH, HEIGHT)
    np.testing.assert_allclose(result.K, k, rtol=1e-9, atol=1e-8)


@pytest.mark.parametrize("scale", [1e-200, 1e-3, 1e30, 1e200])
def test_any_world_scale_gives_the_same_camera(scale):
    points, pixels, k, rotation, t = synthetic_camera(0, n=20)
    result = calibration.calibrate(points * scale, pixels, WIDTH, HEIGHT)
    np.testing.assert_allclose(result.K, k, rtol=1e-9)
    np.testing.assert_allclose(result.R, rotation, atol=1e-10)
    np.testing.assert_allclose(result.t / scale, t, atol=1e-9)


def test_pixels_far_outside_the_image_are_refused():
    points, pixels, *_ = synthetic_camera(0, n=10)
    far = pixels.copy()
    far[4] = (1e250, 3.0)
    with pytest.raises(InvalidInputError, match="outside the 1920 x 1080 image.*row 5"):
        calibration.calibrate(points, far, WIDTH, HEIGHT)
