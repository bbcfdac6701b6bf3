"""Shared helpers for reading JSON files with errors that name the file and the field."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from ega.errors import InputError

MAX_BYTES = 32 * 1024 * 1024
"""The largest JSON file ega reads (a scene's primitives file is well under 1 MB; 32 MB is
about 150,000 primitives)."""


def load_json(path: str | Path, expected_format: str) -> dict[str, Any]:
    """Parse a JSON file whose ``format`` field must equal ``expected_format``."""
    source = str(path)
    try:
        size = Path(path).stat().st_size
        if size > MAX_BYTES:
            raise InputError(source, "file", f"is {size / 2**20:.0f} MB; expected at most "
                             f"{MAX_BYTES // 2**20} MB")
        text = Path(path).read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise InputError(source, "file", "does not exist") from None
    except UnicodeDecodeError as exc:
        raise InputError(source, "file", f"is not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise InputError(source, "file", f"cannot be read ({exc.strerror})") from None
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except _NonFinite as exc:
        raise InputError(source, "file", f"contains {exc}; expected finite numbers") from None
    except json.JSONDecodeError as exc:
        raise InputError(source, "file", f"is not valid JSON (line {exc.lineno}: {exc.msg})")\
            from None
    except RecursionError:
        raise InputError(source, "file", "nests too deeply; expected the documented "
                         "structure") from None
    except ValueError as exc:  # e.g. an integer beyond Python's digit limit
        raise InputError(source, "file", f"is not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise InputError(source, "file", "expected a JSON object at the top level")
    found = data.get("format")
    if found != expected_format:
        raise InputError(source, "format", f"expected {expected_format!r}, found "
                         f"{_short(found)}")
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
            or not all(finite_number(x) for x in value)
        ):
            raise InputError(
                source, f"{where}[{k}].{key}",
                f"expected {width} finite numbers, got {_short(value)}"
            )
        out[k] = value
    return out


def number(source: str, value: Any, field: str) -> float:
    """A finite number, or an InputError naming ``field``."""
    if not finite_number(value):
        raise InputError(source, field, f"expected a finite number, got {_short(value)}")
    return float(value)


def finite_number(x: Any) -> bool:
    """A JSON number (not a bool) that is a finite float (a 400-digit integer is not)."""
    if not isinstance(x, (int, float)) or isinstance(x, bool):
        return False
    try:
        return math.isfinite(float(x))
    except OverflowError:
        return False


def _short(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "…"


def write_json(path: str | Path, data: dict[str, Any]) -> None:
    """Write ``data`` as JSON (atomically: a temporary file, then a rename)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    tmp.replace(path)
