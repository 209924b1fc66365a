//! The coastline asset as the app holds it: decoded for the engine, and its
//! bytes for the map worker.

/// A coastline asset, decoded and as its bytes (the map worker is sent
/// those), as an action carries it (compared by identity).
#[derive(Clone)]
pub struct LandAsset {
    /// The decoded coastline.
    pub land: std::sync::Arc<clpt_engine::land::Land>,
    /// The asset's bytes.
    pub bytes: std::sync::Arc<Vec<u8>>,
}

impl LandAsset {
    /// Decodes a coastline asset's bytes (`assets/coast/land-*.bin`).
    pub fn decode(bytes: Vec<u8>) -> Result<Self, clpt_engine::land::LandError> {
        let land = std::sync::Arc::new(clpt_engine::land::Land::from_bytes(&bytes)?);
        Ok(Self {
            land,
            bytes: std::sync::Arc::new(bytes),
        })
    }
}

impl PartialEq for LandAsset {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.land, &other.land)
    }
}

impl std::fmt::Debug for LandAsset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "LandAsset({})", self.land.scale_name())
    }
}
