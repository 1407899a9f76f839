"""Shared by the cloud tests that read povscan's cloud.ply in other tools (Open3D, CloudCompare,
MeshLab): a small scan's cloud and its records, read with numpy from the header's layout."""
import os
import subprocess
import tempfile

import numpy as np

# cloud.ply's vertex layout (cloud/ply_io.h), in file order.
RECORD = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("frame", "<i4"), ("camera", "u1"),
                   ("column", "<i4"), ("row", "<f4"), ("intensity", "<f4"),
                   ("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4")])


def small_scan_cloud(povscan, src):
    """Scans tests/pipeline/data/small_step.yaml into a temporary folder; returns cloud.ply's path."""
    tmp = tempfile.mkdtemp()
    subprocess.run([povscan, "scan", f"{src}/tests/pipeline/data/small_step.yaml", "-o", tmp, "-q"],
                   check=True, stdout=subprocess.DEVNULL)
    return os.path.join(tmp, "cloud.ply")


def read_records(ply, dtype=RECORD):
    """The vertex records of a binary little-endian PLY whose vertices have the layout `dtype`
    (other elements may follow them), and its header."""
    data = open(ply, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    count = [int(line.split()[2]) for line in header.splitlines()
             if line.startswith("element vertex ")][0]
    return np.frombuffer(data, dtype=dtype, count=count, offset=end), header
