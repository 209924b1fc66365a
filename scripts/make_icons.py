#!/usr/bin/env python3
"""Generate the CLPT Lab web icons using only the Python standard library.

Emblem: dark navy tile, a cyan glider chevron in the lower left, a dashed
orange path curving towards a white goal dot (with a faint ring) in the
upper right.

Outputs (relative to the repository root):
    web/icons/icon-192.png
    web/icons/icon-512.png
    web/icons/icon-maskable-512.png   (full bleed, emblem inside the safe zone)
    web/favicon.ico                   (32x32, one PNG-compressed entry)

Run:  python3 scripts/make_icons.py
The output is deterministic, so re-running it produces identical files.
"""

import math
import os
import struct
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

NAVY = (11, 26, 51)
NAVY_EDGE = (27, 52, 92)
CYAN = (56, 220, 240)
ORANGE = (255, 150, 40)
WHITE = (250, 250, 250)


# ---------------------------------------------------------------- PNG / ICO


def png_bytes(width, height, rgba):
    """Encode an RGBA8 image (bytes/bytearray, row-major) as PNG."""

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    stride = width * 4
    raw = bytearray()
    for y in range(height):
        raw.append(0)  # filter type 0 (None)
        raw += rgba[y * stride:(y + 1) * stride]
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(bytes(raw), 9))
        + chunk(b"IEND", b"")
    )


def ico_bytes(size, png):
    """An ICO file holding a single PNG image (supported by all current browsers)."""
    dim = 0 if size >= 256 else size
    header = struct.pack("<HHH", 0, 1, 1)
    entry = struct.pack("<BBBBHHII", dim, dim, 0, 0, 1, 32, len(png), 6 + 16)
    return header + entry + png


# ---------------------------------------------------------------- geometry


def seg_dist(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    l2 = dx * dx + dy * dy
    t = 0.0 if l2 == 0 else max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / l2))
    qx, qy = ax + t * dx - px, ay + t * dy - py
    return math.sqrt(qx * qx + qy * qy)


def polygon_sdf(px, py, pts):
    """Signed distance to a simple polygon (negative inside)."""
    d = float("inf")
    inside = False
    n = len(pts)
    for i in range(n):
        ax, ay = pts[i]
        bx, by = pts[(i + 1) % n]
        d = min(d, seg_dist(px, py, ax, ay, bx, by))
        if (ay > py) != (by > py):
            x_cross = ax + (py - ay) * (bx - ax) / (by - ay)
            if px < x_cross:
                inside = not inside
    return -d if inside else d


def rounded_rect_sdf(px, py, cx, cy, hw, hh, r):
    qx = abs(px - cx) - hw + r
    qy = abs(py - cy) - hh + r
    ox, oy = max(qx, 0.0), max(qy, 0.0)
    return math.sqrt(ox * ox + oy * oy) + min(max(qx, qy), 0.0) - r


def quad_bezier(p0, p1, p2, t):
    u = 1 - t
    return (
        u * u * p0[0] + 2 * u * t * p1[0] + t * t * p2[0],
        u * u * p0[1] + 2 * u * t * p1[1] + t * t * p2[1],
    )


class Canvas:
    """Float RGBA canvas with coverage-based (analytic) anti-aliasing.

    Shapes are given in unit coordinates (0..1, y down) and mapped through an
    affine transform (scale + offset) so the same emblem can be drawn full size
    or shrunk into the maskable safe zone.
    """

    def __init__(self, size):
        self.size = size
        self.px = [[0.0, 0.0, 0.0, 0.0] for _ in range(size * size)]  # premultiplied
        self.scale = 1.0
        self.offset = 0.0

    def to_px(self, u):
        return (u * self.scale + self.offset) * self.size

    def layer(self, colour, alpha, sdf_unit, bbox_unit):
        """Composite one shape: sdf_unit(x, y) in unit coords, bbox in unit coords."""
        s = self.size
        unit_per_px = 1.0 / (self.scale * s)
        x0, y0, x1, y1 = bbox_unit
        ix0 = max(0, int(math.floor(self.to_px(x0))) - 2)
        iy0 = max(0, int(math.floor(self.to_px(y0))) - 2)
        ix1 = min(s, int(math.ceil(self.to_px(x1))) + 2)
        iy1 = min(s, int(math.ceil(self.to_px(y1))) + 2)
        r, g, b = (c / 255.0 for c in colour)
        for iy in range(iy0, iy1):
            uy = ((iy + 0.5) / s - self.offset) / self.scale
            row = iy * s
            for ix in range(ix0, ix1):
                ux = ((ix + 0.5) / s - self.offset) / self.scale
                d_px = sdf_unit(ux, uy) / unit_per_px
                cov = 0.5 - d_px
                if cov <= 0.0:
                    continue
                a = alpha * (1.0 if cov >= 1.0 else cov)
                p = self.px[row + ix]
                p[0] = r * a + p[0] * (1 - a)
                p[1] = g * a + p[1] * (1 - a)
                p[2] = b * a + p[2] * (1 - a)
                p[3] = a + p[3] * (1 - a)

    def fill(self, colour):
        r, g, b = (c / 255.0 for c in colour)
        for p in self.px:
            p[0], p[1], p[2], p[3] = r, g, b, 1.0

    def rgba8(self):
        out = bytearray(self.size * self.size * 4)
        for i, (r, g, b, a) in enumerate(self.px):
            if a > 0:
                out[4 * i + 0] = min(255, int(round(r / a * 255)))
                out[4 * i + 1] = min(255, int(round(g / a * 255)))
                out[4 * i + 2] = min(255, int(round(b / a * 255)))
            out[4 * i + 3] = min(255, int(round(a * 255)))
        return out


# ---------------------------------------------------------------- emblem

START = (0.27, 0.73)
CTRL = (0.26, 0.27)
GOAL = (0.73, 0.29)


def draw_emblem(cv, bold=False):
    """Draw path, goal and glider in unit coordinates."""
    w = 1.6 if bold else 1.0  # stroke multiplier for tiny sizes

    # Dashed orange path: sample the Bezier by arc length, emit dashes as
    # capsule chains. Path runs from just ahead of the glider to the goal ring.
    samples = [quad_bezier(START, CTRL, GOAL, i / 400) for i in range(401)]
    acc = [0.0]
    for (ax, ay), (bx, by) in zip(samples, samples[1:]):
        acc.append(acc[-1] + math.hypot(bx - ax, by - ay))
    total = acc[-1]
    s_begin, s_end = 0.13, total - 0.12
    dash, gap = (0.085, 0.05) if not bold else (0.16, 0.09)
    half = 0.022 * w

    def point_at(s):
        for i in range(1, len(acc)):
            if acc[i] >= s:
                t = (s - acc[i - 1]) / max(1e-9, acc[i] - acc[i - 1])
                ax, ay = samples[i - 1]
                bx, by = samples[i]
                return (ax + t * (bx - ax), ay + t * (by - ay))
        return samples[-1]

    s = s_begin
    while s < s_end:
        e = min(s + dash, s_end)
        pts = [point_at(s + (e - s) * k / 6) for k in range(7)]

        def sdf(x, y, pts=pts):
            return min(seg_dist(x, y, *pts[k], *pts[k + 1]) for k in range(6)) - half

        xs = [p[0] for p in pts]
        ys = [p[1] for p in pts]
        cv.layer(ORANGE, 1.0, sdf, (min(xs) - half, min(ys) - half, max(xs) + half, max(ys) + half))
        s = e + gap

    # Goal: faint ring + solid white dot.
    gx, gy = GOAL
    ring_r, ring_w = 0.115, 0.014 * w
    cv.layer(
        WHITE,
        0.55,
        lambda x, y: abs(math.hypot(x - gx, y - gy) - ring_r) - ring_w,
        (gx - 0.15, gy - 0.15, gx + 0.15, gy + 0.15),
    )
    dot_r = 0.065 if not bold else 0.085
    cv.layer(
        WHITE,
        1.0,
        lambda x, y: math.hypot(x - gx, y - gy) - dot_r,
        (gx - dot_r, gy - dot_r, gx + dot_r, gy + dot_r),
    )

    # Glider chevron at START, pointing along the initial path tangent.
    tx, ty = CTRL[0] - START[0], CTRL[1] - START[1]
    tl = math.hypot(tx, ty)
    tx, ty = tx / tl, ty / tl
    # rotate the tangent slightly towards the goal so the glider "aims" there
    ang = math.atan2(ty, tx) + math.radians(40)
    fx, fy = math.cos(ang), math.sin(ang)  # forward
    nx, ny = -fy, fx  # normal
    sc = 0.15 if not bold else 0.19
    cx, cy = START

    def local(a, b):  # a along forward, b along normal
        return (cx + (a * fx + b * nx) * sc, cy + (a * fy + b * ny) * sc)

    chevron = [local(0.9, 0.0), local(-0.7, 0.85), local(-0.25, 0.0), local(-0.7, -0.85)]
    xs = [p[0] for p in chevron]
    ys = [p[1] for p in chevron]
    cv.layer(
        CYAN,
        1.0,
        lambda x, y: polygon_sdf(x, y, chevron),
        (min(xs), min(ys), max(xs), max(ys)),
    )


def make_icon(size, maskable=False, bold=False):
    cv = Canvas(size)
    if maskable:
        # Full-bleed background; emblem shrunk into the central safe zone
        # (a circle of 40 % radius must contain everything important).
        cv.fill(NAVY)
        cv.scale, cv.offset = 0.72, 0.14
        draw_emblem(cv, bold)
    else:
        # Rounded tile on transparent background, thin lighter rim.
        cv.layer(NAVY_EDGE, 1.0, lambda x, y: rounded_rect_sdf(x, y, 0.5, 0.5, 0.5, 0.5, 0.2), (0, 0, 1, 1))
        cv.layer(NAVY, 1.0, lambda x, y: rounded_rect_sdf(x, y, 0.5, 0.5, 0.48, 0.48, 0.185), (0, 0, 1, 1))
        draw_emblem(cv, bold)
    return png_bytes(size, size, cv.rgba8())


def write(rel, data):
    path = os.path.join(ROOT, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)
    print(f"wrote {rel} ({len(data)} bytes)")


def main():
    write("web/icons/icon-192.png", make_icon(192))
    write("web/icons/icon-512.png", make_icon(512))
    write("web/icons/icon-maskable-512.png", make_icon(512, maskable=True))
    write("web/favicon.ico", ico_bytes(32, make_icon(32, bold=True)))


if __name__ == "__main__":
    main()
