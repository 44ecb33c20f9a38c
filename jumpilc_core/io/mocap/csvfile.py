"""Line-numbered CSV reading shared by the Motive and robot-log readers, and the errors they raise."""

from __future__ import annotations

import csv
import io
from pathlib import Path


class CsvFormatError(ValueError):
    """A problem in an input CSV file; ``str()`` is ``<file>:<line>: <message>`` (line 1-based)."""

    def __init__(self, path: str | Path, message: str, line: int | None = None):
        self.path, self.line, self.message = str(path), line, message
        super().__init__(f"{path}:{line}: {message}" if line is not None else f"{path}: {message}")


class MotiveCsvError(CsvFormatError):
    """A Motive CSV export that cannot be read (message names the file and the 1-based line)."""


class RobotLogError(CsvFormatError):
    """A robot-side log CSV that cannot be read (message names the file and the 1-based line)."""


def _read_rows(path: Path, error: type[CsvFormatError], require_line_end: bool = False) -> list[tuple[int, list[str]]]:
    """All CSV records of ``path`` with the 1-based line number on which each starts.

    ``require_line_end``: the text must end with a line end (Motive ends every export with one); a file
    cut while being written or copied ends inside its last row, whose last cell may then be cut short
    and still parse as a number.
    """
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise error(path, "no such file") from None
    except UnicodeDecodeError as e:
        raise error(path, f"not a text (UTF-8) CSV file: {e.reason} at byte {e.start}") from None
    except OSError as e:
        raise error(path, f"cannot read: {e.strerror or e}") from None
    reader = csv.reader(io.StringIO(text, newline=""))
    rows = []
    start = 1
    try:
        for row in reader:
            rows.append((start, row))
            start = reader.line_num + 1
    except csv.Error as e:
        raise error(path, f"malformed CSV: {e}", reader.line_num) from None
    if require_line_end and rows and not text.endswith(("\n", "\r")):
        raise error(path, "the last row has no line end: the file was cut (truncated) while being written or "
                          "copied, so that row may be incomplete", rows[-1][0])
    return rows


def _is_blank(row: list[str]) -> bool:
    """Whether every cell of ``row`` is empty or whitespace."""
    return all(not c.strip() for c in row)


def _cell(row: list[str], j: int) -> str:
    """Cell ``j`` of ``row`` stripped; "" past the end of the row."""
    return row[j].strip() if j < len(row) else ""


def _is_number(text: str) -> bool:
    """Whether ``float(text)`` succeeds."""
    try:
        float(text)
    except ValueError:
        return False
    return True
