//! Land: the coastline assets of `assets/coast/` (format in the project's
//! `docs/coast.md`), decoded into polygons on the source's latitude/longitude
//! grid ([`Land`]), and projected near a scenario's origin into its local
//! east/north metres with a spatial index ([`LocalLand`]) for the two queries
//! the integrator makes every step: is a point on land, and where does a
//! straight step first cross the coast.
//!
//! Land is the even–odd fill of all rings, so holes (the Caspian Sea) and
//! islands inside holes need no special case. The projection is the
//! equirectangular one of [`GeoOrigin`]; it is affine in latitude and
//! longitude, so a straight segment between two local positions is a straight
//! segment between their latitudes/longitudes, and land tested in metres is
//! exactly land tested in degrees. There is no wrap across the antimeridian
//! (the local frame has none either).
//!
//! The index is a uniform grid over a window (written here rather than taken
//! from an R-tree crate because a grid with a land/water state at each cell
//! centre answers `contains` with one short segment test against the few
//! coast segments of one cell). Outside the window both queries fall back to
//! exact tests over every ring whose bounding box is involved (correct, slower).

use crate::base::geom::{GeoOrigin, Vec2};
use std::sync::Arc;

/// The magic bytes at the start of a coastline asset.
pub const MAGIC: &[u8; 8] = b"CLPTLAND";
/// The format version this module reads.
pub const FORMAT_VERSION: u16 = 1;
/// Length of the header, bytes.
pub const HEADER_LEN: usize = 64;
/// Largest grid index of a point (the format keeps them below 2³¹).
const MAX_INDEX: u64 = (1 << 31) - 1;

/// Why a coastline asset was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LandError {
    /// The file is shorter than the header.
    #[error("coastline asset: {len} bytes, shorter than the {HEADER_LEN}-byte header")]
    TooShort {
        /// Length of the file, bytes.
        len: usize,
    },
    /// The magic bytes are not `CLPTLAND`.
    #[error("coastline asset: not a CLPT land file (magic bytes {found:?}, expected \"CLPTLAND\")")]
    Magic {
        /// The first 8 bytes, lossily as text.
        found: String,
    },
    /// A format version this reader does not know.
    #[error("coastline asset: format version {found}, this reader knows version {FORMAT_VERSION}")]
    Version {
        /// The version in the file.
        found: u16,
    },
    /// A header field is out of range.
    #[error("coastline asset: header field {field}: {message}")]
    Header {
        /// Name of the field (as in docs/coast.md).
        field: &'static str,
        /// What was found and what is allowed.
        message: String,
    },
    /// The payload's CRC-32 does not match the header's.
    #[error("coastline asset: CRC-32 of the payload is {found:#010x}, the header says {expected:#010x} (file corrupt)")]
    Checksum {
        /// CRC-32 in the header.
        expected: u32,
        /// CRC-32 of the payload.
        found: u32,
    },
    /// The payload does not match the format.
    #[error("coastline asset: at byte {offset}: {message}")]
    Payload {
        /// Offset from the start of the file, bytes.
        offset: usize,
        /// What is wrong.
        message: String,
    },
}

/// One ring: a range of points and its bounding box (grid indices).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ring {
    start: u32,
    len: u32,
    /// `[qx_min, qy_min, qx_max, qy_max]`.
    bbox: [i32; 4],
}

/// Decoded land polygons on the source's latitude/longitude grid.
#[derive(Clone, PartialEq)]
pub struct Land {
    scale_denominator: u32,
    lon0_deg: f64,
    lat0_deg: f64,
    lon_step_deg: f64,
    lat_step_deg: f64,
    points: Vec<[i32; 2]>,
    rings: Vec<Ring>,
    /// Per polygon: index of its first ring and its number of rings.
    polygons: Vec<(u32, u32)>,
}

impl std::fmt::Debug for Land {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Land")
            .field("scale", &format_args!("1:{}", self.scale_denominator))
            .field("polygons", &self.polygons.len())
            .field("rings", &self.rings.len())
            .field("points", &self.points.len())
            .finish()
    }
}

/// A little-endian reader over the asset that reports offsets.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn payload_error(&self, message: impl Into<String>) -> LandError {
        LandError::Payload {
            offset: self.pos,
            message: message.into(),
        }
    }

    /// Unsigned LEB128 of at most 5 bytes (32 bits).
    fn varint(&mut self, what: &str) -> Result<u64, LandError> {
        let mut v: u64 = 0;
        for i in 0..5 {
            let Some(&b) = self.bytes.get(self.pos) else {
                return Err(self.payload_error(format!("file ends inside the varint of {what}")));
            };
            self.pos += 1;
            v |= u64::from(b & 0x7F) << (7 * i);
            if b & 0x80 == 0 {
                if v > u64::from(u32::MAX) {
                    return Err(self.payload_error(format!("varint of {what} exceeds 32 bits")));
                }
                return Ok(v);
            }
        }
        Err(self.payload_error(format!("varint of {what} is longer than 5 bytes")))
    }

    fn zigzag(&mut self, what: &str) -> Result<i64, LandError> {
        let u = self.varint(what)?;
        Ok(((u >> 1) as i64) ^ -((u & 1) as i64))
    }
}

fn le_u16(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn le_u32(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn le_f64(b: &[u8], at: usize) -> f64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[at..at + 8]);
    f64::from_le_bytes(a)
}

impl Land {
    /// Decodes a coastline asset (`assets/coast/land-*.bin`). Every count is
    /// checked against the file's size before anything is allocated.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, LandError> {
        if bytes.len() < HEADER_LEN {
            return Err(LandError::TooShort { len: bytes.len() });
        }
        // The header is at least HEADER_LEN bytes long: the fixed offsets below are in range.
        if &bytes[0..8] != MAGIC {
            return Err(LandError::Magic {
                found: String::from_utf8_lossy(&bytes[0..8]).into_owned(),
            });
        }
        let version = le_u16(bytes, 8);
        if version != FORMAT_VERSION {
            return Err(LandError::Version { found: version });
        }
        let header_len = le_u16(bytes, 10);
        if usize::from(header_len) != HEADER_LEN {
            return Err(LandError::Header {
                field: "header length",
                message: format!("must be {HEADER_LEN}, got {header_len}"),
            });
        }
        let scale_denominator = le_u32(bytes, 12);
        if scale_denominator == 0 {
            return Err(LandError::Header {
                field: "scale denominator",
                message: "must be positive, got 0".into(),
            });
        }
        let (lon0_deg, lat0_deg) = (le_f64(bytes, 16), le_f64(bytes, 24));
        let (lon_step_deg, lat_step_deg) = (le_f64(bytes, 32), le_f64(bytes, 40));
        for (field, v, lim) in [("lon0_deg", lon0_deg, 180.0), ("lat0_deg", lat0_deg, 90.0)] {
            if !(v.is_finite() && v.abs() <= lim) {
                return Err(LandError::Header {
                    field,
                    message: format!("must be in [-{lim}, {lim}] degrees, got {v}"),
                });
            }
        }
        for (field, v) in [("lon_step_deg", lon_step_deg), ("lat_step_deg", lat_step_deg)] {
            if !(v.is_finite() && v > 0.0 && v <= 1.0) {
                return Err(LandError::Header {
                    field,
                    message: format!("must be in (0, 1] degrees, got {v}"),
                });
            }
        }
        let n_polygons = le_u32(bytes, 48) as usize;
        let n_rings = le_u32(bytes, 52) as usize;
        let n_points = le_u32(bytes, 56) as usize;
        let crc = le_u32(bytes, 60);
        let payload = &bytes[HEADER_LEN..];
        // Smallest encodings: a polygon takes a ring; a ring takes 1 + 3 × 2 bytes; a point 2 bytes.
        let limits = [
            ("number of polygons", n_polygons, n_rings),
            ("number of rings", n_rings, payload.len() / 7),
            ("number of points", n_points, payload.len() / 2),
        ];
        for (field, n, max) in limits {
            if n > max {
                return Err(LandError::Header {
                    field,
                    message: format!("{n} cannot fit in a payload of {} bytes (at most {max})", payload.len()),
                });
            }
        }
        let found = crc32fast::hash(payload);
        if found != crc {
            return Err(LandError::Checksum { expected: crc, found });
        }

        let mut r = Reader { bytes, pos: HEADER_LEN };
        let mut points: Vec<[i32; 2]> = Vec::with_capacity(n_points);
        let mut rings: Vec<Ring> = Vec::with_capacity(n_rings);
        let mut polygons: Vec<(u32, u32)> = Vec::with_capacity(n_polygons);
        for poly in 0..n_polygons {
            let count = r.varint("a ring count")? as usize;
            if count == 0 || rings.len() + count > n_rings {
                return Err(r.payload_error(format!(
                    "polygon {poly} has {count} rings; it must have at least 1 and the header allows {} in all",
                    n_rings
                )));
            }
            polygons.push((rings.len() as u32, count as u32));
            for _ in 0..count {
                let ring_index = rings.len();
                let n = r.varint("a point count")? as usize;
                if n < 3 || points.len() + n > n_points {
                    return Err(r.payload_error(format!(
                        "ring {ring_index} has {n} points; it must have at least 3 and the header allows {n_points} in all"
                    )));
                }
                let start = points.len();
                let mut q = [r.varint("a first x index")? as i64, r.varint("a first y index")? as i64];
                let mut bbox = [i32::MAX, i32::MAX, i32::MIN, i32::MIN];
                for k in 0..n {
                    if k > 0 {
                        q[0] += r.zigzag("an x delta")?;
                        q[1] += r.zigzag("a y delta")?;
                    }
                    if !(0..=MAX_INDEX as i64).contains(&q[0]) || !(0..=MAX_INDEX as i64).contains(&q[1]) {
                        return Err(r.payload_error(format!(
                            "point {k} of ring {ring_index} has grid index ({}, {}), outside [0, 2^31)",
                            q[0], q[1]
                        )));
                    }
                    let p = [q[0] as i32, q[1] as i32];
                    bbox = [
                        bbox[0].min(p[0]),
                        bbox[1].min(p[1]),
                        bbox[2].max(p[0]),
                        bbox[3].max(p[1]),
                    ];
                    points.push(p);
                }
                rings.push(Ring {
                    start: start as u32,
                    len: n as u32,
                    bbox,
                });
            }
        }
        if rings.len() != n_rings || points.len() != n_points {
            return Err(r.payload_error(format!(
                "the polygons hold {} rings and {} points, the header says {n_rings} and {n_points}",
                rings.len(),
                points.len()
            )));
        }
        if r.pos != bytes.len() {
            return Err(r.payload_error(format!("{} bytes left after the last polygon", bytes.len() - r.pos)));
        }
        let land = Self {
            scale_denominator,
            lon0_deg,
            lat0_deg,
            lon_step_deg,
            lat_step_deg,
            points,
            rings,
            polygons,
        };
        if let Some(bad) = land.rings.iter().find(|g| {
            let (lon_max, lat_max) = land.lon_lat([g.bbox[2], g.bbox[3]]);
            lon_max > 180.0 + 1e-6 || lat_max > 90.0 + 1e-6
        }) {
            let (lon, lat) = land.lon_lat([bad.bbox[2], bad.bbox[3]]);
            return Err(LandError::Header {
                field: "lon_step_deg",
                message: format!("the grid puts points at {lat}° N, {lon}° E, off the globe"),
            });
        }
        Ok(land)
    }

    /// The map scale's denominator (10,000,000 for 1:10m).
    pub fn scale_denominator(&self) -> u32 {
        self.scale_denominator
    }

    /// The scale as Natural Earth names it: `1:10m`, `1:50m`, `1:110m`.
    pub fn scale_name(&self) -> String {
        let d = self.scale_denominator;
        if d.is_multiple_of(1_000_000) {
            format!("1:{}m", d / 1_000_000)
        } else {
            format!("1:{d}")
        }
    }

    /// Number of polygons.
    pub fn polygon_count(&self) -> usize {
        self.polygons.len()
    }

    /// Number of rings (exteriors and holes).
    pub fn ring_count(&self) -> usize {
        self.rings.len()
    }

    /// Number of points.
    pub fn point_count(&self) -> usize {
        self.points.len()
    }

    fn lon_lat(&self, q: [i32; 2]) -> (f64, f64) {
        (
            self.lon0_deg + f64::from(q[0]) * self.lon_step_deg,
            self.lat0_deg + f64::from(q[1]) * self.lat_step_deg,
        )
    }

    /// The rings of polygon `i` (the first is the exterior) as `(lon_deg, lat_deg)` points; `None` past the end.
    pub fn polygon_lon_lat(&self, i: usize) -> Option<Vec<Vec<(f64, f64)>>> {
        let &(first, count) = self.polygons.get(i)?;
        let rings = self.rings.get(first as usize..(first + count) as usize)?;
        Some(
            rings
                .iter()
                .map(|g| self.ring_points(g).iter().map(|&q| self.lon_lat(q)).collect())
                .collect(),
        )
    }

    fn ring_points(&self, g: &Ring) -> &[[i32; 2]] {
        self.points
            .get(g.start as usize..(g.start + g.len) as usize)
            .unwrap_or_default()
    }

    /// Grid coordinates (fractional) of a latitude/longitude.
    fn grid(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        (
            (lon_deg - self.lon0_deg) / self.lon_step_deg,
            (lat_deg - self.lat0_deg) / self.lat_step_deg,
        )
    }

    /// Is the point on land? Exact even–odd test over every ring (a ray to the
    /// east, rings culled by their bounding boxes); no index, so O(points) in
    /// the worst case: for repeated queries use a [`LocalLand`].
    pub fn contains_lat_lon(&self, lat_deg: f64, lon_deg: f64) -> bool {
        let (x, y) = self.grid(lat_deg, lon_deg);
        let mut inside = false;
        for g in &self.rings {
            if y < f64::from(g.bbox[1]) || y >= f64::from(g.bbox[3]) || x > f64::from(g.bbox[2]) {
                continue;
            }
            let pts = self.ring_points(g);
            let Some(&(mut prev)) = pts.last() else { continue };
            for &q in pts {
                let (ax, ay, bx, by) = (f64::from(prev[0]), f64::from(prev[1]), f64::from(q[0]), f64::from(q[1]));
                if (ay > y) != (by > y) && x < ax + (y - ay) * (bx - ax) / (by - ay) {
                    inside = !inside;
                }
                prev = q;
            }
        }
        inside
    }

    /// The fraction in `[0, 1]` of the way from `a` to `b` (latitude/longitude,
    /// degrees) at which the straight segment first meets a coast segment.
    /// Exact, over every ring whose bounding box meets the segment's.
    pub fn first_crossing_lat_lon(&self, a: (f64, f64), b: (f64, f64)) -> Option<f64> {
        let (ax, ay) = self.grid(a.0, a.1);
        let (bx, by) = self.grid(b.0, b.1);
        let bb = [ax.min(bx), ay.min(by), ax.max(bx), ay.max(by)];
        let mut best: Option<f64> = None;
        for g in &self.rings {
            if f64::from(g.bbox[2]) < bb[0]
                || f64::from(g.bbox[0]) > bb[2]
                || f64::from(g.bbox[3]) < bb[1]
                || f64::from(g.bbox[1]) > bb[3]
            {
                continue;
            }
            let pts = self.ring_points(g);
            let Some(&(mut prev)) = pts.last() else { continue };
            for &q in pts {
                let c = [f64::from(prev[0]), f64::from(prev[1]), f64::from(q[0]), f64::from(q[1])];
                if let Some(t) = segment_hit([ax, ay], [bx, by], c) {
                    best = Some(best.map_or(t, |b: f64| b.min(t)));
                }
                prev = q;
            }
        }
        best
    }
}

/// Fraction `τ ∈ [0, 1]` along `a → b` where it meets the segment `c = [x0, y0, x1, y1]`
/// (parallel segments never meet here: a measure-zero case).
fn segment_hit(a: [f64; 2], b: [f64; 2], c: [f64; 4]) -> Option<f64> {
    let r = [b[0] - a[0], b[1] - a[1]];
    let q = [c[2] - c[0], c[3] - c[1]];
    let denom = r[0] * q[1] - r[1] * q[0];
    if denom == 0.0 {
        return None;
    }
    let w = [c[0] - a[0], c[1] - a[1]];
    let t = (w[0] * q[1] - w[1] * q[0]) / denom;
    let s = (w[0] * r[1] - w[1] * r[0]) / denom;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&s)).then_some(t)
}

/// Does the segment `p → q` cross the coast segment `c` (half-open at the
/// coast segment's ends, so a path through a vertex counts once)?
fn crosses(p: Vec2, q: Vec2, c: &[f64; 4]) -> bool {
    let side = |x: f64, y: f64| (q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x) > 0.0;
    if side(c[0], c[1]) == side(c[2], c[3]) {
        return false;
    }
    let o1 = (c[2] - c[0]) * (p.y - c[1]) - (c[3] - c[1]) * (p.x - c[0]);
    let o2 = (c[2] - c[0]) * (q.y - c[1]) - (c[3] - c[1]) * (q.x - c[0]);
    (o1 > 0.0) != (o2 > 0.0)
}

/// A rectangle in local metres, `[x_min, y_min, x_max, y_max]`.
pub type Window = [f64; 4];

/// Land projected into a scenario's local east/north frame, indexed over a window.
#[derive(Clone, PartialEq)]
pub struct LocalLand {
    land: Arc<Land>,
    origin: GeoOrigin,
    window_m: Window,
    /// Coast segments inside the window, `[x0, y0, x1, y1]`, m.
    segments: Vec<[f64; 4]>,
    nx: usize,
    ny: usize,
    cell_m: [f64; 2],
    /// CSR index: segments of cell `c` are `items[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    items: Vec<u32>,
    /// Land/water state of each cell's centre.
    centre_on_land: Vec<bool>,
    /// Chebyshev distance, in cells, from each cell to the nearest cell that
    /// holds a coast segment (`u32::MAX` when none does).
    cell_distance: Vec<u32>,
}

impl std::fmt::Debug for LocalLand {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LocalLand")
            .field("land", &self.land)
            .field("origin", &self.origin)
            .field("window_m", &self.window_m)
            .field("segments", &self.segments.len())
            .field("grid", &(self.nx, self.ny))
            .finish()
    }
}

/// Most grid cells along one side of the index.
const MAX_CELLS_PER_SIDE: usize = 1024;

impl LocalLand {
    /// Projects the land about `origin` and indexes it over `window_m`
    /// (local metres). Queries outside the window stay exact, but slower.
    pub fn new(land: Arc<Land>, origin: GeoOrigin, window_m: Window) -> Self {
        let proj = Projection::new(&land, origin);
        let [x0, y0, x1, y1] = window_m;
        let (w, h) = ((x1 - x0).max(1.0), (y1 - y0).max(1.0));
        let window_m = [x0, y0, x0 + w, y0 + h];
        // The window's latitude/longitude box, in grid units (the projection is affine).
        let (gx0, gy0) = proj.grid_from_local(Vec2::new(window_m[0], window_m[1]));
        let (gx1, gy1) = proj.grid_from_local(Vec2::new(window_m[2], window_m[3]));
        let mut segments = Vec::new();
        for g in &land.rings {
            if f64::from(g.bbox[2]) < gx0
                || f64::from(g.bbox[0]) > gx1
                || f64::from(g.bbox[3]) < gy0
                || f64::from(g.bbox[1]) > gy1
            {
                continue;
            }
            let pts = land.ring_points(g);
            let Some(&last) = pts.last() else { continue };
            let mut prev = proj.local(last);
            for &q in pts {
                let p = proj.local(q);
                let s = [prev.x, prev.y, p.x, p.y];
                if s[0].max(s[2]) >= window_m[0]
                    && s[0].min(s[2]) <= window_m[2]
                    && s[1].max(s[3]) >= window_m[1]
                    && s[1].min(s[3]) <= window_m[3]
                {
                    segments.push(s);
                }
                prev = p;
            }
        }
        // Four cells per coast segment (a coastal cell then holds a few), square, at most 1024 a side.
        let target = (4 * segments.len()).max(1) as f64;
        let cell = (w * h / target).sqrt().max(1.0);
        let nx = ((w / cell).ceil() as usize).clamp(1, MAX_CELLS_PER_SIDE);
        let ny = ((h / cell).ceil() as usize).clamp(1, MAX_CELLS_PER_SIDE);
        let cell_m = [w / nx as f64, h / ny as f64];
        let mut out = Self {
            land,
            origin,
            window_m,
            segments,
            nx,
            ny,
            cell_m,
            start: Vec::new(),
            items: Vec::new(),
            centre_on_land: Vec::new(),
            cell_distance: Vec::new(),
        };
        out.build_index();
        out
    }

    #[inline]
    fn cell_range(&self, lo: f64, hi: f64, axis: usize) -> (usize, usize) {
        let (o, c, n) = if axis == 0 {
            (self.window_m[0], self.cell_m[0], self.nx)
        } else {
            (self.window_m[1], self.cell_m[1], self.ny)
        };
        // `as` truncates, which is the floor once negative values are raised to 0
        // (and NaN becomes 0): no call to libm's floor on the baseline target.
        let cell = |v: f64| (((v - o) / c).max(0.0) as usize).min(n - 1);
        (cell(lo), cell(hi))
    }

    fn build_index(&mut self) {
        let cells = self.nx * self.ny;
        let mut counts = vec![0u32; cells + 1];
        let ranges: Vec<(usize, usize, usize, usize)> = self
            .segments
            .iter()
            .map(|s| {
                let (i0, i1) = self.cell_range(s[0].min(s[2]), s[0].max(s[2]), 0);
                let (j0, j1) = self.cell_range(s[1].min(s[3]), s[1].max(s[3]), 1);
                (i0, i1, j0, j1)
            })
            .collect();
        for &(i0, i1, j0, j1) in &ranges {
            for j in j0..=j1 {
                for i in i0..=i1 {
                    counts[j * self.nx + i + 1] += 1;
                }
            }
        }
        for c in 0..cells {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; counts[cells] as usize];
        for (k, &(i0, i1, j0, j1)) in ranges.iter().enumerate() {
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let c = j * self.nx + i;
                    items[fill[c] as usize] = k as u32;
                    fill[c] += 1;
                }
            }
        }
        self.start = counts;
        self.items = items;
        self.cell_distance = chebyshev_distance(self.nx, self.ny, |c| self.start[c + 1] > self.start[c]);
        // Cell-centre states: one exact test, then walks between neighbouring
        // centres, each half of a walk counted against its own cell's segments.
        let mut state = vec![false; cells];
        let first = self.centre(0, 0);
        let (lat, lon) = self.origin.lat_lon_from_local(first);
        let mut row_start = self.land.contains_lat_lon(lat, lon);
        for j in 0..self.ny {
            if j > 0 {
                row_start ^= self.walk_parity((0, j - 1), (0, j));
            }
            let mut s = row_start;
            state[j * self.nx] = s;
            for i in 1..self.nx {
                s ^= self.walk_parity((i - 1, j), (i, j));
                state[j * self.nx + i] = s;
            }
        }
        self.centre_on_land = state;
    }

    fn centre(&self, i: usize, j: usize) -> Vec2 {
        Vec2::new(
            self.window_m[0] + (i as f64 + 0.5) * self.cell_m[0],
            self.window_m[1] + (j as f64 + 0.5) * self.cell_m[1],
        )
    }

    fn cell_segments(&self, c: usize) -> impl Iterator<Item = &[f64; 4]> {
        let (a, b) = (self.start[c] as usize, self.start[c + 1] as usize);
        self.items[a..b].iter().map(|&k| &self.segments[k as usize])
    }

    /// Parity of the coast crossings between the centres of two neighbouring cells.
    fn walk_parity(&self, from: (usize, usize), to: (usize, usize)) -> bool {
        let (p, q) = (self.centre(from.0, from.1), self.centre(to.0, to.1));
        let mid = (p + q) * 0.5;
        let count = |c: usize, a: Vec2, b: Vec2| self.cell_segments(c).filter(|s| crosses(a, b, s)).count();
        let n = count(from.1 * self.nx + from.0, p, mid) + count(to.1 * self.nx + to.0, mid, q);
        n % 2 == 1
    }

    #[inline]
    fn in_window(&self, p: Vec2) -> bool {
        p.x >= self.window_m[0] && p.x <= self.window_m[2] && p.y >= self.window_m[1] && p.y <= self.window_m[3]
    }

    /// The geographic origin of the local frame.
    pub fn origin(&self) -> GeoOrigin {
        self.origin
    }

    /// The indexed window, local metres.
    pub fn window_m(&self) -> Window {
        self.window_m
    }

    /// The decoded land this was projected from.
    pub fn land(&self) -> &Arc<Land> {
        &self.land
    }

    /// Coast segments inside the window, local metres `[x0, y0, x1, y1]` (for drawing the coastline).
    pub fn segments_m(&self) -> &[[f64; 4]] {
        &self.segments
    }

    /// The polygons whose bounding box meets the window, projected to local
    /// metres (first ring exterior, then holes; even–odd fill), for drawing land.
    pub fn polygons_m(&self) -> Vec<Vec<Vec<Vec2>>> {
        let proj = Projection::new(&self.land, self.origin);
        let (gx0, gy0) = proj.grid_from_local(Vec2::new(self.window_m[0], self.window_m[1]));
        let (gx1, gy1) = proj.grid_from_local(Vec2::new(self.window_m[2], self.window_m[3]));
        let mut out = Vec::new();
        for &(first, count) in &self.land.polygons {
            let Some(rings) = self.land.rings.get(first as usize..(first + count) as usize) else {
                continue;
            };
            let Some(ext) = rings.first() else { continue };
            let b = ext.bbox;
            if f64::from(b[2]) < gx0 || f64::from(b[0]) > gx1 || f64::from(b[3]) < gy0 || f64::from(b[1]) > gy1 {
                continue;
            }
            out.push(
                rings
                    .iter()
                    .map(|g| self.land.ring_points(g).iter().map(|&q| proj.local(q)).collect())
                    .collect(),
            );
        }
        out
    }

    /// Distance from `p` to the nearest coast segment inside the window, m
    /// (`None` if the window has none). Scans every segment: for checks, not
    /// for the integrator.
    pub fn distance_to_coast_m(&self, p: Vec2) -> Option<f64> {
        self.segments
            .iter()
            .map(|s| {
                let (a, b) = (Vec2::new(s[0], s[1]), Vec2::new(s[2], s[3]));
                let u = b - a;
                let t = if u.norm_squared() > 0.0 {
                    ((p - a).dot(&u) / u.norm_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (a + t * u - p).norm()
            })
            .min_by(f64::total_cmp)
    }

    /// Is the local position `p` (m) on land?
    pub fn contains(&self, p: Vec2) -> bool {
        if !self.in_window(p) {
            let (lat, lon) = self.origin.lat_lon_from_local(p);
            return self.land.contains_lat_lon(lat, lon);
        }
        let (i, _) = self.cell_range(p.x, p.x, 0);
        let (j, _) = self.cell_range(p.y, p.y, 1);
        let c = j * self.nx + i;
        let centre = self.centre(i, j);
        let n = self.cell_segments(c).filter(|s| crosses(centre, p, s)).count();
        self.centre_on_land[c] ^ (n % 2 == 1)
    }

    /// False only when the segment `a → b` (local metres) certainly meets no
    /// coast: both ends inside the window and every index cell of its bounding
    /// box without a coast segment (a segment is indexed in every cell its
    /// bounding box meets, so one that crosses the chord is in the cell where
    /// it crosses). A cheap screen before [`LocalLand::first_crossing`].
    #[inline]
    pub fn chord_may_cross(&self, a: Vec2, b: Vec2) -> bool {
        if !(self.in_window(a) && self.in_window(b)) {
            return true;
        }
        let (i0, i1) = self.cell_range(a.x.min(b.x), a.x.max(b.x), 0);
        let (j0, j1) = self.cell_range(a.y.min(b.y), a.y.max(b.y), 1);
        (j0..=j1).any(|j| (i0..=i1).any(|i| self.start[j * self.nx + i + 1] > self.start[j * self.nx + i]))
    }

    /// A distance from `p` (local metres) within which there is certainly no
    /// coast, m: 0 outside the window; otherwise the smaller of the distance to
    /// the window's edge (coast outside the window is not indexed) and the gap
    /// to the nearest cell with a coast segment (a segment lies inside the
    /// cells it is indexed in).
    pub fn clearance_m(&self, p: Vec2) -> f64 {
        if !self.in_window(p) {
            return 0.0;
        }
        let [x0, y0, x1, y1] = self.window_m;
        let edge = (p.x - x0).min(x1 - p.x).min(p.y - y0).min(y1 - p.y);
        let (i, _) = self.cell_range(p.x, p.x, 0);
        let (j, _) = self.cell_range(p.y, p.y, 1);
        let coast = match self.cell_distance.get(j * self.nx + i) {
            Some(&u32::MAX) => f64::INFINITY,
            Some(&d) => f64::from(d.saturating_sub(1)) * self.cell_m[0].min(self.cell_m[1]),
            None => 0.0,
        };
        coast.min(edge).max(0.0)
    }

    /// The fraction `τ ∈ [0, 1]` of the way from `a` to `b` (local metres) at
    /// which the straight segment first meets the coast, or `None`.
    pub fn first_crossing(&self, a: Vec2, b: Vec2) -> Option<f64> {
        if !(self.in_window(a) && self.in_window(b)) {
            return self
                .land
                .first_crossing_lat_lon(self.origin.lat_lon_from_local(a), self.origin.lat_lon_from_local(b));
        }
        let (i0, i1) = self.cell_range(a.x.min(b.x), a.x.max(b.x), 0);
        let (j0, j1) = self.cell_range(a.y.min(b.y), a.y.max(b.y), 1);
        let mut best: Option<f64> = None;
        for j in j0..=j1 {
            for i in i0..=i1 {
                for s in self.cell_segments(j * self.nx + i) {
                    if let Some(t) = segment_hit([a.x, a.y], [b.x, b.y], *s) {
                        best = Some(best.map_or(t, |b: f64| b.min(t)));
                    }
                }
            }
        }
        best
    }
}

/// Chebyshev distance (in cells or nodes) from each cell of an `nx × ny` grid
/// to the nearest cell where `marked` holds (`u32::MAX` when none is): two
/// passes over the grid with the 8 neighbours at distance 1.
pub(crate) fn chebyshev_distance(nx: usize, ny: usize, marked: impl Fn(usize) -> bool) -> Vec<u32> {
    let mut d: Vec<u32> = (0..nx * ny).map(|c| if marked(c) { 0 } else { u32::MAX }).collect();
    let relax = |d: &mut Vec<u32>, c: usize, n: usize| {
        let via = d[n].saturating_add(1);
        if via < d[c] {
            d[c] = via;
        }
    };
    for j in 0..ny {
        for i in 0..nx {
            let c = j * nx + i;
            if i > 0 {
                relax(&mut d, c, c - 1);
            }
            if j > 0 {
                relax(&mut d, c, c - nx);
                if i > 0 {
                    relax(&mut d, c, c - nx - 1);
                }
                if i + 1 < nx {
                    relax(&mut d, c, c - nx + 1);
                }
            }
        }
    }
    for j in (0..ny).rev() {
        for i in (0..nx).rev() {
            let c = j * nx + i;
            if i + 1 < nx {
                relax(&mut d, c, c + 1);
            }
            if j + 1 < ny {
                relax(&mut d, c, c + nx);
                if i + 1 < nx {
                    relax(&mut d, c, c + nx + 1);
                }
                if i > 0 {
                    relax(&mut d, c, c + nx - 1);
                }
            }
        }
    }
    d
}

/// The equirectangular projection of [`GeoOrigin::local_from_lat_lon`], applied
/// to grid indices with its factors computed once.
struct Projection {
    /// Local metres per grid step, east and north.
    k: [f64; 2],
    /// Local position of grid index (0, 0), m.
    offset: [f64; 2],
}

impl Projection {
    fn new(land: &Land, origin: GeoOrigin) -> Self {
        let p0 = origin.local_from_lat_lon(land.lat0_deg, land.lon0_deg);
        let p1 = origin.local_from_lat_lon(land.lat0_deg + land.lat_step_deg, land.lon0_deg + land.lon_step_deg);
        Self {
            k: [p1.x - p0.x, p1.y - p0.y],
            offset: [p0.x, p0.y],
        }
    }

    fn local(&self, q: [i32; 2]) -> Vec2 {
        Vec2::new(
            self.offset[0] + f64::from(q[0]) * self.k[0],
            self.offset[1] + f64::from(q[1]) * self.k[1],
        )
    }

    fn grid_from_local(&self, p: Vec2) -> (f64, f64) {
        ((p.x - self.offset[0]) / self.k[0], (p.y - self.offset[1]) / self.k[1])
    }
}
