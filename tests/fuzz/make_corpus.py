#!/usr/bin/env python3
"""Writes the seed corpus of the fuzz targets into tests/fuzz/corpus/<target>/ (deterministic;
rerun after a message or file-format change). Inputs a fuzzer found are kept as
corpus/<target>/found-<what>; this script leaves those alone. CDR seeds follow the berth_msgs IDL (XCDR1, little
endian, alignment relative to the body after the 4-byte encapsulation header)."""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


class Cdr:
    def __init__(self):
        self.b = bytearray()

    def align(self, n):
        while len(self.b) % n:
            self.b.append(0)

    def put(self, fmt, *v):
        size = struct.calcsize("<" + fmt.lstrip("0123456789")[0])
        self.align(size)
        self.b += struct.pack("<" + fmt, *v)

    def string(self, s):
        data = s.encode() + b"\0"
        self.put("I", len(data))
        self.b += data

    def header(self, sec, nsec, frame):
        self.put("i", sec)
        self.put("I", nsec)
        self.string(frame)

    def point(self, x, y, z=0.0):
        self.put("ddd", x, y, z)

    def payload(self):
        return b"\x00\x01\x00\x00" + bytes(self.b)


def wall(c, sx, sy, ex, ey, role, clearance, n):
    c.point(sx, sy)
    c.point(ex, ey)
    c.put("B", role)
    c.put("d", clearance)
    c.put("I", n)


def thrust(step, t, mode):
    c = Cdr()
    c.header(12, 500000000, "base_link")
    c.put("Q", step)
    c.put("4d", *t)
    c.put("B", mode)
    c.put("d", 3.25)
    c.put("f", 1.5)
    return c.payload()


def detection(walls, detected=True):
    c = Cdr()
    c.header(3, 200000000, "map")
    c.put("B", 1 if detected else 0)
    c.put("B", 1 if detected else 0)
    c.point(10.0, -5.0)
    c.put("d", 0.0)
    c.point(8.0, -5.0)
    c.put("I", len(walls))
    for w in walls:
        wall(c, *w)
    c.put("d", 1.2)
    c.put("d", 0.9)
    c.put("9d", *[0.01 if i % 4 == 0 else 0.0 for i in range(9)])
    c.put("I", 240)
    c.put("I", len(walls))
    c.put("d", 0.0)
    c.put("f", 4.5)
    return c.payload()


def episode(state):
    c = Cdr()
    c.header(30, 0, "map")
    c.put("B", state)
    c.put("Q", 300)

    for v in (30.0, 0.01, 0.2, 0.005, 0.001, 0.8, 0.0, 9.5, 2.0):
        c.put("d", v)
    c.put("I", 0)
    return c.payload()


def wall_only():
    c = Cdr()
    wall(c, 8.0, -4.0, 12.0, -4.0, 1, 0.7, 80)
    return c.payload()


def u_dock_ranges(n=720, x0=5.0, y0=-4.5):
    """Ranges of a 360-degree scan from (x0, y0) heading 0 of the paper's U dock at (10, -5)."""
    walls = [((8.0, -3.5), (12.0, -3.5)), ((8.0, -6.5), (12.0, -6.5)), ((12.0, -6.5), (12.0, -3.5))]
    out = []
    for i in range(n):
        a = -math.pi + i * 2 * math.pi / n
        dx, dy = math.cos(a), math.sin(a)
        best = float("inf")
        for (ax, ay), (bx, by) in walls:
            ex, ey = bx - ax, by - ay
            den = dx * ey - dy * ex
            if abs(den) < 1e-12:
                continue
            t = ((ax - x0) * ey - (ay - y0) * ex) / den
            s = ((ax - x0) * dy - (ay - y0) * dx) / den
            if t > 0 and 0 <= s <= 1:
                best = min(best, t)
        out.append(best if best < 50 else float("inf"))
    return out


def main():
    corpus = os.path.join(HERE, "corpus")
    # Generated seeds are rewritten; inputs a fuzzer found (kept by hand as found-*) stay.
    for root, _, files in os.walk(corpus):
        for f in files:
            if not f.startswith("found-"):
                os.remove(os.path.join(root, f))
    seeds = {t: {} for t in ("params", "scan_json", "perception", "cdr", "scan_cdr")}

    # params: the real parameter files and a few small ones.
    for f in sorted(os.listdir(os.path.join(ROOT, "config"))):
        if f.endswith(".yaml"):
            seeds["params"][f] = open(os.path.join(ROOT, "config", f), "rb").read()
    seeds["params"]["small.yaml"] = (b"berth_fuzz:\n  ros__parameters:\n    mppi: {samples: 512}\n    w: 2.5\n"
                                     b"    flag: false\n    profile: paper\n    list: [1, 2, 3]\n    any_list: []\n")
    seeds["params"]["override.yaml"] = b"w=[1, 2]\nberth_fuzz:\n  ros__parameters:\n    name: \"x\"\n"
    seeds["params"]["perception.yaml"] = (b"berth_perception:\n  ros__parameters:\n    detector:\n"
                                          b"      dbscan: {eps: 0.3}\n    tracker: {gate: 3.0}\n")

    # scan_json
    r = u_dock_ranges(360)
    js = ", ".join("null" if math.isinf(v) else f"{v:.4f}" for v in r)
    seeds["scan_json"]["dock.json"] = (f'{{"angle_min": {-math.pi:.6f}, "angle_increment": {2 * math.pi / 360:.6f}, '
                                       f'"range_max": 50.0, "range_min": 0.0, "ranges": [{js}]}}').encode()
    seeds["scan_json"]["small.json"] = b'{"angle_min": -1.0, "angle_increment": 0.5, "range_max": 10, "ranges": [1, null, 2.5e0]}'
    seeds["scan_json"]["extra.json"] = b'{"x": {"y": [true, false, "s\\u0041"]}, "angle_min": 0, "angle_increment": 1, "range_max": 1, "ranges": []}'

    # perception: 6 doubles, then float ranges
    def scan_bin(ranges, x=0.0, y=0.0, n=None):
        n = n or len(ranges)
        return struct.pack("<6d", -math.pi, 2 * math.pi / n, 0.1, 50.0, x, y) + struct.pack(f"<{len(ranges)}f", *ranges)
    seeds["perception"]["front.bin"] = scan_bin(u_dock_ranges(720), 5.0, -4.5)
    seeds["perception"]["coarse.bin"] = scan_bin(u_dock_ranges(180), 5.0, -4.5)
    seeds["perception"]["empty_sea.bin"] = scan_bin([float("inf")] * 360)
    seeds["perception"]["nan.bin"] = scan_bin([float("nan")] * 64 + [3.0] * 64)
    # Regression: a denormal angle_increment once overflowed the ray-index arithmetic (UB found
    # by the CI fuzz run); a huge angle_min the same.
    dock = u_dock_ranges(720, 5.0, -4.5)
    seeds["perception"]["tiny_increment.bin"] = struct.pack("<6d", -math.pi, 1e-300, 0.1, 50.0, 5.0, -4.5) + \
        struct.pack(f"<{len(dock)}f", *dock)
    seeds["perception"]["huge_angle_min.bin"] = struct.pack("<6d", 1e300, 2 * math.pi / 720, 0.1, 50.0, 5.0, -4.5) + \
        struct.pack(f"<{len(dock)}f", *dock)

    # cdr
    seeds["cdr"]["thrust.cdr"] = thrust(42, (100.0, -50.0, 0.0, 25.0), 0)
    seeds["cdr"]["thrust_idle.cdr"] = thrust(0, (0.0, 0.0, 0.0, 0.0), 3)
    seeds["cdr"]["detection.cdr"] = detection([(8, -3.5, 12, -3.5, 1, 0.8, 90), (8, -6.5, 12, -6.5, 2, 0.8, 85),
                                               (12, -6.5, 12, -3.5, 3, 1.9, 60)])
    seeds["cdr"]["detection_none.cdr"] = detection([], detected=False)
    seeds["cdr"]["episode.cdr"] = episode(2)
    seeds["cdr"]["wall.cdr"] = wall_only()

    # scan_cdr: a type byte (0 LaserScan, 1 Odometry), then the sample as a bag stores it
    def laser_scan(ranges):
        c = Cdr()
        c.header(12, 500000000, "lidar")
        c.put("7f", -math.pi, math.pi, 2 * math.pi / len(ranges), 0.0, 0.1, 0.1, 50.0)
        c.put("I", len(ranges))
        for v in ranges:
            c.put("f", v)
        c.put("I", 0)
        return c.payload()
    seeds["scan_cdr"]["scan.cdr"] = b"\0" + laser_scan(u_dock_ranges(360))
    seeds["scan_cdr"]["scan_small.cdr"] = b"\0" + laser_scan([1.0, float("inf"), 2.5])
    odom = Cdr()
    odom.header(12, 0, "map")
    odom.string("base_link")
    odom.put("7d", 6.0, -5.0, 0.0, 0.0, 0.0, math.sin(0.1), math.cos(0.1))
    odom.put("78d", *([0.0] * 78))
    seeds["scan_cdr"]["odom.cdr"] = b"\1" + odom.payload()

    for t, files in seeds.items():
        d = os.path.join(corpus, t)
        os.makedirs(d, exist_ok=True)
        for name, data in files.items():
            with open(os.path.join(d, name), "wb") as f:
                f.write(data)
        print(f"corpus/{t}: {len(files)} seeds")


if __name__ == "__main__":
    main()
