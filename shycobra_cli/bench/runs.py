"""One bench run: a generated problem simulated by one algorithm, as one CSV row.

Every run executes in a fresh Python process (``python -m shycobra_cli.bench.worker``): OMPL
seeds its generator once per process, so a run that shared a process with others would
depend on what ran before it. With one process a run, a row depends on its ``RunSpec`` only —
``--jobs 1``, ``--jobs 4`` and a Dask cluster give the same rows (timing aside).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from ..execution.noise import DEFAULT_CAMERA
from .error_kinds import error_kinds, longest_cascade
from .problems import TASKS

# The CSV's columns, in order. Timing columns end in _s; the others are what a run decides.
COLUMNS = (
    "task",
    "problem",
    "problem_seed",
    "seed",
    "algorithm",
    "pose_noise",
    "joint_noise",
    "ray_ratio",  # std of perception along the camera's ray over pose_noise (1: isotropic)
    "camera",  # x,y,z (m) in the robot base's frame
    "robot",  # the registered robot on the mobile base (--robot)
    "subsamples",  # J: sub-samples of every noise source in the robust weights
    "weights",  # success (a declared probability), per-source, mean (1/J each) or density (p̂)
    "samples",
    "iterations",
    "success",
    "reason",
    "errors",
    "replans",
    "steps",
    "error_steps",  # errors by action and kind: "pick-from-drawer/grasp:2 open-drawer/Handle:1"
    "cascade",  # the longest run of consecutive steps that were errors of one kind (0: none)
    "planning_time_s",
    "execution_time_s",
    "wall_time_s",
    "recording",  # the video of a run that failed or made an error (--record-failures)
    "commit",  # the code that ran it (provenance.source_commit)
    "command",  # the bench command that asked for it
)


# What identifies a run in the CSV: the columns before its outcome (``--resume`` keeps a row
# whose key a planned run has)
KEY = COLUMNS[: COLUMNS.index("success")]
# columns added since the first benches: a row read from an older CSV gets these values
LATER = {
    "recording": "",
    "commit": "",
    "command": "",
    "error_steps": "",
    "cascade": "",  # not recorded before: the error kinds' counts do not keep their order
    "ray_ratio": "1",
    "robot": "panda",  # the only robot before there were others
    "camera": ",".join(f"{v:g}" for v in DEFAULT_CAMERA),
    "subsamples": "4",
    "weights": "density",  # CSVs without the column mixed by their density
}


def camera_text(camera) -> str:
    """A camera position as the CSV has it: "x,y,z" (from that text or from numbers)."""
    values = camera.split(",") if isinstance(camera, str) else camera
    return ",".join(f"{float(v):g}" for v in values)


_TYPES = {
    **dict.fromkeys(
        ("problem", "problem_seed", "seed", "samples", "iterations", "subsamples"), int
    ),
    **dict.fromkeys(("errors", "replans", "steps"), int),
    "cascade": lambda v: "" if v in ("", None) else int(v),
    **dict.fromkeys(("pose_noise", "joint_noise", "ray_ratio"), float),
    **dict.fromkeys(("planning_time_s", "execution_time_s", "wall_time_s"), float),
    "success": lambda v: str(v).lower() == "true",
    "camera": camera_text,
}


def typed_row(row: dict) -> dict:
    """A row read back from the CSV (all strings) with the types a run returns; a column
    added since the CSV was written gets its ``LATER`` value."""
    return {c: _TYPES.get(c, str)(row[c] if c in row else LATER[c]) for c in COLUMNS}


def row_key(row) -> tuple:
    """The identity of a row, or of a RunSpec."""
    get = row.get if isinstance(row, dict) else lambda k: getattr(row, k)
    return tuple(_TYPES.get(k, str)(get(k)) for k in KEY)


@dataclass(frozen=True)
class RunSpec:
    task: str
    problem: int  # 1-based index of the problem within its task
    problem_seed: int  # the seed ``shycobra generate`` draws the problem with
    seed: int  # the run's seed (execution, perception, inference)
    algorithm: str
    pose_noise: float
    joint_noise: float
    samples: int
    iterations: int
    subsamples: int = 16  # J, as simulate's default
    weights: str = "success"  # PMPNBPConfig.subsample_weights, as its default
    ray_ratio: float = 1.0
    camera: tuple[float, float, float] = DEFAULT_CAMERA  # in the robot base's frame
    robot: str = "panda"  # the registered robot (robots/registry.py)
    max_steps: int = 80
    max_replans: int = 12
    time_budget_s: float = 1800.0
    # the time budget passes after this many deadline checks instead of by the clock
    # (SimulationConfig.deadline_looks; tests: $SHYCOBRA_DEADLINE_LOOKS); None: by the clock
    deadline_looks: int | None = None
    # the memory a binding of the run may take (bytes; 0: unbounded) and where that bound
    # came from, for the message of a run refused over it
    max_memory: int = 0
    memory_source: str = ""
    # --record-failures: a video of the run goes to this directory (kept if the run fails
    # or makes an error) in this format and frame size
    record_dir: str = ""
    record_format: str = "gif"
    record_width: int = 480
    record_height: int = 360
    record_fps: float = 10.0
    record_frames: int = 4  # along each motion and each physics phase
    commit: str = ""  # provenance of the row: the code's commit and the bench command
    command: str = ""

    def to_json(self) -> str:
        return json.dumps(asdict(self))

    @classmethod
    def from_json(cls, text: str) -> RunSpec:
        data = json.loads(text)
        return cls(**{f.name: data[f.name] for f in fields(cls) if f.name in data})


def run_seeds(seed: int, task: str, problem: int) -> tuple[int, int]:
    """(problem seed, run seed) of problem ``problem`` of ``task`` under the bench's --seed:
    independent streams from one ``SeedSequence``, the same for every algorithm and noise."""
    seq = np.random.SeedSequence([seed, TASKS.index(task), problem])
    a, b = seq.generate_state(2)
    return int(a), int(b)


def plan_runs(
    tasks,
    problems: int,
    algorithms,
    pose_noises,
    joint_noises,
    samples: int,
    iterations: int,
    seed: int,
    subsamples=(4,),
    ray_ratios=(1.0,),
    **limits,
) -> list[RunSpec]:
    """The grid of runs, in a fixed order: task, noise level (pose, joint, ray ratio, J),
    problem, algorithm."""
    out = []
    levels = [
        (float(pose), float(joint), float(ratio), int(j))
        for pose in pose_noises
        for joint in joint_noises
        for ratio in ray_ratios
        for j in subsamples
    ]
    for task in tasks:
        for pose, joint, ratio, j in levels:
            for k in range(1, problems + 1):
                problem_seed, run_seed = run_seeds(seed, task, k)
                for algorithm in algorithms:
                    out.append(
                        RunSpec(
                            task,
                            k,
                            problem_seed,
                            run_seed,
                            algorithm,
                            pose,
                            joint,
                            samples,
                            iterations,
                            subsamples=j,
                            ray_ratio=ratio,
                            **limits,
                        )
                    )
    return out


def recording_path(spec: RunSpec) -> Path | None:
    """Where ``spec``'s video goes (--record-failures), named after its CSV key: task,
    problem, seed, algorithm, noise."""
    if not spec.record_dir:
        return None
    name = (
        f"{spec.task}-{spec.problem}-seed{spec.seed}-{spec.algorithm}"
        f"-pose{spec.pose_noise:g}-joint{spec.joint_noise:g}-ray{spec.ray_ratio:g}"
        f"-j{spec.subsamples}.{spec.record_format}"
    )
    return Path(spec.record_dir) / name


def _task(spec: RunSpec):
    """The kitchen task of ``spec``'s generated problem."""
    from ..plugins import REGISTRY
    from ..resources import domain_file
    from ..task import load_task
    from ..worlds.robot_choice import with_robot
    from .problems import generate_problem

    generated = generate_problem(spec.task, spec.problem_seed)
    with tempfile.TemporaryDirectory(prefix="shycobra-bench-") as tmp:
        path = Path(tmp) / f"{spec.task}-{spec.problem_seed}.pddl"
        path.write_text(generated.text)
        return with_robot(load_task(domain_file("kitchen"), path), spec.robot, REGISTRY)


def _inference(spec: RunSpec):
    from ..inference import PMPNBPConfig

    return PMPNBPConfig(
        samples=spec.samples,
        iterations=spec.iterations,
        noise_subsamples=spec.subsamples,
        subsample_weights=spec.weights,
    )


def _memory(spec: RunSpec):
    from ..inference.memory import MemoryBudget

    return MemoryBudget(spec.max_memory, spec.memory_source) if spec.max_memory else None


def require_memory(spec: RunSpec) -> None:
    """Refuse (``MemoryBudgetError``, exit 2) a run whose first plan's binding is estimated
    above its memory budget: its skeleton from Fast Downward, its network compiled, nothing
    bound. The bench checks one run a task before it starts; each run checks its own."""
    from ..binding import execution_noise
    from ..inference.memory import estimate_memory, require_within
    from ..inference.specs import factor_specs
    from ..network import compile_network
    from ..planner.symbolic import plan_skeleton
    from ..plugins import REGISTRY

    budget = _memory(spec)
    if budget is None:
        return
    task = _task(spec)
    symbolic = plan_skeleton(task)
    if symbolic.status != "solved":
        return
    net = compile_network(task.domain, task.problem, symbolic.skeleton)
    expensive = [s.expensive for s in factor_specs(net, REGISTRY, task.problem.world.name)]
    # as a run's plans have it (execution/replanning.py): the joint noise on conf
    noise = execution_noise(task, {"conf": spec.joint_noise} if spec.joint_noise > 0 else None)
    needs = estimate_memory(net, expensive, _inference(spec), noise, spec.algorithm)
    require_within(needs, budget)


def execute(spec: RunSpec) -> dict:
    """Run ``spec`` in this process and return its row (the worker calls this). The library
    is imported here, not at the top: the bench's own process only drives workers. A run
    whose binding would exceed its memory budget is a failed row saying so."""
    from ..execution import NoiseModel, SimulationConfig, simulate
    from ..execution.watching import Recording
    from ..inference.memory import MemoryBudgetError

    t0 = time.perf_counter()
    video = recording_path(spec)
    task = _task(spec)
    config = SimulationConfig(
        _inference(spec),
        NoiseModel(spec.pose_noise, spec.joint_noise, spec.ray_ratio, tuple(spec.camera)),
        max_steps=spec.max_steps,
        max_replans=spec.max_replans,
        time_budget_s=spec.time_budget_s,
        deadline_looks=spec.deadline_looks,
        memory=_memory(spec),
        algorithm=spec.algorithm,
        recording=None
        if video is None
        else Recording(
            video,
            spec.record_width,
            spec.record_height,
            spec.record_fps,
            spec.record_frames,
            spec.record_frames,
        ),
    )
    try:
        report = simulate(task, config, seed=spec.seed)
    except MemoryBudgetError as err:
        return _row(spec, **_nothing_run(), reason=str(err), wall_time_s=time.perf_counter() - t0)
    kept = video is not None and (not report.success or report.errors > 0)
    if video is not None and not kept:
        video.unlink(missing_ok=True)
    return _row(
        spec,
        success=report.success,
        reason=report.reason,
        errors=report.errors,
        replans=report.replans,
        steps=len(report.steps),
        error_steps=error_kinds(report.steps),
        cascade=longest_cascade(report.steps),
        planning_time_s=report.planning_time_s,
        execution_time_s=report.execution_time_s,
        wall_time_s=time.perf_counter() - t0,
        recording=str(video) if kept else "",
    )


def _nothing_run() -> dict:
    """The outcome columns of a run that did nothing (its reason and wall time aside)."""
    return dict(
        success=False,
        errors=0,
        replans=0,
        steps=0,
        error_steps="",
        cascade=0,
        planning_time_s=0.0,
        execution_time_s=0.0,
        recording="",
    )


def _row(spec: RunSpec, **outcome) -> dict:
    row = {k: v for k, v in asdict(spec).items() if k in COLUMNS}
    row["camera"] = camera_text(spec.camera)
    row.update(outcome)
    for key in ("planning_time_s", "execution_time_s", "wall_time_s"):
        row[key] = round(float(row[key]), 3)
    return {k: row[k] for k in COLUMNS}


def run_isolated(spec_json: str, interruption=None) -> dict | None:
    """Run one spec (as JSON) in a fresh Python process, in its own session (a Ctrl-C at the
    terminal is the bench's to answer: bench/interrupt.py); its row. A run that crashes is a
    failed row whose reason is the crash's last line — never a lost run. With an
    ``interruption``: no run starts after a Ctrl-C (None), and a run abandoned by a second
    one has no row (None)."""
    spec = RunSpec.from_json(spec_json)
    if interruption is not None and not interruption.admit():
        return None
    proc = None
    try:
        proc = subprocess.Popen(
            [sys.executable, "-m", "shycobra_cli.bench.worker"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        if interruption is not None:
            interruption.started(proc)
        stdout, stderr = proc.communicate(spec_json)
    finally:
        ended = interruption is None or interruption.finished(proc)
    if not ended:
        return None
    if proc.returncode == 0 and stdout.strip():
        return json.loads(stdout.strip().splitlines()[-1])
    last = (stderr.strip().splitlines() or ["no output"])[-1]
    video = recording_path(spec)
    outcome = _nothing_run()
    outcome["recording"] = str(video) if video is not None and video.exists() else ""
    return _row(
        spec, **outcome, reason=f"crashed (exit {proc.returncode}): {last}", wall_time_s=0.0
    )
