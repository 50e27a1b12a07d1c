//! Algorithm 1 and ranking on hand-made detections, against numbers worked out by hand.

mod common;
use common::*;
use srgnav::decision::{
    Detection, EstimatorError, EstimatorParams, IgnoreReason, Ranker, RegionClass, RegionEstimator, Smoothing, VisibleRegion,
};
use srgnav::srg::Srg;
use std::collections::HashMap;

fn detection(label: &str, x: f64) -> Detection {
    Detection { label: label.into(), position: [x, 0.0, 0.0], confidence: None }
}

/// SRG from scenes A and B; k = 1 within 2 m; additive smoothing α = 0.5, so
/// p(o | R) = (c + 0.5) / (n + 1):
///   bedroom (n=3): bed 2.5/4, chair 2.5/4, picture 1.5/4, counter 0.5/4, sink 0.5/4
///   hallway (n=1): picture 1.5/2, others 0.5/2
///   kitchen (n=2): sink 1.5/3, counter 2.5/3, others 0.5/3
fn hand_estimator(k: usize, confidence_weighting: bool) -> RegionEstimator {
    let srg = Srg::from_scenes(&[scene_a(), scene_b()]);
    let params = EstimatorParams { k, max_distance: 2.0, smoothing: Smoothing::Additive(0.5), confidence_weighting };
    RegionEstimator::new(&srg, params).unwrap()
}

fn frame() -> Vec<Detection> {
    vec![detection("bed", 0.0), detection("chair", 1.0), detection("sink", 10.0), detection("counter", 10.5), detection("picture", 30.0)]
}

fn probability(estimator: &RegionEstimator, distribution: &[f64], label: &str) -> f64 {
    distribution[estimator.region_labels().iter().position(|l| l == label).unwrap()]
}

#[test]
fn each_object_and_its_nearest_neighbour_vote_by_product_of_likelihoods() {
    let estimator = hand_estimator(1, false);
    assert_eq!(estimator.region_labels(), ["bedroom", "hallway", "kitchen"]);
    let estimate = estimator.estimate(&frame());
    assert_eq!(estimate.objects.len(), 5);
    assert!(estimate.ignored.is_empty());

    // bed + chair: bedroom 0.625², hallway 0.25², kitchen (1/6)²
    let bed = &estimate.objects[0];
    assert_eq!(bed.evidence, vec![0, 1]);
    let (b, h, k) = (0.625f64.powi(2), 0.25f64.powi(2), (1.0f64 / 6.0).powi(2));
    assert!((probability(&estimator, &bed.distribution, "bedroom") - b / (b + h + k)).abs() < 1e-9);
    assert!((probability(&estimator, &bed.distribution, "kitchen") - k / (b + h + k)).abs() < 1e-9);
    assert_eq!(bed.region.label(estimator.region_labels()), "bedroom");

    // sink + counter: bedroom 0.125², hallway 0.25², kitchen 0.5 · 2.5/3
    let sink = &estimate.objects[2];
    assert_eq!(sink.evidence, vec![2, 3]);
    let (b, h, k) = (0.125f64.powi(2), 0.25f64.powi(2), 0.5 * 2.5 / 3.0);
    assert!((probability(&estimator, &sink.distribution, "kitchen") - k / (b + h + k)).abs() < 1e-9);
    assert_eq!(sink.region.label(estimator.region_labels()), "kitchen");

    // the picture has no neighbour within 2 m: bedroom 0.375, hallway 0.75, kitchen 1/6
    let picture = &estimate.objects[4];
    assert_eq!(picture.evidence, vec![4]);
    let (b, h, k) = (0.375, 0.75, 1.0 / 6.0);
    assert!((probability(&estimator, &picture.distribution, "hallway") - h / (b + h + k)).abs() < 1e-9);

    for o in &estimate.objects {
        assert!((o.distribution.iter().sum::<f64>() - 1.0).abs() < 1e-9);
    }
}

#[test]
fn objects_sharing_a_label_form_one_visible_region_with_its_centroid() {
    let estimator = hand_estimator(1, false);
    let estimate = estimator.estimate(&frame());
    let regions: Vec<(&str, &[usize], [f64; 3])> =
        estimate.regions.iter().map(|r| (r.region.label(estimator.region_labels()), r.members.as_slice(), r.centroid)).collect();
    assert_eq!(
        regions,
        vec![
            ("bedroom", &[0usize, 1][..], [0.5, 0.0, 0.0]),
            ("hallway", &[4][..], [30.0, 0.0, 0.0]),
            ("kitchen", &[2, 3][..], [10.25, 0.0, 0.0]),
        ]
    );
}

#[test]
fn k_limits_the_evidence_to_the_nearest_objects_within_the_distance() {
    let estimator = hand_estimator(4, false);
    let mut detections = frame();
    detections.push(detection("bed", 1.5));
    let estimate = estimator.estimate(&detections);
    // bed at 0: neighbours within 2 m are the chair (1 m) and the second bed (1.5 m)
    assert_eq!(estimate.objects[0].evidence, vec![0, 1, 5]);
    // the sink at 10 sees only the counter
    assert_eq!(estimate.objects[2].evidence, vec![2, 3]);
}

#[test]
fn unusable_detections_are_reported_not_used() {
    let estimator = hand_estimator(4, false);
    let mut detections = frame();
    detections.push(detection("spaceship", 0.5));
    detections.push(Detection { label: "bed".into(), position: [f64::NAN, 0.0, 0.0], confidence: None });
    detections.push(Detection { label: "bed".into(), position: [0.2, 0.0, 0.0], confidence: Some(1.5) });
    let estimate = estimator.estimate(&detections);
    assert_eq!(
        estimate.ignored,
        vec![(5, IgnoreReason::UnknownLabel), (6, IgnoreReason::NonFinitePosition), (7, IgnoreReason::InvalidConfidence)]
    );
    assert_eq!(estimate.objects.len(), 5);
    assert!(estimate.objects.iter().all(|o| o.evidence.iter().all(|&e| e < 5)));
    assert_eq!(estimator.estimate(&[]).objects.len(), 0);
}

#[test]
fn confidence_weighting_scales_each_detections_vote() {
    let estimator = hand_estimator(1, true);
    // a picture seen with no confidence next to a sure sink: the sink decides alone
    let detections = vec![
        Detection { label: "sink".into(), position: [0.0, 0.0, 0.0], confidence: Some(1.0) },
        Detection { label: "picture".into(), position: [1.0, 0.0, 0.0], confidence: Some(0.0) },
    ];
    let weighted = estimator.estimate(&detections);
    let alone = estimator.estimate(&detections[..1]);
    assert_eq!(weighted.objects[1].distribution, alone.objects[0].distribution);
    let unweighted = hand_estimator(1, false).estimate(&detections);
    assert_ne!(unweighted.objects[1].distribution, weighted.objects[1].distribution);
}

#[test]
fn thousands_of_detections_at_one_point_are_handled() {
    let estimator = hand_estimator(4, false);
    let detections = vec![detection("chair", 3.0); 5000];
    let estimate = estimator.estimate(&detections);
    assert_eq!(estimate.objects.len(), 5000);
    assert!(estimate.objects.iter().all(|o| o.evidence.len() == 5));
    assert_eq!(estimate.regions.len(), 1);
}

#[test]
fn background_smoothing_gives_a_rarely_seen_region_less_of_mixed_evidence() {
    // A garage seen once, empty. Additive: p(bed | garage) = 0.5 / 2 = 0.25 for every object.
    // Background: (0 + 1 · b) / (1 + 1), b = share of the 7 regions holding the object
    // (bed 2/7, sink 1/7), so the garage is shrunk towards the average region.
    let mut srg = Srg::from_scenes(&[scene_a(), scene_b()]);
    srg.add_scene(&scene("c", &["garage"], &[]));
    let detections = [detection("bed", 0.0), detection("sink", 0.5)];
    let garage_share = |smoothing| {
        let params = EstimatorParams { k: 1, max_distance: 2.0, smoothing, confidence_weighting: false };
        let estimator = RegionEstimator::new(&srg, params).unwrap();
        probability(&estimator, &estimator.estimate(&detections).objects[0].distribution, "garage")
    };
    let additive = garage_share(Smoothing::Additive(0.5));
    let background = garage_share(Smoothing::Background(1.0));
    // additive: bedroom 0.625 · 0.125, hallway 0.25², kitchen 1/6 · 0.5, garage 0.25²
    let add = [0.625 * 0.125, 0.0625, 0.5 / 6.0, 0.0625];
    assert!((additive - add[3] / add.iter().sum::<f64>()).abs() < 1e-9, "{additive}");
    // background: bedroom (2 + 2/7)/4 · (1/7)/4, hallway and garage (2/7)/2 · (1/7)/2,
    // kitchen (2/7)/3 · (1 + 1/7)/3
    let (bed, sink) = (2.0 / 7.0, 1.0 / 7.0);
    let bg = [(2.0 + bed) / 4.0 * sink / 4.0, bed / 2.0 * sink / 2.0, bed / 3.0 * (1.0 + sink) / 3.0, bed / 2.0 * sink / 2.0];
    assert!((background - bg[3] / bg.iter().sum::<f64>()).abs() < 1e-9, "{background}");
    assert!(background < additive);
    assert_eq!(EstimatorParams::default().smoothing, Smoothing::Background(1.0));
}

#[test]
fn bad_parameters_are_refused_with_their_name() {
    let srg = Srg::from_scenes(&[scene_a()]);
    let error = RegionEstimator::new(&srg, EstimatorParams { max_distance: f64::NAN, ..Default::default() }).unwrap_err();
    assert!(matches!(&error, EstimatorError::Params(e) if e.name == "max_distance"), "{error}");
    let error = RegionEstimator::new(&srg, EstimatorParams { smoothing: Smoothing::Additive(0.0), ..Default::default() }).unwrap_err();
    assert!(matches!(&error, EstimatorError::Params(e) if e.name == "smoothing.strength"), "{error}");
    assert_eq!(RegionEstimator::new(&Srg::default(), EstimatorParams::default()).unwrap_err(), EstimatorError::NoRegionClasses);
}

#[test]
fn ranking_orders_visible_regions_by_cosine_with_the_target() {
    // two region classes; the target's embedding is closer to the second
    let ranker = Ranker::new(vec![vec![1.0, 0.0], vec![0.6, 0.8]], HashMap::from([("sink".to_string(), vec![0.0, 2.0])]));
    let scores = ranker.target_scores("sink").unwrap();
    assert!((scores[0] - 0.0).abs() < 1e-6 && (scores[1] - 0.8).abs() < 1e-6);
    let visible = |region| VisibleRegion { region, members: vec![], centroid: [0.0; 3], confidence: 1.0 };
    let ranked = ranker.rank(&scores, &[visible(RegionClass(0)), visible(RegionClass(1))]);
    assert_eq!(ranked.iter().map(|r| r.visible).collect::<Vec<_>>(), vec![1, 0]);
    assert!(ranker.target_scores("spaceship").is_none());
}

/// A neighbour distance whose square would overflow, or a k beyond any frame, is refused and
/// named, rather than making each search walk a plane of cells or reserve k entries.
#[test]
fn distances_and_k_beyond_any_building_are_refused() {
    let srg = Srg::from_scenes(&[scene_a()]);
    let refused = |params: EstimatorParams| RegionEstimator::new(&srg, params).unwrap_err().to_string();
    let far = refused(EstimatorParams { max_distance: 1e200, ..EstimatorParams::default() });
    assert!(far.contains("max_distance") && far.contains("at most"), "{far}");
    let many = refused(EstimatorParams { k: 1_000_000, ..EstimatorParams::default() });
    assert!(many.starts_with("k") || many.contains(" k "), "{many}");
    assert!(RegionEstimator::new(&srg, EstimatorParams { max_distance: 1e6, k: 1000, ..EstimatorParams::default() }).is_ok());
    let rooms = srgnav::decision::RoomParams { link_distance: 1e200, ..Default::default() };
    let wide = srgnav::decision::RoomEstimator::new(&srg, rooms).unwrap_err().to_string();
    assert!(wide.contains("link_distance"), "{wide}");
}
