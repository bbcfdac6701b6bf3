"""The optional ``direction_sigma`` / ``position_sigma`` fields of ``ega.primitives/1``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ega.errors import InputError
from ega.io.primitives_file import (
    primitives_from_dict,
    primitives_to_dict,
    read_primitives,
    write_primitives,
)
from ega.primitives import PrimitiveSet


def prims(sigmas: bool) -> PrimitiveSet:
    return PrimitiveSet.from_arrays(
        [[0, 0, 0], [0.05, 0, 0], [0.1, 0, 0]], [[0, 1, 0]] * 3, [[0, 1, 2]], [0, 0, 1],
        direction_sigma=[0.01, 0.02, 0.3] if sigmas else None,
        position_sigma=[0.001, 0.002, 0.004] if sigmas else None)


def test_sigmas_round_trip(tmp_path) -> None:
    path = tmp_path / "p.json"
    write_primitives(path, prims(True))
    back = read_primitives(path)
    np.testing.assert_allclose(back.direction_sigma, [0.01, 0.02, 0.3])
    np.testing.assert_allclose(back.position_sigma, [0.001, 0.002, 0.004])


def test_without_sigmas_nothing_is_written_and_none_is_read() -> None:
    data = primitives_to_dict(prims(False))
    assert all("direction_sigma" not in p and "position_sigma" not in p
               for p in data["primitives"])
    back = primitives_from_dict(json.loads(json.dumps(data)))
    assert back.direction_sigma is None and back.position_sigma is None


def test_a_sigma_on_some_primitives_only_is_an_error() -> None:
    data = primitives_to_dict(prims(True))
    del data["primitives"][1]["direction_sigma"]
    with pytest.raises(InputError, match=r"primitives\[1\]\.direction_sigma"):
        primitives_from_dict(data, "f.json")


def test_a_negative_sigma_is_an_error() -> None:
    data = primitives_to_dict(prims(True))
    data["primitives"][2]["position_sigma"] = -0.1
    with pytest.raises(InputError, match=r"primitives\[2\]\.position_sigma"):
        primitives_from_dict(data, "f.json")


def test_the_schema_documents_the_fields() -> None:
    from pathlib import Path

    schema = json.loads((Path(__file__).parents[1] / "docs/schemas/ega.primitives-1.json")
                        .read_text())
    item = schema["properties"]["primitives"]["items"]["properties"]
    assert item["direction_sigma"]["minimum"] == 0 and item["position_sigma"]["minimum"] == 0
