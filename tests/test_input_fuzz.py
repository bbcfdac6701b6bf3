"""Bad input files give one-line errors naming the file and the field, never a traceback: the
cases a new user or an attacker tried, and a property test over mutated primitives files."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ega.errors import InputError
from ega.io.jsonio import MAX_BYTES
from ega.io.primitives_file import primitives_to_dict, read_primitives
from ega.synthetic import box_top


@pytest.fixture
def valid() -> dict:
    return primitives_to_dict(box_top())


def write(path, data) -> str:
    path.write_text(json.dumps(data), encoding="utf-8")
    return str(path)


def one_line(exc: InputError) -> str:
    text = str(exc)
    assert "\n" not in text and len(text) < 300
    return text


def test_non_utf8_bytes(tmp_path):
    path = tmp_path / "p.json"
    path.write_bytes(b'{"format": "ega.primitives/1", "x": "\xff\xfe"}')
    with pytest.raises(InputError) as err:
        read_primitives(path)
    assert "p.json: file: is not UTF-8 text" in one_line(err.value)


def test_deep_nesting(tmp_path):
    path = tmp_path / "deep.json"
    path.write_text("[" * 200_000 + "]" * 200_000)
    with pytest.raises(InputError) as err:
        read_primitives(path)
    assert "deep.json: file: nests too deeply" in one_line(err.value)


def test_a_400_digit_integer_is_not_a_coordinate(tmp_path, valid):
    valid["primitives"][0]["position"][0] = 10 ** 400
    with pytest.raises(InputError) as err:
        read_primitives(write(tmp_path / "big.json", valid))
    assert "primitives[0].position: expected 3 finite numbers" in one_line(err.value)


def test_a_huge_file_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "huge.json"
    with path.open("wb") as fh:  # sparse: no disk used
        fh.truncate(MAX_BYTES + 1)
    with pytest.raises(InputError) as err:
        read_primitives(path)
    assert "huge.json: file: is 32 MB; expected at most 32 MB" in one_line(err.value)


JSON = st.recursive(
    st.none() | st.booleans() | st.integers(-10**30, 10**30) | st.floats(allow_nan=False)
    | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner,
                                                                max_size=4),
    max_leaves=12)


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_a_mutated_primitives_file_reads_or_gives_a_one_line_error(tmp_path, valid, data):
    doc = json.loads(json.dumps(valid))
    # replace one field somewhere: the top level, a primitive, a contour
    where = data.draw(st.sampled_from(["top", "primitive", "contour"]))
    value = data.draw(JSON)
    if where == "top":
        doc[data.draw(st.sampled_from(sorted(doc)))] = value
    elif where == "primitive":
        k = data.draw(st.integers(0, len(doc["primitives"]) - 1))
        key = data.draw(st.sampled_from(sorted(doc["primitives"][k])))
        doc["primitives"][k][key] = value
    else:
        doc["contours"][data.draw(st.integers(0, len(doc["contours"]) - 1))] = value
    path = tmp_path / "mutated.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    try:
        prims = read_primitives(path)
    except InputError as exc:
        one_line(exc)
        assert "mutated.json: " in str(exc)
    else:
        assert len(prims) == len(doc["primitives"])
