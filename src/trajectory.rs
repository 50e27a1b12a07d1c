//! Valid trajectories (method step 1): from start waypoints in every region, the shortest
//! walk to the nearest instance of each target category, as the sequence of regions passed.

use crate::scene::{Geodesics, Scene};
use rand::SeedableRng;
use rand::seq::index::sample;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// One valid trajectory, a line of the trajectories file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    pub scene: String,
    pub start_waypoint: String,
    /// Object category sought.
    pub target: String,
    /// Id of the nearest instance, the one the path ends at.
    pub target_object: usize,
    /// Metres walked, graph plus the final straight leg.
    pub geodesic_distance: f64,
    /// Region labels passed, consecutive repeats folded; the last holds the target.
    pub regions: Vec<String>,
    /// Region ids in the scene, parallel to `regions`.
    pub region_ids: Vec<usize>,
}

/// Which trajectories to make.
#[derive(Clone, Debug)]
pub struct TrajectoryOptions {
    /// Start waypoints drawn per region; `None` takes every waypoint.
    pub starts_per_region: Option<usize>,
    /// Target categories; `None` takes every category in the scene.
    pub targets: Option<BTreeSet<String>>,
    pub seed: u64,
}

impl Default for TrajectoryOptions {
    fn default() -> Self {
        TrajectoryOptions { starts_per_region: Some(3), targets: None, seed: 0 }
    }
}

/// All valid trajectories of one scene, in a deterministic order (start, then target).
pub fn valid_trajectories(scene: &Scene, options: &TrajectoryOptions) -> Vec<Trajectory> {
    let geodesics = Geodesics::new(scene);
    let targets: Vec<&str> =
        scene.object_categories().into_iter().filter(|c| options.targets.as_ref().is_none_or(|t| t.contains(*c))).collect();
    let mut out = Vec::new();
    for start in start_waypoints(scene, options) {
        let paths = geodesics.from(start);
        for &target in &targets {
            let Some(path) = geodesics.path_to_nearest(&paths, target) else { continue };
            let object_region = scene.objects[path.object].region;
            let mut region_ids: Vec<usize> = Vec::new();
            let passed = path.waypoints.iter().map(|&w| scene.nav.waypoints[w].region).chain([object_region]);
            for region in passed {
                if region_ids.last() != Some(&region) {
                    region_ids.push(region);
                }
            }
            out.push(Trajectory {
                scene: scene.name.clone(),
                start_waypoint: scene.nav.waypoints[start].name.clone(),
                target: target.to_owned(),
                target_object: path.object,
                geodesic_distance: path.distance,
                regions: region_ids.iter().map(|&r| scene.regions[r].label.clone()).collect(),
                region_ids,
            });
        }
    }
    out
}

/// Start waypoints, region by region; drawn with a seed mixed with the scene name so that
/// each scene gets its own draw and the same inputs give the same starts.
fn start_waypoints(scene: &Scene, options: &TrajectoryOptions) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed ^ fnv1a(scene.name.as_bytes()));
    let mut starts = Vec::new();
    for region in &scene.regions {
        let inside: Vec<usize> = (0..scene.nav.waypoints.len()).filter(|&w| scene.nav.waypoints[w].region == region.id).collect();
        match options.starts_per_region {
            Some(n) if n < inside.len() => {
                let mut picked: Vec<usize> = sample(&mut rng, inside.len(), n).into_iter().map(|i| inside[i]).collect();
                picked.sort_unstable();
                starts.extend(picked);
            }
            _ => starts.extend(inside),
        }
    }
    starts
}

/// FNV-1a, a stable string hash (std's hasher may change between releases).
pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
}

/// A trajectories file that cannot be read: the file, the line and the problem.
#[derive(Debug, thiserror::Error)]
#[error("trajectories {}: {place}: {problem}", path.display())]
pub struct TrajectoryFileError {
    pub path: PathBuf,
    pub place: String,
    pub problem: String,
}

/// Writes one JSON object per line.
pub fn write_jsonl(path: &Path, trajectories: &[Trajectory]) -> std::io::Result<()> {
    crate::jsonl::write(path, trajectories)
}

/// Reads a JSON-lines trajectories file; blank lines are allowed.
pub fn read_jsonl(path: &Path) -> Result<Vec<Trajectory>, TrajectoryFileError> {
    crate::jsonl::read(path, |t: &Trajectory| {
        if t.regions.is_empty() || t.regions.len() != t.region_ids.len() {
            return Err("regions must be non-empty and as long as region_ids".into());
        }
        Ok(())
    })
    .map_err(|(place, problem)| TrajectoryFileError { path: path.into(), place, problem })
}
