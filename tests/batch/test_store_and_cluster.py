"""``fcgrasp.batch``: grasps across holes as synth gives them, outputs at fsspec URLs, and the
local cluster's workers set up as the plain loop runs (``fcgrasp.batch.cluster``)."""

import json
import os

import numpy as np
import pytest
from PIL import Image

pq = pytest.importorskip("pyarrow.parquet")
pytest.importorskip("distributed")
fsspec = pytest.importorskip("fsspec")

from fcgrasp.batch import Settings, run  # noqa: E402
from fcgrasp.batch.store import Store  # noqa: E402

from batch_inputs import silhouette  # noqa: E402
from common import call_cli  # noqa: E402


def _ring(path, r_out, r_in, size=(160, 200), centre=(100.0, 80.0)):
    """A white ring (a washer seen from above) on black: a silhouette with one hole."""
    yy, xx = np.mgrid[:size[0], :size[1]]
    r = np.hypot(xx - centre[0], yy - centre[1])
    Image.fromarray((((r <= r_out) & (r >= r_in)) * 255).astype(np.uint8)).save(path)


@pytest.fixture
def holed(tmp_path):
    d = tmp_path / "holed"
    d.mkdir()
    _ring(d / "ring.png", 40, 22)
    _ring(d / "thin.png", 45, 35)
    silhouette(d / "plain.png", 50, 30)
    return d


def test_holes_rows_hold_the_grasp_synth_holes_gives(holed, tmp_path, capsys, cluster):
    paths = sorted(str(p) for p in holed.iterdir())
    jsonl = tmp_path / "synth.jsonl"
    code, _, err = call_cli(capsys, "synth", *paths, "--holes", "--jaw", "10",
                            "--max-opening", "60", "--jsonl", str(jsonl))
    assert code in (0, 1), err
    lines = {os.path.basename(d["input"]): d
             for d in map(json.loads, jsonl.read_text().splitlines())}
    from fcgrasp.gripper import Gripper

    settings = Settings(holes=True, gripper=Gripper.parallel_jaw(max_opening=60.0, jaw=10.0))
    for client in (None, cluster):
        rows = {os.path.basename(r["input"]): r for r in
                run(paths, client=client, settings=settings, chunk_size=1).table.to_pylist()}
        assert sorted(rows) == sorted(lines)
        for name, row in rows.items():
            payload, line = json.loads(row["json"]), dict(lines[name])
            for d in (payload, line):
                for k in ("elapsed_ms", "compile_ms", "input"):
                    d.pop(k, None)
            assert payload == line, name
            assert row["kind"] == line.get("kind", "external")
            assert row["s"] == [c["s"] for c in line["contacts"]]
            assert row["rectangle"] == line["gripper"]["rectangle"]
        # the ring is held across its rim (18 px), the plain ellipse from outside
        assert rows["ring.png"]["kind"] == "rim"
        assert rows["ring.png"]["opening"] == pytest.approx(18.0, abs=1.0)
        assert rows["plain.png"]["kind"] == "external"


def test_a_memory_url_output_holds_the_table_and_its_parts_resume(holed):
    paths = sorted(str(p) for p in holed.iterdir())
    out = "memory://fcgrasp-test/run/r.parquet"
    fs = fsspec.filesystem("memory")
    try:
        first = run(paths[:2], out=out, mu=0.4)
        assert first.computed == 2 and first.out == out
        assert len(fs.ls("/fcgrasp-test/run/r.parquet.parts")) == 2   # a part per chunk
        again = run(paths, out=out, mu=0.4)
        assert (again.skipped, again.computed) == (2, 1)
        with fs.open("/fcgrasp-test/run/r.parquet", "rb") as fh:
            table = pq.read_table(fh)
        assert table.column("input").to_pylist() == paths
        plain = run(paths, mu=0.4).table
        assert table.column("key").to_pylist() == plain.column("key").to_pylist()
        assert table.column("s").to_pylist() == plain.column("s").to_pylist()
    finally:
        if fs.exists("/fcgrasp-test"):
            fs.rm("/fcgrasp-test", recursive=True)


def test_cli_writes_to_a_file_url(holed, tmp_path, capsys):
    out = tmp_path / "r.parquet"
    code, text, err = call_cli(capsys, "batch", str(holed / "plain.png"), "--out",
                               f"file://{out}", "--progress", "never")
    assert code == 0, err
    assert pq.read_table(out).num_rows == 1 and os.path.isdir(f"{out}.parts")


@pytest.mark.parametrize("out, message", [
    ("nosuchprotocol://bucket/r.parquet", "--out: cannot write to 'nosuchprotocol://"),
    ("memory://bucket/r.csv", "--out: expected a file ending in .parquet"),
    ("file:///no/such/folder/r.parquet", "--out: the folder"),
])
def test_cli_refuses_an_output_url_it_cannot_write_before_work(holed, capsys, monkeypatch,
                                                               out, message):
    import fcgrasp.batch

    def refuse(*args, **kwargs):
        raise AssertionError("the batch started before refusing --out")

    monkeypatch.setattr(fcgrasp.batch, "run", refuse)
    code, _, err = call_cli(capsys, "batch", str(holed), "--out", out)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_store_refuses_an_unknown_protocol():
    with pytest.raises(ValueError, match="out: cannot write to 'nosuchprotocol://x/r.parquet'"):
        Store("nosuchprotocol://x/r.parquet")


def _worker_state(dask_worker):
    import gc

    import numba

    return {"numba_threads": numba.get_num_threads(),
            "malloc_trim": os.environ.get("MALLOC_TRIM_THRESHOLD_"),
            "frozen": gc.get_freeze_count() > 0,
            "profiler": "profile" in dask_worker.periodic_callbacks}


def test_local_workers_get_each_change_of_the_tuning_and_no_other():
    from fcgrasp.batch.cluster import WORKER_TUNING, local_client

    parent = dict(os.environ)
    states = {}
    for tuning in (WORKER_TUNING, ()):
        client = local_client(1, tuning=tuning)
        try:
            (states[tuning],) = client.run(_worker_state).values()
        finally:
            client.close()
        assert dict(os.environ) == parent   # the nanny's environment stays out of this process
    assert states[WORKER_TUNING] == {"numba_threads": 1, "malloc_trim": None, "frozen": True,
                                     "profiler": False}
    dask_defaults = states[()]
    assert dask_defaults["malloc_trim"] == "65536" and not dask_defaults["frozen"]
    assert dask_defaults["profiler"]
    assert dask_defaults["numba_threads"] == int(os.environ.get("NUMBA_NUM_THREADS",
                                                                os.cpu_count() or 1))
    with pytest.raises(ValueError, match="tuning: unknown 'turbo'"):
        local_client(1, tuning=("turbo",))
