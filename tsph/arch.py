"""One switch between CPU threads and the GPU: map the user's --arch onto `ti.init`.

`ti.gpu` is never used: on a headless machine it may pick a software Vulkan driver or crash.
"gpu" means CUDA.  A demanded GPU that is absent is an error unless fallback is allowed.
"""
from __future__ import annotations

import contextlib
import io
import os

import taichi as ti

from .errors import ArchError

ARCHES = ("cpu", "cuda", "gpu", "vulkan")



def init_taichi(arch: str = "cpu", threads: int | None = None, precision: str = "f32",
                allow_fallback: bool = False, debug: bool = False) -> str:
    """Initialise Taichi; returns the arch actually obtained ("x64", "arm64", "cuda", "vulkan")."""
    if arch not in ARCHES:
        raise ArchError(f"--arch {arch!r}: must be one of {', '.join(ARCHES)}")
    if threads is not None and threads < 1:
        raise ArchError(f"--threads {threads}: must be >= 1")
    if "TI_ARCH" in os.environ:  # Taichi would silently let it override arch=
        del os.environ["TI_ARCH"]
    want = {"cpu": ti.cpu, "cuda": ti.cuda, "gpu": ti.cuda, "vulkan": ti.vulkan}[arch]
    kwargs = dict(default_fp=ti.f64 if precision == "f64" else ti.f32, default_ip=ti.i32,
                  fast_math=True, random_seed=0, debug=debug, log_level=ti.WARN)
    if threads is not None:
        kwargs["cpu_max_num_threads"] = int(threads)
    if want == ti.cpu:
        _quiet_init(arch=ti.cpu, **kwargs)
    elif (missing := missing_driver(want)) is not None:  # ask before Taichi warns, or crashes
        if not allow_fallback:
            raise ArchError(f"--arch {arch}: no {_NAMES[want]} device available ({missing}); "
                            "use --arch cpu or --allow-fallback")
        _quiet_init(arch=ti.cpu, **kwargs)
    else:
        try:
            _quiet_init(arch=want, enable_fallback=False, **kwargs)
        except Exception as err:  # Taichi raises RuntimeError (or worse) when the backend is absent
            if not allow_fallback:
                reason = str(err).strip().splitlines()[-1] if str(err).strip() else type(err).__name__
                raise ArchError(f"--arch {arch}: no {_NAMES[want]} device "
                                f"available ({reason}); use --arch cpu or --allow-fallback") from None
            _quiet_init(arch=ti.cpu, **kwargs)
    return current_arch()


_NAMES = {ti.cuda: "CUDA", ti.vulkan: "Vulkan"}


def _loads(*names: str) -> bool:
    import ctypes

    for name in names:
        try:
            ctypes.CDLL(name)
            return True
        except OSError:
            continue
    return False


def missing_driver(want) -> str | None:
    """Why the GPU backend cannot work here, or None if its driver is present.  Probing
    Vulkan with a loader but no driver segfaults inside Taichi, so check for an ICD first."""
    if want == ti.cuda:
        return None if _loads("libcuda.so.1", "libcuda.so") else "no CUDA driver, libcuda.so, found"
    if not _loads("libvulkan.so.1", "libvulkan.so"):
        return "no Vulkan loader, libvulkan.so, found"
    dirs = ["/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d", "/usr/local/share/vulkan/icd.d"]
    files = [f for var in ("VK_ICD_FILENAMES", "VK_DRIVER_FILES") for f in os.environ.get(var, "").split(":") if f]
    if any(os.path.isfile(f) for f in files) or any(os.path.isdir(d) and os.listdir(d) for d in dirs):
        return None
    return "no Vulkan driver (ICD file) found"


def _quiet_init(**kwargs) -> None:
    """ti.init without its unconditional "[Taichi] Starting on arch=..." print (tsph reports
    the arch it got itself)."""
    with contextlib.redirect_stdout(io.StringIO()):
        ti.init(**kwargs)


def host_real():
    """The NumPy float type matching Taichi's default float (f32 or f64)."""
    import numpy as np

    return np.float64 if ti.lang.impl.get_runtime().default_fp == ti.f64 else np.float32


CPU_ARCHS = ("x64", "arm64")  # what `current_arch` reads on a CPU


def current_arch() -> str:
    return str(ti.lang.impl.current_cfg().arch).split(".")[-1]


def cpu_threads() -> int:
    return int(ti.lang.impl.current_cfg().cpu_max_num_threads)
