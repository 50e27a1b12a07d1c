//! The model file: round trip, and clear refusals of damaged or mismatched files.

mod common;
use srgnav::decision::{Ranker, RegionEstimator};
use srgnav::model::{InputDigest, Model, ModelErrorKind, TrainingMetadata};
use srgnav::srg::Srg;
use srgnav::training::{EpochRecord, GcnParams};

fn model() -> Model {
    let mut srg = Srg::from_scenes(&[common::scene_a(), common::scene_b()]);
    srg.add_trajectories(&common::hand_trajectories());
    let (regions, objects) = (srg.region_labels(), srg.object_labels());
    let row = |i: usize| (0..4).map(|j| ((i * 7 + j * 3) % 11) as f32 / 11.0 - 0.4).collect::<Vec<f32>>();
    let record = |epoch| EpochRecord { epoch, loss: 0.5, held_out_positive: Some(0.25), held_out_negative: None };
    Model {
        region_embeddings: (0..regions.len()).map(row).collect(),
        object_embeddings: (0..objects.len()).map(|i| row(i + 10)).collect(),
        region_labels: regions,
        object_labels: objects,
        srg,
        embedding_dim: 4,
        training: TrainingMetadata {
            created_by: "test".into(),
            inputs: vec![InputDigest { role: "srg".into(), path: "x".into(), sha256: "00".into() }],
            parameters: GcnParams::default(),
            trajectories: 4,
            training_pairs: 3,
            held_out_pairs: 0,
            first_epoch: record(0),
            last_epoch: record(3),
        },
        choice: None,
        baselines: Default::default(),
        verification_fit: None,
    }
}

fn saved(model: &Model) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("model.json");
    model.save(&path).unwrap();
    (dir, path)
}

#[test]
fn round_trip_is_exact() {
    let original = model();
    let (_dir, path) = saved(&original);
    let loaded = Model::load(&path).unwrap();
    assert_eq!(loaded, original);
    assert_eq!(loaded.object_embedding("sink"), original.object_embedding("sink"));
}

#[test]
fn a_changed_number_fails_the_checksum() {
    let (_dir, path) = saved(&model());
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text.find("\"region_embeddings\":[[").unwrap();
    let at = start + text[start..].find(|c: char| c.is_ascii_digit() && c != '0').unwrap();
    let mut damaged = text.clone();
    damaged.replace_range(at..at + 1, if &text[at..at + 1] == "1" { "2" } else { "1" });
    std::fs::write(&path, damaged).unwrap();
    let error = Model::load(&path).unwrap_err();
    assert_eq!(error.kind(), ModelErrorKind::Checksum, "{error}");
    assert!(error.to_string().contains("model.json"));
}

#[test]
fn truncated_other_and_future_files_are_refused_by_kind() {
    let (_dir, path) = saved(&model());
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, &text[..text.len() / 2]).unwrap();
    assert_eq!(Model::load(&path).unwrap_err().kind(), ModelErrorKind::Syntax);
    std::fs::write(&path, text.replacen("\"version\":1", "\"version\":9", 1)).unwrap();
    let error = Model::load(&path).unwrap_err();
    assert_eq!(error.kind(), ModelErrorKind::Format);
    assert!(error.to_string().contains("version"), "{error}");
    std::fs::write(&path, r#"{"format": "srgnav-scene", "version": 1}"#).unwrap();
    assert_eq!(Model::load(&path).unwrap_err().kind(), ModelErrorKind::Format);
    assert_eq!(Model::load(&path.with_file_name("absent.json")).unwrap_err().kind(), ModelErrorKind::Io);
}

#[test]
fn labels_and_embeddings_must_agree() {
    let mut short = model();
    short.object_embeddings[1].pop();
    let (_dir, path) = saved(&short);
    let error = Model::load(&path).unwrap_err();
    assert_eq!(error.kind(), ModelErrorKind::Inconsistent);
    assert!(error.to_string().contains("3-d embedding, expected 4"), "{error}");

    let mut renamed = model();
    renamed.object_labels[0] = "spaceship".into();
    let (_dir, path) = saved(&renamed);
    assert_eq!(Model::load(&path).unwrap_err().kind(), ModelErrorKind::Inconsistent);
}

#[test]
fn the_model_drives_estimation_and_ranking_without_training_code() {
    let model = model();
    let estimator = RegionEstimator::new(&model.srg, Default::default()).unwrap();
    let ranker = Ranker::from_model(&model, estimator.region_labels());
    let scores = ranker.target_scores("sink").unwrap();
    assert_eq!(scores.len(), estimator.region_labels().len());
    let expected = srgnav::training::cosine(model.region_embedding("kitchen").unwrap(), model.object_embedding("sink").unwrap());
    let kitchen = estimator.region_labels().iter().position(|l| l == "kitchen").unwrap();
    assert!((scores[kitchen] - expected).abs() < 1e-6);
}

#[test]
fn a_choice_and_a_temperature_that_make_no_sense_are_refused() {
    use srgnav::model::{ChoiceFit, ChoiceParams};
    let mut m = model();
    m.check().unwrap();
    m.training.parameters.temperature = f64::NAN;
    assert!(m.check().unwrap_err().to_string().contains("temperature"));
    let mut m = model();
    m.choice = Some(ChoiceFit {
        params: ChoiceParams { sharpness: 2.0, standoff: -1.0, ..ChoiceParams::default() },
        scenes: 1,
        episodes: 1,
        spl: 0.5,
        candidates: 1,
    });
    assert!(m.check().unwrap_err().to_string().contains("standoff"));
    // a tuned model round-trips, and an untuned one writes no `choice` member
    let mut tuned = model();
    tuned.choice = Some(ChoiceFit {
        params: ChoiceParams { sharpness: 8.0, standoff: 2.0, ..ChoiceParams::default() },
        scenes: 40,
        episodes: 800,
        spl: 0.74,
        candidates: 27,
    });
    let (_dir, path) = saved(&tuned);
    assert_eq!(Model::load(&path).unwrap(), tuned);
    let (_dir, path) = saved(&model());
    assert!(!std::fs::read_to_string(&path).unwrap().contains("\"choice\""));
}

#[test]
fn a_verification_fit_round_trips_and_one_that_makes_no_sense_is_refused() {
    use srgnav::model::{Verification, VerificationFit};
    let fit = |params| VerificationFit {
        params,
        candidates: 24,
        scenes: 40,
        episodes: 800,
        detector: "typical".into(),
        spl: 0.6,
        false_stops: 0.01,
    };
    let mut fitted = model();
    assert_eq!(fitted.verification(), Verification::default(), "without a fit, the defaults");
    let three = Verification { min_sightings: 3, ..Verification::default() };
    fitted.verification_fit = Some(fit(three.clone()));
    let (_dir, path) = saved(&fitted);
    let loaded = Model::load(&path).unwrap();
    assert_eq!((&loaded, loaded.verification()), (&fitted, three));
    fitted.verification_fit = Some(fit(Verification { close_look_decisions: 0, ..Verification::default() }));
    let problem = fitted.check().unwrap_err().to_string();
    assert!(problem.contains("verification.close_look_decisions"), "{problem}");
    let (_dir, path) = saved(&model());
    assert!(!std::fs::read_to_string(&path).unwrap().contains("\"verification\""), "an unfitted model writes none");
}

#[test]
fn the_chooser_reads_the_gain_source_the_tuning_chose() {
    use srgnav::model::{ChoiceFit, ChoiceParams, GainSource};
    use srgnav::navigator::{Context, UtilityChooser};
    let mut m = model();
    let labels = m.region_labels.clone();
    let chooser = |m: &Model, gain: GainSource, target: &str| {
        let mut m = m.clone();
        let params = ChoiceParams { gain, sharpness: 1.0, standoff: 1.0 };
        m.choice = Some(ChoiceFit { params, scenes: 1, episodes: 1, spl: 0.5, candidates: 1 });
        UtilityChooser::from_model(&m, &labels, target, false)
    };
    // a room surely of a class that holds the target: includes gives that class's includes
    // weight, the GCN its sigmoid(temperature * cosine) with the target
    let (class, target) = (0..labels.len())
        .flat_map(|r| m.object_labels.iter().map(move |o| (r, o.clone())))
        .find(|(r, o)| m.srg.includes_weight(&labels[*r], o) > 0.0)
        .expect("some class holds some object");
    let mut sure = vec![0.0; labels.len()];
    sure[class] = 1.0;
    let room = Context { rooms: Some(&sure), classes: &[] };
    let weight = m.srg.includes_weight(&labels[class], &target);
    assert_eq!(chooser(&m, GainSource::Includes, &target).gain(room), weight);
    let cosine = Ranker::from_model(&m, &labels).target_scores(&target).unwrap()[class];
    let gcn = 1.0 / (1.0 + (-m.training.parameters.temperature * cosine).exp());
    assert!((chooser(&m, GainSource::Gcn, &target).gain(room) - gcn).abs() < 1e-9);
    assert!((gcn - weight).abs() > 1e-6, "the two sources differ here, so each is told apart");
    // co-occurrence reads the classes seen, not the room: of two regions, one holds the target
    // and a partner; seeing the partner, (1 + 1 * 0.5) / (1 + 1) over a base rate of 0.5
    let partner = m.object_labels[1].clone();
    m.srg.co_occurrence = Default::default();
    m.srg.co_occurrence.add_region([target.as_str(), partner.as_str()]);
    m.srg.co_occurrence.add_region(["nothing"]);
    let co = chooser(&m, GainSource::CoOccurrence, &target);
    let seen = [partner.clone()];
    assert_eq!(co.gain(Context { rooms: Some(&sure), classes: &[] }), 0.5, "the base rate, whatever the room");
    assert_eq!(co.gain(Context { rooms: None, classes: &seen }), 0.75);
}
