//! Estimates kept up to date from a memory's changes are bit-equal to estimating the whole
//! memory again, over random sequences of frames: objects added, fused (and so moved), seen
//! with new confidences, forgotten by a full memory, at one point together, of unknown classes.

use proptest::prelude::*;
use srgnav::decision::{Detection, EstimatorParams, ObjectId, RegionEstimator, RoomEstimator, RoomParams};
use srgnav::navigator::{EstimationScope, Navigator, NavigatorParams, NearestChooser, ObjectMemory, Observation, RegionLabeler};
use srgnav::scene::generator::{HousePriors, LayoutKind, generate_corpus};
use srgnav::srg::Srg;
use std::collections::HashMap;
use std::sync::LazyLock;

static SRG: LazyLock<Srg> =
    LazyLock::new(|| Srg::from_scenes(&generate_corpus(&HousePriors::builtin(), 5, 6, (6, 10), LayoutKind::Home).unwrap()));

/// Six classes the SRG knows and one it does not.
fn labels() -> Vec<String> {
    let mut labels: Vec<String> = SRG.object_labels().into_iter().take(6).collect();
    labels.push("spaceship".into());
    labels
}

/// One detection: class, lattice point (x, y, z), jitter and confidence, each an index.
type Seen = (usize, u8, u8, u8, u8, u8);

fn detection(&(label, x, y, z, jitter, confidence): &Seen, labels: &[String], spread: f64) -> Detection {
    // jitters below, at and above the half-metre merge distance, and none: exact coincidences
    let jitter = [0.0, 0.1, 0.26, 0.5][jitter as usize % 4];
    Detection {
        label: labels[label % labels.len()].clone(),
        position: [f64::from(x) * spread + jitter, f64::from(y) * spread - jitter, f64::from(z % 3) * 0.5],
        confidence: [None, Some(0.3), Some(0.9), Some(1.5)][confidence as usize % 4],
    }
}

fn frames() -> impl Strategy<Value = Vec<Vec<Seen>>> {
    let seen = (0..7usize, 0..12u8, 0..12u8, 0..3u8, 0..4u8, 0..4u8);
    prop::collection::vec(prop::collection::vec(seen, 0..12), 1..25)
}

/// A memory's merge distance (a wide one moves objects further as it fuses detections) and
/// capacity (a small one forgets often).
fn memories() -> impl Strategy<Value = (f64, usize)> {
    // 60 and 200 hold more than the 32 objects above which a from-scratch search uses a grid
    (prop::sample::select(vec![0.5, 1.5]), prop::sample::select(vec![4usize, 15, 60, 200, 200]))
}

/// Feeds the frames to a memory and a live labeler, and after each compares every remembered
/// object's live distribution with the labeler's over the whole memory.
fn check(labeler: &dyn RegionLabeler, frames: &[Vec<Seen>], memory: (f64, usize), spread: f64) -> Result<(), TestCaseError> {
    let labels = labels();
    let mut memory = ObjectMemory::new(memory.0, memory.1);
    let mut live = labeler.live().expect("a live labeler");
    let mut kept: HashMap<ObjectId, Option<Vec<f64>>> = HashMap::new();
    for (f, frame) in frames.iter().enumerate() {
        for seen in frame {
            memory.add(&detection(seen, &labels, spread));
        }
        for (id, p) in live.apply(&memory.take_changes()) {
            kept.insert(id, p);
        }
        let scratch = labeler.distributions(&memory.as_detections());
        for (o, expected) in memory.objects().iter().zip(scratch) {
            let got = kept.get(&o.id).cloned().flatten();
            prop_assert_eq!(got, expected, "frame {}, object {:?} ({} at {:?})", f, o.id, o.label, o.position);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 160, ..ProptestConfig::default() })]

    #[test]
    fn live_algorithm_1_equals_estimating_from_scratch(
        frames in frames(),
        k in prop::sample::select(vec![0usize, 1, 4, 7]),
        max_distance in prop::sample::select(vec![0.0, 0.4, 1.5, 10.0, 40.0]),
        confidence_weighting in any::<bool>(),
        memory in memories(),
        spread in prop::sample::select(vec![0.0, 0.3, 1.0, 1.0, 2.5]),
    ) {
        let params = EstimatorParams { k, max_distance, confidence_weighting, ..EstimatorParams::default() };
        check(&RegionEstimator::new(&SRG, params).unwrap(), &frames, memory, spread)?;
    }

    #[test]
    fn live_rooms_equal_forming_them_from_scratch(
        frames in frames(),
        link_distance in prop::sample::select(vec![0.3, 1.0, 2.5]),
        memory in memories(),
        spread in prop::sample::select(vec![0.0, 0.3, 1.0, 1.0, 2.5]),
    ) {
        let params = RoomParams { link_distance, ..RoomParams::default() };
        check(&RoomEstimator::new(&SRG, params).unwrap(), &frames, memory, spread)?;
    }
}

/// The navigator's region beliefs (kept live by default) are those of labelling its whole
/// memory at every decision, through a full memory.
#[test]
fn the_navigators_beliefs_are_those_of_its_whole_memory() {
    let labels = labels();
    let estimator = RegionEstimator::new(&SRG, EstimatorParams::default()).unwrap();
    let params = NavigatorParams { memory_capacity: 30, ..NavigatorParams::default() };
    assert_eq!(params.estimation_scope, EstimationScope::Memory);
    let mut navigator = Navigator::new("toilet", Box::new(estimator.clone()), Box::new(NearestChooser), params).unwrap();
    let mut forgotten = false;
    for step in 0..60u32 {
        let frame: Vec<Detection> = (0..8u8)
            .map(|i| {
                let n = step as u8 * 3 + i;
                detection(&(usize::from(n % 6), n % 17, (n / 3) % 13, n % 3, n % 4, n % 3), &labels, 0.7)
            })
            .collect();
        navigator.decide(&Observation { position: [0.0; 3], detections: &frame, steps: step, seconds: f64::from(step), map: None });
        let memory = navigator.memory();
        forgotten |= memory.objects().first().is_some_and(|o| o.id != ObjectId(0));
        let scratch = estimator.distributions(&memory.as_detections());
        for (o, p) in memory.objects().iter().zip(scratch) {
            let expected: Vec<f64> = p.map(|p| p.iter().map(|q| q.max(1e-9).ln()).collect()).unwrap_or_default();
            assert_eq!(o.region_belief, expected, "step {step}, object {:?}", o.id);
        }
    }
    assert!(forgotten, "the memory filled and forgot");
}

/// Past 1,024 objects a from-scratch estimate searches a k-d tree instead of a grid; the live
/// estimate still equals it, ties included: the objects lie on a lattice, two classes at each
/// place, sightings fused (and so moved), and a full memory forgetting while above 1,024.
#[test]
fn the_live_estimate_equals_the_tree_search_of_a_large_memory() {
    let labels = labels();
    for labeler in [
        Box::new(RegionEstimator::new(&SRG, EstimatorParams::default()).unwrap()) as Box<dyn RegionLabeler>,
        Box::new(RoomEstimator::new(&SRG, RoomParams::default()).unwrap()),
    ] {
        let mut memory = ObjectMemory::new(0.3, 1100);
        let mut live = labeler.live().unwrap();
        let mut kept: HashMap<ObjectId, Option<Vec<f64>>> = HashMap::new();
        let mut largest = 0;
        for frame in 0..16u32 {
            // 70 new objects, two classes at each place, and 30 of the last frame's seen again 10 cm off
            let new = (0..70u32).map(|i| (frame * 70 + i, 0.0));
            let again = (0..30u32).filter(|_| frame > 0).map(|i| ((frame - 1) * 70 + i, 0.1));
            for (n, jitter) in new.chain(again) {
                let label = labels[(n % 2) as usize].clone();
                let position = [f64::from(n / 2 % 40) * 0.5 + jitter, f64::from(n / 80) * 0.5, 0.0];
                memory.add(&Detection { label, position, confidence: None });
            }
            kept.extend(live.apply(&memory.take_changes()));
            largest = largest.max(memory.objects().len());
            let scratch = labeler.distributions(&memory.as_detections());
            for (o, expected) in memory.objects().iter().zip(scratch) {
                assert_eq!(kept[&o.id], expected, "frame {frame}, object {:?}", o.id);
            }
        }
        assert!(largest > 1024, "{largest} objects at most");
        assert!(memory.objects().len() < 16 * 70, "the memory forgot some of the 1,120 objects");
        assert!(memory.objects().iter().any(|o| o.sightings > 1), "sightings fused");
    }
}

/// Only objects a taking has told of are news when forgotten, so a log nobody takes stays
/// within the memory's capacity: after 10,000 objects through a memory of 50, one taking
/// tells of the 50 there, and the next of what happened since.
#[test]
fn a_change_log_nobody_takes_stays_within_the_capacity() {
    let mut memory = ObjectMemory::new(0.5, 50);
    let at = |i: u32| Detection { label: "chair".into(), position: [f64::from(i), 0.0, 0.0], confidence: None };
    (0..10_000).for_each(|i| {
        memory.add(&at(i));
    });
    let first = memory.take_changes();
    assert_eq!(first.len(), memory.objects().len());
    assert!(first.iter().all(|c| matches!(c, srgnav::decision::Change::Seen(..))));
    (10_000..10_010).for_each(|i| {
        memory.add(&at(i));
    });
    let next = memory.take_changes();
    let forgotten = next.iter().filter(|c| matches!(c, srgnav::decision::Change::Forgotten(_))).count();
    let seen = next.len() - forgotten;
    assert_eq!((seen, forgotten), (10, 10), "ten added, and ten of those told of forgotten to make room");
}
