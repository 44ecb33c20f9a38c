"""Offscreen rendering is optional: whether MuJoCo's GL backend can load, settled before MuJoCo loads (issue 43).

Physics needs no GL; only pictures of the 3D robot (strobe snapshots, videos: :mod:`jumpilc_core.viz.render`,
:mod:`jumpilc_core.viz.video`) do. ``MUJOCO_GL=osmesa`` (or ``egl``), set for every test and notebook, makes
``import mujoco`` load that backend's library, and on a machine without it (no libOSMesa) the import itself
failed ("'NoneType' object has no attribute 'glGetError'"), taking every module that simulates with it.

Imported by ``jumpilc_core/__init__.py`` right after :mod:`jumpilc_core.determinism` (before anything loads
MuJoCo), :func:`probe` loads the backend's library the way PyOpenGL will (``ctypes``): if it cannot, it sets
``MUJOCO_GL=disable`` for this process and its children (MuJoCo then loads no GL at all) and records why
in ``JUMPILC_OFFSCREEN_MISSING``. :func:`available` says whether pictures can be made;
:func:`require` raises :class:`RenderingUnavailable` with :data:`MESSAGE` (the commands that need a picture
stop with it; the tests that need one skip with it). Nothing heavy is imported here.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

MESSAGE = "offscreen rendering needs libOSMesa (apt-get install libosmesa6) or EGL"
"""What a command that needs a picture says, and a test that needs one skips with, when rendering is unavailable."""
LIBRARIES = {"osmesa": "OSMesa", "egl": "EGL"}
"""MUJOCO_GL backend -> the library it loads."""
MISSING = "JUMPILC_OFFSCREEN_MISSING"
"""Environment variable: why the backend could not load (set by :func:`probe`; inherited by child processes)."""


class RenderingUnavailable(RuntimeError):
    """A picture was asked for and offscreen rendering cannot be had (:data:`MESSAGE` and why)."""


def _loads(name: str) -> str | None:
    """None if the shared library ``name`` loads, else why not."""
    found = ctypes.util.find_library(name)
    for candidate in [c for c in (found, f"lib{name}.so", f"lib{name}.so.1", f"lib{name}.so.8") if c]:
        try:
            ctypes.CDLL(candidate)
            return None
        except OSError as e:
            why = str(e)
    return why


def probe() -> None:
    """Disable MuJoCo's GL for this process (and its children) when ``MUJOCO_GL``'s library cannot load."""
    backend = os.environ.get("MUJOCO_GL", "").strip().lower()
    if backend not in LIBRARIES or "mujoco" in sys.modules:
        return
    why = _loads(LIBRARIES[backend])
    if why is not None:
        os.environ[MISSING] = f"MUJOCO_GL={backend}: {why}"
        os.environ["MUJOCO_GL"] = "disable"


def available() -> bool:
    """Whether offscreen pictures can be made: a GL backend chosen (osmesa, egl, glfw ...) and loadable."""
    return not os.environ.get(MISSING) and os.environ.get("MUJOCO_GL", "").strip().lower() not in (
        "", "disable", "disabled", "off", "false", "0")


def why() -> str:
    """Why rendering is unavailable, in words (empty if it is available)."""
    if available():
        return ""
    return os.environ.get(MISSING) or f"MUJOCO_GL is {os.environ.get('MUJOCO_GL', 'unset')!r}"


def require() -> None:
    """Raise :class:`RenderingUnavailable` (:data:`MESSAGE` and :func:`why`) unless offscreen rendering is available."""
    if not available():
        raise RenderingUnavailable(f"{MESSAGE} ({why()})")


def use_osmesa_if_headless() -> None:
    """On a machine without a display, choose ``MUJOCO_GL=osmesa`` (if nothing chose a backend and MuJoCo is not
    loaded yet) and probe it: what ``jumpilc video`` does before it renders."""
    if ("MUJOCO_GL" not in os.environ and "mujoco" not in sys.modules
            and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))):
        os.environ["MUJOCO_GL"] = "osmesa"
        probe()


probe()
