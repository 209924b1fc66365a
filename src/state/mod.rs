//! Plain values and pure functions the model is made of, with no `Model` and
//! no egui: lessons and their judging, files and deployments, the map
//! worker's protocol and its work, the pacing of jobs, the coastline asset.

pub mod jobs;
pub mod land_asset;
pub mod lessons;
pub mod map_worker;
pub mod ocean;
