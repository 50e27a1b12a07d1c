//! The srgnav command line, run as a user would: the whole pipeline, help, and error messages.

mod common;
use std::path::Path;
use std::process::{Command, Output};

fn srgnav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_srgnav")).args(args).output().expect("srgnav runs")
}

fn ok(args: &[&str]) -> String {
    let out = srgnav(args);
    assert!(out.status.success(), "srgnav {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn fails(args: &[&str]) -> String {
    let out = srgnav(args);
    assert!(!out.status.success(), "srgnav {args:?} should fail");
    String::from_utf8(out.stderr).unwrap()
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn from_generated_houses_to_a_ranked_frame() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name);
    let summary = ok(&["generate", "--seed", "5", "--count", "6", "--out-dir", p(&d("houses"))]);
    assert!(summary.starts_with("6 houses"), "{summary}");
    let summary = ok(&["trajectories", "--scenes", p(&d("houses")), "-o", p(&d("t.jsonl"))]);
    let count: usize = summary.split(' ').next().unwrap().parse().unwrap();
    assert_eq!(count, std::fs::read_to_string(d("t.jsonl")).unwrap().lines().count());
    ok(&["srg", "--scenes", p(&d("houses")), "--trajectories", p(&d("t.jsonl")), "-o", p(&d("srg.json"))]);
    let (srg, t, model, csv, png) = (d("srg.json"), d("t.jsonl"), d("model.json"), d("loss.csv"), d("loss.png"));
    ok(&[
        "train",
        "--srg",
        p(&srg),
        "--trajectories",
        p(&t),
        "--epochs",
        "40",
        "--quiet",
        "-o",
        p(&model),
        "--loss-csv",
        p(&csv),
        "--loss-png",
        p(&png),
    ]);
    let csv = std::fs::read_to_string(d("loss.csv")).unwrap();
    assert_eq!(csv.lines().count(), 42, "header, epoch 0 and 40 epochs");
    assert!(std::fs::read(d("loss.png")).unwrap().starts_with(b"\x89PNG"));

    std::fs::write(
        d("frame.json"),
        r#"{"detections": [{"label": "toilet", "position": [0, 0, 0.4]}, {"label": "towel", "position": [0.5, 0.3, 1]},
            {"label": "bed", "position": [30, 0, 0.5]}, {"label": "zeppelin", "position": [1, 1, 1]}]}"#,
    )
    .unwrap();
    let out = ok(&["rank", "--model", p(&d("model.json")), "--target", "sink", "--detections", p(&d("frame.json"))]);
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let regions = json["visible_regions"].as_array().unwrap();
    assert_eq!(regions.len(), 2);
    assert!(regions[0]["score"].as_f64() >= regions[1]["score"].as_f64());
    assert_eq!(json["objects"][0]["evidence"], serde_json::json!([0, 1]));
    assert_eq!(json["ignored"], serde_json::json!([{"detection": 3, "reason": "unknown_label"}]));
    let total: f64 = json["objects"][0]["distribution"].as_object().unwrap().values().map(|v| v.as_f64().unwrap()).sum();
    assert!((total - 1.0).abs() < 1e-9);

    let estimate = ok(&["estimate", "--model", p(&d("model.json")), "--detections", p(&d("frame.json")), "--k", "1"]);
    assert!(estimate.contains("\"visible_regions\""));

    let error = fails(&["rank", "--model", p(&d("model.json")), "--target", "unicorn", "--detections", p(&d("frame.json"))]);
    assert!(error.contains("unicorn") && error.contains("known classes"), "{error}");
}

#[test]
fn bad_inputs_name_the_file_and_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("broken.json");
    std::fs::write(&scene, r#"{"format": "srgnav-scene", "version": 1, "name": "x", "source": "t", "regions": [], "objects": [{"id": 0, "category": "bed", "position": [0,0,0], "size": [1,1,1], "region": 4}], "nav": {"waypoints": [], "edges": []}}"#).unwrap();
    let error = fails(&["trajectories", "--scenes", p(&scene), "-o", p(&dir.path().join("t.jsonl"))]);
    assert!(error.contains("broken.json") && error.contains("objects[0].region"), "{error}");

    std::fs::write(&scene, "{\"format\": \"srgnav-scene\", \"version\": 1,\n  \"name\": 3}").unwrap();
    let error = fails(&["srg", "--scenes", p(&scene), "-o", p(&dir.path().join("s.json"))]);
    assert!(error.contains("broken.json") && error.contains("line 2"), "{error}");

    let error = fails(&["rank", "--model", p(&dir.path().join("none.json")), "--target", "sink", "--detections", p(&scene)]);
    assert!(error.contains("none.json"), "{error}");

    let error = fails(&["generate", "--count", "1", "--min-rooms", "2", "--out-dir", p(dir.path())]);
    assert!(error.contains("home layout builds houses of 6 to 24 rooms"), "{error}");
    let error = fails(&["generate", "--layout", "hub", "--count", "1", "--max-rooms", "22", "--out-dir", p(dir.path())]);
    assert!(error.contains("hub layout builds houses of 4 to 20 rooms"), "{error}");
    let error = fails(&["generate", "--layout", "maze", "--out-dir", p(dir.path())]);
    assert!(error.contains("unknown layout `maze`"), "{error}");
}

#[test]
fn every_command_explains_itself() {
    // every command the tool lists, so a new one is checked too
    let top = ok(&["--help"]);
    let listed: Vec<&str> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(listed.len() >= 16 && listed.contains(&"tune") && listed.contains(&"plot-scene"), "{listed:?}");
    for command in listed {
        let help = ok(&[command, "--help"]);
        assert!(help.contains(&format!("Usage: srgnav {command}")), "{command}: {help}");
        assert!(help.lines().next().is_some_and(|l| l.len() > 20), "{command} has a description");
    }
}

#[test]
fn imports_the_matterport_scene_and_trains_on_it() {
    let Some(mp3d) = common::mp3d_dir() else { return };
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("17DRP5sb8fy.json");
    let house = mp3d.join("17DRP5sb8fy.house");
    let links = mp3d.join("17DRP5sb8fy_connectivity.json");
    let summary = ok(&["import-mp3d", "--house", p(&house), "--connectivity", p(&links), "-o", p(&scene)]);
    assert!(summary.contains("10 regions") && summary.contains("48 panoramas"), "{summary}");
    let t = dir.path().join("t.jsonl");
    ok(&["trajectories", "--scenes", p(&scene), "--all-starts", "-o", p(&t)]);
    let srg = dir.path().join("srg.json");
    let out = ok(&["srg", "--scenes", p(&scene), "--trajectories", p(&t), "-o", p(&srg)]);
    assert!(out.contains("from 1 scenes"), "{out}");
}
