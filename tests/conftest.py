"""Shared helpers: small cases built in code, so tests do not depend on the bundled files' resolution."""
import sys
from pathlib import Path

import pytest

from tsph.studies import stress

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def tank_case(width=0.4, depth=0.2, dp=0.01, water_width=None, end_time=0.5, **sections) -> dict:
    """A closed-bottom tank of `width`, water `depth` deep over `water_width` from the left wall."""
    return stress.tank_case(depth, width, dp, end_time=end_time, water_width=water_width,
                            interval=min(0.05, end_time), **sections)


@pytest.fixture
def tmp_renders(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path
