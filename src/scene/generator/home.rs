//! The `home` layout: zones as most homes have them, so that where a room lies and what it
//! opens onto carry meaning.
//!
//! - The public zone is a row along +x from x = 0: living room, dining room, kitchen (those
//!   the house has). Neighbours open into each other across most of their shared wall (open
//!   plan, with the priors' chance) or through a door.
//! - Rooms open off other rooms (`home.off`): a family room or an entryway off the living
//!   room, a laundry room or a garage off the kitchen, a toilet off the entryway. Each child
//!   lies beyond its parent's north or south wall, within the parent's width.
//! - The private zone lies along one or more corridors (hallways) running -x from the living
//!   room's west wall, each continuing the last: bedrooms, bathrooms, offices and the rest on
//!   both sides, closets and en-suite bathrooms off the bedrooms.
//!
//! Every descendant of a room stays within that room's x span, on its own side, so rooms
//! never overlap: the public zone and its children lie at x >= 0, the corridors at x < 0.

use super::{DOOR_WIDTH, Door, HousePriors, Layout, Rect, draw, pick_weighted};
use rand::Rng;
use std::collections::{BTreeMap, VecDeque};

/// Narrowest room the layout makes, metres (the priors' smallest width).
const MIN_WIDTH: f64 = 1.5;
/// An opening stops this short of each end of the shared wall, metres.
const OPENING_INSET: f64 = 0.3;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Side {
    North,
    South,
}

/// The room list: what each room is and where it goes.
#[derive(Clone, Debug, PartialEq)]
enum Place {
    /// In the public row, in this order.
    Public,
    /// Off another room of the plan (an index into it).
    Off(usize),
    /// Along a corridor.
    Corridor,
}

/// Rooms being placed: rectangles, doors, and how much of each wall side children have used.
struct Plan {
    labels: Vec<String>,
    rects: Vec<Rect>,
    doors: Vec<Door>,
    /// Metres of a room's side already taken by children, from its x0.
    used: BTreeMap<(usize, Side), f64>,
    /// The sides children may use: both for public rooms, the outward one for the rest.
    sides: Vec<Vec<Side>>,
}

impl Plan {
    fn add(&mut self, label: &str, rect: Rect, sides: Vec<Side>) -> usize {
        self.labels.push(label.to_owned());
        self.rects.push(rect);
        self.sides.push(sides);
        self.labels.len() - 1
    }

    /// A door in the wall along x at `y`, within `[x0, x1]`, from `from` into `room`.
    fn door_along_x<R: Rng>(&mut self, rng: &mut R, room: usize, from: usize, y: f64, [x0, x1]: [f64; 2]) {
        let x = if x1 - x0 > 2.0 * DOOR_WIDTH { draw(rng, [x0 + DOOR_WIDTH, x1 - DOOR_WIDTH]) } else { (x0 + x1) / 2.0 };
        self.doors.push(Door { at: [x, y], wall_along_x: true, width: DOOR_WIDTH, rooms: [room, from] });
    }

    /// A room `width` x `depth` beyond `parent`'s `side`, beside its earlier children; `None`
    /// when the side has less than [`MIN_WIDTH`] left.
    fn attach<R: Rng>(&mut self, rng: &mut R, label: &str, parent: usize, side: Side, [width, depth]: [f64; 2]) -> Option<usize> {
        let p = self.rects[parent];
        let used = self.used.get(&(parent, side)).copied().unwrap_or(0.0);
        let width = width.min(p.x1 - p.x0 - used);
        if width < MIN_WIDTH {
            return None;
        }
        let x0 = p.x0 + used;
        let (rect, wall_y) = match side {
            Side::North => (Rect { x0, x1: x0 + width, y0: p.y1, y1: p.y1 + depth }, p.y1),
            Side::South => (Rect { x0, x1: x0 + width, y0: p.y0 - depth, y1: p.y0 }, p.y0),
        };
        self.used.insert((parent, side), used + width);
        let room = self.add(label, rect, vec![side]);
        self.door_along_x(rng, room, parent, wall_y, [rect.x0, rect.x1]);
        Some(room)
    }
}

/// The labels of a house of `room_count` rooms and where each goes.
fn plan_rooms<R: Rng>(priors: &HousePriors, room_count: usize, rng: &mut R) -> (Vec<String>, Vec<Place>, usize) {
    let home = &priors.home;
    let mut labels: Vec<String> = home.always.clone();
    let corridors = |labels: &[String]| {
        let private = labels.iter().filter(|l| !home.public.contains(l) && !home.off.contains_key(*l)).count();
        private.div_ceil(home.rooms_per_corridor).max(1)
    };
    while labels.len() + corridors(&labels) < room_count {
        let count = |label: &str| labels.iter().filter(|l| l.as_str() == label).count();
        let extras_so_far = |label: &str| count(label) - home.always.iter().filter(|a| *a == label).count();
        let options: Vec<(&str, f64)> = priors
            .layout
            .extra
            .iter()
            .filter(|(label, extra)| extras_so_far(label) < extra.max && !(home.public.contains(label) && count(label) > 0))
            .map(|(label, extra)| (label.as_str(), extra.weight))
            .collect();
        match pick_weighted(rng, &options) {
            Some(label) => labels.push(label.to_owned()),
            None => break,
        }
    }
    // the room that made one more corridor necessary would overshoot the count: the corridors
    // there are take it
    let corridor_count = room_count.saturating_sub(labels.len()).clamp(1, corridors(&labels));
    let index_of = |labels: &[String], wanted: &str| labels.iter().position(|l| l == wanted);
    let mut places = Vec::with_capacity(labels.len());
    let mut parents_used: BTreeMap<usize, usize> = BTreeMap::new();
    for (i, label) in labels.iter().enumerate() {
        let place = if home.public.contains(label) && index_of(&labels, label) == Some(i) {
            Place::Public
        } else if let Some(parent) = home.off.get(label).and_then(|p| index_of(&labels, p)) {
            Place::Off(parent)
        } else if let Some(attachment) = priors.layout.attached.get(label) {
            // a closet or an en-suite off a bedroom that has no such room yet
            let free = (0..labels.len()).find(|&p| labels[p] == attachment.to && !parents_used.contains_key(&p));
            match free {
                Some(parent) if rng.random::<f64>() < attachment.probability => {
                    parents_used.insert(parent, i);
                    Place::Off(parent)
                }
                _ => Place::Corridor,
            }
        } else {
            Place::Corridor
        };
        places.push(place);
    }
    // a room whose chain of parents never reaches the row or a corridor (a cycle in the
    // priors) would never be placed: it goes along a corridor
    for i in 0..places.len() {
        let mut at = i;
        for _ in 0..places.len() {
            match places[at] {
                Place::Off(parent) => at = parent,
                _ => break,
            }
        }
        if matches!(places[at], Place::Off(_)) {
            places[i] = Place::Corridor;
        }
    }
    (labels, places, corridor_count)
}

/// Lays out a house of `room_count` rooms (corridors included).
pub(super) fn lay_out<R: Rng>(priors: &HousePriors, room_count: usize, rng: &mut R) -> Layout {
    let (labels, places, corridor_count) = plan_rooms(priors, room_count, rng);
    let sizes: Vec<[f64; 2]> = labels
        .iter()
        .map(|l| {
            let [w, d] = priors.regions[l].size;
            [draw(rng, w), draw(rng, d)]
        })
        .collect();
    let children: Vec<Vec<usize>> =
        (0..labels.len()).map(|p| (0..labels.len()).filter(|&i| places[i] == Place::Off(p)).collect()).collect();
    let mut plan = Plan { labels: Vec::new(), rects: Vec::new(), doors: Vec::new(), used: BTreeMap::new(), sides: Vec::new() };
    let mut placed: Vec<Option<usize>> = vec![None; labels.len()];
    let row = lay_public_row(priors, &labels, &places, &sizes, &mut plan, &mut placed, rng);
    // the public rooms' descendants, nearest first; one that finds no space goes along a corridor
    let mut corridor_rooms: Vec<usize> = (0..labels.len()).filter(|&i| places[i] == Place::Corridor).collect();
    let mut queue: VecDeque<usize> = row.iter().flat_map(|&r| children[r].iter().copied()).collect();
    while let Some(i) = queue.pop_front() {
        let Place::Off(parent) = places[i] else { continue };
        let Some(at) = placed[parent] else { continue };
        let sides = plan.sides[at].clone();
        placed[i] = sides.into_iter().find_map(|side| plan.attach(rng, &labels[i], at, side, sizes[i]));
        match placed[i] {
            Some(_) => queue.extend(&children[i]),
            None => corridor_rooms.push(i),
        }
    }
    // the corridors start at the west wall of the row's first room, the living room
    let living = row.first().and_then(|&r| placed[r]).unwrap_or_default();
    let rooms = Rooms { labels: &labels, places: &places, sizes: &sizes, children: &children };
    lay_corridors(priors, &rooms, &corridor_rooms, corridor_count, living, &mut plan, &mut placed, rng);
    Layout { labels: plan.labels, rects: plan.rects, doors: plan.doors }
}

/// What is known of the planned rooms while the corridors are laid.
struct Rooms<'a> {
    labels: &'a [String],
    places: &'a [Place],
    sizes: &'a [[f64; 2]],
    children: &'a [Vec<usize>],
}

/// The public rooms in a row along +x from x = 0, open plan or with doors between them.
/// Returns their plan indices in row order.
fn lay_public_row<R: Rng>(
    priors: &HousePriors,
    labels: &[String],
    places: &[Place],
    sizes: &[[f64; 2]],
    plan: &mut Plan,
    placed: &mut [Option<usize>],
    rng: &mut R,
) -> Vec<usize> {
    let mut row: Vec<usize> = (0..labels.len()).filter(|&i| places[i] == Place::Public).collect();
    row.sort_by_key(|&i| priors.home.public.iter().position(|l| *l == labels[i]));
    let mut x = 0.0;
    let mut previous: Option<usize> = None;
    for &i in &row {
        let [width, depth] = sizes[i];
        let room = plan.add(&labels[i], Rect { x0: x, x1: x + width, y0: 0.0, y1: depth }, vec![Side::North, Side::South]);
        placed[i] = Some(room);
        if let Some(prev) = previous {
            let shared = plan.rects[prev].y1.min(depth);
            let open = rng.random::<f64>() < priors.home.open_plan;
            let width = if open { (shared - 2.0 * OPENING_INSET).max(DOOR_WIDTH) } else { DOOR_WIDTH };
            let y = if open { shared / 2.0 } else { draw(rng, [DOOR_WIDTH, shared - DOOR_WIDTH]) };
            plan.doors.push(Door { at: [x, y], wall_along_x: false, width, rooms: [room, prev] });
        }
        previous = Some(room);
        x += width;
    }
    row
}

/// Corridors running -x from the living room's west wall, each continuing the last, with
/// their rooms on both sides and those rooms' children beyond them. A child with no space
/// beyond its parent becomes one more room along the corridor.
#[allow(clippy::too_many_arguments)]
fn lay_corridors<R: Rng>(
    priors: &HousePriors,
    rooms: &Rooms<'_>,
    corridor_rooms: &[usize],
    corridor_count: usize,
    living: usize,
    plan: &mut Plan,
    placed: &mut [Option<usize>],
    rng: &mut R,
) {
    let [hall_length, hall_width] = priors.regions["hallway"].size;
    let width = draw(rng, hall_width);
    let y0 = (plan.rects[living].y1 - width) / 2.0;
    let per_corridor = corridor_rooms.len().div_ceil(corridor_count).max(1);
    let mut east = 0.0; // where the next corridor starts, going -x
    let mut from = living;
    for k in 0..corridor_count {
        let corridor = plan.add("hallway", Rect { x0: east, x1: east, y0, y1: y0 + width }, vec![]);
        plan.doors.push(Door { at: [east, y0 + width / 2.0], wall_along_x: false, width: DOOR_WIDTH, rooms: [corridor, from] });
        let mut along: VecDeque<usize> = corridor_rooms.iter().skip(k * per_corridor).take(per_corridor).copied().collect();
        let mut reached = [0.0_f64; 2]; // metres used west of `east`, north and south
        while let Some(i) = along.pop_front() {
            let [room_width, depth] = rooms.sizes[i];
            let north = reached[0] <= reached[1];
            let x1 = east - reached[usize::from(!north)];
            let (rect, wall_y, outward) = if north {
                (Rect { x0: x1 - room_width, x1, y0: y0 + width, y1: y0 + width + depth }, y0 + width, Side::North)
            } else {
                (Rect { x0: x1 - room_width, x1, y0: y0 - depth, y1: y0 }, y0, Side::South)
            };
            reached[usize::from(!north)] += room_width;
            let room = plan.add(&rooms.labels[i], rect, vec![outward]);
            placed[i] = Some(room);
            plan.door_along_x(rng, room, corridor, wall_y, [rect.x0, rect.x1]);
            // its children, and theirs, beyond it
            let mut family: VecDeque<usize> = rooms.children[i].iter().copied().collect();
            while let Some(child) = family.pop_front() {
                let Place::Off(parent) = rooms.places[child] else { continue };
                let Some(at) = placed[parent] else { continue };
                placed[child] = plan.attach(rng, &rooms.labels[child], at, outward, rooms.sizes[child]);
                match placed[child] {
                    Some(_) => family.extend(&rooms.children[child]),
                    None => along.push_back(child),
                }
            }
        }
        let length = reached[0].max(reached[1]).max(hall_length[0]);
        plan.rects[corridor].x0 = east - length;
        east -= length;
        from = corridor;
    }
}
