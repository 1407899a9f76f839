#!/usr/bin/python3
"""The live view, `povscan view` and report.html in a real browser (headless Chromium, WebGL
through SwiftShader, driven with Selenium and chromedriver from Debian).

Usage: browser_test.py POVSCAN SOURCE_DIR ARTIFACT_DIR [--fps POINTS [FOLDER] | --fps-view FOLDER]

Checks, on a small live scan (tests/web/data/live_step.yaml):
  - the live page: the canvas is not blank; the points the page says it received equal
    report.json's `points` at the end; each camera's image panel shows the stripe (red marks
    drawn over the image); a reloaded page (a reconnect) catches up to the same count;
  - `povscan view`: stepping to a frame highlights exactly that frame's points of cloud.ply;
  - report.html opens from file:// with no server: cloud drawn, stripes drawn, no script error;
    so do an adaptive scan's (tests/pipeline/data/small_adaptive.yaml) and a validation's.
Screenshots go to ARTIFACT_DIR. With --fps POINTS it only measures the page's frame rate with
that many synthetic points on FOLDER's report page (a small scan's if none); with --fps-view
FOLDER, `povscan view FOLDER`'s with the folder's whole cloud. Headless Chromium renders WebGL in
software (SwiftShader): the figure is a floor, not what a GPU gives.
"""
import json
import os
import re
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service

CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--enable-unsafe-swiftshader", "--disable-gpu",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--no-first-run", "--disable-dev-shm-usage", "--window-size=1500,950",
]


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def browser(tmp):
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in CHROMIUM_FLAGS + ["--user-data-dir=" + tempfile.mkdtemp(dir=tmp)]:
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    driver.set_script_timeout(120)
    return driver


class Server:
    """A povscan process serving a page; its address read from its stderr."""

    def __init__(self, args):
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.err, self.out, self.url = [], [], None
        ready = threading.Event()

        def read_err():
            for line in self.proc.stderr:
                self.err.append(line)
                m = re.search(r"live view: (http://\S+)", line)
                if m and not self.url:
                    self.url = m.group(1)
                    ready.set()
            ready.set()

        threading.Thread(target=read_err, daemon=True).start()
        threading.Thread(target=lambda: self.out.extend(self.proc.stdout), daemon=True).start()
        if not ready.wait(120) or not self.url:
            fail("no address printed: %s" % "".join(self.err))

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        rc = self.proc.wait(60)
        if rc != 0:
            fail("%s exited with %d: %s" % (self.proc.args[1], rc, "".join(self.err[-5:])))


def wait_for(driver, script, timeout, what):
    t0 = time.time()
    while time.time() - t0 < timeout:
        value = driver.execute_script(script)
        if value:
            return value
        time.sleep(0.2)
    errors = driver.execute_script("return window.povscan ? povscan.stats.errors : ['no povscan']")
    fail("timed out waiting for %s (page errors: %s)" % (what, errors))


def console_errors(driver, where):
    """Fails on any error the browser logged (failed loads, uncaught exceptions)."""
    severe = [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]
    if severe:
        fail("%s: the browser logged errors: %s" % (where, severe))


def stats(driver):
    return driver.execute_script("return povscan.stats")


def check_panels(driver, cameras, where):
    for c in range(cameras):
        drawn = driver.execute_script("return povscan.stats.stripe[%d]" % c)
        red = driver.execute_script("return povscan.redPixels(%d)" % c)
        if not drawn or drawn <= 0 or red < 50:
            fail("%s: camera %d shows no stripe (%s samples, %d red pixels)" % (where, c, drawn, red))
        print("%s: camera %d: stripe in %d columns, %d red pixels" % (where, c, drawn, red))


def check_canvas(driver, where):
    lit = driver.execute_script("return povscan.litPixels()")
    if lit < 500:
        fail("%s: the 3D canvas is blank (%d lit pixels)" % (where, lit))
    print("%s: 3D canvas: %d lit pixels" % (where, lit))


def ply_frames(path):
    """The frame index of every vertex of a povscan PLY (41-byte records, int frame at byte 12:
    cloud/ply_io.h)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    n = int(re.search(rb"element vertex (\d+)", data[:end]).group(1))
    assert b"property int frame\n" in data[:end], "cloud.ply layout changed (cloud/ply_io.h)"
    return [struct.unpack_from("<i", data, end + 41 * i + 12)[0] for i in range(n)]


def live_page(povscan, src, art, tmp):
    out = os.path.join(tmp, "live")
    driver = browser(tmp)
    try:
        server = Server([povscan, "scan", os.path.join(src, "tests/web/data/live_step.yaml"), "-o", out,
                         "--live", "0", "-q"])
        driver.get(server.url)
        samples = []
        t0 = time.time()
        while time.time() - t0 < 180:
            s = driver.execute_script("return window.povscan && povscan.stats")
            if s:
                samples.append((s["status"], s["pointsReceived"]))
                if s["done"]:
                    break
                if s["status"] == "running" and s["pointsReceived"] > 0 and not os.path.exists(os.path.join(art, "live_running.png")):
                    driver.save_screenshot(os.path.join(art, "live_running.png"))
            time.sleep(0.25)
        else:
            fail("the live page never finished: %s" % samples[-3:])
        running = sorted({p for st, p in samples if st == "running" and p > 0})
        print("live: point counts seen while running: %s" % running[:12])
        report = json.load(open(os.path.join(out, "report.json")))
        received = stats(driver)["pointsReceived"]
        if received != report["points"]:
            fail("live: the page received %d points, report.json has %d" % (received, report["points"]))
        print("live: page received %d points = report.json points" % received)
        cameras = driver.execute_script("return povscan.info.cameras")
        wait_for(driver, "return povscan.stats.stripe.every((n) => n > 0)", 30, "the stripes")
        check_panels(driver, cameras, "live")
        check_canvas(driver, "live")
        driver.save_screenshot(os.path.join(art, "live.png"))
        # A reconnecting page catches up.
        driver.refresh()
        wait_for(driver, "return window.povscan && povscan.stats.done", 60, "the reloaded page")
        again = stats(driver)["pointsReceived"]
        if again != report["points"]:
            fail("live: the reloaded page received %d points, expected %d" % (again, report["points"]))
        print("live: reloaded page caught up: %d points" % again)
        errors = stats(driver)["errors"]
        if errors:
            fail("live: script errors %s" % errors)
        console_errors(driver, "live")
        server.stop()
        return out
    finally:
        driver.quit()


def view_page(povscan, folder, art, tmp):
    driver = browser(tmp)
    try:
        server = Server([povscan, "view", folder, "--port", "0"])
        driver.get(server.url)
        wait_for(driver, "return !!(window.povscan && povscan.stats.done && povscan.goToFrame)", 60, "the view page")
        frames = ply_frames(os.path.join(folder, "cloud.ply"))
        target = frames[len(frames) // 3]
        driver.execute_async_script("povscan.goToFrame(%d).then(arguments[0])" % target)
        wait_for(driver, "return povscan.stats.frame === %d" % target, 30, "frame %d" % target)
        s = stats(driver)
        expected = frames.count(target)
        if s["highlighted"] != expected or s["framePoints"] != expected:
            fail("view: frame %d highlights %d points (server says %d), cloud.ply has %d" %
                 (target, s["highlighted"], s["framePoints"], expected))
        print("view: frame %d: %d points highlighted = its points in cloud.ply" % (target, expected))
        cameras = driver.execute_script("return povscan.info.cameras")
        wait_for(driver, "return povscan.panels.every((p, c) => povscan.stats.stripe[c] > 0 && povscan.redPixels(c) > 50)", 30, "the frame's stripes")
        check_panels(driver, cameras, "view")
        check_canvas(driver, "view")
        driver.save_screenshot(os.path.join(art, "view.png"))
        console_errors(driver, "view")
        server.stop()
    finally:
        driver.quit()


def report_page(folder, art, tmp):
    driver = browser(tmp)
    try:
        driver.get("file://" + os.path.abspath(os.path.join(folder, "report.html")))
        wait_for(driver, "return window.povscan && povscan.stats.done", 60, "the report")
        time.sleep(1.0)  # the sample images decode
        s = stats(driver)
        if s["errors"]:
            fail("report: script errors %s" % s["errors"])
        report = json.load(open(os.path.join(folder, "report.json")))
        if s["pointsReceived"] <= 0 or s["pointsReceived"] > report["points"]:
            fail("report: %d points in its cloud (scan: %d)" % (s["pointsReceived"], report["points"]))
        print("report: %d of %d points in the interactive cloud" % (s["pointsReceived"], report["points"]))
        check_canvas(driver, "report")
        samples = driver.execute_script("return povscan.panels.length")
        if samples < 2:
            fail("report: %d sample images" % samples)
        check_panels(driver, samples, "report")
        tables = driver.execute_script("return document.querySelectorAll('table.figures').length")
        if tables < 3:
            fail("report: %d figure tables" % tables)
        driver.save_screenshot(os.path.join(art, "report.png"))
        height = driver.execute_script("return document.documentElement.scrollHeight")
        driver.set_window_size(1500, min(height, 8000))
        time.sleep(0.5)
        driver.save_screenshot(os.path.join(art, "report_full.png"))
        console_errors(driver, "report")
    finally:
        driver.quit()


def other_reports(povscan, src, art, tmp):
    """report.html of an adaptive scan and of a validation open from file:// as well."""
    jobs = {
        "adaptive": ([povscan, "scan", os.path.join(src, "tests/pipeline/data/small_adaptive.yaml")], True),
        "validate": ([povscan, "validate", os.path.join(src, "tests/pipeline/data/validate_small.yaml")], False),
    }
    driver = browser(tmp)
    try:
        for name, (args, cloud) in jobs.items():
            out = os.path.join(tmp, name)
            subprocess.run(args + ["-o", out, "-q"], check=True, stdout=subprocess.DEVNULL)
            driver.get("file://" + os.path.abspath(os.path.join(out, "report.html")))
            wait_for(driver, "return window.povscan && povscan.stats.done", 60, name + " report")
            time.sleep(1.0)
            if stats(driver)["errors"]:
                fail("%s report: script errors %s" % (name, stats(driver)["errors"]))
            if cloud:
                check_canvas(driver, name + " report")
            samples = driver.execute_script("return povscan.panels.length")
            if samples < 1:
                fail("%s report: no sample image" % name)
            check_panels(driver, samples, name + " report")
            plots = driver.execute_script("return document.querySelectorAll('.plots img').length")
            tables = driver.execute_script("return document.querySelectorAll('table.figures').length")
            if plots < 1 or tables < 1:
                fail("%s report: %d plots, %d tables" % (name, plots, tables))
            print("%s report: %d plots, %d tables, %d sample images" % (name, plots, tables, samples))
            driver.save_screenshot(os.path.join(art, "report_%s.png" % name))
            console_errors(driver, name + " report")
    finally:
        driver.quit()


def measure_fps(points, art, tmp, folder):
    driver = browser(tmp)
    try:
        driver.get("file://" + os.path.abspath(os.path.join(folder, "report.html")))
        wait_for(driver, "return window.povscan && povscan.stats.done", 60, "the report")
        n = driver.execute_script("povscan.cloud.reset(); return povscan.addSyntheticPoints(%d)" % points)
        driver.execute_script("povscan.cloud.fit()")
        fps = driver.execute_async_script("povscan.measureFps(10).then(arguments[0])")
        renderer = driver.execute_script(
            "const gl = povscan.cloud.renderer.getContext();"
            "const e = gl.getExtension('WEBGL_debug_renderer_info');"
            "return e ? gl.getParameter(e.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER)")
        size = driver.execute_script("return [povscan.cloud.renderer.domElement.width, povscan.cloud.renderer.domElement.height]")
        driver.save_screenshot(os.path.join(art, "fps_%d.png" % points))
        print("fps: %.1f frames/s with %d points, canvas %dx%d, renderer %s" % (fps, n, size[0], size[1], renderer))
    finally:
        driver.quit()


def measure_view_fps(povscan, folder, art, tmp):
    """The frame rate of `povscan view FOLDER` with the folder's whole cloud."""
    driver = browser(tmp)
    try:
        server = Server([povscan, "view", folder, "--port", "0"])
        driver.get(server.url)
        wait_for(driver, "return window.povscan && povscan.stats.done", 300, "the view page")
        n = stats(driver)["pointsReceived"]
        driver.execute_script("povscan.cloud.fit()")
        fps = driver.execute_async_script("povscan.measureFps(10).then(arguments[0])")
        size = driver.execute_script("return [povscan.cloud.renderer.domElement.width, povscan.cloud.renderer.domElement.height]")
        driver.save_screenshot(os.path.join(art, "fps_view.png"))
        print("fps: %.1f frames/s in povscan view with its %d points, canvas %dx%d" % (fps, n, size[0], size[1]))
        server.stop()
    finally:
        driver.quit()


def main():
    if len(sys.argv) < 4:
        fail(__doc__)
    povscan, src, art = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(art, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="povscan_browser_") as tmp:
        if "--fps-view" in sys.argv:
            measure_view_fps(povscan, sys.argv[sys.argv.index("--fps-view") + 1], art, tmp)
            return
        if "--fps" in sys.argv:
            folder = sys.argv[sys.argv.index("--fps") + 2] if len(sys.argv) > sys.argv.index("--fps") + 2 else None
            if not folder:
                folder = os.path.join(tmp, "s")
                subprocess.run([povscan, "scan", os.path.join(src, "tests/web/data/live_step.yaml"), "-o", folder, "-q"],
                               check=True, stdout=subprocess.DEVNULL)
            measure_fps(int(sys.argv[sys.argv.index("--fps") + 1]), art, tmp, folder)
            return
        folder = live_page(povscan, src, art, tmp)
        view_page(povscan, folder, art, tmp)
        report_page(folder, art, tmp)
        other_reports(povscan, src, art, tmp)
    print("browser tests passed; screenshots in %s" % art)


if __name__ == "__main__":
    main()
