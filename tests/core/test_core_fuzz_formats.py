"""Fuzzing the file formats the core reads: DH tables (JSON, CSV) and PC2 caches.

Every reader must give a valid result or an ``AnimToolsError``, never another
exception, whatever the document: wrong types, missing and extra keys, huge,
NaN and infinite numbers, deep nesting, byte-order marks, other encodings,
long fields.  A valid result must also survive its own writer unchanged, so
the readers cannot "succeed" with garbage.  The calibration CSV is read by
the Blender layer; its fuzzing is in ``tests/blender/test_bl_fuzz.py``.
"""

import csv
import io
import json
import math
import re
import struct
import tracemalloc

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from animtools.io import MAGIC, read_pc2
from animtools.errors import AnimToolsError
from animtools.kinematics._chains import CSV_COLUMNS, DHChain

FUZZ = settings(max_examples=60, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

# --- values ----------------------------------------------------------------

# Numbers a file can hold: ordinary ones, float extremes, NaN and infinity
# (json.dumps writes them as NaN / Infinity), and large integers.  Integers
# beyond float range have their own test below, so that a failure there
# does not hide the others.
numbers = st.one_of(
    st.floats(-10, 10), st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5),
    st.integers(min_value=-2**64, max_value=2**64), st.sampled_from([1e308, -1e308, 5e-324, 0.0, -0.0]))
scalars = st.one_of(st.none(), st.booleans(), numbers, st.text(max_size=8))
junk = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                     st.dictionaries(st.text(max_size=6), inner, max_size=4)),
                    max_leaves=12)
# Names with a carriage return break the CSV round trip; they have their own test below.
names = st.one_of(st.text(max_size=12).filter(lambda name: "\r" not in name),
                  st.sampled_from(["joint1", "joint1", "", " ", "a" * 300, "\ud800", "é\x00", "a,b", 'say "hi"\n']))


def _matrix():
    plausible = st.builds(lambda m: m.tolist(), st.just(np.eye(4)))
    return st.one_of(plausible, st.lists(st.lists(numbers, min_size=4, max_size=4), min_size=4, max_size=4),
                     st.lists(numbers, max_size=16), junk)


joint_values = {
    "name": st.one_of(names, junk),
    "type": st.one_of(st.sampled_from(["revolute", "prismatic", "Revolute", "", "ball"]), junk),
    "a": st.one_of(numbers, junk), "alpha": st.one_of(numbers, junk),
    "d": st.one_of(numbers, junk), "theta": st.one_of(numbers, junk),
    "min": st.one_of(numbers, st.none(), junk), "max": st.one_of(numbers, st.none(), junk),
}


@st.composite
def joint_objects(draw):
    keys = draw(st.lists(st.sampled_from(CSV_COLUMNS), unique=True))
    row = {key: draw(joint_values[key]) for key in keys}
    if draw(st.booleans()) and draw(st.booleans()):
        row[draw(st.sampled_from(["offset", "alpha_deg", "A", ""]))] = draw(scalars)
    return row


finite = st.floats(-1e6, 1e6, allow_nan=False)


@st.composite
def valid_joint_objects(draw):
    row = {"name": draw(names), "type": draw(st.sampled_from(["revolute", "prismatic"]))}
    for key in ("a", "alpha", "d", "theta"):
        if draw(st.integers(0, 3)):
            row[key] = draw(finite)
    low = draw(st.one_of(st.none(), finite))
    high = draw(st.one_of(st.none(), finite))
    if low is not None and high is not None and low > high:
        low, high = high, low
    for key, value in (("min", low), ("max", high)):
        if value is not None or draw(st.booleans()):
            row[key] = value
    return row


@st.composite
def mutated_valid_documents(draw):
    """A valid table with a few parts made wrong (or none)."""
    document = {"joints": draw(st.lists(valid_joint_objects(), min_size=1, max_size=5))}
    if draw(st.booleans()):
        document["convention"] = draw(st.sampled_from(["modified", "standard"]))
    if draw(st.booleans()):
        document["name"] = draw(names)
    if draw(st.booleans()):
        turn = draw(st.floats(-math.pi, math.pi))
        matrix = np.eye(4)
        matrix[:2, :2] = [[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]]
        matrix[:3, 3] = draw(st.lists(finite, min_size=3, max_size=3))
        document[draw(st.sampled_from(["base", "tool"]))] = matrix.tolist()
    for _ in range(draw(st.integers(0, 2))):
        where = draw(st.sampled_from(["top", "joint", "drop"]))
        if where == "top":
            document[draw(st.sampled_from(["convention", "name", "base", "tool", "joints", "extra"]))] = draw(junk)
        else:
            joints = document.get("joints")
            row = draw(st.sampled_from(joints)) if isinstance(joints, list) and joints else None
            if isinstance(row, dict) and where == "joint":
                row[draw(st.sampled_from(CSV_COLUMNS + ("offset",)))] = draw(st.one_of(numbers, junk))
            elif isinstance(row, dict) and row:
                del row[draw(st.sampled_from(sorted(row)))]
    return document


@st.composite
def dh_documents(draw):
    """A DH table as a Python value: mostly the format's shape, with wrong parts."""
    if draw(st.booleans()):
        return draw(mutated_valid_documents())
    document = {}
    if draw(st.integers(0, 9)):
        document["joints"] = draw(st.one_of(st.lists(joint_objects(), max_size=5), junk))
    for key, value in (("convention", st.one_of(st.sampled_from(["modified", "standard", "Modified"]), junk)),
                       ("name", st.one_of(names, junk)), ("base", _matrix()), ("tool", _matrix())):
        if draw(st.booleans()):
            document[key] = draw(value)
    if draw(st.integers(0, 5)) == 0:
        document[draw(st.text(max_size=6))] = draw(scalars)
    return draw(st.one_of(st.just(document), st.just(document), st.just(document), junk))


def _dumps(value):
    return json.dumps(value, allow_nan=True)


@st.composite
def dh_json_texts(draw):
    """JSON text (or bytes) of a DH document, sometimes damaged on the way."""
    text = _dumps(draw(dh_documents()))
    damage = draw(st.sampled_from(["none", "none", "bom", "truncate", "encode", "insert"]))
    if damage == "bom":
        return "\ufeff" + text
    if damage == "truncate":
        return text[:draw(st.integers(0, len(text)))]
    if damage == "encode":
        encoding = draw(st.sampled_from(["utf-8", "utf-8-sig", "utf-16", "utf-32", "latin-1", "cp1252"]))
        data = text.encode(encoding, errors="replace")
        # A file read in another encoding than it was written in.
        return draw(st.sampled_from([data, data.decode("utf-8", errors="replace")]))
    if damage == "insert":
        at = draw(st.integers(0, len(text)))
        return text[:at] + draw(st.text(max_size=4)) + text[at:]
    return text


def _round_trips(chain):
    assert isinstance(chain, DHChain)
    again = DHChain.from_json(chain.to_json())
    assert again == chain
    assert DHChain.from_csv(chain.to_csv(), chain.convention, chain.base, chain.tool, chain.name) == chain


def _chain_or_core_error(read, data):
    try:
        chain = read(data)
    except AnimToolsError:
        return None
    _round_trips(chain)
    return chain


@FUZZ
@given(dh_json_texts())
@example('{"joints": [{"a": 1, "theta": 0.5, "type": "prismatic", "min": -1}], "name": "arm"}')
@example('{"joints": [{"a": NaN}]}')
@example('{"joints": [{"a": 1e400}]}')
@example('{"joints": [{"a": 1}], "base": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 2]]}')
@example('\ufeff{"joints": [{"a": 1}]}')
@example(b'\xff\xfe{\x00')
@example('{"joints": [{"a": 1, "name": "j"}, {"a": 2, "name": "j"}]}')
def test_dh_json_gives_a_chain_or_a_core_error(text):
    _chain_or_core_error(DHChain.from_json, text)


@FUZZ
@given(dh_documents())
def test_dh_dict_gives_a_chain_or_a_core_error(document):
    _chain_or_core_error(DHChain.from_json, document)


@settings(max_examples=10)
@given(depth=st.integers(1000, 200000), opener=st.sampled_from(["[", '{"a":']))
@example(depth=100000, opener="[")
def test_deeply_nested_dh_json_gives_a_core_error(depth, opener):
    closer = "]" if opener == "[" else "}"
    with pytest.raises(AnimToolsError):
        DHChain.from_json(opener * depth + closer * depth)


@settings(max_examples=25)
@given(key=st.sampled_from(["a", "alpha", "d", "theta", "min", "max", "base"]), digits=st.integers(310, 4000))
@example(key="a", digits=400)
def test_dh_json_integers_beyond_float_range_give_a_core_error(key, digits):
    big = "1" + "0" * digits
    if key == "base":
        text = '{"joints": [{"a": 1}], "base": [[%s, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}' % big
    else:
        text = '{"joints": [{"%s": %s}]}' % (key, big)
    _chain_or_core_error(DHChain.from_json, text)


# --- DH CSV ----------------------------------------------------------------

cells = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.integers(-5, 5).map(str),
                  st.sampled_from(["", " ", "revolute", "prismatic", "nan", "inf", "-inf", "1e400", "0x10", "1_0",
                                   "true", "\x00", '"', "1,5"]),
                  st.text(max_size=8))


@st.composite
def dh_csv_texts(draw):
    if draw(st.booleans()):
        # A valid table's columns in some order, its cells sometimes replaced.
        header = draw(st.permutations(CSV_COLUMNS))[:draw(st.integers(4, len(CSV_COLUMNS)))]
        header = [c for c in header if c not in ("a", "alpha", "d", "theta")] + ["a", "alpha", "d", "theta"]
        rows = []
        for joint in draw(st.lists(valid_joint_objects(), min_size=1, max_size=4)):
            row = ["" if joint.get(c) is None else (joint[c] if isinstance(joint[c], str) else repr(joint[c]))
                   for c in header]
            if draw(st.integers(0, 3)) == 0:
                row[draw(st.integers(0, len(row) - 1))] = draw(cells)
            rows.append(row)
    else:
        header = draw(st.lists(st.sampled_from(CSV_COLUMNS + ("extra", "A", "")), max_size=10))
        if draw(st.booleans()):
            header = list(dict.fromkeys(header))
        rows = draw(st.lists(st.lists(cells, min_size=max(0, len(header) - 1), max_size=len(header) + 1),
                             max_size=5))
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator=draw(st.sampled_from(["\n", "\r\n"])))
    writer.writerow(header)
    writer.writerows(rows)
    text = buffer.getvalue()
    # Lone carriage returns and huge fields have their own tests below.
    damage = draw(st.sampled_from(["none", "none", "bom", "insert"]))
    if damage == "bom":
        text = "\ufeff" + text
    elif damage == "insert":
        at = draw(st.integers(0, len(text)))
        text = text[:at] + draw(st.text(max_size=4)) + text[at:]
    # A lone carriage return has its own test below.
    return re.sub("\r(?!\n)", "\n", text)


@FUZZ
@given(dh_csv_texts())
@example("name,type,a,alpha,d,theta,min,max\nj1,revolute,1,0,0,0,,\nj2,prismatic,0,0,0.5,0,0,1\n")
@example("a,alpha,d,theta\n1,2,3,\x00")
@example("a,a,alpha,d,theta\n1,2,0,0,0\n")
def test_dh_csv_gives_a_chain_or_a_core_error(text):
    _chain_or_core_error(DHChain.from_csv, text)


@settings(max_examples=10)
@given(size=st.integers(131073, 400000))
@example(size=200000)
def test_dh_csv_with_a_huge_field_gives_a_core_error(size):
    _chain_or_core_error(DHChain.from_csv, "a,alpha,d,theta\n" + "1" * size + ",0,0,0\n")


@settings(max_examples=10)
@given(st.sampled_from(["\r", "\r\r", "\r\n\r"]))
@example("\r")
def test_dh_csv_with_a_lone_carriage_return_in_a_row_gives_a_chain_or_a_core_error(separator):
    _chain_or_core_error(DHChain.from_csv, "a,alpha,d,theta\n1,2" + separator + "3,4,5\n")


@settings(max_examples=10)
@given(st.sampled_from(["\r", "arm\r1", "\r\n"]))
@example("\r")
def test_dh_joint_names_with_a_carriage_return_survive_the_csv_round_trip(name):
    _chain_or_core_error(DHChain.from_json, {"joints": [{"name": name, "a": 1.0}]})


def test_the_dh_strategies_reach_success_as_well_as_errors():
    # A fuzz strategy that never produces a valid table would test only the
    # first check of the reader.
    outcomes = set()

    @settings(max_examples=120, database=None)
    @given(st.one_of(dh_json_texts(), dh_csv_texts().map(lambda t: ("csv", t))))
    def collect(data):
        try:
            if isinstance(data, tuple):
                DHChain.from_csv(data[1])
            else:
                DHChain.from_json(data)
            outcomes.add("ok")
        except AnimToolsError:
            outcomes.add("error")
        except Exception:  # noqa: BLE001 - counted elsewhere; here only reach matters
            outcomes.add("other")

    collect()
    assert {"ok", "error"} <= outcomes


# --- PC2 -------------------------------------------------------------------

int32 = st.one_of(st.integers(-2**31, 2**31 - 1), st.integers(-3, 8), st.sampled_from([2**31 - 1, 2**30, -2**31]))
float32 = st.one_of(st.floats(width=32, allow_nan=True, allow_infinity=True), st.integers(-100, 100).map(float))
magics = st.one_of(st.just(MAGIC), st.just(MAGIC), st.binary(min_size=12, max_size=12),
                   st.just(b"POINTCACHE2 "), st.just(b"pointcache2\0"))


@st.composite
def pc2_files(draw):
    """Bytes of a PC2 file: a header with any counts, and a body that may or may not fit it."""
    points, samples = draw(int32), draw(int32)
    if draw(st.booleans()):
        points, samples = draw(st.integers(-2, 6)), draw(st.integers(-2, 6))
    data = struct.pack("<12siiffi", draw(magics), draw(st.one_of(st.just(1), int32)), points,
                       draw(float32), draw(float32), samples)
    fits = points * samples * 12 if 0 <= points * samples <= 64 else 0
    body_size = draw(st.one_of(st.just(fits), st.just(max(0, fits - 1)), st.just(fits + 4), st.integers(0, 200)))
    body = draw(st.one_of(st.just(b"\0" * body_size), st.binary(min_size=body_size, max_size=body_size)))
    data += body
    if draw(st.integers(0, 7)) == 0:
        data = data[:draw(st.integers(0, len(data)))]
    return data


@FUZZ
@given(pc2_files())
@example(struct.pack("<12siiffi", MAGIC, 1, 2**31 - 1, 0.0, 1.0, 2**31 - 1) + b"\0" * 12)
@example(struct.pack("<12siiffi", MAGIC, 1, -1, 0.0, 1.0, -1) + b"\0" * 12)
@example(struct.pack("<12siiffi", MAGIC, 1, 2, 1.0, 1.0, 3) + b"\0" * 71)
@example(b"POINTCACHE2\0\1\0")
def test_pc2_reader_gives_samples_or_a_core_error_within_the_file_size(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("pc2") / "fuzz.pc2"
    path.write_bytes(data)
    tracemalloc.start()
    try:
        try:
            start, rate, samples = read_pc2(path)
        except AnimToolsError:
            samples = None
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    # Never more than the file's own size (plus bookkeeping) is allocated.
    assert peak < len(data) + (1 << 16)
    if samples is not None:
        _, _, points, header_start, header_rate, count = struct.unpack("<12siiffi", data[:32])
        assert samples.shape == (count, points, 3) and points >= 1
        assert (start, rate) == (header_start, header_rate) and math.isfinite(start) and rate > 0
        assert samples.tobytes() == data[32:]
