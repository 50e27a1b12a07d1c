//! Tuning on training scenes, with one budget for every policy that has parameters: srgnav's
//! choice ([`ChoiceParams`]) and the semantics-blind baselines' ([`BaselineParams`]), each the
//! candidate with the highest SPL on episodes of the training scenes. The test scenes are never
//! seen, so the figures reported on them stay honest, and no policy is tuned more than another.

use super::metrics::Summary;
use super::{EvalConfig, EvalError, Policy, evaluate};
use crate::evaluation::Episode;
use crate::model::{BaselineFit, BaselineParams, ChoiceFit, ChoiceParams, GainSource, Model, Verification, VerificationFit};
use crate::scene::Scene;

/// Candidates each tuned policy compares at most: the baselines' grids' size.
pub const TUNING_BUDGET: usize = 28;

/// srgnav's candidates: every gain source with every pair of these sharpnesses (from the GCN's
/// probabilities as they are to only the likeliest goal counting, by powers of eight) and
/// standoffs (a metre to a room's width), 27 within the budget.
const SHARPNESS: [f64; 3] = [1.0, 8.0, 64.0];
const CHOICE_STANDOFF: [f64; 3] = [1.0, 2.0, 8.0];
/// nearest-frontier's standoffs, a metre to a room's width, doubling.
const STANDOFF: [f64; 4] = [1.0, 2.0, 4.0, 8.0];

/// explore_lite's `potential_scale` around its ROS 2 port's 3.0, doubling-ish either way.
const POTENTIAL_SCALE: [f64; 7] = [1.0, 2.0, 3.0, 5.0, 8.0, 13.0, 21.0];
/// explore_lite's `gain_scale`: its 1.0, or the size ignored.
const GAIN_SCALE: [f64; 2] = [0.0, 1.0];
/// explore_lite's `min_frontier_size`: its 0.75 m, or a frontier of a few 0.1 m cells kept.
const FRONTIER_SIZE: [f64; 2] = [0.25, 0.75];
/// nearest-frontier's `min_frontier_size`, from a few cells to a doorway's width and more, metres.
const NEAREST_FRONTIER_SIZE: [f64; 7] = [0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0];

/// The stop's verification candidates: frames a target must be seen in (one: the first
/// sighting; up to four), distinct places it must be seen from (one or two), and decisions
/// within reach before an unconfirmed one is given up (two to five). The sightings go from
/// the most, so that of equal candidates (the first of equals wins) the stricter is chosen.
const MIN_SIGHTINGS: [u32; 4] = [4, 3, 2, 1];
const MIN_VIEWPOINTS: [u32; 2] = [1, 2];
const CLOSE_LOOK_DECISIONS: [u32; 3] = [2, 3, 5];

/// A fit and every candidate compared for it.
pub type Tuned<F, P> = (F, Vec<Candidate<P>>);

/// One candidate's result on the training episodes.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate<P> {
    pub params: P,
    pub summary: Summary,
}

/// Every candidate's SPL on `episodes` of the training `scenes`, and the best as a
/// [`ChoiceFit`] (the first of equals: by gain source in `GainSource::ALL` order, then the least sharp and nearest).
pub fn tune_choice(
    model: &Model,
    scenes: &[Scene],
    episodes: &[Episode],
    config: &EvalConfig,
) -> Result<Tuned<ChoiceFit, ChoiceParams>, EvalError> {
    // co-occurrence with nothing counted would tell nothing: every such candidate blind
    let counted = !model.srg.co_occurrence.is_empty();
    let grid: Vec<ChoiceParams> = choice_grid().into_iter().filter(|p| counted || p.gain != GainSource::CoOccurrence).collect();
    let mut trial = model.clone();
    let candidates = compare(&grid, |params| {
        trial.choice = Some(ChoiceFit { params, scenes: 0, episodes: 0, spl: f64::NAN, candidates: 0 });
        evaluate(&trial, scenes, episodes, Policy::Srgnav, config)
    })?;
    let best = best(&candidates);
    let fit = ChoiceFit {
        params: best.params,
        scenes: scenes.len(),
        episodes: episodes.len(),
        spl: best.summary.spl.mean,
        candidates: candidates.len(),
    };
    Ok((fit, candidates))
}

/// srgnav's candidates: every gain source, sharpness and standoff of the grid.
pub fn choice_grid() -> Vec<ChoiceParams> {
    let mut grid = Vec::new();
    for gain in GainSource::ALL {
        for sharpness in SHARPNESS {
            for standoff in CHOICE_STANDOFF {
                grid.push(ChoiceParams { sharpness, standoff, gain });
            }
        }
    }
    grid
}

/// The grid a semantics-blind baseline is tuned over, [`TUNING_BUDGET`] candidates; `None` for
/// a policy without parameters of its own to tune.
pub fn baseline_grid(policy: Policy) -> Option<Vec<BaselineParams>> {
    let explore_lite = BaselineParams::default();
    let grid: Vec<BaselineParams> = match policy {
        Policy::Frontier => POTENTIAL_SCALE
            .iter()
            .flat_map(|&potential_scale| GAIN_SCALE.iter().map(move |&gain_scale| (potential_scale, gain_scale)))
            .flat_map(|(potential_scale, gain_scale)| {
                FRONTIER_SIZE.iter().map(move |&min_frontier_size| BaselineParams {
                    min_frontier_size,
                    potential_scale,
                    gain_scale,
                    ..explore_lite
                })
            })
            .collect(),
        Policy::NearestFrontier => NEAREST_FRONTIER_SIZE
            .iter()
            .flat_map(|&min_frontier_size| {
                STANDOFF.iter().map(move |&standoff| BaselineParams { min_frontier_size, standoff, ..explore_lite })
            })
            .collect(),
        _ => return None,
    };
    Some(grid)
}

/// Every candidate of the baseline's grid on `episodes` of the training `scenes`, and the best.
pub fn tune_baseline(
    model: &Model,
    scenes: &[Scene],
    episodes: &[Episode],
    config: &EvalConfig,
    policy: Policy,
) -> Result<Option<Tuned<BaselineFit, BaselineParams>>, EvalError> {
    let Some(grid) = baseline_grid(policy) else { return Ok(None) };
    let mut trial = model.clone();
    let candidates = compare(&grid, |params| {
        trial.baselines.insert(policy.name().to_owned(), BaselineFit { params, candidates: 0, scenes: 0, episodes: 0, spl: f64::NAN });
        evaluate(&trial, scenes, episodes, policy, config)
    })?;
    let best = best(&candidates);
    let fit = BaselineFit {
        params: best.params,
        candidates: candidates.len(),
        scenes: scenes.len(),
        episodes: episodes.len(),
        spl: best.summary.spl.mean,
    };
    Ok(Some((fit, candidates)))
}

/// The verification candidates: every combination of the counts above, the other
/// [`Verification`] fields at their defaults.
pub fn verification_grid() -> Vec<Verification> {
    let mut grid = Vec::new();
    for &min_sightings in &MIN_SIGHTINGS {
        for &min_viewpoints in &MIN_VIEWPOINTS {
            for &close_look_decisions in &CLOSE_LOOK_DECISIONS {
                grid.push(Verification { min_sightings, min_viewpoints, close_look_decisions, ..Verification::default() });
            }
        }
    }
    grid
}

/// Every verification candidate run by srgnav on `episodes` of the training `scenes`, and
/// the best by SPL (a false stop is a failure, so SPL weighs it): the stop is the
/// navigator's, so the fit is every policy's.
pub fn tune_verification(
    model: &Model,
    scenes: &[Scene],
    episodes: &[Episode],
    config: &EvalConfig,
) -> Result<Tuned<VerificationFit, Verification>, EvalError> {
    let grid = verification_grid();
    let mut trial = model.clone();
    let fit_of = |params: Verification, spl: f64, false_stops: f64| VerificationFit {
        params,
        candidates: grid.len(),
        scenes: scenes.len(),
        episodes: episodes.len(),
        detector: config.sim.detector.name().to_owned(),
        spl,
        false_stops,
    };
    let candidates = compare(&grid, |params| {
        trial.verification_fit = Some(fit_of(params, f64::NAN, f64::NAN));
        evaluate(&trial, scenes, episodes, Policy::Srgnav, config)
    })?;
    let best = best(&candidates);
    Ok((fit_of(best.params.clone(), best.summary.spl.mean, best.summary.false_stops.mean), candidates))
}

/// Each of `grid` run by `run`, with its summary.
fn compare<P: Clone>(
    grid: &[P],
    mut run: impl FnMut(P) -> Result<Vec<super::EpisodeResult>, EvalError>,
) -> Result<Vec<Candidate<P>>, EvalError> {
    grid.iter()
        .map(|params| {
            let outcomes: Vec<_> = run(params.clone())?.into_iter().map(|r| r.outcome).collect();
            Ok(Candidate { params: params.clone(), summary: Summary::of(outcomes.iter()) })
        })
        .collect()
}

/// The candidate of highest SPL, the first of equals; a NaN SPL (no episode) never wins.
fn best<P>(candidates: &[Candidate<P>]) -> &Candidate<P> {
    let best = candidates.iter().fold(None::<&Candidate<P>>, |best, c| match best {
        Some(b) if b.summary.spl.mean.is_nan() => Some(c),
        Some(b) if c.summary.spl.mean.partial_cmp(&b.summary.spl.mean) != Some(std::cmp::Ordering::Greater) => Some(b),
        _ => Some(c),
    });
    best.expect("the grid is not empty")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_tuned_policy_has_the_same_budget() {
        for policy in [Policy::Frontier, Policy::NearestFrontier] {
            let grid = baseline_grid(policy).expect("a baseline with parameters");
            assert_eq!(grid.len(), TUNING_BUDGET, "{policy:?}");
            let distinct: std::collections::BTreeSet<String> = grid.iter().map(|p| format!("{p:?}")).collect();
            assert_eq!(distinct.len(), grid.len(), "{policy:?}: no candidate twice");
        }
        assert!(baseline_grid(Policy::Paper).is_none());
        // srgnav's grid fits the budget, and holds every gain source
        let choice = choice_grid();
        assert!(choice.len() <= TUNING_BUDGET && choice.len() > TUNING_BUDGET - GainSource::ALL.len(), "{}", choice.len());
        assert!(GainSource::ALL.iter().all(|g| choice.iter().any(|c| c.gain == *g)));
        assert!(choice.contains(&ChoiceParams::default()), "the untuned choice is a candidate");
        // explore_lite's own parameters are among frontier's candidates
        assert!(baseline_grid(Policy::Frontier).unwrap().contains(&BaselineParams::default()));
    }

    #[test]
    fn the_verification_grid_holds_the_defaults_and_no_candidate_twice() {
        let grid = verification_grid();
        assert_eq!(grid.len(), MIN_SIGHTINGS.len() * MIN_VIEWPOINTS.len() * CLOSE_LOOK_DECISIONS.len());
        assert!(grid.contains(&Verification::default()));
        let distinct: std::collections::BTreeSet<String> = grid.iter().map(|p| format!("{p:?}")).collect();
        assert_eq!(distinct.len(), grid.len());
    }
}
