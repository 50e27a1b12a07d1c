//! Frames: what the robot sees from each waypoint of a labelled scene, with each object's true
//! region class. The RCN trains on them; the estimation-cost comparison scores both estimators
//! on them.

use super::Detection;
use crate::scene::{Scene, objects_in_sight};
use std::collections::BTreeSet;

/// The objects in sight from one waypoint.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub scene: String,
    pub detections: Vec<Detection>,
    /// True region class of each detection.
    pub regions: Vec<String>,
    /// The scene region each detection lies in (its room).
    pub region_ids: Vec<usize>,
}

/// One frame per waypoint (all round, within `sight_range`), frames with the same objects kept once.
pub fn frames(scene: &Scene, sight_range: f64) -> Vec<Frame> {
    let mut seen = BTreeSet::new();
    objects_in_sight(scene, sight_range)
        .into_iter()
        .filter(|ids| !ids.is_empty() && seen.insert(ids.clone()))
        .map(|ids| Frame {
            scene: scene.name.clone(),
            detections: ids
                .iter()
                .map(|&i| Detection {
                    label: scene.objects[i].category.clone(),
                    position: scene.objects[i].position.into(),
                    confidence: None,
                })
                .collect(),
            regions: ids.iter().map(|&i| scene.regions[scene.objects[i].region].label.clone()).collect(),
            region_ids: ids.iter().map(|&i| scene.objects[i].region).collect(),
        })
        .collect()
}

/// Share of objects whose most probable class (from `distributions`, over `labels`) is their true one.
pub fn accuracy<'a>(
    frames: impl IntoIterator<Item = &'a Frame>,
    labels: &[String],
    distributions: impl Fn(&[Detection]) -> Vec<Option<Vec<f64>>>,
) -> f64 {
    let (mut right, mut total) = (0usize, 0usize);
    for frame in frames {
        for (truth, estimate) in frame.regions.iter().zip(distributions(&frame.detections)) {
            total += 1;
            let best = estimate.and_then(|p| (0..p.len()).max_by(|&a, &b| p[a].total_cmp(&p[b])));
            right += usize::from(best.is_some_and(|b| labels[b] == *truth));
        }
    }
    if total == 0 { f64::NAN } else { right as f64 / total as f64 }
}

/// The scene names held out for measuring: the last `fraction` of them by name (at least one
/// stays for training). Empty when there are fewer than two scenes or no fraction.
#[cfg(feature = "train")]
pub(crate) fn held_out_scenes<'a>(names: impl IntoIterator<Item = &'a str>, fraction: f64) -> BTreeSet<&'a str> {
    let names: BTreeSet<&str> = names.into_iter().collect();
    if fraction <= 0.0 || names.len() < 2 {
        return BTreeSet::new();
    }
    let held = ((names.len() as f64 * fraction).ceil() as usize).min(names.len() - 1);
    names.iter().rev().take(held).copied().collect()
}
