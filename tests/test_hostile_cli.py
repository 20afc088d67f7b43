"""Hostile files and arguments for the ``knotgraph`` command line (issue #19, item 6).

Reproducers first, then a bounded hypothesis fuzz over ``validate``, ``plan``, ``solve``,
``draw`` and ``catalog`` run in-process in a fresh temporary directory, asserting: the exit
status is one of the documented 0, 1, 2 (3, an internal error, is a bug); nothing says
"Traceback"; every error is one line on stderr starting ``knotgraph:``; and no file appears in
the directory other than the output path that was given.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import json
import math
import os
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

import knotgraph._cli_app as cli_app
from knotgraph import from_pass_sequences, to_json
from knotgraph.cli import main

OVERHAND = {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
VALID = to_json(from_pass_sequences(OVERHAND))
PLACED = to_json(
    from_pass_sequences(
        {"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]},
        end_positions={"a": ((0.0, 0.0), (0.2, 0.0)), "b": ((0.0, 0.1), (0.2, 0.1))},
        bounds=(-0.05, -0.05, 0.25, 0.15),
    )
)
DOCUMENTED_EXITS = {0, 1, 2}
SRC = Path(__file__).resolve().parents[1] / "src"


@contextlib.contextmanager
def _stdin(data: bytes) -> Iterator[None]:
    saved = sys.stdin
    sys.stdin = io.TextIOWrapper(io.BytesIO(data), encoding="utf-8")
    try:
        yield
    finally:
        sys.stdin = saved


def run_cli(args: list[str], stdin: bytes = b"") -> tuple[int, str, str]:
    """Run ``knotgraph ARGS`` in-process; return (status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), _stdin(stdin):
        code = main(args)
    return code, out.getvalue(), err.getvalue()


def assert_one_line(code: int, err: str, expected: int, *needles: str) -> None:
    assert code == expected, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("knotgraph: "), err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in lines[0], lines[0]


# -- reproducers -------------------------------------------------------------------------------

NOT_UTF8 = {
    "binary": bytes(range(256)),
    "latin-1": '{"cables": [{"name": "café", "passes": []}]}'.encode("latin-1"),
    "utf-16": VALID.encode("utf-16"),
}


@pytest.mark.parametrize("kind", sorted(NOT_UTF8))
def test_non_utf8_files_are_one_line_errors(tmp_path: Path, kind: str) -> None:
    path = tmp_path / "bad.json"
    path.write_bytes(NOT_UTF8[kind])
    for command in ("validate", "plan", "solve"):
        code, out, err = run_cli([command, str(path)])
        assert_one_line(code, err, 1, "bad.json", "not UTF-8")
        assert out == ""
    code, _, err = run_cli(["validate", "-"], stdin=NOT_UTF8[kind])
    assert_one_line(code, err, 1, "<stdin>", "not UTF-8")


def test_input_size_is_capped(tmp_path: Path) -> None:
    path = tmp_path / "big.json"
    path.write_bytes(b" " * (cli_app.MAX_INPUT_BYTES + 1))
    code, _, err = run_cli(["validate", str(path)])
    assert_one_line(code, err, 1, "big.json", "larger than the limit")
    padded = tmp_path / "padded.json"
    padded.write_text(VALID + " " * (cli_app.MAX_INPUT_BYTES - len(VALID)))
    assert run_cli(["validate", str(padded)])[0] == 0


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_dev_zero_is_a_one_line_error() -> None:
    code, _, err = run_cli(["validate", "/dev/zero"])
    assert_one_line(code, err, 1, "/dev/zero", "not a regular file but a character device")


def _subprocess_cli(args: list[str], **kwargs: Any) -> subprocess.CompletedProcess[str]:
    """``python -m knotgraph ARGS`` in a child process, killed after 60 s (a hang fails)."""
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]),
    }
    kwargs.setdefault("stdin", subprocess.DEVNULL)
    return subprocess.run(
        [sys.executable, "-m", "knotgraph", *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
        env=env,
        **kwargs,
    )


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
@pytest.mark.parametrize("command", ["validate", "plan"])
def test_fifo_without_a_writer_is_refused_before_it_is_opened(tmp_path: Path, command: str) -> None:
    """Opening a FIFO that no process writes blocks for ever; it is refused without opening."""
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    done = _subprocess_cli([command, str(fifo)])
    assert_one_line(done.returncode, done.stderr, 1, "pipe.json", "FIFO", "'-'")


def test_directory_and_socket_are_one_line_errors(tmp_path: Path) -> None:
    code, _, err = run_cli(["validate", str(tmp_path)])
    assert_one_line(code, err, 1, str(tmp_path), "not a regular file but a directory")
    if not hasattr(__import__("socket"), "AF_UNIX"):
        return
    import socket

    with socket.socket(socket.AF_UNIX) as server:
        server.bind(str(tmp_path / "s.sock"))
        code, _, err = run_cli(["validate", str(tmp_path / "s.sock")])
    assert_one_line(code, err, 1, "s.sock", "not a regular file but a socket")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_knotgraph_sim_report_refuses_a_fifo_results_file(tmp_path: Path) -> None:
    """``knotgraph-sim report DIR`` reads DIR/episodes.jsonl: a FIFO there is refused unopened."""
    pytest.importorskip("pybullet")
    os.mkfifo(tmp_path / "episodes.jsonl")
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; from knotgraph.cli import sim_main; sys.exit(sim_main(sys.argv[1:]))",
            "report",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
        env={
            **os.environ,
            "PYTHONPATH": os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]),
        },
        stdin=subprocess.DEVNULL,
    )
    # (pybullet prints its build time on import, not knotgraph's to control)
    lines = [line for line in done.stderr.strip().splitlines() if "pybullet build" not in line]
    assert done.returncode == 1, done.stderr
    assert len(lines) == 1 and lines[0].startswith("knotgraph-sim: "), done.stderr
    assert "episodes.jsonl" in lines[0] and "FIFO" in lines[0], done.stderr


@pytest.mark.skipif(not Path("/dev/stdin").exists(), reason="needs /dev/stdin")
def test_dev_stdin_is_read_when_it_is_a_file_and_refused_when_a_pipe(tmp_path: Path) -> None:
    """``/dev/stdin`` follows to what standard input is: a redirected file is read; a pipe (as
    is process substitution ``<(cmd)``) is refused, and the same bytes piped to ``-`` are read."""
    source = tmp_path / "k.json"
    source.write_text(VALID)
    with source.open("rb") as redirected:
        done = _subprocess_cli(["validate", "/dev/stdin"], stdin=redirected)
    assert done.returncode == 0, done.stderr
    piped = _subprocess_cli(["validate", "/dev/stdin"], stdin=None, input=VALID)
    assert_one_line(piped.returncode, piped.stderr, 1, "/dev/stdin", "FIFO", "'-'")
    assert _subprocess_cli(["validate", "-"], stdin=None, input=VALID).returncode == 0


@pytest.mark.parametrize("dpi", ["100000", "0", "-5", "601"])
def test_dpi_is_capped(tmp_path: Path, dpi: str) -> None:
    source = tmp_path / "k.json"
    source.write_text(VALID)
    code, _, err = run_cli(["draw", str(source), "-o", str(tmp_path / "x.png"), "--dpi", dpi])
    assert_one_line(code, err, 2, "--dpi")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["k.json"]


def test_image_size_is_capped(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    source = tmp_path / "k.json"
    source.write_text(VALID)
    monkeypatch.setattr(cli_app, "MAX_PIXELS", 1000)
    code, _, err = run_cli(["draw", str(source), "-o", str(tmp_path / "x.png")])
    assert_one_line(code, err, 1, "megapixels", "--dpi")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["k.json"]


def test_output_without_a_suffix_is_written_where_it_says(tmp_path: Path) -> None:
    source = tmp_path / "k.json"
    source.write_text(VALID)
    code, out, _ = run_cli(["draw", str(source), "-o", str(tmp_path / "out")])
    assert code == 0
    assert out.strip() == f"wrote {tmp_path / 'out'}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["k.json", "out"]
    assert (tmp_path / "out").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_unreadable_file_is_a_one_line_input_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "locked.json"
    path.write_text(VALID)
    real_open = Path.open

    def refuse(self: Path, *args: Any, **kwargs: Any) -> Any:
        if self.name == "locked.json":
            raise PermissionError(13, "Permission denied", str(self))
        return real_open(self, *args, **kwargs)

    monkeypatch.setattr(Path, "open", refuse)
    code, _, err = run_cli(["validate", str(path)])
    assert_one_line(code, err, 1, "locked.json", "Permission denied")


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["no-such-command"], "no-such-command"),
        (["solve"], "Missing argument"),
        (["validate", "x.json", "--bogus"], "--bogus"),
        (["draw", "x.json"], "--output"),
        (["draw", "x.json", "-o", "y.png", "--dpi", "many"], "--dpi"),
        (["catalog", "show"], "Missing argument"),
    ],
)
def test_usage_errors_are_one_line(args: list[str], needle: str) -> None:
    code, _, err = run_cli(args)
    assert_one_line(code, err, 2, "usage error", needle)


def test_internal_errors_are_one_line_with_status_3(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "k.json"
    path.write_text(VALID)

    def broken(*args: object, **kwargs: object) -> object:
        raise RuntimeError("simulated bug\nover two lines")

    monkeypatch.setattr(cli_app, "classify", broken)
    code, _, err = run_cli(["validate", str(path)])
    assert_one_line(code, err, 3, "internal error", "RuntimeError", "simulated bug over two lines")


def test_real_process_prints_no_traceback(tmp_path: Path) -> None:
    """The reproducers through ``python -m knotgraph``: one line on stderr each, no traceback."""
    binary = tmp_path / "binary.json"
    binary.write_bytes(NOT_UTF8["binary"])
    source = tmp_path / "k.json"
    source.write_text(VALID)
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]),
    }
    cases = [
        (["validate", str(binary)], 1),
        (["validate", "/dev/zero"] if Path("/dev/zero").exists() else ["validate", "-"], 1),
        (["draw", str(source), "-o", str(tmp_path / "x.png"), "--dpi", "100000"], 2),
    ]
    for args, expected in cases:
        done = subprocess.run(
            [sys.executable, "-m", "knotgraph", *args],
            capture_output=True,
            text=True,
            check=False,
            timeout=120,
            env=env,
            stdin=subprocess.DEVNULL,
        )
        assert_one_line(done.returncode, done.stderr, expected)


# -- the fuzz ----------------------------------------------------------------------------------


def _document_texts() -> st.SearchStrategy[bytes]:
    valid = st.sampled_from([VALID, PLACED])
    cut = st.tuples(valid, st.integers(0, len(PLACED))).map(lambda t: t[0][: t[1]])
    spliced = st.tuples(
        valid,
        st.integers(0, len(PLACED)),
        st.sampled_from(
            ["NaN", "Infinity", "1e999", "-1", "true", '"', "\\", "\x00", "\ud800", "]]]", "{}"]
        ),
    ).map(lambda t: t[0][: t[1]] + t[2] + t[0][t[1] :])
    text = st.one_of(valid, cut, spliced, st.text(max_size=40))
    encoded = st.tuples(
        text, st.sampled_from(["utf-8", "utf-16", "utf-32", "latin-1", "utf-8-sig"])
    )
    as_bytes = encoded.map(
        lambda t: t[0].encode(t[1], "surrogatepass" if t[1] == "utf-8" else "replace")
    )
    deep = st.integers(1, 100_000).map(lambda n: ('{"cables": ' + "[" * n + "]" * n + "}").encode())
    json_values = st.sampled_from(
        [
            [],
            {},
            None,
            3,
            "x",
            {"cables": []},
            {"cables": [{"name": "a", "passes": [["x", 0.9], ["x", True]]}]},
            {
                "cables": [{"name": "a"}],
                "geometry": {"ends": [[[0, 0], [1e308, 0]]], "bounds": [0, 0, 1, 1]},
            },
            {
                "cables": [{"name": "a"}],
                "geometry": {"ends": [[[0, 0], [1, 0]]], "bounds": [0, 0, math.inf, 1]},
            },
        ]
    ).map(lambda v: json.dumps(v, allow_nan=True).encode())
    return st.one_of(as_bytes, st.binary(max_size=64), deep, json_values)


_WORDS = [
    "--json",
    "--hulk",
    "--no-hulk",
    "--reidemeister-done",
    "--labels",
    "--move",
    "--dpi",
    "--variant",
    "loose",
    "dense",
    "-o",
    "--output",
    "--",
    "-",
    "",
    "0",
    "-1",
    "72",
    "700",
    "1e3",
    "nan",
    "é",
    "\x00x",
    "--help",
    "list",
    "show",
    "square_knot",
    "no_such_knot",
]
_OUTPUTS = ["out.png", "out", "o.svg", "o.pdf", "x.nope", "sub/none.png", ".", "in.json", "-"]


@st.composite
def _invocations(draw: st.DrawFn, commands: list[str]) -> tuple[list[str], str | None]:
    command = draw(st.sampled_from(commands))
    if command == "catalog":
        args = [
            "catalog",
            *draw(st.lists(st.sampled_from(_WORDS) | st.text(max_size=4), max_size=3)),
        ]
        return args, None
    source = draw(
        st.sampled_from(
            ["in.json", "in.json", "in.json", "-", "missing.json", ".", "/dev/null", "/dev/zero"]
        )
    )
    args = [command, source]
    output = None
    if command == "draw" and draw(st.integers(0, 9)) > 0:
        output = draw(st.sampled_from(_OUTPUTS))
        args += ["-o", output]
        if draw(st.booleans()):
            args += ["--dpi", draw(st.sampled_from(["20", "72", "0", "601", "100000", "x", "-3"]))]
    args += draw(st.lists(st.sampled_from(_WORDS), max_size=2 if command == "draw" else 3))
    return args, output


def _listing(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


def _check_invocation(args: list[str], output: str | None, content: bytes) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        (root / "sub").mkdir()
        (root / "in.json").write_bytes(content)
        before = _listing(root)
        cwd = os.getcwd()
        os.chdir(root)
        try:
            code, out, err = run_cli(args, stdin=content)
        finally:
            os.chdir(cwd)
        event(f"{args[0]}: exit {code}")
        assert code in DOCUMENTED_EXITS, (args, err)
        assert "Traceback" not in out + err
        if code != 0 and err.strip():
            lines = err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("knotgraph: "), (args, err)
        created = _listing(root) - before
        # the output path given is whatever follows -o / --output (even "--json")
        allowed = {b for a, b in itertools.pairwise(args) if a in ("-o", "--output")}
        assert created <= allowed, (args, created)
        if output is not None and code == 0 and "--help" not in args and output in created:
            assert out.strip().endswith(f"wrote {output}"), out


@settings(max_examples=400, deadline=None)
@given(_invocations(["validate", "plan", "solve", "catalog"]), _document_texts())
def test_fuzz_cli_commands(invocation: tuple[list[str], str | None], content: bytes) -> None:
    _check_invocation(*invocation, content)


@settings(max_examples=80, deadline=None)
@given(
    _invocations(["draw"]), st.sampled_from([VALID.encode(), PLACED.encode()]) | _document_texts()
)
def test_fuzz_cli_draw(invocation: tuple[list[str], str | None], content: bytes) -> None:
    _check_invocation(*invocation, content)
