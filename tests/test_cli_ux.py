"""The command lines' user experience (issue 17): versions, arm roles, plurals, catalogue bounds,
``solve --draw``, the demo's progress and outcome, logging instead of printing, and one style
for ``knotgraph`` and ``knotgraph-sim``."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
import types
from pathlib import Path
from typing import Any

import pytest

import knotgraph
from knotgraph import disentangle, from_pass_sequences, plan_next_move, to_json
from knotgraph.cli import SIM_INSTALL_HINT, main, sim_main

OVERHAND = {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
SRC = str(Path(__file__).resolve().parents[1] / "src")


def run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}


@pytest.fixture
def twist_file(tmp_path: Path) -> Path:
    twist = from_pass_sequences(
        {"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]},
        end_positions={"a": ((0.0, 0.0), (0.2, 0.0)), "b": ((0.0, 0.1), (0.2, 0.1))},
        bounds=(-0.05, -0.05, 0.25, 0.15),
    )
    path = tmp_path / "twist.json"
    path.write_text(to_json(twist))
    return path


# -- --version ----------------------------------------------------------------------------------


def test_version_in_process_and_as_a_program(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "--version")
    assert (code, out, err) == (0, f"knotgraph {knotgraph.__version__}\n", "")
    done = subprocess.run(
        [sys.executable, "-m", "knotgraph", "--version"],
        capture_output=True,
        text=True,
        env=_env(),
        check=False,
    )
    assert done.returncode == 0 and done.stdout == f"knotgraph {knotgraph.__version__}\n"


# -- arm roles and plurals ----------------------------------------------------------------------


def test_plan_says_which_arm_pulls_and_which_holds(
    capsys: pytest.CaptureFixture[str], twist_file: Path
) -> None:
    code, out, _ = run(capsys, "plan", str(twist_file))
    assert code == 0
    assert (
        "    arms: right arm pulls end 1 of cable a to the right; "
        "left arm pulls end 0 of cable b to the left\n"
    ) in out
    pytest.importorskip("knotgraph.catalog")
    code, out, _ = run(capsys, "catalog", "show", "overhand", "--json")
    twist_file.write_text(out)  # a knot whose first move after Reidemeister is a Node Deletion
    code, out, _ = run(capsys, "plan", str(twist_file), "--reidemeister-done")
    assert code == 0 and out.startswith("Node Deletion at ")
    roles = next(line for line in out.splitlines() if line.startswith("    arms: "))
    # The arm named as holding is the one whose action does not move.
    held = [line.split()[0] for line in out.splitlines() if "move (+0.0000, +0.0000)" in line]
    assert held and f"{held[0]} arm holds crossing" in roles, out
    pulling = "left" if held[0] == "right" else "right"
    assert roles.startswith(f"    arms: {pulling} arm pulls cable "), roles


def test_arm_roles_without_geometry_do_not_guess_a_side(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = tmp_path / "overhand.json"
    path.write_text(to_json(from_pass_sequences(OVERHAND)))
    code, out, _ = run(capsys, "plan", str(path), "--reidemeister-done")
    assert code == 0
    assert "arms: one arm pulls cable rope" in out and "the other holds crossing c3" in out


def test_counts_are_pluralised(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    straight = tmp_path / "straight.json"
    straight.write_text(to_json(from_pass_sequences({"a": []})))
    code, out, _ = run(capsys, "solve", str(straight))
    assert code == 0
    assert "start: 1 cable, 0 crossings (0 non-trivial), 0 passes" in out
    assert "2 moves: 1 Reidemeister, 0 Node Deletions, 1 Cable Extraction" in out
    pytest.importorskip("knotgraph.catalog")
    code, out, _ = run(capsys, "catalog", "list")
    assert code == 0 and " 1 cable\n" in out and "1 cables" not in out and " 2 cables\n" in out


# -- catalogue bounds ---------------------------------------------------------------------------


def test_catalogue_exports_carry_bounds_so_every_move_gets_an_action(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    pytest.importorskip("knotgraph.catalog")
    from knotgraph._cli_app import CATALOG_BOUNDS

    code, out, _ = run(capsys, "catalog", "show", "square_knot", "--json")
    assert code == 0
    assert json.loads(out)["geometry"]["bounds"] == list(CATALOG_BOUNDS)
    path = tmp_path / "square.json"
    path.write_text(out)
    code, out, _ = run(capsys, "solve", str(path), "--json")
    moves = json.loads(out)["moves"]
    assert code == 0 and len(moves) > 2
    assert all(m["action"] is not None for m in moves if m["kind"] != "done"), moves
    # Without the bounds, as before: the Reidemeister move has no action.
    code, out, _ = run(capsys, "catalog", "show", "square_knot", "--json", "--no-bounds")
    path.write_text(out)
    code, out, _ = run(capsys, "plan", str(path), "--json")
    assert code == 0 and json.loads(out)["action"] is None


# -- solve --draw -------------------------------------------------------------------------------


def test_solve_draws_the_whole_solution(
    capsys: pytest.CaptureFixture[str], twist_file: Path, tmp_path: Path
) -> None:
    pytest.importorskip("matplotlib")
    png = tmp_path / "solution.png"
    code, out, _ = run(capsys, "solve", str(twist_file), "--draw", str(png))
    assert code == 0 and out.rstrip().endswith(f"wrote {png}")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # With --json the standard output stays one JSON document.
    code, out, err = run(capsys, "solve", str(twist_file), "--json", "--draw", str(png))
    assert code == 0 and json.loads(out)["moves"] and f"wrote {png}" in err
    code, _, err = run(capsys, "solve", str(twist_file), "--draw", str(tmp_path / "x.nope"))
    assert code == 1 and err.count("\n") == 1 and "unknown image format" in err


# -- logging ------------------------------------------------------------------------------------


def test_the_library_logs_and_prints_nothing(
    caplog: pytest.LogCaptureFixture, capsys: pytest.CaptureFixture[str]
) -> None:
    config = from_pass_sequences(OVERHAND)
    with caplog.at_level(logging.DEBUG, logger="knotgraph"):
        plan_next_move(config)
        trace = disentangle(config, incremental=False)
    assert capsys.readouterr() == ("", "")
    names = {r.name for r in caplog.records}
    assert {"knotgraph._planner", "knotgraph._execute"} <= names, names
    assert any("Reidemeister first" in r.getMessage() for r in caplog.records)
    assert any(f"in {trace.move_count} moves" in r.getMessage() for r in caplog.records)


def test_verbose_and_quiet_set_the_log_level_and_are_undone_after(
    capsys: pytest.CaptureFixture[str], twist_file: Path
) -> None:
    logger = logging.getLogger("knotgraph")
    before = (logger.level, logger.propagate, list(logger.handlers))
    code, out, err = run(capsys, "-vv", "plan", str(twist_file))
    assert code == 0 and out.startswith("Reidemeister")
    assert "knotgraph: DEBUG: knotgraph._planner: Reidemeister first" in err
    code, out, err = run(capsys, "plan", str(twist_file))
    assert code == 0 and err == ""
    code, out, err = run(capsys, "-q", "plan", str(twist_file))
    assert code == 0 and err == ""
    assert (logger.level, logger.propagate, list(logger.handlers)) == before


# -- the demo -----------------------------------------------------------------------------------


def _fake_sim(success: bool, calls: list[dict[str, Any]]) -> types.ModuleType:
    """A stand-in for knotgraph_sim whose episode logs two actions, as the real one does."""

    def run_demo_episode(output_dir: str, *, knot: str | None = None) -> Any:
        calls.append({"output_dir": output_dir, "knot": knot})
        log = logging.getLogger("knotgraph_sim._episode")
        log.info("action 1: reidemeister (1 of 12 moves), 0 of 2 cables extracted")
        log.info("action 2: node deletion (2 of 12 moves), 0 of 2 cables extracted")
        gif = str(Path(output_dir) / "episode.gif")
        return types.SimpleNamespace(
            success=success,
            failure_mode=None if success else "C",
            note=None if success else "budget spent",
            total_actions=2,
            gif=gif,
            strip=None,
        )

    module = types.ModuleType("knotgraph_sim")
    module.run_demo_episode = run_demo_episode  # type: ignore[attr-defined]
    return module


@pytest.mark.parametrize("success", [True, False])
def test_demo_runs_the_chosen_knot_shows_progress_and_says_how_it_ended(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    success: bool,
) -> None:
    pytest.importorskip("knotgraph.catalog")
    calls: list[dict[str, Any]] = []
    monkeypatch.setitem(sys.modules, "knotgraph_sim", _fake_sim(success, calls))
    code, out, err = run(capsys, "demo", "--output", str(tmp_path), "--knot", "overhand")
    assert code == 0, err
    assert calls == [{"output_dir": str(tmp_path), "knot": "overhand"}]
    assert "running the simulated episode of 'overhand'" in out
    assert "  sim: action 1: reidemeister" in err and "  sim: action 2: node deletion" in err
    if success:
        assert "simulated episode succeeded: 2 actions" in out
    else:
        assert "simulated episode failed: failure mode C (budget spent) after 2 actions" in out
    assert f"wrote {tmp_path / 'episode.gif'}" in out
    # -q: no progress lines, the outcome still printed.
    code, out, err = run(capsys, "-q", "demo", "--output", str(tmp_path), "--knot", "overhand")
    assert code == 0 and "sim:" not in err and "simulated episode" in out


# -- knotgraph-sim: one style with knotgraph -----------------------------------------------------


def test_knotgraph_sim_without_the_sim_extra_is_one_line_with_the_install_hint() -> None:
    code = (
        "import sys; sys.modules['pybullet'] = None\n"
        "from knotgraph.cli import sim_main\n"
        "raise SystemExit(sim_main(['bench']))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=_env(), check=False
    )
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.splitlines() == [SIM_INSTALL_HINT]
    assert "pip install 'knotgraph[sim]'" in SIM_INSTALL_HINT


def test_knotgraph_sim_has_the_same_version_logging_and_exit_statuses(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    pytest.importorskip("pybullet")
    from knotgraph_sim import cli

    assert sim_main(["--version"]) == 0  # returned, as knotgraph's main returns it
    assert capsys.readouterr().out == f"knotgraph {knotgraph.__version__}\n"

    def broken(path: str) -> Any:
        raise RuntimeError("a bug")

    monkeypatch.setattr(cli, "read_episodes", broken)
    assert sim_main(["-v", "report", str(tmp_path)]) == 3
    err = capsys.readouterr().err
    assert err == "knotgraph-sim: internal error: RuntimeError: a bug\n"
    assert logging.getLogger("knotgraph_sim").handlers == []  # put back


def _sim(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    pytest.importorskip("pybullet")
    from knotgraph_sim import cli

    code = cli.main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def _shape(err: str, prog: str) -> str:
    """`err` with the program's name replaced, after checking that it is one line."""
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert err.startswith(f"{prog}: "), err
    return "PROG" + err[len(prog) :]


def test_both_command_lines_answer_alike(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    # --version: the same line, status 0, nothing on stderr.
    assert run(capsys, "--version") == _sim(capsys, "--version")
    # An unknown option: the same one-line usage error, status 2.
    code, out, err = run(capsys, "--no-such-option")
    sim_code, sim_out, sim_err = _sim(capsys, "--no-such-option")
    assert (code, out) == (sim_code, sim_out) == (2, "")
    assert _shape(err, "knotgraph") == _shape(sim_err, "knotgraph-sim")
    assert "usage error: No such option: --no-such-option" in err
    # A missing input file: one line 'PROG: error: PATH: No such file or directory', status 1.
    missing = tmp_path / "missing"
    code, out, err = run(capsys, "validate", str(missing / "episodes.jsonl"))
    sim_code, sim_out, sim_err = _sim(capsys, "report", str(missing))
    assert (code, out) == (sim_code, sim_out) == (1, "")
    assert _shape(err, "knotgraph") == _shape(sim_err, "knotgraph-sim")
    # A bad input file: one line 'PROG: error: PATH...', status 1, no traceback.
    (tmp_path / "episodes.jsonl").write_text("not json\n{}\n")
    (tmp_path / "bad.json").write_text("not json\n")
    code, out, err = run(capsys, "validate", str(tmp_path / "bad.json"))
    sim_code, sim_out, sim_err = _sim(capsys, "report", str(tmp_path))
    assert (code, out) == (sim_code, sim_out) == (1, "")
    assert _shape(err, "knotgraph").startswith("PROG: error: ")
    assert _shape(sim_err, "knotgraph-sim").startswith(f"PROG: error: {tmp_path}")
    assert "Traceback" not in err + sim_err


def test_knotgraph_sim_without_a_command_is_a_one_line_usage_error(
    capsys: pytest.CaptureFixture[str],
) -> None:
    for args in ([], ["-v"]):
        assert _sim(capsys, *args) == (2, "", "knotgraph-sim: usage error: Missing command.\n")


@pytest.fixture
def bench_calls(monkeypatch: pytest.MonkeyPatch) -> list[dict[str, Any]]:
    """What ``knotgraph-sim bench`` passes to :func:`knotgraph_sim.cli.bench` (nothing runs)."""
    pytest.importorskip("pybullet")
    from knotgraph_sim import cli

    calls: list[dict[str, Any]] = []

    def fake_bench(**kwargs: Any) -> list[dict[str, Any]]:
        calls.append(kwargs)
        os.makedirs(kwargs["output"], exist_ok=True)
        Path(kwargs["output"], "bench.md").write_text("| table |\n")
        return [{"row": 1}]

    monkeypatch.setattr(cli, "bench", fake_bench)
    return calls


def test_bench_tiers_are_comma_separated_or_repeated(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, bench_calls: list[dict[str, Any]]
) -> None:
    out = str(tmp_path / "b")
    assert _sim(capsys, "bench", "--output", out)[0] == 0
    assert _sim(capsys, "bench", "--tiers", "1,3", "--tiers", "2", "--output", out)[0] == 0
    assert _sim(capsys, "bench", "--tiers", "2", "--output", out)[0] == 0
    assert [c["tiers"] for c in bench_calls] == [(1, 2, 3), (1, 3, 2), (2,)]
    # The old argparse form never silently runs tier 1 alone: a one-line usage error.
    code, _, err = _sim(capsys, "bench", "--tiers", "1", "2", "3", "--output", out)
    assert code == 2 and "unexpected extra argument" in _shape(err, "knotgraph-sim"), err
    code, _, err = _sim(capsys, "bench", "--tiers", "1,x", "--output", out)
    assert code == 2 and "'--tiers'" in _shape(err, "knotgraph-sim"), err
    assert len(bench_calls) == 3


def test_bench_passes_every_option_on(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, bench_calls: list[dict[str, Any]]
) -> None:
    out = str(tmp_path / "b")
    args = ["--trials", "3", "--planner", "hulk", "--workers", "2", "--retries", "0"]
    args += ["--task-timeout", "5", "--budget", "4", "--first-seed", "100", "--output", out]
    code, stdout, _ = _sim(capsys, "bench", *args)
    assert code == 0 and stdout == "| table |\n\n"
    assert bench_calls[-1] == {
        "trials": 3,
        "tiers": (1, 2, 3),
        "planners": ("hulk",),
        "output": out,
        "progress": True,
        "budget": 4,
        "first_seed": 100,
        "executor": "local",
        "workers": 2,
        "address": None,
        "retries": 0,
        "task_timeout": 5.0,
    }
    assert _sim(capsys, "-q", "bench", "--output", out)[0] == 0
    assert bench_calls[-1]["progress"] is False and bench_calls[-1]["planners"] == (
        "iron-man",
        "hulk",
    )
    assert _sim(capsys, "bench", "--no-progress", "--output", out)[0] == 0
    assert bench_calls[-1]["progress"] is False


@pytest.mark.parametrize(
    ("option", "value", "reason"),
    [
        ("--workers", "0", "must be a whole number of at least 1, not '0'"),
        ("--retries", "-1", "must be a whole number of at least 0, not '-1'"),
        ("--task-timeout", "inf", "must be a positive number of seconds, not 'inf'"),
        ("--executor", "dask", "must be 'local' or 'ray', not 'dask'"),
    ],
)
def test_both_simulator_command_lines_check_executor_options_alike(
    capsys: pytest.CaptureFixture[str], option: str, value: str, reason: str
) -> None:
    code, _, err = _sim(capsys, "bench", option, value)
    assert code == 2 and _shape(err, "knotgraph-sim").endswith(f"'{option}': {reason}\n"), err
    from knotgraph_sim.learned.__main__ import main as learned_main

    with pytest.raises(SystemExit) as stop:  # argparse exits
        learned_main(["episodes", option, value])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and err.endswith(f"argument {option}: {reason}\n"), err


def test_executor_from_options_checks_each_value_as_its_option_does() -> None:
    pytest.importorskip("pybullet")
    from knotgraph.exceptions import InvalidActionError
    from knotgraph_sim._executors import LocalExecutor, executor_from_options

    runner = executor_from_options("local", workers="3", retries="0", timeout="2.5")
    assert isinstance(runner, LocalExecutor)
    assert (runner.workers, runner.retries, runner.timeout) == (3, 0, 2.5)
    with pytest.raises(InvalidActionError, match="--workers: must be a whole number of at least 1"):
        executor_from_options("local", workers=0)
    with pytest.raises(InvalidActionError, match="--executor: must be 'local' or 'ray'"):
        executor_from_options("dask")


def test_knotgraph_sim_without_typer_is_one_line_with_the_install_hint() -> None:
    pytest.importorskip("pybullet")
    code = (
        "import sys; sys.modules['typer'] = None\n"
        "from knotgraph.cli import sim_main\n"
        "raise SystemExit(sim_main(['bench']))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=_env(), check=False
    )
    lines = [x for x in done.stderr.splitlines() if not x.startswith("pybullet build time")]
    assert done.returncode == 2 and done.stdout == ""
    assert lines == [
        "knotgraph-sim: error: the command line needs the optional package 'typer'; "
        "install it with: pip install 'knotgraph[sim]'"
    ]
