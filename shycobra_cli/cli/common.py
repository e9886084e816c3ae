"""What every command shares: error reporting with documented exit codes, JSON output."""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

import click
from click.core import ParameterSource

from ..errors import EXIT_INTERRUPTED, EXIT_PLANNER_FAILURE, ShycobraError
from ..execution.config import SimulationConfig
from ..execution.noise import (
    DEFAULT_CAMERA,
    DEFAULT_JOINT_NOISE,
    DEFAULT_POSE_NOISE,
    NoiseModel,
)
from ..execution.watching import Recording, Viewing
from ..inference.pmpnbp import SUBSAMPLE_WEIGHTS, PMPNBPConfig
from ..video import require_encoder


def emit_json(obj: dict) -> None:
    click.echo(json.dumps(obj, indent=2, sort_keys=False))


class ShycobraGroup(click.Group):
    """Turns library errors into one line on stderr and the documented exit code."""

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except ShycobraError as err:
            self._fail(ctx, str(err), err.exit_code)
        except (click.exceptions.Exit, click.exceptions.Abort, click.ClickException):
            raise
        except KeyboardInterrupt:
            self._fail(ctx, "interrupted", EXIT_INTERRUPTED)
        except BrokenPipeError:  # e.g. `shycobra plan … | head`: the reader left, stop quietly
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            ctx.exit(0)
        except Exception as err:  # an internal bug: still one line unless asked for more
            if os.environ.get("SHYCOBRA_DEBUG"):
                raise
            self._fail(
                ctx,
                f"internal error: {type(err).__name__}: {err} (set SHYCOBRA_DEBUG=1 for a traceback)",
                EXIT_PLANNER_FAILURE,
            )

    @staticmethod
    def _fail(ctx: click.Context, message: str, code: int) -> None:
        sub = ctx.invoked_subcommand
        params = ctx.obj or {}
        if params.get("json"):
            emit_json({"status": "error", "error": message, "exit_code": code})
        click.echo(f"shycobra{' ' + sub if sub else ''}: error: {message}", err=True)
        sys.stdout.flush()
        ctx.exit(code)


def remember_json(ctx: click.Context, as_json: bool) -> None:
    """Let the group's error handler know the command's output is JSON."""
    root = ctx.find_root()
    root.obj = {**(root.obj or {}), "json": as_json}


def _apply(command, options):
    for option in reversed(options):
        command = option(command)
    return command


def sampling_options(command):
    """--samples (M) and --iterations (K): PMPNBP's sample count and iterations."""
    return _apply(
        command,
        (
            click.option(
                "--samples",
                "-M",
                type=click.IntRange(min=2),
                default=100,
                show_default=True,
                help="Samples per message and belief (M).",
            ),
            click.option(
                "--iterations",
                "-K",
                type=click.IntRange(min=1),
                default=10,
                show_default=True,
                help="PMPNBP iterations (K).",
            ),
        ),
    )


def inference_options(command):
    """The options every planning command shares: --samples, --iterations, --algorithm,
    --seed."""
    return sampling_options(
        _apply(
            command,
            (
                click.option(
                    "--algorithm",
                    type=click.Choice(["shycobra", "ss-replan"]),
                    default="shycobra",
                    show_default=True,
                    help="Bind the skeleton by PMPNBP (shycobra) or by the SS-Replan* baseline.",
                ),
                click.option(
                    "--seed",
                    type=click.IntRange(min=0),
                    default=0,
                    show_default=True,
                    help="Seed of the one numpy Generator.",
                ),
            ),
        )
    )


def _camera(ctx, param, value: str) -> tuple[float, float, float]:
    try:
        xyz = tuple(float(v) for v in value.split(","))
    except ValueError:
        xyz = ()
    if len(xyz) != 3 or not all(math.isfinite(v) for v in xyz):
        raise click.BadParameter(f"expected three numbers X,Y,Z, got {value!r}")
    return xyz


def perception_noise(ctx, problem, pose_noise, joint_noise, ray_ratio, camera) -> NoiseModel:
    """The run's noise: what the flags say, and for a perception flag left at its default
    what the problem's ``(perception …)`` declares, if it does."""
    declared = problem.perception()
    if declared is not None:

        def unset(name: str) -> bool:
            return ctx.get_parameter_source(name) in (None, ParameterSource.DEFAULT)

        pose_noise = declared.std if unset("pose_noise") else pose_noise
        ray_ratio = declared.ray_ratio if unset("ray_ratio") else ray_ratio
        if declared.camera is not None and unset("camera"):
            camera = tuple(declared.camera)
    return NoiseModel(pose_noise, joint_noise, ray_ratio, camera)


# how the robust weights mix the sub-samples: plan, simulate and bench
subsample_weights_option = click.option(
    "--subsample-weights",
    type=click.Choice(list(SUBSAMPLE_WEIGHTS)),
    default=PMPNBPConfig.subsample_weights,
    show_default=True,
    help="How a factor's weight sees the noise: by the probability its step executes, where "
    "its constraint declares one (success; the others per source), or its J sub-samples "
    "mixed: their mean (the expected weight under the noise), by their density (the "
    "paper's p̂, literally), or per source (the joint noise's by density, the belief's by "
    "their mean, combined as independent).",
)


def noise_options(command):
    """--pose-noise (δp), --joint-noise (δc) and --subsamples (J): simulate and bench."""
    return _apply(
        command,
        (
            click.option(
                "--pose-noise",
                type=click.FloatRange(min=0),
                default=DEFAULT_POSE_NOISE,
                show_default=True,
                help="Std of perceived object positions, m per axis (δp).",
            ),
            click.option(
                "--joint-noise",
                type=click.FloatRange(min=0),
                default=DEFAULT_JOINT_NOISE,
                show_default=True,
                help="Std of reached joint angles, rad per joint, per motion (δc).",
            ),
            click.option(
                "--ray-ratio",
                type=click.FloatRange(min=0, min_open=True),
                default=1.0,
                show_default=True,
                help="Std of perceived positions along the camera's viewing ray over "
                "--pose-noise, which is then the std across it (1: isotropic).",
            ),
            click.option(
                "--camera",
                callback=_camera,
                default=",".join(f"{v:g}" for v in DEFAULT_CAMERA),
                show_default=True,
                metavar="X,Y,Z",
                help="Where the camera is in the robot base's frame (m; x forward, z up).",
            ),
            click.option(
                "--subsamples",
                type=click.IntRange(min=1),
                default=PMPNBPConfig.noise_subsamples,
                show_default=True,
                help="Sub-samples J of every noise source (joint noise, believed poses) in "
                "the inference's weights.",
            ),
            subsample_weights_option,
        ),
    )


def budget_options(command):
    """--max-steps and --time-budget: what one simulated run may spend (simulate, bench)."""
    return _apply(
        command,
        (
            click.option(
                "--max-steps",
                type=click.IntRange(min=1),
                default=SimulationConfig.max_steps,
                show_default=True,
                help="Executed steps a run may take.",
            ),
            click.option(
                "--time-budget",
                type=click.FloatRange(min=1),
                default=SimulationConfig.time_budget_s,
                show_default=True,
                help="Wall-time seconds a run may take, every plan included (a plan cut short "
                "ends the run: status timeout, exit 3).",
            ),
        ),
    )


def _frame_size(ctx, param, value: str) -> tuple[int, int]:
    width, sep, height = value.lower().partition("x")
    if not (sep and width.isdigit() and height.isdigit()):
        raise click.BadParameter(f"expected WIDTHxHEIGHT, e.g. 480x360, got {value!r}")
    w, h = int(width), int(height)
    if not (64 <= w <= 3840 and 64 <= h <= 2160) or w % 2 or h % 2:
        raise click.BadParameter(f"expected even sizes from 64x64 to 3840x2160, got {value!r}")
    return w, h


def view_options(command):
    """--gui, --speed and --keep-open/--no-keep-open: the PyBullet window (simulate, plan)."""
    return _apply(
        command,
        (
            click.option("--gui", is_flag=True, help="Show the PyBullet window (needs a display)."),
            click.option(
                "--speed",
                type=click.FloatRange(min=0.01),
                default=Viewing.speed,
                show_default=True,
                help="Pace of the window: 1 is real time, 2 twice as fast.",
            ),
            click.option(
                "--keep-open/--no-keep-open",
                default=Viewing.keep_open,
                show_default=True,
                help="Keep the window open at the end until it is closed (or q, Esc, Ctrl-C).",
            ),
        ),
    )


def record_options(command):
    """--record PATH, --record-size WxH, --record-fps: a video of the run (simulate)."""
    return _apply(
        command,
        (
            click.option(
                "--record",
                "record_file",
                type=click.Path(dir_okay=False),
                help="Write a video of the run: .gif (Pillow) or .mp4 (pip install "
                "'shycobra[video]'); works headless.",
            ),
            record_format_options,
        ),
    )


def record_format_options(command):
    """--record-size, --record-fps and --record-frames: the frames of a video (simulate
    --record, bench --record-failures)."""
    return _apply(
        command,
        (
            click.option(
                "--record-size",
                default=f"{Recording.width}x{Recording.height}",
                show_default=True,
                callback=_frame_size,
                metavar="WxH",
                help="Frame size of the video, in pixels.",
            ),
            click.option(
                "--record-fps",
                type=click.FloatRange(min=1, max=60),
                default=Recording.fps,
                show_default=True,
                help="Frames per second of the video.",
            ),
            click.option(
                "--record-frames",
                type=click.IntRange(min=1, max=60),
                default=Recording.motion_frames,
                show_default=True,
                help="Frames along each arm motion and each physics phase of a pick or a "
                "placement (fewer: a smaller file).",
            ),
        ),
    )


def display_available(command: str, gui: bool) -> bool:
    """``gui`` if there is a display to open a window on; else a one-line note on stderr."""
    if gui and not (os.environ.get("DISPLAY") or sys.platform == "darwin"):
        click.echo(
            f"shycobra {command}: no display ($DISPLAY is unset): running headless instead of --gui",
            err=True,
        )
        return False
    return gui


def recording(path: str | None, size: tuple[int, int], fps: float, frames: int) -> Recording | None:
    """The video a run writes, checked before it starts (one line, exit 2, when the format's
    libraries are missing: the ``video`` extra)."""
    if path is None:
        return None
    require_encoder(path)
    return Recording(Path(path), size[0], size[1], fps, frames, frames)


forward_pass_option = click.option(
    "--forward-pass/--no-forward-pass",
    default=PMPNBPConfig.forward_pass,
    show_default=True,
    help="Ablation off: every plan's initial samples drawn from the generators unchecked, "
    "instead of M particles swept along the skeleton with each step's factors checked (the "
    "forward pass, docs/algorithm.md).",
)
