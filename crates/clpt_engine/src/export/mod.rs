//! The run and the scenario in other forms: link fragments and GIS files (GeoJSON, KML, GPX, Slocum goto).

pub mod gis;
pub mod share;
