"""``python -m shycobra_cli.bench.worker``: read one RunSpec (JSON) on stdin, run it, print its
row (JSON) as the last line of stdout. One run a process (see runs.py)."""

from __future__ import annotations

import contextlib
import json
import sys

from ..errors import ShycobraError
from .runs import RunSpec, execute


def main() -> int:
    spec = RunSpec.from_json(sys.stdin.read())
    try:
        with contextlib.redirect_stdout(sys.stderr):  # only the row goes to stdout
            row = execute(spec)
    except ShycobraError as err:
        print(f"shycobra: {err}", file=sys.stderr)
        return err.exit_code
    print(json.dumps(row))
    return 0


if __name__ == "__main__":
    sys.exit(main())
