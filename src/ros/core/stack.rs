//! The inputs of a Jazzy stack: detections as `vision_msgs/Detection3DArray` in any frame of
//! the tf tree, the detector's `LabelInfo`, and the robot's pose from tf. Each becomes what the
//! rest of the core reads: a frame of objects in the map frame, and a pose.

use super::{NodeCore, Output};
use crate::ros::budget::PublisherId;
use crate::ros::msgs::{DetectedObjectArray, Detection3DArray, Header, LabelInfo, Point, Pose, TfMessage, Time};
use crate::ros::tf::{TIME_JUMP_BACK, TfBuffer, TfError};
use crate::ros::vision::{self, LabelResolver};
use std::time::Instant;

/// The tf tree heard so far, the class-id resolver, and a frame waiting for its transform.
pub(super) struct StackInputs {
    pub(super) tf: TfBuffer,
    labels: LabelResolver,
    /// A frame whose transform to the map frame had not come yet, with when it came and why.
    waiting: Option<(Detection3DArray, Instant, TfError)>,
    /// The stamp of the last pose taken from tf.
    pose_stamp: Option<Time>,
    /// Detections whose class maps to nothing, since the last warning.
    unmapped: u64,
}

impl StackInputs {
    pub(super) fn new(labels: LabelResolver) -> Self {
        StackInputs { tf: TfBuffer::new(), labels, waiting: None, pose_stamp: None, unmapped: 0 }
    }

    /// Class ids known from the detector's LabelInfo.
    pub(super) fn label_info_classes(&self) -> usize {
        self.labels.label_info_classes()
    }
}

impl NodeCore {
    /// A `/tf` (or, `is_static`, `/tf_static`) message: kept; with `pose_type: tf` the robot's
    /// pose at the message's time comes from it; a frame waiting for it is decided on.
    pub fn on_tf(&mut self, msg: &TfMessage, is_static: bool, now: Instant) -> Vec<Output> {
        self.heard.tf.tick(now);
        let mut out = Vec::new();
        for t in &msg.transforms {
            if let Err(e) = self.stack.tf.insert(t, is_static) {
                out.extend(self.warn("tf", format!("dropped a transform: {e}"), now));
            }
        }
        if self.params.pose_type == "tf" {
            out.extend(self.pose_from_tf(msg, now));
        }
        if let Some((frame, since, _)) = self.stack.waiting.take() {
            out.extend(self.vision_frame(&frame, since, now));
        }
        out
    }

    /// The robot's pose at the time of the robot frame's own transform in this message, when
    /// the tree connects it to the map frame then (the edges above it, published on their own,
    /// as AMCL's map -> odom is, are taken at that time).
    fn pose_from_tf(&mut self, msg: &TfMessage, now: Instant) -> Vec<Output> {
        let (map, robot) = (self.params.map_frame.clone(), self.params.robot_frame.clone());
        let Some(stamp) = msg.transforms.iter().rev().find(|t| t.child_frame_id.trim_start_matches('/') == robot).map(|t| t.header.stamp)
        else {
            return Vec::new();
        };
        // an older transform says nothing new (but one a second or more older is a clock that
        // jumped back, as the buffer takes it); the same one again (a lockstep simulator
        // sending its frame again) is a pose as fresh as a pose topic's repeat
        let (at, last) = (stamp.as_secs_f64(), self.stack.pose_stamp.map(Time::as_secs_f64));
        if last.is_some_and(|last| last > at && last - at < TIME_JUMP_BACK) {
            return Vec::new();
        }
        match self.stack.tf.lookup(&map, &robot, stamp, self.params.transform_tolerance) {
            Ok(pose) => {
                self.stack.pose_stamp = Some(stamp);
                let (t, q) = (pose.translation.vector, pose.rotation);
                let pose = Pose { position: Point { x: t.x, y: t.y, z: t.z }, orientation: q.into() };
                self.on_pose(stamp, &pose, now)
            }
            Err(e) if self.navigator.is_some() => self.warn("tf_pose", format!("no robot pose from tf: {e}"), now),
            Err(_) => Vec::new(),
        }
    }

    /// The detector's class table (`vision_msgs/LabelInfo`).
    pub fn on_label_info(&mut self, msg: &LabelInfo) -> Vec<Output> {
        self.stack.labels.set_label_info(msg);
        vec![Output::Info(format!("LabelInfo: {} class ids", self.stack.labels.label_info_classes()))]
    }

    /// A `vision_msgs/Detection3DArray` from `publisher`: over its budget it is dropped; else
    /// moved into the map frame and decided on, or, when its transform has not come yet, held
    /// for it (one frame; up to `pose_timeout`).
    pub fn on_vision_detections_from(&mut self, publisher: PublisherId, msg: &Detection3DArray, now: Instant) -> Vec<Output> {
        match self.admit(publisher, now) {
            Ok(()) => self.vision_frame(msg, now, now),
            Err(out) => out,
        }
    }

    /// Decides on a vision frame that came at `came`, or holds it for its transform; an older
    /// frame it replaces is dropped with a warning (the same frame again keeps its place). The
    /// transform of the frame's own time is waited for up to `transform_tolerance`, since /tf
    /// comes on its own topic; after that, one up to that much older will do.
    fn vision_frame(&mut self, msg: &Detection3DArray, came: Instant, now: Instant) -> Vec<Output> {
        let knows = |label: &str| self.estimator.knows_object(label) || self.target.as_deref() == Some(label);
        let waited = now.saturating_duration_since(came).as_secs_f64();
        let tolerance = if waited >= self.params.transform_tolerance { self.params.transform_tolerance } else { 0.0 };
        let (map, stamp) = (self.params.map_frame.clone(), msg.header.stamp);
        let tf = &self.stack.tf;
        let converted = vision::convert(msg, &self.stack.labels, knows, |frame| tf.lookup(&map, frame, stamp, tolerance));
        let converted = match converted {
            Ok(converted) => converted,
            Err(e) => {
                return match self.stack.waiting.take() {
                    Some((same, since, _)) if same.header.stamp == stamp => {
                        self.stack.waiting = Some((msg.clone(), since.min(came), e));
                        Vec::new()
                    }
                    older => {
                        self.stack.waiting = Some((msg.clone(), came, e));
                        older.map_or_else(Vec::new, |(_, _, why)| self.warn("no_transform", untransformed(&why), now))
                    }
                };
            }
        };
        let mut out = Vec::new();
        self.stack.unmapped += (converted.unmapped + converted.without_hypothesis) as u64;
        if self.stack.unmapped > 0 {
            let text = format!("ignored {} detections whose class maps to no class of the model (see label_map_path)", self.stack.unmapped);
            let warned = self.warn("unmapped", text, now);
            if !warned.is_empty() {
                self.stack.unmapped = 0;
            }
            out.extend(warned);
        }
        let frame = DetectedObjectArray { header: Header { stamp, frame_id: map }, objects: converted.objects };
        out.extend(self.on_detections(&frame, now));
        out
    }

    /// A frame that waited `transform_tolerance` for its transform tries an older one; one that
    /// waited longer than `pose_timeout` is dropped, saying which transform it lacked.
    pub(super) fn retry_or_drop_untransformed(&mut self, now: Instant) -> Vec<Output> {
        match self.stack.waiting.take() {
            Some((_, came, why)) if now.saturating_duration_since(came).as_secs_f64() > self.params.pose_timeout => {
                self.warn("no_transform", untransformed(&why), now)
            }
            Some((frame, came, _)) if now.saturating_duration_since(came).as_secs_f64() >= self.params.transform_tolerance => {
                self.vision_frame(&frame, came, now)
            }
            waiting => {
                self.stack.waiting = waiting;
                Vec::new()
            }
        }
    }
}

fn untransformed(why: &TfError) -> String {
    format!("dropped a detection frame: no transform to the map frame at its time: {why}")
}
