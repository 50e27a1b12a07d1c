//! A small tf2 buffer: the transforms of `/tf` (time-stamped, kept for a few seconds) and
//! `/tf_static` (for good), and lookups between any two frames of the tree at a time, as
//! tf2's `lookupTransform` gives them: each edge interpolated between the samples around the
//! time (linear in position, spherical in rotation). No DDS here: the node feeds it messages.

use super::msgs::{Time, Transform, TransformStamped, Vector3};
use nalgebra::{Isometry3, Translation3};
use std::collections::{HashMap, VecDeque};

/// How long dynamic transforms are kept, as tf2's default buffer (s).
pub const CACHE_SECONDS: f64 = 10.0;
/// Frames known at most: a bound on what a publisher of nonsense frame names can make us keep.
pub const MAX_FRAMES: usize = 256;
/// Samples kept per frame at most (100 Hz over the cache time): with [`MAX_FRAMES`], a bound of
/// about 16 MB however /tf is flooded.
const MAX_SAMPLES: usize = 1_000;
/// A pose this much older than the last one means the clock jumped back (a simulator's reset),
/// not a late message.
pub const TIME_JUMP_BACK: f64 = 1.0;
/// Edges walked from a frame to its root at most: a tree deeper than this is taken for a loop.
const MAX_DEPTH: usize = 64;

/// Why a lookup failed; each names the frames, as tf2's errors do.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TfError {
    #[error("frame `{0}` has never been published on /tf or /tf_static")]
    UnknownFrame(String),
    #[error("frames `{target}` and `{child}` are not connected in the tf tree")]
    NotConnected { target: String, child: String },
    #[error("the transform from `{parent}` to `{child}` is {late:.3} s older than the time asked for (the newest is {newest:.3})")]
    Stale { parent: String, child: String, late: f64, newest: f64 },
    #[error("the transform from `{parent}` to `{child}` is not known as far back as {wanted:.3} (the oldest kept is {oldest:.3})")]
    TooOld { parent: String, child: String, wanted: f64, oldest: f64 },
    #[error("the tf tree above `{0}` is deeper than {MAX_DEPTH} frames, or has a loop")]
    Loop(String),
}

/// Why a transform message was not taken in.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TfInputError {
    #[error("a transform from `{parent}` to `{child}` has a non-finite value")]
    NotFinite { parent: String, child: String },
    #[error("a transform has an empty frame name (parent `{parent}`, child `{child}`)")]
    EmptyFrame { parent: String, child: String },
    #[error("a transform from `{0}` to itself")]
    SelfLoop(String),
    #[error("more than {MAX_FRAMES} frames: `{0}` is not kept")]
    TooManyFrames(String),
}

#[derive(Clone, Debug)]
struct Edge {
    parent: String,
    /// (time in s, the child's pose in the parent), oldest first; one sample for a static edge.
    samples: VecDeque<(f64, Isometry3<f64>)>,
    is_static: bool,
}

/// The transform tree, as it has been heard.
#[derive(Clone, Debug, Default)]
pub struct TfBuffer {
    /// Child frame -> its edge to its parent.
    edges: HashMap<String, Edge>,
    /// The newest time of any dynamic sample.
    newest: Option<f64>,
}

impl TfBuffer {
    pub fn new() -> Self {
        TfBuffer::default()
    }

    /// Takes in a transform of `/tf` (`is_static` false) or `/tf_static` (true). A frame that
    /// changes parent starts over with the new one, as in tf2.
    pub fn insert(&mut self, t: &TransformStamped, is_static: bool) -> Result<(), TfInputError> {
        let parent = t.header.frame_id.trim_start_matches('/').to_string();
        let child = t.child_frame_id.trim_start_matches('/').to_string();
        if parent.is_empty() || child.is_empty() {
            return Err(TfInputError::EmptyFrame { parent, child });
        }
        if parent == child {
            return Err(TfInputError::SelfLoop(child));
        }
        let Some(pose) = isometry(&t.transform) else {
            return Err(TfInputError::NotFinite { parent, child });
        };
        let time = t.header.stamp.as_secs_f64();
        if !is_static {
            // older than anything kept: not a late sample but a clock that jumped back (a
            // simulator's reset): the dynamic transforms start over, as tf2's listener clears
            // its buffer when time jumps back
            if self.newest.is_some_and(|newest| time < newest - CACHE_SECONDS) {
                self.edges.retain(|_, e| e.is_static);
                self.newest = None;
            }
            self.newest = Some(self.newest.map_or(time, |n| n.max(time)));
        }
        if !self.edges.contains_key(&child) && self.edges.len() >= MAX_FRAMES {
            // frames no longer published make room; the rest stay
            let newest = self.newest.unwrap_or(time);
            self.edges.retain(|_, e| e.is_static || e.samples.back().is_some_and(|(t, _)| *t >= newest - CACHE_SECONDS));
            if self.edges.len() >= MAX_FRAMES {
                return Err(TfInputError::TooManyFrames(child));
            }
        }
        let edge = self.edges.entry(child).or_insert_with(|| Edge { parent: parent.clone(), samples: VecDeque::new(), is_static });
        if edge.parent != parent || edge.is_static != is_static || is_static {
            *edge = Edge { parent, samples: VecDeque::new(), is_static };
        }
        // samples are kept in time order; one out of order is put in its place
        let at = edge.samples.iter().rposition(|(t, _)| *t <= time).map_or(0, |i| i + 1);
        if at > 0 && edge.samples[at - 1].0 == time {
            edge.samples[at - 1].1 = pose;
        } else {
            edge.samples.insert(at, (time, pose));
        }
        let newest = edge.samples.back().map_or(time, |(t, _)| *t);
        while edge.samples.len() > MAX_SAMPLES || edge.samples.front().is_some_and(|(t, _)| *t < newest - CACHE_SECONDS) {
            edge.samples.pop_front();
        }
        Ok(())
    }

    /// Frames known.
    pub fn frames(&self) -> usize {
        self.edges.len()
    }

    /// The pose of `source` in `target` at `time` (points in `source` to points in `target`).
    /// A dynamic edge newer than `time` by no sample is taken at its newest sample when that is
    /// at most `tolerance` seconds older than `time`. An unset `time` (zero) asks for the newest
    /// sample of each edge (tf2's time 0 is the latest time all edges share: close, for edges
    /// published together).
    pub fn lookup(&self, target: &str, source: &str, time: Time, tolerance: f64) -> Result<Isometry3<f64>, TfError> {
        let (target, source) = (target.trim_start_matches('/'), source.trim_start_matches('/'));
        if target == source {
            return Ok(Isometry3::identity());
        }
        let up_from_source = self.chain(source)?;
        let up_from_target = self.chain(target)?;
        // the first frame above the source (itself included) that is also above the target
        let common = up_from_source
            .iter()
            .position(|f| up_from_target.contains(f))
            .ok_or_else(|| TfError::NotConnected { target: target.into(), child: source.into() })?;
        let time = (time != Time::default()).then(|| time.as_secs_f64());
        let to_common = |chain: &[String], until: &str| -> Result<Isometry3<f64>, TfError> {
            let mut pose = Isometry3::identity();
            for child in chain.iter().take_while(|f| f.as_str() != until) {
                pose = self.edge_at(child, time, tolerance)? * pose;
            }
            Ok(pose)
        };
        let root = &up_from_source[common];
        let source_in_common = to_common(&up_from_source, root)?;
        let target_in_common = to_common(&up_from_target, root)?;
        Ok(target_in_common.inverse() * source_in_common)
    }

    /// The frame and those above it, itself first (just itself when unknown or in a loop).
    pub fn ancestors(&self, frame: &str) -> Vec<String> {
        self.chain(frame.trim_start_matches('/')).unwrap_or_else(|_| vec![frame.to_string()])
    }

    /// The frame and those above it, itself first.
    fn chain(&self, frame: &str) -> Result<Vec<String>, TfError> {
        let mut chain = vec![frame.to_string()];
        if !self.edges.contains_key(frame) && !self.edges.values().any(|e| e.parent == frame) {
            return Err(TfError::UnknownFrame(frame.into()));
        }
        while let Some(edge) = self.edges.get(chain.last().expect("never empty")) {
            if chain.len() > MAX_DEPTH || chain.contains(&edge.parent) {
                return Err(TfError::Loop(frame.into()));
            }
            chain.push(edge.parent.clone());
        }
        Ok(chain)
    }

    /// The pose of `child` in its parent at `time` (None: the newest).
    fn edge_at(&self, child: &str, time: Option<f64>, tolerance: f64) -> Result<Isometry3<f64>, TfError> {
        let edge = &self.edges[child];
        let (Some(&(oldest, first)), Some(&(newest, last))) = (edge.samples.front(), edge.samples.back()) else {
            return Err(TfError::UnknownFrame(child.into()));
        };
        let Some(time) = time.filter(|_| !edge.is_static) else { return Ok(last) };
        let names = || (edge.parent.clone(), child.to_string());
        if time >= newest {
            if time - newest <= tolerance {
                return Ok(last);
            }
            let (parent, child) = names();
            return Err(TfError::Stale { parent, child, late: time - newest, newest });
        }
        if time < oldest {
            let (parent, child) = names();
            return Err(TfError::TooOld { parent, child, wanted: time, oldest });
        }
        if time == oldest {
            return Ok(first);
        }
        let after = edge.samples.partition_point(|(t, _)| *t < time);
        let ((t0, a), (t1, b)) = (edge.samples[after - 1], edge.samples[after]);
        let share = if t1 > t0 { (time - t0) / (t1 - t0) } else { 1.0 };
        Ok(a.lerp_slerp(&b, share))
    }
}

/// A message's transform as an isometry, or None when a number is not finite. A rotation of
/// zero length is taken as none, as tf2 warns and does.
pub fn isometry(t: &Transform) -> Option<Isometry3<f64>> {
    let (v, q) = (t.translation, t.rotation);
    if ![v.x, v.y, v.z, q.x, q.y, q.z, q.w].iter().all(|x| x.is_finite()) {
        return None;
    }
    Some(Isometry3::from_parts(Translation3::new(v.x, v.y, v.z), q.rotation()))
}

/// The message form of an isometry.
pub fn transform(pose: &Isometry3<f64>) -> Transform {
    let (v, q) = (pose.translation.vector, pose.rotation);
    Transform { translation: Vector3 { x: v.x, y: v.y, z: v.z }, rotation: q.into() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::msgs::Header;
    use nalgebra::{Point3, Vector3 as V};

    fn stamped(parent: &str, child: &str, sec: i32, pose: Isometry3<f64>) -> TransformStamped {
        TransformStamped {
            header: Header { stamp: Time { sec, nanosec: 0 }, frame_id: parent.into() },
            child_frame_id: child.into(),
            transform: transform(&pose),
        }
    }

    fn at(x: f64, y: f64, yaw: f64) -> Isometry3<f64> {
        Isometry3::new(V::new(x, y, 0.0), V::z() * yaw)
    }

    #[test]
    fn a_chain_composes_and_inverts() {
        let mut tf = TfBuffer::new();
        tf.insert(&stamped("map", "odom", 10, at(1.0, 2.0, std::f64::consts::FRAC_PI_2)), false).unwrap();
        tf.insert(&stamped("odom", "base_link", 10, at(3.0, 0.0, 0.0)), false).unwrap();
        tf.insert(&stamped("base_link", "camera", 0, at(0.5, 0.0, 0.0)), true).unwrap();
        let t = Time { sec: 10, nanosec: 0 };
        let camera_in_map = tf.lookup("map", "camera", t, 0.0).unwrap();
        // odom is turned a quarter left: base_link 3 m along odom's x is 3 m along map's y
        let p = camera_in_map * Point3::origin();
        assert!((p - Point3::new(1.0, 5.5, 0.0)).norm() < 1e-9, "{p}");
        let back = tf.lookup("camera", "map", t, 0.0).unwrap();
        assert!(((back * camera_in_map).translation.vector).norm() < 1e-9);
        // siblings through their common parent
        tf.insert(&stamped("odom", "wheel", 10, at(3.0, 1.0, 0.0)), false).unwrap();
        let wheel_in_base = tf.lookup("base_link", "wheel", t, 0.0).unwrap() * Point3::origin();
        assert!((wheel_in_base - Point3::new(0.0, 1.0, 0.0)).norm() < 1e-9, "{wheel_in_base}");
    }

    #[test]
    fn dynamic_edges_interpolate_and_refuse_stale_or_unknown_times() {
        let mut tf = TfBuffer::new();
        tf.insert(&stamped("map", "base_link", 10, at(0.0, 0.0, 0.0)), false).unwrap();
        tf.insert(&stamped("map", "base_link", 12, at(2.0, 0.0, 0.0)), false).unwrap();
        let mid = tf.lookup("map", "base_link", Time { sec: 11, nanosec: 0 }, 0.0).unwrap();
        assert!((mid.translation.x - 1.0).abs() < 1e-9);
        let stale = tf.lookup("map", "base_link", Time { sec: 13, nanosec: 0 }, 0.5).unwrap_err();
        assert!(matches!(&stale, TfError::Stale { parent, child, .. } if parent == "map" && child == "base_link"), "{stale}");
        assert!(stale.to_string().contains("base_link"));
        let within = tf.lookup("map", "base_link", Time { sec: 13, nanosec: 0 }, 1.5).unwrap();
        assert!((within.translation.x - 2.0).abs() < 1e-9);
        assert!(matches!(tf.lookup("map", "base_link", Time { sec: 9, nanosec: 0 }, 0.0), Err(TfError::TooOld { .. })));
        assert!(matches!(tf.lookup("map", "camera", Time::default(), 0.0), Err(TfError::UnknownFrame(f)) if f == "camera"));
        tf.insert(&stamped("world", "other", 10, at(0.0, 0.0, 0.0)), false).unwrap();
        assert!(matches!(tf.lookup("map", "other", Time::default(), 0.0), Err(TfError::NotConnected { .. })));
        // time zero: the newest
        assert!((tf.lookup("map", "base_link", Time::default(), 0.0).unwrap().translation.x - 2.0).abs() < 1e-9);
    }

    #[test]
    fn old_samples_are_forgotten_and_bad_transforms_refused() {
        let mut tf = TfBuffer::new();
        for sec in 0..100 {
            tf.insert(&stamped("map", "base_link", sec, at(sec as f64, 0.0, 0.0)), false).unwrap();
        }
        assert!(tf.edges["base_link"].samples.len() <= CACHE_SECONDS as usize + 1);
        let mut nan = stamped("map", "base_link", 100, at(0.0, 0.0, 0.0));
        nan.transform.translation.x = f64::NAN;
        assert!(matches!(tf.insert(&nan, false), Err(TfInputError::NotFinite { .. })));
        assert!(matches!(tf.insert(&stamped("a", "a", 1, at(0.0, 0.0, 0.0)), false), Err(TfInputError::SelfLoop(_))));
        assert!(matches!(tf.insert(&stamped("", "a", 1, at(0.0, 0.0, 0.0)), false), Err(TfInputError::EmptyFrame { .. })));
        for i in 0..MAX_FRAMES + 5 {
            let _ = tf.insert(&stamped("map", &format!("f{i}"), 1, at(0.0, 0.0, 0.0)), false);
        }
        assert_eq!(tf.frames(), MAX_FRAMES);
    }

    #[test]
    fn a_clock_that_jumps_back_starts_the_dynamic_transforms_over_and_stale_frames_make_room() {
        let mut tf = TfBuffer::new();
        tf.insert(&stamped("base_link", "camera", 0, at(0.5, 0.0, 0.0)), true).unwrap();
        tf.insert(&stamped("map", "base_link", 100, at(1.0, 0.0, 0.0)), false).unwrap();
        // a simulator reset: time 3 after 100
        tf.insert(&stamped("map", "base_link", 3, at(2.0, 0.0, 0.0)), false).unwrap();
        let now = tf.lookup("map", "camera", Time { sec: 3, nanosec: 0 }, 0.0).unwrap();
        assert!((now.translation.x - 2.5).abs() < 1e-9, "the new time's pose, with the static edge kept");
        // frames of long ago make room for new ones
        let mut tf = TfBuffer::new();
        for i in 0..MAX_FRAMES {
            tf.insert(&stamped("map", &format!("old{i}"), 1, at(0.0, 0.0, 0.0)), false).unwrap();
        }
        tf.insert(&stamped("map", "base_link", 20, at(0.0, 0.0, 0.0)), false).unwrap();
        assert_eq!(tf.frames(), 1);
    }

    #[test]
    fn a_loop_is_an_error_not_a_hang() {
        let mut tf = TfBuffer::new();
        tf.insert(&stamped("a", "b", 1, at(0.0, 0.0, 0.0)), true).unwrap();
        tf.insert(&stamped("b", "c", 1, at(0.0, 0.0, 0.0)), true).unwrap();
        tf.insert(&stamped("c", "a", 1, at(0.0, 0.0, 0.0)), true).unwrap();
        assert!(matches!(tf.lookup("a", "x", Time::default(), 0.0), Err(TfError::UnknownFrame(_))));
        assert!(matches!(tf.lookup("c", "b", Time::default(), 0.0), Err(TfError::Loop(_))));
    }
}
