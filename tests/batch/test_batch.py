"""``fcgrasp.batch``: one row per item, the grasp synth gives, resumable, on a real cluster.

The cluster tests share one LocalCluster of two processes (``conftest.cluster``); a hung
cluster ends the session with a traceback after ``CLUSTER_TIMEOUT`` seconds.
"""

import json
import os
import signal
import threading
import time

import pytest


pq = pytest.importorskip("pyarrow.parquet")
pytest.importorskip("distributed")

from fcgrasp.batch import Item, Settings, run  # noqa: E402
from fcgrasp.batch.rows import SCHEMA_FIELDS, schema  # noqa: E402

from batch_inputs import BAD  # noqa: E402
from common import call_cli  # noqa: E402


def _by_name(table):
    return {os.path.basename(r["input"]): r for r in table.to_pylist()}


def test_plain_loop_gives_one_row_per_item_with_errors_as_rows(folder, tmp_path):
    out = tmp_path / "r.parquet"
    result = run([str(folder)], out=out, mu=0.4)
    table = pq.read_table(out)
    assert table.schema.equals(schema()), table.schema
    assert table.column_names == list(SCHEMA_FIELDS)
    rows = _by_name(table)
    assert len(rows) == 12 and result.computed == 12 and result.skipped == 0
    for name, row in rows.items():
        if name in BAD:
            assert row["status"] == "error" and row["error"], row
            assert row["quality"] is None and row["s"] is None
        else:
            assert row["status"] != "error" and row["error"] is None, row
            assert row["force_closure"] and len(row["s"]) == len(row["points"]) == 2
            assert len(row["normals"][0]) == 2 and row["harmonics"] > 0
            assert row["total_s"] >= row["synth_s"] > 0
            assert row["cpu_s"] > 0
    assert rows["s0.png"]["segmentation"] and rows["s0.png"]["n_objects"] >= 1
    s = result.summary()
    assert s["errors"] == 3 and s["items"] == 12
    # cpu_s: the CPU time of each job on the one thread that ran them all, so no more in all
    # than the run's wall time
    assert 0 < sum(r["cpu_s"] for r in rows.values()) <= result.elapsed_s


def test_rows_hold_the_grasp_synth_gives(folder, tmp_path, capsys):
    names = sorted(os.listdir(folder))
    paths = [str(folder / n) for n in names]
    jsonl = tmp_path / "synth.jsonl"
    code, _, _ = call_cli(capsys, "synth", *paths, "--jsonl", str(jsonl), "--mu", "0.4",
                          "--jaw", "1", "--max-opening", "500", "--clearance", "0.1")
    assert code == 1
    lines = {os.path.basename(d["input"]): d for d in map(json.loads, jsonl.read_text().splitlines())}
    from fcgrasp.gripper import Gripper

    gripper = Gripper.parallel_jaw(max_opening=500.0, jaw=1.0, clearance=0.1)
    table = run(paths, mu=0.4, settings=None, gripper=gripper).table
    for name, row in _by_name(table).items():
        line = lines[name]
        if name in BAD:
            assert row["status"] == line["status"] == "error"
            continue
        payload = json.loads(row["json"])
        for d in (payload, line):
            d.pop("elapsed_ms", None)
            d.pop("compile_ms", None)
            d.pop("input", None)
        assert payload == line, name
        assert row["s"] == [c["s"] for c in line["contacts"]]
        assert row["rectangle"] == line["gripper"]["rectangle"]


def test_manifest_items_with_their_own_roi_and_gripper(folder, tmp_path):
    manifest = tmp_path / "list.csv"
    manifest.write_text("input,roi,gripper\n"
                        f"{folder / 's0.png'},0 0 160 120,cornell\n"
                        "set/e0.csv,,\n"
                        "set/e1.csv,,no-such-gripper\n"
                        "set/s1.png,1 2 3,\n")
    rows = _by_name(run([str(manifest)], mu=0.4).table)
    assert list(rows) == ["s0.png", "e0.csv", "e1.csv", "s1.png"]
    assert json.loads(rows["s0.png"]["gripper"])["name"] == "cornell"
    assert rows["e0.csv"]["gripper"] is None and rows["e0.csv"]["force_closure"]
    assert rows["e1.csv"]["status"] == "error" and "gripper" in rows["e1.csv"]["error"]
    assert rows["s1.png"]["status"] == "error" and "roi" in rows["s1.png"]["error"]


def test_fsspec_urls_are_inputs(folder):
    rows = run([f"file://{folder}/e*.csv"], mu=0.4).table.to_pylist()
    assert len(rows) == 6 and all(r["force_closure"] for r in rows)
    assert rows[0]["input"].startswith("file://")


def test_on_a_local_cluster_the_rows_equal_the_plain_loop_and_resume(folder, tmp_path,
                                                                       cluster):
    paths = sorted(str(folder / n) for n in os.listdir(folder))
    plain = run(paths, mu=0.4).table
    out = tmp_path / "r.parquet"
    first = run(paths[:5], client=cluster, out=out, mu=0.4, chunk_size=2)
    assert first.computed == 5 and len(os.listdir(f"{out}.parts")) == 3
    again = run(paths, client=cluster, out=out, mu=0.4, chunk_size=2)
    assert (again.skipped, again.computed) == (5, len(paths) - 5)
    table = pq.read_table(out)
    assert table.column("input").to_pylist() == paths
    for a, b in zip(plain.to_pylist(), table.to_pylist()):
        assert (a["key"], a["status"], a["s"], a["quality"], a["error"]) == \
            (b["key"], b["status"], b["s"], b["quality"], b["error"])
    assert set(table.column("worker").to_pylist()) - {None} <= set(
        cluster.scheduler_info()["workers"])
    other = run(paths, client=cluster, out=out, mu=0.5, chunk_size=4)  # new settings: new keys
    assert other.skipped == 0 and other.computed == len(paths)


def test_a_killed_worker_loses_and_duplicates_nothing(folder, tmp_path, cluster):
    extra = [str(folder / n) for n in sorted(os.listdir(folder))]
    out = tmp_path / "k.parquet"
    pids = cluster.run(os.getpid)
    victim = next(iter(pids.values()))
    killed = []

    def kill_when_started():
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            parts = f"{out}.parts"
            if os.path.isdir(parts) and os.listdir(parts):
                killed.append(len(os.listdir(parts)))
                os.kill(victim, signal.SIGKILL)
                return
            time.sleep(0.005)

    watcher = threading.Thread(target=kill_when_started, daemon=True)
    watcher.start()
    result = run([Item(p) for p in extra], client=cluster, out=out, mu=0.4, chunk_size=1)
    watcher.join(timeout=30)
    assert killed, "the worker was not killed"
    table = pq.read_table(out)
    keys = table.column("key").to_pylist()
    assert len(keys) == len(set(keys)) == len(extra)
    assert table.column("input").to_pylist() == extra
    statuses = {os.path.basename(r["input"]): r["status"] for r in table.to_pylist()}
    assert {n for n, s in statuses.items() if s == "error"} == BAD
    assert result.computed == len(extra)
    cluster.wait_for_workers(2, timeout=60)  # the nanny restarts the dead worker


def test_settings_hash_follows_the_settings():
    from fcgrasp.batch.job import settings_hash

    assert settings_hash(Settings(mu=0.4)) == settings_hash(Settings(mu=0.4))
    assert settings_hash(Settings(mu=0.4)) != settings_hash(Settings(mu=0.5))
