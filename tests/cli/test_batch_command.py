"""``fcgrasp batch``: Parquet and JSON lines like synth's, resumed; bad options exit 2 first."""

import json

import pytest

from batch_inputs import make_folder
from common import call_cli

pytest.importorskip("pyarrow")
pytest.importorskip("distributed")


@pytest.fixture
def folder(tmp_path):
    return make_folder(tmp_path)


def test_cli_batch_writes_parquet_and_jsonl_like_synth(folder, tmp_path, capsys):
    out, jsonl, synth = tmp_path / "r.parquet", tmp_path / "b.jsonl", tmp_path / "s.jsonl"
    code, text, _ = call_cli(capsys, "batch", str(folder), "--out", str(out), "--jsonl",
                             str(jsonl), "--workers", "1", "--mu", "0.4", "--progress",
                             "never")
    assert code == 1 and "12 items (12 run, 0 done before)" in text and "3 errors" in text
    code, _, _ = call_cli(capsys, "synth", *sorted(str(p) for p in folder.iterdir()),
                          "--jsonl", str(synth), "--mu", "0.4")
    ours = [json.loads(ln) for ln in jsonl.read_text().splitlines()]
    theirs = [json.loads(ln) for ln in synth.read_text().splitlines()]
    for d in ours + theirs:
        d.pop("elapsed_ms", None)
        d.pop("compile_ms", None)
    assert [d["input"] for d in ours] == [d["input"] for d in theirs]
    for a, b in zip(ours, theirs):
        assert a == b or a["status"] == b["status"] == "error", a["input"]
    code, text, _ = call_cli(capsys, "batch", str(folder), "--out", str(out), "--mu", "0.4",
                             "--progress", "never")
    assert "(0 run, 12 done before)" in text


@pytest.mark.parametrize("args, message", [
    (["--scheduler", "tcp://127.0.0.1:9", "--workers", "2"], "--workers: give either"),
    (["--scheduler", "tcp://127.0.0.1:9"], "--scheduler: cannot reach"),
    (["--json", "x.json"], "--json: not for batch"),
    (["--mu", "-1"], "--mu"),
    (["--depth-pattern", "nonsense"], "--depth-pattern"),
])
def test_cli_refuses_bad_options_before_work(folder, tmp_path, capsys, no_work, args, message):
    code, _, err = call_cli(capsys, "batch", str(folder), "--out", str(tmp_path / "r.parquet"),
                            *args)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize("out, message", [
    ("/no/such/folder/r.parquet", "--out: the folder"),
    ("{folder}/e0.csv", "--out: expected a file ending in .parquet"),
])
def test_cli_refuses_an_output_it_cannot_write(folder, capsys, no_work, out, message):
    code, _, err = call_cli(capsys, "batch", str(folder), "--out", out.format(folder=folder))
    assert code == 2 and message in err, err


def test_cli_refuses_inputs_that_match_nothing(tmp_path, capsys, no_work):
    code, _, err = call_cli(capsys, "batch", str(tmp_path / "*.png"), "--out",
                            str(tmp_path / "r.parquet"))
    assert code == 2 and "INPUT: no file matches" in err, err


def test_eval_silhouettes_on_the_engine_reports_what_the_loop_does(tmp_path, capsys):
    from batch_inputs import silhouette

    d = tmp_path / "sil"
    d.mkdir()
    for k, (a, b) in enumerate([(50, 30), (40, 35), (30, 20)]):
        silhouette(d / f"s{k}.png", a, b)
    reports = []
    for extra in ([], ["--workers", "1"]):
        out = tmp_path / f"rep{len(extra)}.json"
        code, _, _ = call_cli(capsys, "eval", "silhouettes", str(d), "--json", str(out), *extra)
        assert code == 0
        rep = json.loads(out.read_text())
        reports.append([(r["name"], r["status"], r["quality"]) for r in rep["images"]])
    assert reports[0] == reports[1] and len(reports[0]) == 3
