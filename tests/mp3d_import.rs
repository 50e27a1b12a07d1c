//! The Matterport3D importer on the real scene 17DRP5sb8fy: counts checked against the file.

mod common;
use srgnav::scene::mp3d::{ImportOptions, import, region_label};
use std::collections::HashMap;

fn count(scene: &srgnav::scene::Scene, region: usize, category: &str) -> usize {
    scene.objects.iter().filter(|o| o.region == region && o.category == category).count()
}

#[test]
fn imports_17drp5sb8fy_as_the_file_describes_it() {
    let Some(dir) = common::mp3d_dir() else { return };
    let house = dir.join("17DRP5sb8fy.house");
    let import = import(&house, Some(&dir.join("17DRP5sb8fy_connectivity.json")), &ImportOptions::default()).unwrap();
    let scene = &import.scene;
    assert_eq!(import.levels, 1);
    assert_eq!(import.panoramas, 48);
    let codes: Vec<&str> = "b a t a v d e l f k".split(' ').collect();
    let expected: Vec<&str> = codes.iter().map(|c| region_label(c).unwrap()).collect();
    assert_eq!(scene.regions.iter().map(|r| r.label.as_str()).collect::<Vec<_>>(), expected);
    assert_eq!(scene.regions[5].label, "dining_room");
    assert_eq!(count(scene, 5, "chair"), 8, "8 chairs in the dining room");
    assert_eq!(count(scene, 0, "bed"), 2, "2 beds in the bedroom");
    assert_eq!(count(scene, 2, "toilet"), 1, "the toilet room holds a toilet");
    assert_eq!(count(scene, 1, "towel"), 7);
    assert_eq!(count(scene, 9, "sink"), 1, "the kitchen sink");
    // structural categories are skipped by default
    assert!(scene.objects.iter().all(|o| !["wall", "floor", "ceiling", "misc", "objects", "void", "door"].contains(&o.category.as_str())));
    assert_eq!(import.skipped_objects["wall"], 10);
    assert_eq!(import.unassigned_objects, 1, "one object has category -1");
    // 44 of the 48 panoramas are `included`; edges are the unobstructed links between them
    assert_eq!(scene.nav.waypoints.len(), 44);
    assert!(!scene.nav.edges.is_empty() && !scene.nav.visible.is_empty());
    let regions_with_waypoints: std::collections::BTreeSet<usize> = scene.nav.waypoints.iter().map(|w| w.region).collect();
    assert_eq!(regions_with_waypoints.len(), 10, "every region has a panorama");
    // adjacency from links crossing regions: the dining room borders the living room
    let adjacency = scene.region_adjacency();
    assert!(adjacency.contains(&(5, 7)), "{adjacency:?}");
    assert!(scene.regions.iter().all(|r| r.floor_polygon.as_ref().is_some_and(|p| p.len() >= 3)));
    scene.validate().unwrap();
}

#[test]
fn keeps_every_category_when_asked_and_works_without_connectivity() {
    let Some(dir) = common::mp3d_dir() else { return };
    let options = ImportOptions { skipped_categories: Default::default() };
    let import = import(&dir.join("17DRP5sb8fy.house"), None, &options).unwrap();
    assert_eq!(import.scene.objects.len() + import.unassigned_objects, 187, "the H line says 187 objects");
    assert_eq!(import.scene.nav.waypoints.len(), 48, "one waypoint per panorama without connectivity");
    assert!(import.scene.nav.edges.is_empty());
    let per_category: HashMap<&str, usize> = import.scene.objects.iter().fold(HashMap::new(), |mut m, o| {
        *m.entry(o.category.as_str()).or_default() += 1;
        m
    });
    assert_eq!(per_category["chair"], 11);
}

#[test]
fn broken_files_are_reported_with_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.house");
    // H: name label, then counts of images, panoramas, vertices, surfaces, segments, objects,
    // categories, regions, portals and levels
    let header = |objects: usize| format!("H - - 0 0 0 0 0 {objects} 0 1 0 0  0 0 0 0 0  0 0 0 1 1 1  0 0 0 0 0\n");
    std::fs::write(&path, format!("ASCII 1.1\n{}R  0 0  0 0  q  1 2 3 4 5 6 7 8 9 1 0 0 0 0\n", header(0))).unwrap();
    let error = import(&path, None, &ImportOptions::default()).unwrap_err().to_string();
    assert!(error.contains("bad.house") && error.contains("line 3") && error.contains("region code `q`"), "{error}");
    std::fs::write(&path, "ASCII 1.1\nO  0 0 3  1.0 nan 2\n").unwrap();
    let error = import(&path, None, &ImportOptions::default()).unwrap_err().to_string();
    assert!(error.contains("line 2") && error.contains("field"), "{error}");
    // a file cut short: the header declares more rows than there are
    let region = "R  0 0  0 0  k  1 2 3 4 5 6 7 8 9 1 0 0 0 0\n";
    let object = "O  0 0 -1  1 2 3  1 0 0  0 1 0  0.5 0.5 0.5  -1 0 0 0 0 0 0 0\n";
    std::fs::write(&path, format!("ASCII 1.1\n{}{region}{object}", header(2))).unwrap();
    let error = import(&path, None, &ImportOptions::default()).unwrap_err().to_string();
    assert!(error.contains("line 2") && error.contains("declares 2 `O` (object) lines, the file has 1"), "{error}");
    std::fs::write(&path, format!("ASCII 1.1\n{}{region}{object}", header(1))).unwrap();
    assert!(import(&path, None, &ImportOptions::default()).is_ok(), "the same file, whole");
    std::fs::write(&path, format!("ASCII 1.1\n{region}{object}")).unwrap();
    let error = import(&path, None, &ImportOptions::default()).unwrap_err().to_string();
    assert!(error.contains("no `H` header line"), "{error}");
    // portals are the first `P` lines: one portal and one panorama under a header declaring both
    let portal = "P  0  0 0  door  0 0 0  1 1 2  0 0 0 0\n";
    let panorama = "P  pano_a  0 0  0  1.0 2.0 1.5  0 0 0 0 0\n";
    let both = "H - - 0 1 0 0 0 1 0 1 1 0  0 0 0 0 0  0 0 0 1 1 1  0 0 0 0 0\n";
    std::fs::write(&path, format!("ASCII 1.1\n{both}{region}{portal}{panorama}{object}")).unwrap();
    let imported = import(&path, None, &ImportOptions::default()).unwrap();
    assert_eq!(imported.panoramas, 1, "the portal is not read as a panorama");
    assert_eq!(imported.scene.nav.waypoints[0].name, "pano_a");
    std::fs::write(&path, "{\"not\": \"a house\"}").unwrap();
    let error = import(&path, None, &ImportOptions::default()).unwrap_err().to_string();
    assert!(error.contains("ASCII"), "{error}");
    let error = import(&dir.path().join("missing.house"), None, &ImportOptions::default()).unwrap_err().to_string();
    assert!(error.contains("missing.house"), "{error}");
}

#[test]
fn derived_walls_keep_navigation_edges_clear_and_limit_sight() {
    use srgnav::scene::{WallMap, objects_in_sight};
    let Some(dir) = common::mp3d_dir() else { return };
    let house = dir.join("17DRP5sb8fy.house");
    let import = import(&house, Some(&dir.join("17DRP5sb8fy_connectivity.json")), &ImportOptions::default()).unwrap();
    let scene = &import.scene;
    assert!(!scene.walls.is_empty(), "walls are derived from the floor outlines");
    scene.validate().unwrap();

    let map = WallMap::new(&scene.walls);
    let xy = |i: usize| {
        let p = scene.nav.waypoints[i].position;
        [p.x, p.y]
    };
    let in_own_region = |i: usize| {
        let w = &scene.nav.waypoints[i];
        scene.regions[w.region].floor_polygon.as_ref().is_some_and(|polygon| srgnav::scene::point_in_polygon(polygon, xy(i)))
    };
    let checked: Vec<[usize; 2]> = scene.nav.edges.iter().copied().filter(|&[a, b]| in_own_region(a) && in_own_region(b)).collect();
    let blocked: Vec<[usize; 2]> = checked.iter().copied().filter(|&[a, b]| !map.clear(xy(a), xy(b))).collect();
    println!(
        "17DRP5sb8fy: {} walls; {} of {} navigation edges have both waypoints inside their region's polygon, {} of those are blocked: {blocked:?}",
        scene.walls.len(),
        checked.len(),
        scene.nav.edges.len(),
        blocked.len()
    );
    // Measured: 67 of the 83 edges have both waypoints inside their region's polygon (3 of the 44
    // waypoints lie outside theirs) and none of the 67 is blocked; the other 16 are clear too.
    // Doors are cut at every crossing, so a blocked edge would be a bug, not bad luck.
    assert_eq!(checked.len(), 67);
    assert!(blocked.is_empty(), "navigation edges blocked by derived walls: {blocked:?}");
    let all_blocked = scene.nav.edges.iter().filter(|&&[a, b]| !map.clear(xy(a), xy(b))).count();
    assert_eq!(all_blocked, 0, "every navigation edge passes through a door");

    let total = |sight: &[Vec<usize>]| sight.iter().map(Vec::len).sum::<usize>();
    let seen_somewhere = |sight: &[Vec<usize>]| sight.iter().flatten().collect::<std::collections::BTreeSet<_>>().len();
    let mut without_walls = scene.clone();
    without_walls.walls.clear();
    let before = objects_in_sight(&without_walls, 6.0);
    let after = objects_in_sight(scene, 6.0);
    println!(
        "objects in sight within 6 m, summed over {} waypoints: {} by the region rule, {} with derived walls; objects seen from some waypoint: {} / {} before, {} after",
        scene.nav.waypoints.len(),
        total(&before),
        total(&after),
        seen_somewhere(&before),
        scene.objects.len(),
        seen_somewhere(&after)
    );
    // Measured: 1405 (waypoint, object) sightings by the region rule, 944 with derived walls;
    // all 102 objects are in sight from some waypoint either way. Without the 0.3 m slack of
    // `WALL_SLACK` it was 755 and 89: the objects hung on walls (curtains, pictures,
    // tv_monitors, mirrors, lights) have centres just outside their room's outline.
    assert_eq!((total(&before), total(&after)), (1405, 944), "walls make seeing harder than the region rule");
    assert_eq!(seen_somewhere(&after), scene.objects.len(), "every object is in sight from somewhere");
}

#[test]
fn the_real_house_cut_in_half_is_refused_naming_what_is_missing() {
    let Some(dir) = common::mp3d_dir() else { return };
    let text = std::fs::read_to_string(dir.join("17DRP5sb8fy.house")).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let half = tmp.path().join("half.house");
    // at half the bytes, inside the `E` rows, on a line boundary so every row still parses
    let cut = text[..text.len() / 2].rfind('\n').unwrap() + 1;
    std::fs::write(&half, &text[..cut]).unwrap();
    let error = import(&half, None, &ImportOptions::default()).unwrap_err().to_string();
    assert!(error.contains("half.house") && error.contains("`E` (segment) lines") && error.contains("cut short"), "{error}");
    // a connectivity file of another scene is refused too
    let other = tmp.path().join("other_connectivity.json");
    std::fs::write(&other, r#"[{"image_id": "not_here", "included": true, "unobstructed": [false], "visible": [false], "pose": []}]"#)
        .unwrap();
    let error = import(&dir.join("17DRP5sb8fy.house"), Some(&other), &ImportOptions::default()).unwrap_err().to_string();
    assert!(error.contains("other_connectivity.json: [0].image_id") && error.contains("not_here"), "{error}");
    assert!(error.contains("another scene") && error.contains("17DRP5sb8fy.house"), "{error}");
}
