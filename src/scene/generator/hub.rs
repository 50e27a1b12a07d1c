//! The `hub` layout, srgnav's first: a hallway or living room runs along x and every room
//! opens off its two long sides, apart from closets and en-suite bathrooms off bedrooms and a
//! dining room beside the kitchen. Kept so that results on it can be reproduced.

use super::{DOOR_WIDTH, Door, HousePriors, Layout, Rect, draw, pick_weighted};
use rand::Rng;

/// A room to build: its label and how it connects.
#[derive(Clone, Debug)]
pub(super) struct PlannedRoom {
    label: String,
    /// Opens off this room (an index into the plan) instead of the hub.
    attached_to: Option<usize>,
    /// Placed right after this room along the hub, with a door between them.
    beside: Option<usize>,
}

/// The room list: index 0 is the hub, then the fixed rooms, then weighted extras.
pub(super) fn plan_rooms<R: Rng>(priors: &HousePriors, room_count: usize, rng: &mut R) -> Vec<PlannedRoom> {
    let layout = &priors.layout;
    let hubs: Vec<(&str, f64)> = layout.hub.iter().map(|(l, w)| (l.as_str(), *w)).collect();
    let hub = pick_weighted(rng, &hubs).expect("checked: a hub has positive weight");
    let mut labels = vec![hub.to_owned()];
    labels.extend(layout.always.iter().cloned());
    while labels.len() < room_count {
        let count = |label: &str| labels.iter().filter(|l| l.as_str() == label).count();
        let extras_so_far = |label: &str| count(label) - layout.always.iter().filter(|a| *a == label).count();
        // The hub is never repeated: a second hallway or living room would be just more hub.
        let options: Vec<(&str, f64)> = layout
            .extra
            .iter()
            .filter(|(label, extra)| label.as_str() != hub && extras_so_far(label) < extra.max)
            .map(|(label, extra)| (label.as_str(), extra.weight))
            .collect();
        match pick_weighted(rng, &options) {
            Some(label) => labels.push(label.to_owned()),
            None => break,
        }
    }
    labels.truncate(room_count.max(1));
    let mut plan: Vec<PlannedRoom> = labels.into_iter().map(|label| PlannedRoom { label, attached_to: None, beside: None }).collect();
    for i in 1..plan.len() {
        if let Some(attachment) = layout.attached.get(&plan[i].label) {
            let free_parent = (1..plan.len()).find(|&p| {
                p != i && plan[p].label == attachment.to && plan[p].attached_to.is_none() && !plan.iter().any(|r| r.attached_to == Some(p))
            });
            if let (Some(parent), true) = (free_parent, rng.random::<f64>() < attachment.probability) {
                plan[i].attached_to = Some(parent);
            }
        }
    }
    for i in 1..plan.len() {
        let Some(partner_label) = layout.beside.get(&plan[i].label) else { continue };
        if plan[i].attached_to.is_some() {
            continue;
        }
        let partner = (1..plan.len()).find(|&p| {
            p != i && &plan[p].label == partner_label && plan[p].attached_to.is_none() && !plan.iter().any(|r| r.beside == Some(p))
        });
        plan[i].beside = partner;
    }
    plan
}

/// Places the rooms: primaries along the hub's two long sides (always on the shorter side),
/// attached rooms beyond their parent, partners right after each other.
pub(super) fn lay_out<R: Rng>(priors: &HousePriors, plan: &[PlannedRoom], rng: &mut R) -> Layout {
    let size = |label: &str| priors.regions[label].size;
    let hub_depth = draw(rng, size(&plan[0].label)[1]);
    let mut rects = vec![Rect { x0: 0.0, y0: 0.0, x1: 0.0, y1: hub_depth }; plan.len()];
    let mut doors = Vec::new();
    let mut cursor = [0.0_f64; 2]; // x reached on the top (0) and bottom (1) side
    let mut side_of = vec![0usize; plan.len()];
    let primaries: Vec<usize> = (1..plan.len()).filter(|&i| plan[i].attached_to.is_none() && plan[i].beside.is_none()).collect();
    for &first in &primaries {
        let group: Vec<usize> = std::iter::once(first).chain((1..plan.len()).filter(|&j| plan[j].beside == Some(first))).collect();
        let side = if cursor[0] <= cursor[1] { 0 } else { 1 };
        for (k, &room) in group.iter().enumerate() {
            let [width_range, depth_range] = size(&plan[room].label);
            let (width, depth) = (draw(rng, width_range), draw(rng, depth_range));
            let x0 = cursor[side];
            rects[room] = if side == 0 {
                Rect { x0, x1: x0 + width, y0: hub_depth, y1: hub_depth + depth }
            } else {
                Rect { x0, x1: x0 + width, y0: -depth, y1: 0.0 }
            };
            side_of[room] = side;
            cursor[side] += width;
            let door_x = draw(rng, [x0 + DOOR_WIDTH, x0 + width - DOOR_WIDTH]);
            let wall_y = if side == 0 { hub_depth } else { 0.0 };
            doors.push(Door { at: [door_x, wall_y], wall_along_x: true, width: DOOR_WIDTH, rooms: [room, 0] });
            if k > 0 {
                let previous = rects[group[k - 1]];
                let here = rects[room];
                let (lo, hi) = if side == 0 { (here.y0, here.y1.min(previous.y1)) } else { (here.y0.max(previous.y0), here.y1) };
                doors.push(Door { at: [x0, (lo + hi) / 2.0], wall_along_x: false, width: DOOR_WIDTH, rooms: [room, group[k - 1]] });
            }
        }
    }
    for child in 1..plan.len() {
        let Some(parent) = plan[child].attached_to else { continue };
        let [width_range, depth_range] = size(&plan[child].label);
        let p = rects[parent];
        let width = draw(rng, width_range).min(p.x1 - p.x0);
        let depth = draw(rng, depth_range);
        let (rect, wall_y) = if side_of[parent] == 0 {
            (Rect { x0: p.x0, x1: p.x0 + width, y0: p.y1, y1: p.y1 + depth }, p.y1)
        } else {
            (Rect { x0: p.x0, x1: p.x0 + width, y0: p.y0 - depth, y1: p.y0 }, p.y0)
        };
        rects[child] = rect;
        let door_x = if width >= 2.0 * DOOR_WIDTH { draw(rng, [rect.x0 + DOOR_WIDTH, rect.x1 - DOOR_WIDTH]) } else { rect.center()[0] };
        doors.push(Door { at: [door_x, wall_y], wall_along_x: true, width: DOOR_WIDTH, rooms: [child, parent] });
    }
    let hub_min_length = size(&plan[0].label)[0][0];
    rects[0].x1 = cursor[0].max(cursor[1]).max(hub_min_length);
    Layout { labels: plan.iter().map(|p| p.label.clone()).collect(), rects, doors }
}
