//! The Rust message mirrors match their definitions field by field, in order, with the same
//! types and widths (a `uint16` is a `u16`, a `float32` an `f32`), nested messages included:
//! srgnav_msgs against the `.msg` files under msg/ (the one source of truth), the standard
//! interfaces against the upstream Jazzy definitions in `../shared/vendor`, not against copies
//! of ours.
#![cfg(feature = "ros")]

#[path = "common/shape.rs"]
mod shape;

use shape::{Shape, shape_of};
use srgnav::ros::msgs::*;
use std::path::{Path, PathBuf};
use std::sync::LazyLock;

/// (type, name) of each field of section `section` (goal or request 0, result or response 1,
/// feedback 2; 0 of a `.msg`), constants and comments left out.
fn fields(text: &str, section: usize, what: &str) -> Vec<(String, String)> {
    // a leading newline: an empty request (`---` on the first line) is a section too
    format!("\n{text}")
        .split("\n---")
        .nth(section)
        .unwrap_or_else(|| panic!("{what} has no section {section}"))
        .lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter(|l| !l.is_empty() && !l.contains('='))
        .map(|l| {
            let mut parts = l.split_whitespace();
            (parts.next().unwrap().to_string(), parts.next().unwrap().to_string())
        })
        .collect()
}

/// `(name, value)` of each constant of type `ty` in a definition.
fn constants(text: &str, ty: &str) -> Vec<(String, i64)> {
    text.lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter_map(|l| l.strip_prefix(ty)?.trim().split_once('='))
        .map(|(n, v)| (n.trim().to_string(), v.trim().parse().unwrap()))
        .collect()
}

/// Where definitions are read from: msg/ for srgnav_msgs, the unpacked vendor tarballs for
/// the standard packages (None when `../shared` is absent outside CI).
struct Definitions {
    vendor: Option<tempfile::TempDir>,
}

/// The upstream tarball and folder that hold each standard package's definitions.
const UPSTREAM: [(&str, &str); 7] = [
    ("tf2_msgs", "tf2_msgs-jazzy/tf2_msgs"),
    ("bond", "bond_core-ros2/bond"),
    ("vision_msgs", "vision_msgs-ros2/vision_msgs"),
    ("nav2_msgs", "nav2_msgs-jazzy/nav2_msgs"),
    ("map_msgs", "map_msgs-ros2/map_msgs"),
    ("lifecycle_msgs", "rcl_interfaces-jazzy/lifecycle_msgs"),
    ("rosgraph_msgs", "rcl_interfaces-jazzy/rosgraph_msgs"),
];

static DEFINITIONS: LazyLock<Definitions> = LazyLock::new(|| {
    let vendor = std::env::var_os("SRGNAV_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared"))
        .join("vendor");
    if !vendor.is_dir() {
        assert!(std::env::var_os("CI").is_none(), "the upstream definitions are missing at {}", vendor.display());
        eprintln!("skipping the standard interfaces: no upstream definitions at {}", vendor.display());
        return Definitions { vendor: None };
    }
    let dir = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(&vendor).unwrap() {
        let path = entry.unwrap().path();
        if path.to_string_lossy().ends_with(".tar.gz") {
            let ok = std::process::Command::new("tar").arg("-xzf").arg(&path).arg("-C").arg(dir.path()).status().unwrap().success();
            assert!(ok, "could not unpack {}", path.display());
        }
    }
    Definitions { vendor: Some(dir) }
});

impl Definitions {
    /// The text of `package/kind/Name.kind` (kind: msg, srv or action), if it can be read.
    fn text(&self, package: &str, kind: &str, name: &str) -> Option<String> {
        let dir = if package == PACKAGE {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("msg").join(package)
        } else {
            let (_, folder) = UPSTREAM.iter().find(|(p, _)| *p == package)?;
            self.vendor.as_ref()?.path().join(folder)
        };
        std::fs::read_to_string(dir.join(kind).join(format!("{name}.{kind}"))).ok()
    }
}

/// Checks a mirror's shape against a definition's fields; nested messages are followed into
/// their own definitions where those are here (`package` resolves names without one): the
/// vendored packages and srgnav_msgs, not ROS's core ones (std_msgs, geometry_msgs,
/// builtin_interfaces), which are only checked to be messages. A sequence's element type is
/// not compared (a default mirror has no elements): each element type has its own check.
fn check(what: &str, package: &str, file: &[(String, String)], shape: &Shape) {
    let Shape::Struct(mirror) = shape else { panic!("{what}: the mirror is not a struct: {shape:?}") };
    let names: Vec<&str> = mirror.iter().map(|(n, _)| n.as_str()).collect();
    let file_names: Vec<&str> = file.iter().map(|(_, n)| n.as_str()).collect();
    assert_eq!(names, file_names, "{what}: field names and order");
    for ((ty, field), (_, shape)) in file.iter().zip(mirror) {
        let what = format!("{what}.{field}");
        match (ty.as_str(), shape) {
            (t, Shape::Sequence) if t.ends_with(']') => {}
            ("string", Shape::Text) => {}
            ("byte" | "char", Shape::Primitive(p)) => assert_eq!(*p, "uint8", "{what}: `{ty}`"),
            (t, Shape::Primitive(p)) => assert_eq!(*p, t, "{what}: `{ty}` in the definition, {p} in the mirror"),
            (t, nested @ Shape::Struct(_)) => {
                let (pkg, name) = t.split_once('/').unwrap_or((package, t));
                if let Some(text) = DEFINITIONS.text(pkg, "msg", name) {
                    check(&what, pkg, &fields(&text, 0, &what), nested);
                }
            }
            (t, other) => panic!("{what}: `{t}` in the definition, {other:?} in the mirror"),
        }
    }
}

/// Checks the mirror `T` against section `section` of `package/kind/name`; false when the
/// definition is not here (a standard one without `../shared`).
fn check_type<T: serde::Serialize + Default>(package: &str, kind: &str, name: &str, section: usize) -> bool {
    let what = format!("{package}/{kind}/{name} section {section}");
    let Some(text) = DEFINITIONS.text(package, kind, name) else {
        assert!(package != PACKAGE && DEFINITIONS.vendor.is_none(), "{what}: no such definition");
        return false;
    };
    check(&what, package, &fields(&text, section, &what), &shape_of(&T::default()));
    true
}

#[test]
fn our_mirrors_match_the_msg_files() {
    assert!(check_type::<DetectedObject>(PACKAGE, "msg", "DetectedObject", 0));
    assert!(check_type::<DetectedObjectArray>(PACKAGE, "msg", "DetectedObjectArray", 0));
    assert!(check_type::<RegionEstimate>(PACKAGE, "msg", "RegionEstimate", 0));
    assert!(check_type::<RegionSubgoal>(PACKAGE, "msg", "RegionSubgoal", 0));
    assert!(check_type::<FindObjectGoal>(PACKAGE, "action", "FindObject", 0));
    assert!(check_type::<FindObjectResult>(PACKAGE, "action", "FindObject", 1));
    assert!(check_type::<FindObjectFeedback>(PACKAGE, "action", "FindObject", 2));
}

/// The standard interfaces the node speaks, against Jazzy's own definitions.
#[test]
fn the_stack_mirrors_match_the_upstream_definitions() {
    let checked = [
        check_type::<TfMessage>("tf2_msgs", "msg", "TFMessage", 0),
        check_type::<BondStatus>("bond", "msg", "Status", 0),
        check_type::<ObjectHypothesisWithPose>("vision_msgs", "msg", "ObjectHypothesisWithPose", 0),
        check_type::<Detection3D>("vision_msgs", "msg", "Detection3D", 0),
        check_type::<Detection3DArray>("vision_msgs", "msg", "Detection3DArray", 0),
        check_type::<LabelInfo>("vision_msgs", "msg", "LabelInfo", 0),
        check_type::<VisionClass>("vision_msgs", "msg", "VisionClass", 0),
        check_type::<NavigateToPoseGoal>("nav2_msgs", "action", "NavigateToPose", 0),
        check_type::<NavigateToPoseResult>("nav2_msgs", "action", "NavigateToPose", 1),
        check_type::<NavigateToPoseFeedback>("nav2_msgs", "action", "NavigateToPose", 2),
        check_type::<TransitionEvent>("lifecycle_msgs", "msg", "TransitionEvent", 0),
        check_type::<TransitionDescription>("lifecycle_msgs", "msg", "TransitionDescription", 0),
        check_type::<ChangeStateRequest>("lifecycle_msgs", "srv", "ChangeState", 0),
        check_type::<ChangeStateResponse>("lifecycle_msgs", "srv", "ChangeState", 1),
        check_type::<GetStateResponse>("lifecycle_msgs", "srv", "GetState", 1),
        check_type::<GetAvailableStatesResponse>("lifecycle_msgs", "srv", "GetAvailableStates", 1),
        check_type::<GetAvailableTransitionsResponse>("lifecycle_msgs", "srv", "GetAvailableTransitions", 1),
        check_type::<ClockMsg>("rosgraph_msgs", "msg", "Clock", 0),
        check_type::<OccupancyGridUpdate>("map_msgs", "msg", "OccupancyGridUpdate", 0),
    ];
    if DEFINITIONS.vendor.is_some() {
        assert!(checked.iter().all(|c| *c));
    }
}

#[test]
fn the_width_check_catches_a_wrong_width() {
    #[derive(serde::Serialize, Default)]
    struct Wrong {
        id: u32,
    }
    let file = vec![("uint8".to_string(), "id".to_string())];
    let caught = std::panic::catch_unwind(|| check("Wrong", PACKAGE, &file, &shape_of(&Wrong::default())));
    assert!(caught.is_err(), "a u32 mirror of a uint8 field passed");
}

#[test]
fn constants_match_the_definitions() {
    let subgoal = DEFINITIONS.text(PACKAGE, "msg", "RegionSubgoal").unwrap();
    let modes = [
        ("EXPLORING", RegionSubgoal::EXPLORING),
        ("SEARCHING", RegionSubgoal::SEARCHING),
        ("APPROACHING", RegionSubgoal::APPROACHING),
        ("REACHED", RegionSubgoal::REACHED),
        ("GAVE_UP", RegionSubgoal::GAVE_UP),
        ("IDLE", RegionSubgoal::IDLE),
        ("FRONTIER", RegionSubgoal::FRONTIER),
        ("EXHAUSTED", RegionSubgoal::EXHAUSTED),
    ];
    assert_eq!(constants(&subgoal, "uint8"), modes.map(|(n, v)| (n.to_string(), i64::from(v))).to_vec());
    let find = DEFINITIONS.text(PACKAGE, "action", "FindObject").unwrap();
    let codes = [
        ("NONE", FindObjectResult::NONE),
        ("UNKNOWN", FindObjectResult::UNKNOWN),
        ("STEP_BUDGET_USED", FindObjectResult::STEP_BUDGET_USED),
        ("TIME_BUDGET_USED", FindObjectResult::TIME_BUDGET_USED),
        ("PREEMPTED", FindObjectResult::PREEMPTED),
        ("DEACTIVATED", FindObjectResult::DEACTIVATED),
    ];
    assert_eq!(constants(&find, "uint16"), codes.map(|(n, v)| (n.to_string(), i64::from(v))).to_vec());
}
