//! Valid trajectories against brute force: every simple path on small graphs.

mod common;
use petgraph::algo::all_simple_paths;
use petgraph::graph::{NodeIndex, UnGraph};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use srgnav::scene::{NavGraph, Point, Scene, Waypoint, planar_distance};
use srgnav::trajectory::{TrajectoryOptions, read_jsonl, valid_trajectories, write_jsonl};

/// The shortest walk from `start` to any instance of `category` by trying every simple path:
/// its length and the region sequences of every walk that long (ties are possible).
/// As documented, a walk ends at a waypoint of the object's region, or any waypoint if it has none.
fn brute_force(scene: &Scene, start: usize, category: &str) -> Option<(f64, Vec<Vec<usize>>)> {
    let w = &scene.nav.waypoints;
    let mut graph = UnGraph::<(), f64>::new_undirected();
    for _ in w {
        graph.add_node(());
    }
    for &[a, b] in &scene.nav.edges {
        graph.add_edge(NodeIndex::new(a), NodeIndex::new(b), (w[a].position - w[b].position).norm());
    }
    let mut walks_found: Vec<(f64, Vec<usize>)> = Vec::new();
    for object in scene.instances_of(category) {
        let mut in_region: Vec<usize> = (0..w.len()).filter(|&i| w[i].region == object.region).collect();
        if in_region.is_empty() {
            in_region = (0..w.len()).collect();
        }
        for &end in &in_region {
            let leg = planar_distance(&w[end].position, &object.position);
            let mut walks: Vec<Vec<usize>> = if end == start {
                vec![vec![start]]
            } else {
                all_simple_paths::<Vec<_>, _, std::hash::RandomState>(&graph, NodeIndex::new(start), NodeIndex::new(end), 0, None)
                    .map(|p| p.into_iter().map(|n| n.index()).collect())
                    .collect()
            };
            for walk in walks.drain(..) {
                let length: f64 = walk.windows(2).map(|p| (w[p[0]].position - w[p[1]].position).norm()).sum::<f64>() + leg;
                let mut regions: Vec<usize> = walk.iter().map(|&i| w[i].region).chain([object.region]).collect();
                regions.dedup();
                walks_found.push((length, regions));
            }
        }
    }
    let shortest = walks_found.iter().map(|(d, _)| *d).min_by(f64::total_cmp)?;
    let tied = walks_found.into_iter().filter(|(d, _)| *d < shortest + 1e-9).map(|(_, r)| r).collect();
    Some((shortest, tied))
}

fn waypoint(name: &str, x: f64, y: f64, region: usize) -> Waypoint {
    Waypoint { name: name.into(), position: Point::new(x, y, 0.0), region }
}

/// hallway w0 w1, kitchen w2 w5, bedroom w3 w4; two routes into the kitchen.
fn hand_scene() -> Scene {
    let mut scene = common::scene("hand", &["hallway", "kitchen", "bedroom"], &[("sink", 1, 6.5), ("bed", 2, 4.5), ("sink", 1, 4.0)]);
    scene.objects[0].position = Point::new(6.5, 0.5, 0.5);
    scene.objects[1].position = Point::new(4.5, 2.5, 0.5);
    scene.objects[2].position = Point::new(4.0, -1.0, 0.5);
    scene.nav = NavGraph {
        waypoints: vec![
            waypoint("w0", 0.0, 0.0, 0),
            waypoint("w1", 2.0, 0.0, 0),
            waypoint("w2", 4.0, 0.0, 1),
            waypoint("w3", 2.0, 2.0, 2),
            waypoint("w4", 4.0, 2.0, 2),
            waypoint("w5", 6.0, 0.0, 1),
        ],
        edges: vec![[0, 1], [1, 2], [1, 3], [3, 4], [4, 2], [2, 5], [4, 5]],
        visible: vec![],
    };
    scene.validate().unwrap();
    scene
}

/// Up to 9 waypoints scattered over 3 regions with random edges (not always connected).
fn random_scene(seed: u64) -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let categories = ["sink", "bed", "chair"];
    let objects: Vec<(&str, usize, f64)> = (0..5).map(|_| (categories[rng.random_range(0..3)], rng.random_range(0..3), 0.0)).collect();
    let mut scene = common::scene("random", &["hallway", "kitchen", "bedroom"], &objects);
    for o in &mut scene.objects {
        o.position = Point::new(rng.random_range(0.0..10.0), rng.random_range(0.0..10.0), 0.5);
    }
    let n = rng.random_range(4..=9);
    scene.nav.waypoints = (0..n)
        .map(|i| waypoint(&format!("w{i}"), rng.random_range(0.0..10.0), rng.random_range(0.0..10.0), rng.random_range(0..3)))
        .collect();
    for a in 0..n {
        for b in a + 1..n {
            if rng.random_bool(0.35) {
                scene.nav.edges.push([a, b]);
            }
        }
    }
    scene
}

fn check_against_brute_force(scene: &Scene) -> usize {
    let options = TrajectoryOptions { starts_per_region: None, ..Default::default() };
    let trajectories = valid_trajectories(scene, &options);
    let mut expected = 0;
    for (start, w) in scene.nav.waypoints.iter().enumerate() {
        for category in scene.object_categories() {
            let found = trajectories.iter().find(|t| t.start_waypoint == w.name && t.target == category);
            match (brute_force(scene, start, category), found) {
                (None, None) => {}
                (Some((distance, regions)), Some(t)) => {
                    expected += 1;
                    assert!(
                        (t.geodesic_distance - distance).abs() < 1e-9,
                        "from {} to {category}: {} vs brute force {distance}",
                        w.name,
                        t.geodesic_distance
                    );
                    assert!(regions.contains(&t.region_ids), "from {} to {category}: {:?} not among {regions:?}", w.name, t.region_ids);
                    assert_eq!(t.regions.last(), Some(&scene.regions[scene.objects[t.target_object].region].label));
                    assert_eq!(scene.objects[t.target_object].category, category);
                }
                (brute, found) => panic!("from {} to {category}: brute force {brute:?}, found {found:?}", w.name),
            }
        }
    }
    assert_eq!(trajectories.len(), expected, "no trajectory beyond the reachable pairs");
    expected
}

#[test]
fn shortest_walks_match_brute_force_on_a_hand_made_graph() {
    let scene = hand_scene();
    assert_eq!(check_against_brute_force(&scene), 12);
    let t = valid_trajectories(&scene, &TrajectoryOptions { starts_per_region: None, ..Default::default() });
    let from_w0_to_sink = t.iter().find(|t| t.start_waypoint == "w0" && t.target == "sink").unwrap();
    // w0 -> w1 -> w2 (4 m) then 1 m to the sink at (4, -1): nearer than the one at (6.5, 0.5)
    assert_eq!(from_w0_to_sink.target_object, 2);
    assert!((from_w0_to_sink.geodesic_distance - 5.0).abs() < 1e-9);
    assert_eq!(from_w0_to_sink.regions, ["hallway", "kitchen"]);
    let from_w0_to_bed = t.iter().find(|t| t.start_waypoint == "w0" && t.target == "bed").unwrap();
    assert_eq!(from_w0_to_bed.regions, ["hallway", "bedroom"]);
}

#[test]
fn shortest_walks_match_brute_force_on_random_graphs() {
    let checked: usize = (0..40).map(|seed| check_against_brute_force(&random_scene(seed))).sum();
    assert!(checked > 100, "the random graphs should give many reachable pairs, got {checked}");
}

#[test]
fn starts_are_drawn_per_region_reproducibly_and_files_round_trip() {
    let scene = srgnav::scene::generator::generate_house(
        &srgnav::scene::generator::HousePriors::builtin(),
        3,
        (6, 8),
        srgnav::scene::generator::LayoutKind::Hub,
    )
    .unwrap();
    let options = TrajectoryOptions { starts_per_region: Some(2), seed: 9, ..Default::default() };
    let a = valid_trajectories(&scene, &options);
    assert_eq!(a, valid_trajectories(&scene, &options));
    let starts: std::collections::BTreeSet<&str> = a.iter().map(|t| t.start_waypoint.as_str()).collect();
    assert!(starts.len() <= 2 * scene.regions.len());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.jsonl");
    write_jsonl(&path, &a).unwrap();
    assert_eq!(read_jsonl(&path).unwrap(), a);
    std::fs::write(&path, "{\"scene\": 3}\n").unwrap();
    let error = read_jsonl(&path).unwrap_err().to_string();
    assert!(error.contains("t.jsonl") && error.contains("line 1"), "{error}");
}
