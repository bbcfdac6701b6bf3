"""Bad input files give one-line errors naming the file and the field, never a traceback: the
cases a new user or an attacker tried, and a property test over mutated primitives files."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from fuzzing import damaged, one_line, reads_or_one_line
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ega.errors import InputError
from ega.geometry.synthetic import box_top
from ega.io.jsonio import MAX_BYTES
from ega.io.primitives_file import primitives_to_dict, read_primitives


@pytest.fixture
def valid() -> dict:
    return primitives_to_dict(box_top())


def write(path, data) -> str:
    path.write_text(json.dumps(data), encoding="utf-8")
    return str(path)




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
    prims = reads_or_one_line(read_primitives, path)
    assert prims is None or len(prims) == len(doc["primitives"])


# --- scene files (TOML) ---------------------------------------------------------------------

SCENE = {  # section -> key -> a valid TOML value
    "": {"seed": "3"},
    "object": {"library": '"cup"', "position": "[0.45, 0.05, 0.0]", "rpy": "[0.0, 0.0, 0.4]",
               "color": "[0.2, 0.4, 0.9]", "mass": "0.2", "friction": "0.8",
               "name": '"mine"'},
    "random": {"count": "2", "from": '["library"]'},
    "table": {"center": "[0.5, 0.0]", "size": "[0.6, 0.8]", "height": "0.4",
              "color": "[0.55, 0.40, 0.25]"},
    "camera": {"position": "[1.15, 0.0, 0.75]", "look_at": "[0.5, 0.0, 0.0]",
               "up": "[0.0, 0.0, 1.0]", "focal": "540.0", "baseline": "0.12", "width": "640",
               "height": "480"},
    "workspace": {"x": "[0.35, 0.65]", "y": "[-0.2, 0.2]"},
}

TOML_SCALAR = (st.integers(-10**20, 10**20).map(str)
               | st.floats(allow_nan=True, allow_infinity=True).map(
                   lambda f: "nan" if f != f else ("inf" if f == float("inf") else
                                                   "-inf" if f == float("-inf") else repr(f)))
               | st.booleans().map(lambda b: "true" if b else "false")
               | st.text(max_size=8).map(json.dumps))
TOML_VALUE = st.recursive(TOML_SCALAR, lambda inner: st.lists(inner, max_size=4).map(
    lambda xs: "[" + ", ".join(xs) + "]"), max_leaves=8)


def scene_text(section: str, key: str, value: str | None) -> str:
    """The valid scene with ``section.key`` set to ``value`` (None: removed)."""
    lines = []
    for sec, entries in SCENE.items():
        if sec:
            lines.append(f"[[{sec}]]" if sec == "object" else f"[{sec}]")
        for k, v in entries.items():
            if (sec, k) == (section, key):
                if value is None:
                    continue
                v = value
            lines.append(f"{k} = {v}")
    return "\n".join(lines) + "\n"


def test_the_fuzzed_scene_is_valid_unmutated(tmp_path):
    from ega.sim.scene_file import parse_scene_file

    path = tmp_path / "scene.toml"
    path.write_text(scene_text("", "", None), encoding="utf-8")
    scene = parse_scene_file(path)
    assert scene.seed == 3 and len(scene.placements) == 3


@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_a_mutated_scene_file_parses_or_gives_a_one_line_error(tmp_path, data):
    from ega.sim.scene_file import parse_scene_file

    section = data.draw(st.sampled_from(sorted(SCENE)))
    key = data.draw(st.sampled_from(sorted(SCENE[section])))
    value = data.draw(st.none() | TOML_VALUE)
    path = tmp_path / "mutated.toml"
    path.write_text(scene_text(section, key, value), encoding="utf-8")
    reads_or_one_line(parse_scene_file, path)


# --- stereo calibration files (OpenCV YAML) -------------------------------------------------

@pytest.fixture(scope="module")
def calibration_text(tmp_path_factory) -> str:
    """A valid stereo.yml (OpenCV FileStorage), as ``ega calibrate`` writes the nodes."""
    import cv2

    K = np.array([[540.0, 0.0, 320.0], [0.0, 540.0, 240.0], [0.0, 0.0, 1.0]])
    path = tmp_path_factory.mktemp("calib") / "stereo.yml"
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    for name, value in {"image_width": 640, "image_height": 480, "K1": K,
                        "D1": np.zeros((1, 5)), "K2": K, "D2": np.zeros((1, 5)), "R": np.eye(3),
                        "T": np.array([[-0.12], [0.0], [0.0]])}.items():
        fs.write(name, value)
    fs.release()
    return path.read_text(encoding="utf-8")


NUMBER = re.compile(r"-?\d+(\.\d+)?([eE][-+]?\d+)?")


@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_a_mutated_calibration_file_reads_or_gives_a_one_line_error(tmp_path, calibration_text,
                                                                    data):
    from ega.calibration.files import read_stereo_calibration

    text = calibration_text
    how = data.draw(st.sampled_from(["number", "line", "truncate"]))
    if how == "number":
        spots = list(NUMBER.finditer(text))
        m = spots[data.draw(st.integers(0, len(spots) - 1))]
        new = data.draw(st.sampled_from(["1e300", "-1e300", "0", ".nan", ".inf", "-0.5", "abc",
                                         "'x'", "[]", "1e-9", "123456789"]))
        text = text[:m.start()] + new + text[m.end():]
    elif how == "line":
        lines = text.splitlines()
        k = data.draw(st.integers(1, len(lines) - 1))  # keep the %YAML header
        text = "\n".join(lines[:k] + lines[k + 1:]) + "\n"
    else:
        text = text[:data.draw(st.integers(0, len(text) - 1))]
    path = tmp_path / "mutated.yml"
    path.write_text(text, encoding="utf-8")
    calib = reads_or_one_line(read_stereo_calibration, path)
    assert calib is None or (np.all(np.isfinite(calib.left.K)) and calib.baseline > 0)


# --- images ---------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def png_bytes() -> bytes:
    import cv2

    img = np.zeros((48, 64, 3), np.uint8)
    img[10:20, 10:30] = (200, 120, 40)
    return cv2.imencode(".png", img)[1].tobytes()


def test_an_image_header_claiming_huge_sizes_is_one_line(tmp_path, png_bytes):
    import struct
    import zlib

    from ega.io.images import read_rgb

    b = bytearray(png_bytes)
    b[16:24] = struct.pack(">II", 60000, 60000)  # IHDR width, height
    b[29:33] = struct.pack(">I", zlib.crc32(bytes(b[12:29])) & 0xFFFFFFFF)
    path = tmp_path / "huge.png"
    path.write_bytes(bytes(b))
    with pytest.raises(InputError) as err:
        read_rgb(path)
    assert "huge.png: file: OpenCV cannot read it" in one_line(err.value)


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_a_mutated_image_reads_or_gives_a_one_line_error(tmp_path, png_bytes, data):
    from ega.io.images import read_rgb

    path = tmp_path / "mutated.png"
    path.write_bytes(damaged(data, png_bytes))
    img = reads_or_one_line(read_rgb, path)
    assert img is None or (img.ndim == 3 and img.shape[2] == 3 and img.dtype == np.uint8)
