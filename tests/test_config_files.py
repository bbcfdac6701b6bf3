"""Experiments as files: ``--config FILE.toml`` for ``ega run`` / ``ega bench``, the settings
written back (memory, ``bench.toml``), and ``ega rerun MEMORY``."""

from __future__ import annotations

import json
import sqlite3
import tomllib

import pytest
from click.testing import CliRunner

from ega.behaviour.memory import EpisodicMemory
from ega.cli import cli

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


def _ega(*args: str) -> tuple[int, str, str]:
    res = CliRunner().invoke(cli, list(args))
    return res.exit_code, res.stdout, res.stderr


def _settings(path: str, run: int = -1) -> dict:
    with EpisodicMemory(path, read_only=True) as mem:
        config = dict(mem.runs()[run].config)
    config.pop("world_digest", None)
    return config


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """A two-attempt oracle run made from a config file that also sets a run setting the
    command line has no option for, and overrides one of the file's options."""
    d = tmp_path_factory.mktemp("cfg")
    cfg = d / "exp.toml"
    cfg.write_text('embodiment = "rx60_parallel"\nbackend = "oracle"\nattempts = 5\n'
                   'max-accepted = 2\ngive-up-after = 2\nrepeat_distance = 0.02\n')
    code, out, err = _ega("run", "--config", str(cfg), "--attempts", "2",
                          "--memory", str(d / "a.db"))
    assert code == 0, err
    return d


def test_the_file_sets_options_and_run_settings_and_the_command_line_wins(recorded):
    s = _settings(str(recorded / "a.db"))
    assert s["backend"] == "oracle" and s["max_accepted"] == 2  # from the file
    assert s["give_up_after"] == 2 and s["repeat_distance"] == 0.02  # no option: the file only
    assert s["attempts"] == 2  # the command line over the file's 5
    assert s["memory"] == str(recorded / "a.db")


def test_rerun_repeats_the_recorded_run_and_says_so(recorded):
    code, out, err = _ega("rerun", str(recorded / "a.db"), "--check")
    assert code == 0, err
    assert "the same 2 attempts (EGA type, label, TCP) as the recorded run" in out
    again = str(recorded / "a-rerun.db")
    assert {**_settings(again), "memory": None} == {**_settings(str(recorded / "a.db")),
                                                   "memory": None}


def test_written_config_runs_the_same_settings(recorded, tmp_path):
    toml = tmp_path / "run.toml"
    code, out, err = _ega("rerun", str(recorded / "a.db"), "--write-config", str(toml))
    assert code == 0, err
    data = tomllib.loads(toml.read_text())
    assert "memory" not in data and data["give-up-after"] == 2
    code, out, err = _ega("run", "--config", str(toml), "--memory", str(tmp_path / "b.db"),
                          "--json")
    assert code == 0, err
    assert json.loads(out)["attempts"] == 2
    assert {**_settings(str(tmp_path / "b.db")), "memory": None} == \
        {**_settings(str(recorded / "a.db")), "memory": None}


def test_rerun_check_fails_when_the_attempts_differ(recorded, tmp_path):
    copy = tmp_path / "tampered.db"
    copy.write_bytes((recorded / "a.db").read_bytes())
    with sqlite3.connect(copy) as db:
        db.execute("UPDATE attempts SET label='collision' WHERE seq=(SELECT MIN(seq) FROM "
                   "attempts)")
    code, out, err = _ega("rerun", str(copy), "--check", "--memory", str(tmp_path / "r.db"))
    assert code == 1
    assert "differs from the recorded run at attempt 1: recorded EGA" in out
    assert " collision at (" in out


def test_rerun_refuses_to_mix_with_the_run_it_compares(recorded):
    memory = str(recorded / "a.db")
    code, out, err = _ega("rerun", memory, "--memory", memory)
    assert code == 2 and "another file than MEMORY" in err


@pytest.mark.parametrize(("text", "field", "expected"), [
    ("atempts = 2\n", "atempts", "not an option of `run`; valid: attempts, backend,"),
    ("attempts = 0\n", "attempts", "0 is not in the range x>=1"),
    ("give-up-after = 'x'\n", "give-up-after", "expected int like 3, got 'x'"),
    ("give-up-radius = nan\n", "give-up-radius", "expected a finite number, got nan"),
    ("planner-timeout = true\n", "planner-timeout", "expected float like 1.0, got True"),
    ("scene = ['a', 'b']\n", "scene", "expected one value for --scene, got a list"),
    ("json = true\n", "json", "not an option of `run`"),
    ("seed = [\n", "TOML", "Invalid value"),
])
def test_a_bad_config_is_one_line_naming_file_and_key(tmp_path, text, field, expected):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    code, out, err = _ega("run", "--config", str(cfg), "--embodiment", "rx60_parallel",
                          "--memory", str(tmp_path / "m.db"))
    assert code == 2
    assert err.startswith(f"ega: error: {cfg}: {field}: ") and expected in err, err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "m.db").exists()  # refused before anything ran


@pytest.mark.parametrize("args", [["run", "--config", "nope.toml", "--embodiment", "x"],
                                  ["rerun", "nope.db"]])
def test_missing_files_are_named(tmp_path, monkeypatch, args):
    monkeypatch.chdir(tmp_path)
    code, out, err = _ega(*args)
    assert code == 2 and err.startswith(f"ega: error: {args[-1 if args[0] == 'rerun' else 2]}")


def test_rerun_of_an_unknown_run_lists_the_runs(recorded):
    code, out, err = _ega("rerun", str(recorded / "a.db"), "--run", "9")
    assert code == 2 and err.strip().endswith("no run 9; runs: 1")


def test_a_bench_writes_its_options_and_runs_again_from_them(tmp_path):
    args = ["bench", "single", "--embodiment", "rx60_parallel", "--objects", "box_small",
            "--rounds", "1", "--attempts", "1", "--backend", "oracle", "--json"]
    code, out, err = _ega(*args, "--out", str(tmp_path / "one"))
    assert code == 0, err
    first = json.loads(out)
    toml = tmp_path / "one" / "single" / "bench.toml"
    options = tomllib.loads(toml.read_text())
    assert options["objects"] == "box_small" and options["out"] == str(tmp_path / "one")
    assert "json" not in options and "force" not in options
    code, out, err = _ega("bench", "single", "--config", str(toml), "--out",
                          str(tmp_path / "two"), "--json")
    assert code == 0, err
    again = json.loads(out)
    keys = ("scene", "seed", "variant", "attempts", "outcomes", "removed")
    assert [{k: r[k] for k in keys} for r in again["rounds"]] == \
        [{k: r[k] for k in keys} for r in first["rounds"]]
    code, out, err = _ega("bench", "single", "--config", str(toml))  # into the first: refused
    assert code == 2 and "holds an earlier bench" in err
