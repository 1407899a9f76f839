#!/usr/bin/env python3
"""Reads a povscan dataset with OpenCV and numpy alone, runs its own stripe extractor, scores it
with `povscan score`, and triangulates one image's true stripe with the dataset's calibration to
check it against the truth (docs/dataset.md). Only Debian's python3-opencv and python3-numpy.

    score_example.py DATASET_DIR [--povscan PATH] [--make CONFIG] [--check]

--make CONFIG first writes the dataset (povscan dataset CONFIG -o DATASET_DIR -q); --check exits
1 unless the triangulation matches the truth to 1 um and the pixel figures povscan score gives
for this extractor equal the ones computed here from the truth files to 1e-9.
"""
import argparse
import csv
import json
import os
import subprocess
import sys

import cv2
import numpy as np


def read_calibration(path):
    """Per camera K, distortion, X_PC (4x4); the laser plane (a, b, c, d) in the probe frame."""
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    assert fs.getNode("schema").string() == "povscan.probe_calibration", path
    cams = []
    node = fs.getNode("cameras")
    for i in range(node.size()):
        c = node.at(i)
        cams.append({"K": c.getNode("K").mat(), "dist": c.getNode("distortion").mat(),
                     "X_PC": c.getNode("T_probe_camera").mat(),
                     "size": (int(c.getNode("image_width").real()),
                              int(c.getNode("image_height").real()))})
    return cams, fs.getNode("laser_plane").mat().ravel()


def read_manifest(path):
    """The scalar keys of dataset.yaml (plain `key: value` lines; no YAML library needed)."""
    m = {}
    for line in open(path):
        if ":" in line and not line.startswith((" ", "#")):
            k, v = line.split(":", 1)
            m[k.strip()] = v.strip()
    assert m["schema"] == "povscan.dataset" and m["schema_version"] in ("1", "2"), path
    return m


def read_table(path):
    """A CSV file as a dict of numpy columns (numbers where every cell is one)."""
    with open(path) as f:
        rows = list(csv.reader(f))
    cols = {}
    for j, name in enumerate(rows[0]):
        cells = [r[j] for r in rows[1:]]
        try:
            cols[name] = np.array(cells, dtype=float)
        except ValueError:
            cols[name] = np.array(cells)
    return cols


def extract(img, first_row, last_row, threshold):
    """A windowed centre of gravity per column: the 7 rows about the brightest, background (the
    column's median) removed. Returns rows (nan where the peak is below threshold)."""
    band = img[first_row:last_row + 1].astype(np.float64)
    band -= np.median(band, axis=0)
    peak = band.argmax(axis=0)
    rows = np.full(img.shape[1], np.nan)
    for u in range(img.shape[1]):
        if band[peak[u], u] < threshold:
            continue
        lo, hi = max(0, peak[u] - 3), min(band.shape[0], peak[u] + 4)
        w = np.clip(band[lo:hi, u], 0, None)
        rows[u] = first_row + (np.arange(lo, hi) * w).sum() / w.sum()
    return rows


def triangulate(cam, plane, X_WP, u, v, near, far):
    """Pixels (u, v) of one camera -> points on the laser plane, in W (nan outside near..far)."""
    px = np.stack([u, v], axis=1).reshape(-1, 1, 2).astype(np.float64)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-15)
    xy = cv2.undistortPointsIter(px, cam["K"], cam["dist"], None, None, crit).reshape(-1, 2)
    rays_C = np.hstack([xy, np.ones((len(xy), 1))])
    R, t = cam["X_PC"][:3, :3], cam["X_PC"][:3, 3]
    rays_P = rays_C @ R.T
    n, d = plane[:3], plane[3]
    s = -(n @ t + d) / (rays_P @ n)
    p_P = t + s[:, None] * rays_P
    p_P[(p_P[:, 2] < near) | (p_P[:, 2] > far)] = np.nan
    return p_P @ X_WP[:3, :3].T + X_WP[:3, 3]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dataset")
    ap.add_argument("--povscan", default="povscan")
    ap.add_argument("--make")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    if a.make:
        subprocess.run([a.povscan, "dataset", a.make, "-o", a.dataset, "-q"], check=True,
                       stdout=subprocess.DEVNULL)
    d = a.dataset
    manifest = read_manifest(os.path.join(d, "dataset.yaml"))
    cams, plane = read_calibration(os.path.join(d, "calibration.yaml"))
    images = read_table(os.path.join(d, "images.csv"))
    poses = read_table(os.path.join(d, "poses.csv"))
    truth = np.loadtxt(os.path.join(d, "crossings.csv"), delimiter=",", skiprows=1, ndmin=2)
    near, far = float(manifest["near_mm"]), float(manifest["far_mm"])
    bits = int(manifest["bit_depth"]) if manifest["sensor_model"] == "true" else 16

    # 1. Our own extractor on what a camera would give, written as a profiles file.
    out = os.path.join(d, "python_example")
    os.makedirs(out, exist_ok=True)
    profiles = os.path.join(out, "profiles.csv")
    found = {}
    with open(profiles, "w") as f:
        f.write("image,column,row,valid\n")
        for i in range(len(images["image"])):
            name = images["digital"][i] if bits < 16 else images["render"][i]
            img = cv2.imread(os.path.join(d, str(name)), cv2.IMREAD_UNCHANGED) / (2 ** bits - 1)
            rows = extract(img, int(images["first_row"][i]), int(images["last_row"][i]), 0.05)
            for u, v in enumerate(rows):
                f.write(f"{i},{u},{v!r},{0 if np.isnan(v) else 1}\n")
                found[(i, u)] = v
    subprocess.run([a.povscan, "score", d, "--profiles", profiles, "-o", out], check=True,
                   stdout=subprocess.DEVNULL)
    score = json.load(open(os.path.join(out, "score.json")))["all"]
    print("extractor: bias %.4f px, RMS %.4f px, p99 %.4f px, RMS %.5f mm, false %.4f, "
          "dropout %.4f" % (score["bias_px"], score["rms_px"], score["p99_px"], score["rms_mm"],
                            score["false_rate"], score["dropout_rate"]))

    # The same pixel figures from the truth files in numpy (validate's rule: a detection within
    # 2 px of the column's valid crossing, the last if several, is matched; else it is false).
    true_row = {(int(r[0]), int(r[3])): r[5] for r in truth if r[6] == 0}
    err, false, missed = [], 0, 0
    for key, v in found.items():
        t = true_row.get(key)
        if np.isnan(v):
            missed += t is not None
        elif t is None or abs(v - t) > 2:
            false += 1
        else:
            err.append(v - t)
    detected = sum(not np.isnan(v) for v in found.values())
    mine = {"bias_px": np.mean(err), "rms_px": np.sqrt(np.mean(np.square(err))),
            "false_rate": false / detected, "dropout_rate": missed / len(true_row)}
    agree = all(abs(mine[k] - score[k]) < 1e-9 for k in mine)
    print("numpy's own figures agree with povscan score's to 1e-9: %s" % agree)

    # 2. One image's true stripe triangulated with the calibration, against the true points.
    valid = truth[truth[:, 6] == 0]
    i = int(np.bincount(valid[:, 0].astype(int)).argmax())
    t = valid[valid[:, 0] == i]
    frame, cam = int(images["frame"][i]), int(images["camera"][i])
    X_WP = np.eye(4)
    X_WP[:3, :] = np.array([poses["X_WP_%d%d" % (r, c)][frame] for r in range(3)
                            for c in range(4)]).reshape(3, 4)
    p_W = triangulate(cams[cam], plane, X_WP, t[:, 3], t[:, 5], near, far)
    err_um = 1000 * np.linalg.norm(p_W - t[:, 10:13], axis=1)
    print("image %d: %d true stripe points triangulated, max error %.3g um" %
          (i, len(t), np.nanmax(err_um)))
    ok = len(t) > 0 and not np.isnan(err_um).any() and err_um.max() < 1.0
    if a.check and not (ok and agree):
        print("FAIL: triangulation within 1 um: %s; figures agree: %s" % (ok, agree))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
