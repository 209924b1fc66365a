#!/usr/bin/env python3
"""Builds the coastline assets assets/coast/land-{110m,50m,10m}.bin from
Natural Earth land (npm package world-atlas 2.0.2, TopoJSON; ISC licence).

    python3 scripts/make_coast.py            # fetches world-atlas with `npm pack`
    python3 scripts/make_coast.py --tgz world-atlas-2.0.2.tgz

The binary format is documented in docs/coast.md. The script also writes
assets/coast/manifest.json: for each file its counts, its bounding box, its
SHA-256, the simplification applied and, as an independent check for the
Rust decoder's tests, the even-odd land/water state of probe points computed
here in Python from the very rings that were encoded.

Only the standard library is used; the output is deterministic.
"""

import argparse
import gzip
import hashlib
import io
import json
import math
import struct
import subprocess
import sys
import tarfile
import tempfile
import zlib
from pathlib import Path

VERSION = "2.0.2"
MAGIC = b"CLPTLAND"
FORMAT_VERSION = 1
HEADER_LEN = 64
EARTH_RADIUS_M = 6_371_000.0

# Douglas-Peucker tolerance per scale, metres (local equirectangular at the
# ring's latitude). Each is below what the scale is used for: 1:10m is drawn
# on maps 20-60 km wide and is the land mask of the integrator (the source's
# own quantum there is ~330 m x 190 m at 34 N), 1:50m on maps of a few hundred
# km, 1:110m on ocean-basin and world maps.
SCALES = [
    # (name, scale denominator, tolerance m)
    ("110m", 110_000_000, 5_000.0),
    ("50m", 50_000_000, 1_000.0),
    ("10m", 10_000_000, 100.0),
]

# Probe points (lat, lon, what they are): the manifest records the even-odd
# state the encoder's own rings give them at each scale.
PROBES = [
    (33.689, -78.887, "Myrtle Beach, SC"),
    (34.000, -81.035, "Columbia, SC"),
    (39.739, -104.990, "Denver, CO"),
    (48.857, 2.352, "Paris"),
    (51.507, -0.128, "London"),
    (-33.869, 151.209, "Sydney"),
    (35.690, 139.692, "Tokyo"),
    (-15.794, -47.882, "Brasilia"),
    (55.756, 37.617, "Moscow"),
    (-1.292, 36.822, "Nairobi"),
    (30.0, -40.0, "North Atlantic"),
    (0.0, -150.0, "Equatorial Pacific"),
    (-40.0, 80.0, "South Indian Ocean"),
    (33.3, -78.4, "Long Bay offshore"),
    (43.0, 34.0, "Black Sea"),
    (41.7, -87.0, "Lake Michigan"),
    (41.0, 51.0, "Caspian Sea"),
    (-75.0, 0.0, "Antarctica"),
    (72.0, -40.0, "Greenland"),
]


def log(*a):
    print(*a, file=sys.stderr)


def fetch_tgz(workdir: Path) -> Path:
    subprocess.run(["npm", "pack", f"world-atlas@{VERSION}", "--silent"], cwd=workdir, check=True,
                   stdout=subprocess.DEVNULL)
    return workdir / f"world-atlas-{VERSION}.tgz"


def read_package(tgz: Path):
    out = {}
    with tarfile.open(tgz, "r:gz") as tar:
        for m in tar.getmembers():
            name = m.name.split("/", 1)[-1]
            if name in ("LICENSE", "package.json") or name.startswith("land-"):
                f = tar.extractfile(m)
                if f is not None:
                    out[name] = f.read()
    return out


def decode_topology(topo):
    """Polygons as lists of rings of quantized (qx, qy) points, rings open
    (no repeated closing point). Coordinates stay on the source's grid."""
    tr = topo["transform"]
    arcs = []
    for arc in topo["arcs"]:
        x = y = 0
        pts = []
        for dx, dy in arc:
            x += dx
            y += dy
            pts.append((x, y))
        arcs.append(pts)
    geoms = topo["objects"]["land"]["geometries"]
    polys = []
    for g in geoms:
        plist = g["arcs"] if g["type"] == "MultiPolygon" else [g["arcs"]]
        for p in plist:
            rings = []
            for r in p:
                pts = []
                for a in r:
                    seg = arcs[a] if a >= 0 else list(reversed(arcs[~a]))
                    if pts:
                        seg = seg[1:]  # arcs share their end points
                    pts.extend(seg)
                if len(pts) > 1 and pts[0] == pts[-1]:
                    pts.pop()
                rings.append(pts)
            polys.append(rings)
    return tr, polys


class Geo:
    def __init__(self, tr):
        self.kx, self.ky = tr["scale"]
        self.x0, self.y0 = tr["translate"]

    def lonlat(self, q):
        return self.x0 + q[0] * self.kx, self.y0 + q[1] * self.ky

    def metres_per_unit(self, lat_deg):
        r = math.radians(1.0) * EARTH_RADIUS_M
        return self.kx * r * math.cos(math.radians(lat_deg)), self.ky * r


def dp(points, mx, my, tol):
    """Douglas-Peucker on an open polyline (end points kept); returns kept indices."""
    n = len(points)
    keep = [False] * n
    keep[0] = keep[-1] = True
    stack = [(0, n - 1)]
    tol2 = tol * tol
    while stack:
        a, b = stack.pop()
        if b <= a + 1:
            continue
        ax, ay = points[a][0] * mx, points[a][1] * my
        bx, by = points[b][0] * mx, points[b][1] * my
        ux, uy = bx - ax, by - ay
        uu = ux * ux + uy * uy
        best, bi = -1.0, -1
        for i in range(a + 1, b):
            px, py = points[i][0] * mx - ax, points[i][1] * my - ay
            if uu == 0.0:
                d2 = px * px + py * py
            else:
                t = max(0.0, min(1.0, (px * ux + py * uy) / uu))
                ex, ey = px - t * ux, py - t * uy
                d2 = ex * ex + ey * ey
            if d2 > best:
                best, bi = d2, i
        if best > tol2:
            keep[bi] = True
            stack.append((a, bi))
            stack.append((bi, b))
    return [i for i in range(n) if keep[i]]


def simplify_ring(ring, geo, tol):
    if tol <= 0 or len(ring) <= 4:
        return list(ring)
    lat = sum(geo.lonlat(q)[1] for q in ring[:: max(1, len(ring) // 64)]) / len(ring[:: max(1, len(ring) // 64)])
    mx, my = geo.metres_per_unit(lat)
    # Anchor at the first point and the point farthest from it; simplify both halves.
    x0, y0 = ring[0]
    far = max(range(len(ring)), key=lambda i: ((ring[i][0] - x0) * mx) ** 2 + ((ring[i][1] - y0) * my) ** 2)
    if far == 0:
        return list(ring)
    a = ring[: far + 1]
    b = ring[far:] + [ring[0]]
    ka = [a[i] for i in dp(a, mx, my, tol)]
    kb = [b[i] for i in dp(b, mx, my, tol)]
    return ka[:-1] + kb[:-1]


def ring_area_km2(ring, geo):
    lat = geo.lonlat(ring[0])[1]
    mx, my = geo.metres_per_unit(lat)
    s = 0.0
    n = len(ring)
    for i in range(n):
        x1, y1 = ring[i]
        x2, y2 = ring[(i + 1) % n]
        s += x1 * y2 - x2 * y1
    return abs(s) * 0.5 * mx * my / 1e6


def segments(rings):
    for ri, ring in enumerate(rings):
        n = len(ring)
        for i in range(n):
            yield ri, i, ring[i], ring[(i + 1) % n]


def orient(a, b, c):
    v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (v > 0) - (v < 0)


def on_seg(a, b, c):
    return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])


def intersects(p1, p2, p3, p4):
    d1, d2 = orient(p3, p4, p1), orient(p3, p4, p2)
    d3, d4 = orient(p1, p2, p3), orient(p1, p2, p4)
    if d1 != d2 and d3 != d4 and d1 != 0 and d2 != 0 and d3 != 0 and d4 != 0:
        return True
    if d1 == 0 and on_seg(p3, p4, p1):
        return True
    if d2 == 0 and on_seg(p3, p4, p2):
        return True
    if d3 == 0 and on_seg(p1, p2, p3):
        return True
    if d4 == 0 and on_seg(p1, p2, p4):
        return True
    return False


def crossing_rings(rings, cell=200):
    """Indices of rings with a segment that touches another segment (other
    than its neighbours in the same ring): exact integer test on a hash grid."""
    grid = {}
    segs = list(segments(rings))
    for si, (ri, i, a, b) in enumerate(segs):
        for cx in range(min(a[0], b[0]) // cell, max(a[0], b[0]) // cell + 1):
            for cy in range(min(a[1], b[1]) // cell, max(a[1], b[1]) // cell + 1):
                grid.setdefault((cx, cy), []).append(si)
    bad = set()
    seen = set()
    for lst in grid.values():
        for x in range(len(lst)):
            for y in range(x + 1, len(lst)):
                s, t = lst[x], lst[y]
                if (s, t) in seen:
                    continue
                seen.add((s, t))
                ri, i, a, b = segs[s]
                rj, j, c, d = segs[t]
                if ri == rj:
                    n = len(rings[ri])
                    if abs(i - j) == 1 or abs(i - j) == n - 1:
                        continue
                if intersects(a, b, c, d):
                    bad.add(ri)
                    bad.add(rj)
    return bad


def simplify(polys, geo, tol):
    """Douglas-Peucker per ring; a ring that the simplification made touch
    itself or another ring is kept as in the source; rings of zero area (islands
    smaller than the source's grid) are dropped, and a polygon whose exterior
    ring is dropped goes with its holes."""
    flat = [(pi, r) for pi, p in enumerate(polys) for r in p]
    out = [simplify_ring(r, geo, tol) for _, r in flat]
    # A ring the simplification made touch itself or another ring is kept as in the source.
    for _ in range(4):
        bad = crossing_rings(out)
        fixed = [i for i in bad if out[i] != flat[i][1]]
        if not fixed:
            break
        for i in fixed:
            out[i] = list(flat[i][1])
    res = [[] for _ in polys]
    k = 0
    for pi, p in enumerate(polys):
        for ri in range(len(p)):
            r = out[k]
            k += 1
            usable = len(r) >= 3 and ring_area_km2(r, geo) > 0.0
            if ri == 0 and not usable:
                break
            if usable:
                res[pi].append(r)
    return [p for p in res if p]


def varint(v, out):
    while True:
        b = v & 0x7F
        v >>= 7
        if v:
            out.append(b | 0x80)
        else:
            out.append(b)
            return


def zigzag(v):
    return (v << 1) ^ (v >> 63)


def encode(polys, tr, denominator):
    payload = bytearray()
    rings = points = 0
    for p in polys:
        varint(len(p), payload)
        for r in p:
            rings += 1
            points += len(r)
            varint(len(r), payload)
            px, py = r[0]
            varint(px, payload)
            varint(py, payload)
            for x, y in r[1:]:
                varint(zigzag(x - px), payload)
                varint(zigzag(y - py), payload)
                px, py = x, y
    (kx, ky), (x0, y0) = tr["scale"], tr["translate"]
    head = struct.pack("<8sHHIddddIIII", MAGIC, FORMAT_VERSION, HEADER_LEN, denominator,
                       float(x0), float(y0), float(kx), float(ky),
                       len(polys), rings, points, zlib.crc32(payload) & 0xFFFFFFFF)
    assert len(head) == HEADER_LEN
    return head + bytes(payload), rings, points


def contains(polys, geo, lat, lon):
    """Even-odd over every ring, in (lon, lat) degrees: independent of the Rust code."""
    inside = False
    for p in polys:
        for r in p:
            n = len(r)
            for i in range(n):
                x1, y1 = geo.lonlat(r[i])
                x2, y2 = geo.lonlat(r[(i + 1) % n])
                if (y1 > lat) != (y2 > lat):
                    x = x1 + (lat - y1) * (x2 - x1) / (y2 - y1)
                    if x > lon:
                        inside = not inside
    return inside


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tgz", type=Path, help=f"world-atlas-{VERSION}.tgz (default: npm pack)")
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent.parent / "assets" / "coast")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tgz = args.tgz or fetch_tgz(Path(tmp))
        files = read_package(tgz)
        tgz_sha = hashlib.sha256(tgz.read_bytes()).hexdigest()
    args.out.mkdir(parents=True, exist_ok=True)
    manifest = {
        "source": f"npm world-atlas {VERSION} (Natural Earth 4.1.0 land, TopoJSON)",
        "source_sha256": tgz_sha,
        "format": "docs/coast.md, version %d" % FORMAT_VERSION,
        "files": {},
    }
    for name, denom, tol in SCALES:
        topo = json.loads(files[f"land-{name}.json"])
        tr, polys = decode_topology(topo)
        geo = Geo(tr)
        src_points = sum(len(r) for p in polys for r in p)
        simp = simplify(polys, geo, tol)
        blob, rings, points = encode(simp, tr, denom)
        path = args.out / f"land-{name}.bin"
        path.write_bytes(blob)
        gz = len(gzip.compress(blob, 9, mtime=0))
        xs = [q[0] for p in simp for r in p for q in r]
        ys = [q[1] for p in simp for r in p for q in r]
        lon_min, lat_min = geo.lonlat((min(xs), min(ys)))
        lon_max, lat_max = geo.lonlat((max(xs), max(ys)))
        probes = [{"lat_deg": la, "lon_deg": lo, "name": nm, "land": contains(simp, geo, la, lo)}
                  for la, lo, nm in PROBES]
        manifest["files"][f"land-{name}.bin"] = {
            "scale_denominator": denom,
            "tolerance_m": tol,
            "source_polygons": len(polys),
            "source_points": src_points,
            "polygons": len(simp),
            "rings": rings,
            "points": points,
            "bytes": len(blob),
            "gzip_bytes": gz,
            "sha256": hashlib.sha256(blob).hexdigest(),
            "bbox_deg": [lon_min, lat_min, lon_max, lat_max],
            "probes": probes,
        }
        log(f"land-{name}: {src_points} -> {points} points, {len(simp)} polygons, {rings} rings, "
            f"{len(blob)} bytes ({gz} gzip)")
    (args.out / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    lic = files["LICENSE"].decode()
    (args.out / "LICENSE-world-atlas.txt").write_text(
        f"The files land-*.bin in this folder are derived from the npm package world-atlas {VERSION}\n"
        "(https://github.com/topojson/world-atlas), a TopoJSON redistribution of Natural Earth's\n"
        "land boundaries (version 4.1.0; Natural Earth data is in the public domain,\n"
        "https://www.naturalearthdata.com/). They were converted and simplified by\n"
        "scripts/make_coast.py. The world-atlas package carries this licence:\n\n" + lic)


if __name__ == "__main__":
    main()
