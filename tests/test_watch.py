"""Watching a run: progress on a terminal's stderr only, videos of runs (``--record``, ``bench
--record-failures``) that change no outcome, tables that fit 80 columns."""

from __future__ import annotations

import csv
import json
import os
import pty
import subprocess
import sys
import threading

import numpy as np
import pytest
from rich.console import Console

from shycobra_cli import progress
from shycobra_cli.binding import plan_task
from shycobra_cli.cli.bench_tables import paired_tables, summary_table
from shycobra_cli.cli.simulate import timing_table
from shycobra_cli.execution.watching import spread
from shycobra_cli.resources import domain_file, problem_file
from shycobra_cli.task import load_task
from shycobra_cli.video import Caption, captioned
from shycobra_cli.worlds.kitchen.viewer import Pacer

Image = pytest.importorskip("PIL.Image")

RETRIEVE = ("simulate", str(domain_file("kitchen")), str(problem_file("kitchen", "retrieve")))
CHEAP = (*RETRIEVE, "--algorithm", "ss-replan", "--json")  # ~1 s of planning
TIMING = {"planning_time_s", "planning_breakdown_s", "execution_time_s"}


def _cli(*args, env=None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "shycobra_cli", *args],
        capture_output=True,
        text=True,
        check=False,
        env=env,
    )


def _cli_with_terminal_stderr(*args) -> tuple[int, str, str]:
    """Run the CLI with stdout a pipe and stderr a pseudo-terminal; (exit, stdout, stderr)."""
    master, slave = pty.openpty()
    proc = subprocess.Popen(
        [sys.executable, "-m", "shycobra_cli", *args],
        stdout=subprocess.PIPE,
        stderr=slave,
        stdin=subprocess.DEVNULL,
    )
    os.close(slave)
    chunks: list[bytes] = []

    def drain() -> None:  # the terminal must be read, or a full buffer blocks the child
        while True:
            try:
                data = os.read(master, 65536)
            except OSError:
                return
            if not data:
                return
            chunks.append(data)

    reader = threading.Thread(target=drain)
    reader.start()
    out = proc.stdout.read().decode()
    proc.wait()
    reader.join(timeout=10)
    os.close(master)
    return proc.returncode, out, b"".join(chunks).decode(errors="replace")


def _decided(report: dict) -> dict:
    """A simulate report without its timing."""
    out = {k: v for k, v in report.items() if k not in TIMING}
    out["plans"] = [{k: v for k, v in p.items() if k != "planning_time_s"} for p in out["plans"]]
    return out


@pytest.fixture(scope="module")
def unrecorded(tmp_path_factory):
    """The cheap run unrecorded, and a picture of the scene it ends in."""
    end = tmp_path_factory.mktemp("unrecorded") / "end.png"
    done = _cli(*CHEAP, "--snapshot", str(end))
    assert done.returncode == 0, done.stderr
    done.end = end.read_bytes()
    return done


# ------------------------------------------------------------ progress
def test_progress_goes_to_stderr_only_when_it_is_a_terminal(unrecorded):
    assert unrecorded.stderr == ""  # piped: no progress at all
    code, out, err = _cli_with_terminal_stderr(*CHEAP)
    assert code == 0
    assert "· total" in err and "\x1b[" in err  # the live line, drawn on the terminal
    assert _decided(json.loads(out)) == _decided(json.loads(unrecorded.stdout))


def test_planning_reports_its_stages_iterations_and_decoding_sweeps():
    class Collect(progress.Reporter):
        def __init__(self):
            self.seen = []

        def stage(self, name, detail=""):
            self.seen.append(name)

        def iteration(self, k, total, best_log_weight):
            self.seen.append(("iteration", k, total, np.isfinite(best_log_weight)))

        def decode_sweep(self, refine, total):
            self.seen.append(("sweep", refine))

    task = load_task(domain_file("planar"), problem_file("planar", "pick-place"))
    with progress.reporting(Collect()) as collect:
        plan_task(task, seed=0)
    seen = collect.seen
    assert seen[:3] == ["fast_downward", "compile", "generators"]
    iterations = [e for e in seen if e[0] == "iteration"]
    assert iterations[0] == ("iteration", 1, 10, True)
    assert [e[1] for e in iterations] == list(range(1, len(iterations) + 1))
    # the final decoding's sweeps come after the last iteration
    last = max(k for k, e in enumerate(seen) if e[0] == "iteration")
    assert ("sweep", True) in seen[last:] and ("sweep", True) not in seen[:last]
    assert progress.current() is not collect  # the default reporter is back: a no-op


def test_timing_and_bench_tables_fit_80_columns():
    stages = ["projection", "fast_downward", "compile", "generators", "warm_start", "pmpnbp"]
    timing = dict.fromkeys([*stages, "decode", "validation"], 12.345)
    console = Console(width=80, record=True, file=open(os.devnull, "w"))  # noqa: SIM115
    console.print(timing_table(timing, sum(timing.values())))
    row = {"task": "serve-meal", "algorithm": "ss-replan", "pose_noise": 0.005}
    row |= {"joint_noise": 0.001, "ray_ratio": 3.0, "subsamples": 100}
    row |= {"successes": 10, "runs": 12, "planning_time_mean_s": 1291.5}
    row |= {"planning_time_se_s": 195.9, "errors_mean": 10.5, "errors_se": 11.0, "cascades": 3}
    console.print(summary_table([row], "bench"))
    pair = {"task": "serve-meal", "algorithm": "shycobra", "against": "ss-replan"}
    pair |= {"pose_noise": 0.005, "joint_noise": 0.001, "ray_ratio": 3.0, "subsamples": 100}
    pair |= {"errors_diff_mean": -12.333, "errors_diff_se": 11.04, "fewer_errors": 10}
    pair |= {"more_errors": 12, "sign_test_p": 0.0215, "successes": 11, "against_successes": 12}
    for table in paired_tables([pair]):
        console.print(table)
    text = console.export_text()
    assert "…" not in text and max(len(line) for line in text.splitlines()) <= 80
    words = ("1291.5 ± 195.9", "10.50 ± 11.00", "serve-meal", "planning (s)", "-12.33 ± 11.04")
    for word in (*timing, *words, "shycobra − ss-replan", "10/12", "11/12"):
        assert word in text


# ------------------------------------------------------------ videos
def test_frames_are_spread_along_a_motion_ending_at_its_last_state():
    assert spread(24, 4) == {5, 11, 17, 23}
    assert spread(3, 4) == {0, 1, 2} and spread(10, 0) == frozenset()
    assert len(spread(120, 7)) == 7 and max(spread(120, 7)) == 119


def test_a_caption_is_drawn_in_the_outcomes_colour():
    frame = np.full((120, 160, 3), 200, np.uint8)
    ok = captioned(frame, Caption("step 1 (pick pear)", "ok: holding pear", "ok", "replans 0"))
    error = captioned(frame, Caption("step 1 (pick pear)", "error: missed", "error", "replans 0"))
    assert ok.shape == frame.shape and np.all(ok[:80] == 200)  # the scene above is untouched
    assert not np.array_equal(ok[80:], frame[80:])
    reds = lambda im: np.sum((im[:, :, 0] > 200) & (im[:, :, 1] < 120))  # noqa: E731
    assert reds(error) > 10 and reds(ok) == 0


class _Clock:
    """A wall clock that moves when it is slept on, and by ``work`` a look (drawing)."""

    def __init__(self, work: float = 0.0) -> None:
        self.t, self.work, self.slept = 100.0, work, []

    def now(self) -> float:
        self.t += self.work
        return self.t

    def sleep(self, seconds: float) -> None:
        self.slept.append(seconds)
        self.t += seconds


def test_a_paced_clock_follows_speed():
    clock = _Clock()
    pacer = Pacer(4.0, clock.now, clock.sleep)
    for _ in range(10):
        pacer.advance(0.04)  # 0.4 s of simulated time at 4x: 0.1 s of wall time
    assert sum(clock.slept) == pytest.approx(0.1)
    assert clock.t == pytest.approx(100.1)


def test_a_pacer_behind_its_clock_does_not_race_to_catch_up():
    clock = _Clock(work=0.1)  # each look at the clock finds 0.1 s more spent drawing
    pacer = Pacer(1.0, clock.now, clock.sleep)
    for _ in range(10):
        pacer.advance(0.01)  # drawing takes 10x the simulated time
    assert clock.slept == []  # never sleeps, and restarts instead of accumulating the lag
    assert pacer.clock < 0.05  # 0.1 s of simulated time advanced, restarted on the way


def test_a_recorded_run_is_the_gif_configured_with_the_outcome_of_the_unrecorded_one(
    unrecorded, tmp_path
):
    gif, end = tmp_path / "run.gif", tmp_path / "end.png"
    video = ("--record", str(gif), "--record-size", "160x120", "--record-fps", "5")
    video += ("--record-frames", "3")
    done = _cli(*CHEAP, *video, "--snapshot", str(end))
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert _decided(report) == _decided(json.loads(unrecorded.stdout))
    assert end.read_bytes() == unrecorded.end  # every body where the unrecorded run left it
    # frames: one a plan; per step its motions' and physics phases' frames, and its end; the
    # end of the run. In retrieve: opening a drawer is one motion and two phases (the
    # approach into the handle, the fingers closing on the bar), inspecting none, a pick
    # from the drawer a motion and three phases (the approach driven in, the fingers
    # closing, the lift)
    shape = {"open-drawer": (1, 2), "inspect": (0, 0), "pick-from-drawer": (1, 3)}
    per_step = [shape[s["action"]] for s in report["steps"]]
    expected = len(report["plans"]) + 1 + sum(3 * m + 3 * c + 1 for m, c in per_step)
    with Image.open(gif) as image:
        assert image.size == (160, 120)
        frames, durations = [], []
        for k in range(image.n_frames):
            image.seek(k)
            frames.append(np.asarray(image.convert("RGB"))[:90])  # the scene, not the caption
            durations.append(image.info["duration"])
    assert len(frames) == expected
    assert durations[0] == 800 and durations[1] == 200 and durations[-1] == 1600
    distinct = {f.tobytes() for f in frames}
    assert len(distinct) >= expected // 2  # the arm moves: the scenes differ
    assert not np.array_equal(frames[0], frames[-1])


def test_an_mp4_is_written_when_the_video_extra_is_there(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    imageio = pytest.importorskip("imageio.v2")
    mp4 = tmp_path / "run.mp4"
    done = _cli(*CHEAP, "--record", str(mp4), "--record-size", "96x64", "--record-fps", "5")
    assert done.returncode == 0, done.stderr
    reader = imageio.get_reader(mp4)
    first = reader.get_data(0)
    assert first.shape == (64, 96, 3) and reader.count_frames() > 10


def test_recording_without_its_libraries_or_suffix_fails_before_the_run(tmp_path):
    hidden = tmp_path / "hidden"
    (hidden / "imageio_ffmpeg").mkdir(parents=True)
    (hidden / "imageio_ffmpeg" / "__init__.py").write_text("raise ImportError('hidden')\n")
    path = os.pathsep.join(p for p in (str(hidden), os.environ.get("PYTHONPATH")) if p)
    env = {**os.environ, "PYTHONPATH": path}
    for video, says in (("run.mp4", "shycobra[video]"), ("run.avi", ".gif or an .mp4")):
        done = _cli(*RETRIEVE, "--record", str(tmp_path / video), env=env)
        assert done.returncode == 2, done.stderr
        assert says in done.stderr and len(done.stderr.strip().splitlines()) == 1
        assert done.stdout == ""  # nothing ran: no plan was printed
        assert not (tmp_path / video).exists()


def test_bench_records_the_runs_that_fail_and_resumes_an_older_csv(tmp_path):
    out, videos = tmp_path / "r.csv", tmp_path / "videos"
    args = ("bench", "--tasks", "retrieve", "--problems", "1", "--algorithms", "ss-replan")
    # one step allowed: the run fails on its step budget, so it is recorded
    done = _cli(
        *args, "--max-steps", "1", "--record-failures", str(videos), "--record-size", "96x72",
        "--out", str(out),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    with out.open(newline="") as handle:
        (row,) = list(csv.DictReader(handle))
    assert row["success"] == "False" and row["steps"] == "1"
    noise = f"pose{float(row['pose_noise']):g}-joint{float(row['joint_noise']):g}"
    name = f"retrieve-1-seed{row['seed']}-ss-replan-{noise}-ray1-j{row['subsamples']}.gif"
    assert row["recording"] == str(videos.resolve() / name)
    with Image.open(row["recording"]) as image:
        assert image.size == (96, 72) and image.n_frames > 3
    # a CSV from before the recording and provenance columns: --resume keeps its row, runs
    # nothing
    old = tmp_path / "old.csv"
    later = ("recording", "commit", "command")
    with out.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    with old.open("w", newline="") as handle:
        columns = [c for c in rows[0] if c not in later]
        writer = csv.DictWriter(handle, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    again = _cli(*args, "--max-steps", "1", "--resume", "--out", str(old))
    assert again.returncode == 0, again.stderr
    assert "1 of 1 runs kept" in again.stderr
    with old.open(newline="") as handle:
        (kept,) = list(csv.DictReader(handle))
    assert kept["recording"] == "" and kept["wall_time_s"] == row["wall_time_s"]
