#!/usr/bin/env python3
"""A povscan cloud in CloudCompare 2.11 and MeshLab 2020.09 (Debian's packages), issue #12 s.4.

CloudCompare, in its command-line mode, reads a small scan's cloud.ply and writes it back: every
point with its coordinates, its view direction as the normal and its intensity as a scalar field,
equal to the file's own records. (Its PLY reader takes a property as a scalar field unprompted only
when the name says so, "scal..." or "intensity"; its open dialog offers the others, frame, camera,
column and row, to the user.) MeshLab reads every point with its normal, and its Screened Poisson
filter meshes the cloud over the cloud's extent.
Usage: cloudcompare_meshlab_test.py POVSCAN SOURCE_DIR. Exit 77 (skipped) without the programs.
"""
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ply_records import read_records, small_scan_cloud  # noqa: E402

import numpy as np  # noqa: E402

for program in ("CloudCompare", "meshlabserver", "xvfb-run"):
    if not shutil.which(program):
        print(f"{program} is not installed (scripts/setup.sh --with-test-tools): skipped")
        sys.exit(77)

povscan, src = sys.argv[1:3]
ply = small_scan_cloud(povscan, src)
rec, _ = read_records(ply)
assert len(rec) > 300, len(rec)
xyz = np.stack([rec["x"], rec["y"], rec["z"]], axis=1)
normals = np.stack([rec["nx"], rec["ny"], rec["nz"]], axis=1)
tmp = tempfile.mkdtemp()
env = dict(os.environ, QT_QPA_PLATFORM="offscreen", XDG_RUNTIME_DIR=tmp)

# CloudCompare: read, write back as binary PLY, compare.
cc_out = os.path.join(tmp, "cloudcompare.ply")
subprocess.run(["CloudCompare", "-SILENT", "-AUTO_SAVE", "OFF", "-O", ply, "-C_EXPORT_FMT", "PLY",
                "-PLY_EXPORT_FMT", "BINARY_LE", "-SAVE_CLOUDS", "FILE", cc_out],
               check=True, stdout=subprocess.DEVNULL, env=env, timeout=300)
cc, header = read_records(cc_out, np.dtype([(n, "<f4") for n in
                                            ("x", "y", "z", "nx", "ny", "nz", "intensity")]))
assert "property float scalar_intensity\nend_header" in header, header
assert len(cc) == len(rec), (len(cc), len(rec))
assert np.array_equal(np.stack([cc["x"], cc["y"], cc["z"]], axis=1), xyz)
assert np.array_equal(cc["intensity"], rec["intensity"])
# CloudCompare stores normals quantised: the same directions to a fraction of a degree.
cc_normals = np.stack([cc["nx"], cc["ny"], cc["nz"]], axis=1)
angle = np.degrees(np.arccos(np.clip((cc_normals * normals).sum(axis=1), -1, 1)))
assert angle.max() < 0.5, angle.max()
print(f"CloudCompare: {len(cc)} points, coordinates and intensity equal, normals within "
      f"{angle.max():.3f} deg")

# MeshLab: every point and normal read (written back unchanged), then Screened Poisson.
script = os.path.join(tmp, "poisson.mlx")
params = [("RichBool", "visibleLayer", "false"), ("RichInt", "depth", "6"),
          ("RichInt", "fullDepth", "5"), ("RichInt", "cgDepth", "0"),
          ("RichFloat", "scale", "1.1"), ("RichFloat", "samplesPerNode", "1.5"),
          ("RichFloat", "pointWeight", "4"), ("RichInt", "iters", "8"),
          ("RichBool", "confidence", "false"), ("RichBool", "preClean", "false")]
with open(script, "w") as f:
    f.write('<!DOCTYPE FilterScript>\n<FilterScript>\n'
            ' <filter name="Surface Reconstruction: Screened Poisson">\n')
    for kind, name, value in params:
        f.write(f'  <Param type="{kind}" value="{value}" name="{name}"/>\n')
    f.write(' </filter>\n</FilterScript>\n')
copy = os.path.join(tmp, "meshlab_points.ply")
mesh = os.path.join(tmp, "meshlab_poisson.ply")
for args in (["-i", ply, "-o", copy, "-m", "vn"], ["-i", ply, "-o", mesh, "-s", script]):
    subprocess.run(["xvfb-run", "-a", "meshlabserver"] + args, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, timeout=600)
ml, header = read_records(copy, np.dtype([(n, "<f4") for n in ("x", "y", "z", "nx", "ny", "nz")]))
assert f"element vertex {len(rec)}\n" in header, header
assert np.array_equal(np.stack([ml["x"], ml["y"], ml["z"]], axis=1), xyz)
assert np.array_equal(np.stack([ml["nx"], ml["ny"], ml["nz"]], axis=1), normals)
vertices, header = read_records(mesh, np.dtype([(n, "<f4") for n in ("x", "y", "z")]))
faces = [int(line.split()[2]) for line in header.splitlines() if line.startswith("element face")]
assert faces and faces[0] > 100, header
centre = np.stack([vertices["x"], vertices["y"], vertices["z"]], axis=1).mean(axis=0)
lo, hi = xyz.min(axis=0), xyz.max(axis=0)
assert (centre > lo - 1).all() and (centre < hi + 1).all(), (centre, lo, hi)
print(f"MeshLab: {len(ml)} points and normals equal; Screened Poisson depth 6: "
      f"{faces[0]} triangles")
