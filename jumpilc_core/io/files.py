"""Atomic file writes, the code version stamp, paths confined to a folder and a folder's lock (every writer's)."""

from __future__ import annotations

import fcntl
import io
import json
import os
import subprocess
import tempfile
import zipfile
import zlib
from collections import OrderedDict
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path

import numpy as np


def atomic_write_bytes(path: str | os.PathLike, data: bytes, overwrite: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically (temp file + rename); refuse an existing file unless ``overwrite``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not overwrite and path.exists():
        raise FileExistsError(f"{path} exists and is never overwritten")
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600 files; use the usual permissions
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        if not overwrite:
            os.link(tmp, path)  # fails if path appeared meanwhile
            os.unlink(tmp)
        else:
            os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def remove_stale_temps(folder: str | os.PathLike) -> list[Path]:
    """Remove the temporary files (``.NAME.XXXX.tmp``) that :func:`atomic_write_bytes` calls killed in the middle of a
    write left in ``folder`` (and below); the removed paths. Call it only while holding the folder's lock."""
    out = []
    for p in Path(folder).rglob(".*.tmp"):
        if p.is_file():
            p.unlink()
            out.append(p)
    return out


def bytes_digest(data: bytes) -> str:
    """sha256 (16 hex) of some bytes."""
    import hashlib

    return hashlib.sha256(data).hexdigest()[:16]


def content_digest(path: str | os.PathLike) -> str:
    """sha256 (16 hex) of a file's bytes."""
    return bytes_digest(Path(path).read_bytes())


class FileContentError(ValueError):
    """A file that exists but cannot be read as what it should be (damaged, cut, another format); names the file."""


class FolderBusy(RuntimeError):
    """Another process holds a folder's lock (:func:`folder_lock`); the message names the folder."""


def inside(folder: str | os.PathLike, rel: str, where: str) -> Path:
    """``folder / rel`` for a path ``rel`` that a file of ``folder`` records (``where`` names that file and field).

    The path must be relative and stay inside ``folder`` once symbolic links are resolved: an absolute path,
    a ``..`` or a link out of the folder is a :class:`FileContentError` naming ``where`` and the value (a run
    reads only its own files, whatever its config says).
    """
    folder = Path(folder)
    p = Path(str(rel))
    if not str(rel) or p.is_absolute() or ".." in p.parts:
        raise FileContentError(f"{where}: {str(rel)!r} is not a path inside {folder} (a run reads only its own "
                               "files: a relative path without '..')")
    full = folder / p
    root, real = folder.resolve(), full.resolve()
    if real != root and root not in real.parents:
        raise FileContentError(f"{where}: {str(rel)!r} leads out of {folder} (to {real}, through a symbolic link); "
                               "a run reads only its own files")
    return full


_HELD: dict[Path, list] = {}
"""The folders this process holds the lock of: resolved path -> [file descriptor, depth] (re-entrant)."""


@contextmanager
def folder_lock(folder: str | os.PathLike):
    """Hold ``folder``'s exclusive lock for the block (an ``flock`` on the folder itself: no file is made).

    Another process holding it is a :class:`FolderBusy` naming the folder, raised at once (no waiting); the
    same process may take it again inside the block (re-entrant). The lock ends with the process, so a
    killed command leaves none behind.
    """
    key = Path(folder).resolve()
    if key in _HELD:
        _HELD[key][1] += 1
        try:
            yield
        finally:
            _HELD[key][1] -= 1
        return
    fd = os.open(key, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise FolderBusy(f"{folder}: another jumpilc command is working on this run folder now (it holds the "
                         "folder's lock); wait until it has finished, then run this command again") from None
    _HELD[key] = [fd, 1]
    try:
        yield
    finally:
        del _HELD[key]
        os.close(fd)  # releases the lock


NPZ_ERRORS = (zipfile.BadZipFile, zlib.error, EOFError, ValueError, OSError, KeyError)
"""What reading a damaged npz raises (a missing file, FileNotFoundError, is an OSError too: catch it first)."""


def damaged_npz(path: str | os.PathLike, error: BaseException) -> FileContentError:
    """The error to raise for the damaged npz at ``path`` that raised ``error``."""
    return FileContentError(f"{path}: cannot read this npz ({error}); the file is damaged or not one jumpilc wrote")


NPZ_CACHE_BYTES = 256 * 2 ** 20
"""Bytes of arrays :func:`read_npz` keeps in memory (per process): a learning run reads its trial logs and commands
again at each trial (the hardware loop: every ingest resumes the run from its folder)."""

_npz_cache: OrderedDict = OrderedDict()  # file version (stat_key) -> arrays, least recently used first


def stat_key(path: str | os.PathLike) -> tuple:
    """A file's version: device, inode, size, modification and change times (ns). An atomic write (a rename) or any
    edit gives a new one."""
    st = os.stat(path)
    return st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns


def read_npz(path: str | os.PathLike) -> dict:
    """Every array of the npz at ``path`` (read eagerly; copies the caller owns); :class:`FileContentError` naming
    the file if it is damaged.

    The arrays of the files read last (up to :data:`NPZ_CACHE_BYTES`) are kept, keyed by the file's version
    (:func:`stat_key`): the same version is not parsed again, a rewritten file is.
    """
    key = stat_key(path)  # FileNotFoundError as raised
    hit = _npz_cache.get(key)
    if hit is None:
        try:
            with np.load(path, allow_pickle=False) as z:
                hit = {k: z[k] for k in z.files}
        except NPZ_ERRORS as e:
            raise damaged_npz(path, e) from None
        _npz_cache[key] = hit
        while len(_npz_cache) > 1 and sum(a.nbytes for d in _npz_cache.values() for a in d.values()) > NPZ_CACHE_BYTES:
            _npz_cache.popitem(last=False)
    else:
        _npz_cache.move_to_end(key)
    return {k: a.copy() for k, a in hit.items()}


def read_json(path: str | os.PathLike):
    """The JSON document at ``path``; :class:`FileContentError` naming the file and the line if it is damaged."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise FileContentError(f"{path}:{e.lineno}: not valid JSON ({e.msg}); the file is damaged or was edited") \
            from None
    except UnicodeDecodeError as e:
        raise FileContentError(f"{path}: not a UTF-8 text file ({e.reason} at byte {e.start})") from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_json(path: str | os.PathLike, obj, overwrite: bool = True) -> Path:
    """Write ``obj`` as indented JSON, atomically."""
    return atomic_write_bytes(path, (json.dumps(obj, indent=2, sort_keys=True, default=json_default) + "\n").encode(),
                              overwrite=overwrite)


def atomic_write_npz(path: str | os.PathLike, arrays: dict, overwrite: bool = True) -> Path:
    """Write an npz of ``arrays`` atomically, stored without compression.

    Deflate saved under 20 % on a trial log (1.46 -> 1.19 MB: float data) and took 36 ms, more than the
    simulated trial itself; stored, the write takes about 3 ms and the read a third of the time (issue 14).
    """
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return atomic_write_bytes(path, buf.getvalue(), overwrite=overwrite)


def atomic_write_npy(path: str | os.PathLike, array, overwrite: bool = True) -> Path:
    """Write one float array as ``.npy`` atomically."""
    buf = io.BytesIO()
    np.save(buf, np.asarray(array, float))
    return atomic_write_bytes(path, buf.getvalue(), overwrite=overwrite)


def json_default(o):
    """numpy scalars and arrays, paths: as JSON values (``json.dumps(..., default=json_default)``)."""
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o)}")


def to_json(obj) -> str:
    """JSON text of ``obj`` (numpy values allowed), keys sorted."""
    return json.dumps(obj, sort_keys=True, default=json_default)


@lru_cache(maxsize=1)
def code_version() -> str:
    """The package version plus the git commit (and '.dirty' if the code differs from it) in a checkout."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        v = version("jumpilc")
    except PackageNotFoundError:
        v = "0+unknown"
    root = Path(__file__).resolve().parents[2]
    try:
        sha = subprocess.run(["git", "-C", str(root), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                             text=True, timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no", "--",
                                "jumpilc_core", "pyproject.toml", "environment.lock"],
                               capture_output=True, text=True, timeout=5).stdout.strip()  # code, not data
        return f"{v}+g{sha}{'.dirty' if dirty else ''}"
    except (OSError, subprocess.SubprocessError):
        return v
