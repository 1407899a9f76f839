#!/usr/bin/python3
"""The live view's cost on a scan, and that it changes nothing in the cloud.

Usage: bench/live_overhead.py POVSCAN CONFIG OUTDIR [REPEATS]

Scans CONFIG REPEATS times (default 2) in each of three ways, interleaved so that they share the
machine's load: without the live view ("off"), with it and no page open ("live"), and with a
headless Chromium page watching the whole scan ("page", the page of tests/web/browser_test.py).
Every run renders from scratch into its own folder. Prints each run's wall time (report.json's
`wall_seconds`, planning to the last point), each mode's mean and its ratio to "off", and the
SHA-256 of every cloud.ply, which must all be the same. Saves a screenshot of the page half-way
through the scan as OUTDIR/live_mid.png.
"""
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "web"))
import browser_test as bt  # noqa: E402


def run(povscan, config, out, mode, tmp, screenshot):
    shutil.rmtree(out, ignore_errors=True)
    args = [povscan, "scan", config, "-o", out, "-q"]
    if mode == "off":
        subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
    elif mode == "live":
        subprocess.run(args + ["--live", "0", "--live-linger", "0"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    else:
        driver = bt.browser(tmp)
        try:
            server = bt.Server(args + ["--live", "0", "--live-linger", "0"])
            driver.get(server.url)
            shot = False
            while server.proc.poll() is None:
                s = driver.execute_script("return window.povscan && povscan.state && [povscan.state, povscan.stats.pointsReceived]")
                if s and not shot and screenshot:
                    state, received = s
                    half = state["images_total"] and state["images_done"] >= state["images_total"] // 2
                    caught_up = received >= 0.9 * state["points"]
                    shot = half and caught_up
                    if shot:
                        time.sleep(1.0)
                        driver.save_screenshot(screenshot)
                time.sleep(0.5)
            if server.proc.returncode != 0:
                bt.fail("scan with a page failed: %s" % "".join(server.err[-5:]))
        finally:
            driver.quit()
    report = json.load(open(os.path.join(out, "report.json")))
    sha = hashlib.sha256(open(os.path.join(out, "cloud.ply"), "rb").read()).hexdigest()
    return report["wall_seconds"], report["points"], sha


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    povscan, config, outdir = sys.argv[1], sys.argv[2], sys.argv[3]
    repeats = int(sys.argv[4]) if len(sys.argv) > 4 else 2
    os.makedirs(outdir, exist_ok=True)
    times = {"off": [], "live": [], "page": []}
    shas = set()
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(repeats):
            for mode in ("off", "live", "page"):
                shot = os.path.join(outdir, "live_mid.png") if mode == "page" and r == 0 else None
                wall, points, sha = run(povscan, config, os.path.join(outdir, "%s_%d" % (mode, r)), mode, tmp, shot)
                times[mode].append(wall)
                shas.add(sha)
                load = os.getloadavg()[0]
                print("%-4s run %d: %.1f s, %d points, cloud.ply sha256 %s, load %.1f" % (mode, r, wall, points, sha[:16], load), flush=True)
    base = sum(times["off"]) / len(times["off"])
    for mode, t in times.items():
        mean = sum(t) / len(t)
        print("%-4s mean %.1f s (%s), %.3f x off" % (mode, mean, ", ".join("%.1f" % x for x in t), mean / base))
    print("cloud.ply identical in every run: %s" % (len(shas) == 1))


if __name__ == "__main__":
    main()
