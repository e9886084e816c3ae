"""A bench never overwrites a user's file, and Ctrl-C keeps what it measured: the first says
the runs in flight are finishing, the second abandons them; every finished row is kept and
--resume completes the bench."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from shycobra_cli.bench.interrupt import Interruption
from shycobra_cli.bench.runs import COLUMNS
from shycobra_cli.bench.summary import SUMMARY_COLUMNS

BENCH = ("bench", "--tasks", "retrieve", "--algorithms", "ss-replan")
# refused by its memory budget, checked after the files (SS-Replan* does not sample M)
REFUSED_BY_MEMORY = ("--algorithms", "shycobra", "--samples", "50000000", "--max-memory", "1G")


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "shycobra_cli", *args],
        capture_output=True,
        text=True,
        check=False,
        cwd=cwd,
    )


def _rows(path: Path) -> list[dict]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


NOT_BENCH = {
    "another program's CSV": b"name,score\nann,3\nbob,5\n",
    "text": b"remember to buy pears\n",
    "binary": bytes(range(256)) * 4,
    "a bench CSV with a column of its own": (",".join([*COLUMNS, "note"]) + "\n").encode(),
    "a bench CSV without its seed": (",".join(c for c in COLUMNS if c != "seed") + "\n").encode(),
    "a column twice": (",".join([*COLUMNS, "task"]) + "\n").encode(),
}


@pytest.mark.parametrize("content", NOT_BENCH.values(), ids=NOT_BENCH.keys())
@pytest.mark.parametrize("resume", [False, True], ids=["out", "resume"])
def test_a_file_that_is_not_a_bench_csv_is_refused_and_left_unchanged(tmp_path, content, resume):
    out = tmp_path / "mine.csv"
    out.write_bytes(content)
    done = _cli(*BENCH, "--out", str(out), *(["--resume"] if resume else []), cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    err = done.stderr.strip()
    assert "\n" not in err and "Traceback" not in err
    assert err.startswith(f"shycobra bench: error: {out}: not a bench CSV (")
    assert err.endswith("left unchanged — give --out a new file or a bench's own CSV")
    assert out.read_bytes() == content
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.csv"]  # nothing else written


def test_the_summary_beside_it_is_not_overwritten_either(tmp_path):
    out, summary = tmp_path / "r.csv", tmp_path / "r.summary.csv"
    summary.write_text("my,own,table\n1,2,3\n")
    done = _cli(*BENCH, "--out", str(out), cwd=tmp_path)
    assert done.returncode == 2 and f"{summary}: not a bench summary (" in done.stderr
    assert summary.read_text() == "my,own,table\n1,2,3\n" and not out.exists()


def test_a_bench_csv_an_empty_file_or_an_older_bench_csv_may_be_written_over(tmp_path):
    # each gets past the file checks to the memory check (which refuses without writing)
    older = [c for c in COLUMNS if c not in ("recording", "weights")]
    summary_older = [c for c in SUMMARY_COLUMNS if c != "weights"]
    for name, text, beside in (
        ("bench.csv", ",".join(COLUMNS) + "\n", ",".join(SUMMARY_COLUMNS) + "\n"),
        ("empty.csv", "", ""),
        ("older.csv", ",".join(older) + "\n", ",".join(summary_older) + "\n"),
    ):
        out = tmp_path / name
        out.write_text(text)
        out.with_name(out.stem + ".summary.csv").write_text(beside)
        args = ("bench", "--tasks", "retrieve", "--problems", "1", "--out", str(out))
        done = _cli(*args, "--resume", *REFUSED_BY_MEMORY, cwd=tmp_path)
        assert done.returncode == 2 and "error: memory: " in done.stderr, (name, done.stderr)


# ------------------------------------------------------------ Ctrl-C
def _workers(bench: int) -> set[int]:
    """The bench's run processes (python -m shycobra_cli.bench.worker) alive now."""
    found = set()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == bench and b"shycobra_cli.bench.worker" in cmdline and " Z " not in stat:
            found.add(int(entry.name))
    return found


def _is_worker(pid: int) -> bool:
    try:
        stat, cmdline = Path(f"/proc/{pid}/stat").read_text(), Path(f"/proc/{pid}/cmdline")
        return b"shycobra_cli.bench.worker" in cmdline.read_bytes() and " Z " not in stat
    except OSError:
        return False


def _wait_for(condition, what: str, tries: int = 6000) -> None:
    """Poll ``condition`` (a hang guard of ~10 minutes, not a timing assertion)."""
    for _ in range(tries):
        if condition():
            return
        time.sleep(0.1)
    raise AssertionError(f"gave up waiting for {what}")


@pytest.fixture
def bench_process(tmp_path):
    """Start a bench (``start(*args)``); it and its runs are stopped whatever the test does."""
    started: list[subprocess.Popen] = []

    def start(*args: str) -> subprocess.Popen:
        proc = subprocess.Popen(
            [sys.executable, "-m", "shycobra_cli", *args],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            cwd=tmp_path,
        )
        started.append(proc)
        return proc

    yield start
    for proc in started:
        for pid in _workers(proc.pid):
            os.killpg(pid, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()
        proc.communicate()


skip_without_proc = pytest.mark.skipif(
    not Path("/proc/self/stat").exists(), reason="finds the runs' processes in /proc"
)


@skip_without_proc
def test_a_first_ctrl_c_lets_the_run_in_flight_finish_and_resume_completes(tmp_path, bench_process):
    out = tmp_path / "r.csv"
    proc = bench_process(*BENCH, "--problems", "2", "--jobs", "1", "--out", str(out))
    _wait_for(lambda: _workers(proc.pid), "the first run to start")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate()
    assert proc.returncode == 130, err
    lines = err.strip().splitlines()
    assert (
        "shycobra bench: interrupted: the 1 run in flight is finishing and no more start, "
        "their rows kept (Ctrl-C again abandons it)"
    ) in lines
    # the run in flight when the signal is handled finished, and none started after it: the
    # first, or the second on a machine slow enough that the first ended before the handler
    kept = _rows(out)
    assert [r["problem"] for r in kept] in (["1"], ["1", "2"]) and all(r["reason"] for r in kept)
    assert lines[-1] == (
        f"shycobra bench: error: interrupted: {len(kept)} of the 2 runs to do finished; every "
        f"finished row is in {out} (--resume runs the rest)"
    )
    done = _cli(
        *BENCH, "--problems", "2", "--jobs", "1", "--out", str(out), "--resume", cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    assert f"{len(kept)} of 2 runs kept" in done.stderr
    rows = _rows(out)
    assert [r["problem"] for r in rows] == ["1", "2"] and rows[: len(kept)] == kept  # as it was


@skip_without_proc
def test_a_second_ctrl_c_abandons_the_runs_in_flight_and_keeps_every_finished_row(
    tmp_path, bench_process
):
    out = tmp_path / "r.csv"
    args = ("bench", "--tasks", "retrieve", "--problems", "1", "--jobs", "1", "--out", str(out))
    proc = bench_process(*args, "--algorithms", "ss-replan,shycobra")
    _wait_for(lambda: out.exists() and len(_rows(out)) == 1, "the first run's row")
    _wait_for(lambda: _workers(proc.pid), "the second run to start")
    (second,) = _workers(proc.pid)
    proc.send_signal(signal.SIGINT)
    first = proc.stderr.readline().strip()
    assert first == (
        "shycobra bench: interrupted: the 1 run in flight is finishing and no more start, "
        "their rows kept (Ctrl-C again abandons it)"
    )
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate()
    assert proc.returncode == 130, err
    lines = err.strip().splitlines()
    assert lines[0] == (
        "shycobra bench: abandoning the 1 run in flight: their rows are not written, the "
        "finished ones are kept (--resume runs the rest)"
    )
    assert lines[-1].startswith("shycobra bench: error: interrupted: 1 of the 2 runs to do")
    (row,) = _rows(out)
    assert row["algorithm"] == "ss-replan" and row["reason"]  # the finished row, whole
    assert not _is_worker(second)  # killed, not left running


def test_a_second_ctrl_c_inside_the_first_ones_line_is_said_after_it_once():
    # the second SIGINT's handler can run inside the first's print (a loaded machine), and a
    # console print writes its buffer before it empties it (rich's does): printing from the
    # inner handler wrote the first line twice. Each line is said once, in order
    written: list[str] = []
    buffer: list[str] = []

    def say(line: str) -> None:  # a print as rich's Console makes one
        buffer.append(line)
        written.extend(buffer)
        if len(written) == 1:
            interruption.press()  # the second Ctrl-C, between the write and the emptying
        buffer.clear()

    interruption = Interruption(say)
    assert interruption.admit()
    interruption.press()
    kinds = [line.split(": ")[1] for line in written]
    assert kinds == ["interrupted", "abandoning the 1 run in flight"]


def test_no_run_starts_after_a_ctrl_c_and_one_starting_after_the_second_is_killed():
    interruption = Interruption(lambda line: None)
    assert interruption.admit()  # in flight
    interruption.press()
    assert not interruption.admit()  # no more start
    interruption.press()  # the one in flight had not started its process yet
    proc = subprocess.Popen(["sleep", "60"], start_new_session=True)
    interruption.started(proc)
    assert proc.wait() == -signal.SIGKILL
    assert interruption.finished(proc) is False  # abandoned: no row
