"""Output folders: one helper stamps and creates every run's, sweep's, report's, comparison's and
stress matrix's folder, atomically and uniquely (two started within the same second get one each)."""
from __future__ import annotations

from datetime import datetime
from pathlib import Path

from .case import CaseError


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
        raise CaseError(f"output folder {root}: cannot be written ({err.strerror or err})") from None
    raise CaseError(f"output folder {root}: 999 folders stamped {stamp} exist already")
