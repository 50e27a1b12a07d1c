//! The true gain of a goal, for the `perfect-prior` bound of the headroom table: what srgnav's
//! choice would do if its prior were exact. Evaluation only: it reads the scene's true
//! occupancy and objects, which a robot never has.
//!
//! - A frontier leads to the target when an instance lies in the unknown space reached through
//!   it: the truly free, still unknown cells that the robot's walk (its path to the frontier,
//!   then on through the unknown, 4-connected) gets to through this frontier before any other.
//!   The unknown beyond every door of a house is one connected space, so "connected to it"
//!   would tell no frontier from another. It leads when some cell a stop at succeeds is among
//!   them.
//! - A region holds the target when an instance of it lies in the true region its centre is in.
//!
//! What it cannot see: a target whose stop cells the robot has already mapped as free, but
//! that the detector has not yet reported (out of view, missed): then no frontier leads to it,
//! and the choice falls back as srgnav's does when nothing tells the goals apart.

use super::world::World;
use crate::exploration::{Cell, CellState, OccupancyGrid, frontier_cells};
use crate::navigator::{GainOracle, GoalKind, Offer};
use crate::scene::point_in_polygon;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The truth about one target in one scene, and the buffer of its searches.
pub struct TrueGains {
    /// The true occupancy (0 free), on the grid the robot maps into.
    truth: OccupancyGrid,
    /// Per cell of `truth`, whether a stop at its centre succeeds.
    success: Vec<bool>,
    /// Each region's floor outline, and whether it holds an instance of the target.
    regions: Vec<(Vec<[f64; 2]>, bool)>,
    /// Per cell of the robot's grid, the decision whose search last reached it (0: none yet),
    /// the frontier it was reached through and the steps it took.
    reached: Vec<(u32, u32, u32)>,
    decision: u32,
}

impl TrueGains {
    /// The truth about `target` in `world`'s scene.
    pub fn new(world: &World, target: &str) -> Self {
        let success = match world.success_field(target) {
            Some(field) => field.iter().map(|d| *d == 0.0).collect(),
            None => vec![false; world.truth.grid.data.len()],
        };
        let scene = world.scene;
        let regions = scene.regions.iter().map(|r| (r.footprint(), scene.instances_of(target).any(|o| o.region == r.id))).collect();
        TrueGains { truth: world.truth.grid.clone(), success, regions, reached: Vec::new(), decision: 0 }
    }

    /// 1 when an instance lies in the true region that holds `point`, else 0.
    fn region_gain(&self, point: [f64; 2]) -> f64 {
        let holds = self.regions.iter().find(|(floor, _)| point_in_polygon(floor, point)).is_some_and(|(_, holds)| *holds);
        f64::from(u8::from(holds))
    }

    /// Whether the cell of the true map at `point` is free, and whether a stop there succeeds
    /// (`None` off the true map).
    fn truth_at(&self, point: [f64; 2]) -> Option<(bool, bool)> {
        let cell = self.truth.cell_at(point[0], point[1])?;
        let i = self.truth.index(cell);
        Some((self.truth.data[i] == 0, self.success[i]))
    }

    /// Per frontier of the offer, whether the target lies in the unknown space reached through
    /// it: one search from every frontier's cells at once (Dijkstra over cells, a step a cell),
    /// each frontier's cells starting at the robot's path length to it, over the unknown, truly
    /// free cells of the offer's grid; each cell goes to the frontier through which the robot's
    /// walk gets to it first.
    fn frontiers_leading(&mut self, offer: &Offer) -> Vec<bool> {
        let mut leads = vec![false; offer.frontiers.len()];
        let Some((grid, thresholds)) = offer.grid else { return leads };
        self.reached.resize(grid.data.len(), (0, 0, 0));
        // a new decision: every cell is unreached again (0 is "never")
        self.decision = self.decision.wrapping_add(1).max(1);
        let unknown = |c: Cell| grid.state(c, thresholds) == CellState::Unknown;
        let regions = offer.candidates.len();
        let mut queue = BinaryHeap::new();
        for (f, frontier) in offer.frontiers.iter().enumerate() {
            let path = offer.cost(regions + f);
            let Some(seed) = grid.cell_at(frontier.nearest[0], frontier.nearest[1]).filter(|_| path.is_finite()) else { continue };
            // the path length in cells, saturating: a float-to-int cast does
            let start = (path.max(0.0) / grid.resolution()).round() as u32;
            for cell in frontier_cells(grid, thresholds, seed) {
                self.reach(grid, cell, f as u32, start, &mut queue);
            }
        }
        while let Some(Reverse((steps, through, cell))) = queue.pop() {
            let (when, owner, best) = self.reached[grid.index(cell)];
            if (when, owner, best) != (self.decision, through, steps) {
                continue; // reached sooner through another frontier since
            }
            match self.truth_at(grid.center(cell)) {
                Some((true, success)) => leads[through as usize] |= success,
                _ => continue,
            }
            for next in grid.neighbours(cell, false).filter(|c| unknown(*c)) {
                self.reach(grid, next, through, steps.saturating_add(1), &mut queue);
            }
        }
        leads
    }

    /// Records that `cell` is reached through frontier `through` after `steps`, unless it was
    /// reached in as few steps already this decision.
    fn reach(&mut self, grid: &OccupancyGrid, cell: Cell, through: u32, steps: u32, queue: &mut BinaryHeap<Reverse<(u32, u32, Cell)>>) {
        let slot = &mut self.reached[grid.index(cell)];
        if slot.0 != self.decision || steps < slot.2 {
            *slot = (self.decision, through, steps);
            queue.push(Reverse((steps, through, cell)));
        }
    }
}

impl GainOracle for TrueGains {
    fn gains(&mut self, offer: &Offer) -> Vec<f64> {
        let leads = self.frontiers_leading(offer);
        let one = |yes: bool| f64::from(u8::from(yes));
        (0..offer.options.len())
            .map(|i| match offer.options[i] {
                GoalKind::Region(c) => self.region_gain([offer.candidates[c].centroid[0], offer.candidates[c].centroid[1]]),
                GoalKind::Frontier(f) => one(leads[f]),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluation::SimParams;
    use crate::exploration::{FrontierParams, GridThresholds, find_frontiers};
    use crate::scene::{Aabb, NavGraph, Object, Point, Region, Scene};

    fn region(id: usize, label: &str, x0: f64, x1: f64) -> Region {
        let bbox = Aabb { min: Point::new(x0, 0.0, 0.0), max: Point::new(x1, 2.0, 2.5) };
        Region { id, label: label.into(), level: 0, center: Point::new((x0 + x1) / 2.0, 1.0, 1.0), bbox, floor_polygon: None }
    }

    /// A corridor 12 m by 2 m, a kitchen (x 0 to 6) then a bedroom (6 to 12), no walls between;
    /// a sink at x = 1 in the kitchen. The robot at x = 8 has seen x 7 to 9, across the corridor.
    fn corridor() -> (Scene, OccupancyGrid, [f64; 2]) {
        let sink =
            Object { id: 0, category: "sink".into(), position: Point::new(1.0, 1.0, 0.9), size: [0.5, 0.4, 0.2], region: 0, yaw: 0.0 };
        let scene = Scene {
            name: "corridor".into(),
            source: "test".into(),
            regions: vec![region(0, "kitchen", 0.0, 6.0), region(1, "bedroom", 6.0, 12.0)],
            objects: vec![sink],
            nav: NavGraph::default(),
            walls: Vec::new(),
        };
        let world = World::new(&scene, SimParams::default());
        let mut seen = world.truth.blank();
        for cell in world.truth.grid.cells_within([7.0, -2.0], [9.0, 4.0]) {
            seen.set(cell, world.truth.grid.value(cell));
        }
        (scene, seen, [8.0, 1.0])
    }

    #[test]
    fn a_frontier_leads_to_the_target_only_when_the_unknown_beyond_it_holds_one() {
        let (scene, seen, robot) = corridor();
        let world = World::new(&scene, SimParams::default());
        let thresholds = GridThresholds::default();
        let frontiers = find_frontiers(&seen, &thresholds, &FrontierParams::default(), robot).expect("the robot is on free space");
        // one frontier each way along the corridor (the margin round it is walls, once seen)
        let west = frontiers.iter().position(|f| f.centroid[0] < robot[0]).expect("a frontier towards the sink");
        let east = frontiers.iter().position(|f| f.centroid[0] > robot[0]).expect("a frontier away from it");
        let candidates = [];
        let costs = || frontiers.iter().map(|f| f.distance).collect();
        let offer = Offer::new([robot[0], robot[1], 0.0], &candidates, &frontiers, costs, Vec::new).on_grid(&seen, &thresholds);
        let mut oracle = TrueGains::new(&world, "sink");
        let gains = oracle.gains(&offer);
        assert_eq!(gains.len(), frontiers.len());
        assert_eq!((gains[west], gains[east]), (1.0, 0.0), "{frontiers:?}");
        // asked again in a new decision, the same answers (the buffers are reset)
        assert_eq!(oracle.gains(&offer), gains);
        // a target the scene lacks: nothing leads to it
        assert!(TrueGains::new(&world, "bed").gains(&offer).iter().all(|g| *g == 0.0));
        // with no grid there is no frontier to follow
        let blind = Offer::new([robot[0], robot[1], 0.0], &candidates, &frontiers, costs, Vec::new);
        assert!(oracle.gains(&blind).iter().all(|g| *g == 0.0));
    }

    #[test]
    fn of_two_doors_into_one_unknown_ring_the_one_the_robots_walk_reaches_the_target_through_first_leads() {
        // the robot's room (row 1, columns 2 to 6) opens west and east into a ring corridor it
        // has not seen; the target's stop cell is at (2, 3), 3 cells from the west door and 7
        // from the east one
        let truth = OccupancyGrid::from_text(&["#########", "#.......#", "#.#####.#", "#.......#", "#########"], 1.0);
        let seen = OccupancyGrid::from_text(&["?????????", "?????????", "??#####??", "??.....??", "??#####??"], 1.0);
        let mut success = vec![false; truth.data.len()];
        success[truth.index((2, 3))] = true;
        let mut oracle = TrueGains { truth, success, regions: Vec::new(), reached: Vec::new(), decision: 0 };
        let thresholds = GridThresholds::default();
        let frontiers = find_frontiers(&seen, &thresholds, &FrontierParams::default(), [4.5, 1.5]).unwrap();
        assert_eq!(frontiers.len(), 2, "{frontiers:?}");
        let west = frontiers.iter().position(|f| f.centroid[0] < 4.5).unwrap();
        // the robot's path to each door: 3 m both ways, or 20 m to the west one
        let ways = |west_path: f64| {
            let costs = move || (0..2).map(|f| if f == west { west_path } else { 3.0 }).collect();
            Offer::new([4.5, 1.5, 0.0], &[], &frontiers, costs, Vec::new).on_grid(&seen, &thresholds)
        };
        let gains = oracle.gains(&ways(3.0));
        assert_eq!((gains[west], gains[1 - west]), (1.0, 0.0));
        // 20 + 3 cells through the west door against 3 + 7 through the east one
        let gains = oracle.gains(&ways(20.0));
        assert_eq!((gains[west], gains[1 - west]), (0.0, 1.0), "the robot's walk counts, not the frontier alone");
        // a door with no known path is no way in
        let gains = oracle.gains(&ways(f64::INFINITY));
        assert_eq!((gains[west], gains[1 - west]), (0.0, 1.0));
    }

    #[test]
    fn a_region_holds_the_target_when_an_instance_is_in_the_true_region_at_its_centre() {
        let (scene, _, _) = corridor();
        let world = World::new(&scene, SimParams::default());
        let oracle = TrueGains::new(&world, "sink");
        assert_eq!(oracle.region_gain([4.0, 1.0]), 1.0, "in the kitchen, 3 m from the sink");
        assert_eq!(oracle.region_gain([7.0, 1.0]), 0.0, "in the bedroom");
        assert_eq!(oracle.region_gain([40.0, 1.0]), 0.0, "in no region");
    }
}
