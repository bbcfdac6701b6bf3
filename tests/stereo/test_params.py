"""Every stereo parameter is documented, and the CLI's KEY=VALUE overrides parse."""

from __future__ import annotations

import inspect
import math
import re
from dataclasses import fields

import pytest

from ega.errors import InputError
from ega.vision_backends.stereo import params as P
from ega.vision_backends.stereo.pipeline import StereoBackend

SECTIONS = (P.FilterParams, P.IDimParams, P.ExtractParams, P.MatchParams, P.ReconParams,
            P.GroupParams, P.DenseParams)


@pytest.mark.parametrize("cls", SECTIONS, ids=lambda c: c.__name__)
def test_every_parameter_has_a_docstring(cls) -> None:
    source = inspect.getsource(P)
    for f in fields(cls):
        assert re.search(rf"    {f.name}: [^\n]+\n\s+\"\"\"[^\"]+", source), \
            f"{cls.__name__}.{f.name} has no docstring"


def test_options_override_parameters() -> None:
    backend = StereoBackend().with_options({
        "filter.wavelength": "10", "match.z_range": "0.3, 2", "extract.color_outer": "none",
        "match.min_epipolar_angle": "10deg", "group.min_length": "4"})
    p = backend.params
    assert p.filter.wavelength == 10.0 and p.match.z_range == (0.3, 2.0)
    assert p.extract.color_outer is None and p.group.min_length == 4
    assert p.match.min_epipolar_angle == pytest.approx(math.radians(10))


@pytest.mark.parametrize("key,value,message", [
    ("filter.nope", "1", "unknown stereo parameter; valid: dense.block_size"),
    ("nope", "1", "unknown stereo parameter"),
    ("filter.wavelength", "long", "expected float"),
])
def test_bad_options(key: str, value: str, message: str) -> None:
    with pytest.raises(InputError, match=message):
        StereoBackend().with_options({key: value})
