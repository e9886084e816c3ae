"""Problems, the SS-Replan* baseline and ``shycobra bench``: real runs, each in its process."""

from __future__ import annotations

import csv
import re
import subprocess
import sys

import numpy as np
import pytest

from shycobra_cli.bench.problems import DRAWER_Y, generate_problem
from shycobra_cli.bench.runs import COLUMNS
from shycobra_cli.bench.summary import summarize
from shycobra_cli.binding import plan_task
from shycobra_cli.resources import domain_file, problem_file
from shycobra_cli.task import load_task

TIMING = {"planning_time_s", "execution_time_s", "wall_time_s"}


def _cli(*args, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "shycobra_cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        check=False,
    )


def _rows(path) -> list[dict]:
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def _decided(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]


@pytest.mark.parametrize("task", ["retrieve", "serve-meal"])
def test_generated_problem_is_reproducible_and_reads_back(tmp_path, task):
    a, b, c = (generate_problem(task, s) for s in (3, 3, 4))
    assert a.text == b.text and a.text != c.text
    path = tmp_path / "p.pddl"
    path.write_text(a.text)
    problem = load_task(domain_file("kitchen"), path).problem
    # the pear really is in the drawer the header names, inside it
    truth = re.search(r"\(object pear :at \(([^)]*)\)\)", a.text).group(1).split()
    assert abs(float(truth[1]) - DRAWER_Y[a.true_drawer]) <= 0.03 + 1e-9
    cat = problem.categoricals()[0]
    assert sorted(cat.probabilities) == [0.33, 0.33, 0.34]
    assert ("p-cup" in a.text) == (task == "serve-meal")


def test_generate_writes_the_file_and_refuses_an_unknown_task(tmp_path):
    done = _cli("generate", "--task", "wash", "--seed", "3", "--out", "w.pddl", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "w.pddl").read_text() == generate_problem("wash", 3).text
    bad = _cli("generate", "--task", "bake", cwd=tmp_path)
    assert bad.returncode == 2 and "bake" in bad.stderr and "Traceback" not in bad.stderr


def test_ss_replan_binds_and_validates_a_noise_free_task():
    task = load_task(domain_file("kitchen"), problem_file("kitchen", "wash"))
    plan = plan_task(task, seed=0, algorithm="ss-replan")
    assert plan.status == "solved", [f.label for f in plan.inference.violated]
    assert plan.validation.ok
    assert "sampling" in plan.timing and "pmpnbp" not in plan.timing


BENCH = ("bench", "--tasks", "retrieve", "--problems", "2", "--algorithms", "ss-replan")


@pytest.fixture(scope="module")
def bench_one_job(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "r.csv"
    done = _cli(*BENCH, "--jobs", "1", "--out", str(out))
    assert done.returncode == 0, done.stderr
    return out, done


def test_bench_writes_rows_and_a_summary_computed_from_them(bench_one_job):
    out, done = bench_one_job
    rows = _rows(out)
    assert len(rows) == 2 and tuple(rows[0]) == COLUMNS
    assert [r["problem"] for r in rows] == ["1", "2"]
    assert all(r["success"] == "True" for r in rows), rows
    summary = _rows(out.with_name("r.summary.csv"))
    assert len(summary) == 1 and summary[0]["runs"] == "2"
    times = np.array([float(r["planning_time_s"]) for r in rows])
    errors = np.array([float(r["errors"]) for r in rows])
    assert float(summary[0]["planning_time_mean_s"]) == pytest.approx(times.mean(), abs=1e-3)
    assert float(summary[0]["planning_time_std_s"]) == pytest.approx(times.std(ddof=1), abs=1e-3)
    assert float(summary[0]["errors_mean"]) == pytest.approx(errors.mean(), abs=1e-3)
    assert "retrieve" in done.stdout and "ss-replan" in done.stdout  # the rich table


def test_bench_jobs_two_gives_the_rows_of_jobs_one(bench_one_job, tmp_path):
    out, _ = bench_one_job
    done = _cli(*BENCH, "--jobs", "2", "--out", str(tmp_path / "r2.csv"))
    assert done.returncode == 0, done.stderr
    assert _decided(_rows(tmp_path / "r2.csv")) == _decided(_rows(out))


def test_bench_on_a_dask_cluster_gives_the_rows_of_a_local_run(bench_one_job, tmp_path):
    distributed = pytest.importorskip("distributed")
    out, _ = bench_one_job
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        done = _cli(
            *BENCH, "--scheduler", cluster.scheduler_address, "--out", str(tmp_path / "d.csv")
        )
    assert done.returncode == 0, done.stderr
    assert _decided(_rows(tmp_path / "d.csv")) == _decided(_rows(out))


def test_resume_keeps_the_rows_it_has_and_runs_the_rest(bench_one_job, tmp_path):
    out, _ = bench_one_job
    three = tmp_path / "r3.csv"
    # an earlier bench that stopped after problem 1 of retrieve: the same flags, one row
    three.write_text(
        out.read_text().splitlines()[0] + "\n" + out.read_text().splitlines()[1] + "\n"
    )
    args = ("bench", "--tasks", "retrieve", "--problems", "3", "--algorithms", "ss-replan")
    done = _cli(*args, "--resume", "--out", str(three))
    assert done.returncode == 0, done.stderr
    assert "1 of 3 runs kept" in done.stderr
    rows = _rows(three)
    assert [r["problem"] for r in rows] == ["1", "2", "3"]
    assert rows[0] == _rows(out)[0]  # kept as it was, timing included: not run again
    assert _decided(rows[1:2]) == _decided(_rows(out)[1:2])  # problem 2 run afresh, same row
    assert _rows(three.with_name("r3.summary.csv"))[0]["runs"] == "3"
    not_csv = tmp_path / "x.csv"
    not_csv.write_text("a,b\n1,2\n")
    bad = _cli(*args, "--resume", "--out", str(not_csv))
    assert bad.returncode == 2 and "not a bench CSV" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_sweep_runs_every_level_and_plots(tmp_path):
    pytest.importorskip("matplotlib")
    out, png = tmp_path / "s.csv", tmp_path / "s.png"
    done = _cli(
        "bench",
        "--tasks",
        "wash",
        "--problems",
        "1",
        "--algorithms",
        "ss-replan",
        "--sweep",
        "pose-noise=0,0.01",
        "--jobs",
        "2",
        "--out",
        str(out),
        "--plot",
        str(png),
    )
    assert done.returncode == 0, done.stderr
    rows = _rows(out)
    assert sorted(float(r["pose_noise"]) for r in rows) == [0.0, 0.01]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


@pytest.mark.parametrize(
    "args, message",
    [
        (("--sweep", "pose=1"), "--sweep"),
        (("--sweep", "joint-noise=-1"), "non-negative"),
        (("--algorithms", "rrt"), "rrt"),
        (("--plot", "x.png"), "--sweep"),
        (("--jobs", "0"), "--jobs"),
    ],
)
def test_bench_bad_flags_exit_two_with_one_line(tmp_path, args, message):
    done = _cli("bench", *args, cwd=tmp_path)
    assert done.returncode == 2 and message in done.stderr
    assert "Traceback" not in done.stderr


def test_summary_groups_by_task_algorithm_and_noise():
    base = {"reason": "", "replans": 0, "steps": 3, "samples": 100, "iterations": 10}
    rows = [
        {
            **base,
            "task": "wash",
            "algorithm": a,
            "pose_noise": n,
            "joint_noise": 0.0,
            "ray_ratio": 1.0,
            "subsamples": j,
            "weights": "mean",
            "success": s,
            "planning_time_s": t,
            "errors": e,
        }
        for a, n, j, s, t, e in [
            ("shycobra", 0.01, 4, True, 2.0, 0),
            ("shycobra", 0.01, 4, False, 4.0, 2),
            ("ss-replan", 0.01, 4, True, 1.0, 1),
            ("shycobra", 0.02, 4, True, 3.0, 0),
            ("shycobra", 0.01, 16, True, 5.0, 0),  # another J: a row of its own
        ]
    ]
    table = summarize(rows)
    assert [(r["algorithm"], r["pose_noise"], r["subsamples"], r["runs"]) for r in table] == [
        ("shycobra", 0.01, 4, 2),
        ("ss-replan", 0.01, 4, 1),
        ("shycobra", 0.02, 4, 1),
        ("shycobra", 0.01, 16, 1),
    ]
    first = table[0]
    assert first["successes"] == 1 and first["planning_time_mean_s"] == 3.0
    assert first["planning_time_std_s"] == pytest.approx(np.std([2.0, 4.0], ddof=1), abs=1e-3)
    assert first["errors_mean"] == 1.0 and table[1]["planning_time_std_s"] == 0.0


def test_a_rows_errors_are_counted_by_action_and_kind():
    from shycobra_cli.bench.runs import error_kinds
    from shycobra_cli.execution.report import StepRecord

    steps = [
        StepRecord(1, "open-drawer", ("drawer2",), "error", "missed: Handle off by 14 mm"),
        StepRecord(2, "pick", ("pear",), "error", "grasp missed pear (one finger on it; …)"),
        StepRecord(3, "pick", ("pear",), "ok", "holding pear"),
        StepRecord(4, "pick", ("pear",), "error", "grasp missed pear (no finger on it)"),
        StepRecord(5, "move-base", (), "error", "the arm hit the kitchen (12 mm deep)"),
        StepRecord(6, "place", ("pear",), "error", "pear did not stay: Stable off by 30 mm"),
    ]
    assert error_kinds(steps) == (
        "open-drawer/Handle:1 pick/grasp:2 move-base/hit:1 place/placement:1"
    )
    assert error_kinds(steps[2:3]) == ""


def test_a_rows_cascade_is_its_longest_run_of_one_error_kind_and_the_summary_counts_it():
    from shycobra_cli.bench.runs import CASCADE, longest_cascade, typed_row
    from shycobra_cli.execution.report import StepRecord

    def steps(*kinds):
        detail = {"grip": "missed the handle of drawer2 (no finger on the bar)",
                  "grasp": "grasp missed pear (no finger on it)", "ok": ""}  # fmt: skip
        return [
            StepRecord(k, "close-drawer" if d == "grip" else "pick", (), "ok" if d == "ok"
                       else "error", detail[d])
            for k, d in enumerate(kinds, 1)
        ]  # fmt: skip

    assert longest_cascade(steps()) == 0 and longest_cascade(steps("ok", "ok")) == 0
    assert longest_cascade(steps("grip", "grip", "grasp", "grip")) == 2  # another kind ends it
    assert longest_cascade(steps("grip", "ok", "grip", "grip", "grip")) == 3  # a step between
    assert longest_cascade(steps(*["grip"] * CASCADE, "ok")) == CASCADE
    base = {"task": "cook", "algorithm": "shycobra", "pose_noise": 0.003, "joint_noise": 0.001,
            "ray_ratio": 1.0, "subsamples": 16, "weights": "per-source", "success": True,
            "planning_time_s": 1.0, "errors": 0, "replans": 0}  # fmt: skip
    rows = [{**base, "cascade": c} for c in (0, CASCADE - 1, CASCADE, 11)]
    assert summarize(rows)[0]["cascades"] == 2
    # a row of a CSV from before the column: unknown, not 0, and not counted
    old = {k: str(v) for k, v in {**base, "cascade": 0}.items() if k != "cascade"}
    old.update(problem="1", problem_seed="1", seed="1", samples="100", iterations="10",
               reason="", steps="3", execution_time_s="0", wall_time_s="0", error_steps="",
               camera="0,0,1.2")  # fmt: skip
    assert typed_row(old)["cascade"] == ""
    assert summarize([old])[0]["cascades"] == ""


def test_a_sweeps_error_bars_stop_at_zero():
    # planning time and errors are never negative: mean 0.33 ± 0.78 draws from 0 to 1.11
    from shycobra_cli.bench.plot import bars

    assert bars([0.33, 2.0], [0.78, 0.5]) == [[0.33, 0.5], [0.78, 0.5]]
