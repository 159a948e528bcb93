"""The stability matrix's fast subset, its energy bookkeeping and its judges."""
import csv
import re

import numpy as np
import pytest

from tsph.cli import main
from tsph.studies.stress import Record, elastic_energy, energy_does_not_grow, run_stress


def test_tait_elastic_energy_is_the_integral_of_p_over_rho_squared():
    rho0, b, gamma = 1000.0, 1e5, 7.0
    for drho in (-5.0, 3.0, 12.0):
        rho = np.linspace(rho0, rho0 + drho, 20001)
        p = b * ((rho / rho0) ** gamma - 1.0)
        f = p / rho**2
        integral = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(rho)))  # trapezoid
        assert elastic_energy(np.array([drho]), rho0, b, gamma)[0] == pytest.approx(integral, rel=1e-6)
    assert elastic_energy(np.array([0.0]), rho0, b, gamma)[0] == 0.0


def test_energy_judge_flags_growth():
    rec = Record(energy=[{"total": 100.0, "potential": 100.0}, {"total": 99.0, "potential": 98.0}])
    assert energy_does_not_grow(rec, None) is None
    rec.energy.append({"total": 101.0, "potential": 99.0})
    assert "grew by 1.00 %" in energy_does_not_grow(rec, None)


@pytest.mark.slow
def test_quick_stress_matrix_passes_on_the_defaults(tmp_path):
    folder, rows = run_stress(tmp_path, quick=True, threads=2, log=lambda s: None)
    assert [r["result"] for r in rows] == ["PASS"] * len(rows), [(r["run"], r["failure"]) for r in rows]
    # the tank stays still, in its walls, without gaining energy, and its bed carries the weight
    # of the water: the force-based bed pressure is reported next to the particles' profile
    found = re.search(r"force on the bed ([-+][\d.]+) %, from the particles' pressure profile ([-+][\d.]+) %",
                      rows[0]["notes"])
    force, profile = float(found[1]), float(found[2])
    assert abs(force) < 2.0 and profile > force
    names = " | ".join(r["run"] for r in rows)
    assert all(k in names for k in ("tank at rest", "dam break, default", "obstacle", "run-up case 4"))
    table = list(csv.DictReader(open(folder / "stress.csv")))
    assert len(table) == len(rows) and all(float(r["wall_time_s"]) > 0 for r in table)
    dam = next(r for r in rows if r["run"] == "dam break, default")
    assert dam["energy_change_pct_of_mgy"] <= 0.5  # viscosity and diffusion only take energy out


def test_stress_exits_nonzero_when_a_run_fails(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    import tsph.studies.stress as stress

    def failing(rec, sim):
        return "made to fail"

    original = stress.matrix
    monkeypatch.setattr(stress, "matrix", lambda quick: [dict(r, judges=[failing]) for r in original(quick)][:1])
    assert main(["stress", "--quick", "--threads", "2"]) == 1
