"""Stored results: every custom property an operator leaves is ``animtools_<name>`` and declared once.

The operators that leave results run on one scene; then every data-block's
custom properties are read back.  A key without the prefix, or a name that
``operators/_results.py`` does not declare, fails here.
"""

import importlib

import bpy
import pytest


@pytest.fixture
def results(addon_package):
    return importlib.import_module(f"{addon_package}.operators._results")


def custom_properties(id_block):
    """The keys of ``id_block`` that are custom properties (not registered RNA properties)."""
    rna = type(id_block).bl_rna.properties
    return {key for key in id_block.keys() if key not in rna}


def test_every_stored_result_is_prefixed_and_declared(results, make_empty):
    a, b = make_empty("A"), make_empty("B", location=(2.0, 0.0, 5.0))
    b.rotation_euler = (1.5707963267948966, 0.0, 0.0)
    assert bpy.ops.animtools.closest_points(object="A", target="B") == {'FINISHED'}
    bpy.ops.mesh.primitive_cube_add(size=2.0, location=(0.0, 0.0, 3.0))
    cube = bpy.context.active_object
    for operator in ("convex_hull", "bounding_sphere", "bounding_box", "bounding_slabs", "mass_properties"):
        assert getattr(bpy.ops.animtools, operator)(objects=cube.name) == {'FINISHED'}, operator
    assert bpy.ops.animtools.bake_dynamics(objects=cube.name, use_scene_range=False, frame_start=1,
                                           frame_end=5) == {'FINISHED'}
    declared = {name for group in results.GROUPS.values() for name in group} | {results.MASS}
    stored = {}
    for collection in (bpy.data.objects, bpy.data.scenes, bpy.data.meshes):
        for id_block in collection:
            for key in custom_properties(id_block):
                stored[f"{id_block.name}[{key!r}]"] = key
    assert len(stored) >= 20, stored  # every operator above left something
    strays = {where: key for where, key in stored.items()
              if not key.startswith(results.PREFIX) or key[len(results.PREFIX):] not in declared}
    assert not strays
    assert set(results.stored(bpy.context.scene, results.DYNAMICS)) == set(results.DYNAMICS)
    assert set(results.stored(cube, results.MASS_PROPERTIES)) == set(results.MASS_PROPERTIES)


def test_storing_an_undeclared_result_is_a_programming_error(results, make_empty):
    ob = make_empty("A")
    with pytest.raises(KeyError, match="not declared"):
        results.store(ob, results.CLOSEST_POINTS, {"distance": 1.0, "distanse": 2.0})
    assert custom_properties(ob) == set()
