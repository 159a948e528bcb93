"""ParaView output: particle states as VTK XML unstructured grids (`.vtu`, one per saved time)
and a `.pvd` collection that opens them as one time series.

The `.vtu` files are written by meshio (a maintained writer of the VTK formats, so tsph holds
no hand-written VTK XML); the `.pvd` index, which meshio does not write, is a few XML elements
built with the standard library.  Every particle is a vertex cell at (x, y, 0) carrying:

    velocity [m/s] (3 components, z = 0)   speed [m/s]   pressure [Pa] (Tait, tsph.sph.eos)
    density [kg/m^3]   kind (0 fluid, 1 wall, 2 paddle, 3 taken out; tsph.sph.particles)   id

A run writes them live with `output.vtu_interval = S` (into vtu/, with run.pvd beside it);
`tsph export DIR --format vtu` writes them from a finished run's snapshots.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..sph.eos import pressure, tait_b

FOLDER = "vtu"
COLLECTION = "run.pvd"


def write_vtu(path: Path, snap: dict, rho0: float, c0: float, gamma: float, binary: bool = True) -> Path:
    """One particle state (a host snapshot: pos, vel, drho, kind, in id order) as a .vtu file."""
    import meshio  # imported here: only runs that write VTU need it

    n = len(snap["pos"])
    points = np.zeros((n, 3))
    points[:, :2] = snap["pos"]
    velocity = np.zeros((n, 3))
    velocity[:, :2] = snap["vel"]
    drho = np.asarray(snap["drho"], dtype=np.float64)
    data = {"velocity": velocity, "speed": np.linalg.norm(snap["vel"], axis=1),
            "pressure": pressure(drho, rho0, tait_b(c0, rho0, gamma), gamma), "density": rho0 + drho,
            "kind": np.asarray(snap["kind"], dtype=np.int32), "id": np.arange(n, dtype=np.int32)}
    mesh = meshio.Mesh(points, [("vertex", np.arange(n).reshape(-1, 1))], point_data=data)
    meshio.write(path, mesh, file_format="vtu", binary=binary)
    return path


def write_pvd(path: Path, entries: list[tuple[float, str]]) -> Path:
    """The collection: (time [s], .vtu path relative to the .pvd) in time order."""
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    coll = ET.SubElement(root, "Collection")
    for t, name in entries:
        ET.SubElement(coll, "DataSet", timestep=repr(float(t)), group="", part="0", file=name)
    ET.indent(root)
    ET.ElementTree(root).write(path, xml_declaration=True, encoding="utf-8")
    return path


class VtuWriter:
    """An observer f(t, snapshot, step) that writes a .vtu every `interval` simulated seconds
    into out_dir/vtu/ and keeps out_dir/run.pvd listing them (rewritten after each, so a run that
    stops early opens too)."""

    def __init__(self, out_dir: Path, interval: float, case, t_start: float = 0.0):
        self.out_dir = Path(out_dir)
        self.folder = self.out_dir / FOLDER
        self.folder.mkdir(exist_ok=True)
        self.interval = interval
        self.constants = (case.physics.rho0, case.c0, case.physics.gamma)
        self.next_time = np.ceil(t_start / interval - 1e-9) * interval
        self.entries = read_pvd(self.out_dir / COLLECTION) if t_start > 0 else []

    def __call__(self, t: float, snap: dict, step: int = 0) -> None:
        if t < self.next_time - 1e-12:
            return
        name = f"{FOLDER}/particles_{step:09d}.vtu"
        write_vtu(self.out_dir / name, snap, *self.constants)
        self.entries = [e for e in self.entries if e[0] < t - 1e-12] + [(t, name)]  # a resumed run redoes its tail
        write_pvd(self.out_dir / COLLECTION, self.entries)
        while self.next_time <= t + 1e-12:
            self.next_time += self.interval


def read_pvd(path: Path) -> list[tuple[float, str]]:
    """(time, file) of a .pvd collection; [] if there is none."""
    if not Path(path).is_file():
        return []
    return [(float(d.get("timestep")), d.get("file")) for d in ET.parse(path).getroot().iter("DataSet")]


def export_snapshots(folder: Path, out: Path | None = None) -> tuple[Path, int]:
    """A finished run's snapshots (tsph.observe.snapshots) as a .vtu series with its .pvd, into
    `out` (default: the run's own folder, vtu/ and run.pvd).  Returns (the .pvd, files written)."""
    import json

    from ..case.sections import case_from_dict
    from ..errors import CaseError
    from ..observe.snapshots import load_snapshot, snapshot_files

    folder = Path(folder)
    try:
        case = case_from_dict(json.loads((folder / "case.json").read_text()))
    except (OSError, ValueError) as err:
        raise CaseError(f"export {folder}: not a run folder (no readable case.json: {err})") from None
    files = snapshot_files(folder)
    if not files:
        raise CaseError(f"export {folder}: no snapshots (run with output.snapshot_interval > 0)")
    out = Path(out) if out else folder
    if (out / COLLECTION).exists():
        raise CaseError(f"export {folder}: {out / COLLECTION} exists already; give --out another folder")
    (out / FOLDER).mkdir(parents=True, exist_ok=True)
    entries = []
    for path in files:
        t, snap = load_snapshot(path)
        name = f"{FOLDER}/{path.stem.replace('snap', 'particles')}.vtu"
        write_vtu(out / name, snap, case.physics.rho0, case.c0, case.physics.gamma)
        entries.append((t, name))
    return write_pvd(out / COLLECTION, entries), len(entries)
