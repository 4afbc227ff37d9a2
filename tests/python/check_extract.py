"""Read the extract stage's outputs as a user's Python would: every Parquet table with pyarrow
(exactly the documented columns, in order, and their sizes), the surface VTUs with meshio
(quadratic triangles with the documented point arrays). Usage:
check_extract.py EXTRACT_DIR STEPS SECTIONS [tube-moving] [validation] [womersley]"""
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import pyarrow.parquet as pq

d = Path(sys.argv[1])
steps = int(sys.argv[2])
sections = int(sys.argv[3])
flags = set(sys.argv[4:])

COLUMNS = {
    "indices.parquet": ["node", "x", "y", "z", "tawss", "osi", "rrt", "ecap"],
    "profiles.parquet": ["section", "line", "step", "time", "s", "s_over_r", "x", "y", "z",
                         "axial_velocity", "inside"],
    "secondary.parquet": ["section", "step", "time", "i", "j", "a", "b", "x", "y", "z",
                          "axial_velocity", "secondary_a", "secondary_b", "inside"],
    "wss_history.parquet": ["site", "step", "time", "wss_magnitude", "wss_axial"],
    "sites.parquet": ["site", "node", "x", "y", "z"],
    "midplane_pressure.parquet": ["step", "time", "i", "j", "a", "b", "x", "y", "z", "pressure",
                                  "inside"],
    "openings.parquet": ["step", "time", "opening", "flow", "mean_pressure"],
}
if "tube-moving" in flags:
    COLUMNS["wall_radial.parquet"] = ["step", "time", "z", "radial_displacement",
                                      "reference_radial_displacement"]
    COLUMNS["wave_speed.parquet"] = ["station", "z", "arrival_time", "speed",
                                     "reference_arrival_time", "reference_speed"]
if "validation" in flags:
    COLUMNS["validation.parquet"] = ["quantity", "measured", "analytic", "relative_error"]
if "womersley" in flags:
    COLUMNS["womersley_wss.parquet"] = ["time", "measured", "analytic"]

tables = {}
for name, columns in COLUMNS.items():
    t = pq.read_table(d / name)
    assert t.column_names == columns, (name, t.column_names)
    tables[name] = t.to_pydict()
    print(f"{name}: {t.num_rows} rows")
present = {p.name for p in d.glob("*.parquet")}
assert present == set(COLUMNS), ("unexpected or missing tables", present ^ set(COLUMNS))

assert len(tables["profiles.parquet"]["s"]) == steps * sections * 2 * 101
assert len(tables["secondary.parquet"]["i"]) == steps * sections * 41 * 41
for flag in tables["profiles.parquet"]["inside"]:
    assert isinstance(flag, bool)
assert len(set(tables["wss_history.parquet"]["step"])) == steps

pvd = ET.parse(d / "wall_shear.pvd").getroot()
files = [e.get("file") for e in pvd.iter("DataSet")]
assert len(files) == steps, files
n_nodes = len(tables["indices.parquet"]["node"])
for f in files:
    m = meshio.read(d / f)
    assert [c.type for c in m.cells] == ["triangle6"], [c.type for c in m.cells]
    wss = m.point_data["wss"]
    assert wss.shape == (n_nodes, 3), wss.shape
    assert np.allclose(np.linalg.norm(wss, axis=1), m.point_data["wss_magnitude"].ravel())
m = meshio.read(d / "indices.vtu")
assert [c.type for c in m.cells] == ["triangle6"]
for name in ["tawss", "osi", "rrt", "ecap", "node"]:
    assert m.point_data[name].shape[0] == n_nodes, name
assert np.allclose(m.point_data["tawss"].ravel(), tables["indices.parquet"]["tawss"])
assert np.array_equal(m.point_data["node"].ravel(), tables["indices.parquet"]["node"])
print(f"{len(files)} wall-shear VTUs and indices.vtu: {n_nodes} lumen nodes")
