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
# how a row was asked for (the command has its own --jobs, --out), not what the run decided
PROVENANCE = {"commit", "command"}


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
    return [{k: v for k, v in r.items() if k not in TIMING | PROVENANCE} for r in rows]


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


def test_a_sweep_plot_reads_in_mrad_with_a_panel_of_the_paired_difference():
    pytest.importorskip("matplotlib")
    from shycobra_cli.bench.plot import pyplot, sweep_figure

    def level(algorithm, dc, errors):
        return {
            "task": "cook",
            "algorithm": algorithm,
            "joint_noise": dc,
            "planning_time_mean_s": 2.0,
            "planning_time_se_s": 0.1,
            "errors_mean": errors,
            "errors_se": 0.2,
        }

    noise = (0.001, 0.0025, 0.01)
    summary = [level(a, dc, e) for dc in noise for a, e in (("shycobra", 1), ("ss-replan", 2))]
    pairs = [
        {**level("shycobra", dc, 0), "against": "ss-replan", "errors_diff_mean": -1.0}
        | {"errors_diff_se": 0.3}
        for dc in noise
    ]
    fig = sweep_figure(summary, "joint_noise", pairs)
    assert len(fig.axes) == 3 and "mrad" in fig.axes[0].get_xlabel()
    for ax in fig.axes:  # one readable label a level, not 0.00250.0050…
        assert [t.get_text() for t in ax.get_xticklabels()] == ["1", "2.5", "10"]
    assert len(sweep_figure(summary, "joint_noise").axes) == 2
    pyplot().close("all")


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
    # the standard error is the standard deviation over the root of the runs
    assert first["errors_se"] == pytest.approx(np.std([0, 2], ddof=1) / np.sqrt(2), abs=1e-3)
    assert table[1]["errors_se"] == 0.0


def test_two_algorithms_on_the_same_problems_are_compared_pair_by_pair():
    from shycobra_cli.bench.summary import paired, sign_test

    def row(algorithm, problem, errors, j=16, success=True, time=1.0):
        return {
            "task": "cook",
            "pose_noise": 0.003,
            "joint_noise": 0.001,
            "ray_ratio": 1.0,
            "weights": "per-source",
            "subsamples": j,
            "algorithm": algorithm,
            "problem": problem,
            "problem_seed": 100 + problem,
            "seed": 200 + problem,
            "errors": errors,
            "success": success,
            "planning_time_s": time,
        }

    shy = [0, 1, 0, 2, 1]
    ss = [2, 1, 3, 4, 0]
    rows = [row("shycobra", k, e, time=4.0) for k, e in enumerate(shy)]
    rows += [row("ss-replan", k, e, success=k != 2) for k, e in enumerate(ss)]
    rows.append(row("ss-replan", 9, 5))  # a problem the other did not run: not a pair
    (pair,) = paired(rows)
    diff = np.array(shy) - np.array(ss)
    assert pair["algorithm"] == "shycobra" and pair["against"] == "ss-replan"
    assert pair["pairs"] == 5 and pair["errors_diff_mean"] == pytest.approx(diff.mean())
    assert pair["errors_diff_se"] == pytest.approx(diff.std(ddof=1) / np.sqrt(5), abs=1e-3)
    assert (pair["fewer_errors"], pair["more_errors"]) == (3, 1)  # one tie left out
    assert pair["sign_test_p"] == pytest.approx(sign_test(3, 1)) and sign_test(3, 1) == 0.625
    assert (pair["successes"], pair["against_successes"]) == (5, 4)
    assert pair["planning_time_ratio"] == pytest.approx(4.0)
    assert sign_test(0, 0) == 1.0 and sign_test(10, 0) == pytest.approx(2 / 1024)
    # a J sweep of SHY-COBRA pairs each J with the baseline's one set of runs, and the two
    # J with each other not at all
    swept = [row("shycobra", k, e, j=1) for k, e in enumerate(shy)] + rows
    assert sorted(p["subsamples"] for p in paired(swept)) == [1, 16]
    assert paired([r for r in rows if r["algorithm"] == "shycobra"]) == []


def test_a_rows_errors_are_counted_by_action_and_kind():
    from shycobra_cli.bench.error_kinds import error_kinds
    from shycobra_cli.execution.outcome import ErrorKind
    from shycobra_cli.execution.report import StepRecord

    missed, grasp, hit = ErrorKind.CONSTRAINT, ErrorKind.GRASP, ErrorKind.HIT
    steps = [
        StepRecord(1, "open-drawer", ("drawer2",), "error", "off by 14 mm", missed, "Handle"),
        StepRecord(2, "pick", ("pear",), "error", "one finger on it", grasp),
        StepRecord(3, "pick", ("pear",), "ok", "holding pear"),
        StepRecord(4, "pick", ("pear",), "error", "no finger on it", grasp),
        StepRecord(5, "move-base", (), "error", "12 mm deep", hit),
        StepRecord(6, "place", ("pear",), "error", "Stable off by 30 mm", ErrorKind.PLACEMENT),
        StepRecord(7, "press", ("b",), "error", "grasp missed: no kind given"),
    ]
    # the kind is the executor's, whatever the detail says (the last: no kind, "error")
    assert error_kinds(steps) == (
        "open-drawer/Handle:1 pick/grasp:2 move-base/hit:1 place/placement:1 press/error:1"
    )
    assert error_kinds(steps[2:3]) == ""


def test_a_rows_cascade_is_its_longest_run_of_one_error_kind_and_the_summary_counts_it():
    from shycobra_cli.bench.error_kinds import CASCADE, longest_cascade
    from shycobra_cli.bench.runs import typed_row
    from shycobra_cli.execution.outcome import ErrorKind
    from shycobra_cli.execution.report import StepRecord

    def steps(*kinds):
        error = {"grip": ErrorKind.GRIP, "grasp": ErrorKind.GRASP, "ok": ErrorKind.NONE}
        return [
            StepRecord(k, "close-drawer" if d == "grip" else "pick", (), "ok" if d == "ok"
                       else "error", "", error[d])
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
