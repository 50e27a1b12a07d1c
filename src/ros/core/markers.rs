//! What the node draws for RViz: the candidate regions and the frontiers.

use super::super::msgs::{ColorRgba, Header, Marker, MarkerArray, Point, Pose, Quaternion, RegionSubgoal, Vector3 as Scale};
use crate::exploration::Frontier;

/// One sphere per candidate region (green for the best, shading to red) with its label and
/// score above it; the first marker clears the previous set.
pub fn region_markers(subgoal: &RegionSubgoal) -> MarkerArray {
    let header = subgoal.header.clone();
    let mut markers = vec![Marker { header: header.clone(), ns: "srgnav_regions".into(), action: Marker::DELETEALL, ..Marker::default() }];
    let n = subgoal.candidates.len().max(1) as f32;
    for (i, c) in subgoal.candidates.iter().enumerate() {
        let rank = i as f32 / n;
        let at = |z: f64| Pose { position: Point { z, ..c.centroid }, orientation: Quaternion::default() };
        let base = Marker { header: header.clone(), ns: "srgnav_regions".into(), action: Marker::ADD, ..Marker::default() };
        markers.push(Marker {
            id: 2 * i as i32,
            kind: Marker::SPHERE,
            pose: at(c.centroid.z),
            scale: Scale { x: 0.6, y: 0.6, z: 0.6 },
            color: ColorRgba { r: rank, g: 1.0 - rank, b: 0.1, a: 0.8 },
            ..base.clone()
        });
        markers.push(Marker {
            id: 2 * i as i32 + 1,
            kind: Marker::TEXT_VIEW_FACING,
            pose: at(c.centroid.z + 0.8),
            scale: Scale { x: 0.0, y: 0.0, z: 0.35 },
            color: ColorRgba { r: 1.0, g: 1.0, b: 1.0, a: 1.0 },
            text: format!("{} {:+.2}", c.label, c.score),
            ..base
        });
    }
    MarkerArray { markers }
}

/// One flat cylinder per frontier, wider for a longer one; the one headed for (the first of a
/// decision's frontiers) is purple, the others grey. The first marker clears the previous set.
pub fn frontier_markers(frontiers: &[Frontier], header: &Header) -> MarkerArray {
    let mut markers =
        vec![Marker { header: header.clone(), ns: "srgnav_frontiers".into(), action: Marker::DELETEALL, ..Marker::default() }];
    for (i, f) in frontiers.iter().enumerate() {
        let chosen = i == 0;
        let width = (0.2 + 0.05 * f.size as f64).min(2.0);
        markers.push(Marker {
            header: header.clone(),
            ns: "srgnav_frontiers".into(),
            id: i as i32,
            kind: Marker::CYLINDER,
            action: Marker::ADD,
            pose: Pose { position: Point { x: f.centroid[0], y: f.centroid[1], z: 0.05 }, orientation: Quaternion::default() },
            scale: Scale { x: width, y: width, z: 0.1 },
            color: if chosen { ColorRgba { r: 0.55, g: 0.15, b: 0.8, a: 0.9 } } else { ColorRgba { r: 0.6, g: 0.6, b: 0.6, a: 0.6 } },
            ..Marker::default()
        });
    }
    MarkerArray { markers }
}
