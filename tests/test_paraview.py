"""ParaView output (tsph.output.paraview), read back with a reader of its own: the standard library's XML
parser and zlib, not meshio, which writes the files."""
import base64
import struct
import xml.etree.ElementTree as ET
import zlib

import numpy as np
import pytest

from tsph import load_case
from tsph.cli import main
from tsph.sph.eos import pressure, tait_b
from tsph.sph.particles import FLUID
from tsph.simulation import Simulation

SETS = ["numerics.dp=0.0146", "end_time=0.04", "output.interval=0.01", "output.vtu_interval=0.02",
        "output.snapshot_interval=0.02"]
TYPES = {"Float64": "d", "Float32": "f", "Int32": "i", "Int64": "q", "UInt8": "B", "Int8": "b"}


def _decode(text: str, dtype: str) -> np.ndarray:
    """A binary DataArray of VTK XML with vtkZLibDataCompressor: a base64 UInt32 header (number of
    blocks, block size, last block's size, each block's compressed size), then the base64 blocks."""
    text = text.strip()
    n_blocks = struct.unpack("<I", base64.b64decode(text[:8])[:4])[0]
    head_len = 4 * ((4 * (3 + n_blocks) + 2) // 3)
    header = struct.unpack(f"<{3 + n_blocks}I", base64.b64decode(text[:head_len]))
    body = base64.b64decode(text[head_len:])
    raw, at = b"", 0
    for size in header[3:]:
        raw += zlib.decompress(body[at:at + size])
        at += size
    return np.frombuffer(raw, dtype=np.dtype(TYPES[dtype]).newbyteorder("<"))


def read_vtu(path) -> tuple[np.ndarray, dict]:
    """(points, point data) of a .vtu file."""
    piece = ET.parse(path).getroot().find("UnstructuredGrid/Piece")
    n = int(piece.get("NumberOfPoints"))

    def array(node):
        values = _decode(node.text, node.get("type"))
        k = int(node.get("NumberOfComponents", "1"))
        return values.reshape(n, k) if k > 1 else values

    points = array(piece.find("Points/DataArray"))
    return points, {d.get("Name"): array(d) for d in piece.find("PointData")}


def test_a_run_writes_a_vtu_series_paraview_opens(tmp_path):
    out = tmp_path / "run"
    sim = Simulation(load_case("dambreak", SETS), threads=2, out_dir=out, render=False)
    assert sim.run().status == "ok"
    sets = [(float(d.get("timestep")), d.get("file")) for d in ET.parse(out / "run.pvd").getroot().iter("DataSet")]
    assert [round(t, 2) for t, _ in sets] == [0.0, 0.02, 0.04] and all((out / f).is_file() for _, f in sets)
    points, data = read_vtu(out / sets[-1][1])  # the final state
    snap = sim.solver.snapshot()
    case = sim.case
    assert set(data) == {"velocity", "speed", "pressure", "density", "kind", "id"}
    assert len(points) == sim.particles.n and np.sum(data["kind"] == FLUID) == sim.particles.n_fluid
    assert np.array_equal(points[:, :2], snap["pos"].astype(np.float64)) and np.all(points[:, 2] == 0)
    assert np.array_equal(data["velocity"][:, :2], snap["vel"].astype(np.float64))
    assert data["speed"] == pytest.approx(np.linalg.norm(snap["vel"], axis=1))
    b = tait_b(case.c0, case.physics.rho0, case.physics.gamma)
    assert data["pressure"] == pytest.approx(pressure(snap["drho"].astype(np.float64), case.physics.rho0, b,
                                                      case.physics.gamma))
    assert data["density"] == pytest.approx(case.physics.rho0 + snap["drho"])
    assert np.array_equal(data["id"], np.arange(sim.particles.n))
    assert "run.pvd" in sim.summary().outputs


def test_export_writes_the_snapshots_as_vtu_and_never_over_an_earlier_export(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["run", "dambreak", "--quiet", "--no-render", "--threads", "2", "--out", str(run),
                 *[f"--set={s}" for s in SETS[:-2]], "--set=output.snapshot_interval=0.02"]) == 0
    assert not (run / "run.pvd").exists()
    assert main(["export", str(run), "--out", str(tmp_path / "pv")]) == 0
    assert "open" in capsys.readouterr().out
    files = sorted((tmp_path / "pv" / "vtu").glob("*.vtu"))
    snaps = sorted((run / "snapshots").glob("*.npz"))
    assert len(files) == len(snaps) == 3
    with np.load(snaps[1]) as saved:
        points, data = read_vtu(files[1])
        assert np.array_equal(points[:, :2], saved["pos"].astype(np.float64))
        assert np.array_equal(data["kind"], saved["kind"].astype(np.int32))
    assert main(["export", str(run), "--out", str(tmp_path / "pv")]) == 2
    assert "exists already" in capsys.readouterr().err
