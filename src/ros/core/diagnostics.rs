//! `/diagnostics`: what the node hears (the rate and age of each input), what it is doing,
//! and which model it runs, as `diagnostic_msgs/DiagnosticArray` for rqt_robot_monitor and
//! Nav2-style aggregators.

use super::{NodeCore, mode_name};
use crate::ros::msgs::{DiagnosticArray, DiagnosticStatus, Header, KeyValue};
use std::time::{Duration, Instant};

/// An input's arrivals: counted over windows of a few seconds, for a rate.
#[derive(Clone, Debug, Default)]
pub(super) struct Arrivals {
    last: Option<Instant>,
    window: Option<(Instant, u64)>,
    rate: f64,
}

const RATE_WINDOW: Duration = Duration::from_secs(5);

impl Arrivals {
    pub(super) fn tick(&mut self, now: Instant) {
        self.last = Some(now);
        let (start, count) = self.window.get_or_insert((now, 0));
        *count += 1;
        let span = now.saturating_duration_since(*start);
        if span >= RATE_WINDOW {
            self.rate = *count as f64 / span.as_secs_f64();
            self.window = Some((now, 0));
        }
    }

    /// Messages a second over the last window; none for a window's time counts as 0.
    fn rate(&self, now: Instant) -> f64 {
        match self.last {
            Some(last) if now.saturating_duration_since(last) < RATE_WINDOW => self.rate,
            _ => 0.0,
        }
    }

    fn age(&self, now: Instant) -> Option<f64> {
        self.last.map(|t| now.saturating_duration_since(t).as_secs_f64())
    }
}

/// Every input's arrivals.
#[derive(Clone, Debug, Default)]
pub(super) struct Heard {
    pub(super) detections: Arrivals,
    pub(super) poses: Arrivals,
    pub(super) maps: Arrivals,
    pub(super) tf: Arrivals,
}

fn value(key: &str, value: impl ToString) -> KeyValue {
    KeyValue { key: key.into(), value: value.to_string() }
}

fn age_text(age: Option<f64>) -> String {
    age.map_or_else(|| "never".into(), |a| format!("{a:.2}"))
}

impl NodeCore {
    /// The node's diagnostics now; `node` names it (hardware_id), `model` is the model's
    /// identity (its path and SHA-256).
    pub fn diagnostics(&self, node: &str, model: &[(String, String)], now: Instant) -> DiagnosticArray {
        let header = Header { stamp: self.clock.now(), frame_id: String::new() };
        DiagnosticArray { header, status: vec![self.input_status(node, now), self.navigation_status(node), self.model_status(node, model)] }
    }

    fn input_status(&self, node: &str, now: Instant) -> DiagnosticStatus {
        let h = &self.heard;
        let pose_age = h.poses.age(now);
        let in_episode = self.navigator.is_some();
        let (level, message) = if self.paused {
            (DiagnosticStatus::WARN, format!("paused: no pose from {}", self.pose_source()))
        } else if in_episode && pose_age.is_none_or(|a| a > self.params.pose_timeout) {
            (DiagnosticStatus::WARN, format!("no recent pose from {}", self.pose_source()))
        } else if in_episode && h.detections.age(now).is_none_or(|a| a > self.params.pose_timeout) {
            (DiagnosticStatus::WARN, format!("no recent detections on `{}`", self.params.detections_topic))
        } else {
            (DiagnosticStatus::OK, "inputs fresh".to_string())
        };
        let mut values = vec![
            value("detections_hz", format!("{:.1}", h.detections.rate(now))),
            value("detections_age_s", age_text(h.detections.age(now))),
            value("pose_hz", format!("{:.1}", h.poses.rate(now))),
            value("pose_age_s", age_text(pose_age)),
        ];
        if self.params.use_map {
            values.extend([value("map_hz", format!("{:.1}", h.maps.rate(now))), value("map_age_s", age_text(h.maps.age(now)))]);
        }
        if self.params.pose_type == "tf" || self.params.detections_type == "vision_msgs" {
            values.extend([value("tf_hz", format!("{:.1}", h.tf.rate(now))), value("tf_frames", self.stack.tf.frames())]);
        }
        if self.params.detections_type == "vision_msgs" {
            values.push(value("label_info_classes", self.stack.label_info_classes()));
        }
        DiagnosticStatus { level, name: format!("{node}: inputs"), message, hardware_id: node.into(), values }
    }

    fn navigation_status(&self, node: &str) -> DiagnosticStatus {
        let mode = self.last.as_ref().map_or("idle", |l| mode_name(l.mode));
        let message = match &self.target {
            Some(target) if self.navigator.is_some() => format!("{mode}: finding a {target}"),
            _ => "idle".into(),
        };
        let values = vec![
            value("target", self.target.clone().unwrap_or_default()),
            value("mode", mode),
            value("steps", self.steps as u32),
            value("distance_travelled_m", format!("{:.2}", self.travelled)),
            value("find_object_goal", self.finding()),
            value("nav2_goal", self.navigation().map_or_else(|| "none".to_string(), |n| n.to_string())),
        ];
        DiagnosticStatus { level: DiagnosticStatus::OK, name: format!("{node}: navigation"), message, hardware_id: node.into(), values }
    }

    fn model_status(&self, node: &str, model: &[(String, String)]) -> DiagnosticStatus {
        let mut values: Vec<KeyValue> = model.iter().map(|(k, v)| value(k, v)).collect();
        values.extend([
            value("policy", &self.params.policy),
            value("region_classes", self.model.region_labels.len()),
            value("object_classes", self.model.object_labels.len()),
            value("tuned", self.model.choice.is_some()),
        ]);
        let message = format!("{} region and {} object classes", self.model.region_labels.len(), self.model.object_labels.len());
        DiagnosticStatus { level: DiagnosticStatus::OK, name: format!("{node}: model"), message, hardware_id: node.into(), values }
    }
}
