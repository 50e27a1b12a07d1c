//! The world file agrees with the in-process simulator's world it was made from, and the
//! commands around the mock world work and fail as a user would see.

mod common;
use srgnav::evaluation::{SimParams, World, WorldFile};
use srgnav::scene::generator::{generate_house, HousePriors};
use std::process::Command;

fn house() -> srgnav::scene::Scene {
    generate_house(&HousePriors::builtin(), 901, (6, 8)).unwrap()
}

#[test]
fn its_tables_are_the_simulators_geodesics_sight_and_distances_to_success() {
    let scene = house();
    let file: serde_json::Value = serde_json::from_str(&WorldFile::new(&scene, SimParams::default()).to_json()).unwrap();
    let world = World::new(&scene, SimParams::default());
    assert_eq!((file["format"].as_str(), file["version"].as_u64()), (Some("srgnav-world"), Some(2)));
    let n = scene.nav.waypoints.len();
    let number = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::INFINITY);
    for a in 0..n {
        let sight: Vec<usize> = file["visible_from"][a].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
        assert_eq!(sight, world.visible_from[a]);
        for b in 0..n {
            let d = number(&file["distance"][a][b]);
            assert!(common::close(d, number(&file["distance"][b][a])), "symmetric");
            // a next hop is an edge that starts a shortest walk
            if let Some(hop) = file["next_hop"][a][b].as_u64() {
                let edge = srgnav::scene::planar_distance(&scene.nav.waypoints[a].position, &scene.nav.waypoints[hop as usize].position);
                assert!(common::close(d, edge + number(&file["distance"][hop as usize][b])), "{a} -> {b} via {hop}");
            } else {
                assert!(a == b || d.is_infinite());
            }
        }
        for category in scene.object_categories() {
            let expected = world.distance_to_success(world.paths_from(a), category);
            assert!(common::close(number(&file["to_success"][category][a]), expected) || expected.is_infinite());
        }
    }
}

#[test]
fn export_world_names_a_missing_scene_and_bad_sensor_settings() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_srgnav")).args(args).output().unwrap();
    let out = run(&["export-world", "--scene", "no/such/scene.json", "-o", dir.path().join("w.json").to_str().unwrap()]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("no/such/scene.json"));
    let scene = dir.path().join("house.json");
    house().save(&scene).unwrap();
    let out = run(&["export-world", "--scene", scene.to_str().unwrap(), "--field-of-view", "400", "-o", dir.path().join("w.json").to_str().unwrap()]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--field-of-view"));
    let out = run(&["summarize", scene.to_str().unwrap()]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("results"), "a scene is not a results file");
}
