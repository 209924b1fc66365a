//! Land on the map: the coastline asset's polygons near the scenario's
//! origin, clipped to a window around it, triangulated once (they are
//! concave and have holes, which egui's own fill cannot draw) and drawn every
//! frame as one mesh with the coastline stroked over it, under everything
//! else on the map.

use super::units::M_PER_KM;
use clpt_engine::base::geom::GeoOrigin;
use clpt_engine::land::{Land, LocalLand};
use egui::{Color32, Pos2, Shape, Stroke, epaint::Mesh};
use egui_plot::{PlotBounds, PlotGeometry, PlotItem, PlotItemBase, PlotPoint, PlotTransform};
use std::sync::Arc;

/// Half-size of the square around the origin whose land is drawn, m.
const DRAW_HALF_SIZE_M: f64 = 400_000.0;

/// Land near one origin, ready to draw (positions in km).
pub struct LandMesh {
    /// The coastline it was made of (`None`: a model's land mask).
    land: Option<Arc<Land>>,
    origin: GeoOrigin,
    /// For a mask: what identifies the grid it was made of.
    mask_key: u64,
    vertices_km: Vec<[f64; 2]>,
    triangles: Vec<u32>,
    /// The clipped rings (exteriors and holes), each with its bounding box `[x0, y0, x1, y1]`.
    rings_km: Vec<(Vec<[f64; 2]>, [f64; 4])>,
}

impl LandMesh {
    /// Clips and triangulates the land around `origin`.
    pub fn new(land: Arc<Land>, origin: GeoOrigin) -> Self {
        let h = DRAW_HALF_SIZE_M;
        let local = LocalLand::new(Arc::clone(&land), origin, [-h, -h, h, h]);
        let window_km = [-h / M_PER_KM, -h / M_PER_KM, h / M_PER_KM, h / M_PER_KM];
        let mut mesh = Self {
            land: Some(land),
            origin,
            mask_key: 0,
            vertices_km: Vec::new(),
            triangles: Vec::new(),
            rings_km: Vec::new(),
        };
        let mut earcut = earcut::Earcut::new();
        let mut tris: Vec<u32> = Vec::new();
        for polygon in local.polygons_m() {
            let mut flat: Vec<[f64; 2]> = Vec::new();
            let mut holes: Vec<u32> = Vec::new();
            for (i, ring) in polygon.iter().enumerate() {
                let km: Vec<[f64; 2]> = ring.iter().map(|p| [p.x / M_PER_KM, p.y / M_PER_KM]).collect();
                let clipped = clip_to_window(&km, window_km);
                if clipped.len() < 3 {
                    if i == 0 {
                        break; // no exterior inside the window: nothing of this polygon is drawn
                    }
                    continue;
                }
                if i > 0 {
                    holes.push(flat.len() as u32);
                }
                flat.extend_from_slice(&clipped);
                mesh.rings_km.push((clipped.clone(), bbox(&clipped)));
            }
            if flat.len() < 3 {
                continue;
            }
            earcut.earcut_slice(&flat, &holes, &mut tris);
            let base = mesh.vertices_km.len() as u32;
            mesh.triangles.extend(tris.iter().map(|&i| base + i));
            mesh.vertices_km.extend_from_slice(&flat);
        }
        mesh
    }

    /// Whether this mesh is of `land` about `origin`.
    pub fn is_for(&self, land: &Arc<Land>, origin: GeoOrigin) -> bool {
        self.land.as_ref().is_some_and(|l| Arc::ptr_eq(l, land)) && self.origin == origin
    }

    /// The land nodes of a gridded model flow as rectangles (each node's cell,
    /// between the midpoints to its neighbours: the mask's coast lies halfway
    /// between a land and a water node; the cells of a row's run of land
    /// nodes as one rectangle).
    pub fn from_mask(g: &clpt_engine::flows::flow::GriddedFlow) -> Self {
        let mut mesh = Self {
            land: None,
            origin: GeoOrigin {
                lat_deg: 0.0,
                lon_deg: 0.0,
            },
            mask_key: mask_key(g),
            vertices_km: Vec::new(),
            triangles: Vec::new(),
            rings_km: Vec::new(),
        };
        let Some(land) = &g.land else { return mesh };
        let edges = |axis: &[f64], i: usize| {
            let lo = if i > 0 { 0.5 * (axis[i - 1] + axis[i]) } else { axis[i] };
            let hi = axis.get(i + 1).map_or(axis[i], |&n| 0.5 * (axis[i] + n));
            (lo / M_PER_KM, hi / M_PER_KM)
        };
        // One rectangle per run of land nodes along a row (their cells tile it
        // exactly): a model file's coast is a few hundred rectangles to draw
        // each frame instead of a square per land node.
        let nx = g.x_m.len();
        for (iy, row) in land.iter().enumerate().take(g.y_m.len()) {
            let row = &row[..row.len().min(nx)];
            let mut ix = 0;
            while ix < row.len() {
                if !row[ix] {
                    ix += 1;
                    continue;
                }
                let first = ix;
                while ix < row.len() && row[ix] {
                    ix += 1;
                }
                let ((x0, _), (_, x1), (y0, y1)) = (edges(&g.x_m, first), edges(&g.x_m, ix - 1), edges(&g.y_m, iy));
                let base = mesh.vertices_km.len() as u32;
                mesh.vertices_km.extend([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]);
                mesh.triangles
                    .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            }
        }
        mesh
    }

    /// Whether this mesh is of the land mask of `g`.
    pub fn is_mask_of(&self, g: &clpt_engine::flows::flow::GriddedFlow) -> bool {
        self.land.is_none() && self.mask_key == mask_key(g)
    }

    /// Number of triangles in the fill.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len() / 3
    }
}

/// A hash of a grid's axes and land mask (to tell when the mask drawn is stale).
fn mask_key(g: &clpt_engine::flows::flow::GriddedFlow) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for a in [&g.x_m, &g.y_m] {
        a.len().hash(&mut h);
        for v in a {
            v.to_bits().hash(&mut h);
        }
    }
    g.land.hash(&mut h);
    h.finish()
}

fn bbox(ring: &[[f64; 2]]) -> [f64; 4] {
    ring.iter().fold(
        [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY],
        |b, p| [b[0].min(p[0]), b[1].min(p[1]), b[2].max(p[0]), b[3].max(p[1])],
    )
}

/// Sutherland–Hodgman clipping of a closed ring to the rectangle
/// `[x0, y0, x1, y1]`. For a concave ring the result may run along the
/// rectangle's edge between pieces: zero-area strips that fill nothing.
fn clip_to_window(ring: &[[f64; 2]], w: [f64; 4]) -> Vec<[f64; 2]> {
    // Each edge: inside test and the intersection with the boundary line.
    type Edge = (fn(&[f64; 2], f64) -> bool, usize, f64);
    let edges: [Edge; 4] = [
        (|p, v| p[0] >= v, 0, w[0]),
        (|p, v| p[0] <= v, 0, w[2]),
        (|p, v| p[1] >= v, 1, w[1]),
        (|p, v| p[1] <= v, 1, w[3]),
    ];
    let mut out: Vec<[f64; 2]> = ring.to_vec();
    for (inside, axis, v) in edges {
        let input = std::mem::take(&mut out);
        let Some(&last) = input.last() else { break };
        let mut prev = last;
        for &cur in &input {
            let (pin, cin) = (inside(&prev, v), inside(&cur, v));
            if cin != pin {
                let t = (v - prev[axis]) / (cur[axis] - prev[axis]);
                out.push([prev[0] + t * (cur[0] - prev[0]), prev[1] + t * (cur[1] - prev[1])]);
            }
            if cin {
                out.push(cur);
            }
            prev = cur;
        }
    }
    out
}

/// The land of a [`LandMesh`] as a plot item: filled triangles and the stroked rings.
pub struct LandItem {
    base: PlotItemBase,
    mesh: Arc<LandMesh>,
    fill: Color32,
    stroke: Stroke,
}

impl LandItem {
    /// Land drawn with `fill` and the coast with `stroke`.
    pub fn new(mesh: Arc<LandMesh>, fill: Color32, stroke: Stroke) -> Self {
        Self {
            // No name: land has no legend entry (like the scale bar).
            base: PlotItemBase::new(String::new()),
            mesh,
            fill,
            stroke,
        }
    }
}

impl PlotItem for LandItem {
    fn shapes(&self, _ui: &egui::Ui, transform: &PlotTransform, shapes: &mut Vec<Shape>) {
        let m = &self.mesh;
        if m.triangles.is_empty() {
            return;
        }
        let screen = |p: &[f64; 2]| transform.position_from_point(&PlotPoint::new(p[0], p[1]));
        let mut mesh = Mesh::default();
        mesh.vertices.reserve(m.vertices_km.len());
        for p in &m.vertices_km {
            mesh.colored_vertex(screen(p), self.fill);
        }
        mesh.indices.clone_from(&m.triangles);
        shapes.push(Shape::mesh(mesh));
        let b = transform.bounds();
        let (min, max) = (b.min(), b.max());
        for (ring, bb) in &m.rings_km {
            if bb[2] < min[0] || bb[0] > max[0] || bb[3] < min[1] || bb[1] > max[1] {
                continue;
            }
            let pts: Vec<Pos2> = ring.iter().map(screen).collect();
            shapes.push(Shape::closed_line(pts, self.stroke));
        }
    }

    fn initialize(&mut self, _x_range: std::ops::RangeInclusive<f64>) {}

    fn allow_hover(&self) -> bool {
        // Land is a backdrop: no hover read-out of its own.
        false
    }

    fn color(&self) -> Color32 {
        self.fill
    }

    fn geometry(&self) -> PlotGeometry<'_> {
        PlotGeometry::None
    }

    fn bounds(&self) -> PlotBounds {
        // The view fits the trajectories, not the continent.
        PlotBounds::NOTHING
    }

    fn base(&self) -> &PlotItemBase {
        &self.base
    }

    fn base_mut(&mut self) -> &mut PlotItemBase {
        &mut self.base
    }
}

#[cfg(test)]
mod tests {
    use super::{LandMesh, clip_to_window};

    /// A model grid's mask drawn as one rectangle per run of land nodes covers
    /// exactly the land nodes' cells (the sum of each cell's own area, computed
    /// independently), with one rectangle per run.
    #[test]
    fn a_mask_is_a_rectangle_per_run_covering_exactly_its_land_cells() {
        let x_m = vec![0.0, 1000.0, 2500.0, 3000.0, 5000.0];
        let y_m = vec![0.0, 2000.0, 3000.0];
        let land = vec![
            vec![true, true, false, true, true],
            vec![false, false, false, false, false],
            vec![true, true, true, true, true],
        ];
        let g = clpt_engine::flows::flow::GriddedFlow {
            x_m: x_m.clone(),
            y_m: y_m.clone(),
            t_s: vec![0.0],
            u: vec![vec![vec![0.0; 5]; 3]],
            v: vec![vec![vec![0.0; 5]; 3]],
            outside: Default::default(),
            land: Some(land.clone()),
        };
        let mesh = LandMesh::from_mask(&g);
        assert_eq!(
            mesh.triangle_count(),
            2 * 3,
            "runs: two in the first row, one in the last"
        );
        let cell = |axis: &[f64], i: usize| {
            let lo = if i > 0 { 0.5 * (axis[i - 1] + axis[i]) } else { axis[i] };
            let hi = if i + 1 < axis.len() {
                0.5 * (axis[i] + axis[i + 1])
            } else {
                axis[i]
            };
            (hi - lo) / 1000.0
        };
        let want: f64 = (0..3)
            .flat_map(|iy| (0..5).map(move |ix| (iy, ix)))
            .filter(|&(iy, ix)| land[iy][ix])
            .map(|(iy, ix)| cell(&x_m, ix) * cell(&y_m, iy))
            .sum();
        let got: f64 = mesh
            .triangles
            .chunks(3)
            .map(|t| {
                let [a, b, c] = [0, 1, 2].map(|k| mesh.vertices_km[t[k] as usize]);
                0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])).abs()
            })
            .sum();
        assert!((got - want).abs() < 1e-12, "{got} km² against {want} km²");
    }

    /// The shoelace area of a ring.
    fn area(r: &[[f64; 2]]) -> f64 {
        let n = r.len();
        (0..n)
            .map(|i| r[i][0] * r[(i + 1) % n][1] - r[(i + 1) % n][0] * r[i][1])
            .sum::<f64>()
            / 2.0
    }

    #[test]
    fn clipping_keeps_the_part_inside_the_window() {
        // A 4 × 4 square centred on a window corner: a quarter (2 × 2) is inside.
        let square = [[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]];
        let c = clip_to_window(&square, [0.0, 0.0, 10.0, 10.0]);
        assert!((area(&c) - 4.0).abs() < 1e-12, "{c:?}");
        assert!(c.iter().all(|p| p[0] >= 0.0 && p[1] >= 0.0));
        // Wholly inside: unchanged area; wholly outside: empty.
        assert!((area(&clip_to_window(&square, [-5.0, -5.0, 5.0, 5.0])) - 16.0).abs() < 1e-12);
        assert!(clip_to_window(&square, [5.0, 5.0, 6.0, 6.0]).is_empty());
        // A concave "U" cut by the window keeps its area inside.
        let u = [
            [0.0, 0.0],
            [3.0, 0.0],
            [3.0, 3.0],
            [2.0, 3.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 3.0],
            [0.0, 3.0],
        ];
        let c = clip_to_window(&u, [0.0, 0.0, 3.0, 2.0]);
        assert!((area(&c) - (3.0 * 1.0 + 2.0 * 1.0)).abs() < 1e-12, "{c:?}");
    }
}
