//! SRG edge weights on hand-made scenes, against numbers worked out by hand.

mod common;
use common::*;
use srgnav::srg::{EdgeKind, Srg};
use srgnav::training::{NodeSet, normalized_adjacency};

fn hand_srg() -> Srg {
    let mut srg = Srg::from_scenes(&[scene_a(), scene_b()]);
    srg.add_trajectories(&hand_trajectories());
    srg
}

#[test]
fn includes_weight_is_share_of_regions_holding_the_object() {
    let srg = hand_srg();
    // kitchens: A (2 sinks, counter), B (counter)
    assert!(close(srg.includes_weight("kitchen", "sink"), 1.0 / 2.0), "one of two kitchens has sinks");
    assert!(close(srg.includes_weight("kitchen", "counter"), 2.0 / 2.0));
    // bedrooms: A (bed, chair), B1 (bed), B2 (chair, picture)
    assert!(close(srg.includes_weight("bedroom", "bed"), 2.0 / 3.0));
    assert!(close(srg.includes_weight("bedroom", "chair"), 2.0 / 3.0));
    assert!(close(srg.includes_weight("bedroom", "picture"), 1.0 / 3.0));
    assert!(close(srg.includes_weight("hallway", "picture"), 1.0));
    assert_eq!(srg.includes_weight("hallway", "sink"), 0.0);
    assert_eq!(srg.includes_weight("garage", "sink"), 0.0, "an unseen region has no edges");
    // raw counts are kept: two sink instances in one kitchen
    assert_eq!(srg.object_instances["kitchen"]["sink"], 2);
    assert_eq!(srg.regions_containing["kitchen"]["sink"], 1);
    assert_eq!(srg.region_instances["bedroom"], 3);
}

#[test]
fn adjacent_weight_is_paths_together_over_rarer_frequency() {
    let srg = hand_srg();
    // freq: bedroom on t1, t2 = 2; hallway on t1, t2, t4 = 3; kitchen on t1, t3, t4 = 3
    assert_eq!(srg.path_frequency["bedroom"], 2);
    assert_eq!(srg.path_frequency["hallway"], 3);
    assert_eq!(srg.path_frequency["kitchen"], 3);
    // bedroom next to hallway on t1 and t2 (t2 twice, counted once per path)
    assert!(close(srg.adjacent_weight("bedroom", "hallway"), 2.0 / 2.0));
    assert!(close(srg.adjacent_weight("hallway", "bedroom"), 2.0 / 2.0), "symmetric");
    // hallway next to kitchen on t1 and t4
    assert!(close(srg.adjacent_weight("kitchen", "hallway"), 2.0 / 3.0));
    assert_eq!(srg.adjacent_weight("bedroom", "kitchen"), 0.0, "never consecutive");
    assert_eq!(srg.paths, 4);
}

#[test]
fn edges_list_every_nonzero_weight_once() {
    let edges = hand_srg().edges();
    let includes = edges.iter().filter(|e| e.kind == EdgeKind::Includes).count();
    let adjacent = edges.iter().filter(|e| e.kind == EdgeKind::Adjacent).count();
    // kitchen: sink, counter; bedroom: bed, chair, picture; hallway: picture
    assert_eq!(includes, 6);
    assert_eq!(adjacent, 2);
    assert!(edges.iter().all(|e| e.weight > 0.0 && e.weight <= 1.0));
}

#[test]
fn merging_counts_equals_learning_from_all_scenes() {
    let mut merged = Srg::from_scenes(&[scene_a()]);
    merged.add_trajectories(&hand_trajectories()[..2]);
    let mut other = Srg::from_scenes(&[scene_b()]);
    other.add_trajectories(&hand_trajectories()[2..]);
    merged.merge(&other);
    assert_eq!(merged, hand_srg());
}

#[test]
fn srg_file_round_trips_and_rejects_other_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("srg.json");
    hand_srg().save(&path).unwrap();
    assert_eq!(Srg::load(&path).unwrap(), hand_srg());
    std::fs::write(&path, r#"{"format": "srgnav-scene", "version": 1}"#).unwrap();
    let error = Srg::load(&path).unwrap_err().to_string();
    assert!(error.contains("srg.json") && error.contains("format"), "{error}");
}

#[test]
fn adjacency_prunes_light_edges_and_normalises_symmetrically() {
    let srg = hand_srg();
    let nodes = NodeSet::from_srg(&srg);
    let n = nodes.len();
    let a = normalized_adjacency(&srg, &nodes, 0.5);
    let at = |i: usize, j: usize| a[i * n + j] as f64;
    let (kitchen, sink) = (nodes.region("kitchen").unwrap().index(), nodes.object("sink").unwrap().index());
    let (bedroom, picture) = (nodes.region("bedroom").unwrap().index(), nodes.object("picture").unwrap().index());
    let counter = nodes.object("counter").unwrap().index();
    assert_eq!(at(kitchen, sink), 0.0, "weight 0.5 is pruned (<= 0.5)");
    assert_eq!(at(bedroom, picture), 0.0, "weight 1/3 is pruned");
    // kitchen keeps counter (1.0) and hallway (2/3): degree 1 + 1 + 2/3; counter: 1 + 1
    let expected = 1.0 / ((1.0 + 1.0 + 2.0 / 3.0_f64).sqrt() * 2.0_f64.sqrt());
    assert!((at(kitchen, counter) - expected).abs() < 1e-6);
    for i in 0..n {
        for j in 0..n {
            assert!((at(i, j) - at(j, i)).abs() < 1e-6);
        }
    }
    assert!(at(sink, sink) > 0.0, "self-loops keep isolated nodes");
}

#[test]
fn counts_no_scenes_could_give_are_refused_naming_the_place() {
    let mut srg = Srg::from_scenes(&[common::scene_a(), common::scene_b()]);
    srg.add_trajectories(&common::hand_trajectories());
    srg.check().unwrap();
    // more kitchens holding a sink than kitchens
    let mut more = srg.clone();
    more.regions_containing.get_mut("kitchen").unwrap().insert("sink".into(), 9);
    let (place, problem) = more.check().unwrap_err();
    assert_eq!(place, "regions_containing.kitchen.sink");
    assert!(problem.contains("only 2 `kitchen` regions"), "{problem}");
    // a file with such counts is refused on load, naming the place
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("srg.json");
    more.save(&path).unwrap();
    let error = Srg::load(&path).unwrap_err().to_string();
    assert!(error.contains("srg.json") && error.contains("regions_containing.kitchen.sink"), "{error}");
    // two classes together on more paths than either is passed on
    let mut together = srg.clone();
    let (a, partners) = together.path_adjacency.iter_mut().next().expect("the hand paths have neighbours");
    let a = a.clone();
    let (b, count) = partners.iter_mut().next().unwrap();
    *count = 1_000;
    let b = b.clone();
    assert_eq!(together.check().unwrap_err().0, format!("path_adjacency.{a}.{b}"));
}
