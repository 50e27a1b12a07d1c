//! Region estimation beyond Algorithm 1: objects grouped into room hypotheses, each with one
//! posterior over region classes from all of its objects.
//!
//! - **Rooms**: single linkage of the objects closer than `link_distance`, where a link is
//!   kept only if nothing blocks the straight line between the two (the caller says what
//!   blocks: a scene's walls when measuring on labelled frames; the navigator's memory keeps
//!   no walls, so there nothing does).
//! - **Posterior**: log p(R) + τ Σ_c [log π(c | R) + n_c log θ(c | R)], over the classes c
//!   present in the room with n_c instances. π is the chance that a room of class R holds a c
//!   at all (the SRG's region counts, smoothed towards the share of all regions that hold c, as
//!   Algorithm 1 smooths): which classes are there. θ is c's share of the object instances in
//!   regions of class R (the instance counts the SRG keeps, Laplace-smoothed): how many. p(R)
//!   is the share of regions of class R. τ tempers the likelihood against the prior;
//!   the evaluation fits it on training frames for calibration (`fit_room_params`).
//! - [`NaiveBayes`], the yardstick: a multinomial over instances, θ(c | R) from instance
//!   counts with Laplace smoothing, and the same class prior, on the same rooms.

use super::estimation::{Detection, EstimatorError};
use super::neighbours::grid_cell;
use crate::error::ParamError;
use crate::srg::Srg;
use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};

/// How rooms are formed and scored.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoomParams {
    /// Objects closer than this, with nothing between them, are in one room, metres.
    pub link_distance: f64,
    /// Strength m of the m-estimate smoothing of π(c | R) and of the mean instance count.
    pub smoothing: f64,
    /// τ: the weight of the likelihood against the prior (1: as counted).
    pub temperature: f64,
}

impl Default for RoomParams {
    fn default() -> Self {
        RoomParams { link_distance: 1.0, smoothing: 1.0, temperature: 1.0 }
    }
}

impl RoomParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_positive(&[
            ("link_distance", self.link_distance),
            ("smoothing", self.smoothing),
            ("temperature", self.temperature),
        ])
        .and_then(|()| ParamError::check_at_most(&[("link_distance", self.link_distance)], super::estimation::MAX_DISTANCE))
        .map_err(|e| e.within("rooms"))
    }
}

/// A room hypothesis: detection indices and the posterior over region classes.
#[derive(Clone, Debug, PartialEq)]
pub struct Room {
    pub members: Vec<usize>,
    pub posterior: Vec<f64>,
}

/// Scores a room from the categories of its objects.
pub trait RoomModel {
    fn region_labels(&self) -> &[String];
    /// The posterior over region classes of a room holding these object classes (labels the
    /// model does not know are left out).
    fn posterior(&self, labels: &[&str]) -> Vec<f64>;
}

/// The room-hypothesis estimator.
#[derive(Clone, Debug)]
pub struct RoomEstimator {
    region_labels: Vec<String>,
    object_index: FxHashMap<String, usize>,
    log_prior: Vec<f64>,
    /// log π(c | R), one row of regions per object class.
    log_presence: Vec<f64>,
    /// log θ(c | R), the same layout.
    log_share: Vec<f64>,
    params: RoomParams,
}

/// Region classes the SRG saw in scenes, and their share of all regions seen.
fn region_classes(srg: &Srg) -> Result<(Vec<String>, Vec<f64>), EstimatorError> {
    let labels: Vec<String> = srg.region_instances.iter().filter(|(_, n)| **n > 0).map(|(r, _)| r.clone()).collect();
    if labels.is_empty() {
        return Err(EstimatorError::NoRegionClasses);
    }
    let total: f64 = labels.iter().map(|r| srg.region_instances[r] as f64).sum();
    let log_prior = labels.iter().map(|r| (srg.region_instances[r] as f64 / total).ln()).collect();
    Ok((labels, log_prior))
}

/// log θ(c | R) = log((instances of c in regions of class R + 1) / (all instances in them +
/// classes)), one row of regions per object class.
fn instance_shares(srg: &Srg, region_labels: &[String], objects: &[String]) -> Vec<f64> {
    let vocabulary = objects.len() as f64;
    let totals: Vec<f64> =
        region_labels.iter().map(|r| srg.object_instances.get(r).map_or(0, |m| m.values().sum::<u64>()) as f64).collect();
    let mut log_theta = Vec::with_capacity(objects.len() * region_labels.len());
    for object in objects {
        for (region, total) in region_labels.iter().zip(&totals) {
            log_theta.push(((count(&srg.object_instances, region, object) + 1.0) / (total + vocabulary)).ln());
        }
    }
    log_theta
}

fn count(table: &std::collections::BTreeMap<String, std::collections::BTreeMap<String, u64>>, region: &str, object: &str) -> f64 {
    table.get(region).and_then(|m| m.get(object)).copied().unwrap_or(0) as f64
}

impl RoomEstimator {
    pub fn new(srg: &Srg, params: RoomParams) -> Result<Self, EstimatorError> {
        params.validate()?;
        let (region_labels, log_prior) = region_classes(srg)?;
        let objects = srg.object_labels();
        let m = params.smoothing;
        let all_regions: f64 = region_labels.iter().map(|r| srg.region_instances[r] as f64).sum();
        let log_share = instance_shares(srg, &region_labels, &objects);
        let mut log_presence = Vec::with_capacity(log_share.len());
        for object in &objects {
            let holding: f64 = region_labels.iter().map(|r| count(&srg.regions_containing, r, object)).sum();
            let background = holding / all_regions;
            for region in &region_labels {
                let (n, c) = (srg.region_instances[region] as f64, count(&srg.regions_containing, region, object));
                log_presence.push(((c + m * background) / (n + m)).ln());
            }
        }
        let object_index = objects.into_iter().enumerate().map(|(i, o)| (o, i)).collect();
        Ok(RoomEstimator { region_labels, object_index, log_prior, log_presence, log_share, params })
    }

    pub fn params(&self) -> &RoomParams {
        &self.params
    }

    /// The same estimator with another link distance and temperature (the counts stay).
    pub fn with_params(&self, params: RoomParams) -> Self {
        RoomEstimator { params: RoomParams { smoothing: self.params.smoothing, ..params }, ..self.clone() }
    }

    /// Groups the detections into rooms and scores each; `blocked(a, b)` says whether
    /// something lies between two points.
    pub fn rooms(&self, detections: &[Detection], blocked: impl Fn([f64; 2], [f64; 2]) -> bool) -> Vec<Room> {
        group_rooms(detections, self.params.link_distance, blocked)
            .into_iter()
            .map(|members| {
                let labels: Vec<&str> = members.iter().map(|&i| detections[i].label.as_str()).collect();
                Room { posterior: self.posterior(&labels), members }
            })
            .collect()
    }
}

impl RoomModel for RoomEstimator {
    fn region_labels(&self) -> &[String] {
        &self.region_labels
    }

    fn posterior(&self, labels: &[&str]) -> Vec<f64> {
        let regions = self.region_labels.len();
        // summed in class order, so that the same classes in any order give bit-equal posteriors
        let mut rows: Vec<usize> = labels.iter().filter_map(|label| self.object_index.get(*label).copied()).collect();
        rows.sort_unstable();
        let mut log = self.log_prior.clone();
        for run in rows.chunk_by(|a, b| a == b) {
            let (row, n) = (run[0], run.len() as u32);
            let (presence, share) = (&self.log_presence[row * regions..][..regions], &self.log_share[row * regions..][..regions]);
            for (r, lp) in log.iter_mut().enumerate() {
                *lp += self.params.temperature * (presence[r] + f64::from(n) * share[r]);
            }
        }
        softmax(&log)
    }
}

/// The multinomial naive-Bayes yardstick: θ(c | R) per instance (as the room posterior's) and
/// the class prior, nothing on which classes are present.
#[derive(Clone, Debug)]
pub struct NaiveBayes {
    region_labels: Vec<String>,
    object_index: FxHashMap<String, usize>,
    log_prior: Vec<f64>,
    /// log θ(c | R), one row of regions per object class.
    log_theta: Vec<f64>,
}

impl NaiveBayes {
    pub fn new(srg: &Srg) -> Result<Self, EstimatorError> {
        let (region_labels, log_prior) = region_classes(srg)?;
        let objects = srg.object_labels();
        let log_theta = instance_shares(srg, &region_labels, &objects);
        let object_index = objects.into_iter().enumerate().map(|(i, o)| (o, i)).collect();
        Ok(NaiveBayes { region_labels, object_index, log_prior, log_theta })
    }
}

impl RoomModel for NaiveBayes {
    fn region_labels(&self) -> &[String] {
        &self.region_labels
    }

    fn posterior(&self, labels: &[&str]) -> Vec<f64> {
        let regions = self.region_labels.len();
        let mut log = self.log_prior.clone();
        for label in labels {
            if let Some(&row) = self.object_index.get(*label) {
                log.iter_mut().zip(&self.log_theta[row * regions..][..regions]).for_each(|(lp, t)| *lp += t);
            }
        }
        softmax(&log)
    }
}

/// Each detection's distribution: its room's posterior under `model`, the rooms grouped at
/// `link_distance` with `blocked` saying what lies between two points. Detections of a class
/// the model does not know still join rooms; a room of none known gets the prior.
pub fn per_detection(
    model: &dyn RoomModel,
    detections: &[Detection],
    link_distance: f64,
    blocked: impl Fn([f64; 2], [f64; 2]) -> bool,
) -> Vec<Option<Vec<f64>>> {
    let mut out = vec![None; detections.len()];
    for members in group_rooms(detections, link_distance, blocked) {
        let labels: Vec<&str> = members.iter().map(|&i| detections[i].label.as_str()).collect();
        let posterior = model.posterior(&labels);
        for i in members {
            out[i] = Some(posterior.clone());
        }
    }
    out
}

fn softmax(log: &[f64]) -> Vec<f64> {
    let max = log.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let weights: Vec<f64> = log.iter().map(|l| (l - max).exp()).collect();
    let total: f64 = weights.iter().sum();
    weights.into_iter().map(|w| w / total).collect()
}

/// Single linkage of the detections closer than `distance` with nothing between them; rooms
/// in order of their first member, members in order.
pub fn group_rooms(detections: &[Detection], distance: f64, blocked: impl Fn([f64; 2], [f64; 2]) -> bool) -> Vec<Vec<usize>> {
    let points: Vec<[f64; 2]> = detections.iter().map(|d| [d.position[0], d.position[1]]).collect();
    single_linkage(&points, distance, blocked)
}

/// Whether two points are within `distance` in x and y: the link of single linkage, here and in
/// the live rooms. Squares compared, as `hypot` costs a library call per pair.
pub(crate) fn linked(p: &[f64; 2], q: &[f64; 2], distance: f64) -> bool {
    (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) <= distance * distance
}

/// Connected components of `points` (x, y), two linked when at most `distance` apart and not
/// `blocked`: union-find over a grid of `distance`-sized cells, so each point is compared only
/// with those of its own and the eight neighbouring cells. Components come in order of their
/// first point, points in order; points with a non-finite coordinate are left out.
pub(crate) fn single_linkage(points: &[[f64; 2]], distance: f64, blocked: impl Fn([f64; 2], [f64; 2]) -> bool) -> Vec<Vec<usize>> {
    let cell = |p: [f64; 2]| [grid_cell(p[0], distance), grid_cell(p[1], distance)];
    let mut grid: FxHashMap<[i64; 2], Vec<usize>> = FxHashMap::default();
    for (i, p) in points.iter().enumerate() {
        if p.iter().all(|c| c.is_finite()) {
            grid.entry(cell(*p)).or_default().push(i);
        }
    }
    let mut parent: Vec<usize> = (0..points.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (i, p) in points.iter().enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            continue;
        }
        let [cx, cy] = cell(*p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for &j in grid.get(&[cx + dx, cy + dy]).into_iter().flatten() {
                    let q = points[j];
                    if j > i && linked(p, &q, distance) && !blocked(*p, q) {
                        let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                        parent[a.max(b)] = a.min(b);
                    }
                }
            }
        }
    }
    let mut rooms: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for (i, p) in points.iter().enumerate() {
        if p.iter().all(|c| c.is_finite()) {
            let r = root(&mut parent, i);
            rooms.entry(r).or_default().push(i);
        }
    }
    rooms.into_values().collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// 4 kitchens (3 hold a sink: 5 sinks; all hold a counter) and 6 bathrooms (all hold a sink,
    /// one each; none a counter).
    fn srg() -> Srg {
        Srg {
            region_instances: BTreeMap::from([("kitchen".into(), 4), ("bathroom".into(), 6)]),
            regions_containing: BTreeMap::from([
                ("kitchen".into(), BTreeMap::from([("sink".into(), 3), ("counter".into(), 4)])),
                ("bathroom".into(), BTreeMap::from([("sink".into(), 6)])),
            ]),
            object_instances: BTreeMap::from([
                ("kitchen".into(), BTreeMap::from([("sink".into(), 5), ("counter".into(), 4)])),
                ("bathroom".into(), BTreeMap::from([("sink".into(), 6)])),
            ]),
            ..Srg::default()
        }
    }

    #[test]
    fn a_posterior_from_known_counts() {
        let rooms = RoomEstimator::new(&srg(), RoomParams { smoothing: 1.0, temperature: 1.0, ..Default::default() }).unwrap();
        assert_eq!(rooms.region_labels(), ["bathroom", "kitchen"]);
        // one sink. Background share of sinks: 9 of 10 regions. π(sink | bathroom) = (6 + 0.9) / 7,
        // π(sink | kitchen) = (3 + 0.9) / 5; prior 6/10 and 4/10
        let p = rooms.posterior(&["sink"]);
        let (bath, kitchen) = (0.6 * 6.9 / 7.0, 0.4 * 3.9 / 5.0);
        // and each instance its share: θ(sink | bathroom) = 7/8, θ(sink | kitchen) = 6/11
        let (bath, kitchen) = (bath * 7.0 / 8.0, kitchen * 6.0 / 11.0);
        assert!((p[0] - bath / (bath + kitchen)).abs() < 1e-12, "{p:?}");
        // a counter: present in every kitchen, and a second instance
        let p2 = rooms.posterior(&["sink", "counter"]);
        let (bath2, kitchen2) = (bath * (0.0 + 0.4) / 7.0 * 1.0 / 8.0, kitchen * (4.0 + 0.4) / 5.0 * 5.0 / 11.0);
        assert!((p2[0] - bath2 / (bath2 + kitchen2)).abs() < 1e-12, "{p2:?}");
        assert!(p2[1] > 0.9, "a sink with a counter is a kitchen");
        // unknown classes are no evidence
        assert_eq!(rooms.posterior(&["spaceship"]), rooms.posterior(&[]));
        assert!((rooms.posterior(&[])[0] - 0.6).abs() < 1e-12);
    }

    #[test]
    fn naive_bayes_counts_every_instance() {
        let nb = NaiveBayes::new(&srg()).unwrap();
        // θ(sink | bathroom) = (6 + 1) / (6 + 2), θ(sink | kitchen) = (5 + 1) / (9 + 2)
        let (bath, kitchen) = (0.6 * 7.0 / 8.0, 0.4 * 6.0 / 11.0);
        let p = nb.posterior(&["sink"]);
        assert!((p[0] - bath / (bath + kitchen)).abs() < 1e-12, "{p:?}");
        let p2 = nb.posterior(&["sink", "sink"]);
        let (bath2, kitchen2) = (bath * 7.0 / 8.0, kitchen * 6.0 / 11.0);
        assert!((p2[0] - bath2 / (bath2 + kitchen2)).abs() < 1e-12, "{p2:?}");
    }

    #[test]
    fn rooms_are_linked_by_distance_unless_something_is_between() {
        let at = |x: f64| Detection { label: "sink".into(), position: [x, 0.0, 0.0], confidence: None };
        let detections = [at(0.0), at(2.0), at(4.0), at(9.0), at(f64::NAN)];
        let open = group_rooms(&detections, 2.5, |_, _| false);
        assert_eq!(open, vec![vec![0, 1, 2], vec![3]]);
        // a wall at x = 3 splits the first room
        let walled = group_rooms(&detections, 2.5, |a, b| (a[0] - 3.0) * (b[0] - 3.0) < 0.0);
        assert_eq!(walled, vec![vec![0, 1], vec![2], vec![3]]);
    }
}
