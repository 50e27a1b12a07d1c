//! How well region classes are estimated, on frames of labelled scenes: top-1 per object and
//! per room, and how calibrated the probabilities are (Brier score and expected calibration
//! error over ten confidence bins).

use crate::decision::frames::Frame;
use crate::decision::rooms::per_detection;
use crate::decision::{RoomEstimator, RoomModel, RoomParams};
use crate::scene::hm3dsem::RegionContents;
use std::collections::BTreeMap;

/// Bins of top-1 confidence for the calibration error.
const BINS: usize = 10;

/// One estimator's scores on a set of frames.
#[derive(Clone, Debug, PartialEq)]
pub struct LabelQuality {
    pub objects: usize,
    pub rooms: usize,
    /// Share of objects whose most probable class is their room's.
    pub object_top1: f64,
    /// Share of rooms (the objects of one scene region in one frame) whose members' mean
    /// distribution puts their class first.
    pub room_top1: f64,
    /// Mean over objects of Σ_R (p(R) - [R is true])²: 0 is perfect, 2 the worst.
    pub brier: f64,
    /// Σ over confidence bins of (share of objects) × |accuracy − mean confidence|.
    pub calibration_error: f64,
}

/// Scores `distributions` (per frame, per detection, over `labels`; `None`: not labelled,
/// which counts as wrong with a uniform distribution).
pub fn label_quality(frames: &[Frame], labels: &[String], distributions: impl Fn(&Frame) -> Vec<Option<Vec<f64>>>) -> LabelQuality {
    let uniform = vec![1.0 / labels.len().max(1) as f64; labels.len()];
    let truth_index = |label: &str| labels.iter().position(|l| l == label);
    let (mut objects, mut right, mut brier) = (0usize, 0usize, 0.0);
    let (mut rooms, mut rooms_right) = (0usize, 0usize);
    let mut bins = [(0usize, 0usize, 0.0f64); BINS]; // (count, right, confidence sum)
    for frame in frames {
        let estimates = distributions(frame);
        let mut by_room: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
        for ((estimate, truth), room) in estimates.iter().zip(&frame.regions).zip(&frame.region_ids) {
            let given = estimate.as_deref().filter(|p| p.len() == labels.len());
            let p = given.unwrap_or(&uniform);
            let truth = truth_index(truth);
            let best = argmax(p);
            let correct = given.is_some() && truth == Some(best);
            objects += 1;
            right += usize::from(correct);
            brier += p.iter().enumerate().map(|(r, q)| (q - f64::from(u8::from(Some(r) == truth))).powi(2)).sum::<f64>();
            let bin = ((p[best] * BINS as f64) as usize).min(BINS - 1);
            bins[bin].0 += 1;
            bins[bin].1 += usize::from(correct);
            bins[bin].2 += p[best];
            let sum = by_room.entry(*room).or_insert_with(|| vec![0.0; labels.len()]);
            sum.iter_mut().zip(p).for_each(|(s, q)| *s += q);
        }
        for (room, sum) in by_room {
            let truth = frame.region_ids.iter().position(|r| *r == room).and_then(|i| truth_index(&frame.regions[i]));
            rooms += 1;
            rooms_right += usize::from(truth == Some(argmax(&sum)));
        }
    }
    let share = |a: usize, b: usize| if b == 0 { f64::NAN } else { a as f64 / b as f64 };
    let calibration_error = bins
        .iter()
        .filter(|(n, _, _)| *n > 0)
        .map(|&(n, r, conf)| n as f64 / objects as f64 * (r as f64 / n as f64 - conf / n as f64).abs())
        .sum();
    LabelQuality {
        objects,
        rooms,
        object_top1: share(right, objects),
        room_top1: share(rooms_right, rooms),
        brier: if objects == 0 { f64::NAN } else { brier / objects as f64 },
        calibration_error,
    }
}

/// The link distance (1, 1.5, 2 or 2.5 m) and τ (0.1 to 2) of `rooms` whose per-object
/// probabilities of the true class have the least log loss on `frames`: fitted on training
/// frames, they group rooms as the training scenes' rooms are and make the posteriors
/// calibrated. `blocked` says what lies between two points of a frame's scene.
pub fn fit_room_params(rooms: &RoomEstimator, frames: &[Frame], blocked: impl Fn(&Frame, [f64; 2], [f64; 2]) -> bool) -> RoomParams {
    let labels = rooms.region_labels().to_vec();
    let loss = |params: RoomParams| {
        let fitted = rooms.with_params(params);
        let mut total = 0.0;
        for frame in frames {
            let estimates = per_detection(&fitted, &frame.detections, params.link_distance, |a, b| blocked(frame, a, b));
            for (p, truth) in estimates.iter().zip(&frame.regions) {
                let q = p.as_ref().and_then(|p| labels.iter().position(|l| l == truth).map(|i| p[i])).unwrap_or(1e-9);
                total -= q.max(1e-9).ln();
            }
        }
        total
    };
    let mut best = (f64::INFINITY, *rooms.params());
    for link_distance in [1.0, 1.5, 2.0, 2.5] {
        for tau in (1..=20).map(|k| f64::from(k) / 10.0) {
            let params = RoomParams { link_distance, temperature: tau, ..*rooms.params() };
            let l = loss(params);
            if l < best.0 {
                best = (l, params);
            }
        }
    }
    best.1
}

/// A scorer of "this region holds a `target`" from the classes of its other objects (each
/// class once per instance).
pub type HoldsScore<'a> = dyn Fn(&[&str], &str) -> f64 + 'a;

/// Share of `regions` with a proposal among `model`'s classes whose posterior, from all of the
/// region's objects, puts the proposal first; and how many such regions there were. The
/// proposals are HM3DSem's votes from object names, so this partly measures agreement with
/// that vote.
pub fn proposal_top1(model: &dyn RoomModel, regions: &[&RegionContents]) -> (usize, f64) {
    let labels = model.region_labels();
    let (mut counted, mut right) = (0usize, 0usize);
    for region in regions {
        let Some(truth) = region.proposal.as_deref().and_then(|p| labels.iter().position(|l| l == p)) else { continue };
        let classes = instances(region, None);
        counted += 1;
        right += usize::from(argmax(&model.posterior(&classes)) == truth);
    }
    (counted, if counted == 0 { f64::NAN } else { right as f64 / counted as f64 })
}

/// The area under the ROC curve of `score` telling the regions that hold a `target` from those
/// that do not, from each region's other objects (the target's own instances left out), for
/// every target of `targets` with at least one region of each kind; their mean, and how many
/// targets counted. Ties count one half (Mann-Whitney).
pub fn holds_target_auc(regions: &[&RegionContents], targets: &[&str], score: &HoldsScore) -> (usize, f64) {
    let mut aucs = Vec::new();
    for &target in targets {
        let (mut yes, mut no) = (Vec::new(), Vec::new());
        for region in regions {
            let s = score(&instances(region, Some(target)), target);
            if region.objects.get(target).is_some_and(|n| *n > 0) { yes.push(s) } else { no.push(s) }
        }
        if yes.is_empty() || no.is_empty() {
            continue;
        }
        let wins: f64 = yes
            .iter()
            .map(|y| {
                no.iter()
                    .map(|n| {
                        if y > n {
                            1.0
                        } else if y == n {
                            0.5
                        } else {
                            0.0
                        }
                    })
                    .sum::<f64>()
            })
            .sum();
        aucs.push(wins / (yes.len() * no.len()) as f64);
    }
    let mean = if aucs.is_empty() { f64::NAN } else { aucs.iter().sum::<f64>() / aucs.len() as f64 };
    (aucs.len(), mean)
}

/// A region's object classes, one per instance, in class order, without `leave_out`'s.
fn instances<'a>(region: &'a RegionContents, leave_out: Option<&str>) -> Vec<&'a str> {
    region
        .objects
        .iter()
        .filter(|(class, _)| Some(class.as_str()) != leave_out)
        .flat_map(|(class, n)| std::iter::repeat_n(class.as_str(), *n as usize))
        .collect()
}

fn argmax(p: &[f64]) -> usize {
    (0..p.len()).fold(0, |best, i| if p[i] > p[best] { i } else { best })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(regions: &[&str], ids: &[usize]) -> Frame {
        Frame {
            scene: "s".into(),
            detections: Vec::new(),
            regions: regions.iter().map(|r| r.to_string()).collect(),
            region_ids: ids.to_vec(),
        }
    }

    #[test]
    fn the_auc_ranks_regions_holding_the_target_above_the_others_from_their_other_objects() {
        let regions = [
            RegionContents::of(None, &[("sink", 1), ("toilet", 1)]),
            RegionContents::of(None, &[("sink", 2), ("towel", 1)]),
            RegionContents::of(None, &[("bed", 1), ("towel", 1)]),
            RegionContents::of(None, &[("bed", 1)]),
        ];
        let refs: Vec<&RegionContents> = regions.iter().collect();
        // a score that counts towels and toilets: both sink regions hold one, one of the two
        // others does too (a tie with the second sink region)
        let score = |others: &[&str], _: &str| others.iter().filter(|c| **c == "towel" || **c == "toilet").count() as f64;
        let (targets, auc) = holds_target_auc(&refs, &["sink", "tv_monitor"], &score);
        assert_eq!(targets, 1, "no region holds a tv_monitor: not counted");
        // pairs (yes, no): (1, 1) tie, (1, 0) win, (1, 1) tie, (1, 0) win: 3 of 4
        assert!((auc - 0.75).abs() < 1e-12, "{auc}");
        // the target's own instances are left out of what the score sees
        let sees_sink = |others: &[&str], _: &str| f64::from(u8::from(others.contains(&"sink")));
        assert_eq!(holds_target_auc(&refs, &["sink"], &sees_sink).1, 0.5);
    }

    #[test]
    fn scores_from_hand_made_estimates() {
        let labels = vec!["bathroom".to_string(), "kitchen".to_string()];
        // one kitchen (objects 0 and 1) and one bathroom (object 2)
        let frames = [frame(&["kitchen", "kitchen", "bathroom"], &[4, 4, 7])];
        let q = label_quality(&frames, &labels, |_| vec![Some(vec![0.2, 0.8]), Some(vec![0.6, 0.4]), Some(vec![0.9, 0.1])]);
        assert_eq!((q.objects, q.rooms), (3, 2));
        assert!((q.object_top1 - 2.0 / 3.0).abs() < 1e-12);
        // the kitchen's mean (0.4, 0.6) is right, and the bathroom
        assert_eq!(q.room_top1, 1.0);
        // Brier: 0.08, 0.72, 0.02
        assert!((q.brier - (0.08 + 0.72 + 0.02) / 3.0).abs() < 1e-12);
        // bins: 0.8 right, 0.6 wrong, 0.9 right: (|1 - 0.8| + |0 - 0.6| + |1 - 0.9|) / 3
        assert!((q.calibration_error - (0.2 + 0.6 + 0.1) / 3.0).abs() < 1e-12);
        // an object left unlabelled, or labelled over the wrong classes, is wrong, even where a
        // uniform guess would put the true class first
        let frames = [frame(&["bathroom", "bathroom"], &[1, 1])];
        let q = label_quality(&frames, &labels, |_| vec![None, Some(vec![1.0])]);
        assert_eq!(q.object_top1, 0.0);
        assert!((q.brier - 0.5).abs() < 1e-12, "uniform over two classes: 0.25 + 0.25");
    }
}
