"""One switch between CPU threads and the GPU: map the user's --arch onto `ti.init`.

`ti.gpu` is never used: on a headless machine it may pick a software Vulkan driver or crash.
"gpu" means CUDA.  A demanded GPU that is absent is an error unless fallback is allowed.
"""
from __future__ import annotations

import os

import taichi as ti

ARCHES = ("cpu", "cuda", "gpu", "vulkan")


class ArchError(RuntimeError):
    """The requested accelerator is not available (one-line message)."""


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
        ti.init(arch=ti.cpu, **kwargs)
    elif want == ti.cuda and not _have_cuda_driver():  # ask before Taichi prints its warnings
        if not allow_fallback:
            raise ArchError(f"--arch {arch}: no CUDA device available (no CUDA driver, libcuda.so, found); "
                            "use --arch cpu or --allow-fallback")
        ti.init(arch=ti.cpu, **kwargs)
    else:
        try:
            ti.init(arch=want, enable_fallback=False, **kwargs)
        except Exception as err:  # Taichi raises RuntimeError (or worse) when the backend is absent
            if not allow_fallback:
                reason = str(err).strip().splitlines()[-1] if str(err).strip() else type(err).__name__
                raise ArchError(f"--arch {arch}: no {arch.upper() if arch != 'gpu' else 'CUDA'} device "
                                f"available ({reason}); use --arch cpu or --allow-fallback") from None
            ti.init(arch=ti.cpu, **kwargs)
    return current_arch()


def _have_cuda_driver() -> bool:
    import ctypes
    import ctypes.util

    for name in ("libcuda.so.1", "libcuda.so", ctypes.util.find_library("cuda")):
        if not name:
            continue
        try:
            ctypes.CDLL(name)
            return True
        except OSError:
            continue
    return False


def current_arch() -> str:
    return str(ti.lang.impl.current_cfg().arch).split(".")[-1]


def cpu_threads() -> int:
    return int(ti.lang.impl.current_cfg().cpu_max_num_threads)
