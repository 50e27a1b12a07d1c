//! GCN training: it separates held-out positive from negative pairs, reproducibly.

use srgnav::scene::generator::{HousePriors, LayoutKind, generate_corpus};
use srgnav::srg::Srg;
use srgnav::training::{FitOptions, GcnParams, fit};
use srgnav::trajectory::{Trajectory, TrajectoryOptions, valid_trajectories};

fn data() -> (Srg, Vec<Trajectory>) {
    let houses = generate_corpus(&HousePriors::builtin(), 500, 12, (6, 12), LayoutKind::Hub).unwrap();
    let options = TrajectoryOptions { starts_per_region: Some(2), ..Default::default() };
    let trajectories: Vec<Trajectory> = houses.iter().flat_map(|h| valid_trajectories(h, &options)).collect();
    let mut srg = Srg::from_scenes(&houses);
    srg.add_trajectories(&trajectories);
    (srg, trajectories)
}

fn options(epochs: usize) -> FitOptions {
    FitOptions { params: GcnParams { epochs, ..Default::default() }, held_out_fraction: 0.25, inputs: vec![] }
}

#[test]
fn training_raises_held_out_positive_similarity_above_negative() {
    let (srg, trajectories) = data();
    let fitted = fit(&srg, &trajectories, &options(150), |_| {}).unwrap();
    let (first, last) = (&fitted.model.training.first_epoch, &fitted.model.training.last_epoch);
    let gap = |r: &srgnav::training::EpochRecord| r.held_out_positive.unwrap() - r.held_out_negative.unwrap();
    assert!(fitted.model.training.held_out_pairs > 0);
    assert!(gap(first).abs() < 0.1, "before training the pairs are not separated: {first:?}");
    assert!(gap(last) > 0.5, "after training positives are clearly closer: {last:?}");
    assert!(last.loss < first.loss / 2.0, "{first:?} -> {last:?}");
    assert_eq!(fitted.history.len(), 151);
    assert_eq!(fitted.model.region_embeddings[0].len(), 128);
    fitted.model.check().unwrap();
}

#[test]
fn same_seed_same_embeddings() {
    let (srg, trajectories) = data();
    let a = fit(&srg, &trajectories, &options(5), |_| {}).unwrap();
    let b = fit(&srg, &trajectories, &options(5), |_| {}).unwrap();
    assert_eq!(a.model.object_embeddings, b.model.object_embeddings);
    let mut other_seed = options(5);
    other_seed.params.seed = 99;
    let c = fit(&srg, &trajectories, &other_seed, |_| {}).unwrap();
    assert_ne!(a.model.object_embeddings, c.model.object_embeddings);
}

#[test]
fn bad_training_inputs_are_refused() {
    let (srg, trajectories) = data();
    let mut zero = options(0);
    assert!(fit(&srg, &trajectories, &zero, |_| {}).unwrap_err().to_string().contains("epochs"));
    zero.params.epochs = 1;
    zero.params.learning_rate = f64::NAN;
    assert!(fit(&srg, &trajectories, &zero, |_| {}).unwrap_err().to_string().contains("learning_rate"));
    assert!(fit(&srg, &[], &options(1), |_| {}).unwrap_err().to_string().contains("no training pairs"));
}
