"""Tests of the ``knotgraph`` command line: every command, and one clear line on every error."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from knotgraph import from_json, from_pass_sequences, to_json
from knotgraph.cli import INSTALL_HINT, main

OVERHAND = {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}


@pytest.fixture
def overhand_file(tmp_path: Path) -> Path:
    path = tmp_path / "overhand.json"
    path.write_text(to_json(from_pass_sequences(OVERHAND)))
    return path


@pytest.fixture
def placed_file(tmp_path: Path) -> Path:
    twist = from_pass_sequences(
        {"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]},
        end_positions={"a": ((0.0, 0.0), (0.2, 0.0)), "b": ((0.0, 0.1), (0.2, 0.1))},
        bounds=(-0.05, -0.05, 0.25, 0.15),
    )
    path = tmp_path / "twist.json"
    path.write_text(to_json(twist))
    return path


def run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code: int, err: str, *needles: str) -> None:
    assert code == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("knotgraph: error: ")
    assert "Traceback" not in err
    for needle in needles:
        assert needle in lines[0]


# -- commands ---------------------------------------------------------------------------------


def test_validate(capsys: pytest.CaptureFixture[str], overhand_file: Path) -> None:
    code, out, _ = run(capsys, "validate", str(overhand_file))
    assert code == 0
    assert "valid: 1 cable, 3 crossings (2 non-trivial), 6 passes" in out


def test_plan(capsys: pytest.CaptureFixture[str], overhand_file: Path) -> None:
    code, out, _ = run(capsys, "plan", str(overhand_file))
    assert code == 0 and out.startswith("Reidemeister")
    code, out, _ = run(capsys, "plan", str(overhand_file), "--reidemeister-done", "--json")
    move = json.loads(out)
    assert code == 0 and move["kind"] == "node_deletion" and move["crossing"] == "c3"


def test_plan_prints_the_arm_actions(capsys: pytest.CaptureFixture[str], placed_file: Path) -> None:
    code, out, _ = run(capsys, "plan", str(placed_file))
    assert code == 0
    assert "right arm:" in out and "left  arm:" in out


def test_solve(capsys: pytest.CaptureFixture[str], overhand_file: Path) -> None:
    code, out, _ = run(capsys, "solve", str(overhand_file))
    assert code == 0
    steps = [line for line in out.splitlines() if line.startswith("step ")]
    assert [s.split(":")[1].split()[0] for s in steps] == ["Reidemeister", "Node", "Cable", "Done"]
    assert "3 moves: 1 Reidemeister, 1 Node Deletion, 1 Cable Extraction" in out
    code, out, _ = run(capsys, "solve", str(overhand_file), "--json")
    trace = json.loads(out)
    assert [m["kind"] for m in trace["moves"]][-1] == "done"
    assert from_json(json.dumps(trace["start"])) == from_pass_sequences(OVERHAND)
    code, out, _ = run(capsys, "solve", str(overhand_file), "--hulk")
    assert code == 0 and "Done" in out


def test_stdin(
    capsys: pytest.CaptureFixture[str], overhand_file: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import io

    monkeypatch.setattr(sys, "stdin", io.StringIO(overhand_file.read_text()))
    code, out, _ = run(capsys, "validate", "-")
    assert code == 0 and "valid" in out


def test_draw(capsys: pytest.CaptureFixture[str], overhand_file: Path, tmp_path: Path) -> None:
    out_png = tmp_path / "out.png"
    code, _out, _ = run(capsys, "draw", str(overhand_file), "-o", str(out_png), "--labels")
    assert code == 0 and out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    moved = tmp_path / "move.svg"
    code, _, _ = run(capsys, "draw", str(overhand_file), "-o", str(moved), "--move")
    assert code == 0 and moved.read_text().lstrip().startswith("<?xml")


def test_catalog(capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("knotgraph.catalog")
    from knotgraph import catalog

    code, out, _ = run(capsys, "catalog", "list")
    assert code == 0
    assert len(out.strip().splitlines()) == len(catalog.list_knots())
    name = catalog.list_knots()[0]
    code, out, _ = run(capsys, "catalog", "show", name)
    assert code == 0 and name in out and "IRON-MAN:" in out
    code, out, _ = run(capsys, "catalog", "show", name, "--json")
    assert code == 0 and from_json(out).cables
    code, _, err = run(capsys, "catalog", "show", "no-such-knot")
    assert_one_line_error(code, err, "no-such-knot")
    code, _, err = run(capsys, "catalog", "show", name, "--variant", "tight")
    assert_one_line_error(code, err, "variant")


def test_demo_falls_back_to_the_overhand(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import knotgraph._cli_app as app

    monkeypatch.setattr(app, "_catalog", lambda: None)
    code, out, _ = run(capsys, "demo", "--output", str(tmp_path / "demo"), "--no-sim")
    assert code == 0, out
    assert "overhand worked example" in out
    written = sorted(p.name for p in (tmp_path / "demo").iterdir())
    assert written == [
        "overhand_step01.png",
        "overhand_step02.png",
        "overhand_step03.png",
        "overhand_step04.png",
        "overhand_strip.png",
    ]
    code, _, err = run(capsys, "demo", "--output", str(tmp_path / "d2"), "--knot", "x", "--no-sim")
    assert_one_line_error(code, err, "catalogue")


def test_demo_with_the_catalogue(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    pytest.importorskip("knotgraph.catalog")
    code, out, _ = run(capsys, "demo", "--output", str(tmp_path), "--no-sim")
    assert code == 0, out
    assert "catalogue knot" in out
    assert any(p.name.endswith("_strip.png") for p in tmp_path.iterdir())


# -- errors -----------------------------------------------------------------------------------


def test_missing_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, _, err = run(capsys, "solve", str(tmp_path / "nope.json"))
    assert_one_line_error(code, err, "nope.json", "No such file")


def test_directory_is_not_a_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, _, err = run(capsys, "validate", str(tmp_path))
    assert_one_line_error(code, err)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("{not json", "json"),
        ('{"cables": [{"name": "a", "passes": [["x", 0]]}]}', "crossing-has-two-passes"),
        ('{"cables": [{"name": "a", "passes": [["x", 0], ["x", 0]]}]}', "strict-stack"),
        ('{"cables": [], "colour": 3}', "colour"),
        ('{"cables": [{"name": "a", "passes": [["x", NaN], ["x", 1]]}]}', "NaN"),
        ("[]", ""),
    ],
)
def test_bad_documents(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, text: str, needle: str
) -> None:
    path = tmp_path / "bad.json"
    path.write_text(text)
    for command in ("validate", "plan", "solve"):
        code, out, err = run(capsys, command, str(path))
        assert_one_line_error(code, err, needle)
        assert out == ""


def test_draw_unknown_format(
    capsys: pytest.CaptureFixture[str], overhand_file: Path, tmp_path: Path
) -> None:
    code, _, err = run(capsys, "draw", str(overhand_file), "-o", str(tmp_path / "x.nope"))
    assert_one_line_error(code, err, "x.nope")


def test_draw_unwritable(
    capsys: pytest.CaptureFixture[str], overhand_file: Path, tmp_path: Path
) -> None:
    code, _, err = run(capsys, "draw", str(overhand_file), "-o", str(tmp_path / "no" / "x.png"))
    assert_one_line_error(code, err)


def test_usage_errors_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(capsys, "no-such-command")[0] == 2
    assert run(capsys, "solve")[0] == 2
    assert run(capsys, "--help")[0] == 0


def test_without_typer(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "typer", None)
    monkeypatch.delitem(sys.modules, "knotgraph._cli_app", raising=False)
    code, _out, err = run(capsys, "validate", "x.json")
    assert code == 2
    assert err.strip() == INSTALL_HINT
    assert "pip install 'knotgraph[cli]'" in err


def test_python_dash_m(overhand_file: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "knotgraph", "solve", str(overhand_file)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert "Cable Extraction" in done.stdout
    bad = subprocess.run(
        [sys.executable, "-m", "knotgraph", "validate", str(overhand_file) + ".missing"],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert bad.returncode == 1
    assert bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr
