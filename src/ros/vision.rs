//! Detections as a Jazzy detector publishes them (`vision_msgs/Detection3DArray`): each
//! detection's class id resolved to a class of the model, through the detector's `LabelInfo`
//! and a label-map file, and its position moved into the map frame. No DDS here.

use super::msgs::{DetectedObject, Detection3D, Detection3DArray, Header, LabelInfo, Point};
use nalgebra::{Isometry3, Point3};
use serde::Deserialize;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A label-map file (config/label_maps/*.yaml): a detector's class names to the model's
/// classes, and, for detectors that publish numbers without `LabelInfo`, its numbers to its
/// class names.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelMap {
    /// Detector class name -> model class.
    #[serde(default)]
    pub classes: HashMap<String, String>,
    /// Detector class number (as text) -> detector class name.
    #[serde(default)]
    pub ids: HashMap<String, String>,
}

/// Why a label-map file cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("label map {}: {problem}", path.display())]
pub struct LabelMapError {
    pub path: PathBuf,
    pub problem: String,
}

impl LabelMap {
    pub fn load(path: &Path) -> Result<Self, LabelMapError> {
        let fail = |problem: String| LabelMapError { path: path.to_path_buf(), problem };
        let text = std::fs::read_to_string(path).map_err(|e| fail(e.to_string()))?;
        let map: LabelMap = serde_yaml_ng::from_str(&text).map_err(|e| fail(e.to_string()))?;
        if let Some(empty) = map.classes.iter().chain(&map.ids).find(|(k, v)| k.trim().is_empty() || v.trim().is_empty()) {
            return Err(fail(format!("an entry has an empty name: `{}: {}`", empty.0, empty.1)));
        }
        if let Some((id, _)) = map.ids.iter().find(|(k, _)| k.trim().parse::<u32>().is_err()) {
            return Err(fail(format!("ids: `{id}` is not a class number")));
        }
        Ok(map)
    }
}

/// Resolves a detector's `class_id` to a model class: a number through the detector's latest
/// `LabelInfo`, else the label map's `ids`; then the name through the label map's `classes`,
/// else taken as it is when the model has such a class.
#[derive(Clone, Debug, Default)]
pub struct LabelResolver {
    map: LabelMap,
    /// From `LabelInfo`: class number -> detector class name.
    info: HashMap<u32, String>,
}

impl LabelResolver {
    pub fn new(map: LabelMap) -> Self {
        LabelResolver { map, info: HashMap::new() }
    }

    /// The detector's class table, replacing the one before (it is latched, and may change).
    pub fn set_label_info(&mut self, msg: &LabelInfo) {
        self.info = msg.class_map.iter().map(|c| (u32::from(c.class_id), c.class_name.clone())).collect();
    }

    /// Class numbers known from `LabelInfo`.
    pub fn label_info_classes(&self) -> usize {
        self.info.len()
    }

    /// The model class of `class_id`, or None when it maps to nothing `knows` accepts.
    pub fn resolve(&self, class_id: &str, knows: impl Fn(&str) -> bool) -> Option<String> {
        let class_id = class_id.trim();
        let name = match class_id.parse::<u32>() {
            Ok(number) => self.info.get(&number).or_else(|| self.map.ids.get(class_id)).map_or(class_id, String::as_str),
            Err(_) => class_id,
        };
        match self.map.classes.get(name) {
            Some(model_class) => knows(model_class).then(|| model_class.clone()),
            None => knows(name).then(|| name.to_string()),
        }
    }
}

/// What became of a frame's detections.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Converted {
    /// In the map frame, labelled with model classes, the best hypothesis's score as confidence.
    pub objects: Vec<DetectedObject>,
    /// Detections whose best hypothesis maps to no class of the model.
    pub unmapped: usize,
    /// Detections without any hypothesis with a finite score.
    pub without_hypothesis: usize,
}

/// Moves a frame's detections into the map frame with `to_map` (the pose of a detection's
/// frame in the map frame: the detection's own header frame, else the array's) and labels
/// them. The position is the bounding box's centre; the class is the best-scored hypothesis's.
pub fn convert<E>(
    msg: &Detection3DArray,
    resolver: &LabelResolver,
    knows: impl Fn(&str) -> bool,
    mut to_map: impl FnMut(&str) -> Result<Isometry3<f64>, E>,
) -> Result<Converted, E> {
    let mut out = Converted::default();
    let mut poses: HashMap<String, Isometry3<f64>> = HashMap::new();
    for detection in &msg.detections {
        let Some((class_id, score)) = best_hypothesis(detection) else {
            out.without_hypothesis += 1;
            continue;
        };
        let Some(label) = resolver.resolve(class_id, &knows) else {
            out.unmapped += 1;
            continue;
        };
        let frame = frame_of(&detection.header, &msg.header);
        let pose = match poses.get(frame) {
            Some(pose) => *pose,
            None => *poses.entry(frame.to_string()).or_insert(to_map(frame)?),
        };
        let c = detection.bbox.center.position;
        let p = pose * Point3::new(c.x, c.y, c.z);
        out.objects.push(DetectedObject {
            label,
            // a score out of f32's range is kept as non-finite, and dropped as such later
            confidence: score as f32,
            position: Point { x: p.x, y: p.y, z: p.z },
            id: detection.id.clone(),
        });
    }
    Ok(out)
}

/// The frame a detection is in: its own header's, else the array's.
pub fn frame_of<'a>(detection: &'a Header, array: &'a Header) -> &'a str {
    let own = detection.frame_id.trim_start_matches('/');
    if own.is_empty() { array.frame_id.trim_start_matches('/') } else { own }
}

/// The hypothesis with the highest finite score.
fn best_hypothesis(detection: &Detection3D) -> Option<(&str, f64)> {
    detection
        .results
        .iter()
        .map(|r| (r.hypothesis.class_id.as_str(), r.hypothesis.score))
        .filter(|(_, score)| score.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::msgs::{ObjectHypothesis, ObjectHypothesisWithPose, VisionClass};
    use nalgebra::Vector3;

    fn detection(hypotheses: &[(&str, f64)], at: [f64; 3]) -> Detection3D {
        let results = hypotheses
            .iter()
            .map(|(c, s)| ObjectHypothesisWithPose {
                hypothesis: ObjectHypothesis { class_id: c.to_string(), score: *s },
                ..Default::default()
            })
            .collect();
        let mut d = Detection3D { results, ..Default::default() };
        d.bbox.center.position = Point { x: at[0], y: at[1], z: at[2] };
        d
    }

    fn coco() -> LabelMap {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/label_maps/coco_to_mpcat40.yaml");
        LabelMap::load(&path).unwrap()
    }

    const MODEL: [&str; 4] = ["chair", "sofa", "table", "tv_monitor"];

    #[test]
    fn class_ids_resolve_through_label_info_then_the_label_map() {
        let knows = |c: &str| MODEL.contains(&c);
        let mut resolver = LabelResolver::new(coco());
        // COCO names through the shipped map; a model class as it is; others to nothing
        assert_eq!(resolver.resolve("couch", knows).as_deref(), Some("sofa"));
        assert_eq!(resolver.resolve("dining table", knows).as_deref(), Some("table"));
        assert_eq!(resolver.resolve("tv_monitor", knows).as_deref(), Some("tv_monitor"));
        assert_eq!(resolver.resolve("person", knows), None);
        // a number without LabelInfo: the map's COCO numbering (57 couch)
        assert_eq!(resolver.resolve("57", knows).as_deref(), Some("sofa"));
        // LabelInfo wins over the file's numbers
        resolver
            .set_label_info(&LabelInfo { class_map: vec![VisionClass { class_id: 57, class_name: "chair".into() }], ..Default::default() });
        assert_eq!(resolver.resolve("57", knows).as_deref(), Some("chair"));
        assert_eq!(resolver.resolve(" 62 ", knows).as_deref(), Some("tv_monitor"));
        assert_eq!(LabelResolver::default().resolve("57", knows), None);
    }

    #[test]
    fn the_best_hypothesis_is_moved_into_the_map_frame() {
        let mut msg = Detection3DArray::default();
        msg.header.frame_id = "camera".into();
        msg.detections.push(detection(&[("person", 0.2), ("chair", 0.7), ("sofa", f64::NAN)], [1.0, 0.0, 0.0]));
        msg.detections.push(detection(&[("person", 0.9), ("chair", 0.1)], [0.0, 1.0, 0.0]));
        msg.detections.push(detection(&[], [0.0, 0.0, 0.0]));
        let mut other = detection(&[("table", 0.5)], [0.0, 0.0, 0.0]);
        other.header.frame_id = "/base_link".into();
        msg.detections.push(other);
        let camera = Isometry3::new(Vector3::new(10.0, 0.0, 1.0), Vector3::z() * std::f64::consts::FRAC_PI_2);
        let base = Isometry3::translation(5.0, 5.0, 0.0);
        let mut asked = Vec::new();
        let converted = convert(
            &msg,
            &LabelResolver::new(coco()),
            |c| MODEL.contains(&c),
            |frame| {
                asked.push(frame.to_string());
                Ok::<_, String>(if frame == "camera" { camera } else { base })
            },
        )
        .unwrap();
        assert_eq!((converted.unmapped, converted.without_hypothesis), (1, 1));
        let chair = &converted.objects[0];
        assert_eq!((chair.label.as_str(), chair.confidence), ("chair", 0.7));
        // a quarter turn: the camera's x is the map's y
        assert!((chair.position.x - 10.0).abs() < 1e-9 && (chair.position.y - 1.0).abs() < 1e-9 && (chair.position.z - 1.0).abs() < 1e-9);
        assert_eq!((converted.objects[1].label.as_str(), converted.objects[1].position.x), ("table", 5.0));
        assert_eq!(asked, ["camera", "base_link"], "one lookup per frame");
        let failed = convert(&msg, &LabelResolver::new(coco()), |c| MODEL.contains(&c), |f| Err(format!("no {f}")));
        assert_eq!(failed.unwrap_err(), "no camera");
    }

    #[test]
    fn a_label_map_with_a_bad_entry_is_refused_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("m.yaml");
        std::fs::write(&file, "ids:\n  x1: chair\n").unwrap();
        let e = LabelMap::load(&file).unwrap_err().to_string();
        assert!(e.contains("m.yaml") && e.contains("x1"), "{e}");
        std::fs::write(&file, "classez: {}\n").unwrap();
        assert!(LabelMap::load(&file).unwrap_err().to_string().contains("classez"));
        assert!(coco().ids.len() == 80, "the shipped map numbers all 80 COCO classes");
    }
}
