//! Learning srgnav's choice on training scenes: [`ChoiceParams`] by grid search, the pair
//! with the highest SPL of [`Policy::Srgnav`] on episodes of the training scenes. The test
//! scenes are never seen, so the figures reported on them stay honest.

use super::metrics::Summary;
use super::{EvalConfig, EvalError, Policy, evaluate};
use crate::evaluation::Episode;
use crate::model::{ChoiceFit, ChoiceParams, Model};
use crate::scene::Scene;

/// The candidates compared: every pair of these sharpnesses and standoffs.
pub(super) const SHARPNESS: [f64; 7] = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0];
pub(super) const STANDOFF: [f64; 4] = [1.0, 2.0, 4.0, 8.0];

/// One candidate's result on the training episodes.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    pub params: ChoiceParams,
    pub summary: Summary,
}

/// Every candidate's SPL on `episodes` of the training `scenes`, and the best as a
/// [`ChoiceFit`] (the first of equals, so the least sharp and nearest).
pub fn tune_choice(
    model: &Model,
    scenes: &[Scene],
    episodes: &[Episode],
    config: &EvalConfig,
) -> Result<(ChoiceFit, Vec<Candidate>), EvalError> {
    let mut candidates = Vec::new();
    let mut trial = model.clone();
    for sharpness in SHARPNESS {
        for standoff in STANDOFF {
            let params = ChoiceParams { sharpness, standoff };
            trial.choice = Some(ChoiceFit { params, scenes: 0, episodes: 0, spl: f64::NAN });
            let results = evaluate(&trial, scenes, episodes, Policy::Srgnav, config)?;
            let outcomes: Vec<_> = results.into_iter().map(|r| r.outcome).collect();
            candidates.push(Candidate { params, summary: Summary::of(outcomes.iter()) });
        }
    }
    // the first of equals; a NaN SPL (no episode) never wins
    let best = candidates.iter().fold(None::<&Candidate>, |best, c| match best {
        Some(b) if b.summary.spl.mean.is_nan() => Some(c),
        Some(b) if c.summary.spl.mean.partial_cmp(&b.summary.spl.mean) != Some(std::cmp::Ordering::Greater) => Some(b),
        _ => Some(c),
    });
    let best = best.expect("the grid is not empty");
    let fit = ChoiceFit { params: best.params, scenes: scenes.len(), episodes: episodes.len(), spl: best.summary.spl.mean };
    Ok((fit, candidates))
}
