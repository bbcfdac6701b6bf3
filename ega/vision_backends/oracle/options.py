"""``KEY=VALUE`` overrides of :class:`OracleParams`, as the command line gives them."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields, replace
from typing import Any

from ega.api import InputError
from ega.vision_backends.oracle.params import NoiseParams, OracleParams

_TRUE, _FALSE = {"1", "true", "yes", "on"}, {"0", "false", "no", "off"}


def _convert(source: str, key: str, text: str, current: Any) -> Any:
    try:
        if isinstance(current, bool):
            low = text.strip().lower()
            if low not in _TRUE | _FALSE:
                raise ValueError
            return low in _TRUE
        if isinstance(current, int):
            return int(text)
        if isinstance(current, float) or current is None:
            return None if text.strip().lower() == "none" else float(text)
        if isinstance(current, tuple):
            return tuple(type(current[0])(v) for v in text.split(",")) if current else ()
        return text
    except ValueError:
        raise InputError(source, key, f"cannot read {text!r} as {type(current).__name__}") \
            from None


def parse_options(params: OracleParams, options: Mapping[str, str],
                  source: str = "oracle options") -> OracleParams:
    """``params`` with ``KEY=VALUE`` string overrides (see :meth:`OracleBackend.with_options`)."""
    top = {f.name: f for f in fields(OracleParams)}
    noise_fields = {f.name for f in fields(NoiseParams)}
    values: dict[str, Any] = {}
    noise: dict[str, Any] = {}
    noise_on = params.noise is not None
    for key, text in options.items():
        if key == "noise":
            noise_on = bool(_convert(source, key, text, True))
        elif key.startswith("noise."):
            name = key[len("noise."):]
            if name not in noise_fields:
                raise InputError(source, key, "unknown noise parameter; valid: "
                                 + ", ".join(f"noise.{n}" for n in sorted(noise_fields)))
            noise[name] = _convert(source, key, text, getattr(NoiseParams(), name))
            noise_on = True
        elif key in top:
            values[key] = _convert(source, key, text, getattr(params, key))
        else:
            valid = sorted([*(n for n in top if n != "noise"), "noise",
                            *(f"noise.{n}" for n in noise_fields)])
            raise InputError(source, key, f"unknown parameter; valid: {', '.join(valid)}")
    base = params.noise or NoiseParams()
    values["noise"] = replace(base, **noise) if noise_on else None
    try:
        return replace(params, **values)
    except ValueError as exc:
        raise InputError(source, ", ".join(options), str(exc)) from None
