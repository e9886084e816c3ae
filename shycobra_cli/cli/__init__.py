"""The ``shycobra`` command line: a thin layer over the library.

Exit codes: 0 solved, 1 no plan / constraints violated, 2 bad input or usage (a binding over
its memory budget, a --out that is not a bench's), 3 planner failure or the time limit ran out
(status timeout), 130 interrupted (Ctrl-C).
"""

from __future__ import annotations

import click

from .bench import bench_command
from .check import check_command
from .common import ShycobraGroup
from .constraints import constraints_command
from .generate import generate_command
from .plan import plan_command
from .robots import robots_command
from .simulate import simulate_command


@click.group(
    cls=ShycobraGroup,
    context_settings={"help_option_names": ["-h", "--help"]},
    epilog="Exit codes: 0 solved, 1 no plan exists or constraints violated, "
    "2 bad input or usage (also: a binding estimated over --max-memory, a --out file that is "
    "not a bench's), 3 planner failure (Fast Downward's time limit, a crash) or timeout (the "
    "time limit or budget ran out: the best binding so far), 130 interrupted (Ctrl-C; a bench "
    "keeps every finished row).",
)
@click.version_option(package_name="shycobra")
def main() -> None:
    """SHY-COBRA: plan long-horizon robot tasks under uncertainty."""


main.add_command(plan_command)
main.add_command(check_command)
main.add_command(constraints_command)
main.add_command(simulate_command)
main.add_command(generate_command)
main.add_command(bench_command)
main.add_command(robots_command)
