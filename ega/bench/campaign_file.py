"""A campaign file, read and checked (:func:`load`): its ``[campaign]`` settings, the cells of
its grid entries and its learning curves (the file format: :mod:`ega.bench.campaign`).

The whole file is checked before anything runs: a mistake is one line naming the file, the
entry (``bench[1]`` is the first ``[[bench]]``) and the key.
"""

from __future__ import annotations

import dataclasses
import itertools
import re
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ega.bench.curve import CURVE, HELD_OUT_INDEX
from ega.bench.learning import plan_held_out, plan_training
from ega.bench.protocols import PROTOCOLS, VARIANTS, Round, plan_rounds
from ega.errors import InputError, UnknownNameError

EXECUTOR_NAMES = ("local", "ray")
CAMPAIGN_KEYS = ("out", "executor", "workers", "address")
GRID_KEYS = ("protocol", "embodiment", "variant", "seed", "backend", "free-gripper", "look",
             "rounds", "attempts", "objects", "name")
GRID_AXES = ("protocol", "embodiment", "seed", "backend", "free-gripper", "look")
"""The grid keys that take a list: one cell per combination (``variant``: rows of a cell)."""
CURVE_KEYS = ("protocol", "embodiment", "backend", "seed", "sizes", "rounds", "held-out",
              "attempts", "name")
DEFAULT_OUT = "ega-campaign"
NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")


@dataclass(frozen=True)
class Cell:
    """One bench of the grid: a protocol on one embodiment, backend and seed, every variant
    of its entry on the same rounds."""

    entry: int
    protocol: str
    embodiment: str
    backend: str
    seed: int
    free_gripper: bool
    look: str
    variants: tuple[str, ...]
    rounds: int | None
    attempts: int | None
    objects: tuple[str, ...] | None
    directory: Path
    name: str
    """``[<entry name>/]<protocol>/<embodiment>-<backend>-s<seed>[-free][-flat]``: the
    directory under the campaign's ``out``."""

    def plan(self, first_index: int = 0) -> list[Round]:
        """The cell's rounds (``ega bench``'s plan), indexed from ``first_index``, each memory
        in ``<directory>/<variant>/``."""
        jobs = plan_rounds(self.protocol, embodiment=self.embodiment, rounds=self.rounds,
                           seed=self.seed, attempts=self.attempts, variants=list(self.variants),
                           backend=self.backend, out="", free_gripper=self.free_gripper,
                           objects=list(self.objects) if self.objects else None, look=self.look)
        return [dataclasses.replace(j, index=first_index + j.index,
                                    memory=str(self.directory / Path(j.memory).relative_to(
                                        self.protocol))) for j in jobs]


@dataclass(frozen=True)
class Curve:
    """One learning curve (:func:`ega.bench.curve.run_curve`)."""

    entry: int
    embodiment: str
    backend: str
    seed: int
    sizes: tuple[int, ...]
    rounds: int
    held_out: int
    attempts: int
    out: Path
    """``run_curve``'s ``out``: the curve is in ``out/learning-curve/``."""
    name: str
    """``[<entry name>/]learning-curve``: the directory under the campaign's ``out``."""

    @property
    def directory(self) -> Path:
        """Where its memories, models and ``curve.json`` go."""
        return self.out / CURVE

    def plan(self) -> list[Round]:
        """Every round the curve may run (the learned ones of a size the training rounds do
        not reach are skipped when it runs), as :func:`run_curve` plans them."""
        common: dict[str, Any] = {"attempts": self.attempts, "seed": self.seed,
                                  "embodiment": self.embodiment, "backend": self.backend,
                                  "out": self.directory}
        jobs: list[Round] = [*plan_training(rounds=self.rounds, **common),
                             *plan_held_out("verticality", "verticality",
                                            first_index=HELD_OUT_INDEX, rounds=self.held_out,
                                            **common)]
        for n in sorted(set(self.sizes)):
            model = self.directory / "models" / f"model-{n}.npz"
            jobs += plan_held_out(f"learned-{n}", f"learned:{model}",
                                  first_index=HELD_OUT_INDEX * (n + 1), rounds=self.held_out,
                                  **common)
        return jobs


@dataclass(frozen=True)
class Campaign:
    """A checked campaign file; :meth:`with_options` applies the command line's overrides."""

    source: Path
    text: str
    out: Path
    executor: str
    workers: int
    address: str | None
    cells: tuple[Cell, ...]
    curves: tuple[Curve, ...]

    def with_options(self, *, executor: str | None = None, workers: int | None = None,
                     address: str | None = None) -> Campaign:
        """The campaign with the given settings replaced (the others from the file)."""
        campaign = dataclasses.replace(
            self, executor=executor or self.executor, workers=workers or self.workers,
            address=address if address is not None else self.address)
        _check_address(campaign)
        return campaign


def _check_address(campaign: Campaign) -> None:
    if campaign.address and campaign.executor != "ray":
        raise InputError(str(campaign.source), "campaign: address",
                         "applies to executor = \"ray\" only")


# --- reading and checking the file -----------------------------------------------------------

def load(path: str | Path, out: str | Path | None = None) -> Campaign:
    """Read and check a campaign file (every entry, key and name) before anything runs;
    ``out`` replaces the file's ``[campaign] out``."""
    source = Path(path)
    try:
        text = source.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(str(source), "file", "no such file (expected a campaign TOML file)"
                         ) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(str(source), "file", f"cannot be read ({exc})") from None
    data = _read(source, text)
    settings = data.get("campaign", {})
    root = Path(_string(source, "campaign", "out", settings.get("out", DEFAULT_OUT)))
    return _resolve(source, text, data, Path(out) if out is not None else root)


def _read(source: Path, text: str) -> dict[str, Any]:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(str(source), "TOML", str(exc)) from None
    for key in data:
        if key not in ("campaign", "bench"):
            raise InputError(str(source), key, "not a campaign key; valid: [campaign], "
                                               "[[bench]]")
    if not isinstance(data.get("campaign", {}), dict):
        raise InputError(str(source), "campaign", "expected a table ([campaign])")
    benches = data.get("bench")
    if not isinstance(benches, list) or not benches or \
            not all(isinstance(b, dict) for b in benches):
        raise InputError(str(source), "bench", "expected one or more [[bench]] tables")
    return data


def _resolve(source: Path, text: str, data: dict[str, Any], out: Path) -> Campaign:
    settings = dict(data.get("campaign", {}))
    for key in settings:
        if key not in CAMPAIGN_KEYS:
            raise InputError(str(source), f"campaign: {key}",
                             f"not a [campaign] key; valid: {', '.join(CAMPAIGN_KEYS)}")
    executor = _string(source, "campaign", "executor", settings.get("executor", "local"),
                       EXECUTOR_NAMES)
    workers = _integer(source, "campaign", "workers", settings.get("workers", 1))
    address = settings.get("address")
    if address is not None:
        address = _string(source, "campaign", "address", address)
    cells: list[Cell] = []
    curves: list[Curve] = []
    where: dict[Path, str] = {}
    for k, entry in enumerate(data["bench"], 1):
        label = f"bench[{k}]"
        if entry.get("protocol") == CURVE:
            curve = _curve(source, label, k, entry, out)
            _claim(source, label, where, curve.directory)
            curves.append(curve)
            continue
        for cell in _cells(source, label, k, entry, out):
            _claim(source, label, where, cell.directory)
            cells.append(cell)
    campaign = Campaign(source, text, out, executor, workers, address, tuple(cells),
                        tuple(curves))
    _check_address(campaign)
    return campaign


def _claim(source: Path, label: str, where: dict[Path, str], directory: Path) -> None:
    if directory in where:
        raise InputError(str(source), label, f"writes {directory}/ as {where[directory]} does; "
                                             "give one of them another `name`")
    where[directory] = label


def _fail(source: Path, label: str, key: str, problem: str) -> InputError:
    return InputError(str(source), f"{label}: {key}", problem)


def _string(source: Path, label: str, key: str, value: Any,
            choices: Sequence[str] | None = None) -> str:
    if not isinstance(value, str) or not value:
        raise _fail(source, label, key, f"expected a string, got {value!r}")
    if choices is not None and value not in choices:
        raise _fail(source, label, key, f"expected one of {', '.join(choices)}, got {value!r}")
    return value


def _integer(source: Path, label: str, key: str, value: Any, minimum: int = 1) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
        raise _fail(source, label, key, f"expected an integer >= {minimum}, got {value!r}")
    return value


def _values(source: Path, label: str, key: str, value: Any) -> list[Any]:
    """A grid key's values: a value or a non-empty list of them (duplicates dropped)."""
    values = value if isinstance(value, list) else [value]
    if not values:
        raise _fail(source, label, key, "expected a value or a non-empty list, got []")
    return list(dict.fromkeys(values))


def _registered(source: Path, label: str, key: str, value: Any, kind: str) -> str:
    from ega.plugins.manager import get_plugin_manager

    name = _string(source, label, key, value)
    registry = getattr(get_plugin_manager(), kind)
    try:
        registry.get(name)
    except UnknownNameError as exc:
        raise _fail(source, label, key, str(exc)) from None
    return name


def _name(source: Path, label: str, entry: dict[str, Any]) -> str:
    """The entry's ``name`` as a directory prefix (``""`` without one)."""
    if "name" not in entry:
        return ""
    name = _string(source, label, "name", entry["name"])
    if not NAME.match(name):
        raise _fail(source, label, "name", f"expected a directory name (letters, digits, "
                                           f"'_', '-', '.'), got {name!r}")
    return f"{name}/"


def _unknown(source: Path, label: str, entry: dict[str, Any], valid: Sequence[str],
             what: str) -> None:
    for key in entry:
        if key not in valid:
            raise _fail(source, label, key, f"not a key of a {what} entry; valid: "
                                            + ", ".join(valid))


def _cells(source: Path, label: str, k: int, entry: dict[str, Any], out: Path) -> list[Cell]:
    """The cells of one grid entry, checked."""
    from ega.sim.textures import LOOKS

    _unknown(source, label, entry, GRID_KEYS, "grid")
    for key in ("protocol", "embodiment", "backend"):
        if key not in entry:
            raise _fail(source, label, key, "missing (a grid entry names its protocol, "
                                            "embodiment and backend)")
    protocols = _values(source, label, "protocol", entry["protocol"])
    if CURVE in protocols:
        raise _fail(source, label, "protocol", f"{CURVE} is an entry of its own, not in a list")
    protocols = [_string(source, label, "protocol", p, [*PROTOCOLS, CURVE]) for p in protocols]
    embodiments = [_registered(source, label, "embodiment", e, "embodiments")
                   for e in _values(source, label, "embodiment", entry["embodiment"])]
    backends = [_registered(source, label, "backend", b, "vision_backends")
                for b in _values(source, label, "backend", entry["backend"])]
    variants = tuple(_string(source, label, "variant", v, list(VARIANTS))
                     for v in _values(source, label, "variant",
                                      entry.get("variant", "ega+verticality")))
    seeds = [_integer(source, label, "seed", s, minimum=0)
             for s in _values(source, label, "seed", entry.get("seed", 0))]
    frees = _values(source, label, "free-gripper", entry.get("free-gripper", False))
    for f in frees:
        if not isinstance(f, bool):
            raise _fail(source, label, "free-gripper", f"expected true or false, got {f!r}")
    looks = [_string(source, label, "look", v, list(LOOKS))
             for v in _values(source, label, "look", entry.get("look", "textured"))]
    rounds = _integer(source, label, "rounds", entry["rounds"]) if "rounds" in entry else None
    attempts = (_integer(source, label, "attempts", entry["attempts"])
                if "attempts" in entry else None)
    objects = _objects(source, label, entry, protocols)
    prefix = _name(source, label, entry)
    cells = []
    for p, e, b, s, f, look in itertools.product(protocols, embodiments, backends, seeds, frees,
                                                 looks):
        name = f"{prefix}{p}/{e}-{b}-s{s}" + ("-free" if f else "") + (
            "" if look == "textured" else f"-{look}")
        cells.append(Cell(k, p, e, b, s, f, look, variants, rounds, attempts, objects,
                          out / name, name))
    return cells


def _objects(source: Path, label: str, entry: dict[str, Any], protocols: Sequence[str]
             ) -> tuple[str, ...] | None:
    if "objects" not in entry:
        return None
    value = entry["objects"]
    names = [o.strip() for o in value.split(",")] if isinstance(value, str) else value
    if not isinstance(names, list) or not names or \
            not all(isinstance(n, str) and n for n in names):
        raise _fail(source, label, "objects", f"expected library object names (a list or "
                                              f"comma-separated), got {value!r}")
    if protocols != ["single"]:
        raise _fail(source, label, "objects", "applies to protocol = \"single\" only")
    from ega.sim import library

    for n in names:
        try:
            library.get(n)
        except UnknownNameError as exc:
            raise _fail(source, label, "objects", str(exc)) from None
    return tuple(dict.fromkeys(names))


def _curve(source: Path, label: str, k: int, entry: dict[str, Any], out: Path) -> Curve:
    """The learning curve of one entry, checked."""
    _unknown(source, label, entry, CURVE_KEYS, "learning-curve")
    for key in ("embodiment", "backend", "sizes", "rounds", "held-out"):
        if key not in entry:
            raise _fail(source, label, key, "missing (a learning-curve entry names its "
                                            "embodiment, backend, sizes, rounds and held-out)")
    for key in ("embodiment", "backend", "seed"):
        if isinstance(entry.get(key), list):
            raise _fail(source, label, key, "expected one value (a learning-curve entry is "
                                            "one curve; add an entry per curve)")
    sizes = entry["sizes"]
    if not isinstance(sizes, list) or not sizes:
        raise _fail(source, label, "sizes", f"expected a list of training attempts like "
                                            f"[100, 300], got {sizes!r}")
    return Curve(k, _registered(source, label, "embodiment", entry["embodiment"], "embodiments"),
                 _registered(source, label, "backend", entry["backend"], "vision_backends"),
                 _integer(source, label, "seed", entry.get("seed", 0), minimum=0),
                 tuple(sorted({_integer(source, label, "sizes", n) for n in sizes})),
                 _integer(source, label, "rounds", entry["rounds"]),
                 _integer(source, label, "held-out", entry["held-out"]),
                 _integer(source, label, "attempts", entry.get("attempts", 6)),
                 out / _name(source, label, entry), f"{_name(source, label, entry)}{CURVE}")


__all__ = ["CAMPAIGN_KEYS", "CURVE_KEYS", "Campaign", "Cell", "Curve", "DEFAULT_OUT",
           "GRID_KEYS", "load"]
