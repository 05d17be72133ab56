"""Camera calibration: Blender's own projection through the new camera lands on the given pixels."""

import bpy
import numpy as np
import pytest
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

# Non-coplanar points in a 4 x 3 x 2 box around the origin.
POINTS = [(-2.0, -1.5, 0.0), (2.0, -1.5, 0.3), (2.0, 1.5, -0.2), (-2.0, 1.5, 0.1), (0.0, 0.0, 1.9),
          (-1.0, 0.5, -1.0), (1.2, -0.4, 1.1), (0.3, 1.1, -1.4), (-1.6, -0.8, 1.5), (0.9, 0.7, 0.6)]


def pixels_of(scene, camera, locations):
    """Blender's projection in the top-left pixel convention (y down)."""
    width, height = scene.render.resolution_x, scene.render.resolution_y
    result = []
    for location in locations:
        ndc = world_to_camera_view(scene, camera, Vector(location))
        result.append((ndc.x * width, (1.0 - ndc.y) * height))
    return np.array(result)


def setup(make_empty, width, height, aspect=(1.0, 1.0), lens=35.0, shift=(0.0, 0.0), points=POINTS):
    """Empties at POINTS and their pixels through a reference camera, which is then deleted."""
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.pixel_aspect_x, scene.render.pixel_aspect_y = aspect
    data = bpy.data.cameras.new("Truth")
    data.lens, (data.shift_x, data.shift_y) = lens, shift
    truth = bpy.data.objects.new("Truth", data)
    scene.collection.objects.link(truth)
    truth.location = (3.0, -11.0, 4.5)
    truth.rotation_euler = (1.2, 0.05, 0.3)
    empties = [make_empty(f"Target {i}", location) for i, location in enumerate(points)]
    bpy.context.view_layer.update()
    pixels = pixels_of(scene, truth, points)
    assert np.all((pixels > 0) & (pixels < (width, height))), "test points must be in view"
    truth_settings = {"lens": lens, "shift": shift, "matrix": np.array(truth.matrix_world)}
    bpy.data.objects.remove(truth)
    bpy.data.cameras.remove(data)
    # The calibration must recover the pixel aspect itself.
    scene.render.pixel_aspect_x = scene.render.pixel_aspect_y = 1.0
    return empties, pixels, truth_settings


def fill_list(empties, pixels):
    rows = bpy.context.scene.animtools_calibration_points
    for ob, (x, y) in zip(empties, pixels):
        row = rows.add()
        row.target, row.pixel_x, row.pixel_y = ob, x, y


def scene_state():
    scene = bpy.context.scene
    render = scene.render
    return (sorted(bpy.data.objects.keys()), sorted(bpy.data.cameras.keys()), scene.camera,
            render.resolution_x, render.resolution_y, render.pixel_aspect_x, render.pixel_aspect_y)


@pytest.mark.parametrize("width, height, aspect, shift", [
    (1920, 1080, (1.0, 1.0), (0.0, 0.0)),        # landscape, square pixels
    (1920, 1080, (1.0, 1.0), (0.08, -0.05)),     # with lens shift
    (720, 486, (1.0, 1.1), (0.02, 0.03)),         # NTSC's 10:11 pixels
    (720, 576, (12 / 11, 1.0), (0.0, 0.0)),       # PAL's 12:11 pixels
    (1080, 1920, (1.0, 1.0), (0.03, 0.0)),        # portrait: a vertical sensor fit
])
def test_blender_round_trip_is_sub_pixel(make_empty, width, height, aspect, shift):
    empties, pixels, truth = setup(make_empty, width, height, aspect, shift=shift)
    fill_list(empties, pixels)
    assert bpy.ops.animtools.calibrate_camera() == {'FINISHED'}
    scene = bpy.context.scene
    camera = bpy.data.objects["Calibrated Camera"]
    assert camera.type == 'CAMERA' and scene.camera == camera
    assert (scene.render.resolution_x, scene.render.resolution_y) == (width, height)
    ratio = scene.render.pixel_aspect_x / scene.render.pixel_aspect_y
    assert ratio == pytest.approx(aspect[0] / aspect[1], rel=1e-4)
    bpy.context.view_layer.update()
    reprojected = pixels_of(scene, camera, POINTS)
    errors = np.linalg.norm(reprojected - pixels, axis=1)
    # Blender keeps camera settings in float32: far below a pixel, not 1e-9.
    assert errors.max() < 1e-3, errors
    # The list stores pixels in float32 (a few 1e-5 px at 1920).
    assert camera["animtools_reprojection_rms"] < 1e-4
    # The reference camera's 'AUTO' fit spans the sensor across the larger side; the
    # calibrated one states its fit and spans sensor_width across the width.
    expected_lens = truth["lens"] * max(width, height) / width if height > width else truth["lens"]
    assert camera.data.lens == pytest.approx(expected_lens, rel=1e-4)
    assert camera.data.sensor_fit == ('VERTICAL' if height > width else 'HORIZONTAL')
    assert (camera.data.shift_x, camera.data.shift_y) == pytest.approx(truth["shift"], abs=1e-5)
    np.testing.assert_allclose(np.array(camera.matrix_world), truth["matrix"], atol=1e-4)


def test_noisy_pixels_give_the_cores_error_and_update_a_named_camera(core, make_empty, tmp_path):
    empties, pixels, _ = setup(make_empty, 1280, 720)
    noisy = pixels + np.random.default_rng(4).normal(scale=0.7, size=pixels.shape)
    data = bpy.data.cameras.new("Shot")
    existing = bpy.data.objects.new("Shot", data)
    bpy.context.scene.collection.objects.link(existing)
    path = tmp_path / "points.csv"
    lines = ["object_name,pixel_x,pixel_y"] + [f"{ob.name},{float(x)!r},{float(y)!r}" for ob, (x, y) in zip(empties, noisy)]
    path.write_text("\n".join(lines) + "\n")
    assert bpy.ops.animtools.calibrate_camera(filepath=str(path), camera="Shot") == {'FINISHED'}
    assert "Calibrated Camera" not in bpy.data.objects
    located = np.array([tuple(ob.matrix_world.translation) for ob in empties])
    expected = core.camera.calibrate(located, noisy, 1280, 720)
    assert existing["animtools_reprojection_rms"] == pytest.approx(expected.rms, rel=1e-9)
    assert 0.1 < expected.rms < 2.0
    bpy.context.view_layer.update()
    reprojected = pixels_of(bpy.context.scene, existing, POINTS)
    np.testing.assert_allclose(reprojected, core.camera.project(located, expected), atol=1e-2)


def test_csv_without_header_and_list_agree(make_empty, tmp_path):
    empties, pixels, _ = setup(make_empty, 1920, 1080)
    path = tmp_path / "points.csv"
    path.write_text("".join(f"{ob.name}, {float(x)!r}, {float(y)!r}\n" for ob, (x, y) in zip(empties, pixels)))
    bpy.ops.animtools.calibrate_camera(filepath=str(path), camera="From CSV")
    fill_list(empties, pixels)
    bpy.ops.animtools.calibrate_camera(camera="From List")
    first, second = bpy.data.objects["From CSV"], bpy.data.objects["From List"]
    np.testing.assert_allclose(np.array(first.matrix_world), np.array(second.matrix_world), atol=1e-4)
    assert first.data.lens == pytest.approx(second.data.lens, rel=1e-5)


def test_add_and_remove_rows(make_empty):
    make_empty("A")
    make_empty("B", (1.0, 0.0, 0.0))
    bpy.ops.animtools.calibration_point_add()
    scene = bpy.context.scene
    assert sorted(row.target.name for row in scene.animtools_calibration_points) == ["A", "B"]
    bpy.ops.animtools.calibration_point_add()  # both listed already: one empty row
    assert len(scene.animtools_calibration_points) == 3 and scene.animtools_calibration_points[2].target is None
    scene.animtools_calibration_index = 0
    bpy.ops.animtools.calibration_point_remove()
    assert len(scene.animtools_calibration_points) == 2


def test_too_few_points(make_empty):
    empties, pixels, _ = setup(make_empty, 1920, 1080)
    fill_list(empties[:5], pixels[:5])
    before = scene_state()
    with pytest.raises(RuntimeError, match="at least 6 points"):
        bpy.ops.animtools.calibrate_camera()
    assert scene_state() == before


def test_coplanar_empties(make_empty):
    flat = [(x, y, 0.0) for x, y, _ in POINTS]
    empties, pixels, _ = setup(make_empty, 1920, 1080, points=flat)
    fill_list(empties, pixels)
    before = scene_state()
    with pytest.raises(RuntimeError, match="coplanar"):
        bpy.ops.animtools.calibrate_camera()
    assert scene_state() == before


def test_unknown_names_and_malformed_csv(make_empty, tmp_path):
    empties, pixels, _ = setup(make_empty, 1920, 1080)
    before = scene_state()
    rows = [f"{ob.name},{x},{y}" for ob, (x, y) in zip(empties, pixels)]
    cases = {
        "ghost.csv": (["name,x,y"] + rows + ["Ghost,10,20"], "No object named 'Ghost'"),
        "short.csv": (rows[:2] + ["Target 2,10"] + rows[3:], "line 3: expected object_name,pixel_x,pixel_y"),
        "text.csv": (rows[:4] + ["Target 4,ten,20"] + rows[5:], "line 5: pixel coordinates 'ten'"),
        "empty.csv": (["name,x,y"], "holds no"),
    }
    for name, (lines, message) in cases.items():
        path = tmp_path / name
        path.write_text("\n".join(lines) + "\n")
        with pytest.raises(RuntimeError, match=message):
            bpy.ops.animtools.calibrate_camera(filepath=str(path))
    with pytest.raises(RuntimeError, match="does not exist"):
        bpy.ops.animtools.calibrate_camera(filepath=str(tmp_path / "missing.csv"))
    assert scene_state() == before


def test_bad_list_and_camera(make_empty):
    empties, pixels, _ = setup(make_empty, 1920, 1080)
    fill_list(empties, pixels)
    before = scene_state()
    with pytest.raises(RuntimeError, match="is a empty, not a camera"):
        bpy.ops.animtools.calibrate_camera(camera="Target 0")
    with pytest.raises(RuntimeError, match="Blender keeps at most"):
        bpy.ops.animtools.calibrate_camera(camera="Ж" * 200)
    bpy.context.scene.animtools_calibration_points.add()
    with pytest.raises(RuntimeError, match="row 11 has no object"):
        bpy.ops.animtools.calibrate_camera()
    assert scene_state() == before
    bpy.context.scene.animtools_calibration_points.clear()
    with pytest.raises(RuntimeError, match="Add calibration points"):
        bpy.ops.animtools.calibrate_camera()
    assert scene_state() == before


@pytest.mark.parametrize("settings, message", [
    (dict(sensor_width=0.5), "Sensor width must be at least 1 mm"),
    (dict(sensor_width=float("inf")), "sensor_width must be a positive number"),
    (dict(use_ransac=True, ransac_threshold=-1.0), "ransac_threshold must be a positive number"),
])
def test_values_blender_would_clamp_are_refused(make_empty, settings, message):
    empties, pixels, _ = setup(make_empty, 1920, 1080)
    fill_list(empties, pixels)
    before = scene_state()
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.animtools.calibrate_camera(**settings)
    assert scene_state() == before


def write_csv(path, empties, pixels):
    path.write_text("".join(f"{ob.name},{float(x)!r},{float(y)!r}\n" for ob, (x, y) in zip(empties, pixels)))


def slab(count, thickness, seed=0):
    rng = np.random.default_rng(seed)
    return [tuple(p) for p in rng.uniform(-2.0, 2.0, (count, 3)) * (1.0, 1.0, thickness)]


def test_near_planar_empties_are_refused_and_change_nothing(make_empty, tmp_path):
    # 0.5 px noise on a slab 1e-3 as thick as it is wide once gave a wrong
    # camera with a sub-pixel RMS.
    points = slab(30, 1e-3)
    empties, pixels, _ = setup(make_empty, 1920, 1080, points=points)
    noisy = pixels + np.random.default_rng(1).normal(scale=0.5, size=pixels.shape)
    path = tmp_path / "slab.csv"
    write_csv(path, empties, noisy)
    before = scene_state()
    with pytest.raises(RuntimeError, match="coplanar"):
        bpy.ops.animtools.calibrate_camera(filepath=str(path))
    assert scene_state() == before


def test_a_poorly_determined_camera_is_kept_with_a_warning(core, make_empty, tmp_path, capfd):
    points = slab(40, 0.25, seed=3)
    empties, pixels, truth = setup(make_empty, 1920, 1080, points=points)
    noisy = pixels + np.random.default_rng(2).normal(scale=0.5, size=pixels.shape)
    path = tmp_path / "slab.csv"
    write_csv(path, empties, noisy)
    located = np.array([tuple(ob.matrix_world.translation) for ob in empties])
    expected = core.camera.calibrate(located, noisy, 1920, 1080)
    assert expected.warnings, "the case must be in the warning band"
    assert bpy.ops.animtools.calibrate_camera(filepath=str(path)) == {'FINISHED'}
    camera = bpy.data.objects["Calibrated Camera"]
    assert camera["animtools_calibration_warning"] == expected.warnings[0]
    assert camera["animtools_focal_std"] == pytest.approx(max(expected.std["fx"], expected.std["fy"]))
    assert "poorly determined" in capfd.readouterr().out


def test_ransac_ignores_mistyped_pixels(make_empty, tmp_path):
    points = [tuple(p) for p in np.random.default_rng(5).uniform(-2.0, 2.0, (30, 3))]
    empties, pixels, truth = setup(make_empty, 1920, 1080, points=points)
    wrong = pixels.copy()
    wrong[::3] += (150.0, -90.0)  # 10 of 30 rows mistyped
    path = tmp_path / "typos.csv"
    write_csv(path, empties, wrong)
    before = scene_state()
    with pytest.raises(RuntimeError, match="RANSAC"):
        bpy.ops.animtools.calibrate_camera(filepath=str(path))
    assert scene_state() == before
    assert bpy.ops.animtools.calibrate_camera(filepath=str(path), use_ransac=True, ransac_threshold=2.0) == {'FINISHED'}
    camera = bpy.data.objects["Calibrated Camera"]
    assert (camera["animtools_inliers"], camera["animtools_points"]) == (20, 30)
    assert camera.data.lens == pytest.approx(truth["lens"], rel=1e-4)
    np.testing.assert_allclose(np.array(camera.matrix_world), truth["matrix"], atol=1e-3)


def test_hostile_csv_files_give_one_clear_error(make_empty, tmp_path):
    empties, pixels, _ = setup(make_empty, 1920, 1080)
    rows = [f"{ob.name},{x},{y}" for ob, (x, y) in zip(empties, pixels)]
    before = scene_state()
    cases = {
        "latin1.csv": (("\n".join(rows) + "\nCaf\u00e9,1,2\n").encode("latin-1"), "not UTF-8 text"),
        "nul.csv": (("\n".join(rows) + "\n").encode() + b"\0\0", "NUL bytes"),
        "field.csv": (("\n".join(rows) + "\n" + "x" * 200_000 + ",1,2\n").encode(), "line 11: field larger"),
        "nan.csv": (("\n".join(rows[:3] + ["Target 3,nan,20"] + rows[4:]) + "\n").encode(), "line 4: .*not finite"),
        "inf.csv": (("\n".join(rows[:3] + ["Target 3,5,-inf"]) + "\n").encode(), "line 4: .*not finite"),
        "wide.csv": (("\n".join(rows[:6] + ["Target 6,1,2,3"]) + "\n").encode(), "line 7: expected .* 4 field"),
        "far.csv": (("\n".join(rows[:6] + ["Target 6,1e300,2"]) + "\n").encode(), "outside the 1920 x 1080"),
        "many.csv": ("".join(f"P{i},1,2\n" for i in range(100_001)).encode(), "at most 100000"),
        "ghosts.csv": ("".join(f"Ghost {i},1,2\n" for i in range(20)).encode(), "'Ghost 4' and 15 more"),
    }
    for name, (data, message) in cases.items():
        path = tmp_path / name
        path.write_bytes(data)
        with pytest.raises(RuntimeError, match=message):
            bpy.ops.animtools.calibrate_camera(filepath=str(path))
    huge = tmp_path / "huge.csv"
    with open(huge, "wb") as handle:
        handle.truncate(40 * 2 ** 20)  # sparse: refused by its size, never read
    with pytest.raises(RuntimeError, match="40.0 MiB"):
        bpy.ops.animtools.calibrate_camera(filepath=str(huge))
    assert scene_state() == before


def test_ransac_on_a_clean_list_keeps_every_point(make_empty):
    empties, pixels, _ = setup(make_empty, 1920, 1080)
    fill_list(empties, pixels)
    scene = bpy.context.scene
    assert bpy.ops.animtools.calibrate_camera(use_ransac=True, ransac_threshold=1.5) == {'FINISHED'}
    assert (scene.camera["animtools_inliers"], scene.camera["animtools_points"]) == (10, 10)
    assert scene.camera["animtools_calibration_warning"] == ""
