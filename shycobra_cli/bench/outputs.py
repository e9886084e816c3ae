"""The files a bench writes are its own. ``--out`` and the summary beside it are written over
nothing, an empty file, or a CSV with a bench's own columns (an earlier bench's output; the
columns added since it was written may be missing); anything else — another program's CSV,
a CSV with a column a bench does not write, text, a binary file — is refused before any run,
in one line (exit 2), and left as it is."""

from __future__ import annotations

import csv
from pathlib import Path

from ..errors import InputError


def _header(path: Path) -> list[str] | None:
    """The first row of a CSV file, or None when it is not readable as CSV text."""
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            return next(csv.reader(handle), None)
    except (UnicodeDecodeError, csv.Error):
        return None


def require_own_csv(path: Path, columns, later, what: str, option: str = "--out") -> None:
    """Refuse ``path`` unless it is missing, empty, or a CSV of ``columns`` (``later`` ones,
    added since the first benches, may be missing)."""
    if not path.exists() or (path.is_file() and path.stat().st_size == 0):
        return
    header = _header(path) if path.is_file() else None
    if not header:
        reason = "not CSV text"
    else:
        foreign = [c for c in header if c not in columns]
        missing = [c for c in columns if c not in header and c not in later]
        repeated = sorted({c for c in header if header.count(c) > 1})
        if not (foreign or missing or repeated):
            return
        reason = "; ".join(
            part
            for part in (
                f"columns a bench does not write: {', '.join(foreign)}" if foreign else "",
                f"without the bench's {', '.join(missing)}" if missing else "",
                f"{', '.join(repeated)} twice" if repeated else "",
            )
            if part
        )
    raise InputError(
        f"{path}: not {what} ({reason}); left unchanged — give {option} a new file or a "
        "bench's own CSV"
    )


__all__ = ["require_own_csv"]
