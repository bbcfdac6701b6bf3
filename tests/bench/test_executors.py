"""Executors: ``--executor ray`` gives the rounds ``--executor local`` gives, on a local Ray
instance and on a real two-node cluster that loses its worker node mid-way; Ray stays optional."""

from __future__ import annotations

import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from ega.bench import plan_rounds, run_bench
from ega.bench.executors import LocalExecutor, RayExecutor, land, make_executor
from ega.bench.learning import plan_held_out
from ega.bench.protocols import round_from_spec
from ega.cli import cli
from ega.errors import EgaError
from tests.bench.test_bench import stored

PLAN = dict(objects=["box_small"], rounds=3, attempts=1)
"""The fixed small plan: three poses of one object, one attempt each (oracle backend)."""
ray = pytest.importorskip("ray", reason="the ray extra is not installed")


def per_round(doc: dict) -> list[dict]:
    """Each round's results without its timings and where its memory was written."""
    return [{k: v for k, v in r.items() if k not in ("seconds", "memory")}
            for r in doc["rounds"]]


def jobs(out: Path, **plan):
    return plan_rounds("single", embodiment="rx60_parallel", out=out, **{**PLAN, **plan})


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    return out, run_bench(jobs(out), out=out, executor=LocalExecutor(1))


def test_the_round_spec_is_plain_data_and_round_trips(tmp_path):
    for job in [*jobs(tmp_path), *plan_held_out("learned", f"learned:{tmp_path}/m.npz,ucb=0.3",
                                                first_index=4, rounds=2, attempts=3, seed=1,
                                                embodiment="e", backend="oracle",
                                                out=tmp_path)]:
        spec = json.loads(json.dumps(job.to_spec()))
        back = round_from_spec(spec)
        assert back == job and type(back) is type(job) and back.ranker == job.ranker
    with pytest.raises(EgaError, match="kind: 'nope'"):
        round_from_spec({**jobs(tmp_path)[0].to_spec(), "kind": "nope"})


def test_ray_on_a_local_instance_gives_the_local_rounds(local, tmp_path):
    out, expected = local
    with RayExecutor(workers=2) as executor:
        doc = run_bench(jobs(tmp_path), out=tmp_path, executor=executor)
    assert doc["executor"] == "ray" and expected["executor"] == "local"
    assert [r["round"] for r in doc["rounds"]] == [0, 1, 2]
    assert per_round(doc) == per_round(expected)
    assert all(r["attempts"] == 1 and "error" not in r for r in doc["rounds"])
    assert stored(tmp_path) == stored(out)  # labels, EGA types, TCPs, truth, captures
    for job, r in zip(jobs(tmp_path), doc["rounds"], strict=True):
        assert r["memory"] == job.memory and Path(job.memory).is_file()
    assert not list(tmp_path.rglob("*.received*"))


def test_without_the_extra_the_error_is_one_line_naming_it(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    res = CliRunner().invoke(cli, ["bench", "single", "--embodiment", "rx60_parallel",
                                   "--objects", "box_small", "--rounds", "1", "--attempts", "1",
                                   "--out", str(tmp_path), "--executor", "ray"])
    assert res.exit_code == 2
    assert res.output.strip().splitlines() == [
        'ega: error: --executor ray needs Ray, an optional extra of ega: pip install -e ".[ray]"']
    assert not (tmp_path / "single").exists()
    with pytest.raises(EgaError, match="ray extra|optional extra"):
        make_executor("ray")


def test_address_applies_to_ray_only(tmp_path):
    res = CliRunner().invoke(cli, ["bench", "single", "--embodiment", "rx60_parallel",
                                   "--out", str(tmp_path), "--address", "127.0.0.1:1"])
    assert res.exit_code == 2 and "--address applies to --executor ray only" in res.output


def test_a_landed_memory_replaces_the_old_file_whole(local, tmp_path):
    out, _ = local
    job = jobs(tmp_path)[0]
    Path(job.memory).parent.mkdir(parents=True)
    Path(job.memory).write_bytes(b"an earlier, broken file")
    source = Path(jobs(out)[0].memory)
    summary = land(job, {"summary": {"round": 0, "memory": "/scratch/x.db"},
                         "memory": source.read_bytes()})
    assert summary["memory"] == job.memory
    assert stored(tmp_path) == [s for s in stored(out) if s[0] == source.name]
    land(job, {"summary": {"round": 0}, "memory": None})  # a round that shipped nothing
    assert not Path(job.memory).exists()


def test_a_task_recreates_relative_files_and_refuses_absolute_ones_it_lacks(tmp_path):
    """:func:`ray_round` (called here without Ray): a learned model under a relative path is
    written under the scratch directory, where the round reads it (this one is not a model);
    an absolute path this node does not hold fails the round with one line."""
    from ega.bench.executors import needed_files, ray_round

    [job] = plan_held_out("learned", "learned:models/m.npz", first_index=0, rounds=1,
                          attempts=1, seed=0, embodiment="rx60_parallel", backend="oracle",
                          out=Path("rel"))
    assert needed_files(job) == {}  # not on the driver here: nothing to ship
    shipped = ray_round(job.to_spec(), {"models/m.npz": b"not a model"})
    assert "models/m.npz: file: is not an ega.rbf/1 model" in shipped["summary"]["error"]
    absent = str(tmp_path / "absent.npz")
    [job] = plan_held_out("learned", f"learned:{absent}", first_index=0, rounds=1, attempts=1,
                          seed=0, embodiment="rx60_parallel", backend="oracle", out=tmp_path)
    shipped = ray_round(job.to_spec(), {absent: b"model bytes"})
    assert shipped["memory"] is None
    assert shipped["summary"]["error"].startswith(f"{absent}: not on node ")


# --- a real cluster: a head without CPUs, one worker node, the worker killed mid-way ---------

def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _ray_env() -> dict[str, str]:
    env = {**os.environ, "RAY_AUTH_MODE": "token", "RAY_AUTH_TOKEN": secrets.token_hex(32),
           # find a lost node in about 2 s instead of 15-30 s
           "RAY_health_check_period_ms": "500", "RAY_health_check_timeout_ms": "1000",
           "RAY_health_check_failure_threshold": "3", "RAY_USAGE_STATS_ENABLED": "0"}
    return env


def _wait_for_port(port: int, head: subprocess.Popen, timeout: float = 60.0) -> None:
    """Until the head's GCS accepts connections on ``port``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert head.poll() is None, "ray start --head ended"
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise TimeoutError(f"no Ray head on port {port} after {timeout} s")


def _worker_node(address: str, env: dict[str, str], log: Path) -> subprocess.Popen:
    """A worker node of one CPU in its own process group (its raylet, workers and rounds)."""
    return subprocess.Popen([shutil.which("ray") or "ray", "start", "--address", address,
                             "--node-ip-address", "127.0.0.1", "--num-cpus", "1", "--block",
                             "--disable-usage-stats"], env=env, start_new_session=True,
                            stdout=log.open("w"), stderr=subprocess.STDOUT)


def _descendants(root: int) -> dict[int, str]:
    """Every live process below ``root`` (pid -> command line)."""
    ps = subprocess.run(["ps", "-eo", "pid=,ppid=,args="], capture_output=True, text=True)
    rows = [line.split(None, 2) for line in ps.stdout.splitlines() if line.strip()]
    children: dict[int, list[int]] = {}
    args = {}
    for pid, ppid, *cmd in rows:
        children.setdefault(int(ppid), []).append(int(pid))
        args[int(pid)] = cmd[0] if cmd else ""
    out, todo = {}, [root]
    while todo:
        for child in children.get(todo.pop(), []):
            out[child] = args[child]
            todo.append(child)
    return out


def _runs_a_round(node: subprocess.Popen) -> bool:
    """A round process (``ega.bench.worker``) runs on the worker node ``node``."""
    return any("ega.bench.worker" in cmd for cmd in _descendants(node.pid).values())


def _gone(pids: list[int], timeout: float = 10.0) -> bool:
    """Every one of ``pids`` has ended (a zombie waiting for its reaper counts as ended)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ps = subprocess.run(["ps", "-o", "stat=", "-p", ",".join(map(str, pids))],
                            capture_output=True, text=True).stdout.split()
        if all(state.startswith("Z") for state in ps):
            return True
        time.sleep(0.2)
    return False


def _kill_node(node: subprocess.Popen) -> None:
    """What losing the machine does: SIGKILL to the node's process group and every process
    below it (raylet, its workers, their round processes)."""
    below = _descendants(node.pid)
    try:
        os.killpg(node.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    for pid in below:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    node.wait()


def _on_cluster(tmp_path: Path, workers: int, command: list[str], first_reported: str
                ) -> tuple[list[str], int]:
    """Run ``command`` + ``--address`` on a head (no CPUs) + ``workers`` one-CPU nodes, each
    ``ray start --block`` in its own session (so that the test ends only its own processes); when
    a progress line starts with ``first_reported`` and a round runs on a node, kill that node
    (SIGKILL to its process group and every process below it) and start a new one. The
    command's progress lines and how many rounds were in flight on the killed node."""
    env = _ray_env()
    port = _free_port()
    address = f"127.0.0.1:{port}"
    nodes: list[subprocess.Popen] = []
    try:
        nodes.append(subprocess.Popen(
            [shutil.which("ray") or "ray", "start", "--head", "--port", str(port),
             "--node-ip-address", "127.0.0.1", "--num-cpus", "0", "--include-dashboard=false",
             "--disable-usage-stats", "--block"], env=env, start_new_session=True,
            stdout=(tmp_path / "head.log").open("w"), stderr=subprocess.STDOUT))
        _wait_for_port(port, nodes[0])
        nodes += [_worker_node(address, env, tmp_path / f"node{k}.log") for k in range(workers)]
        driver = subprocess.Popen([*command, "--executor", "ray", "--address", address],
                                  env=env, stderr=subprocess.PIPE,
                                  stdout=(tmp_path / "stdout.txt").open("w"), text=True)
        lines: list[str] = []
        reader = threading.Thread(target=lambda: lines.extend(driver.stderr), daemon=True)
        reader.start()
        victim = None
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and driver.poll() is None and victim is None:
            if any(line.startswith(first_reported) for line in lines):
                victim = next((n for n in nodes[1:] if _runs_a_round(n)), None)  # a worker
            time.sleep(0.1)
        assert victim is not None, ("no round ran on a worker node after the first one "
                                    "finished", lines)
        rounds_there = [p for p, cmd in _descendants(victim.pid).items()
                        if "ega.bench.worker" in cmd]
        _kill_node(victim)
        assert _gone(rounds_there)  # the lost round's process died with its node
        nodes.append(_worker_node(address, env, tmp_path / "node-new.log"))
        driver.wait(timeout=max(1.0, deadline - time.monotonic()))
        reader.join(timeout=5)
        assert driver.returncode == 0, lines
        return lines, len(rounds_there)
    finally:
        for node in reversed(nodes):  # only this test's processes: no `ray stop`
            if node.poll() is None:
                _kill_node(node)


def _cluster_bench(tmp_path: Path, workers: int, **plan) -> tuple[dict, list[str], int]:
    """The plan's ``ega bench single`` on a cluster that loses a worker node after the first
    round (``_on_cluster``): its bench.json, the progress lines and the rounds lost."""
    objects = plan.pop("objects", PLAN["objects"])
    cmd = ["ega", "bench", "single", "--embodiment", "rx60_parallel", "--objects",
           ",".join(objects), "--rounds", str(plan.get("rounds", PLAN["rounds"])),
           "--attempts", str(plan.get("attempts", PLAN["attempts"])), "--out",
           str(tmp_path / "bench"), "--backend", "oracle"]
    lines, lost = _on_cluster(tmp_path, workers, cmd, "round   1/")
    doc = json.loads((tmp_path / "bench" / "single" / "bench.json").read_text())
    return doc, lines, lost


def _every_round_once(doc: dict, lines: list[str], total: int) -> None:
    assert [r["round"] for r in doc["rounds"]] == list(range(total))
    assert all("error" not in r for r in doc["rounds"]), [r.get("error") for r in doc["rounds"]]
    reported = [line for line in lines if line.startswith("round ")]
    assert len(reported) == total  # the lost round is reported once, when its rerun lands
    assert sum(m["rounds"] for m in doc["variants"].values()) == total


def test_a_cluster_that_loses_its_worker_node_finishes_every_round_once(local, tmp_path):
    out, expected = local
    doc, lines, lost = _cluster_bench(tmp_path, workers=1)
    assert lost == 1
    _every_round_once(doc, lines, len(expected["rounds"]))
    assert per_round(doc) == per_round(expected)
    assert stored(tmp_path / "bench") == stored(out)


@pytest.mark.slow
def test_a_two_node_cluster_losing_a_node_gives_the_local_bench(tmp_path):
    plan = dict(objects=["box_small", "cup"], rounds=3, attempts=2)
    local_out = tmp_path / "local"
    expected = run_bench(jobs(local_out, **plan), out=local_out, executor=LocalExecutor(2))
    doc, lines, lost = _cluster_bench(tmp_path, workers=2, **plan)
    assert lost == 1
    _every_round_once(doc, lines, 6)
    assert per_round(doc) == per_round(expected)
    assert stored(tmp_path / "bench") == stored(local_out)


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_the_learning_bench_on_ray_gives_the_local_rounds(tmp_path, monkeypatch):
    """``ega bench learning --executor ray`` with a relative --out: the learned rounds read the
    model shipped to their task and give the local executor's rounds."""
    from ega.bench import learning
    from tests.bench.test_learning_protocol import SEEDED
    from tests.learning.test_learning import filled_memory

    monkeypatch.chdir(tmp_path)
    seeded = [tmp_path / "seeded-successful.db", tmp_path / "seeded-unsuccessful.db"]
    for path, label in zip(seeded, ("successful", "unsuccessful"), strict=True):
        filled_memory(path, SEEDED, only=label)
    bench_learn = learning.learn
    monkeypatch.setattr(learning, "MIN_TRAINABLE", 2)
    monkeypatch.setattr(learning, "learn", lambda memories, model, seed=0: bench_learn(
        [*memories, *seeded], model, seed))
    docs = {}
    for executor in ("local", "ray"):
        res = CliRunner().invoke(cli, ["bench", "learning", "--embodiment", "rx60_parallel",
                                       "--rounds", "3", "--attempts", "2", "--workers", "2",
                                       "--out", executor, "--backend", "oracle",
                                       "--executor", executor, "--json"])
        assert res.exit_code == 0, res.output
        docs[executor] = json.loads(res.stdout)
    local, on_ray = docs["local"], docs["ray"]
    assert list(on_ray["variants"]) == ["verticality", "learned"]
    assert on_ray["learning"]["model"] == "ray/learning/model.npz"  # relative, as given

    def same(doc: dict) -> list[dict]:  # the rounds without timings, paths named by --out
        return [{k: (v.replace(doc["executor"] + "/", "OUT/", 1) if isinstance(v, str) else v)
                 for k, v in r.items() if k != "seconds"} for r in doc["rounds"]]

    assert same(on_ray) == same(local)
    assert all("error" not in r for r in on_ray["rounds"])
    assert stored(Path("ray")) == stored(Path("local"))


def _without_timings(report: str) -> list[str]:
    """``ega report CAMPAIGN_DIR``'s lines without the wall-time line and the att/min column."""
    return [line.rsplit(None, 1)[0] if line.rstrip().endswith(("att/min", *"0123456789"))
            else line for line in report.splitlines() if " wall " not in line]


def test_a_campaign_on_a_cluster_that_loses_its_worker_node_is_the_local_campaign(tmp_path):
    """The issue's judge: ``ega campaign`` through ``--address`` with the worker node killed
    after the first round gives the local executor's per-round results in every cell, every
    round once, and the same ``ega report``."""
    from tests.bench.test_campaign import CELLS, per_round, progress_lines, runs, write

    local_dir, cluster_dir = tmp_path / "local", tmp_path / "cluster"
    local_dir.mkdir()
    cluster_dir.mkdir()
    res = CliRunner().invoke(cli, ["campaign", str(write(local_dir, str(local_dir / "out"))),
                                   "--workers", "1"])
    assert res.exit_code == 0, res.output
    lines, lost = _on_cluster(cluster_dir, 1, ["ega", "campaign", str(
        write(cluster_dir, str(cluster_dir / "out")))], "[1/4]")
    assert lost == 1
    assert len(progress_lines("".join(lines))) == 4  # the lost round reported once
    for name in CELLS:
        here = json.loads((local_dir / "out" / name / "bench.json").read_text())
        there = json.loads((cluster_dir / "out" / name / "bench.json").read_text())
        assert there["executor"] == "ray" and here["executor"] == "local"
        assert per_round(there) == per_round(here)
        assert all(runs(Path(r["memory"])) == 1 for r in there["rounds"])  # none doubled
    assert stored(cluster_dir / "out") == stored(local_dir / "out")
    reports = [CliRunner().invoke(cli, ["report", str(d / "out")]) for d in (local_dir,
                                                                          cluster_dir)]
    assert all(r.exit_code == 0 for r in reports), [r.output for r in reports]
    assert reports[1].stdout.count("rx60_parallel-oracle-s") == 2  # a row per cell
    assert _without_timings(reports[0].stdout.replace(str(local_dir), "T")) == \
        _without_timings(reports[1].stdout.replace(str(cluster_dir), "T"))
