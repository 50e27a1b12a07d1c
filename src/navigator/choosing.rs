//! How candidate regions get their labels and scores: the pluggable halves of a policy.

use super::selector::Offer;
use crate::decision::{Detection, LiveAlgorithm1, LiveLabeler, LiveRooms, Ranker, RcnLabeler, RegionClass, RegionEstimator};
use crate::model::{ChoiceParams, GainSource, Model};
use crate::srg::TargetCoOccurrence;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Gives remembered objects region classes (method step 4, or a stand-in for comparison).
pub trait RegionLabeler: Send {
    /// The region classes labels are indices into.
    fn region_labels(&self) -> &[String];
    /// For each object, a probability distribution over the region classes, or `None`.
    fn distributions(&self, objects: &[Detection]) -> Vec<Option<Vec<f64>>>;
    /// The same labelling kept up to date from a memory's changes, equal to
    /// [`RegionLabeler::distributions`] over the whole memory, where the labeler has one.
    fn live(&self) -> Option<Box<dyn LiveLabeler>> {
        None
    }
}

/// A shared labeler (one estimator serves every episode of an evaluation).
impl<T: RegionLabeler + Sync> RegionLabeler for std::sync::Arc<T> {
    fn region_labels(&self) -> &[String] {
        (**self).region_labels()
    }
    fn distributions(&self, objects: &[Detection]) -> Vec<Option<Vec<f64>>> {
        (**self).distributions(objects)
    }
    fn live(&self) -> Option<Box<dyn LiveLabeler>> {
        (**self).live()
    }
}

impl RegionLabeler for RegionEstimator {
    fn region_labels(&self) -> &[String] {
        RegionEstimator::region_labels(self)
    }

    fn distributions(&self, objects: &[Detection]) -> Vec<Option<Vec<f64>>> {
        let mut out = vec![None; objects.len()];
        for o in self.estimate(objects).objects {
            out[o.detection] = Some(o.distribution);
        }
        out
    }

    fn live(&self) -> Option<Box<dyn LiveLabeler>> {
        Some(Box::new(LiveAlgorithm1::new(self.clone())))
    }
}

/// Room hypotheses: each object gets its room's posterior (rooms linked over open space; the
/// memory keeps no walls, so nothing blocks).
impl RegionLabeler for crate::decision::RoomEstimator {
    fn region_labels(&self) -> &[String] {
        crate::decision::RoomModel::region_labels(self)
    }

    fn distributions(&self, objects: &[Detection]) -> Vec<Option<Vec<f64>>> {
        crate::decision::rooms::per_detection(self, objects, self.params().link_distance, |_, _| false)
    }

    fn live(&self) -> Option<Box<dyn LiveLabeler>> {
        Some(Box::new(LiveRooms::new(self.clone())))
    }
}

/// The paper's RCN variant: a GCN over the detected objects' nearest-neighbour graph.
impl RegionLabeler for RcnLabeler {
    fn region_labels(&self) -> &[String] {
        RcnLabeler::region_labels(self)
    }

    fn distributions(&self, objects: &[Detection]) -> Vec<Option<Vec<f64>>> {
        RcnLabeler::distributions(self, objects)
    }
}

/// A candidate region as the chooser sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// One of the labeler's region classes.
    pub region: RegionClass,
    pub centroid: [f64; 3],
    /// Remembered objects in it.
    pub members: Vec<usize>,
    /// Mean probability the members give the class.
    pub confidence: f64,
    /// The members' mean distribution over the labeler's region classes.
    pub distribution: Vec<f64>,
    /// The members' object classes, one per member.
    pub classes: Vec<String>,
}

/// Which goal an option of an [`Offer`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GoalKind {
    /// A candidate region, by its index among the offer's candidates.
    Region(usize),
    /// A frontier, by its index among the offer's reachable frontiers (cheapest first by
    /// explore_lite's cost).
    Frontier(usize),
}

/// Scores the goals offered at a decision: the candidate regions and the reachable frontiers.
/// The goal selector ([`super::selector`]) takes the highest score, and keeps the goal headed
/// for while the chooser [keeps](RegionChooser::keeps) it; when the chooser scores no option,
/// explore_lite's order chooses among the frontiers.
pub trait RegionChooser: Send {
    /// One score per option of the offer, higher better; `NEG_INFINITY` for a goal this
    /// chooser does not go to.
    fn score(&mut self, offer: &Offer) -> Vec<f64>;
    /// Short name for explanations and reports.
    fn name(&self) -> &'static str;
    /// Whether the goal headed for, scoring `kept` now, stays the goal over the best option,
    /// scoring `best`: by default while it scores at all, so that the robot does not turn from
    /// a region or frontier it set out for.
    fn keeps(&self, kept: f64, _best: f64) -> bool {
        kept.is_finite()
    }
    /// Whether the scores read the remembered objects' region classes; when they do not, the
    /// objects are not labelled, which saves the estimate's cost.
    fn reads_regions(&self) -> bool {
        true
    }
}

/// The score of every region option by `region`, and none of the frontiers: for the choosers
/// that go to regions and leave frontiers to explore_lite's order once none is left.
fn regions_only(offer: &Offer, mut region: impl FnMut(&Candidate) -> f64) -> Vec<f64> {
    offer
        .options
        .iter()
        .map(|kind| match *kind {
            GoalKind::Region(i) => region(&offer.candidates[i]),
            GoalKind::Frontier(_) => f64::NEG_INFINITY,
        })
        .collect()
}

/// srgnav's choice (method step 5): cosine of the region class embedding with the target's.
pub struct EmbeddingChooser {
    scores: Vec<f64>,
}

impl EmbeddingChooser {
    /// `ranker` must be aligned with the labeler's region classes; `None` for an unknown target.
    pub fn new(ranker: &Ranker, target: &str) -> Option<Self> {
        Some(EmbeddingChooser { scores: ranker.target_scores(target)? })
    }
}

impl RegionChooser for EmbeddingChooser {
    fn score(&mut self, offer: &Offer) -> Vec<f64> {
        regions_only(offer, |c| self.scores.get(c.region.0).copied().unwrap_or(f64::NEG_INFINITY))
    }
    fn name(&self) -> &'static str {
        "srg-embedding"
    }
}

/// A random visible region: the floor any method must beat.
pub struct RandomChooser {
    rng: ChaCha8Rng,
}

impl RandomChooser {
    pub fn new(seed: u64) -> Self {
        RandomChooser { rng: ChaCha8Rng::seed_from_u64(seed) }
    }
}

impl RegionChooser for RandomChooser {
    fn score(&mut self, offer: &Offer) -> Vec<f64> {
        regions_only(offer, |_| self.rng.random::<f64>())
    }
    fn name(&self) -> &'static str {
        "random"
    }
}

/// The nearest unexplored visible region: a greedy, frontier-like explorer.
pub struct NearestChooser;

impl RegionChooser for NearestChooser {
    fn score(&mut self, offer: &Offer) -> Vec<f64> {
        regions_only(offer, |c| -super::memory::planar(&c.centroid, &offer.robot))
    }
    fn name(&self) -> &'static str {
        "nearest"
    }
}

/// No regions: every goal is a frontier, as explore_lite chooses them. The semantics-blind
/// baseline srgnav must beat.
pub struct FrontierOnlyChooser;

impl RegionChooser for FrontierOnlyChooser {
    fn score(&mut self, offer: &Offer) -> Vec<f64> {
        vec![f64::NEG_INFINITY; offer.options.len()]
    }
    fn name(&self) -> &'static str {
        "frontier"
    }
    fn reads_regions(&self) -> bool {
        false
    }
}

/// What is known of the room a goal lies in or opens from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Context<'a> {
    /// A distribution over the labeler's region classes; `None` when nothing labelled is there.
    pub rooms: Option<&'a [f64]>,
    /// The classes of the remembered objects there, one per object.
    pub classes: &'a [String],
}

/// Expected gain per cost over regions and frontiers together: srgnav's own choice.
///
/// The gain of a goal is the probability that the target is found through it, from one of the
/// model's [`GainSource`]s, tuned with the rest of the choice:
/// - `gcn`: for each region class, the GCN's own reading of its embeddings,
///   sigmoid(temperature × cosine(region, target)): the probability the GCN was trained to give
///   that the class lies on a valid path to the target (docs/method.md §3), averaged over the goal's room posterior;
/// - `includes`: the SRG's `includes` weight of each class for the target, p(target | room
///   class), averaged the same way;
/// - `co-occurrence`: the chance a region holding the classes seen there holds the target
///   ([`TargetCoOccurrence`]), with no room label at all.
///
/// A goal with nothing seen near it gets the prior (the average over the class prior, or the
/// target's base rate). Gains are sharpened by the learned [`ChoiceParams::sharpness`]. The
/// cost is the path length over the known map, plus [`ChoiceParams::standoff`] metres. When
/// every gain is equal (nothing seen near any goal, an unknown target) the evidence says
/// nothing, and the choice is the blind one: the nearest frontier by path (regions, if goals,
/// once no frontier is left).
pub struct UtilityChooser {
    lead: Lead,
    /// The gain of a goal with no context.
    prior_gain: f64,
    /// Whether candidate regions are goals, or only frontiers (scored by their context).
    regions: bool,
    standoff: f64,
    /// Semantics ignored: every gain equal, the nearest frontier by path length chosen.
    blind: bool,
    /// The true gains in place of the learned ones, where an evaluation knows them.
    oracle: Option<Box<dyn GainOracle>>,
}

/// Where a [`UtilityChooser`]'s gains come from.
enum Lead {
    /// Per region class of the labeler, the probability that the target is found through a
    /// room of it, already sharpened; read through the room posterior.
    ByRoom(Vec<f64>),
    /// The target's co-occurrence with the classes seen, sharpened by the power.
    ByObjects(TargetCoOccurrence, f64),
}

/// The true gain of every option of an offer, known only to an evaluation that has the
/// scene: 1 when the target is found through the goal, 0 when not. With it in place of the
/// learned gains, srgnav's choice is the ceiling for a prior (`perfect-prior`).
pub trait GainOracle: Send {
    /// One gain per option of the offer.
    fn gains(&mut self, offer: &Offer) -> Vec<f64>;
}

impl UtilityChooser {
    /// The GCN's gains: `ranker` aligned with the labeler's region classes, the model's training
    /// temperature, and the labeler's class prior (region counts; normalised here). An unknown
    /// target knows nothing: every gain is equal and every choice is the blind one.
    pub fn new(ranker: &Ranker, target: &str, temperature: f64, class_prior: &[f64], regions: bool, params: ChoiceParams) -> Self {
        let lead: Vec<f64> = match ranker.target_scores(target) {
            Some(cosines) => cosines.iter().map(|c| 1.0 / (1.0 + (-temperature * c).exp())).collect(),
            None => vec![0.5; class_prior.len()],
        };
        Self::by_room(lead, class_prior, regions, params)
    }

    /// Gains per region class `lead` (unsharpened), read through the room posterior.
    fn by_room(lead: Vec<f64>, class_prior: &[f64], regions: bool, params: ChoiceParams) -> Self {
        let lead: Vec<f64> = lead.into_iter().map(|l| l.powf(params.sharpness)).collect();
        let total: f64 = class_prior.iter().sum();
        let prior_gain = if total > 0.0 {
            lead.iter().zip(class_prior).map(|(l, p)| l * p / total).sum()
        } else {
            lead.iter().sum::<f64>() / lead.len().max(1) as f64
        };
        UtilityChooser { lead: Lead::ByRoom(lead), prior_gain, regions, standoff: params.standoff, blind: false, oracle: None }
    }

    /// Gains from what is found with the target (`co`, for the target), sharpened.
    pub fn by_co_occurrence(co: TargetCoOccurrence, regions: bool, params: ChoiceParams) -> Self {
        let prior_gain = co.base_rate().powf(params.sharpness);
        let lead = Lead::ByObjects(co, params.sharpness);
        UtilityChooser { lead, prior_gain, regions, standoff: params.standoff, blind: false, oracle: None }
    }

    /// srgnav's choice for `target` with `model`'s tuned [`ChoiceParams`] and the gain source
    /// they name, over the labeler's region classes `labels`: the GCN's embeddings and
    /// training temperature, the SRG's `includes`, or its co-occurrence; the class prior is the
    /// SRG's region counts.
    pub fn from_model(model: &Model, labels: &[String], target: &str, regions: bool) -> Self {
        Self::with_params(model, model.choice_params(), labels, target, regions)
    }

    /// The same with `params` in place of the model's tuned ones.
    pub fn with_params(model: &Model, params: ChoiceParams, labels: &[String], target: &str, regions: bool) -> Self {
        let prior: Vec<f64> = labels.iter().map(|l| model.srg.region_instances.get(l).copied().unwrap_or(0) as f64).collect();
        match params.gain {
            GainSource::Gcn => {
                let ranker = Ranker::from_model(model, labels);
                UtilityChooser::new(&ranker, target, model.training.parameters.temperature, &prior, regions, params)
            }
            GainSource::Includes => {
                let lead = labels.iter().map(|l| model.srg.includes_weight(l, target)).collect();
                UtilityChooser::by_room(lead, &prior, regions, params)
            }
            GainSource::CoOccurrence => UtilityChooser::by_co_occurrence(model.srg.co_occurrence.for_target(target), regions, params),
        }
    }

    /// The same choice with semantics ignored: the nearest frontier by path length (plus
    /// `standoff`), goals at their nearest cell. It measures what the semantics add.
    pub fn blind(standoff: f64) -> Self {
        UtilityChooser { lead: Lead::ByRoom(Vec::new()), prior_gain: 1.0, regions: false, standoff, blind: true, oracle: None }
    }

    /// The same choice with the learned gains replaced by `oracle`'s true ones: what it would
    /// do with a perfect prior, everything else (costs, standoff, keeping, fallback) the same.
    pub fn with_true_gains(self, oracle: Box<dyn GainOracle>) -> Self {
        UtilityChooser { oracle: Some(oracle), blind: false, ..self }
    }

    /// The probability that the target is found through a goal of this context.
    pub fn gain(&self, context: Context) -> f64 {
        if self.blind {
            return self.prior_gain;
        }
        match &self.lead {
            Lead::ByRoom(lead) => match context.rooms {
                Some(q) if !q.is_empty() => q.iter().zip(lead).map(|(p, l)| p * l).sum(),
                _ => self.prior_gain,
            },
            Lead::ByObjects(_, _) if context.classes.is_empty() => self.prior_gain,
            Lead::ByObjects(co, sharpness) => co.given(context.classes).powf(*sharpness),
        }
    }
}

impl RegionChooser for UtilityChooser {
    fn score(&mut self, offer: &Offer) -> Vec<f64> {
        let selectable = |kind: &GoalKind| self.regions || matches!(kind, GoalKind::Frontier(_));
        // blind, every gain is the same: no context is asked for
        let mut gains: Vec<f64> = match &mut self.oracle {
            Some(oracle) => oracle.gains(offer),
            None => (0..offer.options.len()).map(|i| if self.blind { self.prior_gain } else { self.gain(offer.context(i)) }).collect(),
        };
        // only goals that can be chosen tell anything apart
        let (lo, hi) = offer
            .options
            .iter()
            .zip(&gains)
            .filter(|(kind, _)| selectable(kind))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, g)| (lo.min(*g), hi.max(*g)));
        // equal gains know nothing (relatively: sharpened gains can be tiny and still far
        // apart), and true gains that are all 0 know of no way to the target: the choice is
        // the blind one, the nearest frontier by path, regions only once no frontier is left
        // (true gains that are all 1 know where to go, and go by path length too)
        let knows_nothing = match self.oracle {
            Some(_) => hi <= 0.0,
            None => hi - lo <= EQUAL_GAINS * hi.abs(),
        };
        let frontiers = offer.options.iter().any(|kind| matches!(kind, GoalKind::Frontier(_)));
        if knows_nothing {
            for (gain, kind) in gains.iter_mut().zip(&offer.options) {
                *gain = if frontiers && matches!(kind, GoalKind::Region(_)) { f64::NEG_INFINITY } else { 1.0 };
            }
        }
        let score = |(i, (kind, gain)): (usize, (&GoalKind, f64))| {
            if selectable(kind) { gain / (offer.cost(i).max(0.0) + self.standoff) } else { f64::NEG_INFINITY }
        };
        offer.options.iter().zip(gains).enumerate().map(score).collect()
    }
    fn name(&self) -> &'static str {
        match (self.blind, self.regions) {
            _ if self.oracle.is_some() => "utility with the true gains",
            (true, _) => "nearest-frontier",
            (false, true) => "utility over regions and frontiers",
            (false, false) => "utility over frontiers",
        }
    }
    /// Chosen afresh at every decision, as what the last step revealed moves the scores; the
    /// goal headed for stays while it scores within [`KEEP_SHARE`] of the best, so that two
    /// near-equal goals do not take turns (and the progress rule sees one goal).
    fn keeps(&self, kept: f64, best: f64) -> bool {
        kept >= KEEP_SHARE * best
    }
    /// Room classes are read unless nothing needs them: blind, or frontiers by co-occurrence alone.
    fn reads_regions(&self) -> bool {
        !self.blind && (self.regions || matches!(self.lead, Lead::ByRoom(_)))
    }
}

/// Gains closer than this share of the highest are equal: they tell no goal apart.
const EQUAL_GAINS: f64 = 1e-9;

/// The goal headed for is kept while its utility is at least this share of the best's.
const KEEP_SHARE: f64 = 0.8;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exploration::Frontier;
    use crate::navigator::FrontierContext;
    use std::collections::HashMap;

    /// A context known by its room posterior alone.
    fn rooms(q: &[f64]) -> Context<'_> {
        Context { rooms: Some(q), classes: &[] }
    }

    /// Two region classes, 0 and 1; the target's embedding is class 0's, orthogonal to 1's.
    fn chooser(params: ChoiceParams) -> UtilityChooser {
        let ranker = Ranker::new(vec![vec![1.0, 0.0], vec![0.0, 1.0]], HashMap::from([("sink".to_string(), vec![1.0, 0.0])]));
        // temperature 2: lead 0 = sigmoid(2), lead 1 = sigmoid(0) = 0.5
        UtilityChooser::new(&ranker, "sink", 2.0, &[1.0, 3.0], true, params)
    }

    /// The chooser's scores of an offer of regions (path length, distribution) and frontiers
    /// (path length, context), in that order.
    fn scores(c: &mut impl RegionChooser, regions: &[(f64, Vec<f64>)], frontiers: &[(f64, Option<Vec<f64>>)]) -> Vec<f64> {
        let candidates: Vec<Candidate> = regions
            .iter()
            .map(|(_, d)| Candidate {
                region: RegionClass(0),
                centroid: [0.0; 3],
                members: vec![0],
                confidence: 1.0,
                distribution: d.clone(),
                classes: Vec::new(),
            })
            .collect();
        let found: Vec<Frontier> =
            frontiers.iter().map(|_| Frontier { size: 10, centroid: [0.0; 2], nearest: [0.0; 2], distance: 0.0 }).collect();
        let costs: Vec<f64> = regions.iter().map(|r| r.0).chain(frontiers.iter().map(|f| f.0)).collect();
        let contexts: Vec<FrontierContext> =
            frontiers.iter().map(|f| FrontierContext { rooms: f.1.clone(), classes: Vec::new() }).collect();
        c.score(&Offer::new([0.0; 3], &candidates, &found, move || costs, move || contexts))
    }

    #[test]
    fn gains_are_the_gcn_probabilities_over_what_is_known_and_the_prior_otherwise() {
        let c = chooser(ChoiceParams { sharpness: 1.0, standoff: 1.0, ..ChoiceParams::default() });
        let lead0 = 1.0 / (1.0 + (-2.0f64).exp());
        assert!((c.gain(rooms(&[1.0, 0.0])) - lead0).abs() < 1e-12);
        assert!((c.gain(rooms(&[0.5, 0.5])) - (0.5 * lead0 + 0.25)).abs() < 1e-12);
        // no context: the prior is 1:3 over the two classes
        assert!((c.gain(Context::default()) - (0.25 * lead0 + 0.75 * 0.5)).abs() < 1e-12);
        // sharpness 2 squares each class's probability
        let sharp = chooser(ChoiceParams { sharpness: 2.0, standoff: 1.0, ..ChoiceParams::default() });
        assert!((sharp.gain(rooms(&[0.0, 1.0])) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn a_near_likely_region_beats_a_far_one_of_equal_likelihood_and_likelihood_can_beat_distance() {
        let mut c = chooser(ChoiceParams { sharpness: 1.0, standoff: 1.0, ..ChoiceParams::default() });
        let kitchen = vec![1.0, 0.0];
        let scores = scores(&mut c, &[(9.0, kitchen.clone()), (1.0, kitchen.clone())], &[(1.0, Some(vec![0.0, 1.0]))]);
        let lead0 = 1.0 / (1.0 + (-2.0f64).exp());
        // gain per metre of path plus the 1 m standoff
        assert!((scores[0] - lead0 / 10.0).abs() < 1e-12 && (scores[1] - lead0 / 2.0).abs() < 1e-12);
        assert!(scores[1] > scores[0], "the near one of two equally likely regions");
        // the frontier by an unlikely room, as near as the near region: 0.5 / 2
        assert!((scores[2] - 0.25).abs() < 1e-12);
        assert!(scores[1] > scores[2], "{scores:?}");
        // sharper gains let a likely goal 3 m away beat an unlikely one at 1 m:
        // 0.88^8 / 4 = 0.090 against 0.5^8 / 2 = 0.002
        let mut sharp = chooser(ChoiceParams { sharpness: 8.0, standoff: 1.0, ..ChoiceParams::default() });
        let sharp_scores = super::tests::scores(&mut sharp, &[], &[(3.0, Some(kitchen)), (1.0, Some(vec![0.0, 1.0]))]);
        assert!(sharp_scores[0] > sharp_scores[1], "{sharp_scores:?}");
    }

    /// Gives the frontiers the gains it holds, in order.
    struct Told(Vec<f64>);

    impl GainOracle for Told {
        fn gains(&mut self, offer: &Offer) -> Vec<f64> {
            (0..offer.options.len()).map(|i| self.0.get(i).copied().unwrap_or(0.0)).collect()
        }
    }

    #[test]
    fn with_the_true_gains_the_same_choice_goes_the_way_the_target_is_whatever_the_learned_gains_say() {
        let likely = Some(vec![1.0, 0.0]);
        let unlikely = Some(vec![0.0, 1.0]);
        // learned: the near frontier by the likely room wins
        let learned = scores(&mut chooser(ChoiceParams::default()), &[], &[(1.0, likely.clone()), (6.0, unlikely.clone())]);
        assert!(learned[0] > learned[1], "{learned:?}");
        // the truth: the target lies beyond the far one; gain per metre of path plus the standoff
        let mut told = chooser(ChoiceParams { sharpness: 1.0, standoff: 1.0, ..ChoiceParams::default() })
            .with_true_gains(Box::new(Told(vec![0.0, 1.0])));
        let truth = scores(&mut told, &[], &[(1.0, likely.clone()), (6.0, unlikely.clone())]);
        assert_eq!(truth, vec![0.0, 1.0 / 7.0]);
        assert_eq!(told.name(), "utility with the true gains");
        // both lead to it: the nearer, by path length
        let mut both = chooser(ChoiceParams { sharpness: 1.0, standoff: 1.0, ..ChoiceParams::default() })
            .with_true_gains(Box::new(Told(vec![1.0, 1.0])));
        assert_eq!(scores(&mut both, &[], &[(1.0, likely.clone()), (6.0, unlikely.clone())]), vec![0.5, 1.0 / 7.0]);
        // nothing leads anywhere: the gains tell nothing, and the blind choice goes to the nearer
        let mut none = chooser(ChoiceParams { sharpness: 1.0, standoff: 1.0, ..ChoiceParams::default() })
            .with_true_gains(Box::new(Told(vec![0.0, 0.0])));
        assert_eq!(scores(&mut none, &[], &[(1.0, likely), (6.0, unlikely)]), vec![0.5, 1.0 / 7.0]);
    }

    #[test]
    fn with_every_gain_equal_the_choice_is_the_blind_one_nearest_by_path() {
        let blind = scores(&mut UtilityChooser::blind(1.0), &[], &[(1.0, None), (5.0, None)]);
        let mut c = chooser(ChoiceParams::default());
        let same = Some(vec![0.5, 0.5]);
        assert_eq!(scores(&mut c, &[], &[(1.0, same.clone()), (5.0, same)]), blind);
        // an unknown target: every class equally likely to lead to it
        let ranker = Ranker::new(vec![vec![1.0, 0.0], vec![0.0, 1.0]], HashMap::new());
        let mut unknown = UtilityChooser::new(&ranker, "spaceship", 2.0, &[1.0, 3.0], false, ChoiceParams::default());
        let apart = [(1.0, Some(vec![1.0, 0.0])), (5.0, Some(vec![0.0, 1.0]))];
        assert_eq!(scores(&mut unknown, &[], &apart), blind);
        // only frontiers are goals: a region that would score differently tells them no more apart
        let mut frontiers_only = UtilityChooser::new(
            &Ranker::new(vec![vec![1.0, 0.0], vec![0.0, 1.0]], HashMap::from([("sink".to_string(), vec![1.0, 0.0])])),
            "sink",
            2.0,
            &[1.0, 3.0],
            false,
            ChoiceParams::default(),
        );
        let with_region = scores(&mut frontiers_only, &[(1.0, vec![1.0, 0.0])], &[(1.0, None), (5.0, None)]);
        assert_eq!(with_region, [&[f64::NEG_INFINITY][..], &blind].concat(), "a region is no goal of it");
        // with no frontier left, regions of equal gain go by path length
        let regions = scores(&mut c, &[(3.0, vec![0.5, 0.5]), (1.0, vec![0.5, 0.5])], &[]);
        assert!(regions[1] > regions[0], "{regions:?}");
        // once the gains differ, they count: the far frontier by the likely room wins
        let learned = scores(&mut c, &[], &[(1.0, Some(vec![0.0, 1.0])), (1.5, Some(vec![1.0, 0.0]))]);
        assert!(learned[1] > learned[0], "{learned:?}");
    }

    #[test]
    fn sharpened_gains_far_apart_are_not_equal_however_small() {
        // temperature 0.5 and sharpness 64: lead 0 = sigmoid(0.5)^64 ~ 6e-14, lead 1 = 0.5^64
        // ~ 5e-20, both far under any absolute tolerance and a million times apart
        let ranker = Ranker::new(vec![vec![1.0, 0.0], vec![0.0, 1.0]], HashMap::from([("sink".to_string(), vec![1.0, 0.0])]));
        let params = ChoiceParams { sharpness: 64.0, standoff: 1.0, ..ChoiceParams::default() };
        let mut c = UtilityChooser::new(&ranker, "sink", 0.5, &[1.0, 3.0], false, params);
        let s = scores(&mut c, &[], &[(1.0, Some(vec![0.0, 1.0])), (9.0, Some(vec![1.0, 0.0]))]);
        assert!(s[1] > s[0], "the far frontier by the likely room: {s:?}");
        // regions as goals too: with nothing told apart, a frontier, not the nearer region
        let mut both = UtilityChooser::new(
            &Ranker::new(vec![vec![1.0, 0.0], vec![0.0, 1.0]], HashMap::new()),
            "spaceship",
            2.0,
            &[1.0, 3.0],
            true,
            ChoiceParams::default(),
        );
        let s = scores(&mut both, &[(0.5, vec![1.0, 0.0])], &[(3.0, None)]);
        assert_eq!(s[0], f64::NEG_INFINITY, "{s:?}");
        assert!(s[1].is_finite());
    }

    /// Four regions: sink and toilet twice, sink and oven, bed alone.
    fn counted() -> crate::srg::CoOccurrence {
        let mut c = crate::srg::CoOccurrence::default();
        for classes in [&["sink", "toilet"][..], &["sink", "toilet"], &["sink", "oven"], &["bed"]] {
            c.add_region(classes.iter().copied());
        }
        c
    }

    #[test]
    fn by_co_occurrence_a_frontier_near_what_the_target_is_found_with_gains_most() {
        let params = ChoiceParams { sharpness: 1.0, standoff: 1.0, gain: GainSource::CoOccurrence };
        let c = UtilityChooser::by_co_occurrence(counted().for_target("toilet"), false, params);
        let (sink, oven) = (["sink".to_string()], ["oven".to_string()]);
        // hand-computed: base 2/4; a sink (2 + 0.5) / (3 + 1); an oven (0 + 0.5) / (1 + 1)
        assert_eq!(c.gain(Context::default()), 0.5);
        assert!((c.gain(Context { rooms: None, classes: &sink }) - 0.625).abs() < 1e-12);
        assert!((c.gain(Context { rooms: None, classes: &oven }) - 0.25).abs() < 1e-12);
        // no room label is read, and none is needed unless regions are goals
        assert!(!c.reads_regions());
        assert!(UtilityChooser::by_co_occurrence(counted().for_target("toilet"), true, params).reads_regions());
        // the sharpness squares it
        let sharp = UtilityChooser::by_co_occurrence(counted().for_target("toilet"), false, ChoiceParams { sharpness: 2.0, ..params });
        assert!((sharp.gain(Context { rooms: None, classes: &sink }) - 0.625f64.powi(2)).abs() < 1e-12);
        assert_eq!(sharp.gain(Context::default()), 0.25);
    }
}
