"""Memory is a budget like time: a binding estimated above --max-memory (default: a share of
the memory available) is refused before it allocates, in one line with the estimate, exit 2."""

from __future__ import annotations

import re
import resource
import subprocess
import sys
from dataclasses import replace

import pytest

from shycobra_cli.binding import execution_noise, plan_task
from shycobra_cli.inference import PMPNBPConfig
from shycobra_cli.inference.memory import (
    DEFAULT_SHARE,
    MemoryBudget,
    MemoryBudgetError,
    available_memory,
    estimate_memory,
)
from shycobra_cli.inference.specs import factor_specs
from shycobra_cli.network import compile_network
from shycobra_cli.plugins import REGISTRY
from shycobra_cli.resources import data_root, domain_file, problem_file
from shycobra_cli.task import load_task

PLANAR = [str(data_root() / "domains/planar/domain.pddl")]
TWO_DISCS = [*PLANAR, str(data_root() / "problems/planar/two-discs.pddl")]
ADDRESS_SPACE = 3 * 2**30  # a child that tried to allocate what it estimates would fail


def _cli(*args: str, limit: bool = True) -> subprocess.CompletedProcess:
    def cap():  # the child may not allocate: it runs out of address space if it tries
        resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))

    return subprocess.run(
        [sys.executable, "-m", "shycobra_cli", *args],
        capture_output=True,
        text=True,
        check=False,
        preexec_fn=cap if limit else None,
    )


def _one_line_refusal(done: subprocess.CompletedProcess, command: str) -> str:
    assert done.returncode == 2, done.stderr
    err = done.stderr.strip()
    assert "\n" not in err and "Traceback" not in err
    assert err.startswith(f"shycobra {command}: error: memory: binding this plan needs about ")
    return err


def _network(domain, problem):
    task = load_task(domain, problem)
    plan = plan_task(task, seed=0, bind=False)
    net = compile_network(task.domain, task.problem, plan.symbolic.skeleton)
    expensive = [s.expensive for s in factor_specs(net, REGISTRY, task.problem.world.name)]
    return task, net, expensive


def test_fifty_million_samples_are_refused_before_anything_is_allocated():
    bound = MemoryBudget.default().bytes
    needs = "848"  # GB, about: the estimate must pass the default bound for the test to hold
    if bound > 1000 * 2**30:
        pytest.skip(f"a machine with {bound / 2**30:.0f} GB to give may bind {needs} GB")
    done = _cli("plan", *TWO_DISCS, "--samples", "50000000", "--time-limit", "10")
    err = _one_line_refusal(done, "plan")
    assert re.search(r"needs about [\d.]+ [GT]B \(M = 50000000 samples, J = 16 sub-samples", err)
    assert f"{DEFAULT_SHARE:.0%} of the" in err and "available; --max-memory sets it" in err
    assert done.stdout == ""


def test_max_memory_sets_the_bound_and_a_bad_size_is_a_usage_error():
    done = _cli("plan", *TWO_DISCS, "--max-memory", "64K", "--json")
    err = _one_line_refusal(done, "plan")
    assert "more than the bound of 64 KB (--max-memory 64K)" in err
    assert '"exit_code": 2' in done.stdout  # --json: the error as JSON too
    for bad in ("lots", "-1G", "0", "12X", "nan%"):
        done = _cli("plan", *TWO_DISCS, "--max-memory", bad, limit=False)
        assert done.returncode == 2 and "--max-memory" in done.stderr, bad
        assert "expected a size such as 4G" in done.stderr and "Traceback" not in done.stderr
    solved = _cli("plan", *TWO_DISCS, "--max-memory", "50%", "--no-validate", limit=False)
    assert solved.returncode == 0, solved.stderr


def test_simulate_and_bench_refuse_too(tmp_path):
    cook = (str(domain_file("kitchen")), str(problem_file("kitchen", "cook")))
    done = _cli("simulate", *cook, "--samples", "50000000", "--max-memory", "2G")
    _one_line_refusal(done, "simulate")
    out = tmp_path / "r.csv"
    bench = ("bench", "--tasks", "cook", "--problems", "1", "--algorithms", "shycobra")
    done = _cli(*bench, "--samples", "50000000", "--max-memory", "2G", "--out", str(out))
    err = _one_line_refusal(done, "bench")
    assert "more than the bound of 2.0 GB (--max-memory 2G)" in err
    assert not out.exists()  # nothing ran, nothing written
    # with --jobs, each run at once has its share
    done = _cli(
        *bench, "--samples", "50000000", "--max-memory", "2G", "--jobs", "4", "--out", str(out)
    )
    assert "bound of 512.0 MB (--max-memory 2G over 4 runs at once)" in done.stderr


def test_a_bench_run_over_its_budget_is_a_failed_row_that_says_so():
    from shycobra_cli.bench.runs import RunSpec, execute

    spec = RunSpec("cook", 1, 11, 12, "shycobra", 0.0, 0.0, 100, 10)
    row = execute(replace(spec, max_memory=1024, memory_source="a test's"))
    assert row["success"] is False and row["steps"] == 0
    assert row["reason"].startswith("memory: binding this plan needs about ")
    assert row["reason"].endswith(
        "more than the bound of 1 KB (a test's); lower --samples or --subsamples"
    )


def test_the_estimate_grows_with_samples_subsamples_and_paths():
    task, net, expensive = _network(domain_file("kitchen"), problem_file("kitchen", "cook"))
    noise = execution_noise(task)

    def needs(**config) -> int:
        return estimate_memory(net, expensive, PMPNBPConfig(**config), noise).bytes

    small, double, large = needs(samples=100), needs(samples=200), needs(samples=1000)
    # grows with M, at most in proportion (a fixed part: the network's own arrays)
    assert small < double < large <= 10 * small and large > 5 * small
    assert needs(samples=400, noise_subsamples=64) > needs(samples=400, noise_subsamples=16)
    estimate = estimate_memory(net, expensive, PMPNBPConfig(), noise)
    assert estimate.variables == len(net.variables) and estimate.samples == 100
    assert estimate.path_states == 3 * 12 + 1  # two via points: three segments
    # SS-Replan* samples batches: what M and J are does not matter to it
    baseline = [
        estimate_memory(net, expensive, PMPNBPConfig(samples=m), noise, "ss-replan").bytes
        for m in (100, 10**8)
    ]
    assert baseline[0] == baseline[1] < small


def test_a_library_binding_over_its_budget_raises_before_it_binds():
    task = load_task(*TWO_DISCS)
    with pytest.raises(MemoryBudgetError, match=r"more than the bound of 1 KB \(a test's\)"):
        plan_task(task, seed=0, memory=MemoryBudget(1024, "a test's"))
    plan = plan_task(task, seed=0, memory=MemoryBudget(available_memory(), "all of it"))
    assert plan.inference is not None
