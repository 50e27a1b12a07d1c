//! The world file: everything a simulator outside this crate (the rclpy mock world in `sim/`)
//! needs to move a robot and detect objects exactly as [`super::simulator`] does, precomputed
//! here so the geometry (line of sight, geodesics, distances to success) lives in one place.
//! The format is described in docs/world-format.md.

use super::world::{SimParams, World};
use crate::scene::Scene;
use serde::Serialize;
use std::collections::BTreeMap;

/// Value of the file's `format` field.
pub const WORLD_FORMAT: &str = "srgnav-world";
/// The version this build writes.
pub const WORLD_FORMAT_VERSION: u32 = 2;

#[derive(Serialize)]
pub struct WorldFile {
    format: &'static str,
    version: u32,
    pub scene: String,
    pub sim: SimParams,
    /// Region labels by region id.
    pub regions: Vec<String>,
    pub waypoints: Vec<WaypointEntry>,
    pub objects: Vec<ObjectEntry>,
    /// Graph neighbours of each waypoint.
    pub neighbours: Vec<Vec<usize>>,
    /// Objects in sight (range and line of sight, any direction) from each waypoint.
    pub visible_from: Vec<Vec<usize>>,
    /// `distance[a][b]`: geodesic distance between waypoints, metres; `null` when unreachable.
    pub distance: Vec<Vec<Option<f64>>>,
    /// `next_hop[a][b]`: the waypoint after `a` on a shortest walk to `b`; `null` when `a == b`
    /// or unreachable.
    pub next_hop: Vec<Vec<Option<usize>>>,
    /// `to_success[category][w]`: shortest distance from waypoint `w` to success for that
    /// target (see [`World::distance_to_success`]); `null` when unreachable.
    pub to_success: BTreeMap<String, Vec<Option<f64>>>,
}

#[derive(Serialize)]
pub struct WaypointEntry {
    pub name: String,
    pub position: [f64; 3],
    pub region: usize,
}

#[derive(Serialize)]
pub struct ObjectEntry {
    pub category: String,
    pub position: [f64; 3],
    pub region: usize,
}

impl WorldFile {
    /// The world of `scene` under `params`.
    pub fn new(scene: &Scene, params: SimParams) -> WorldFile {
        let world = World::new(scene, params);
        let n = scene.nav.waypoints.len();
        let finite = |d: f64| d.is_finite().then_some(d);
        let distance = (0..n).map(|a| world.paths_from(a).distance.iter().map(|&d| finite(d)).collect()).collect();
        let next_hop = (0..n).map(|a| (0..n).map(|b| world.next_hop(a, b)).collect()).collect();
        let to_success = scene
            .object_categories()
            .into_iter()
            .map(|c| (c.to_string(), (0..n).map(|w| finite(world.distance_to_success(world.paths_from(w), c))).collect()))
            .collect();
        WorldFile {
            format: WORLD_FORMAT,
            version: WORLD_FORMAT_VERSION,
            scene: scene.name.clone(),
            regions: scene.regions.iter().map(|r| r.label.clone()).collect(),
            waypoints: scene.nav.waypoints.iter().map(|w| WaypointEntry { name: w.name.clone(), position: w.position.into(), region: w.region }).collect(),
            objects: scene.objects.iter().map(|o| ObjectEntry { category: o.category.clone(), position: o.position.into(), region: o.region }).collect(),
            neighbours: world.neighbours.clone(),
            visible_from: world.visible_from.clone(),
            distance,
            next_hop,
            to_success,
            sim: world.params,
        }
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a world always serialises")
    }
}
