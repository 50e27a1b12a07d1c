//! `srgnav import-hm3dsem`: HM3DSem's statistics imported with one command, bad rows named and
//! skipped, and a summary; then counted into an SRG.

mod common;

use srgnav::scene::hm3dsem::HomesFile;
use srgnav::srg::Srg;
use std::path::PathBuf;
use std::process::Command;

fn srgnav() -> Command {
    Command::new(env!("CARGO_BIN_EXE_srgnav"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `srgnav import-hm3dsem` with the shipped name map; its standard output, after
/// checking it succeeded.
fn import(statistics: &std::path::Path, house: &std::path::Path, out: &std::path::Path) -> String {
    let run = srgnav()
        .args(["import-hm3dsem", "--statistics"])
        .arg(statistics)
        .arg("--names")
        .arg(root().join("config/hm3dsem_names.yaml"))
        .arg("--category-mapping")
        .arg(house)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(run.status.success(), "{stdout}{}", String::from_utf8_lossy(&run.stderr));
    stdout
}

/// A folder of the three CSV files: two homes, one row of them unreadable.
fn statistics(dir: &std::path::Path) {
    std::fs::write(
        dir.join("Per_Scene_Region_Neighborhoods.csv"),
        "Scene Name,Region #,# Unique Categories,# Objects,Object Instances in Region,Category\n\
         00001-a,0,2,2,sink_1:toilet_2\n00001-a,1,2,2,bed_3:pillow_4:\n00001-a,x,1,1,bed_5\n00002-b,0,1,2,kitchen cabinet lower_1:zorb_2\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("Per_Scene_Region_Votes.csv"),
        "Scene Name,Region #,Bathroom,Bedroom,Kitchen,Room Proposal\n00001-a,0,3,0,0, Bathroom\n00001-a,1,0,2,0, Bedroom\n00002-b,0,0,0,1, Kitchen\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("Per_Scene_Total_Votes.csv"),
        "Scene Name,# Bathrooms,# Bedrooms,# Kitchens,# Dining rooms,# Garages,# Hall/stairwells,# Laundry rooms,# Living rooms,# Offices,# Rec rooms\n\
         00001-a,1,1,0,0,0,0,0,0,0,0\n00002-b,0,0,1,0,0,0,0,0,0,0\n",
    )
    .unwrap();
}

#[test]
fn one_command_imports_the_statistics_names_the_row_it_skips_and_ends_with_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    statistics(dir.path());
    // a .house file's category lines: pillow is a cushion, a sink a sink, a toilet `objects`
    // (no class the map keeps); bed and zorb are in no mapping
    let house = dir.path().join("categories.house");
    let lines = "C  0  1 pillow  8 cushion  0 0 0 0 0\nC  1  2 wall  1 wall  0 0 0 0 0\nC  2  3 sink  15 sink  0 0 0 0 0\n\
                 C  3  4 toilet  39 objects  0 0 0 0 0\n";
    std::fs::write(&house, format!("ASCII 1.1\n{lines}")).unwrap();
    let out = dir.path().join("homes.json");
    let stdout = import(dir.path(), &house, &out);
    assert!(stdout.contains("rows skipped: 1"), "{stdout}");
    assert!(stdout.contains("Per_Scene_Region_Neighborhoods.csv line 4: region number `x` is not a whole number"), "{stdout}");
    assert!(stdout.contains("2 homes, 3 regions (3 with a room class"), "{stdout}");
    assert!(
        stdout.contains("1 names (1 instances) are of other mpcat40 classes in the category mapping, 2 names (2 instances) in no mapping"),
        "{stdout}"
    );
    assert!(stdout.contains("most common in no mapping: bed 1, zorb 1"), "{stdout}");
    let file = HomesFile::load(&out).unwrap();
    let a = &file.statistics.homes[0];
    assert_eq!(a.regions[0].objects, std::collections::BTreeMap::from([("sink".to_string(), 1)]));
    assert_eq!(a.regions[1].objects.get("cushion"), Some(&1), "pillow, by the category mapping");
    assert_eq!(file.provenance.names_from_category_mapping, 2, "pillow and sink");
    assert_eq!(a.rooms.get("bathroom"), Some(&1));
    // the SRG counts both homes: the `all` part
    let srg_path = dir.path().join("srg.json");
    let srg = srgnav().args(["srg", "--homes"]).arg(&out).args(["--homes-part", "all", "-o"]).arg(&srg_path).output().unwrap();
    assert!(srg.status.success(), "{}", String::from_utf8_lossy(&srg.stderr));
    let srg = Srg::load(&srg_path).unwrap();
    assert_eq!(srg.scenes, 2);
    assert_eq!(srg.includes_weight("kitchen", "cabinet"), 1.0, "`kitchen cabinet lower`, a name of the map's own");
    assert_eq!(srg.co_occurrence.regions, 3);
    // and says where its counts came from: the homes file, its digest and its part
    let [source] = &srg.sources[..] else { panic!("one source: {:?}", srg.sources) };
    assert_eq!((source.kind, source.counted), (srgnav::srg::SourceKind::Homes, 2));
    assert_eq!(source.sha256.as_deref(), Some(srgnav::model::sha256_file(&out).unwrap().as_str()));
    let split = source.split.expect("the split");
    assert_eq!((split.part, split.seed, split.held_out_share), (srgnav::scene::hm3dsem::HomesPart::All, 1, 0.2));
}

#[test]
fn a_missing_statistics_file_a_bad_part_or_a_bad_share_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let run = srgnav().args(["import-hm3dsem", "--statistics"]).arg(dir.path()).arg("-o").arg(dir.path().join("h.json")).output().unwrap();
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    // the region objects are read first
    assert!(stderr.contains("Per_Scene_Region_Neighborhoods.csv") && stderr.contains("No such file"), "{stderr}");
    statistics(dir.path());
    let homes = dir.path().join("homes.json");
    let names = root().join("config/hm3dsem_names.yaml");
    let import = srgnav()
        .args(["import-hm3dsem", "--statistics"])
        .arg(dir.path())
        .arg("--names")
        .arg(&names)
        .arg("-o")
        .arg(&homes)
        .output()
        .unwrap();
    assert!(import.status.success());
    let srg = |extra: &[&str]| {
        let run = srgnav().args(["srg", "--homes"]).arg(&homes).args(extra).arg("-o").arg(dir.path().join("s.json")).output().unwrap();
        (run.status.success(), String::from_utf8_lossy(&run.stderr).into_owned())
    };
    let (ok, stderr) = srg(&["--homes-part", "tested"]);
    assert!(!ok && stderr.contains("unknown part `tested` of the homes"), "{stderr}");
    let (ok, stderr) = srg(&["--held-out-share", "1.5"]);
    assert!(!ok && stderr.contains("held_out_share") && stderr.contains("1.5"), "{stderr}");
}

/// `../shared/data/hm3dsem` beside the checkout, or `$SRGNAV_HM3DSEM_DIR`; `None` when absent
/// (a failure under CI, where the data is always laid out).
fn hm3dsem_zip() -> Option<PathBuf> {
    let dir = std::env::var_os("SRGNAV_HM3DSEM_DIR").map(PathBuf::from).unwrap_or_else(|| root().join("../shared/data/hm3dsem"));
    let zip = dir.join("HM3DSem-v0.2-statistics.zip");
    if zip.exists() {
        return Some(zip);
    }
    assert!(std::env::var_os("CI").is_none(), "HM3DSem statistics missing at {}", zip.display());
    eprintln!("skipping: no HM3DSem statistics at {}", zip.display());
    None
}

#[test]
fn the_published_statistics_import_whole_with_the_figures_their_readme_gives() {
    let Some(zip) = hm3dsem_zip() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("homes.json");
    // the names of most classes come from Matterport's category mapping, which a .house lists
    let Some(mp3d) = common::mp3d_dir() else { return };
    import(&zip, &mp3d.join("17DRP5sb8fy.house"), &out);
    let file = HomesFile::load(&out).unwrap();
    let stats = &file.statistics;
    let regions: Vec<_> = stats.homes.iter().flat_map(|h| &h.regions).collect();
    // the README: 181 homes, 2,599 regions; proposals Bathroom 549, Bedroom 503, Kitchen 205,
    // and Unknown 567 plus 178 ties with no class
    assert_eq!((stats.homes.len(), regions.len()), (181, 2599));
    let count = |class: Option<&str>| regions.iter().filter(|r| r.proposal.as_deref() == class).count();
    assert_eq!((count(Some("bathroom")), count(Some("bedroom")), count(Some("kitchen")), count(None)), (549, 503, 205, 567 + 178));
    assert!(stats.skipped.is_empty(), "{:?}", stats.skipped);
    // most sinks are named `sink`; the README counts 611 of them
    assert!(stats.names.mapped.get("sink").is_some_and(|n| *n >= 500), "{:?}", stats.names.mapped.get("sink"));
}
