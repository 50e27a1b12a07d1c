//! The one goal selector. Every decision offers the chooser the same goals, the candidate
//! regions and the reachable frontiers ([`Offer`]); the best-scored one is the goal. The goal
//! headed for stays the goal while it is still offered and the chooser keeps it over the best
//! ([`RegionChooser::keeps`]), so that the robot does not turn back and forth between two
//! goals and the progress rule watches one. When the chooser scores no option, explore_lite's
//! order chooses: the cheapest frontier by its cost, kept while it is there.

use super::choosing::{Candidate, Context, GoalKind, RegionChooser};
use super::memory::planar;
use crate::decision::RegionClass;
use crate::exploration::{Frontier, GridThresholds, OccupancyGrid};
use std::cell::LazyCell;

/// A frontier goal is kept while a frontier's centroid stays within this of the centroid it
/// was chosen by, metres (it moves as the unknown beyond it is uncovered).
const FRONTIER_KEEP: f64 = 1.0;

/// Computed on first use, as a chooser that does not ask never pays for it.
type Lazy<'a, T> = LazyCell<T, Box<dyn FnOnce() -> T + 'a>>;

/// The goals offered at one decision: every candidate region, then every reachable frontier.
pub struct Offer<'a> {
    pub robot: [f64; 3],
    pub options: Vec<GoalKind>,
    pub candidates: &'a [Candidate],
    /// Cheapest first by explore_lite's cost.
    pub frontiers: &'a [Frontier],
    /// Per option, the path length over the known map, metres.
    costs: Lazy<'a, Vec<f64>>,
    /// Per frontier, what is known of the room it opens from.
    frontier_contexts: Lazy<'a, Vec<FrontierContext>>,
    /// The grid the frontiers were found on, with the thresholds it was read by.
    pub grid: Option<(&'a OccupancyGrid, &'a GridThresholds)>,
}

impl<'a> Offer<'a> {
    /// `costs` gives one path length per option, `frontier_contexts` one context per frontier;
    /// each is called once, when a chooser first asks.
    pub fn new(
        robot: [f64; 3],
        candidates: &'a [Candidate],
        frontiers: &'a [Frontier],
        costs: impl FnOnce() -> Vec<f64> + 'a,
        frontier_contexts: impl FnOnce() -> Vec<FrontierContext> + 'a,
    ) -> Self {
        let options = (0..candidates.len()).map(GoalKind::Region).chain((0..frontiers.len()).map(GoalKind::Frontier)).collect();
        let costs: Box<dyn FnOnce() -> Vec<f64> + 'a> = Box::new(costs);
        let frontier_contexts: Box<dyn FnOnce() -> Vec<FrontierContext> + 'a> = Box::new(frontier_contexts);
        Offer {
            robot,
            options,
            candidates,
            frontiers,
            costs: LazyCell::new(costs),
            frontier_contexts: LazyCell::new(frontier_contexts),
            grid: None,
        }
    }

    /// The same offer, telling the chooser the grid its frontiers were found on.
    pub fn on_grid(self, grid: &'a OccupancyGrid, thresholds: &'a GridThresholds) -> Self {
        Offer { grid: Some((grid, thresholds)), ..self }
    }

    /// The path length to option `i` over the known map, metres.
    pub fn cost(&self, i: usize) -> f64 {
        self.costs.get(i).copied().unwrap_or(f64::INFINITY)
    }

    /// What is known of the room option `i` lies in or opens from.
    pub fn context(&self, i: usize) -> Context<'_> {
        match self.options[i] {
            GoalKind::Region(c) => {
                let c = &self.candidates[c];
                Context { rooms: Some(&c.distribution), classes: &c.classes }
            }
            GoalKind::Frontier(f) => {
                self.frontier_contexts.get(f).map(|c| Context { rooms: c.rooms.as_deref(), classes: &c.classes }).unwrap_or_default()
            }
        }
    }

    /// Where option `i` is: a region's centre, a frontier's nearest cell.
    fn point(&self, i: usize) -> [f64; 2] {
        match self.options[i] {
            GoalKind::Region(c) => [self.candidates[c].centroid[0], self.candidates[c].centroid[1]],
            GoalKind::Frontier(f) => self.frontiers[f].nearest,
        }
    }
}

/// What is known near a frontier: the mean room distribution of the labelled objects there
/// (`None` when none is), and every object's class.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrontierContext {
    pub rooms: Option<Vec<f64>>,
    pub classes: Vec<String>,
}

/// The goal being headed for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Goal {
    /// A candidate region: its centre and class.
    Region([f64; 3], RegionClass),
    /// A frontier: the centroid it was chosen by, its identity while kept (a frontier drifts as
    /// the unknown beyond it is uncovered), and its centroid now (what is given up on if it is).
    Frontier { anchor: [f64; 3], centre: [f64; 3] },
}

impl Goal {
    /// The point the goal is known by, for keeping it and for the progress rule.
    pub(super) fn anchor(&self) -> [f64; 3] {
        match *self {
            Goal::Region(point, _) | Goal::Frontier { anchor: point, .. } => point,
        }
    }
}

/// How the selected option was chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Basis {
    /// By the chooser's scores.
    Scored,
    /// By explore_lite's order, the chooser having scored none.
    ExploreLite,
}

/// The selector's answer: the chooser's score of every option, and the goal chosen, if any.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Selection {
    pub scores: Vec<f64>,
    pub chosen: Option<Chosen>,
}

/// The option selected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Chosen {
    /// Index into the offer's options.
    pub option: usize,
    pub basis: Basis,
    /// It is the goal headed for, still offered and kept.
    pub kept: bool,
}

/// Selects the goal among the offer's options: the chooser's best, or the goal headed for
/// while it is still offered and kept; explore_lite's cheapest frontier when the chooser
/// scores none; none when nothing is offered that either would go to.
pub(super) fn select(chooser: &mut dyn RegionChooser, offer: &Offer, headed_for: Option<Goal>, explored_radius: f64) -> Selection {
    let scores = chooser.score(offer);
    let current = headed_for.and_then(|goal| still_offered(goal, offer, explored_radius));
    if let Some(best) = best_of(offer, &scores) {
        let kept = current.filter(|&k| chooser.keeps(scores[k], scores[best]));
        let chosen = Chosen { option: kept.unwrap_or(best), basis: Basis::Scored, kept: kept.is_some() };
        return Selection { scores, chosen: Some(chosen) };
    }
    // explore_lite's order: frontiers come cheapest first
    let order: Vec<f64> = offer
        .options
        .iter()
        .map(|kind| match *kind {
            GoalKind::Frontier(f) => -(f as f64),
            GoalKind::Region(_) => f64::NEG_INFINITY,
        })
        .collect();
    let kept = current.filter(|&k| order[k].is_finite());
    let chosen =
        best_of(offer, &order).map(|best| Chosen { option: kept.unwrap_or(best), basis: Basis::ExploreLite, kept: kept.is_some() });
    Selection { scores, chosen }
}

/// The highest-scored option, the nearer on ties; `None` when none scores at all.
fn best_of(offer: &Offer, scores: &[f64]) -> Option<usize> {
    let distance = |i: usize| {
        let p = offer.point(i);
        (p[0] - offer.robot[0]).hypot(p[1] - offer.robot[1])
    };
    (0..offer.options.len())
        .filter(|&i| scores[i].is_finite())
        .max_by(|&a, &b| scores[a].total_cmp(&scores[b]).then(distance(b).total_cmp(&distance(a))))
}

/// The option that is the goal headed for, if it is still offered: the nearest candidate of
/// its class within `explored_radius` of it (a region's centre drifts as more of it is seen),
/// or the frontier whose centroid is nearest the one it was chosen by, within [`FRONTIER_KEEP`].
fn still_offered(goal: Goal, offer: &Offer, explored_radius: f64) -> Option<usize> {
    let apart = |i: usize| -> Option<f64> {
        match (offer.options[i], goal) {
            (GoalKind::Region(c), Goal::Region(point, class)) if offer.candidates[c].region == class => {
                Some(planar(&offer.candidates[c].centroid, &point)).filter(|d| *d <= explored_radius)
            }
            (GoalKind::Frontier(f), Goal::Frontier { anchor: point, .. }) => {
                let centroid = offer.frontiers[f].centroid;
                Some((centroid[0] - point[0]).hypot(centroid[1] - point[1])).filter(|d| *d <= FRONTIER_KEEP)
            }
            _ => None,
        }
    };
    (0..offer.options.len()).filter_map(|i| apart(i).map(|d| (d, i))).min_by(|a, b| a.0.total_cmp(&b.0)).map(|(_, i)| i)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::navigator::{FrontierOnlyChooser, NearestChooser, UtilityChooser};

    fn frontier(centroid: [f64; 2], nearest: [f64; 2]) -> Frontier {
        Frontier { size: 10, centroid, nearest, distance: nearest[0].hypot(nearest[1]) }
    }

    /// A frontier goal chosen by the centroid `at` (and still there).
    fn frontier_goal(at: [f64; 2]) -> Goal {
        Goal::Frontier { anchor: [at[0], at[1], 0.0], centre: [at[0], at[1], 0.0] }
    }

    fn region(class: usize, x: f64) -> Candidate {
        Candidate {
            region: RegionClass(class),
            centroid: [x, 0.0, 0.0],
            members: vec![0],
            confidence: 1.0,
            distribution: vec![],
            classes: vec![],
        }
    }

    fn offer<'a>(candidates: &'a [Candidate], frontiers: &'a [Frontier], costs: Vec<f64>) -> Offer<'a> {
        Offer::new([0.0; 3], candidates, frontiers, move || costs, Vec::new)
    }

    #[test]
    fn a_chooser_that_scores_nothing_leaves_the_choice_to_explore_lites_order_which_keeps_its_frontier() {
        // explore_lite's order is the frontiers' order: the first, though farther, is cheapest
        let frontiers = [frontier([5.0, 0.0], [4.0, 0.0]), frontier([1.0, 1.0], [1.0, 0.5])];
        let candidates = [region(0, 2.0)];
        let offered = offer(&candidates, &frontiers, vec![2.0, 4.0, 1.0]);
        let s = select(&mut FrontierOnlyChooser, &offered, None, 2.0).chosen.unwrap();
        assert_eq!((s.option, s.basis, s.kept), (1, Basis::ExploreLite, false));
        // the second frontier, headed for since, is kept while its centroid stays within 1 m
        let s = select(&mut FrontierOnlyChooser, &offered, Some(frontier_goal([1.5, 1.5])), 2.0).chosen.unwrap();
        assert_eq!((s.option, s.kept), (2, true));
        let s = select(&mut FrontierOnlyChooser, &offered, Some(frontier_goal([2.5, 1.0])), 2.0).chosen.unwrap();
        assert_eq!((s.option, s.kept), (1, false), "1.5 m from where it was: another frontier");
        assert_eq!(select(&mut FrontierOnlyChooser, &offer(&candidates, &[], vec![2.0]), None, 2.0).chosen, None, "no region for it");
    }

    #[test]
    fn a_frontier_headed_for_is_known_by_the_centroid_it_was_chosen_by_not_the_one_last_seen() {
        // its centroid has drifted step by step to 1.2 m from where it was chosen: another
        // frontier now, though each step was short, so the progress rule cannot be outrun
        let frontiers = [frontier([5.0, 0.0], [4.0, 0.0]), frontier([2.2, 1.0], [2.0, 0.5])];
        let offered = offer(&[], &frontiers, vec![4.0, 2.0]);
        let drifted = Goal::Frontier { anchor: [1.0, 1.0, 0.0], centre: [2.0, 1.0, 0.0] };
        let s = select(&mut FrontierOnlyChooser, &offered, Some(drifted), 2.0).chosen.unwrap();
        assert_eq!((s.option, s.kept), (0, false));
        let near = Goal::Frontier { anchor: [1.5, 1.0, 0.0], centre: [2.0, 1.0, 0.0] };
        assert!(select(&mut FrontierOnlyChooser, &offered, Some(near), 2.0).chosen.unwrap().kept, "0.7 m from its anchor");
    }

    #[test]
    fn a_region_goal_is_kept_while_a_candidate_of_its_class_is_near_it() {
        let candidates = [region(0, 1.0), region(1, 6.0)];
        let offered = offer(&candidates, &[], vec![1.0, 6.0]);
        let s = select(&mut NearestChooser, &offered, None, 2.0).chosen.unwrap();
        assert_eq!((s.option, s.basis), (0, Basis::Scored), "the nearest");
        // headed for the far one (its centre has drifted 1.5 m): kept, though not the best
        let s = select(&mut NearestChooser, &offered, Some(Goal::Region([4.5, 0.0, 0.0], RegionClass(1))), 2.0).chosen.unwrap();
        assert_eq!((s.option, s.kept), (1, true));
        // a goal of another class there is not this candidate
        let s = select(&mut NearestChooser, &offered, Some(Goal::Region([6.0, 0.0, 0.0], RegionClass(0))), 2.0).chosen.unwrap();
        assert_eq!((s.option, s.kept), (0, false));
    }

    #[test]
    fn srgnavs_goal_headed_for_gives_way_only_to_one_it_scores_below_eight_tenths_of() {
        // the blind utility: gain 1 over path length plus a 1 m standoff
        let frontiers = [frontier([1.0, 0.0], [1.0, 0.0]), frontier([5.0, 0.0], [5.0, 0.0])];
        let headed_for = Some(frontier_goal([5.0, 0.0]));
        // 1/(3.9+1) = 0.204 against 1/(3+1) = 0.25: over 0.8 of the best, kept
        let s = select(&mut UtilityChooser::blind(1.0), &offer(&[], &frontiers, vec![3.0, 3.9]), headed_for, 2.0);
        assert_eq!(s.chosen.map(|c| (c.option, c.kept)), Some((1, true)), "{:?}", s.scores);
        // against 1/(2.9+1) = 0.256: below 0.8 of it (0.205), given way
        let s = select(&mut UtilityChooser::blind(1.0), &offer(&[], &frontiers, vec![2.9, 3.9]), headed_for, 2.0);
        assert_eq!(s.chosen.map(|c| (c.option, c.kept)), Some((0, false)), "{:?}", s.scores);
    }
}
