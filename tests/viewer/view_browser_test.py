#!/usr/bin/python3
"""`refshape view` in a real browser: Debian's chromium, headless, software WebGL, driven over the
DevTools protocol (cdp_browser.py). Two runs of the shipped wood contact (the shaper and `stop`)
are written by `refshape run`, put into one page by `refshape view`, and the page is checked:

  - it loads from disk with no console error, uncaught exception or error log entry;
  - the 6 s wood run's page alone is under 5 MB;
  - at the instant of the peak measured force, in each run's viewport, the sensor dome and the
    force arrow are where the run folder says: the dome's centre and the arrow's tail and tip are
    projected with the page's own camera (its view and projection matrices) from poses.bin and
    timeseries.csv read here, and the screenshot's pixels are tested there (dome colour inside the
    dome's projected disc and not around it; arrow colour along the arrow, none before its tail or
    past its tip);
  - each named camera (contact, side, top, closeup) is the preset written into the page, and each
    changes the picture;
  - the URL hash sets time, camera and layout; the overlay layout shows both runs in one viewport.

Exit 0 pass, 1 fail, 77 skipped (no chromium: CTest's SKIP_RETURN_CODE).
Usage: view_browser_test.py REFSHAPE SOURCE_DIR WORK_DIR [--fps]
  --fps: also measure frames per second while playing the one-run page (not a test: printed).
"""
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp_browser  # noqa: E402

ARROW = (0, 200, 70)  # render/renderer.h kArrowColor
FAILURES = []


START = time.monotonic()


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + "%5.1f s  " % (time.monotonic() - START) + what)
    if not ok:
        FAILURES.append(what)
    return ok


def refshape(binary, *args):
    r = subprocess.run([binary] + list(args), capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("refshape %s: exit %d: %s" % (" ".join(args), r.returncode, r.stderr.strip()))
    return r


# ---- the run folder, read here (not through the page) -------------------------------------------
class Run:
    def __init__(self, folder):
        self.folder = folder
        scene = open(os.path.join(folder, "scene.yaml")).read()
        self.bodies = re.findall(r"^  - name: (\S+)$", scene, re.M)
        sensor = re.search(r"^sensor_body: (\S+)$", scene, re.M).group(1)
        self.sensor = self.bodies.index(sensor)
        block = scene.split("  - name: %s\n" % sensor)[1].split("  - name:")[0]
        m = re.search(r"file: ([^,]+), scale: \[1, 1, 1\], xyz: \[0, 0, 0\], quat: \[1, 0, 0, 0\]", block)
        assert m, "the sensor's visual is not an unscaled mesh at the body origin: " + block
        self.dome_centre_B, self.dome_radius = stl_bounds(m.group(1))
        data = open(os.path.join(folder, "poses.bin"), "rb").read()
        assert data[:8] == b"RSPOSE01"
        n_bodies, n_frames = struct.unpack("<II", data[8:16])
        assert n_bodies == len(self.bodies)
        self.n_bodies, self.frames = n_bodies, []
        step = 8 * (1 + 7 * n_bodies)
        for f in range(n_frames):
            values = struct.unpack("<%dd" % (1 + 7 * n_bodies), data[16 + f * step:16 + (f + 1) * step])
            self.frames.append(values)
        lines = open(os.path.join(folder, "timeseries.csv")).read().split("\n")
        header = lines[0].split(",")
        col = {name: i for i, name in enumerate(header)}
        self.t, self.f = [], []
        for line in lines[1:]:
            if not line:
                continue
            cells = line.split(",")
            self.t.append(float(cells[col["t"]]))
            self.f.append(tuple(float(cells[col[c]]) for c in ("f_x", "f_y", "f_z")))

    def sensor_pose(self, t):
        """Position and rotation matrix of the sensor body at t: linear and slerp, as the reader."""
        times = [fr[0] for fr in self.frames]
        i = max(0, min(len(times) - 1, next((k for k in range(len(times)) if times[k] > t), len(times)) - 1))
        j = min(i + 1, len(times) - 1)
        a = 0.0 if j == i else min(1.0, max(0.0, (t - times[i]) / (times[j] - times[i])))
        oi, oj = 1 + 7 * self.sensor, 1 + 7 * self.sensor
        pi, pj = self.frames[i][oi:oi + 7], self.frames[j][oj:oj + 7]
        p = [pi[k] + a * (pj[k] - pi[k]) for k in range(3)]
        q = slerp(pi[3:7], pj[3:7], a)
        return p, quat_matrix(q)

    def force(self, t):
        k = min(range(len(self.t)), key=lambda i: abs(self.t[i] - t))
        return self.f[k]

    def peak_force_time(self):
        k = max(range(len(self.t)), key=lambda i: norm(self.f[i]))
        return self.t[k]


def stl_bounds(path):
    data = open(path, "rb").read()
    n = struct.unpack("<I", data[80:84])[0]
    lo, hi = [1e9] * 3, [-1e9] * 3
    for k in range(n):
        v = struct.unpack("<12f", data[84 + 50 * k:84 + 50 * k + 48])
        for c in range(3):
            for p in (v[3 + c], v[6 + c], v[9 + c]):
                lo[c], hi[c] = min(lo[c], p), max(hi[c], p)
    centre = [(lo[c] + hi[c]) / 2 for c in range(3)]
    return centre, max(hi[c] - lo[c] for c in range(3)) / 2


def norm(v):
    return math.sqrt(sum(x * x for x in v))


def slerp(a, b, s):
    d = sum(x * y for x, y in zip(a, b))
    if d < 0:
        b, d = [-x for x in b], -d
    if d > 0.9995:
        q = [x + s * (y - x) for x, y in zip(a, b)]
    else:
        th = math.acos(d)
        q = [(math.sin((1 - s) * th) * x + math.sin(s * th) * y) / math.sin(th) for x, y in zip(a, b)]
    n = norm(q)
    return [x / n for x in q]


def quat_matrix(q):
    w, x, y, z = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def mat_vec(R, v):
    return [sum(R[r][c] * v[c] for c in range(3)) for r in range(3)]


# ---- projection with the page's camera ------------------------------------------------------------
def project(state, viewport, p):
    """CSS pixel (x right, y down) of world point p in `viewport`, with the page's matrices."""
    V, P = state["view"], state["projection"]  # three.js: column-major
    h = [p[0], p[1], p[2], 1.0]
    cam = [sum(V[c * 4 + r] * h[c] for c in range(4)) for r in range(4)]
    clip = [sum(P[c * 4 + r] * cam[c] for c in range(4)) for r in range(4)]
    assert clip[3] > 0, "point behind the camera"
    ndc = [clip[k] / clip[3] for k in range(3)]
    return (viewport["x"] + (ndc[0] + 1) / 2 * viewport["w"], viewport["y"] + (1 - ndc[1]) / 2 * viewport["h"])


def is_arrow(c):
    return c is not None and all(abs(c[k] - ARROW[k]) <= 40 for k in range(3))


def is_dome(c):
    # The dome's albedo (0.22, 0.24, 0.30) lit by the renderer's lights: dark and bluish; the distal
    # link beside it (0.13, 0.13, 0.14) is grey, the wood brown, the background light.
    return c is not None and max(c) <= 170 and c[2] >= c[0] + 6 and c[2] >= c[1] + 2 and c[2] >= 1.15 * c[0]


def distance_to_segment(q, a, b):
    ab = (b[0] - a[0], b[1] - a[1])
    L2 = ab[0] ** 2 + ab[1] ** 2
    s = 0.0 if L2 == 0 else max(0.0, min(1.0, ((q[0] - a[0]) * ab[0] + (q[1] - a[1]) * ab[1]) / L2))
    return math.hypot(q[0] - a[0] - s * ab[0], q[1] - a[1] - s * ab[1])


def check_dome_and_arrow(img, state, viewport, run, t, scale, where, need_arrow):
    p, R = run.sensor_pose(t)
    c = [p[k] + mat_vec(R, run.dome_centre_B)[k] for k in range(3)]
    centre = project(state, viewport, c)
    # The dome's projected radius: the centre displaced by the dome's radius across the view.
    V = state["view"]
    right = [V[0], V[4], V[8]]  # the camera's x axis in the world (first row of the view matrix)
    edge = project(state, viewport, [c[k] + run.dome_radius * right[k] for k in range(3)])
    r_px = math.hypot(edge[0] - centre[0], edge[1] - centre[1])
    F = run.force(t)
    tip = project(state, viewport, [p[k] + scale * F[k] for k in range(3)])
    tail = project(state, viewport, p)
    arrow_px = math.hypot(tip[0] - tail[0], tip[1] - tail[1])
    inside = (viewport["x"] <= centre[0] < viewport["x"] + viewport["w"] and
              viewport["y"] <= centre[1] < viewport["y"] + viewport["h"])
    if not check(inside and r_px >= 4, "%s: dome projected inside its viewport at (%.0f, %.0f), radius %.1f px"
                 % (where, centre[0], centre[1], r_px)):
        return
    # Dome colour inside half its projected radius, away from the arrow drawn over it.
    # Away from the arrow: its shaft radius min(4 mm, 0.16 |arrow|) in pixels at the dome, + 2 px.
    length = scale * norm(F)
    keep_off = r_px * min(0.004, 0.16 * length) / run.dome_radius + 2.0
    disc, ring = [0, 0], [0, 0]
    for dy in range(-int(2.4 * r_px), int(2.4 * r_px) + 1):
        for dx in range(-int(2.4 * r_px), int(2.4 * r_px) + 1):
            q = (centre[0] + dx, centre[1] + dy)
            if arrow_px > 1 and distance_to_segment(q, tail, tip) < keep_off:
                continue
            d = math.hypot(dx, dy) / r_px
            bucket = disc if d <= 0.8 else ring if 1.7 <= d <= 2.3 else None
            if bucket is None:
                continue
            bucket[0] += 1
            bucket[1] += is_dome(img.pixel(*q))
    f_disc = disc[1] / max(1, disc[0])
    f_ring = ring[1] / max(1, ring[0])
    check(disc[0] >= 8 and f_disc >= 0.6,
          "%s: dome colour inside the projected dome: %d of %d pixels" % (where, disc[1], disc[0]))
    check(f_ring <= 0.5, "%s: the dome ends where projected: dome colour on %d of %d pixels of the ring at "
          "2 radii" % (where, ring[1], ring[0]))
    if arrow_px < 20:
        check(not need_arrow, "%s: arrow of |F| = %.2f N is %.1f px long" % (where, norm(F), arrow_px))
        return
    along = [s / 20 for s in range(7, 19)]  # 35 % .. 90 % of the way from tail to tip
    hits = sum(is_arrow(img.pixel(tail[0] + s * (tip[0] - tail[0]), tail[1] + s * (tip[1] - tail[1])))
               for s in along)
    check(hits == len(along), "%s: arrow colour along the projected arrow (|F| = %.2f N, %.0f px): %d of %d "
          "points" % (where, norm(F), arrow_px, hits, len(along)))
    outside = [(tail[0] - s * (tip[0] - tail[0]), tail[1] - s * (tip[1] - tail[1])) for s in (0.4, 0.6, 0.8)]
    outside += [(tip[0] + s * (tip[0] - tail[0]), tip[1] + s * (tip[1] - tail[1])) for s in (0.25, 0.5)]
    misses = sum(not is_arrow(img.pixel(*q)) for q in outside)
    check(misses == len(outside), "%s: no arrow colour before its tail or past its tip: %d of %d points clear"
          % (where, misses, len(outside)))


def diff_fraction(a, b, box):
    x0, y0, w, h = box
    n = changed = 0
    for y in range(y0 + 2, y0 + h - 2, 4):
        for x in range(x0 + 2, x0 + w - 2, 4):
            pa, pb = a.pixel(x, y), b.pixel(x, y)
            n += 1
            changed += max(abs(pa[k] - pb[k]) for k in range(3)) > 24
    return changed / max(1, n)


def expected_eye(preset, aspect):
    """The preset as the page must apply it (viewer.js applyCamera, viewer/README.md)."""
    eye, target = preset["eye"], preset["target"]
    d_vec = [eye[k] - target[k] for k in range(3)]
    d = norm(d_vec)
    u = [x / d for x in d_vec]
    if aspect < 1:
        d /= aspect
    up = preset["up"]
    up = [x / norm(up) for x in up]
    if abs(up[2]) < 0.999:
        dot = sum(up[k] * u[k] for k in range(3))
        perp = [up[k] - dot * u[k] for k in range(3)]
        perp = [x / norm(perp) for x in perp]
        u = [u[k] - 1e-3 * perp[k] for k in range(3)]
        u = [x / norm(u) for x in u]
    return [target[k] + d * u[k] for k in range(3)], target


def tree_cpu_seconds(root):
    """User + system CPU time of `root` and all its descendants [s] (/proc/PID/stat)."""
    parent, cpu = {}, {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            f = open("/proc/%s/stat" % d).read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parent[int(d)] = int(f[1])
        cpu[int(d)] = (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")
    total = 0.0
    for pid in cpu:
        p = pid
        while p in parent and p != root:
            p = parent[p]
        if p == root:
            total += cpu[pid]
    return total


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    binary, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
    measure_fps = "--fps" in sys.argv[4:]
    chromium = cdp_browser.find_chromium()
    if not chromium:
        print("SKIP: chromium is not installed (scripts/setup.sh installs Debian's chromium); "
              "the viewer's browser tests did not run")
        return 77
    started = time.monotonic()
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    wood = os.path.join(source, "scenarios", "wood_contact.yaml")
    runs_dir = os.path.join(work, "runs")
    refshape(binary, "run", wood, "--out", os.path.join(runs_dir, "wood"))
    refshape(binary, "run", wood, "--set", "strategy.type=stop", "--out", os.path.join(runs_dir, "wood_stop"))
    page = os.path.join(work, "cmp.html")
    one = os.path.join(work, "wood.html")
    r = refshape(binary, "view", os.path.join(runs_dir, "wood"), os.path.join(runs_dir, "wood_stop"), "--out", page)
    print(r.stderr.strip())
    refshape(binary, "view", os.path.join(runs_dir, "wood"), "--out", one)
    size = os.path.getsize(one)
    check(size < 5e6, "the 6 s wood run's page is %.2f MB (< 5 MB)" % (size / 1e6))
    runs = [Run(os.path.join(runs_dir, "wood")), Run(os.path.join(runs_dir, "wood_stop"))]
    t_peak = runs[0].peak_force_time()

    shots = os.path.join(work, "screenshots")
    os.makedirs(shots)
    browser = cdp_browser.Browser(chromium, 1280, 800, log_path=os.path.join(work, "chromium.log"))
    try:
        browser.open_page()
        ready = "window.refshapeViewer && (window.refshapeViewer.ready || window.refshapeViewer.error)"
        browser.navigate("file://%s#t=%.6f&camera=contact" % (page, t_peak), ready)
        check(browser.evaluate("window.refshapeViewer.error") is None,
              "the page started: %s" % browser.evaluate("window.refshapeViewer.error"))
        errors = browser.errors()
        check(not errors, "no console error after loading" + ("" if not errors else ": " + "; ".join(errors)))
        state = browser.evaluate("window.refshapeViewer.state()")
        data_cameras = browser.evaluate("window.refshapeViewer.data.cameras")
        check(abs(state["t"] - t_peak) < 1e-6 and state["camera"] == "contact",
              "the URL hash set t = %.4f s and the contact camera" % state["t"])
        check(len(state["viewports"]) == 2 and state["layout"] == "side", "two runs side by side")
        labels = browser.evaluate("Array.from(document.querySelectorAll('.vlabel')).map(e => e.textContent)")
        compare = subprocess.run([binary, "compare", os.path.join(runs_dir, "wood"),
                                  os.path.join(runs_dir, "wood_stop"), "--format", "csv"],
                                 capture_output=True, text=True).stdout.split("\n")[0]
        check(len(labels) == 2 and all(lab in compare for lab in labels) and labels[0] != labels[1],
              "each viewport labelled as plot and compare label the runs: %s (compare: %s)" % (labels, compare))
        png, img = browser.screenshot()
        open(os.path.join(shots, "contact.png"), "wb").write(png)
        for k, vp in enumerate(state["viewports"]):
            check_dome_and_arrow(img, state, vp, runs[vp["runs"][0]], state["t"], state["force_scale"],
                                 "contact camera, run %d (%s)" % (k, labels[k]), need_arrow=(k == 0))

        # The named cameras: each the preset in the page, each a different picture.
        pictures = {"contact": img}
        aspect = state["viewports"][0]["w"] / state["viewports"][0]["h"]
        for name in ("side", "top", "closeup", "contact"):
            browser.evaluate("window.refshapeViewer.setCamera(%s)" % json.dumps(name))
            s = browser.evaluate("window.refshapeViewer.state()")
            eye, target = expected_eye(data_cameras[name], aspect)
            err = max(abs(s["eye"][k] - eye[k]) for k in range(3)) + max(abs(s["target"][k] - target[k]) for k in range(3))
            check(s["camera"] == name and err < 1e-6 and abs(s["fov"] - data_cameras[name]["fov_deg"]) < 1e-9,
                  "camera %s: eye %s, target %s as the preset (error %.1e m)"
                  % (name, [round(x, 4) for x in s["eye"]], [round(x, 4) for x in s["target"]], err))
            png, shot = browser.screenshot()
            open(os.path.join(shots, name + ".png"), "wb").write(png)
            if name != "contact":
                pictures[name] = shot
            if name in ("closeup", "contact"):
                check_dome_and_arrow(shot, s, s["viewports"][0], runs[0], s["t"], s["force_scale"],
                                     "%s camera, run 0" % name, need_arrow=False)
        box = (0, 0, state["canvas"]["width"], state["canvas"]["height"])
        names = list(pictures)
        for i in range(len(names)):
            for j in range(i + 1, len(names)):
                f = diff_fraction(pictures[names[i]], pictures[names[j]], box)
                check(f > 0.05, "cameras %s and %s differ on %.0f %% of the picture" % (names[i], names[j], 100 * f))

        # The slider: moved as a user moves it (its value, then an input event).
        # The time is set at once, the row shown at the next frame drawn: wait for both.
        before = browser.evaluate("window.refshapeViewer.state().rows[0]")
        browser.evaluate("(() => { const s = document.getElementById('time'); s.value = '3.5'; "
                         "s.dispatchEvent(new Event('input')); })()")
        browser.wait_until("(() => { const s = window.refshapeViewer.state(); "
                           "return Math.abs(s.t - 3.5) < 1e-9 && s.rows[0] !== %d; })()" % before)
        s = browser.evaluate("window.refshapeViewer.state()")
        check(abs(s["t"] - 3.5) < 1e-9 and s["rows"][0] >= 0 and abs(runs[0].t[s["rows"][0]] - 3.5) < 1e-6,
              "the slider sets the time (3.5 s) and the series row shown (%d)" % s["rows"][0])

        # The hash again: another time, the side camera, the overlay layout.
        browser.navigate("file://%s#t=1.0&camera=side&layout=overlay" % page, ready)
        s = browser.evaluate("window.refshapeViewer.state()")
        check(abs(s["t"] - 1.0) < 1e-9 and s["camera"] == "side" and s["layout"] == "overlay" and
              len(s["viewports"]) == 1 and s["viewports"][0]["runs"] == [0, 1],
              "the hash #t=1.0&camera=side&layout=overlay: one viewport with both runs")
        browser.evaluate("window.refshapeViewer.setTime(%r); window.refshapeViewer.setCamera('contact')" % t_peak)
        png, _ = browser.screenshot()
        open(os.path.join(shots, "overlay.png"), "wb").write(png)
        # Playing moves the time on: waited for (animation frames come late on a loaded host), not
        # given a fixed time.
        browser.evaluate("window.refshapeViewer.setTime(0.5); window.refshapeViewer.play()")
        browser.wait_until("window.refshapeViewer.state().t > 0.5")
        s = browser.evaluate("window.refshapeViewer.pause(), window.refshapeViewer.state()")
        check(s["t"] > 0.5 and not s["playing"], "play moves the time on (to %.3f s)" % s["t"])
        errors = browser.errors()
        check(not errors, "no console error at the end" + ("" if not errors else ": " + "; ".join(errors)))

        if measure_fps:
            # Not a test (a timing): frames per second while playing the one-run page, counted in
            # the page with requestAnimationFrame, and the CPU time all of chromium's processes
            # spent per frame meanwhile (/proc), which a loaded host does not change.
            for frag in ("aa=0", "aa=1"):
                browser.navigate("file://%s#%s&camera=contact&slow=0&speed=0.25" % (one, frag), ready)
                browser.evaluate("window.refshapeViewer.measureFps(2000)", await_promise=True)  # warm up
                cpu0 = tree_cpu_seconds(browser.proc.pid)
                m = browser.evaluate("window.refshapeViewer.measureFps(5000)", await_promise=True)
                cpu = tree_cpu_seconds(browser.proc.pid) - cpu0
                st = browser.evaluate("window.refshapeViewer.state()")
                print("fps, one run, %s, %dx%d canvas (drawing buffer %dx%d), antialias %s: %.1f frames/s "
                      "over %.1f s; chromium CPU %.1f ms per frame; load average %s"
                      % (frag, st["canvas"]["width"], st["canvas"]["height"], m["drawing_buffer"][0],
                         m["drawing_buffer"][1], st["antialias"], m["fps"], m["seconds"],
                         1000 * cpu / max(1, m["frames"]), open("/proc/loadavg").read().split()[0]))
    finally:
        browser.close()
    print("screenshots in %s; %.1f s" % (shots, time.monotonic() - started))
    if FAILURES:
        print("%d check(s) failed" % len(FAILURES))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
