//! The Rust message mirrors match the `.msg` files field by field, in order, with matching
//! kinds: the `.msg` files are the one source of truth.
#![cfg(feature = "ros")]

use serde_json::Value;
use srgnav::ros::msgs::{DetectedObject, DetectedObjectArray, RegionEstimate, RegionSubgoal};
use std::path::Path;

/// (type, name) of each field of a `.msg` file of srgnav_msgs.
fn fields(name: &str) -> Vec<(String, String)> {
    fields_in(&format!("srgnav_msgs/msg/{name}.msg"), 0)
}

/// (type, name) of each field of section `section` (goal 0, result 1, feedback 2 of an
/// `.action`; 0 of a `.msg`) of a file under msg/, constants and comments left out.
fn fields_in(file: &str, section: usize) -> Vec<(String, String)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("msg").join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    text.split("\n---")
        .nth(section)
        .unwrap_or_else(|| panic!("{file} has no section {section}"))
        .lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter(|l| !l.is_empty() && !l.contains('='))
        .map(|l| {
            let mut parts = l.split_whitespace();
            (parts.next().unwrap().to_string(), parts.next().unwrap().to_string())
        })
        .collect()
}

fn kind_matches(msg_type: &str, value: &Value) -> bool {
    match msg_type {
        t if t.ends_with("[]") => value.is_array(),
        "string" => value.is_string(),
        "float32" | "float64" | "uint8" | "int16" | "uint16" | "int32" | "uint32" | "uint64" => value.is_number(),
        "bool" => value.is_boolean(),
        _ => value.is_object(),
    }
}

/// A struct's fields in the order serde writes them (the order CDR uses).
struct Ordered(Vec<(String, Value)>);

impl<'de> serde::Deserialize<'de> for Ordered {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = Ordered;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a struct")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Ordered, A::Error> {
                let mut fields = Vec::new();
                while let Some(entry) = map.next_entry::<String, Value>()? {
                    fields.push(entry);
                }
                Ok(Ordered(fields))
            }
        }
        deserializer.deserialize_map(Visitor)
    }
}

fn check<T: serde::Serialize + Default>(name: &str) {
    check_against::<T>(name, fields(name));
}

fn check_against<T: serde::Serialize + Default>(name: &str, file: Vec<(String, String)>) {
    let text = serde_json::to_string(&T::default()).unwrap();
    let Ordered(mirror) = serde_json::from_str(&text).unwrap();
    let mirror_names: Vec<&String> = mirror.iter().map(|(n, _)| n).collect();
    let file_names: Vec<&String> = file.iter().map(|(_, n)| n).collect();
    assert_eq!(mirror_names, file_names, "{name}: field names and order");
    for ((ty, field), (_, value)) in file.iter().zip(&mirror) {
        assert!(kind_matches(ty, value), "{name}.{field}: `{ty}` in the .msg, {value:?} in the mirror");
    }
}

#[test]
fn our_mirrors_match_the_msg_files() {
    check::<DetectedObject>("DetectedObject");
    check::<DetectedObjectArray>("DetectedObjectArray");
    check::<RegionEstimate>("RegionEstimate");
    check::<RegionSubgoal>("RegionSubgoal");
}

/// The standard interfaces under msg/ (their layouts are the standard's) and FindObject's
/// three parts.
#[test]
fn the_stack_mirrors_match_their_files() {
    use srgnav::ros::msgs::*;
    check_against::<TfMessage>("TFMessage", fields_in("tf2_msgs/msg/TFMessage.msg", 0));
    check_against::<BondStatus>("Status", fields_in("bond_msgs/msg/Status.msg", 0));
    check_against::<ObjectHypothesis>("ObjectHypothesis", fields_in("vision_msgs/msg/ObjectHypothesis.msg", 0));
    check_against::<ObjectHypothesisWithPose>("ObjectHypothesisWithPose", fields_in("vision_msgs/msg/ObjectHypothesisWithPose.msg", 0));
    check_against::<BoundingBox3D>("BoundingBox3D", fields_in("vision_msgs/msg/BoundingBox3D.msg", 0));
    check_against::<Detection3D>("Detection3D", fields_in("vision_msgs/msg/Detection3D.msg", 0));
    check_against::<Detection3DArray>("Detection3DArray", fields_in("vision_msgs/msg/Detection3DArray.msg", 0));
    check_against::<VisionClass>("VisionClass", fields_in("vision_msgs/msg/VisionClass.msg", 0));
    check_against::<LabelInfo>("LabelInfo", fields_in("vision_msgs/msg/LabelInfo.msg", 0));
    let nav = "nav2_msgs/action/NavigateToPose.action";
    check_against::<NavigateToPoseGoal>("NavigateToPose goal", fields_in(nav, 0));
    check_against::<NavigateToPoseResult>("NavigateToPose result", fields_in(nav, 1));
    check_against::<NavigateToPoseFeedback>("NavigateToPose feedback", fields_in(nav, 2));
    let find = "srgnav_msgs/action/FindObject.action";
    check_against::<FindObjectGoal>("FindObject goal", fields_in(find, 0));
    check_against::<FindObjectResult>("FindObject result", fields_in(find, 1));
    check_against::<FindObjectFeedback>("FindObject feedback", fields_in(find, 2));
}

#[test]
fn mode_constants_match_the_msg_file() {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("msg/srgnav_msgs/msg/RegionSubgoal.msg")).unwrap();
    let constants: Vec<(String, u8)> = text
        .lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter_map(|l| l.strip_prefix("uint8 ")?.split_once('='))
        .map(|(n, v)| (n.trim().to_string(), v.trim().parse().unwrap()))
        .collect();
    let mirror = [
        ("EXPLORING", RegionSubgoal::EXPLORING),
        ("SEARCHING", RegionSubgoal::SEARCHING),
        ("APPROACHING", RegionSubgoal::APPROACHING),
        ("REACHED", RegionSubgoal::REACHED),
        ("GAVE_UP", RegionSubgoal::GAVE_UP),
        ("IDLE", RegionSubgoal::IDLE),
        ("FRONTIER", RegionSubgoal::FRONTIER),
        ("EXHAUSTED", RegionSubgoal::EXHAUSTED),
    ];
    assert_eq!(constants, mirror.map(|(n, v)| (n.to_string(), v)).to_vec());
}
