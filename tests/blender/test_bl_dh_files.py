"""dh_import of good and bad files: a bad file is refused with a clear message and adds nothing.

Oracles: the core's reader of the same table, and ``bpy.data`` counted
before and after.
"""

import importlib
import json
import os

import bpy
import pytest

TABLE = {"name": "arm", "joints": [{"name": "base", "d": 0.3}, {"name": "slide", "type": "prismatic", "a": 0.2}]}
CSV = "name,type,a,alpha,d,theta,min,max\nbase,revolute,0,0,0.3,0,-1,1\nslide,prismatic,0.2,0,0,0,0,0.5\n"


def data_counts():
    return {kind: sorted(getattr(bpy.data, kind).keys()) for kind in
            ("objects", "armatures", "actions", "collections", "texts")}


def refused(path, message):
    before = data_counts()
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.animtools.dh_import(filepath=str(path))
    assert data_counts() == before and not bpy.data.armatures


def test_a_byte_order_mark_is_accepted(core, tmp_path):
    for name, text in (("bom.json", json.dumps(TABLE)), ("bom.csv", CSV)):
        path = tmp_path / name
        path.write_bytes(b"\xef\xbb\xbf" + text.encode("utf-8"))
        assert bpy.ops.animtools.dh_import(filepath=str(path)) == {'FINISHED'}
        ob = bpy.context.active_object
        assert [row.name for row in ob.animtools_dh.joints] == ["base", "slide"]
        assert [row.bone for row in ob.animtools_dh.joints] == ["base", "slide"]
    assert len(bpy.data.armatures) == 2


def test_a_file_that_is_not_utf8_is_refused(tmp_path):
    path = tmp_path / "latin1.csv"
    path.write_bytes(CSV.replace("base", "bäse").encode("latin-1"))
    refused(path, r"latin1.csv' is not UTF-8 text \(byte 35 is not valid UTF-8\); save it as UTF-8")


def test_folders_missing_and_unreadable_files_are_refused(tmp_path, addon_package, monkeypatch):
    refused(tmp_path, "is a folder; choose a .json or .csv file")
    refused(tmp_path / "none.json", "No file at")
    refused("", "No file given")
    path = tmp_path / "arm.json"
    path.write_text(json.dumps(TABLE))
    dh_io = importlib.import_module(f"{addon_package}.operators.kinematics.dh_files")

    def denied(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    # Root reads any file whatever its mode, so the refusal is simulated.
    monkeypatch.setattr(dh_io, "open", denied, raising=False)
    refused(path, "Cannot read .*arm.json': Permission denied")


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root reads any file")
def test_a_file_without_read_permission_is_refused(tmp_path):
    path = tmp_path / "arm.json"
    path.write_text(json.dumps(TABLE))
    path.chmod(0)
    refused(path, "Permission denied")


def test_size_limits(tmp_path, addon_package, monkeypatch):
    dh_io = importlib.import_module(f"{addon_package}.operators.kinematics.dh_files")
    assert dh_io.MAX_FILE_BYTES == 16 * 1024 * 1024
    path = tmp_path / "many.csv"
    path.write_text("a,alpha,d,theta\n" + "0.1,0,0,0\n" * 10_001)
    refused(path, "more than 10000 joints; at most 10000")
    monkeypatch.setattr(dh_io, "MAX_FILE_BYTES", 100)
    path = tmp_path / "big.json"
    path.write_text(json.dumps(TABLE) + " " * 100)
    refused(path, "big.json' is larger than 100 bytes, the most a DH table file may be")


HOSTILE = [
    ("deep.json", "[" * 100_000 + "]" * 100_000, "nested too deeply"),
    ("field.csv", "name,a,alpha,d,theta\n" + "x" * 200_000 + ",0,0,0,0\n", "field larger than field limit"),
    ("long.json", json.dumps({"joints": [{"name": "Ж" * 40}]}), "joint 1, 'Ж+', is 80 bytes long in UTF-8"),
    ("long.csv", "name,a,alpha,d,theta\n" + "x" * 64 + ",0,0,0,0\n", "is 64 bytes long"),
    ("same.json", json.dumps({"joints": [{"name": "j"}, {"name": "j"}]}), "both named 'j'"),
    ("default.json", json.dumps({"joints": [{"name": "joint2"}, {}]}), "Joints 1 and 2 are both named 'joint2'"),
    ("spaces.csv", "name,a,alpha,d,theta\nelbow,0,0,0,0\n elbow,0,0,0,0\n", "Joints 1 and 2 are both named 'elbow'"),
    ("nul.json", json.dumps({"joints": [{"name": "a\u0000b"}]}), "NUL character"),
    ("surrogate.json", '{"joints": [{"name": "\\ud800"}]}', "not valid Unicode"),
    ("number.json", json.dumps({"joints": [{"a": "0.5"}]}), "a must be a number, got '0.5'"),
    ("big.json", '{"joints": [{"a": 1%s}]}' % ("0" * 400), "a must be finite"),
]


@pytest.mark.parametrize("name, text, message", HOSTILE, ids=[case[0] for case in HOSTILE])
def test_hostile_files_are_refused_and_add_nothing(tmp_path, name, text, message):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    refused(path, message)


def test_names_at_the_limit_import(core, tmp_path):
    names = ["x" * 63, "Ж" * 31, "tool"]
    path = tmp_path / "limit.json"
    path.write_text(json.dumps({"joints": [{"name": name, "a": 0.5} for name in names]}))
    assert bpy.ops.animtools.dh_import(filepath=str(path)) == {'FINISHED'}
    ob = bpy.context.active_object
    assert [row.bone for row in ob.animtools_dh.joints] == names
    assert ob.animtools_dh.tool_bone == "tool.001"
    assert core.kinematics.DHChain.from_json(ob.animtools_dh.source) == core.kinematics.DHChain.from_json(
        path.read_text())


def test_a_chain_name_longer_than_blender_keeps_is_cut_at_a_character_boundary(tmp_path, core):
    chain = core.kinematics.PRESETS["puma560"]
    document = json.loads(chain.to_json())
    document["name"] = "Ж" * 200  # 400 bytes: more than any version keeps
    path = tmp_path / "long.json"
    path.write_text(json.dumps(document), encoding="utf-8")
    assert bpy.ops.animtools.dh_import(filepath=str(path)) == {'FINISHED'}
    (ob,) = [ob for ob in bpy.data.objects if ob.type == 'ARMATURE']
    assert set(ob.name) == {"Ж"} and len(ob.name.encode()) in (62, 254)
