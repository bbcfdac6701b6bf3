"""Shared helpers for reading JSON files with errors that name the file and the field."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from ega.errors import InputError


def load_json(path: str | Path, expected_format: str) -> dict[str, Any]:
    """Parse a JSON file whose ``format`` field must equal ``expected_format``."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(source, "file", "does not exist") from None
    except OSError as exc:
        raise InputError(source, "file", f"cannot be read ({exc.strerror})") from None
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except _NonFinite as exc:
        raise InputError(source, "file", f"contains {exc}; expected finite numbers") from None
    except json.JSONDecodeError as exc:
        raise InputError(source, "file", f"is not valid JSON (line {exc.lineno}: {exc.msg})")\
            from None
    if not isinstance(data, dict):
        raise InputError(source, "file", "expected a JSON object at the top level")
    found = data.get("format")
    if found != expected_format:
        raise InputError(source, "format", f"expected {expected_format!r}, found {found!r}")
    return data


class _NonFinite(ValueError):
    pass


def _reject_constant(name: str) -> float:
    raise _NonFinite(name)


def vectors(
    source: str, items: list[Any], key: str, where: str, width: int, default: Any = None
) -> np.ndarray:
    """(N, width) float array of ``items[k][key]``; a missing or malformed one is an InputError
    naming ``where[k].key``."""
    out = np.empty((len(items), width))
    for k, item in enumerate(items):
        value = item.get(key, default) if isinstance(item, dict) else None
        if value is None:
            raise InputError(source, f"{where}[{k}].{key}", "missing")
        if (
            not isinstance(value, list)
            or len(value) != width
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value)
            or not all(math.isfinite(x) for x in value)
        ):
            raise InputError(
                source, f"{where}[{k}].{key}", f"expected {width} finite numbers, got {value!r}"
            )
        out[k] = value
    return out


def number(source: str, value: Any, field: str) -> float:
    """A finite number, or an InputError naming ``field``."""
    if (
        not isinstance(value, (int, float))
        or isinstance(value, bool)
        or not math.isfinite(value)
    ):
        raise InputError(source, field, f"expected a finite number, got {value!r}")
    return float(value)


def write_json(path: str | Path, data: dict[str, Any]) -> None:
    """Write ``data`` as JSON (atomically: a temporary file, then a rename)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    tmp.replace(path)
