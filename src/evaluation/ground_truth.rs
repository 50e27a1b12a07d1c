//! The true region of each object, for the `ground-truth-regions` policy: what perfect region
//! estimation would give. Evaluation only: it reads the scene, which a robot never has.

use crate::decision::Detection;
use crate::navigator::RegionLabeler;
use crate::scene::{Scene, distance_xyz as distance};

/// The true region of each object, looked up in the scene: the upper bound for estimation.
pub struct GroundTruthLabeler {
    labels: Vec<String>,
    /// (category, position, region class index) of every scene object; `None` for one in a
    /// region of a class outside `labels`
    objects: Vec<(String, [f64; 3], Option<usize>)>,
}

impl GroundTruthLabeler {
    /// `labels` are the region classes to report in (the model's, so a ranker can score them);
    /// a detection whose nearest true instance is in a region of another class gets `None`.
    pub fn new(scene: &Scene, labels: &[String]) -> Self {
        // objects in regions of other classes stay, so that a detection of one is not matched to
        // a farther instance that has a class
        let objects = scene
            .objects
            .iter()
            .map(|o| (o.category.clone(), o.position.into(), labels.iter().position(|l| *l == scene.regions[o.region].label)))
            .collect();
        GroundTruthLabeler { labels: labels.to_vec(), objects }
    }
}

impl RegionLabeler for GroundTruthLabeler {
    fn region_labels(&self) -> &[String] {
        &self.labels
    }

    /// Each object is matched to the nearest scene object of its category; certain of its class.
    fn distributions(&self, objects: &[Detection]) -> Vec<Option<Vec<f64>>> {
        objects
            .iter()
            .map(|d| {
                self.objects
                    .iter()
                    .filter(|(category, _, _)| *category == d.label)
                    .map(|(_, p, class)| (distance(p, &d.position), *class))
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .and_then(|(_, class)| class)
                    .map(|class| {
                        let mut one_hot = vec![0.0; self.labels.len()];
                        one_hot[class] = 1.0;
                        one_hot
                    })
            })
            .collect()
    }
}
