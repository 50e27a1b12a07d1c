//! Seeded generator of plausible single-level homes, in two layouts ([`LayoutKind`]):
//!
//! - `home` (the default): an open-plan public zone of living room, dining room and kitchen,
//!   rooms that open off those, and bedrooms and bathrooms along corridors (`home.rs`);
//! - `hub`, the first layout: every room opens off one hallway or living room (`hub.rs`).
//!
//! Objects are drawn from the per-region priors in `config/house_priors.yaml`. Every room is
//! a rectangle with walls on all sides and gaps in them (doors, or wide open-plan openings);
//! the navigation graph is a grid in each room joined through waypoints in the gaps. See
//! `docs/house-generator.md`.

mod home;
mod hub;

use super::{Aabb, NavGraph, Object, Point, Region, Scene, Wall, Waypoint};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The priors file shipped in `config/`, built in so the generator works without it.
pub const DEFAULT_PRIORS_YAML: &str = include_str!("../../../config/house_priors.yaml");

const DOOR_WIDTH: f64 = 0.9;
const WALL_HEIGHT: f64 = 2.5;
const GRID_SPACING: f64 = 1.0;
const GRID_INSET: f64 = 0.5;
/// How the rooms of a house are arranged.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LayoutKind {
    /// Public zone, rooms off rooms, corridors.
    #[default]
    Home,
    /// Every room off one hub: the first layout, kept to reproduce earlier results.
    Hub,
}

impl LayoutKind {
    pub const ALL: [LayoutKind; 2] = [LayoutKind::Home, LayoutKind::Hub];

    pub fn name(self) -> &'static str {
        match self {
            LayoutKind::Home => "home",
            LayoutKind::Hub => "hub",
        }
    }

    /// Rooms per house this layout builds, corridors and hub included.
    pub fn room_range(self) -> (usize, usize) {
        match self {
            LayoutKind::Home => (6, 24),
            LayoutKind::Hub => (4, 20),
        }
    }
}

impl std::str::FromStr for LayoutKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        LayoutKind::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| format!("unknown layout `{s}` (expected `home` or `hub`)"))
    }
}

/// Object and layout priors (`config/house_priors.yaml`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HousePriors {
    pub version: u32,
    pub object_sizes: BTreeMap<String, [f64; 3]>,
    pub regions: BTreeMap<String, RegionPrior>,
    pub layout: LayoutPrior,
    /// The `home` layout's zones.
    pub home: HomePrior,
}

/// How the `home` layout puts a house together.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HomePrior {
    /// Rooms every house has (the first is the public row's first room).
    pub always: Vec<String>,
    /// The public row, in order along it.
    pub public: Vec<String>,
    /// Chance that two neighbouring public rooms open into each other (open plan).
    pub open_plan: f64,
    /// Rooms that open off another room, when the house has that room.
    pub off: BTreeMap<String, String>,
    /// Rooms along one corridor before another corridor continues it.
    pub rooms_per_corridor: usize,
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
        self.check_home(known)
    }

    fn check_home(&self, known: impl Fn(String, &str) -> Result<(), (String, String)>) -> Result<(), (String, String)> {
        let home = &self.home;
        known("home (corridors are hallways)".into(), "hallway")?;
        for label in home.always.iter().chain(&home.public) {
            known("home.always / home.public".into(), label)?;
        }
        match (home.public.first(), home.always.first()) {
            (Some(first), Some(always)) if first == always => {}
            _ => return Err(("home.always".into(), "must start with the first room of home.public".into())),
        }
        if !(0.0..=1.0).contains(&home.open_plan) {
            return Err(("home.open_plan".into(), "must be within 0..1".into()));
        }
        for (label, parent) in &home.off {
            known(format!("home.off.{label}"), label)?;
            known(format!("home.off.{label}"), parent)?;
        }
        if home.rooms_per_corridor == 0 {
            return Err(("home.rooms_per_corridor".into(), "must be at least 1".into()));
        }
        Ok(())
    }
}

/// A room count outside the layout's [`LayoutKind::room_range`].
#[derive(Debug, thiserror::Error)]
#[error("rooms {min}..={max}: the {} layout builds houses of {} to {} rooms, with min <= max", layout.name(), layout.room_range().0, layout.room_range().1)]
pub struct RoomRangeError {
    pub min: usize,
    pub max: usize,
    pub layout: LayoutKind,
}

/// Generates one house from `seed` in `layout`, with a room count (corridors and hub
/// included) drawn from `rooms`. The same priors, seed, range and layout always give the same
/// house. Hub houses are named `house_<seed>`, as they always were; home houses `home_<seed>`.
pub fn generate_house(priors: &HousePriors, seed: u64, rooms: (usize, usize), layout: LayoutKind) -> Result<Scene, RoomRangeError> {
    let (min, max) = rooms;
    let (lo, hi) = layout.room_range();
    if min < lo || max > hi || min > max {
        return Err(RoomRangeError { min, max, layout });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let room_count = rng.random_range(min..=max);
    let (mut scene, plan) = lay_out_house(priors, seed, room_count, layout, &mut rng);
    scene.objects = place_objects(priors, &plan, &mut rng);
    debug_assert!(scene.validate().is_ok());
    Ok(scene)
}

/// What scanned homes' regions hold, by region class, for houses with real contents.
#[derive(Clone, Debug, Default)]
pub struct RealContents {
    /// Region class -> the contents (class -> instances) of every region of it.
    by_class: BTreeMap<String, Vec<BTreeMap<String, u64>>>,
    /// The contents of the regions with no class (unknown rooms, ties).
    unlabelled: Vec<BTreeMap<String, u64>>,
    /// Each home's number of regions: the room counts houses follow.
    room_counts: Vec<usize>,
}

impl RealContents {
    /// The regions of `homes`.
    pub fn of<'a>(homes: impl IntoIterator<Item = &'a super::hm3dsem::Home>) -> RealContents {
        let mut contents = RealContents::default();
        for home in homes {
            contents.room_counts.push(home.regions.len());
            for region in &home.regions {
                match &region.proposal {
                    Some(class) => contents.by_class.entry(class.clone()).or_default().push(region.objects.clone()),
                    None => contents.unlabelled.push(region.objects.clone()),
                }
            }
        }
        contents
    }

    pub fn is_empty(&self) -> bool {
        self.room_counts.is_empty()
    }
}

/// Generates one house from `seed` in `layout` whose rooms hold what real regions hold: its
/// room count is a home's of `real` (drawn by the seed, within the layout's range), and each
/// room takes the objects, classes and counts, of a real region of its class drawn by the seed
/// (a room of a class no real region has, of a region with no class), placed by the
/// generator's rules. Named `<layout name>_<seed>_real`. `None` when `real` is empty.
pub fn generate_house_with_contents(priors: &HousePriors, seed: u64, layout: LayoutKind, real: &RealContents) -> Option<Scene> {
    if real.is_empty() {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (lo, hi) = layout.room_range();
    let room_count = real.room_counts[rng.random_range(0..real.room_counts.len())].clamp(lo, hi);
    let (mut scene, plan) = lay_out_house(priors, seed, room_count, layout, &mut rng);
    let mut objects = Vec::new();
    for (room, (rect, label)) in plan.rects.iter().zip(&plan.labels).enumerate() {
        let pool = real.by_class.get(label).filter(|p| !p.is_empty()).unwrap_or(&real.unlabelled);
        let Some(contents) = (!pool.is_empty()).then(|| &pool[rng.random_range(0..pool.len())]) else { continue };
        for (category, &count) in contents {
            // a class the priors give no size has no box to place (the name map keeps only sized ones)
            let Some(&size) = priors.object_sizes.get(category) else { continue };
            for _ in 0..count {
                place_one(category, size, rect, room, &mut rng, &mut objects);
            }
        }
    }
    scene.objects = objects;
    scene.name = format!("{}_real", scene.name);
    scene.source = format!("{},contents=real-regions", scene.source);
    debug_assert!(scene.validate().is_ok());
    Some(scene)
}

/// The rooms of a house of `room_count` rooms, with no objects yet, and its plan.
fn lay_out_house<R: Rng>(priors: &HousePriors, seed: u64, room_count: usize, layout: LayoutKind, rng: &mut R) -> (Scene, Layout) {
    // hub houses keep the names and sources they always had, so earlier results reproduce
    let (name, source, plan) = match layout {
        LayoutKind::Hub => {
            let plan = hub::plan_rooms(priors, room_count, rng);
            (format!("house_{seed:06}"), format!("generated:seed={seed}"), hub::lay_out(priors, &plan, rng))
        }
        LayoutKind::Home => {
            (format!("home_{seed:06}"), format!("generated:layout=home,seed={seed}"), home::lay_out(priors, room_count, rng))
        }
    };
    let scene = Scene { name, source, regions: plan.regions(), objects: Vec::new(), nav: plan.nav_graph(), walls: plan.walls() };
    (scene, plan)
}

pub(super) fn pick_weighted<'a, R: Rng>(rng: &mut R, options: &[(&'a str, f64)]) -> Option<&'a str> {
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
    /// The gap's width: [`DOOR_WIDTH`] for a door, more for an open-plan opening.
    width: f64,
    /// The room entered through the door (it owns the door waypoint) and the room it opens from.
    rooms: [usize; 2],
}

impl Door {
    /// Where the navigation graph crosses the gap: its centre for a door, about every
    /// [`GRID_SPACING`] along an opening, clear of its ends.
    fn crossings(&self) -> Vec<[f64; 2]> {
        let usable = self.width - DOOR_WIDTH;
        let count = if usable <= 0.0 { 1 } else { 1 + (usable / GRID_SPACING).round() as usize };
        (0..count)
            .map(|j| {
                let offset = if count == 1 { 0.0 } else { -usable / 2.0 + usable * j as f64 / (count - 1) as f64 };
                if self.wall_along_x { [self.at[0] + offset, self.at[1]] } else { [self.at[0], self.at[1] + offset] }
            })
            .collect()
    }
}

struct Layout {
    labels: Vec<String>,
    rects: Vec<Rect>,
    doors: Vec<Door>,
}

fn draw<R: Rng>(rng: &mut R, [lo, hi]: [f64; 2]) -> f64 {
    if hi > lo { rng.random_range(lo..=hi) } else { lo }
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
                let mut gaps: Vec<(f64, f64)> = self
                    .doors
                    .iter()
                    .filter(|d| d.wall_along_x == along_x)
                    .map(|d| if along_x { (d.at[1], d.at[0], d.width) } else { (d.at[0], d.at[1], d.width) })
                    .filter(|(on, along, _)| (on - line).abs() < 1e-9 && *along > from && *along < to)
                    .map(|(_, along, width)| (along, width))
                    .collect();
                gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
                let mut start = from;
                let point = |along: f64| if along_x { [along, line] } else { [line, along] };
                for (gap, width) in gaps {
                    let (gap_start, gap_end) = (gap - width / 2.0, gap + width / 2.0);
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
            let crossings = door.crossings();
            for (j, at) in crossings.iter().enumerate() {
                let door_index = nav.waypoints.len();
                let position = Point::new(at[0], at[1], 0.0);
                let name = if crossings.len() == 1 { format!("door_{k}") } else { format!("door_{k}_{j}") };
                nav.waypoints.push(Waypoint { name, position, region: door.rooms[0] });
                for room in door.rooms {
                    let mut nearest: Vec<(f64, usize)> =
                        room_waypoints[room].iter().map(|&w| ((nav.waypoints[w].position - position).norm(), w)).collect();
                    nearest.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    for &(_, w) in nearest.iter().take(2) {
                        nav.edges.push([door_index, w]);
                    }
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
                place_one(&prior.category, size, rect, room, rng, &mut objects);
            }
        }
    }
    objects
}

/// Places one object of `category` at a random spot of room `room` (`rect`), clear of its
/// walls by half its size and 0.1 m.
fn place_one<R: Rng>(category: &str, size: [f64; 3], rect: &Rect, room: usize, rng: &mut R, objects: &mut Vec<Object>) {
    let margin = 0.1 + size[0].max(size[1]) / 2.0;
    let along = |lo: f64, hi: f64, rng: &mut R| {
        if hi - lo > 2.0 * margin { rng.random_range(lo + margin..hi - margin) } else { (lo + hi) / 2.0 }
    };
    let x = along(rect.x0, rect.x1, rng);
    let y = along(rect.y0, rect.y1, rng);
    objects.push(Object {
        id: objects.len(),
        category: category.to_owned(),
        position: Point::new(x, y, size[2] / 2.0),
        size,
        region: room,
        yaw: 0.0,
    });
}

/// Generates `count` houses with seeds `first_seed`, `first_seed + 1`, ...
pub fn generate_corpus(
    priors: &HousePriors,
    first_seed: u64,
    count: usize,
    rooms: (usize, usize),
    layout: LayoutKind,
) -> Result<Vec<Scene>, RoomRangeError> {
    (0..count as u64).map(|i| generate_house(priors, first_seed + i, rooms, layout)).collect()
}
