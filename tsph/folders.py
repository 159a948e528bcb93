"""Output folders: one helper stamps and creates every run's, sweep's, report's, comparison's and
stress matrix's folder, atomically and uniquely (two started within the same second get one each)."""
from __future__ import annotations

from datetime import datetime
from pathlib import Path

from .errors import FolderError


def new_folder(root: Path, prefix: str = "") -> Path:
    """root/<prefix><YYYYmmdd-HHMMSS>, or with -2, -3, ... appended when that exists already;
    created here (never an existing folder).  A root that cannot be written is bad input."""
    stamp = prefix + datetime.now().strftime("%Y%m%d-%H%M%S")
    root = Path(root)
    try:
        root.mkdir(parents=True, exist_ok=True)
        for k in range(1, 1000):
            path = root / (stamp if k == 1 else f"{stamp}-{k}")
            try:
                path.mkdir()
                return path
            except FileExistsError:
                continue
    except OSError as err:
        raise FolderError(f"output folder {root}: cannot be written ({err.strerror or err})") from None
    raise FolderError(f"output folder {root}: 999 folders stamped {stamp} exist already")


def free_folder(path: Path, given: bool = False) -> Path:
    """A folder for derived outputs that never lands on earlier ones: `path` itself when it does
    not exist or is empty, else path-2, path-3, ... (created).  A folder the user `given`
    explicitly that holds files is refused instead (one line)."""
    path = Path(path)
    if given:
        if path.is_dir() and any(path.iterdir()):
            raise FolderError(f"--out {path}: the folder is not empty; choose another (nothing there is overwritten)")
        candidates = [path]
    else:
        candidates = [path] + [path.with_name(f"{path.name}-{k}") for k in range(2, 1000)]
    try:
        for candidate in candidates:
            if not candidate.exists() or (candidate.is_dir() and not any(candidate.iterdir())):
                candidate.mkdir(parents=True, exist_ok=True)
                return candidate
    except OSError as err:
        raise FolderError(f"output folder {path}: cannot be written ({err.strerror or err})") from None
    raise FolderError(f"output folder {path}: 999 such folders exist already")
