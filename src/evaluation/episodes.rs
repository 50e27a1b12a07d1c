//! ObjectNav episodes: seeded (start, heading, target) triples per scene, stored as JSON lines
//! like habitat's episode files.

use super::world::World;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The 21 Matterport3D ObjectNav target categories.
pub const OBJECTNAV_CATEGORIES: [&str; 21] = [
    "chair",
    "table",
    "picture",
    "cabinet",
    "cushion",
    "sofa",
    "bed",
    "chest_of_drawers",
    "plant",
    "sink",
    "toilet",
    "stool",
    "towel",
    "tv_monitor",
    "shower",
    "bathtub",
    "counter",
    "fireplace",
    "gym_equipment",
    "seating",
    "clothes",
];

/// One episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    pub scene: String,
    pub id: usize,
    /// Name of the start waypoint.
    pub start_waypoint: String,
    /// Heading at the start, degrees, counter-clockwise from +x.
    pub start_heading_deg: f64,
    pub target: String,
    /// Shortest path length from the start to success, metres.
    pub shortest_distance: f64,
}

/// Draws `count` episodes in `world`'s scene. Targets are drawn from `targets` (default: the
/// ObjectNav categories) present in the scene and accepted by `known` (the model's classes);
/// starts are waypoints from which success is reachable (by the robot's body, over the true
/// occupancy) but not yet achieved.
pub fn make_episodes(world: &World, count: usize, seed: u64, targets: Option<&[String]>, known: impl Fn(&str) -> bool) -> Vec<Episode> {
    let scene = world.scene;
    let present = scene.object_categories();
    let wanted: Vec<String> = match targets {
        Some(t) => t.to_vec(),
        None => OBJECTNAV_CATEGORIES.iter().map(|s| s.to_string()).collect(),
    };
    let categories: Vec<&String> = wanted.iter().filter(|c| present.contains(c.as_str()) && known(c)).collect();
    let waypoints = &scene.nav.waypoints;
    if categories.is_empty() || waypoints.is_empty() {
        return Vec::new();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ crate::trajectory::fnv1a(scene.name.as_bytes()));
    let mut episodes = Vec::with_capacity(count);
    let mut tries = 0;
    while episodes.len() < count && tries < count * 50 {
        tries += 1;
        let start = rng.random_range(0..waypoints.len());
        let target = categories[rng.random_range(0..categories.len())];
        let heading = f64::from(rng.random_range(0..12u8)) * 30.0;
        let shortest = world.start_at(&waypoints[start], target).map_or(f64::INFINITY, |at| world.distance_to_success(at, target));
        if !(shortest.is_finite() && shortest > 0.0) {
            continue;
        }
        episodes.push(Episode {
            scene: scene.name.clone(),
            id: episodes.len(),
            start_waypoint: waypoints[start].name.clone(),
            start_heading_deg: heading,
            target: target.clone(),
            shortest_distance: shortest,
        });
    }
    episodes
}

/// An episodes or results file that cannot be read.
#[derive(Debug, thiserror::Error)]
#[error("{what} {}: {place}: {problem}", path.display())]
pub struct RecordFileError {
    /// `episodes` or `results`.
    pub what: &'static str,
    pub path: PathBuf,
    pub place: String,
    pub problem: String,
}

impl RecordFileError {
    pub(crate) fn reading<'p>(what: &'static str, path: &'p Path) -> impl FnOnce((String, String)) -> RecordFileError + 'p {
        move |(place, problem)| RecordFileError { what, path: path.into(), place, problem }
    }
}

pub fn write_episodes(path: &Path, episodes: &[Episode]) -> std::io::Result<()> {
    crate::jsonl::write(path, episodes)
}

pub fn read_episodes(path: &Path) -> Result<Vec<Episode>, RecordFileError> {
    crate::jsonl::read(path, |_: &Episode| Ok(())).map_err(RecordFileError::reading("episodes", path))
}

/// A run's seed mixed with an episode's id: each episode draws from its own stream, so an
/// episode's randomness does not depend on which others ran (or in what order).
pub(crate) fn episode_seed(seed: u64, episode: usize) -> u64 {
    seed ^ (episode as u64).wrapping_mul(0x9e37_79b9)
}
