"""Stage 1 of :func:`~jumpilc_core.io.mocap.read_take`: the header of a Motive CSV export.

The key/value metadata row, then the Type/Name/ID/Parent rows, the component row and the axis row
(layout in the :mod:`jumpilc_core.io.mocap` docstring), resolved into one rigid body's columns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from .csvfile import MotiveCsvError, _cell, _is_blank, _is_number
from .rotations import ROTATION_ORDERS

LENGTH_UNITS: dict[str, float] = {"meters": 1.0, "centimeters": 0.01, "millimeters": 0.001}
"""Motive's Length Units -> metres per unit."""

_HEADER_LABELS = ("Type", "Name", "ID", "Parent")
_COMPONENTS = ("Rotation", "Position", "Mean Marker Error", "Marker Quality", "Marker Error")


@dataclass(frozen=True)
class _Columns:
    """Where one rigid body's pose lives in the data rows."""

    rot: tuple[int, ...]  # quaternion X, Y, Z, W or Euler X, Y, Z column indices
    pos: tuple[int, int, int]
    err: int | None
    rb_id: str


@dataclass(frozen=True, eq=False)
class _Header:
    """Everything the header of a Motive export says about the file and one rigid body's columns."""

    meta: dict  # the key/value metadata row, as strings
    line_meta: int  # line of the metadata row
    labelled: dict  # "Type"/"Name"/"ID"/("Parent") -> (line, row)
    component: tuple  # (line, row) of the component row
    line_axis: int  # line of the axis row
    axes: list  # the axis row
    first_data: int  # index (into the rows) of the first row after the axis row
    rotation_type: str  # "Quaternion" or an Euler order
    scale: float  # metres per length unit
    space: str  # Coordinate Space as written (Global)
    rate: float  # Export (else Capture) Frame Rate, Hz
    cols: _Columns
    extra: list  # names of the non-object columns after Frame, Time (e.g. TimeCode)
    rigid_bodies: list  # sorted names of all rigid bodies in the file

    @property
    def euler(self) -> bool:
        """Rotation columns are Euler angles (X, Y, Z, degrees), not a quaternion."""
        return self.rotation_type != "Quaternion"

    @property
    def width(self) -> int:
        """Number of cells of the axis row (and of every data row)."""
        return len(self.axes)

    @property
    def pose_cols(self) -> tuple[int, ...]:
        """Indices of the rotation then the position columns."""
        return self.cols.rot + self.cols.pos


def _read_header(path: Path, rows: list[tuple[int, list[str]]], rigid_body: str) -> _Header:
    """Parse and check the header rows and metadata of a Motive export and locate ``rigid_body``'s columns."""
    meta, line_meta, labelled, component, axis, first_data = _parse_header(path, rows)
    rotation_type = _rotation_type(path, meta, line_meta)
    scale = _length_scale(path, meta, line_meta)
    space = meta.get("Coordinate Space", "Global")
    if space.lower() != "global":
        raise MotiveCsvError(path, f"Coordinate Space {space!r} is not supported; export in Global space",
                             line_meta)
    if "Export Frame Rate" in meta:
        rate = _meta_float(path, meta, "Export Frame Rate", line_meta)
    else:
        rate = _meta_float(path, meta, "Capture Frame Rate", line_meta)
    euler = rotation_type != "Quaternion"
    cols = _rigid_body_columns(path, labelled, component, axis, rigid_body, euler)
    line_axis, axes = axis
    width = len(axes)
    types, names = labelled["Type"][1], labelled["Name"][1]
    extra = [_cell(axes, j) for j in range(2, width) if _cell(types, j) == "" and _cell(axes, j)]
    bodies = sorted({_cell(names, j) for j in range(2, width) if _cell(types, j) == "Rigid Body"})
    return _Header(meta=meta, line_meta=line_meta, labelled=labelled, component=component, line_axis=line_axis,
                   axes=axes, first_data=first_data, rotation_type=rotation_type, scale=scale, space=space,
                   rate=rate, cols=cols, extra=extra, rigid_bodies=bodies)


def _metadata_row(path: Path, rows: list[tuple[int, list[str]]]) -> tuple[int, int, dict[str, str]]:
    """Index and line of the first non-blank row, which must be the key/value metadata row, and its pairs."""
    k = 0
    while k < len(rows) and _is_blank(rows[k][1]):
        k += 1
    if k == len(rows):
        raise MotiveCsvError(path, "empty file", 1)
    line0, first = rows[k]
    if _cell(first, 0) != "Format Version":
        raise MotiveCsvError(path, "not a Motive CSV export: expected the metadata line "
                                   "'Format Version,<v>,Take Name,...'", line0)
    meta: dict[str, str] = {}
    for i in range(0, len(first) - 1, 2):
        key = first[i].strip()
        if key:
            meta[key] = first[i + 1].strip()
    return k, line0, meta


def _parse_header(path: Path, rows: list[tuple[int, list[str]]]):
    """Metadata dict, labelled header rows, component row, axis row, index of the first data row."""
    k, line0, meta = _metadata_row(path, rows)
    labelled: dict[str, tuple[int, list[str]]] = {}
    component = None
    axis = None
    for j in range(k + 1, len(rows)):
        line, row = rows[j]
        if _is_blank(row):
            continue
        c0, c1 = _cell(row, 0), _cell(row, 1)
        if c0.startswith("Frame") and c1.startswith("Time"):
            axis = (line, row, j)
            break
        if c1 in _HEADER_LABELS and not c0:
            labelled[c1] = (line, row)
            component = None
        elif not c0 and not c1 and any(c.strip() in _COMPONENTS for c in row):
            component = (line, row)
        elif _is_number(c0):
            raise MotiveCsvError(path, "missing header rows: data before the axis row "
                                       "'Frame,Time (Seconds),...'", line)
        else:
            raise MotiveCsvError(path, f"unexpected header row starting {','.join(row[:3])!r}", line)
    if axis is None:
        raise MotiveCsvError(path, "missing header rows: no axis row 'Frame,Time (Seconds),...' found",
                             rows[-1][0])
    line_axis, axis_row, j_axis = axis
    for label in ("Type", "Name", "ID"):
        if label not in labelled:
            raise MotiveCsvError(path, f"missing header row ',{label},...' above the axis row", line_axis)
    if component is None:
        raise MotiveCsvError(path, "missing header row: the component row (Rotation, Position, ...) must be "
                                   "directly above the axis row", line_axis)
    return meta, line0, labelled, component, (line_axis, axis_row), j_axis + 1


def _meta_float(path: Path, meta: dict, key: str, line: int) -> float:
    """Metadata value ``key`` as a positive finite float."""
    try:
        v = float(meta[key])
    except KeyError:
        raise MotiveCsvError(path, f"metadata lacks {key!r}", line) from None
    except ValueError:
        raise MotiveCsvError(path, f"metadata {key!r} is not a number: {meta[key]!r}", line) from None
    if not (math.isfinite(v) and v > 0):
        raise MotiveCsvError(path, f"metadata {key!r} must be positive, got {meta[key]!r}", line)
    return v


def _rigid_body_columns(path: Path, labelled, component, axis, rigid_body: str, euler: bool) -> _Columns:
    """Column indices of ``rigid_body``'s rotation, position and mean marker error."""
    (_, types), (l_name, names), (_, ids) = labelled["Type"], labelled["Name"], labelled["ID"]
    _, comps = component
    l_axis, axes = axis
    width = len(axes)
    bodies: list[str] = []
    cols: dict[tuple[str, str], int] = {}
    rb_id = ""
    for j in range(2, width):
        if _cell(types, j) != "Rigid Body":
            continue
        name = _cell(names, j)
        if name not in bodies:
            bodies.append(name)
        if name == rigid_body:
            key = (_cell(comps, j), _cell(axes, j))
            if key in cols:
                raise MotiveCsvError(path, f"rigid body {rigid_body!r} has two {key[0]} {key[1]} columns "
                                           f"({cols[key] + 1} and {j + 1})", l_axis)
            cols[key] = j
            rb_id = _cell(ids, j)
    if rigid_body not in bodies:
        avail = ", ".join(repr(b) for b in bodies) if bodies else "none"
        raise MotiveCsvError(path, f"rigid body {rigid_body!r} not found; available rigid bodies: {avail}", l_name)
    if euler and ("Rotation", "W") in cols:
        raise MotiveCsvError(path, f"the metadata declares Euler angles (Rotation Type) but rigid body {rigid_body!r} "
                                   f"has a Rotation W column ({cols[('Rotation', 'W')] + 1}): a quaternion export? "
                                   "(its W would be ignored)", l_axis)
    rot_axes = ("X", "Y", "Z") if euler else ("X", "Y", "Z", "W")
    need = [("Rotation", a) for a in rot_axes] + [("Position", a) for a in ("X", "Y", "Z")]
    missing = [f"{c} {a}" for c, a in need if (c, a) not in cols]
    if missing:
        raise MotiveCsvError(path, f"rigid body {rigid_body!r} lacks columns: {', '.join(missing)}", l_axis)
    err = cols.get(("Mean Marker Error", ""), cols.get(("Marker Error", "")))
    return _Columns(rot=tuple(cols[("Rotation", a)] for a in rot_axes),
                    pos=tuple(cols[("Position", a)] for a in ("X", "Y", "Z")), err=err, rb_id=rb_id)


def _rotation_type(path: Path, meta: dict, line: int) -> str:
    """"Quaternion" or the Euler order of the Rotation Type metadata."""
    raw = meta.get("Rotation Type")
    if raw is None:
        raise MotiveCsvError(path, "metadata lacks 'Rotation Type'", line)
    text = raw.strip()
    if text.lower() == "quaternion":
        return "Quaternion"
    order = text.upper().removeprefix("EULER").strip(" _-")
    if order in ROTATION_ORDERS:
        return order
    raise MotiveCsvError(path, f"unknown Rotation Type {raw!r}; expected Quaternion or an Euler order "
                               f"({', '.join(ROTATION_ORDERS)})", line)


def _length_scale(path: Path, meta: dict, line: int) -> float:
    """Metres per unit of the Length Units metadata."""
    raw = meta.get("Length Units")
    if raw is None:
        raise MotiveCsvError(path, "metadata lacks 'Length Units'", line)
    scale = LENGTH_UNITS.get(raw.strip().lower())
    if scale is None:
        raise MotiveCsvError(path, f"unknown Length Units {raw!r}; expected Meters, Centimeters or Millimeters",
                             line)
    return scale
