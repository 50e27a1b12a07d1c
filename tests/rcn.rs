//! The RCN variant: trained in burn, run without it, saved and checked like the model file.

use srgnav::decision::Rcn;
use srgnav::decision::frames::{accuracy, frames};
use srgnav::model::ModelErrorKind;
use srgnav::scene::generator::{HousePriors, LayoutKind, generate_corpus};
use srgnav::training::{RcnParams, train_rcn};
use std::collections::HashMap;

fn trained() -> (Rcn, Vec<srgnav::scene::Scene>) {
    let houses = generate_corpus(&HousePriors::builtin(), 300, 10, (6, 10), LayoutKind::Hub).unwrap();
    let params = RcnParams { epochs: 15, held_out_fraction: 0.3, ..RcnParams::default() };
    (train_rcn(&houses, &params, |_, _| {}).unwrap(), houses)
}

#[test]
fn the_exported_network_labels_held_out_frames_better_than_the_majority_class() {
    let (rcn, houses) = trained();
    rcn.check().unwrap();
    let held_out = rcn.training.held_out_accuracy.expect("scenes were held out");
    let test: Vec<_> = houses[7..].iter().flat_map(|h| frames(h, 6.0)).collect();
    let labeler = rcn.clone().labeler();
    // the exported network, run without burn, labels the held-out frames as burn's forward pass
    // did in training (f32 in both: an argmax may flip on a near tie, so within a few objects)
    let exported = accuracy(&test, &rcn.region_labels, |d| labeler.distributions(d));
    let objects: usize = test.iter().map(|f| f.detections.len()).sum();
    assert!((exported - held_out).abs() <= 3.0 / objects as f64, "exported {exported} against burn's {held_out} on {objects} objects");
    let mut counts: HashMap<&str, usize> = HashMap::new();
    for f in &test {
        for r in &f.regions {
            *counts.entry(r.as_str()).or_default() += 1;
        }
    }
    let total: usize = counts.values().sum();
    let majority = *counts.values().max().unwrap() as f64 / total as f64;
    assert!(held_out > majority + 0.2, "RCN {held_out:.3} against always-{majority:.3}");
    for p in labeler.distributions(&test[0].detections).into_iter().flatten() {
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
    }
}

#[test]
fn rcn_files_round_trip_and_refuse_damage() {
    let (rcn, _) = trained();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rcn.json");
    rcn.save(&path).unwrap();
    assert_eq!(Rcn::load(&path).unwrap(), rcn);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.replacen("\"k\":4", "\"k\":5", 1)).unwrap();
    assert_eq!(Rcn::load(&path).unwrap_err().kind(), ModelErrorKind::Checksum);
    let mut broken = rcn.clone();
    broken.layers[1].bias.pop();
    broken.save(&path).unwrap();
    let error = Rcn::load(&path).unwrap_err();
    assert_eq!(error.kind(), ModelErrorKind::Inconsistent, "{error}");
    assert!(error.to_string().contains("layer 1"), "{error}");
}

#[test]
fn unknown_and_broken_detections_get_no_label() {
    let (rcn, houses) = trained();
    let labeler = rcn.labeler();
    let mut detections = frames(&houses[0], 6.0).remove(0).detections;
    detections.push(srgnav::decision::Detection { label: "zeppelin".into(), position: [0.0; 3], confidence: None });
    detections.push(srgnav::decision::Detection { label: "bed".into(), position: [f64::NAN, 0.0, 0.0], confidence: None });
    let out = labeler.distributions(&detections);
    let n = out.len();
    assert!(out[n - 1].is_none() && out[n - 2].is_none());
    assert!(out[..n - 2].iter().all(Option::is_some));
    assert!(labeler.distributions(&[]).is_empty());
}
