//! Seeded generator of plausible single-level homes.
//!
//! A hub (a hallway or a living room) runs along x; rooms open off both of its long sides;
//! some rooms open off another room instead (a closet or en-suite bathroom off a bedroom) or
//! sit beside their partner with a door between (a dining room beside the kitchen). Objects
//! are drawn from the per-region priors in `config/house_priors.yaml`. Every room is a
//! rectangle with walls on all sides and door gaps in them; the navigation graph is a grid in
//! each room joined through waypoints in the doors. See `docs/house-generator.md`.

use super::{Aabb, NavGraph, Object, Point, Region, Scene, Wall, Waypoint};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The priors file shipped in `config/`, built in so the generator works without it.
pub const DEFAULT_PRIORS_YAML: &str = include_str!("../../config/house_priors.yaml");

const DOOR_WIDTH: f64 = 0.9;
const WALL_HEIGHT: f64 = 2.5;
const GRID_SPACING: f64 = 1.0;
const GRID_INSET: f64 = 0.5;
/// Rooms per house the generator supports, hub included.
pub const ROOM_RANGE: (usize, usize) = (4, 20);

/// Object and layout priors (`config/house_priors.yaml`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HousePriors {
    pub version: u32,
    pub object_sizes: BTreeMap<String, [f64; 3]>,
    pub regions: BTreeMap<String, RegionPrior>,
    pub layout: LayoutPrior,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionPrior {
    /// `[[min, max] width, [min, max] depth]`, metres.
    pub size: [[f64; 2]; 2],
    pub objects: Vec<ObjectPrior>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectPrior {
    pub category: String,
    pub probability: f64,
    pub count: [u32; 2],
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayoutPrior {
    pub hub: BTreeMap<String, f64>,
    pub always: Vec<String>,
    pub extra: BTreeMap<String, ExtraRoom>,
    pub attached: BTreeMap<String, Attachment>,
    pub beside: BTreeMap<String, String>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExtraRoom {
    pub weight: f64,
    pub max: usize,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Attachment {
    pub to: String,
    pub probability: f64,
}

/// A priors file that cannot be used: the file, the place in it, and the problem.
#[derive(Debug, thiserror::Error)]
#[error("priors {}: {place}: {problem}", path.display())]
pub struct PriorsError {
    pub path: PathBuf,
    pub place: String,
    pub problem: String,
}

impl HousePriors {
    /// The priors shipped with srgnav.
    pub fn builtin() -> HousePriors {
        HousePriors::from_yaml(DEFAULT_PRIORS_YAML, Path::new("config/house_priors.yaml"))
            .expect("the shipped priors are valid (checked by a test)")
    }

    pub fn load(path: &Path) -> Result<HousePriors, PriorsError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| PriorsError { path: path.into(), place: "file".into(), problem: e.to_string() })?;
        HousePriors::from_yaml(&text, path)
    }

    /// Parses and checks priors; `path` only names them in errors.
    pub fn from_yaml(text: &str, path: &Path) -> Result<HousePriors, PriorsError> {
        let fail = |place: String, problem: String| PriorsError { path: path.into(), place, problem };
        let priors: HousePriors = serde_yaml_ng::from_str(text).map_err(|e| {
            let place = e.location().map(|l| format!("line {}, column {}", l.line(), l.column()));
            fail(place.unwrap_or_else(|| "document".into()), e.to_string())
        })?;
        if priors.version != 1 {
            return Err(fail("version".into(), format!("is {}, this build reads version 1", priors.version)));
        }
        priors.check().map_err(|(place, problem)| fail(place, problem))?;
        Ok(priors)
    }

    fn check(&self) -> Result<(), (String, String)> {
        let probability = |p: f64| (0.0..=1.0).contains(&p);
        for (category, size) in &self.object_sizes {
            if size.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
                return Err((format!("object_sizes.{category}"), "sizes must be positive".into()));
            }
        }
        for (label, region) in &self.regions {
            for (axis, [lo, hi]) in region.size.iter().enumerate() {
                if !(lo.is_finite() && hi.is_finite() && *lo >= 1.5 && lo <= hi) {
                    return Err((format!("regions.{label}.size[{axis}]"), "needs 1.5 <= min <= max (metres)".into()));
                }
            }
            for (i, object) in region.objects.iter().enumerate() {
                let place = format!("regions.{label}.objects[{i}]");
                if !probability(object.probability) {
                    return Err((place, "probability must be within 0..1".into()));
                }
                if object.count[0] == 0 || object.count[0] > object.count[1] {
                    return Err((place, "count must be [min, max] with 1 <= min <= max".into()));
                }
                if !self.object_sizes.contains_key(&object.category) {
                    return Err((place, format!("category `{}` has no entry in object_sizes", object.category)));
                }
            }
        }
        let known = |place: String, label: &str| {
            if self.regions.contains_key(label) { Ok(()) } else { Err((place, format!("region `{label}` has no entry in regions"))) }
        };
        if self.layout.hub.is_empty() || self.layout.hub.values().any(|w| !(w.is_finite() && *w > 0.0)) {
            return Err(("layout.hub".into(), "needs at least one region with a positive weight".into()));
        }
        for label in self.layout.hub.keys() {
            known("layout.hub".into(), label)?;
        }
        for label in &self.layout.always {
            known("layout.always".into(), label)?;
        }
        for (label, extra) in &self.layout.extra {
            known(format!("layout.extra.{label}"), label)?;
            if !(extra.weight.is_finite() && extra.weight >= 0.0) {
                return Err((format!("layout.extra.{label}.weight"), "must be >= 0".into()));
            }
        }
        for (label, attachment) in &self.layout.attached {
            known(format!("layout.attached.{label}"), label)?;
            known(format!("layout.attached.{label}.to"), &attachment.to)?;
            if !probability(attachment.probability) {
                return Err((format!("layout.attached.{label}.probability"), "must be within 0..1".into()));
            }
        }
        for (label, partner) in &self.layout.beside {
            known(format!("layout.beside.{label}"), label)?;
            known(format!("layout.beside.{label}"), partner)?;
        }
        Ok(())
    }
}

/// A room count outside [`ROOM_RANGE`].
#[derive(Debug, thiserror::Error)]
#[error("rooms {min}..={max}: the generator builds houses of {} to {} rooms, with min <= max", ROOM_RANGE.0, ROOM_RANGE.1)]
pub struct RoomRangeError {
    pub min: usize,
    pub max: usize,
}

/// Generates one house from `seed`, with a room count (hub included) drawn from `rooms`.
/// The same priors, seed and range always give the same house.
pub fn generate_house(priors: &HousePriors, seed: u64, rooms: (usize, usize)) -> Result<Scene, RoomRangeError> {
    let (min, max) = rooms;
    if min < ROOM_RANGE.0 || max > ROOM_RANGE.1 || min > max {
        return Err(RoomRangeError { min, max });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let room_count = rng.random_range(min..=max);
    let plan = plan_rooms(priors, room_count, &mut rng);
    let layout = lay_out(priors, &plan, &mut rng);
    let mut scene = Scene {
        name: format!("house_{seed:06}"),
        source: format!("generated:seed={seed}"),
        regions: layout.regions(),
        objects: Vec::new(),
        nav: layout.nav_graph(),
        walls: layout.walls(),
    };
    scene.objects = place_objects(priors, &layout, &mut rng);
    debug_assert!(scene.validate().is_ok());
    Ok(scene)
}

/// A room to build: its label and how it connects.
#[derive(Clone, Debug)]
struct PlannedRoom {
    label: String,
    /// Opens off this room (an index into the plan) instead of the hub.
    attached_to: Option<usize>,
    /// Placed right after this room along the hub, with a door between them.
    beside: Option<usize>,
}

fn pick_weighted<'a, R: Rng>(rng: &mut R, options: &[(&'a str, f64)]) -> Option<&'a str> {
    let total: f64 = options.iter().map(|(_, w)| w).sum();
    if total <= 0.0 {
        return None;
    }
    let mut draw = rng.random::<f64>() * total;
    for (label, weight) in options {
        if draw < *weight {
            return Some(label);
        }
        draw -= weight;
    }
    options.last().map(|(l, _)| *l)
}

/// The room list: index 0 is the hub, then the fixed rooms, then weighted extras.
fn plan_rooms<R: Rng>(priors: &HousePriors, room_count: usize, rng: &mut R) -> Vec<PlannedRoom> {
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

/// An axis-aligned room rectangle.
#[derive(Clone, Copy, Debug)]
struct Rect {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Rect {
    fn center(&self) -> [f64; 2] {
        [(self.x0 + self.x1) / 2.0, (self.y0 + self.y1) / 2.0]
    }
}

/// A door: the gap's centre on a wall line, whether that wall runs along x, and the two rooms.
#[derive(Clone, Copy, Debug)]
struct Door {
    at: [f64; 2],
    wall_along_x: bool,
    /// The room entered through the door (it owns the door waypoint) and the room it opens from.
    rooms: [usize; 2],
}

struct Layout {
    labels: Vec<String>,
    rects: Vec<Rect>,
    doors: Vec<Door>,
}

fn draw<R: Rng>(rng: &mut R, [lo, hi]: [f64; 2]) -> f64 {
    if hi > lo { rng.random_range(lo..=hi) } else { lo }
}

/// Places the rooms: primaries along the hub's two long sides (always on the shorter side),
/// attached rooms beyond their parent, partners right after each other.
fn lay_out<R: Rng>(priors: &HousePriors, plan: &[PlannedRoom], rng: &mut R) -> Layout {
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
            doors.push(Door { at: [door_x, wall_y], wall_along_x: true, rooms: [room, 0] });
            if k > 0 {
                let previous = rects[group[k - 1]];
                let here = rects[room];
                let (lo, hi) = if side == 0 { (here.y0, here.y1.min(previous.y1)) } else { (here.y0.max(previous.y0), here.y1) };
                doors.push(Door { at: [x0, (lo + hi) / 2.0], wall_along_x: false, rooms: [room, group[k - 1]] });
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
        doors.push(Door { at: [door_x, wall_y], wall_along_x: true, rooms: [child, parent] });
    }
    let hub_min_length = size(&plan[0].label)[0][0];
    rects[0].x1 = cursor[0].max(cursor[1]).max(hub_min_length);
    Layout { labels: plan.iter().map(|p| p.label.clone()).collect(), rects, doors }
}

impl Layout {
    fn regions(&self) -> Vec<Region> {
        self.rects
            .iter()
            .zip(&self.labels)
            .enumerate()
            .map(|(id, (r, label))| {
                let [cx, cy] = r.center();
                Region {
                    id,
                    label: label.clone(),
                    level: 0,
                    center: Point::new(cx, cy, WALL_HEIGHT / 2.0),
                    bbox: Aabb { min: Point::new(r.x0, r.y0, 0.0), max: Point::new(r.x1, r.y1, WALL_HEIGHT) },
                    floor_polygon: Some(vec![[r.x0, r.y0], [r.x1, r.y0], [r.x1, r.y1], [r.x0, r.y1]]),
                }
            })
            .collect()
    }

    /// Each room's four sides, cut where a door lies on them.
    fn walls(&self) -> Vec<Wall> {
        let mut walls = Vec::new();
        for r in &self.rects {
            let sides = [(true, r.y0, r.x0, r.x1), (true, r.y1, r.x0, r.x1), (false, r.x0, r.y0, r.y1), (false, r.x1, r.y0, r.y1)];
            for (along_x, line, from, to) in sides {
                let mut gaps: Vec<f64> = self
                    .doors
                    .iter()
                    .filter(|d| d.wall_along_x == along_x)
                    .map(|d| if along_x { (d.at[1], d.at[0]) } else { (d.at[0], d.at[1]) })
                    .filter(|(on, along)| (on - line).abs() < 1e-9 && *along > from && *along < to)
                    .map(|(_, along)| along)
                    .collect();
                gaps.sort_by(f64::total_cmp);
                let mut start = from;
                let point = |along: f64| if along_x { [along, line] } else { [line, along] };
                for gap in gaps {
                    let (gap_start, gap_end) = (gap - DOOR_WIDTH / 2.0, gap + DOOR_WIDTH / 2.0);
                    if gap_start > start {
                        walls.push(Wall { from: point(start), to: point(gap_start) });
                    }
                    start = gap_end.max(start);
                }
                if to > start {
                    walls.push(Wall { from: point(start), to: point(to) });
                }
            }
        }
        walls
    }

    /// A grid of waypoints in each room, 8-connected, and one waypoint in each door joined to
    /// the two nearest grid waypoints on each side.
    fn nav_graph(&self) -> NavGraph {
        let mut nav = NavGraph::default();
        let mut room_waypoints: Vec<Vec<usize>> = Vec::new();
        for (room, r) in self.rects.iter().enumerate() {
            let xs = grid_line(r.x0, r.x1);
            let ys = grid_line(r.y0, r.y1);
            let first = nav.waypoints.len();
            for (j, y) in ys.iter().enumerate() {
                for (i, x) in xs.iter().enumerate() {
                    nav.waypoints.push(Waypoint { name: format!("r{room}_{i}_{j}"), position: Point::new(*x, *y, 0.0), region: room });
                }
            }
            let at = |i: usize, j: usize| first + j * xs.len() + i;
            for j in 0..ys.len() {
                for i in 0..xs.len() {
                    for (di, dj) in [(1, 0), (0, 1), (1, 1)] {
                        if i + di < xs.len() && j + dj < ys.len() {
                            nav.edges.push([at(i, j), at(i + di, j + dj)]);
                        }
                    }
                    if i + 1 < xs.len() && j > 0 {
                        nav.edges.push([at(i + 1, j - 1), at(i, j)]);
                    }
                }
            }
            room_waypoints.push((first..nav.waypoints.len()).collect());
        }
        for (k, door) in self.doors.iter().enumerate() {
            let door_index = nav.waypoints.len();
            let position = Point::new(door.at[0], door.at[1], 0.0);
            nav.waypoints.push(Waypoint { name: format!("door_{k}"), position, region: door.rooms[0] });
            for room in door.rooms {
                let mut nearest: Vec<(f64, usize)> =
                    room_waypoints[room].iter().map(|&w| ((nav.waypoints[w].position - position).norm(), w)).collect();
                nearest.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                for &(_, w) in nearest.iter().take(2) {
                    nav.edges.push([door_index, w]);
                }
            }
        }
        nav
    }
}

/// Grid coordinates across `[lo, hi]`, about [`GRID_SPACING`] apart, [`GRID_INSET`] from the walls.
fn grid_line(lo: f64, hi: f64) -> Vec<f64> {
    let (a, b) = (lo + GRID_INSET, hi - GRID_INSET);
    if b <= a {
        return vec![(lo + hi) / 2.0];
    }
    let steps = ((b - a) / GRID_SPACING).round().max(1.0) as usize;
    (0..=steps).map(|s| a + (b - a) * s as f64 / steps as f64).collect()
}

fn place_objects<R: Rng>(priors: &HousePriors, layout: &Layout, rng: &mut R) -> Vec<Object> {
    let mut objects = Vec::new();
    for (room, (rect, label)) in layout.rects.iter().zip(&layout.labels).enumerate() {
        for prior in &priors.regions[label].objects {
            if rng.random::<f64>() >= prior.probability {
                continue;
            }
            let count = rng.random_range(prior.count[0]..=prior.count[1]);
            let size = priors.object_sizes[&prior.category];
            for _ in 0..count {
                let margin = 0.1 + size[0].max(size[1]) / 2.0;
                let along = |lo: f64, hi: f64, rng: &mut R| {
                    if hi - lo > 2.0 * margin { rng.random_range(lo + margin..hi - margin) } else { (lo + hi) / 2.0 }
                };
                let x = along(rect.x0, rect.x1, rng);
                let y = along(rect.y0, rect.y1, rng);
                objects.push(Object {
                    id: objects.len(),
                    category: prior.category.clone(),
                    position: Point::new(x, y, size[2] / 2.0),
                    size,
                    region: room,
                });
            }
        }
    }
    objects
}

/// Generates `count` houses with seeds `first_seed`, `first_seed + 1`, ...
pub fn generate_corpus(priors: &HousePriors, first_seed: u64, count: usize, rooms: (usize, usize)) -> Result<Vec<Scene>, RoomRangeError> {
    (0..count as u64).map(|i| generate_house(priors, first_seed + i, rooms)).collect()
}
