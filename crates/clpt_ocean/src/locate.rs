//! Point location in a curvilinear grid: which cell holds a latitude/longitude
//! and where inside it, as fractional grid indices. Cells are quadrilaterals
//! of four neighbouring nodes; the bilinear map of each cell is inverted by
//! Newton's method in a local planar frame (longitude scaled by the cosine of
//! the grid's mean latitude). A bucket grid over the cells' bounding boxes
//! keeps a query to a few cells.

/// A point locator over a `ny × nx` node grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Locator {
    ny: usize,
    nx: usize,
    /// Planar node coordinates, `[j * nx + i]`.
    xs: Vec<f64>,
    ys: Vec<f64>,
    cos_lat: f64,
    x0: f64,
    y0: f64,
    bucket_dx: f64,
    bucket_dy: f64,
    nbx: usize,
    nby: usize,
    /// Cell indices (`j * nx + i` of the cell's lower-left node) per bucket.
    buckets: Vec<Vec<u32>>,
}

impl Locator {
    /// Builds a locator over nodes with the given longitudes/latitudes (degrees, `[j][i]` flattened).
    pub fn new(ny: usize, nx: usize, lon_deg: &[f64], lat_deg: &[f64]) -> Self {
        let n = (ny * nx).max(1);
        let mean_lat = lat_deg.iter().sum::<f64>() / n as f64;
        let cos_lat = mean_lat.to_radians().cos().max(0.01);
        let xs: Vec<f64> = lon_deg.iter().map(|l| l * cos_lat).collect();
        let ys: Vec<f64> = lat_deg.to_vec();
        let fold = |v: &[f64]| {
            v.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)))
        };
        let ((x0, x1), (y0, y1)) = (fold(&xs), fold(&ys));
        let cells = ny.saturating_sub(1) * nx.saturating_sub(1);
        let side = ((cells as f64).sqrt().ceil() as usize).clamp(1, 1024);
        let (nbx, nby) = (side, side);
        let bucket_dx = ((x1 - x0) / nbx as f64).max(1e-12);
        let bucket_dy = ((y1 - y0) / nby as f64).max(1e-12);
        let mut loc = Self {
            ny,
            nx,
            xs,
            ys,
            cos_lat,
            x0,
            y0,
            bucket_dx,
            bucket_dy,
            nbx,
            nby,
            buckets: vec![Vec::new(); nbx * nby],
        };
        for j in 0..ny.saturating_sub(1) {
            for i in 0..nx.saturating_sub(1) {
                let c = loc.corners(j, i);
                let (cx0, cx1) = c
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
                let (cy0, cy1) = c
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
                let (bx0, bx1) = (loc.bx(cx0), loc.bx(cx1));
                let (by0, by1) = (loc.by(cy0), loc.by(cy1));
                for by in by0..=by1 {
                    for bx in bx0..=bx1 {
                        loc.buckets[by * nbx + bx].push((j * nx + i) as u32);
                    }
                }
            }
        }
        loc
    }

    fn bx(&self, x: f64) -> usize {
        (((x - self.x0) / self.bucket_dx).floor().max(0.0) as usize).min(self.nbx - 1)
    }

    fn by(&self, y: f64) -> usize {
        (((y - self.y0) / self.bucket_dy).floor().max(0.0) as usize).min(self.nby - 1)
    }

    /// Corners p00, p10 (i+1), p01 (j+1), p11 of cell `(j, i)`.
    fn corners(&self, j: usize, i: usize) -> [(f64, f64); 4] {
        let k = |jj: usize, ii: usize| (self.xs[jj * self.nx + ii], self.ys[jj * self.nx + ii]);
        [k(j, i), k(j, i + 1), k(j + 1, i), k(j + 1, i + 1)]
    }

    /// Fractional indices `(j, i)` of a point, `None` outside every cell.
    pub fn locate(&self, lat_deg: f64, lon_deg: f64) -> Option<(f64, f64)> {
        let (x, y) = (lon_deg * self.cos_lat, lat_deg);
        if !(x.is_finite() && y.is_finite()) {
            return None;
        }
        let (bx, by) = ((x - self.x0) / self.bucket_dx, (y - self.y0) / self.bucket_dy);
        let tol = 1e-9;
        if bx < -tol || by < -tol || bx > self.nbx as f64 + tol || by > self.nby as f64 + tol {
            return None;
        }
        let bucket = &self.buckets[self.by(y) * self.nbx + self.bx(x)];
        for &c in bucket {
            let (j, i) = (c as usize / self.nx, c as usize % self.nx);
            if let Some((a, b)) = invert_bilinear(self.corners(j, i), x, y) {
                return Some((j as f64 + b, i as f64 + a));
            }
        }
        None
    }

    /// Rows and columns of nodes.
    pub fn shape(&self) -> (usize, usize) {
        (self.ny, self.nx)
    }
}

/// `(a, b)` in the unit square with `P(a, b) = (x, y)` for the bilinear map of
/// the corners, or `None` when the point is not in the cell.
fn invert_bilinear(c: [(f64, f64); 4], x: f64, y: f64) -> Option<(f64, f64)> {
    let [p00, p10, p01, p11] = c;
    let e = (p10.0 - p00.0, p10.1 - p00.1);
    let f = (p01.0 - p00.0, p01.1 - p00.1);
    let g = (p11.0 - p10.0 - p01.0 + p00.0, p11.1 - p10.1 - p01.1 + p00.1);
    let (mut a, mut b) = (0.5, 0.5);
    for _ in 0..12 {
        let rx = p00.0 + a * e.0 + b * f.0 + a * b * g.0 - x;
        let ry = p00.1 + a * e.1 + b * f.1 + a * b * g.1 - y;
        let (j11, j12) = (e.0 + b * g.0, f.0 + a * g.0);
        let (j21, j22) = (e.1 + b * g.1, f.1 + a * g.1);
        let det = j11 * j22 - j12 * j21;
        if det.abs() < 1e-300 || !det.is_finite() {
            return None;
        }
        let da = (rx * j22 - ry * j12) / det;
        let db = (ry * j11 - rx * j21) / det;
        a -= da;
        b -= db;
        if da.abs() < 1e-13 && db.abs() < 1e-13 {
            break;
        }
    }
    let tol = 1e-9;
    ((-tol..=1.0 + tol).contains(&a) && (-tol..=1.0 + tol).contains(&b)).then(|| (a.clamp(0.0, 1.0), b.clamp(0.0, 1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverts_a_rotated_sheared_grid() {
        // Nodes of a rotated, slightly sheared grid; the forward map of (j, i) is known.
        let (ny, nx) = (7, 9);
        let fwd = |j: f64, i: f64| {
            let (a, s) = (0.4f64, 0.05);
            let (x, y) = (0.1 * i + s * j * 0.1, 0.08 * j);
            (10.0 + x * a.cos() - y * a.sin(), -30.0 + x * a.sin() + y * a.cos())
        };
        let mut lon = Vec::new();
        let mut lat = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let (lo, la) = fwd(j as f64, i as f64);
                lon.push(lo);
                lat.push(la);
            }
        }
        let loc = Locator::new(ny, nx, &lon, &lat);
        // The forward map is affine, so bilinear inversion is exact.
        for &(j, i) in &[(0.0, 0.0), (3.25, 4.5), (5.9, 7.99), (6.0, 8.0), (2.0, 6.0)] {
            let (lo, la) = fwd(j, i);
            let (fj, fi) = loc.locate(la, lo).expect("inside");
            assert!(
                (fj - j).abs() < 1e-9 && (fi - i).abs() < 1e-9,
                "({j}, {i}) -> ({fj}, {fi})"
            );
        }
        let (lo, la) = fwd(-0.5, 3.0);
        assert_eq!(loc.locate(la, lo), None);
    }
}
