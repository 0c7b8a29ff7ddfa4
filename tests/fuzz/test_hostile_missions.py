"""Hostile mission files: every file of tests/data/hostile_missions/ (bad types, missing
and unknown keys, huge numbers, NaN/inf, bad betas, deep nesting, YAML bombs, unknown
aliases, binary garbage, non-UTF-8, tabs, duplicate keys, path tricks in names...) and
a few things that are not files at all are rejected by ``cooplift check`` with exit
code 2 and exactly one printable line on stderr naming the file and the key path (or
the YAML line), without a traceback and without blowing memory.

Most cases run in-process through ``gcs.app.cli.main`` (fast); a handful run the real
program in a subprocess. ``make_corpus.py`` in the corpus folder rebuilds the files.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tracemalloc
from pathlib import Path

import pytest

from gcs.app.cli import main

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "data" / "hostile_missions"
BASE = (ROOT / "mission_configs" / "paper-circle.yaml").read_text()
# a quoted hostile key is capped at 1000 characters (gcs.mission.yaml_io)
MAX_LINE_CHARS = 1200
# the YAML bombs and huge inputs: Python-heap peak while one is rejected
MAX_PEAK_BYTES = 64 * 2**20


def _expected() -> dict[str, str]:
    rows = (CORPUS / "expected.tsv").read_text().splitlines()
    return dict(row.split("\t", 1) for row in rows if row and not row.startswith("#"))


EXPECTED = _expected()


def _assert_one_clean_line(err: str, path: Path, expected: str) -> None:
    assert err.endswith("\n") and err.count("\n") == 1, repr(err[:500])
    line = err[:-1]
    assert line.startswith("cooplift: "), line
    assert str(path) in line, line
    assert expected in line, line
    assert "Traceback" not in line
    assert len(line) <= MAX_LINE_CHARS, len(line)
    # printable: no terminal escapes or other control characters from the file
    assert all(ch.isprintable() for ch in line), repr(line)


def _check(path: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(["check", str(path)])
    out, err = capsys.readouterr()
    return code, out, err


def test_corpus_is_complete() -> None:
    files = {p.name for p in CORPUS.glob("*.yaml")}
    assert len(files) >= 50
    assert files == set(EXPECTED), files ^ set(EXPECTED)


@pytest.mark.timeout(30)
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_hostile_mission_is_rejected_in_one_line(name: str,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    path = CORPUS / name
    code, out, err = _check(path, capsys)
    assert code == 2, (code, out, err)
    assert out == ""
    _assert_one_clean_line(err, path, EXPECTED[name])


# (the deep-nesting cases end in RecursionError, which tracemalloc makes 20x slower:
# their bound is the interpreter's recursion limit)
BOMBS = sorted(n for n in EXPECTED if n.startswith("yaml-") and any(
    word in n for word in ("laughs", "huge", "many", "long")))


@pytest.mark.timeout(60)
@pytest.mark.parametrize("name", BOMBS)
def test_bombs_do_not_blow_memory(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    main(["check", str(CORPUS / "empty.yaml")])  # imports done before measuring
    capsys.readouterr()
    tracemalloc.start()
    try:
        code, _, err = _check(CORPUS / name, capsys)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert code == 2, err
    assert peak < MAX_PEAK_BYTES, f"{name}: peak {peak / 2**20:.0f} MiB"


def test_not_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cases = {"missing": (tmp_path / "nope.yaml", "cannot read"),
             "directory": (tmp_path / "dir.yaml", "not a file"),
             "fifo": (tmp_path / "fifo.yaml", "not a file"),
             "device": (tmp_path / "zero.yaml", "not a file"),
             "dangling-link": (tmp_path / "dangling.yaml", "cannot read")}
    cases["directory"][0].mkdir()
    os.mkfifo(cases["fifo"][0])  # reading it would block forever
    cases["device"][0].symlink_to("/dev/zero")  # reading it would never end
    cases["dangling-link"][0].symlink_to(tmp_path / "gone.yaml")
    for what, (path, expected) in cases.items():
        code, out, err = _check(path, capsys)
        assert code == 2, (what, err)
        _assert_one_clean_line(err, path, expected)


def test_oversized_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "big.yaml"
    path.write_text(BASE + "#" * 2_000_000 + "\n")
    code, _, err = _check(path, capsys)
    assert code == 2
    _assert_one_clean_line(err, path, "file too large")


def test_hostile_profile_file_is_named(tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    # a mission's own profiles/ folder is read: a bomb there is named by its own path
    (tmp_path / "profiles" / "airframes").mkdir(parents=True)
    (tmp_path / "profiles" / "loads").mkdir()
    bomb = tmp_path / "profiles" / "loads" / "point-mass-500g.yaml"
    bomb.write_text("a: &a [1, 1, 1, 1, 1, 1, 1, 1]\nb: [*a, *a, *a, *a, *a, *a]\n")
    (tmp_path / "profiles" / "airframes" / "x500.yaml").write_text(
        (ROOT / "mission_configs" / "profiles" / "airframes" / "x500.yaml").read_text())
    mission = tmp_path / "mission.yaml"
    mission.write_text(BASE)
    code, _, err = _check(mission, capsys)
    assert code == 2
    _assert_one_clean_line(err, bomb, "aliases")


def test_valid_mission_still_passes(capsys: pytest.CaptureFixture[str]) -> None:
    # the corpus is built from this file: the rejections are the edits, not the base
    code, out, err = _check(ROOT / "mission_configs" / "paper-circle.yaml", capsys)
    assert code == 0 and err == "" and "feasible" in out


SUBPROCESS_CASES = ["yaml-billion-laughs.yaml", "binary-garbage.yaml",
                    "yaml-control-char-key.yaml"]


@pytest.mark.timeout(120)
def test_real_program_rejects_in_one_line(tmp_path: Path) -> None:
    paths = [CORPUS / name for name in SUBPROCESS_CASES] + [tmp_path / "missing.yaml"]
    expected = [EXPECTED[name] for name in SUBPROCESS_CASES] + ["cannot read"]
    for path, substring in zip(paths, expected, strict=True):
        proc = subprocess.run([sys.executable, "-m", "gcs", "check", str(path)], cwd=ROOT,
                              capture_output=True, text=True, timeout=60,
                              errors="backslashreplace")
        assert proc.returncode == 2, (path, proc.stderr)
        assert proc.stdout == ""
        _assert_one_clean_line(proc.stderr, path, substring)
