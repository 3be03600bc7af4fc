"""``fcgrasp synth --fingers N`` through a real subprocess: JSON, exit codes, bad usage."""

from __future__ import annotations

import json

import numpy as np

from fcgrasp.shapes import phone_outline

from ..common import run_cli


def _phone(tmp_path):
    path = tmp_path / "phone.csv"
    np.savetxt(path, phone_outline(), delimiter=",")
    return str(path)


def test_three_fingers_json_and_figure(tmp_path):
    src = _phone(tmp_path)
    out = tmp_path / "g.json"
    r = run_cli("synth", src, "--fingers", "3", "--json", str(out), "--plot",
                str(tmp_path / "g.png"))
    assert r.returncode == 0, r.stderr
    d = json.loads(out.read_text())
    assert d["fingers"] == 3 and len(d["contacts"]) == 3
    assert d["epsilon"] > 0 and d["quality"] == d["epsilon"]
    assert (tmp_path / "g.png").stat().st_size > 0


def test_two_fingers_unchanged_with_epsilon(tmp_path):
    out = tmp_path / "g.json"
    r = run_cli("synth", _phone(tmp_path), "--json", str(out))
    assert r.returncode == 0, r.stderr
    d = json.loads(out.read_text())
    assert len(d["contacts"]) == 2 and d["fingers"] == 2
    assert d["quality"] > 0.9 and d["epsilon"] > 0


def test_bad_usage(tmp_path):
    src = _phone(tmp_path)
    for args in (("--fingers", "1"), ("--fingers", "2.5"), ("--fingers", "x"),
                 ("--fingers", "3", "--jaw", "1", "--max-opening", "8")):
        r = run_cli("synth", src, *args)
        assert r.returncode == 2, (args, r.stdout)
    r = run_cli("synth", src, "--fingers", "3", "--jaw", "1", "--max-opening", "8")
    assert "--jaw" in r.stderr
    r = run_cli("synth", src, "--fingers", "4", "--min-opening", "20")
    assert r.returncode == 1 and "cannot be held" in r.stdout
