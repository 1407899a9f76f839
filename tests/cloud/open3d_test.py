#!/usr/bin/env python3
"""A povscan cloud in Open3D 0.16 (Debian's python3-open3d), issue #12 s.4.

A small scan's cloud.ply, read with Open3D's legacy and tensor readers, keeps every attribute,
equal to the file's own records read with numpy; the normals (the view direction) are unit vectors
towards the cameras above the part; Poisson reconstruction meshes it.
Usage: open3d_test.py POVSCAN SOURCE_DIR. Exit 77 (skipped) without open3d.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ply_records import read_records, small_scan_cloud  # noqa: E402

try:
    import numpy as np
    import open3d as o3d
except ImportError:
    print("python3-open3d is not installed (scripts/setup.sh --with-test-tools): skipped")
    sys.exit(77)

povscan, src = sys.argv[1:3]
ply = small_scan_cloud(povscan, src)

# The file's records, read with numpy from the header's layout.
rec, header = read_records(ply)
assert "property int frame\nproperty uchar camera\nproperty int column\n" in header
assert len(rec) > 300, len(rec)
xyz = np.stack([rec["x"], rec["y"], rec["z"]], axis=1)
normals = np.stack([rec["nx"], rec["ny"], rec["nz"]], axis=1)
assert np.allclose(np.linalg.norm(normals, axis=1), 1, atol=1e-5)
assert (normals[:, 2] > 0.5).all(), "view directions should point up to the probe"
assert len(np.unique(rec["frame"])) == 6 and set(np.unique(rec["camera"])) <= {0, 1}

# Tensor reader: every property kept, with its type and values.
t = o3d.t.io.read_point_cloud(ply)
keys = set(t.point)
expected = {"positions", "normals", "frame", "camera", "column", "row", "intensity"}
assert keys == expected, f"tensor reader kept {sorted(keys)}, expected {sorted(expected)}"
assert np.array_equal(t.point["positions"].numpy(), xyz)
assert np.array_equal(t.point["normals"].numpy(), normals)
for name, dtype in (("frame", o3d.core.int32), ("camera", o3d.core.uint8),
                    ("column", o3d.core.int32), ("row", o3d.core.float32),
                    ("intensity", o3d.core.float32)):
    assert t.point[name].dtype == dtype, (name, t.point[name].dtype)
    assert np.array_equal(t.point[name].numpy().ravel(), rec[name]), name

# Legacy reader: points and normals.
legacy = o3d.io.read_point_cloud(ply)
assert legacy.has_normals()
assert np.array_equal(np.asarray(legacy.points), xyz.astype(np.float64))
assert np.array_equal(np.asarray(legacy.normals), normals.astype(np.float64))

# Poisson reconstruction meshes the cloud with its normals, over the cloud's extent.
mesh, _ = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(legacy, depth=6)
assert len(mesh.triangles) > 100, len(mesh.triangles)
lo, hi = xyz.min(axis=0), xyz.max(axis=0)
centre = np.asarray(mesh.vertices).mean(axis=0)
assert (centre > lo - 1).all() and (centre < hi + 1).all(), (centre, lo, hi)
print(f"open3d {o3d.__version__}: {len(rec)} points, attributes {sorted(keys)}; "
      f"Poisson depth 6: {len(mesh.triangles)} triangles")
