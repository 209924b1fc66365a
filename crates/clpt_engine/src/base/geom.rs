//! Small 2-D linear-algebra vocabulary shared by the engine (docs/model.md §1).

/// A 2-vector in the local east/north frame (metres, or m/s for velocities).
pub type Vec2 = nalgebra::Vector2<f64>;
/// A 2×2 matrix (Jacobians, sensitivity matrices).
pub type Mat2 = nalgebra::Matrix2<f64>;

/// `J = [[0, −1], [1, 0]]`, the +90° rotation.
pub fn rot90() -> Mat2 {
    Mat2::new(0.0, -1.0, 1.0, 0.0)
}

/// Rotation by `angle_rad` (counter-clockwise).
pub fn rotation(angle_rad: f64) -> Mat2 {
    let (s, c) = angle_rad.sin_cos();
    Mat2::new(c, -s, s, c)
}

/// Converts a `[x, y]` array (the scenario file's form) to a [`Vec2`].
pub fn vec2(a: [f64; 2]) -> Vec2 {
    Vec2::new(a[0], a[1])
}

/// Converts a [`Vec2`] back to the scenario file's `[x, y]` form.
pub fn arr2(v: Vec2) -> [f64; 2] {
    [v.x, v.y]
}

/// The geographic origin of the local frame, for latitude/longitude display.
///
/// Equirectangular about the origin (docs/model.md §1): adequate at glider scales
/// (tens of km), not for ocean-basin distances.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoOrigin {
    /// Latitude of the frame's origin, degrees north.
    pub lat_deg: f64,
    /// Longitude of the frame's origin, degrees east (negative is west).
    pub lon_deg: f64,
}

/// Mean Earth radius used by the equirectangular projection, metres.
pub const EARTH_RADIUS_M: f64 = 6_371_000.0;

impl GeoOrigin {
    /// Latitude and longitude (degrees) of a local east/north position (metres).
    pub fn lat_lon_from_local(&self, p_m: Vec2) -> (f64, f64) {
        let lat = self.lat_deg + (p_m.y / EARTH_RADIUS_M).to_degrees();
        let lon = self.lon_deg + (p_m.x / (EARTH_RADIUS_M * self.lat_deg.to_radians().cos())).to_degrees();
        (lat, lon)
    }

    /// Local east/north position (metres) of a latitude/longitude (degrees).
    pub fn local_from_lat_lon(&self, lat_deg: f64, lon_deg: f64) -> Vec2 {
        Vec2::new(
            (lon_deg - self.lon_deg).to_radians() * EARTH_RADIUS_M * self.lat_deg.to_radians().cos(),
            (lat_deg - self.lat_deg).to_radians() * EARTH_RADIUS_M,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rot90_is_rotation_by_quarter_turn() {
        let d = rot90() - rotation(std::f64::consts::FRAC_PI_2);
        assert!(d.norm() < 1e-15);
        assert_eq!(rot90() * Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0));
    }

    #[test]
    fn geo_round_trip() {
        let o = GeoOrigin {
            lat_deg: 33.6,
            lon_deg: -78.7,
        };
        let p = Vec2::new(-20_000.0, 8_000.0);
        let (lat, lon) = o.lat_lon_from_local(p);
        assert!(lat > 33.6 && lon < -78.7);
        assert!((o.local_from_lat_lon(lat, lon) - p).norm() < 1e-6);
    }
}
