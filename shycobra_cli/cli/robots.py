"""``shycobra robots``: every registered robot; ``--robot NAME``, the option that picks one."""

from __future__ import annotations

import click
from rich.console import Console
from rich.table import Table

from ..worlds.robots.reach import reach
from ..worlds.robots.registry import DEFAULT, robots
from .common import emit_json, remember_json


def robot_option(command):
    """--robot NAME: the registered robot the world loads, overriding the problem's
    ``(robot NAME)`` entry (``worlds/robot_choice.py``)."""
    return click.option(
        "--robot",
        "robot_name",
        metavar="NAME",
        default=None,
        help=f"The registered robot on the mobile base (shycobra robots; overrides the "
        f"problem's (robot NAME) world entry; default: the problem's, else {DEFAULT}).",
    )(command)


@click.command("robots")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of a table.")
@click.pass_context
def robots_command(ctx, as_json: bool) -> None:
    """List the registered robots: name, DOF, reach (the farthest the tool point gets from
    the first joint's axis, m) and the gripper's opening (m between the pads)."""
    remember_json(ctx, as_json)
    rows = [
        {
            "name": spec.name,
            "title": spec.title,
            "dof": spec.dof,
            "reach_m": round(reach(spec), 3),
            "gripper_opening_m": spec.gripper.opening,
            "file": str(spec.path),
        }
        for spec in robots().values()
    ]
    if as_json:
        emit_json({"robots": rows})
        return
    table = Table(title="robots", title_justify="left")
    for col in ("name", "title", "DOF", "reach (m)", "opening (m)"):
        table.add_column(col)
    for r in rows:
        table.add_row(
            r["name"], r["title"], str(r["dof"]), f"{r['reach_m']:.3f}",
            f"{r['gripper_opening_m']:.3f}",
        )  # fmt: skip
    Console().print(table)
    click.echo(f"{len(rows)} robot(s); default: {DEFAULT}")
