"""Shared helpers: small cases built in code, so tests do not depend on the bundled files' resolution."""
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def tank_case(width=0.4, depth=0.2, dp=0.01, water_width=None, end_time=0.5, **sections) -> dict:
    """A closed-bottom tank of `width`, water `depth` deep over `water_width` from the left wall."""
    raw = {
        "name": "tank",
        "end_time": end_time,
        "numerics": {"dp": dp},
        "geometry": {
            "walls": [{"name": "tank", "points": [[0.0, 2 * depth + 0.1], [0.0, 0.0], [width, 0.0], [width, 2 * depth + 0.1]]}],
            "water": [{"box": [0.0, 0.0, water_width or width, depth]}],
        },
        "output": {"interval": min(0.05, end_time)},
    }
    for key, value in sections.items():
        raw.setdefault(key, {}).update(value)
    return raw


@pytest.fixture
def tmp_renders(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path
