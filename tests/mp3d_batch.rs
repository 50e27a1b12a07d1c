//! `srgnav import-mp3d --scans` on a Matterport3D-shaped download laid out in a tempdir from the
//! real scene 17DRP5sb8fy, then `launch_scripts/train_on_scenes.sh` on what it imported.

mod common;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;

/// The training script may rebuild target/release/srgnav, the binary the other test runs: one at a time.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn text(out: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr))
}

/// The real file cut halfway through its middle object (`O`) row, so that row is short of fields.
/// Cutting at half the file's bytes would not do: the cut lands in the `E` (segment) rows, which
/// the importer skips, and the scene imports whole with exit 0 (a known importer bug).
fn cut_in_the_middle_of_a_row(house: &str) -> String {
    let lines: Vec<&str> = house.lines().collect();
    let object_rows: Vec<usize> = (0..lines.len()).filter(|&i| lines[i].starts_with("O ")).collect();
    let row = object_rows[object_rows.len() / 2];
    let fields: Vec<&str> = lines[row].split_whitespace().collect();
    format!("{}\n{}", lines[..row].join("\n"), fields[..fields.len() / 2].join(" "))
}

/// Lays out `scans/<id>/house_segmentations/<id>.house` and `connectivity/<id>_connectivity.json`
/// under `root` for each (id, .house text), every scene with 17DRP5sb8fy's connectivity.
fn lay_out_download(root: &Path, mp3d: &Path, scenes: &[(&str, &str)]) -> (PathBuf, PathBuf) {
    let (scans, connectivity) = (root.join("scans"), root.join("connectivity"));
    std::fs::create_dir_all(&connectivity).unwrap();
    for (id, house) in scenes {
        let segmentations = scans.join(id).join("house_segmentations");
        std::fs::create_dir_all(&segmentations).unwrap();
        std::fs::write(segmentations.join(format!("{id}.house")), house).unwrap();
        std::fs::copy(mp3d.join("17DRP5sb8fy_connectivity.json"), connectivity.join(format!("{id}_connectivity.json"))).unwrap();
    }
    (scans, connectivity)
}

fn import_scans(scans: &Path, connectivity: &Path, out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_srgnav"))
        .args(["import-mp3d", "--scans", p(scans), "--connectivity-dir", p(connectivity), "-o", p(out)])
        .output()
        .expect("srgnav runs")
}

#[test]
fn a_damaged_scene_is_named_and_skipped_and_the_rest_imported() {
    let Some(mp3d) = common::mp3d_dir() else { return };
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let house = std::fs::read_to_string(mp3d.join("17DRP5sb8fy.house")).unwrap();
    let damaged = cut_in_the_middle_of_a_row(&house);
    let (scans, connectivity) = lay_out_download(dir.path(), &mp3d, &[("17DRP5sb8fy", &house), ("damaged", &damaged)]);
    let out_dir = dir.path().join("scenes");

    let out = import_scans(&scans, &connectivity, &out_dir);
    let said = text(&out);
    assert!(!out.status.success(), "a skipped scene must fail the run: {said}");
    assert!(said.contains("17DRP5sb8fy: 1 level(s), 10 regions"), "{said}");
    assert!(said.contains("imported 1 of 2 scenes; skipped 1: damaged ("), "{said}");
    assert!(said.contains("damaged.house: line "), "the reason names the file and the line: {said}");

    assert!(!out_dir.join("damaged.json").exists());
    let scenes = srgnav::scene::load_scenes(&[out_dir]).unwrap();
    assert_eq!(scenes.len(), 1, "only the good scene is written");
    assert_eq!(scenes[0].name, "17DRP5sb8fy");
    assert!(!scenes[0].regions.is_empty() && !scenes[0].objects.is_empty() && !scenes[0].nav.edges.is_empty());
}

#[test]
fn trains_on_an_imported_folder_with_one_command() {
    let Some(mp3d) = common::mp3d_dir() else { return };
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let house = std::fs::read_to_string(mp3d.join("17DRP5sb8fy.house")).unwrap();
    let (scans, connectivity) = lay_out_download(dir.path(), &mp3d, &[("17DRP5sb8fy", &house)]);
    let scenes = dir.path().join("scenes");
    let out = import_scans(&scans, &connectivity, &scenes);
    assert!(out.status.success() && text(&out).contains("imported 1 of 1 scenes; skipped 0"), "{}", text(&out));

    let run = dir.path().join("run");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("launch_scripts/train_on_scenes.sh");
    let out = Command::new("bash")
        .arg(script)
        .args([p(&scenes), p(&run), "--epochs", "3"])
        .env("TUNE_EPISODES", "2")
        .output()
        .expect("bash runs");
    assert!(out.status.success(), "train_on_scenes.sh failed: {}", text(&out));
    let model = srgnav::model::Model::load(&run.join("model.json")).unwrap();
    assert!(model.region_labels.iter().any(|l| l == "kitchen"), "{:?}", model.region_labels);
    let choice = model.choice.expect("the script tunes srgnav's choice on the scenes");
    assert_eq!(choice.scenes, 1);
    let losses = std::fs::read_to_string(run.join("loss.csv")).unwrap();
    assert!(losses.lines().last().is_some_and(|row| row.starts_with("3,")), "the loss curve runs to epoch 3: {losses}");
}
