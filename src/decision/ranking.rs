//! Ranking (method step 5): visible regions by the cosine similarity of their class embedding
//! with the target's, highest first.

use super::estimation::{RegionClass, VisibleRegion};
use crate::model::Model;
use std::collections::HashMap;

/// Unit-length embeddings, laid out for the region classes the estimator produces.
#[derive(Clone, Debug)]
pub struct Ranker {
    region_units: Vec<Vec<f32>>,
    object_units: HashMap<String, Vec<f32>>,
}

/// A visible region with its score.
#[derive(Clone, Debug, PartialEq)]
pub struct Ranked {
    /// Index into the visible regions given to [`Ranker::rank`].
    pub visible: usize,
    pub region: RegionClass,
    /// Cosine similarity with the target, -1..1.
    pub score: f64,
}

impl Ranker {
    /// `region_embeddings[i]` belongs to region class `i` of the estimator; objects by name.
    pub fn new(region_embeddings: Vec<Vec<f32>>, object_embeddings: HashMap<String, Vec<f32>>) -> Self {
        Ranker {
            region_units: region_embeddings.into_iter().map(unit).collect(),
            object_units: object_embeddings.into_iter().map(|(k, v)| (k, unit(v))).collect(),
        }
    }

    /// A ranker for `model` whose region class `i` is `labels[i]`, usually an estimator's
    /// [`region_labels`](super::RegionEstimator::region_labels); classes the model lacks score
    /// as a zero vector.
    pub fn from_model(model: &Model, labels: &[String]) -> Self {
        let by_label: HashMap<&str, &Vec<f32>> = model.region_labels.iter().map(String::as_str).zip(&model.region_embeddings).collect();
        let zero = vec![0.0; model.embedding_dim];
        let regions = labels.iter().map(|l| by_label.get(l.as_str()).copied().unwrap_or(&zero).clone()).collect();
        let objects = model.object_labels.iter().cloned().zip(model.object_embeddings.iter().cloned()).collect();
        Ranker::new(regions, objects)
    }

    /// Cosine similarity of every region class with `target`; `None` for an unknown target.
    pub fn target_scores(&self, target: &str) -> Option<Vec<f64>> {
        let t = self.object_units.get(target)?;
        Some(self.region_units.iter().map(|r| r.iter().zip(t).map(|(a, b)| f64::from(a * b)).sum()).collect())
    }

    /// Orders visible regions by their class's score, highest first; ties keep input order.
    pub fn rank(&self, scores: &[f64], regions: &[VisibleRegion]) -> Vec<Ranked> {
        let mut ranked: Vec<Ranked> = regions
            .iter()
            .enumerate()
            .map(|(visible, r)| Ranked { visible, region: r.region, score: scores.get(r.region.0).copied().unwrap_or(f64::NEG_INFINITY) })
            .collect();
        ranked.sort_by(|a, b| b.score.total_cmp(&a.score));
        ranked
    }
}

fn unit(mut v: Vec<f32>) -> Vec<f32> {
    let norm = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    if norm > 0.0 {
        v.iter_mut().for_each(|x| *x /= norm);
    }
    v
}
