"""The hardware loop's fast paths give what their plain counterparts give: numeric CSV text through the C library
(numeric_csv), the robot-log reader's one-pass read, the npz cache, the compiled clock search, and the array-wise
joint mapping and reference clock of the command CSV."""

import numpy as np
import pytest

from jumpilc_core import control, ilc
from jumpilc_core.experiments import REFERENCES
from jumpilc_core.hardware import checks
from jumpilc_core.io import files, mocap, numeric_csv
from jumpilc_core.io.mocap import clock, robot_log
from jumpilc_core.model import legs


def _values(seed=0, rows=40, cols=6):
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(rows, cols)) * 10.0 ** rng.integers(-300, 300, size=(rows, cols))
    v[0, :5] = [0.0, -0.0, 1.0, 2.5, 5e-324]  # signed zero, an integer, a subnormal
    v[1, :3] = [np.pi, -1e-5, 123456789012345678.0]
    return v


@pytest.mark.parametrize("fmt", ["%.17g", "%.9g", "%g", "%.3e", "%.2f", "%a"])
def test_formatted_rows_are_the_bytes_python_formats(fmt):
    v = _values()
    v[2, :3] = [np.nan, -np.nan, -np.inf]  # non-finite: Python's spelling ("nan", never "-nan")
    if fmt == "%.2f":
        v = np.clip(v, -1e20, 1e20)  # a long %f falls back to Python: the same bytes either way
    line = ",".join([fmt] * v.shape[1]) + "\n"
    assert numeric_csv.format_numeric_rows(v, fmt) == "".join(line % tuple(r) for r in v.tolist()).encode()


def test_parsed_rows_are_pythons_floats_and_any_other_text_is_left_to_the_row_reader():
    v = _values(1)
    text = numeric_csv.format_numeric_rows(v, "%.17g")
    back = numeric_csv.plain_numeric_rows(b"head,er\n" + text, 8, v.shape[1])
    assert back.shape == v.shape and np.array_equal(back, v, equal_nan=False)
    cells = [c for row in text.decode().splitlines() for c in row.split(",")]
    assert np.array_equal(back.ravel(), np.array([float(c) for c in cells]))
    assert np.array_equal(numeric_csv.plain_numeric_rows(b"1,2\n3,4", 0, 2), [[1, 2], [3, 4]])  # no last line end
    for text in (b"1,2\n\n3,4\n", b"1,\n2,3\n", b"1,2\n3\n", b"1,2,3\n", b"1, 2\n", b"0x1p3,2\n", b"1e,2\n",
                 b"1,2\r\n", b'"1",2\n', b"nan,2\n", b"1,2\n,\n", b"--1,2\n"):
        assert numeric_csv.plain_numeric_rows(text, 0, 2) is None, text


def test_the_robot_log_reader_reads_a_plain_file_in_one_pass_as_row_by_row(tmp_path, monkeypatch):
    rng = np.random.default_rng(2)
    n = 300
    rl = mocap.RobotLog(t=np.arange(n) * 1e-3, q=rng.normal(size=(n, 12)), qd=rng.normal(size=(n, 12)),
                        tau=rng.normal(size=(n, 12)), tau_cmd=rng.normal(size=(n, 12)),
                        foot_force_z=rng.normal(size=(n, 4)), phase=rng.integers(0, 4, n))
    path = mocap.write_robot_log(tmp_path / "robot.csv", rl)
    fast = mocap.read_robot_log(path)
    monkeypatch.setattr(robot_log, "_read_plain", lambda p: None)
    slow = mocap.read_robot_log(path)
    for k in ("t", "q", "qd", "tau", "tau_cmd", "foot_force_z", "phase", "lines"):
        assert np.array_equal(getattr(fast, k), getattr(slow, k)), k
        assert np.array_equal(getattr(fast, k), getattr(rl, k)) or k == "lines", k
    assert fast.meta == slow.meta
    monkeypatch.undo()
    # a bad cell is named by the row reader, as before
    text = path.read_text().splitlines()
    cells = text[5].split(",")
    cells[1] = "oops"
    text[5] = ",".join(cells)
    path.write_text("\n".join(text) + "\n")
    with pytest.raises(mocap.RobotLogError, match=r"robot.csv:6: column 'q_FR_hip_joint': 'oops"):
        mocap.read_robot_log(path)


def test_the_npz_cache_gives_a_rewritten_file_new_arrays_and_callers_their_own_copies(tmp_path):
    path = tmp_path / "a.npz"
    files.atomic_write_npz(path, {"x": np.arange(3.0)})
    first = files.read_npz(path)
    first["x"][:] = -1.0  # the caller's copy
    assert np.array_equal(files.read_npz(path)["x"], [0, 1, 2])
    files.atomic_write_npz(path, {"x": np.arange(4.0)}, overwrite=True)
    assert np.array_equal(files.read_npz(path)["x"], [0, 1, 2, 3])
    path.write_bytes(path.read_bytes()[:40])  # damaged in place
    with pytest.raises(files.FileContentError, match="a.npz: cannot read this npz"):
        files.read_npz(path)


def _costs_numpy(take_t, base_z, pitch, t_robot, bx, bz, calf, force, grid):
    """The clock search's mismatch per offset, re-derived with NumPy's interp and lstsq (no shared code)."""
    plain, full = np.full(len(grid), np.inf), np.full(len(grid), np.inf)
    for i, d in enumerate(grid):
        t = t_robot + d
        if t[0] < take_t[0] or t[-1] > take_t[-1]:
            continue
        th = np.interp(t, take_t, pitch)
        r = np.interp(t, take_t, base_z) - (np.sin(th) * bx - np.cos(th) * bz)
        plain[i] = np.sqrt(np.mean((r - r.mean()) ** 2))
        A = np.column_stack([np.ones_like(r), np.cos(th + calf)] + ([force] if force is not None else []))
        res = r - A @ np.linalg.lstsq(A, r, rcond=None)[0]
        full[i] = np.sqrt(np.mean(res ** 2))
    return plain, full


@pytest.mark.parametrize("with_force", [True, False])
def test_the_compiled_clock_search_gives_the_mismatch_numpy_gives(with_force):
    rng = np.random.default_rng(3)
    take_t = np.arange(0, 1.5, 1 / 120) + rng.normal(0, 1e-4, 180)
    take_t.sort()
    base_z, pitch = 0.3 + 0.02 * np.sin(5 * take_t), 0.1 * np.cos(3 * take_t)
    t_robot = np.arange(0.4, 0.8, 1e-3)
    n = len(t_robot)
    bx, bz, calf = rng.normal(0, 0.05, n), -0.3 + rng.normal(0, 0.01, n), rng.normal(-1, 0.1, n)
    force = rng.normal(1, 0.2, n) if with_force else None
    grid = np.arange(-0.5, 0.5 + 1e-9, 0.01)
    got = clock._costs(take_t, base_z, pitch, t_robot, bx, bz, calf, force, grid)
    want = _costs_numpy(take_t, base_z, pitch, t_robot, bx, bz, calf, force, grid)
    for g, w in zip(got, want):
        assert np.array_equal(np.isinf(g), np.isinf(w)) and np.isfinite(w).sum() > 10
        assert np.allclose(g[np.isfinite(w)], w[np.isfinite(w)], rtol=1e-9, atol=1e-12)


def test_the_command_csvs_joint_mapping_and_reference_clock_array_wise_are_the_sample_by_sample_ones():
    q = np.random.default_rng(4).normal(size=(50, 4))
    rows = checks.joint_rows(q)
    assert np.array_equal(rows, np.stack([legs.sagittal_to_joints(r) for r in q]))
    assert np.array_equal(np.signbit(rows), np.signbit(np.stack([legs.sagittal_to_joints(r) for r in q])))  # -0.0
    cmd = ilc.Start.from_reference(REFERENCES / "fwd60.npz").command
    t = np.arange(0, cmd.t_ref[-1] + 1e-9, 1e-3)
    t_c = cmd.t_dc + cmd.t_sc
    for lead in (0.0, 0.02, 0.05):
        tc, rate = control.reference_clock(t, cmd, lead)
        want = np.array([control.kernels._reference_clock(x, t_c, cmd.t_fl, lead) if x >= t_c else (x, 1.0) for x in t])
        assert np.array_equal(tc, want[:, 0]) and np.array_equal(rate, want[:, 1])


def test_under_a_locale_with_a_decimal_comma_the_rows_are_formatted_by_python(monkeypatch):
    v = _values()[:3]
    want = numeric_csv.format_numeric_rows(v, "%.17g")

    def no_c(*args):
        raise AssertionError("strfromd follows LC_NUMERIC: not to be used under a decimal comma")

    monkeypatch.setattr(numeric_csv, "_format", no_c)
    monkeypatch.setattr(numeric_csv.locale, "localeconv", lambda: {"decimal_point": ","})
    assert numeric_csv.format_numeric_rows(v, "%.17g") == want
