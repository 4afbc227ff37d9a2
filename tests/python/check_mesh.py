"""Read the mesh stage's VTU files with meshio and its Parquet report with pyarrow, as a user's
Python would, and check that they agree with the JSON report: same points, cell types, and
counts per region and per surface tag. Usage: check_mesh.py PROFILE_DIR"""
import json
import sys
from collections import Counter
from pathlib import Path

import meshio
import pyarrow.parquet as pq

d = Path(sys.argv[1])
report = json.loads((d / "mesh_report.json").read_text())
vol = meshio.read(d / "mesh.vtu")
bnd = meshio.read(d / "boundary.vtu")

assert [c.type for c in vol.cells] == ["tetra10"], [c.type for c in vol.cells]
assert [c.type for c in bnd.cells] == ["triangle6"], [c.type for c in bnd.cells]
assert len(vol.points) == report["nodes"] == len(bnd.points), (len(vol.points), report["nodes"])

regions = Counter(int(r) for r in vol.cell_data["region"][0].ravel())
for r in report["regions"]:
    assert regions[r["id"]] == r["tets"], (r["name"], regions[r["id"]], r["tets"])
assert sum(regions.values()) == sum(r["tets"] for r in report["regions"])

tags = Counter(int(t) for t in bnd.cell_data["tag"][0].ravel())
for s in report["surfaces"]:
    assert tags[s["id"]] == s["faces"], (s["name"], tags[s["id"]], s["faces"])
assert sum(tags.values()) == sum(s["faces"] for s in report["surfaces"])

table = pq.read_table(d / "mesh_report.parquet").to_pylist()
by_name = {row["name"]: row for row in table}
for r in report["regions"]:
    assert by_name[r["name"]]["count"] == r["tets"]
for s in report["surfaces"]:
    assert by_name[s["name"]]["count"] == s["faces"]

print(f"meshio: {len(vol.points)} points, regions {dict(regions)}, tags {dict(tags)}: agree with the report")
