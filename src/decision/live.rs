//! Region estimates kept up to date as an object memory changes, so that a new, moved or
//! forgotten object costs work near it rather than a new estimate of the whole memory.
//!
//! Each is equal, bit for bit, to estimating the whole memory again
//! (tests/live_estimation.rs checks this over random sequences of frames):
//!
//! - [`LiveAlgorithm1`]: a change re-estimates only the objects whose k-nearest evidence it
//!   enters or leaves. Each object's evidence ball (its k-th neighbour's distance, or
//!   `max_distance` while it has fewer) is filed under the grid cells it covers, so the objects
//!   a change may concern are those filed under its old and new cells.
//! - [`LiveRooms`]: a change re-forms only the rooms it touches (its old room and the rooms it
//!   links into), by a search over the links from the objects changed.

use super::estimation::{Detection, RegionClass, RegionEstimator};
use super::neighbours::{PointGrid, squared_distance};
use super::rooms::{RoomEstimator, RoomModel, linked};
use rustc_hash::{FxHashMap, FxHashSet};

/// A remembered object's identity: stable while it is remembered, never reused, and
/// increasing in the order objects were first seen. A memory that keeps its objects in that
/// order gives a from-scratch estimate the same tie-breaks (the lower index first) as a live one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ObjectId(pub u64);

/// What happened to one object of a memory since the last changes were taken.
#[derive(Clone, Debug, PartialEq)]
pub enum Change {
    /// Added, moved or seen again: the object as it is now.
    Seen(ObjectId, Detection),
    Forgotten(ObjectId),
}

/// A region labeler kept up to date from a memory's changes.
pub trait LiveLabeler: Send {
    /// Applies `changes` and returns each object whose distribution may have changed, with
    /// its distribution now (`None`: not labelled, or forgotten).
    fn apply(&mut self, changes: &[Change]) -> Vec<(ObjectId, Option<Vec<f64>>)>;
}

/// An object that moved, appeared, changed weight or went: its id, where it was and where it
/// is (the places whose evidence balls must be checked).
type Move = (u64, Option<[f64; 3]>, Option<[f64; 3]>);

/// The grid cells of an evidence ball, inclusive: [min x, min y, max x, max y].
type CellBox = [i64; 4];

/// One object's Algorithm 1 state.
#[derive(Clone, Debug)]
struct Evidence {
    row: usize,
    weight: f64,
    position: [f64; 3],
    /// Its neighbours as (squared distance, id), nearest first.
    neighbours: Vec<(f64, u64)>,
    /// Where its evidence ball is filed (None until estimated).
    ball: Option<CellBox>,
}

/// Algorithm 1 ([`RegionEstimator::estimate`]) over a changing memory.
#[derive(Clone, Debug)]
pub struct LiveAlgorithm1 {
    estimator: RegionEstimator,
    points: PointGrid,
    objects: FxHashMap<u64, Evidence>,
    /// Evidence balls by the cells they cover.
    balls: FxHashMap<[i64; 2], Vec<u64>>,
    scratch: Vec<f64>,
}

impl LiveAlgorithm1 {
    pub fn new(estimator: RegionEstimator) -> Self {
        // cells of an eighth of the evidence radius: a ball of a few metres covers a few cells
        // (max_distance is finite: the estimator's parameters are checked)
        let cell = (estimator.params().max_distance / 8.0).max(0.25);
        let scratch = vec![0.0; estimator.region_labels().len()];
        LiveAlgorithm1 { estimator, points: PointGrid::new(cell), objects: FxHashMap::default(), balls: FxHashMap::default(), scratch }
    }

    /// Updates one object, returning its move if it made one.
    fn update(&mut self, change: &Change, out: &mut Vec<(ObjectId, Option<Vec<f64>>)>) -> Option<Move> {
        let (id, admitted) = match change {
            Change::Seen(ObjectId(id), d) => (*id, self.estimator.admit(d).ok().map(|(row, weight)| (row, weight, d.position))),
            Change::Forgotten(ObjectId(id)) => (*id, None),
        };
        match (self.objects.get_mut(&id), admitted) {
            (Some(e), Some((row, weight, position))) => {
                if e.position == position && e.weight == weight && e.row == row {
                    return None;
                }
                let old = e.position;
                (e.position, e.weight, e.row) = (position, weight, row);
                self.points.remove(id, &old);
                self.points.insert(id, position);
                Some((id, Some(old), Some(position)))
            }
            (None, Some((row, weight, position))) => {
                self.objects.insert(id, Evidence { row, weight, position, neighbours: Vec::new(), ball: None });
                self.points.insert(id, position);
                Some((id, None, Some(position)))
            }
            (Some(_), None) => {
                let e = self.objects.remove(&id).expect("present");
                self.points.remove(id, &e.position);
                self.unfile(id, e.ball);
                out.push((ObjectId(id), None));
                Some((id, Some(e.position), None))
            }
            (None, None) => {
                out.push((ObjectId(id), None));
                None
            }
        }
    }

    /// Whether the change of `v` from `old` to `new` alters the evidence of `u`, judged by what
    /// `u` last gathered.
    fn concerns(&self, u: &Evidence, v: u64, new: Option<[f64; 3]>) -> bool {
        if u.neighbours.iter().any(|&(_, w)| w == v) {
            return true; // it left, moved within, or weighs differently
        }
        let k = self.estimator.params().k;
        let Some(p) = new.filter(|_| k > 0) else { return false };
        let max_distance = self.estimator.params().max_distance;
        let d = squared_distance(&u.position, &p);
        d <= max_distance * max_distance && (u.neighbours.len() < k || (d, v) < u.neighbours[k - 1])
    }

    fn file(&mut self, id: u64, ball: CellBox) {
        for x in ball[0]..=ball[2] {
            for y in ball[1]..=ball[3] {
                self.balls.entry([x, y]).or_default().push(id);
            }
        }
    }

    fn unfile(&mut self, id: u64, ball: Option<CellBox>) {
        let Some(ball) = ball else { return };
        for x in ball[0]..=ball[2] {
            for y in ball[1]..=ball[3] {
                if let Some(list) = self.balls.get_mut(&[x, y])
                    && let Some(at) = list.iter().position(|&i| i == id)
                {
                    list.swap_remove(at);
                    if list.is_empty() {
                        self.balls.remove(&[x, y]);
                    }
                }
            }
        }
    }

    /// Gathers `id`'s evidence again and returns its distribution.
    fn reestimate(&mut self, id: u64) -> Vec<f64> {
        let params = self.estimator.params();
        let (k, max_distance) = (params.k, params.max_distance);
        let e = &self.objects[&id];
        let (position, old_ball) = (e.position, e.ball);
        let neighbours = self.points.nearest(&position, k, max_distance, id);
        let radius = match k {
            0 => 0.0, // no neighbours are evidence, so no change can concern it
            _ if neighbours.len() == k => neighbours[k - 1].0.sqrt(),
            _ => max_distance,
        };
        // a little wider than the ball, against the rounding of the square root
        let radius = radius * (1.0 + 1e-9) + 1e-9;
        let [x0, y0] = self.points.cell_of(&[position[0] - radius, position[1] - radius, 0.0]);
        let [x1, y1] = self.points.cell_of(&[position[0] + radius, position[1] + radius, 0.0]);
        let ball = [x0, y0, x1, y1];
        let evidence =
            std::iter::once((e.row, e.weight)).chain(neighbours.iter().map(|(_, w)| (self.objects[w].row, self.objects[w].weight)));
        let (_, distribution): (RegionClass, Vec<f64>) = self.estimator.posterior(evidence, &mut self.scratch);
        if old_ball != Some(ball) {
            self.unfile(id, old_ball);
            self.file(id, ball);
        }
        let e = self.objects.get_mut(&id).expect("present");
        (e.neighbours, e.ball) = (neighbours, Some(ball));
        distribution
    }
}

impl LiveLabeler for LiveAlgorithm1 {
    fn apply(&mut self, changes: &[Change]) -> Vec<(ObjectId, Option<Vec<f64>>)> {
        let mut out = Vec::new();
        let moves: Vec<_> = changes.iter().filter_map(|c| self.update(c, &mut out)).collect();
        let mut dirty: FxHashSet<u64> = FxHashSet::default();
        for &(v, old, new) in &moves {
            if new.is_some() {
                dirty.insert(v);
            }
            for place in [old, new].into_iter().flatten() {
                let cell = self.points.cell_of(&place);
                for u in self.balls.get(&cell).into_iter().flatten() {
                    if *u != v && !dirty.contains(u) && self.objects.get(u).is_some_and(|e| self.concerns(e, v, new)) {
                        dirty.insert(*u);
                    }
                }
            }
        }
        let mut dirty: Vec<u64> = dirty.into_iter().collect();
        dirty.sort_unstable();
        for id in dirty {
            let distribution = self.reestimate(id);
            out.push((ObjectId(id), Some(distribution)));
        }
        out
    }
}

/// The room posterior ([`super::rooms::per_detection`], nothing blocking) over a changing
/// memory.
#[derive(Clone, Debug)]
pub struct LiveRooms {
    estimator: RoomEstimator,
    points: PointGrid,
    /// Each object's label and position.
    objects: FxHashMap<u64, (String, [f64; 3])>,
    room_of: FxHashMap<u64, u64>,
    rooms: FxHashMap<u64, Vec<u64>>,
    next_room: u64,
}

impl LiveRooms {
    pub fn new(estimator: RoomEstimator) -> Self {
        let points = PointGrid::new(estimator.params().link_distance.clamp(1e-3, 1e3));
        LiveRooms {
            estimator,
            points,
            objects: FxHashMap::default(),
            room_of: FxHashMap::default(),
            rooms: FxHashMap::default(),
            next_room: 0,
        }
    }

    /// Updates one object; returns whether its room must be formed again.
    fn update(&mut self, change: &Change, broken: &mut FxHashSet<u64>) -> bool {
        let (id, now) = match change {
            Change::Seen(ObjectId(id), d) => (*id, Some((d.label.clone(), d.position))),
            Change::Forgotten(ObjectId(id)) => (*id, None),
        };
        if self.objects.get(&id) == now.as_ref() {
            return false;
        }
        // moved but linked to the same objects (a re-seen object, mostly): its room is as it was
        if let (Some((label, old)), Some((new_label, position))) = (self.objects.get(&id), &now)
            && label == new_label
            && self.room_of.contains_key(&id)
            && self.links_at(id, old) == self.links_at(id, position)
        {
            let old = *old;
            self.points.remove(id, &old);
            self.points.insert(id, *position);
            self.objects.insert(id, (new_label.clone(), *position));
            return false;
        }
        if let Some((_, old)) = self.objects.remove(&id) {
            self.points.remove(id, &old);
            if let Some(room) = self.room_of.remove(&id) {
                broken.insert(room);
            }
        }
        let Some((label, position)) = now else { return false };
        self.points.insert(id, position);
        self.objects.insert(id, (label, position));
        true
    }

    /// The objects linked to `id`: within the link distance in x and y.
    fn links(&self, id: u64) -> Vec<u64> {
        self.links_at(id, &self.objects[&id].1)
    }

    /// The objects other than `id` that an object at `p` would be linked to, in id order.
    fn links_at(&self, id: u64, p: &[f64; 3]) -> Vec<u64> {
        let link = self.estimator.params().link_distance;
        let mut neighbours = Vec::new();
        self.points.near(p, link, |other, q| {
            if other != id && linked(&[p[0], p[1]], &[q[0], q[1]], link) {
                neighbours.push(other);
            }
        });
        neighbours.sort_unstable();
        neighbours
    }
}

impl LiveLabeler for LiveRooms {
    fn apply(&mut self, changes: &[Change]) -> Vec<(ObjectId, Option<Vec<f64>>)> {
        let mut out = Vec::new();
        let mut broken: FxHashSet<u64> = FxHashSet::default();
        let mut seeds: Vec<u64> = Vec::new();
        for change in changes {
            if self.update(change, &mut broken) {
                seeds.push(match change {
                    Change::Seen(ObjectId(id), _) | Change::Forgotten(ObjectId(id)) => *id,
                });
            } else if let Change::Forgotten(id) = change {
                out.push((*id, None));
            }
        }
        for room in &broken {
            seeds.extend(self.rooms.remove(room).into_iter().flatten().filter(|m| self.objects.contains_key(m)));
        }
        // each search from an object not yet reached forms one room, absorbing any untouched
        // room it links into
        let mut reached: FxHashSet<u64> = FxHashSet::default();
        for seed in seeds {
            if !reached.insert(seed) {
                continue;
            }
            let (mut members, mut frontier) = (vec![seed], vec![seed]);
            while let Some(id) = frontier.pop() {
                for other in self.links(id) {
                    if reached.insert(other) {
                        if let Some(room) = self.room_of.remove(&other) {
                            self.rooms.remove(&room);
                        }
                        members.push(other);
                        frontier.push(other);
                    }
                }
            }
            let labels: Vec<&str> = members.iter().map(|m| self.objects[m].0.as_str()).collect();
            let posterior = self.estimator.posterior(&labels);
            let room = self.next_room;
            self.next_room += 1;
            for &m in &members {
                self.room_of.insert(m, room);
                out.push((ObjectId(m), Some(posterior.clone())));
            }
            self.rooms.insert(room, members);
        }
        out
    }
}
