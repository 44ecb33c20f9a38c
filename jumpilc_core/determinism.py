"""Machine-independent floating point: every CPU-dispatched numerical kernel a run uses is pinned (issue 39).

Imported first by ``jumpilc_core/__init__.py``, before numpy, scipy, MuJoCo, numba or PIQP load. The sources of
machine dependence, each measured by bitwise comparison of a 20-trial learning run under settings that emulate
another CPU:

* PIQP (the learner's QP) loads one of three builds by CPUID (``piqp_python_avx512``, ``_avx2`` or the baseline);
  pinned by giving ``piqp/__init__.py`` a fixed ``piqp.instruction_set`` before piqp is imported.
* OpenBLAS in numpy and scipy (DYNAMIC_ARCH) picks its kernels by CPUID; pinned by ``OPENBLAS_CORETYPE`` (read
  when the library loads) and one thread.
* glibc's libm selects its sin, cos, exp, log, pow, atan2, ... by CPU (an FMA build on AVX2+FMA CPUs); MuJoCo and
  the numba kernels call it. Every x86-64-v3 CPU selects the FMA build; the SSE2 build can be forced on any CPU
  only through ``GLIBC_TUNABLES`` at process start (:func:`reexec_if_unpinned`).
* numpy's own SIMD dispatch (AVX-512 code elsewhere); pinned by ``NPY_DISABLE_CPU_FEATURES``.

Not sources: numba's target CPU (it contracts nothing without fastmath), BLAS threads at these sizes, Dask
against in-process, PYTHONHASHSEED. ``JUMPILC_FP`` chooses the reference: ``x86-64-v3`` (default; AVX2 + FMA:
this machine's numbers) or ``x86-64-v2`` (any CPU numpy runs on; other numbers) or ``off``. What stays
machine-dependent: the glibc version (the OS image), other CPU architectures, the locked package versions; and a
chaotic run (one that lands badly and keeps going) moves with any change of the arithmetic, pinned or not.
:func:`check` says, once per process, whether this process is pinned (a warning; ``JUMPILC_FP_STRICT=1``: an error).
"""

from __future__ import annotations

import hashlib
import os
import struct
import sys
import types
import warnings

MODES = {
    "x86-64-v3": {"OPENBLAS_CORETYPE": "Haswell", "OPENBLAS_NUM_THREADS": "1",
                  "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR"},
    "x86-64-v2": {"OPENBLAS_CORETYPE": "Nehalem", "OPENBLAS_NUM_THREADS": "1",
                  "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR",
                  "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4"},
}
PIQP_BUILD = {"x86-64-v3": "piqp.piqp_python_avx2", "x86-64-v2": "piqp.piqp_python"}
LIBM_FINGERPRINT = {"x86-64-v3": "458cb0177ee356c0", "x86-64-v2": "47d94df11fe61f22"}
"""sha256[:16] of :func:`libm_fingerprint` under glibc 2.36 (Debian 12): its FMA build (v3) / SSE2 build (v2)."""

MODE = os.environ.get("JUMPILC_FP", "x86-64-v3")


def _cpu_flags() -> set[str]:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def _merge_tunables(old: str, new: str) -> str:
    parts = [p for p in old.split(":") if p and not p.startswith("glibc.cpu.hwcaps=")]
    return ":".join(parts + [new])


def pin(mode: str = MODE) -> None:
    """Set the pinned environment (this process's later library loads and every child: Dask workers) and PIQP's build."""
    global MODE
    if mode == "off":
        return
    if mode not in MODES:
        raise ValueError(f"JUMPILC_FP={mode!r}: one of {', '.join(MODES)} or off")
    if mode == "x86-64-v3" and not {"avx2", "fma"} <= _cpu_flags():
        warnings.warn("jumpilc: this CPU lacks AVX2/FMA; results cannot match the x86-64-v3 reference "
                      "(run with JUMPILC_FP=x86-64-v2 for the portable reference)", RuntimeWarning, stacklevel=2)
        mode = MODE = "x86-64-v2"
    for k, v in MODES[mode].items():
        os.environ[k] = _merge_tunables(os.environ.get(k, ""), v) if k == "GLIBC_TUNABLES" else v
    if "piqp" not in sys.modules:
        shim = types.ModuleType("piqp.instruction_set")
        shim.avx2, shim.avx512f = mode == "x86-64-v3", False
        sys.modules["piqp.instruction_set"] = shim


def libm_fingerprint(n: int = 20000) -> str:
    """A hash of libm's sin, cos, exp, log, pow, atan2 at n fixed arguments: tells the libm build (and glibc)."""
    import math

    h = hashlib.sha256()
    s = 88172645463325252
    for _ in range(n):
        s ^= (s << 13) & 0xFFFFFFFFFFFFFFFF
        s ^= s >> 7
        s ^= (s << 17) & 0xFFFFFFFFFFFFFFFF
        x = ((s >> 11) / 9007199254740992.0 - 0.5) * 20
        h.update(struct.pack("<6d", math.sin(x), math.cos(x), math.exp(x), math.log(abs(x) + 1e-3),
                             math.pow(abs(x) + 1e-3, 0.37), math.atan2(x, 0.7)))
    return h.hexdigest()[:16]


def _openblas_cores() -> dict[str, str]:
    import ctypes
    import glob

    import numpy
    import scipy

    out = {}
    for d in (numpy.__file__, scipy.__file__):
        libs = os.path.join(os.path.dirname(os.path.dirname(d)), os.path.basename(os.path.dirname(d)) + ".libs")
        for lib in glob.glob(os.path.join(libs, "*openblas*")):
            cdll = ctypes.CDLL(lib)
            for name in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename", "openblas_get_corename"):
                f = getattr(cdll, name, None)
                if f is not None:
                    f.restype = ctypes.c_char_p
                    out[os.path.basename(lib)] = f().decode()
                    break
    return out


def state() -> dict:
    """What this process actually runs: OpenBLAS kernels, PIQP build, libm fingerprint, numpy's dispatch."""
    import numpy
    import piqp
    from numpy._core._multiarray_umath import __cpu_features__ as feats

    return {"mode": MODE, "openblas": _openblas_cores(), "piqp": piqp.SparseSolver.__module__,
            "libm": libm_fingerprint(), "numpy_x86_v3": bool(feats.get("X86_V3")),
            "numpy_x86_v4": bool(feats.get("X86_V4"))}


def problems(st: dict | None = None) -> list[str]:
    """Why this process would not reproduce the reference machine's results (empty: pinned)."""
    if MODE == "off":
        return []
    st = st or state()
    want = MODES[MODE]
    bad = [f"OpenBLAS {k} runs {v} kernels, not {want['OPENBLAS_CORETYPE']} (numpy was imported before "
           f"jumpilc_core; set OPENBLAS_CORETYPE={want['OPENBLAS_CORETYPE']} at start)"
           for k, v in st["openblas"].items() if v.lower() != want["OPENBLAS_CORETYPE"].lower()]
    if st["piqp"] != PIQP_BUILD[MODE]:
        bad.append(f"PIQP runs {st['piqp']}, not {PIQP_BUILD[MODE]} (piqp imported before jumpilc_core)")
    if st["libm"] != LIBM_FINGERPRINT[MODE]:
        bad.append(f"libm fingerprint {st['libm']} is not the reference's {LIBM_FINGERPRINT[MODE]} "
                   "(another glibc, or GLIBC_TUNABLES not in the start environment)")
    if st["numpy_x86_v4"] or (MODE == "x86-64-v2" and st["numpy_x86_v3"]):
        bad.append("numpy's SIMD dispatch is not pinned (numpy imported before jumpilc_core)")
    return bad


_CHECKED: dict = {}


def check(strict: bool | None = None) -> dict:
    """:func:`state` (once per process), warning (``JUMPILC_FP_STRICT=1``: raising) if the process is not pinned."""
    if _CHECKED:
        return _CHECKED
    st = state()
    _CHECKED.update(st)
    bad = problems(st)
    if bad:
        msg = "jumpilc: results may differ from other machines: " + "; ".join(bad)
        if strict if strict is not None else os.environ.get("JUMPILC_FP_STRICT") == "1":
            raise RuntimeError(msg)
        warnings.warn(msg, RuntimeWarning, stacklevel=2)
    return st


def reexec_if_unpinned() -> None:
    """For command-line entry points: restart this process (same argv) if its start environment lacks a pin
    that acts only at start (GLIBC_TUNABLES; OpenBLAS and numpy's if numpy is already loaded). Call first."""
    if MODE == "off" or os.environ.get("_JUMPILC_REEXEC") == "1":
        return
    try:
        with open("/proc/self/environ", "rb") as f:
            start = dict(e.split(b"=", 1) for e in f.read().split(b"\0") if b"=" in e)
    except OSError:
        return
    need = MODES[MODE] if "numpy" in sys.modules else {k: v for k, v in MODES[MODE].items() if k == "GLIBC_TUNABLES"}
    if all(os.environ.get(k, "").encode() == start.get(k.encode()) for k in need):
        return
    os.environ["_JUMPILC_REEXEC"] = "1"
    sys.stdout.flush(); sys.stderr.flush()
    os.execv(sys.executable, [sys.executable, *sys.orig_argv[1:]])


pin()
