"""The artists' UI (issue 15): what the panels draw, what the operators say and where their output goes.

Panels and redo panels are drawn into :class:`Recorder`, a stand-in for
``bpy.types.UILayout`` that keeps what was drawn and with which layout
settings, so the layout rules can be checked without a window.
"""

import importlib
import math
import os
import sys
import types

import bmesh
import bpy
import numpy as np
import pytest


# -- a recording layout ------------------------------------------------------------------------------


def operator_rna(idname):
    """The RNA of an operator given its bl_idname: its description and its properties."""
    module, _, name = idname.partition(".")
    return getattr(getattr(bpy.ops, module), name).get_rna_type()


class OperatorButton:
    """The properties of an operator button, as a panel fills them in."""

    def __init__(self, idname):
        object.__setattr__(self, "idname", idname)
        object.__setattr__(self, "bl_rna", operator_rna(idname))
        object.__setattr__(self, "values", {})

    def __setattr__(self, name, value):
        assert name in self.bl_rna.properties, f"{self.idname} has no property {name}"
        self.values[name] = value

    def __getattr__(self, name):
        return self.values[name]


class Recorder:
    """What a draw function puts into a layout: sub-layouts and items, in order.

    Each item is a tuple ``(kind, details, split)`` where ``split`` is the
    layout's ``use_property_split`` when the item was added, as Blender reads it.
    """

    def __init__(self, kind="layout", parent=None, **options):
        self.kind, self.options, self.items = kind, options, []
        self.use_property_split = parent.use_property_split if parent is not None else False
        self.use_property_decorate = parent.use_property_decorate if parent is not None else True
        self.active = self.enabled = True
        self.alert = False
        self.scale_x = self.scale_y = 1.0
        self.alignment = 'EXPAND'

    def _child(self, kind, **options):
        child = Recorder(kind, self, **options)
        self.items.append(child)
        return child

    def row(self, **options):
        return self._child("row", **options)

    def column(self, **options):
        return self._child("column", **options)

    def split(self, **options):
        return self._child("split", **options)

    def box(self):
        return self._child("box")

    def grid_flow(self, **options):
        return self._child("grid_flow", **options)

    def _item(self, kind, details):
        self.items.append((kind, details, self.use_property_split))

    def label(self, text="", icon='NONE', **_):
        self._item("label", {"text": text, "icon": icon})

    def prop(self, data, prop, **options):
        self._item("prop", {"data": data, "prop": prop, **options})

    def prop_search(self, data, prop, search_data, search_prop, **options):
        self._item("prop", {"data": data, "prop": prop, "search": search_prop, **options})

    def operator(self, idname, **options):
        button = OperatorButton(idname)
        self._item("operator", {"idname": idname, "button": button, **options})
        return button

    def operator_menu_enum(self, idname, prop, **options):
        self._item("menu", {"idname": idname, "prop": prop, **options})

    def menu(self, menu, **options):
        self._item("menu", {"menu": menu, **options})

    def template_list(self, *arguments, **options):
        self._item("list", {"arguments": arguments, **options})

    def separator(self, **_):
        self._item("separator", {})

    def walk(self):
        """Every item below this layout with the chain of layouts it sits in."""
        for item in self.items:
            if isinstance(item, Recorder):
                for found, chain in item.walk():
                    yield found, [self] + chain
            else:
                yield item, [self]

    def kinds(self):
        return [item.kind if isinstance(item, Recorder) else item[0] for item in self.items]


class Context:
    """``bpy.context`` with some members replaced (what a panel in another editor would see)."""

    def __init__(self, **members):
        self._members = members

    def __getattr__(self, name):
        return self._members[name] if name in self._members else getattr(bpy.context, name)


def draw_panel(name, context=None):
    layout = Recorder()
    getattr(bpy.types, name).draw(types.SimpleNamespace(layout=layout), context or bpy.context)
    return layout


def drawn_props(layout):
    return [item[1]["prop"] for item, _ in layout.walk() if item[0] == "prop"]


# -- fixtures and scene helpers ---------------------------------------------------------------------------


@pytest.fixture
def modules(addon_package):
    paths = {"common": "operators._common", "compat": "operators.compat", "panels": "panels._common",
             "kinematics_panel": "panels.kinematics", "dh_data": "operators.kinematics.dh_data",
             "dh_table": "operators.kinematics.dh_table", "calibration": "operators.camera.calibration",
             "video": "operators.camera.video", "channels": "operators.curves.channels",
             "mass": "operators.dynamics.mass_properties", "keyframes": "operators._keyframes"}
    return types.SimpleNamespace(**{key: importlib.import_module(f"{addon_package}.{path}")
                                    for key, path in paths.items()})


@pytest.fixture
def prefs(addon_package):
    preferences = bpy.context.preferences.addons[addon_package].preferences
    saved = preferences.collection_name, preferences.show_equations
    yield preferences
    preferences.collection_name, preferences.show_equations = saved


def cube(name, location=(0.0, 0.0, 0.0), size=2.0):
    shape = bmesh.new()
    bmesh.ops.create_cube(shape, size=size)
    mesh = bpy.data.meshes.new(name)
    shape.to_mesh(mesh)
    shape.free()
    ob = bpy.data.objects.new(name, mesh)
    ob.location = location
    bpy.context.scene.collection.objects.link(ob)
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    bpy.context.view_layer.update()
    return ob


def animtools_classes(prefix):
    """Every class of the add-on named ANIMTOOLS_<prefix>_..., from its modules (property groups
    are not in bpy.types)."""
    package = bpy.types.ANIMTOOLS_PT_view3d.__module__.rpartition(".panels")[0]
    found = {}
    for name, module in list(sys.modules.items()):
        if name.startswith(package + ".") and module is not None:
            for attribute, value in vars(module).items():
                if attribute.startswith(f"ANIMTOOLS_{prefix}_") and isinstance(value, type):
                    found[attribute] = value
    return [found[name] for name in sorted(found)]


def animtools_class(name):
    (cls,) = [cls for cls in animtools_classes(name.split("_")[1]) if cls.__name__ == name]
    return cls


def rna_of(cls):
    """The RNA struct of an AnimTools class: an operator's from bpy.ops, else the class's own."""
    return operator_rna(cls.bl_idname) if issubclass(cls, bpy.types.Operator) else cls.bl_rna


def operators_with_references():
    return [cls for cls in animtools_classes("OT") if getattr(cls, "reference", "")]


def scene_state():
    return (sorted(bpy.data.objects.keys()), sorted(bpy.data.collections.keys()), sorted(bpy.data.actions.keys()),
            [(ob.name, tuple(map(tuple, ob.matrix_world)), ob.animation_data is not None) for ob in bpy.data.objects])


# -- 1. the first click: a "//" path in an unsaved file -----------------------------------------------------

NOISE = dict(amplitude=0.2, frequency=1.5, octaves=2, frame_start=1, frame_end=4)


def test_the_default_cache_path_of_an_unsaved_file_bakes_into_blenders_temporary_folder(capfd):
    ob = cube("Rock")
    assert not bpy.data.filepath
    capfd.readouterr()
    assert bpy.ops.animtools.bake_noise_displacement(**NOISE) == {'FINISHED'}
    report = capfd.readouterr().out
    cache = os.path.join(bpy.app.tempdir, "noise", "Rock.pc2")
    assert os.path.isfile(cache)
    modifier = ob.modifiers["AnimTools Noise Cache"]
    assert os.path.samefile(bpy.path.abspath(modifier.filepath), cache)
    assert "temporary folder" in report and bpy.app.tempdir in report


def test_a_saved_file_bakes_beside_the_blend_and_says_nothing_of_a_temporary_folder(tmp_path, capfd):
    ob = cube("Rock")
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "scene.blend"))
    capfd.readouterr()
    assert bpy.ops.animtools.bake_noise_displacement(**NOISE) == {'FINISHED'}
    report = capfd.readouterr().out
    assert (tmp_path / "noise" / "Rock.pc2").is_file()
    assert ob.modifiers["AnimTools Noise Cache"].filepath == "//noise/Rock.pc2"
    assert "temporary" not in report


def test_an_export_to_a_blend_relative_path_of_an_unsaved_file_is_refused_not_lost():
    assert bpy.ops.animtools.dh_build_armature(source='PLANAR_3R') == {'FINISHED'}
    with pytest.raises(RuntimeError, match="not been saved yet; save the .blend first"):
        bpy.ops.animtools.dh_export(filepath="//table.json")


# -- 2. labels, references, precision and units ---------------------------------------------------------------


@pytest.mark.parametrize("show", [True, False])
def test_the_equation_reference_is_a_small_line_under_the_button_not_beside_it(modules, prefs, show):
    prefs.show_equations = show
    layout = Recorder()
    modules.panels.draw_tool(layout, bpy.context, "animtools.closest_points")
    (column,) = layout.items
    assert column.kind == "column"
    assert column.kinds() == (["operator", "row"] if show else ["operator"])
    if show:
        note = column.items[1]
        assert note.items == [("label", {"text": "Eq. B.30", "icon": 'NONE'}, False)]
        assert note.scale_y < 1.0 and not note.active


def test_every_reference_a_button_shows_is_in_its_tooltip():
    found = operators_with_references()
    assert len(found) >= 15
    for cls in found:
        assert cls.reference in rna_of(cls).description, cls.__name__


def test_button_labels_fit_the_default_sidebar():
    # About 30 characters fit a full-width button at the default sidebar width and UI scale 1.
    for cls in animtools_classes("OT"):
        assert len(cls.bl_label) <= 28, cls.bl_label
    assert bpy.types.ANIMTOOLS_OT_closest_points.bl_label == "Closest Points"


def _float_properties():
    groups = animtools_classes("OT") + animtools_classes("PG")
    for cls in groups:
        for prop in rna_of(cls).properties:
            if prop.type == 'FLOAT' and not prop.is_array:
                yield cls.__name__, prop


def test_every_float_shows_its_default_readably():
    # 0.001 shown as "0.00" was the issue; every default must survive the display rounding.
    checked = 0
    for owner, prop in _float_properties():
        shown = math.degrees(prop.default) if prop.subtype == 'ANGLE' else prop.default
        if shown == 0.0 or abs(shown) > 1e30:
            continue
        assert abs(round(shown, prop.precision) - shown) <= 0.05 * abs(shown), (owner, prop.identifier)
        checked += 1
    assert checked >= 20
    assert animtools_class("ANIMTOOLS_PG_tcb_curve").bl_rna.properties["tolerance"].precision >= 3


@pytest.mark.parametrize("owner, prop, subtype, unit", [
    ("ANIMTOOLS_PG_dh_joint", "a", 'DISTANCE', 'LENGTH'),
    ("ANIMTOOLS_PG_dh_joint", "d", 'DISTANCE', 'LENGTH'),
    ("ANIMTOOLS_PG_dh_joint", "alpha", 'ANGLE', 'ROTATION'),
    ("ANIMTOOLS_PG_dh_joint", "theta", 'ANGLE', 'ROTATION'),
    ("ANIMTOOLS_PG_dh_joint", "min_angle", 'ANGLE', 'ROTATION'),
    ("ANIMTOOLS_PG_dh_joint", "max_distance", 'DISTANCE', 'LENGTH'),
    ("ANIMTOOLS_OT_dh_solve_ik", "tolerance", 'DISTANCE', 'LENGTH'),
    ("ANIMTOOLS_OT_dh_solve_ik", "angle_tolerance", 'ANGLE', 'ROTATION'),
    ("ANIMTOOLS_PG_noise_settings", "amplitude", 'DISTANCE', 'LENGTH'),
    ("ANIMTOOLS_OT_bake_noise_transform", "location", 'DISTANCE', 'LENGTH'),
    ("ANIMTOOLS_OT_bake_noise_transform", "rotation", 'ANGLE', 'ROTATION'),
    ("ANIMTOOLS_OT_bake_dynamics", "ground_height", 'DISTANCE', 'LENGTH'),
    ("ANIMTOOLS_OT_bake_dynamics", "velocity", 'VELOCITY', 'VELOCITY'),
    ("ANIMTOOLS_OT_bake_dynamics", "gravity", 'ACCELERATION', 'ACCELERATION'),
    ("ANIMTOOLS_OT_bake_dynamics", "step", None, 'TIME_ABSOLUTE'),
    ("ANIMTOOLS_OT_bake_dynamics", "mass", None, 'MASS'),
    ("ANIMTOOLS_OT_calibrate_camera", "sensor_width", None, 'CAMERA'),
    ("ANIMTOOLS_OT_calibrate_camera", "ransac_threshold", 'PIXEL', None),
    ("ANIMTOOLS_PG_calibration_point", "pixel_x", 'PIXEL', None),
    ("ANIMTOOLS_OT_video_preset", "duration", None, 'TIME_ABSOLUTE'),
])
def test_lengths_angles_and_other_quantities_carry_their_units(owner, prop, subtype, unit):
    rna = rna_of(animtools_class(owner)).properties[prop]
    if subtype is not None:
        assert rna.subtype == subtype
    if unit is not None:
        assert rna.unit == unit


# -- 3. names and places of what AnimTools creates ---------------------------------------------------------


@pytest.mark.parametrize("operator, options, names", [
    ("convex_hull", {}, ["Cube_hull"]),
    ("bounding_sphere", {"add_mesh": True}, ["Cube_sphere", "Cube_sphere_mesh"]),
    ("bounding_box", {}, ["Cube_box"]),
    ("bounding_slabs", {"directions": '18'}, ["Cube_kdop18"]),
    ("convex_hull", {"group": 'ALL', "objects": "Cube, Other"}, ["Selection_hull"]),
    ("convex_hull", {"prefix": "UCX_"}, ["UCX_Cube_00"]),
])
def test_volumes_are_named_after_their_source_and_kind(prefs, operator, options, names):
    cube("Other", location=(4.0, 0.0, 0.0)).select_set(False)
    cube("Cube")
    assert getattr(bpy.ops.animtools, operator)(**{"objects": "Cube", **options}) == {'FINISHED'}
    collection = bpy.data.collections[prefs.collection_name]
    assert sorted(ob.name for ob in collection.objects) == names
    assert bpy.data.objects["Cube"].users_collection == (bpy.context.scene.collection,)


def test_everything_goes_into_the_output_collection_of_the_preferences(prefs, make_empty):
    from test_bl_calibration import fill_list, setup

    prefs.collection_name = "Made by AnimTools"
    fill_list(*setup(make_empty, 1920, 1080)[:2])
    cube("Cube")
    assert bpy.ops.animtools.bounding_box(objects="Cube") == {'FINISHED'}
    assert bpy.ops.animtools.dh_build_armature(source='PUMA560') == {'FINISHED'}
    arm = bpy.context.active_object
    assert bpy.ops.animtools.calibrate_camera(camera="") == {'FINISHED'}
    made = bpy.data.collections["Made by AnimTools"]
    assert {"Cube_box", arm.name, "Calibrated Camera"} <= {ob.name for ob in made.objects}
    assert "AnimTools" not in bpy.data.collections
    for name in ("Cube_box", arm.name, "Calibrated Camera"):
        assert bpy.data.objects[name].users_collection == (made,)


def test_a_new_armature_is_refused_when_the_output_collection_is_excluded(modules):
    collection = bpy.data.collections.new("AnimTools")
    bpy.context.scene.collection.children.link(collection)
    bpy.context.view_layer.layer_collection.children["AnimTools"].exclude = True
    before = scene_state(), sorted(bpy.data.armatures.keys())
    with pytest.raises(RuntimeError, match="'AnimTools' is excluded from the view layer"):
        bpy.ops.animtools.dh_build_armature(source='PUMA560')
    assert (scene_state(), sorted(bpy.data.armatures.keys())) == before


def test_a_linked_output_collection_gets_a_local_one_beside_it(tmp_path):
    library = tmp_path / "library.blend"
    linked = bpy.data.collections.new("AnimTools")
    bpy.data.libraries.write(str(library), {linked})
    bpy.data.collections.remove(linked)
    with bpy.data.libraries.load(str(library), link=True) as (source, target):
        target.collections = ["AnimTools"]
    bpy.context.scene.collection.children.link(target.collections[0])
    cube("Cube")
    assert bpy.ops.animtools.bounding_box(objects="Cube") == {'FINISHED'}
    (owner,) = bpy.data.objects["Cube_box"].users_collection
    assert owner.name == "AnimTools" and owner.library is None


def test_preset_armatures_take_the_menu_label_and_keep_the_core_name_as_data(modules):
    assert bpy.ops.animtools.dh_build_armature(source='PLANAR_3R') == {'FINISHED'}
    arm = bpy.context.active_object
    assert arm.name == "Planar 3R Arm (Table B.3)"
    assert arm.animtools_dh.chain_name == "planar arm (Table B.3)"
    labels = {identifier: label for identifier, label, _ in modules.dh_table.PRESET_ITEMS}
    assert labels["STANFORD"] == "Stanford Arm" and labels["PUMA560"] == "Puma 560"
    assert labels["PLANAR_3R"] == "Planar 3R Arm (Table B.3)"


# -- 4. words -----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("count, nouns, text", [
    (1, ("mesh", "meshes"), "1 mesh"), (3, ("mesh", "meshes"), "3 meshes"), (0, ("key",), "0 keys"),
    (1, ("bounding box", "bounding boxes"), "1 bounding box"), (2, ("F-curve",), "2 F-curves"),
])
def test_count_noun(modules, count, nouns, text):
    assert modules.common.count_noun(count, *nouns) == text


def test_reports_use_proper_plurals(capfd):
    cube("A", location=(-3.0, 0.0, 0.0))
    cube("B", location=(3.0, 0.0, 0.0))
    capfd.readouterr()
    bpy.ops.animtools.bounding_box(objects="A")
    bpy.ops.animtools.bounding_box(objects="A, B", prefix="again ")
    bpy.ops.animtools.bounding_slabs(objects="A")
    bpy.ops.animtools.bake_noise_displacement(objects="A, B", output='SHAPE_KEYS', **NOISE)
    report = capfd.readouterr().out
    assert "Created 1 bounding box in 'AnimTools'" in report
    assert "Created 2 bounding boxes in 'AnimTools'" in report
    assert "Created 1 k-DOP in 'AnimTools'" in report
    assert "Baked 4 frames of 2 meshes to shape keys" in report
    assert "(s)" not in report and "(es)" not in report


def test_video_standards_read_as_words_and_keep_their_identifiers(modules):
    labels = {identifier: label for identifier, label, _ in modules.video.STANDARD_ITEMS}
    assert labels["FILM_23976"] == "Film 23.976 fps"
    assert labels["HD_720P5994"] == "HD 720p 59.94"
    assert labels["NTSC_SQUARE"] == "NTSC Square Pixels"
    assert all("_" not in label for label in labels.values())
    assert bpy.ops.animtools.video_preset(standard='HD_720P5994') == {'FINISHED'}


def test_the_loop_setting_says_that_zero_means_off():
    loop = animtools_class("ANIMTOOLS_PG_noise_settings").bl_rna.properties["loop_period"]
    assert loop.name == "Loop Period" and "0: no loop" in loop.description


def test_no_british_spelling_in_what_users_read():
    for cls in animtools_classes("OT") + animtools_classes("PG"):
        rna = rna_of(cls)
        texts = [rna.description] + [p.name + " " + p.description for p in rna.properties]
        for text in texts:
            for word in ("Centre", "centre", "metre", "normalise", "neighbour", "colour"):
                assert word not in text, (cls.__name__, text)


def test_graph_editor_channels_are_named_as_blender_names_them(modules, make_empty):
    ob = make_empty("Mover")
    compat = modules.compat
    label = modules.channels.channel_label
    for path, index, text in (("location", 0, "X Location"), ("rotation_quaternion", 0, "W Quaternion Rotation"),
                              ("rotation_euler", 2, "Z Euler Rotation"), ("scale", 1, "Y Scale"),
                              ('pose.bones["Upper Arm"].location', 1, "Upper Arm: Y Location"),
                              ('pose.bones["Upper Arm"].rotation_quaternion', 3, "Upper Arm: Z Quaternion Rotation"),
                              ("no_such_property", 0, "no_such_property[0]")):
        fcurve = compat.ensure_fcurve(ob, path, index)
        assert label(fcurve) == text
    assert label(ob.driver_add("scale", 2)) == "Z Scale"


def test_mass_properties_show_units_of_the_scene(modules):
    scene = bpy.context.scene
    ob = cube("Block")
    assert bpy.ops.animtools.mass_properties(objects="Block", density=1000.0) == {'FINISHED'}
    figures = modules.mass.measured(ob)
    scene.unit_settings.system = 'METRIC'
    assert modules.mass.in_scene_units(scene, 'VOLUME', figures["volume"]) == "8 m\u00b3"
    assert modules.mass.in_scene_units(scene, 'MASS', figures["mass"]) == "8 t"
    assert modules.mass.inertia_unit(scene) == ("kg m\u00b2", 1.0)
    scene.unit_settings.scale_length = 0.01  # a centimeter scene: a 2-unit cube is 2 cm wide
    assert modules.mass.in_scene_units(scene, 'VOLUME', figures["volume"]) == "8 cm\u00b3"
    scene.unit_settings.system = 'NONE'
    assert modules.mass.in_scene_units(scene, 'VOLUME', figures["volume"]) == "8"
    assert modules.mass.inertia_unit(scene) == ("", 1.0)
    # The panel shows the stored figures with those units.
    scene.unit_settings.system, scene.unit_settings.scale_length = 'METRIC', 1.0
    texts = [item[1]["text"] for item, _ in draw_panel("ANIMTOOLS_PT_view3d_physics").walk() if item[0] == "label"]
    assert "8 m\u00b3" in texts and "8 t" in texts and "Inertia (kg m\u00b2)" in texts


# -- 5. fields and pickers ---------------------------------------------------------------------------------


def test_the_dh_list_shows_each_joint_by_name_and_type_and_the_active_one_in_full_below(modules):
    # Five numbers beside a name do not fit a row at the default sidebar width: the list shows the
    # name and the type's icon, as Blender's own lists do, and the active joint's values go below.
    assert bpy.ops.animtools.dh_build_armature(source='STANFORD') == {'FINISHED'}
    dh = bpy.context.active_object.animtools_dh
    icons = {identifier: icon for identifier, _, _, icon, _ in modules.dh_data.TYPE_ITEMS}
    assert [row.joint_type for row in dh.joints].count('PRISMATIC') == 1  # the Stanford arm's third joint
    for joint in dh.joints:
        row = Recorder()
        modules.kinematics_panel.ANIMTOOLS_UL_dh_joints.draw_item(
            types.SimpleNamespace(layout_type='DEFAULT'), bpy.context, row, dh, joint, 0, dh, "active_index")
        (item,) = [item for item, _ in row.walk()]
        assert item[0] == "prop" and item[1]["prop"] == "name" and item[1]["text"] == ""
        assert item[1]["icon"] == icons[joint.joint_type]
    prismatic = [row.joint_type for row in dh.joints].index('PRISMATIC')
    for active, (low, high) in ((0, ("min_angle", "max_angle")), (prismatic, ("min_distance", "max_distance"))):
        dh.active_index = active
        layout = draw_panel("ANIMTOOLS_PT_view3d_kinematics")
        items = [item for item, _ in layout.walk()]
        at_list = next(i for i, item in enumerate(items) if item[0] == "list")
        assert "label" not in [item[0] for item in items[at_list - 2:at_list]], "headings over the list"
        below = [item for item in items[at_list:] if item[0] == "prop" and item[1]["data"] == dh.joints[active]]
        assert [item[1]["prop"] for item in below] == ["name", "joint_type", "a", "alpha", "d", "theta",
                                                        "use_limits", low, high]
        # Each with its own label (the property's name, its tooltip the description) in a split layout.
        assert all(item[2] and "text" not in item[1] for item in below)
        units = {prop: dh.joints[active].bl_rna.properties[prop].subtype for prop in ("a", "alpha", "d", "theta", low)}
        assert units == {"a": 'DISTANCE', "alpha": 'ANGLE', "d": 'DISTANCE', "theta": 'ANGLE',
                         low: 'ANGLE' if active == 0 else 'DISTANCE'}


def test_the_noise_cache_path_takes_the_whole_width_of_the_panel():
    bpy.context.scene.animtools_noise.output = 'PC2'
    layout = draw_panel("ANIMTOOLS_PT_view3d_noise")
    (path,) = [item for item, _ in layout.walk() if item[0] == "prop" and item[1]["prop"] == "filepath"]
    # An empty text in Blender's split layout drops the label column: the field spans the row.
    assert path[2] and path[1].get("text") == ""
    props = drawn_props(layout)
    assert props.index("filepath") == props.index("output") + 1, "the path is not right under Output"


def test_the_ik_target_picker_offers_neither_the_armature_nor_what_its_bones_carry(modules, make_empty):
    assert bpy.ops.animtools.dh_build_armature(source='PUMA560') == {'FINISHED'}
    arm = bpy.context.active_object
    dh = arm.animtools_dh
    free, carried, below = make_empty("Free"), make_empty("Carried"), make_empty("Below")
    carried.parent, carried.parent_type, carried.parent_bone = arm, 'BONE', dh.tool_bone
    below.parent = carried
    poll = modules.dh_data._ik_target_poll
    assert [poll(dh, ob) for ob in (arm, free, carried, below)] == [False, True, False, False]


def test_the_calibration_camera_picker_offers_only_cameras(modules, make_empty):
    camera = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    scene = bpy.context.scene
    assert modules.calibration._is_camera(scene, camera) and not modules.calibration._is_camera(scene, make_empty("E"))
    assert scene.bl_rna.properties["animtools_calibration_camera"].fixed_type.identifier == "Object"


def test_a_file_that_named_its_calibration_camera_as_text_loads_with_the_camera_picked(modules, tmp_path):
    camera = bpy.data.objects.new("Shot Cam", bpy.data.cameras.new("Shot Cam"))
    bpy.context.scene.collection.objects.link(camera)
    # What AnimTools stored before the camera field became a picker.
    storage = modules.compat.registered_properties(bpy.context.scene)
    storage[modules.calibration.CAMERA_SETTING] = "Shot Cam"
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "old.blend"))
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "old.blend"))
    assert bpy.context.scene.animtools_calibration_camera == bpy.data.objects["Shot Cam"]


def test_the_calibration_panel_passes_the_picked_camera_by_name():
    camera = bpy.data.objects.new("Shot Cam", bpy.data.cameras.new("Shot Cam"))
    bpy.context.scene.animtools_calibration_camera = camera
    layout = draw_panel("ANIMTOOLS_PT_view3d_camera")
    (button,) = [item[1]["button"] for item, _ in layout.walk()
                 if item[0] == "operator" and item[1]["idname"] == "animtools.calibrate_camera"]
    assert button.camera == "Shot Cam"


@pytest.mark.parametrize("bake, shown, hidden", [
    (False, {"keyframe"}, {"frame_start", "frame_end"}),
    (True, {"frame_start", "frame_end"}, {"keyframe"}),
])
def test_the_solve_redo_panel_shows_only_what_applies(bake, shown, hidden):
    layout = Recorder()
    operator = types.SimpleNamespace(layout=layout, bake=bake, orientation=True)
    bpy.types.ANIMTOOLS_OT_dh_solve_ik.draw(operator, bpy.context)
    drawn = set(drawn_props(layout))
    assert shown <= drawn and not hidden & drawn
    assert layout.use_property_split and not layout.use_property_decorate


def test_bake_range_passes_the_scene_range_and_solve_the_current_frame():
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 5, 30
    assert bpy.ops.animtools.dh_build_armature(source='PUMA560') == {'FINISHED'}
    layout = draw_panel("ANIMTOOLS_PT_view3d_kinematics_ik")
    solve, bake = [item[1]["button"] for item, _ in layout.walk() if item[0] == "operator"]
    assert solve.bake is False and "frame_start" not in solve.values
    assert (bake.bake, bake.frame_start, bake.frame_end) == (True, 5, 30)


# -- 6. layout ------------------------------------------------------------------------------------------------


def _draw_every_panel(modules, make_empty):
    """Every AnimTools panel drawn with something to show: a built armature, a measured mesh, a TCB curve."""
    assert bpy.ops.animtools.dh_build_armature(source='STANFORD') == {'FINISHED'}
    arm = bpy.context.active_object
    block = cube("Block")
    bpy.ops.animtools.mass_properties(objects="Block")
    mover = make_empty("Mover")
    for index in range(3):
        fcurve = modules.compat.ensure_fcurve(mover, "location", index)
        modules.keyframes.write_keys(fcurve, [1.0, 10.0, 20.0], [0.0, 1.0, 0.0], interpolation='BEZIER')
    bpy.ops.animtools.tcb_interpolate(object="Mover")
    fcurve = modules.compat.find_fcurve(mover, "location", 0)
    for key in fcurve.keyframe_points:
        key.select_control_point = True
    drawn = {}
    for panel in animtools_classes("PT"):
        if panel.bl_space_type == 'GRAPH_EDITOR':
            context = Context(active_editable_fcurve=fcurve)
        else:
            bpy.context.view_layer.objects.active = block if panel.__name__.endswith("physics") else arm
            context = bpy.context
        if hasattr(panel, "poll") and not panel.poll(context):
            continue
        drawn[panel.__name__] = draw_panel(panel.__name__, context)
    return drawn


def test_the_graph_editor_panel_shows_a_rotation_as_one_quaternion_curve(modules, make_empty):
    ob = make_empty("Turner")
    ob.rotation_mode = 'XYZ'
    for frame, turn in ((1, 0.0), (10, 1.5), (20, 3.0)):
        ob.rotation_euler = (0.1 * turn, 0.0, turn)
        ob.keyframe_insert("rotation_euler", frame=frame)
    bpy.ops.animtools.tcb_interpolate(object="Turner")
    fcurve = modules.compat.find_fcurve(ob, "rotation_euler", 2)
    layout = draw_panel("ANIMTOOLS_PT_graph_editor_tcb", Context(active_editable_fcurve=fcurve))
    props = drawn_props(layout)
    assert {"rule", "rotation_tolerance", "use_key_forms"} <= set(props)
    # A rotation's ends are the quaternion spline's, and its tolerance is an angle.
    assert "end" not in props and "tolerance" not in props
    labels = [item[1]["text"] for item, _ in layout.walk() if item[0] == "label"]
    assert "XYZ Euler rotation as one quaternion curve" in labels
    bound = next(text for text in labels if "generated key" in text)
    assert bound.endswith("\N{DEGREE SIGN}")


def test_every_panel_draws_settings_in_blenders_split_layout(modules, make_empty):
    drawn = _draw_every_panel(modules, make_empty)
    assert len(drawn) == len(animtools_classes("PT"))
    settings = 0
    for name, layout in drawn.items():
        for item, _ in layout.walk():
            if item[0] == "prop":
                assert item[2], f"{name} draws {item[1]['prop']} outside a split layout"
                settings += 1
    assert settings >= 30


def test_rarely_used_panels_start_closed():
    for name in ("ANIMTOOLS_PT_view3d_noise", "ANIMTOOLS_PT_view3d_physics", "ANIMTOOLS_PT_view3d_camera"):
        assert 'DEFAULT_CLOSED' in getattr(bpy.types, name).bl_options
    for name in ("ANIMTOOLS_PT_view3d_transforms", "ANIMTOOLS_PT_view3d_curves", "ANIMTOOLS_PT_view3d_bounds",
                 "ANIMTOOLS_PT_view3d_kinematics"):
        assert 'DEFAULT_CLOSED' not in getattr(getattr(bpy.types, name), "bl_options", set())


def _described_properties(addon_package):
    """(owner, RNA property) of every property AnimTools declares."""
    for cls in animtools_classes("OT") + animtools_classes("PG"):
        for prop in rna_of(cls).properties:
            if prop.identifier != "rna_type":
                yield cls.__name__, prop
    preferences = bpy.context.preferences.addons[addon_package].preferences
    for prop in preferences.bl_rna.properties:
        if prop.identifier not in {"rna_type", "bl_idname"}:
            yield "preferences", prop
    for id_type in (bpy.types.Scene, bpy.types.Object, bpy.types.Action):
        for prop in id_type.bl_rna.properties:
            if prop.identifier.startswith("animtools_"):
                yield id_type.__name__, prop


def test_every_operator_property_and_choice_has_a_description(addon_package):
    missing = [cls.__name__ for cls in animtools_classes("OT") if not rna_of(cls).description.strip()]
    count = 0
    for owner, prop in _described_properties(addon_package):
        count += 1
        if not prop.description.strip():
            missing.append(f"{owner}.{prop.identifier}")
        if prop.type == 'ENUM':
            missing += [f"{owner}.{prop.identifier}:{item.identifier}" for item in prop.enum_items
                        if not item.description.strip()]
    assert count >= 150
    assert missing == []


# -- 7. bad input through the UI ----------------------------------------------------------------------------


def test_operators_in_the_wrong_mode_are_greyed_with_the_reason():
    ob = cube("Cube")
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        for name in ("convex_hull", "bake_noise_displacement", "mass_properties", "dh_build_armature"):
            assert not getattr(bpy.ops.animtools, name).poll()
            with pytest.raises(RuntimeError, match="Switch to Object Mode first"):
                getattr(bpy.ops.animtools, name)()
        with pytest.raises(RuntimeError, match="Switch to Object Mode or Pose Mode first"):
            bpy.ops.animtools.dh_set_joints(values="0")
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')
    assert ob.modifiers.keys() == []


def test_posing_works_in_pose_mode():
    assert bpy.ops.animtools.dh_build_armature(source='PLANAR_3R') == {'FINISHED'}
    bpy.ops.object.mode_set(mode='POSE')
    try:
        assert bpy.ops.animtools.dh_set_joints(values="0.1, 0.2, 0.3") == {'FINISHED'}
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')
    arm = bpy.context.active_object
    values = [arm.pose.bones[row.bone].rotation_euler[2] for row in arm.animtools_dh.joints]
    np.testing.assert_allclose(values, [0.1, 0.2, 0.3], atol=1e-7)


def test_dh_table_buttons_say_why_they_are_greyed(tmp_path):
    cube("Cube")
    with pytest.raises(RuntimeError, match="The active object must be an armature"):
        bpy.ops.animtools.dh_joint_add()
    arm = bpy.data.objects.new("Arm", bpy.data.armatures.new("Arm"))
    bpy.context.scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    with pytest.raises(RuntimeError, match="The DH table has no joints"):
        bpy.ops.animtools.dh_joint_remove()
    assert bpy.ops.animtools.dh_joint_add() == {'FINISHED'}
    with pytest.raises(RuntimeError, match="needs at least 2 joints"):
        bpy.ops.animtools.dh_joint_move(direction='DOWN')
    # A linked armature cannot be changed (Blender would not save the change).
    bpy.data.libraries.write(str(tmp_path / "rig.blend"), {arm})
    with bpy.data.libraries.load(str(tmp_path / "rig.blend"), link=True) as (source, target):
        target.objects = ["Arm"]
    linked = target.objects[0]
    bpy.context.scene.collection.objects.link(linked)
    bpy.context.view_layer.objects.active = linked
    with pytest.raises(RuntimeError, match="is linked from"):
        bpy.ops.animtools.dh_joint_add()


def test_list_and_refresh_buttons_say_why_they_are_greyed():
    with pytest.raises(RuntimeError, match="The calibration list has no active row"):
        bpy.ops.animtools.calibration_point_remove()
    with pytest.raises(RuntimeError, match="No TCB curves in this file yet"):
        bpy.ops.animtools.tcb_refresh()


@pytest.mark.parametrize("lock, operator, options, message", [
    ("lock_rotation", "bake_slerp", {"object": "Mover", "target": "Goal"}, "'Mover' has its rotation locked"),
    ("lock_location", "bake_noise_transform", {"objects": "Mover", "location": 0.1}, "'Mover' has its location locked"),
    ("lock_rotation", "bake_noise_transform", {"objects": "Mover", "location": 0.0, "rotation": 0.1},
     "'Mover' has its rotation locked"),
    ("lock_location", "bake_dynamics", {"objects": "Mover"}, "'Mover' has its location locked"),
    ("lock_location", "spline_path", {"objects": "P0, P1", "object": "Mover"}, "'Mover' has its location locked"),
])
def test_locked_channels_are_not_keyed(make_empty, lock, operator, options, message):
    mover = make_empty("Mover")
    make_empty("Goal", rotation=(0.5, 0.0, 0.0))
    make_empty("P0")
    make_empty("P1", location=(1.0, 0.0, 0.0))
    setattr(mover, lock, (False, True, False))
    bpy.context.view_layer.update()
    before = scene_state()
    with pytest.raises(RuntimeError, match=message):
        getattr(bpy.ops.animtools, operator)(**options)
    assert scene_state() == before


def test_a_channel_the_bake_leaves_alone_may_stay_locked(make_empty):
    mover = make_empty("Mover")
    mover.lock_location = (True, True, True)
    result = bpy.ops.animtools.bake_noise_transform(objects="Mover", location=0.0, rotation=0.1, scale=0.1)
    assert result == {'FINISHED'}
    assert mover.animation_data.action is not None and tuple(mover.location) == (0.0, 0.0, 0.0)
