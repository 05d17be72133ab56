"""DH table files read by the core: every bad document is an InvalidInputError.

The readers (``DHChain.from_json`` / ``from_csv``) take text from any file a
user picks.  Whatever it holds, they return a chain that survives its own
writers unchanged, or raise :class:`InvalidInputError` with a short message;
nothing else (RecursionError, csv.Error, OverflowError, TypeError) may
escape.  ``test_core_fuzz_formats.py`` fuzzes the documents' structure; here
the specific hostile inputs of the audit and generic text and bytes.
"""

import json
import math
import time

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from animtools import kinematics as K
from animtools.kinematics import _chains
from animtools.errors import InvalidInputError
from animtools.kinematics import PRESETS, DHChain


def chain_or_invalid(read, data):
    """``read(data)``: a chain that round-trips, or None for an InvalidInputError."""
    try:
        chain = read(data)
    except InvalidInputError as error:
        assert len(str(error)) < 600, "messages stay short whatever the file holds"
        return None
    assert DHChain.from_json(chain.to_json()) == chain
    assert DHChain.from_csv(chain.to_csv(), chain.convention, chain.base, chain.tool, chain.name) == chain
    return chain


# --- the audit's inputs ----------------------------------------------------------------

def test_a_byte_order_mark_is_accepted():
    chain = PRESETS["stanford"]
    assert DHChain.from_json("\ufeff" + chain.to_json()) == chain
    assert DHChain.from_json(("\ufeff" + chain.to_json()).encode("utf-8")) == chain
    again = DHChain.from_csv("\ufeff" + chain.to_csv(), chain.convention, chain.base, chain.tool, chain.name)
    assert again == chain
    assert again.joints[0].name == "joint1"


@pytest.mark.parametrize("opener, closer", [("[", "]"), ('{"joints":', "}")])
def test_json_nested_100000_deep_is_invalid_input(opener, closer):
    with pytest.raises(InvalidInputError, match="nested too deeply"):
        DHChain.from_json(opener * 100_000 + closer * 100_000)


def test_a_csv_field_of_200000_characters_is_invalid_input():
    with pytest.raises(InvalidInputError, match="line 2: field larger than field limit"):
        DHChain.from_csv("name,a,alpha,d,theta\n" + "x" * 200_000 + ",0,0,0,0\n")


def test_duplicate_names_are_invalid_input():
    with pytest.raises(InvalidInputError, match="joint 0 and joint 2 are both named 'elbow'"):
        K.from_json({"joints": [{"name": "elbow"}, {"name": "wrist"}, {"name": "elbow"}]})
    with pytest.raises(InvalidInputError, match="CSV row 1 and CSV row 2 are both named 'j'"):
        K.from_csv("name,a,alpha,d,theta\nj,0,0,0,0\nj,1,0,0,0\n")
    # Unnamed joints are not duplicates of each other.
    assert K.from_json({"joints": [{}, {"name": ""}, {"name": None}]}).n == 3


def test_numbers_in_json_must_be_numbers():
    for value in ("1.5", True, [1.0], {"x": 1}):
        with pytest.raises(InvalidInputError, match="joint 0: a must be a number"):
            K.from_json({"joints": [{"a": value}]})
    with pytest.raises(InvalidInputError, match="joint 0: min must be a number"):
        K.from_json({"joints": [{"min": False}]})
    with pytest.raises(InvalidInputError, match="name must be text, got 7"):
        K.from_json({"joints": [{"name": 7}]})
    with pytest.raises(InvalidInputError, match="the table's name must be text"):
        K.from_json({"joints": [{}], "name": ["arm"]})
    with pytest.raises(InvalidInputError, match=r"base\[1\]\[2\] must be a number, got 'x'"):
        K.from_json({"joints": [{}], "base": [[1, 0, 0, 0], [0, 1, "x", 0], [0, 0, 1, 0], [0, 0, 0, 1]]})
    with pytest.raises(InvalidInputError, match="tool must be a 4x4 matrix"):
        K.from_json({"joints": [{}], "tool": [[1, 0, 0, 0]] * 3})


def test_non_finite_and_huge_numbers():
    big = "1" + "0" * 400  # an integer beyond float range: float() would raise OverflowError
    with pytest.raises(InvalidInputError, match="a must be finite, got 1000"):
        K.from_json('{"joints": [{"a": %s}]}' % big)
    with pytest.raises(InvalidInputError, match="theta must be finite"):
        K.from_json('{"joints": [{"theta": -Infinity}]}')
    with pytest.raises(InvalidInputError, match="base row 0 has a number beyond float range"):
        K.from_json('{"joints": [{}], "base": [[%s, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}' % big)
    with pytest.raises(InvalidInputError, match="not valid JSON"):
        K.from_json('{"joints": [{"a": %s}]}' % ("1" * 5000))  # past Python's digit limit
    # A limit beyond float range is as unbounded as infinity.
    assert K.from_json('{"joints": [{"max": %s}]}' % big).joints[0].max == math.inf
    with pytest.raises(InvalidInputError, match="CSV row 1: joint: a must be finite"):
        K.from_csv("a,alpha,d,theta\n1e400,0,0,0\n")
    with pytest.raises(InvalidInputError, match="CSV row 2: d must be a number, got 'one'"):
        K.from_csv("a,alpha,d,theta\n0,0,0,0\n0,0,one,0\n")


def test_names_must_be_valid_unicode():
    with pytest.raises(InvalidInputError, match="not valid Unicode"):
        K.from_json('{"joints": [{"name": "\\ud800"}]}')
    with pytest.raises(InvalidInputError, match="not valid Unicode"):
        K.from_json('{"joints": [{}], "name": "arm\\udfff"}')


def test_csv_header_may_not_repeat_a_column():
    with pytest.raises(InvalidInputError, match=r"column\(s\) \['a'\] more than once"):
        K.from_csv("a,a,alpha,d,theta\n1,2,0,0,0\n")


def test_a_name_with_a_carriage_return_survives_csv():
    chain = K.from_json({"joints": [{"name": "left\rarm", "a": 1.0}, {"name": "b\r\n"}]})
    assert K.from_csv(chain.to_csv()) == chain


def test_messages_stay_short_for_huge_values():
    huge = "x" * 1_000_000
    for document in ({"joints": [{"type": huge}]}, {"joints": [{"a": huge}]}, {"joints": [{huge: 1}]},
                     {"joints": [{}], "convention": huge}, {huge: 1}):
        with pytest.raises(InvalidInputError) as error:
            K.from_json(document)
        assert len(str(error.value)) < 300


# --- size limits -----------------------------------------------------------------------

def test_joint_count_is_capped_before_anything_is_built():
    assert K.MAX_FILE_JOINTS == 10_000
    rows = "a,alpha,d,theta\n" + "0,0,0,0\n" * 200_000
    start = time.perf_counter()
    with pytest.raises(InvalidInputError, match="more than 10000 joints; at most 10000"):
        K.from_csv(rows)
    document = json.dumps({"joints": [{}] * 200_000})
    with pytest.raises(InvalidInputError, match="200000 joints; at most 10000"):
        K.from_json(document)
    # Refused while reading, long before 200,000 joints could be validated.
    assert time.perf_counter() - start < 1.0
    assert K.from_csv("a,alpha,d,theta\n" + "0,0,0,0\n" * 3, max_joints=3).n == 3
    with pytest.raises(InvalidInputError, match="at most 2"):
        K.from_json({"joints": [{}] * 3}, max_joints=2)


def test_the_cap_is_read_when_called(monkeypatch):
    monkeypatch.setattr(_chains, "MAX_FILE_JOINTS", 2)
    with pytest.raises(InvalidInputError, match="at most 2"):
        K.from_csv("a,alpha,d,theta\n" + "0,0,0,0\n" * 3)


# --- anything at all -------------------------------------------------------------------

json_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=True), st.text(max_size=10)),
    lambda inner: st.one_of(st.lists(inner, max_size=5), st.dictionaries(st.text(max_size=8), inner, max_size=5)),
    max_leaves=25)
keys = st.sampled_from(["name", "type", "a", "alpha", "d", "theta", "min", "max"])
joint_like = st.dictionaries(keys, json_values, max_size=8)
documents = st.fixed_dictionaries(
    {"joints": st.one_of(st.lists(joint_like, max_size=4), json_values)},
    optional={"convention": st.one_of(st.sampled_from(["modified", "standard"]), json_values),
              "name": json_values, "base": json_values, "tool": json_values})


@settings(max_examples=150, deadline=None)
@given(st.one_of(json_values, documents))
@example({"joints": [{"a": 1, "name": "x"}, {"name": "x"}]})
@example({"joints": [{"a": 10 ** 400}]})
def test_any_json_value_gives_a_chain_or_invalid_input(value):
    chain_or_invalid(DHChain.from_json, value)
    chain_or_invalid(DHChain.from_json, json.dumps(value))


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=200))
@example("\ufeff")
@example("[" * 5000)
def test_any_text_gives_a_chain_or_invalid_input(text):
    chain_or_invalid(DHChain.from_json, text)
    chain_or_invalid(DHChain.from_csv, text)
    chain_or_invalid(DHChain.from_csv, "a,alpha,d,theta\n" + text)


@settings(max_examples=150, deadline=None)
@given(st.binary(max_size=200), st.sampled_from(["utf-8", "latin-1", "utf-16"]))
@example(b"\xef\xbb\xbfa,alpha,d,theta\n1,0,0,0\n", "utf-8")
def test_any_bytes_gives_a_chain_or_invalid_input(data, encoding):
    chain_or_invalid(DHChain.from_json, data)
    text = data.decode(encoding, errors="replace")
    chain_or_invalid(DHChain.from_json, text)
    chain_or_invalid(DHChain.from_csv, text)
