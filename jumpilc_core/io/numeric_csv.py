"""Plain numeric CSV text, both ways, at C speed: rows of numbers parsed by the C library's strtod
(:func:`plain_numeric_rows`) and formatted by its strfromd (:func:`format_numeric_rows`), in compiled loops (numba).

Both give exactly what Python gives (``float(cell)``; ``fmt % value``): strtod and Python's float are both correctly
rounded, and so are printf's and Python's conversions. The parser takes plain text only (no quotes, spaces, blank
lines or carriage returns) and answers None for any other, so that the readers read that row by row and name what is
wrong (strtod under a locale whose decimal point is not "." reads no plain number either); the formatter falls back
to Python where the C library has no strfromd (before glibc 2.25, macOS) or the locale's decimal point is not ".".
"""

from __future__ import annotations

import ctypes
import locale
import re
from functools import lru_cache

import numba
import numpy as np

_strtod = numba.types.ExternalFunction("strtod", numba.types.float64(numba.types.voidptr, numba.types.voidptr))
_strfromd = numba.types.ExternalFunction(
    "strfromd", numba.types.int32(numba.types.voidptr, numba.types.intp, numba.types.voidptr, numba.types.float64))


@numba.njit(cache=True)
def _parse(buf, start, width, out, end):
    """Rows of ``width`` numbers from ``buf[start:-1]`` (uint8, NUL at the end) into ``out`` (at least as many values
    as the text has); the number of rows, or -1 unless the text is plain: only digits, signs, points, exponents,
    commas and line feeds, every field a whole number as strtod reads it (the C library's, correctly rounded, as
    Python's float), every row ``width`` fields, line feeds ending rows (the last may lack one). ``end``: (1,) intp
    scratch for strtod's end pointer."""
    last = len(buf) - 1
    for i in range(start, last):
        b = buf[i]
        if not (48 <= b <= 57 or b == 43 or b == 45 or b == 46 or b == 69 or b == 101 or b == 44 or b == 10):
            return -1
    base = buf.ctypes.data
    i, n, rows = start, 0, 0
    while i < last:
        for c in range(width):
            if i >= last or buf[i] == 44 or buf[i] == 10:  # an empty field (strtod would skip a line feed)
                return -1
            v = _strtod(base + i, end.ctypes.data)
            e = end[0] - base
            if e == i or e > last:
                return -1
            out[n] = v
            n += 1
            i = e
            if c < width - 1:
                if i >= last or buf[i] != 44:
                    return -1
                i += 1
        if i < last:
            if buf[i] != 10:
                return -1
            i += 1
        rows += 1
    return rows


@numba.njit(cache=True)
def _format(data, fmt, out):
    """``data`` (R, C) as CSV text into ``out`` (uint8, at least 32 bytes a value): each value by strfromd with
    ``fmt`` (a NUL-terminated printf conversion, e.g. b"%.17g"), commas between, a line feed after each row; the
    number of bytes, or -1 when a value takes 31 bytes or more."""
    pos = 0
    cols = data.shape[1]
    for r in range(data.shape[0]):
        for c in range(cols):
            k = _strfromd(out.ctypes.data + pos, 32, fmt.ctypes.data, data[r, c])
            if k < 0 or k >= 31:
                return -1
            pos += k
            out[pos] = 44 if c < cols - 1 else 10
            pos += 1
    return pos


def plain_numeric_rows(data: bytes, start: int, width: int) -> np.ndarray | None:
    """(R, ``width``) the numbers of ``data[start:]`` if that text is plain numeric CSV (no quotes, spaces, blank
    lines or carriage returns; every row ``width`` fields: :func:`._parse`, the C library's
    strtod), else None: the caller then reads it row by row, which names what is wrong."""
    buf = np.frombuffer(data + b"\0", np.uint8)
    out = np.empty((len(data) - start) // 2 + 2)
    rows = _parse(buf, start, width, out, np.zeros(1, np.intp))
    return None if rows < 0 else out[: rows * width].reshape(rows, width).copy()


@lru_cache(maxsize=1)
def _has_strfromd() -> bool:
    """Whether this process's C library has strfromd (glibc 2.25 and later)."""
    try:
        return hasattr(ctypes.CDLL(None), "strfromd")
    except OSError:
        return False


def format_numeric_rows(data: np.ndarray, fmt: str) -> bytes:
    """(R, C) floats as CSV text, each value by the printf conversion ``fmt`` (e.g. "%.17g": exact floats), commas
    between and a line feed after each row: the bytes Python's ``fmt % value`` gives, formatted by the C library's
    strfromd where it has one (:func:`._format`)."""
    data = np.ascontiguousarray(data, dtype=float)
    if data.ndim != 2:
        raise ValueError(f"format_numeric_rows: expected a 2-D array, got shape {data.shape}")
    # the float conversions strfromd and Python's % share ("%a" is a hex float to C, ascii() to Python); finite
    # values only (C prints a NaN with its sign bit as "-nan", Python "nan"); a decimal point under the C library's
    # current LC_NUMERIC (strfromd follows it, Python's % does not)
    if (re.fullmatch(r"%(\.[0-9]+)?[eEfFgG]", fmt) and _has_strfromd() and np.isfinite(data).all()
            and locale.localeconv()["decimal_point"] == "."):
        out = np.empty(32 * data.size + 1, np.uint8)
        n = _format(data, np.frombuffer(fmt.encode() + b"\0", np.uint8), out)
        if n >= 0:
            return out[:n].tobytes()
    line = ",".join([fmt] * data.shape[1]) + "\n"
    return "".join([line % tuple(row) for row in data.tolist()]).encode()
