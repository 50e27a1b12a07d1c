//! The evaluation plan (what to compare, `config/evaluation.yaml`) and the Markdown tables of
//! the report.

use super::Policy;
use super::metrics::{Estimate, Summary};
use crate::navigator::EstimationScope;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// What `srgnav eval` compares.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    pub version: u32,
    pub episodes_per_scene: usize,
    pub seed: u64,
    /// Model name -> model file.
    pub models: BTreeMap<String, PathBuf>,
    /// Model name -> RCN file, for the rcn policy.
    #[serde(default)]
    pub rcn: BTreeMap<String, PathBuf>,
    pub splits: Vec<SplitPlan>,
    #[serde(default)]
    pub ablation: Option<AblationPlan>,
    #[serde(default)]
    pub estimation_cost: Option<CostPlan>,
    /// Step budgets for the success-versus-budget plot.
    #[serde(default = "default_budgets")]
    pub budgets: Vec<u32>,
}

fn default_budgets() -> Vec<u32> {
    (1..=14).map(|i| i * 25).collect()
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SplitPlan {
    pub name: String,
    /// Scene files or folders.
    pub scenes: Vec<PathBuf>,
    /// Names from `models`.
    pub models: Vec<String>,
    /// Episodes file to use; generated (and written beside the results) when absent.
    #[serde(default)]
    pub episodes: Option<PathBuf>,
    #[serde(default = "all_policies")]
    pub policies: Vec<Policy>,
    /// Published figures to show beside ours.
    #[serde(default)]
    pub paper: Option<PaperFigures>,
    /// What srgnav should achieve here against other policies.
    #[serde(default)]
    pub aims: Vec<Aim>,
}

/// An aim: srgnav's SPL minus `versus`'s, paired on the same episodes. Met when srgnav is
/// better at 95% by at least `min_gain` on average, or, with `not_worse`, when it is not worse
/// at 95%.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Aim {
    pub versus: Policy,
    #[serde(default)]
    pub min_gain: f64,
    #[serde(default)]
    pub not_worse: bool,
}

impl Aim {
    /// What the aim asks, in words.
    pub fn wording(&self) -> String {
        match (self.not_worse, self.min_gain > 0.0) {
            (true, _) => format!("srgnav not worse than {} at 95%", self.versus.name()),
            (false, true) => format!("srgnav's SPL at least {} + {} (paired, better at 95%)", self.versus.name(), self.min_gain),
            (false, false) => format!("srgnav's SPL above {}'s (paired, better at 95%)", self.versus.name()),
        }
    }

    /// Whether `paired` (srgnav minus `versus`) meets it, and if not, why.
    pub fn judge(&self, paired: &Paired) -> (bool, String) {
        let d = &paired.difference;
        if !(d.mean.is_finite() && d.ci95.is_finite()) {
            return (false, "not measured: too few paired episodes for an interval".into());
        }
        let (low, high) = (d.mean - d.ci95, d.mean + d.ci95);
        if self.not_worse {
            return if high >= 0.0 { (true, "met".into()) } else { (false, format!("not met: worse at 95% (upper bound {high:+.3})")) };
        }
        match (low > 0.0, d.mean >= self.min_gain) {
            (true, true) => (true, "met".into()),
            (false, _) => (false, format!("not met: not better at 95% (lower bound {low:+.3})")),
            (true, false) => (false, format!("not met: better at 95%, but by {:+.3} on average, under {}", d.mean, self.min_gain)),
        }
    }
}

fn all_policies() -> Vec<Policy> {
    Policy::ALL.to_vec()
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperFigures {
    pub label: String,
    pub success: f64,
    pub spl: f64,
    pub soft_spl: f64,
    pub dts: f64,
}

/// Algorithm 1's `max_distance` and `k` varied for srgnav on one split (the paper's Tables 5-6).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AblationPlan {
    pub split: String,
    pub model: String,
    pub max_distance: Vec<f64>,
    pub k: Vec<usize>,
    /// What Algorithm 1 runs on; the first is the one d and k vary under.
    #[serde(default = "default_scopes")]
    pub estimation_scope: Vec<EstimationScope>,
}

fn default_scopes() -> Vec<EstimationScope> {
    vec![EstimationScope::Memory]
}

/// SRG estimation against the RCN: what learning and running each costs, and how often each
/// labels an object's region right (the paper's H2).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostPlan {
    /// Name from `models` (and `rcn`).
    pub model: String,
    /// Scenes the SRG is learnt from, to time it.
    pub train_scenes: Vec<PathBuf>,
    /// Scenes whose frames both estimators label.
    pub test_scenes: Vec<PathBuf>,
    /// Further test sets for the estimation quality table, by name (e.g. a real scene).
    #[serde(default)]
    pub quality_sets: std::collections::BTreeMap<String, Vec<PathBuf>>,
}

/// One estimator's quality on one test set.
pub struct QualityRow {
    pub set: String,
    pub estimator: String,
    pub quality: super::labelling::LabelQuality,
}

/// Top-1 per object and per room, Brier score and calibration error.
pub fn quality_table(rows: &[QualityRow]) -> String {
    let mut out = String::from(
        "| test frames | estimator | objects | rooms | top-1 per object | top-1 per room | Brier | calibration error |\n|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let q = &r.quality;
        out += &format!(
            "| {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} |\n",
            r.set, r.estimator, q.objects, q.rooms, q.object_top1, q.room_top1, q.brier, q.calibration_error
        );
    }
    out
}

/// One estimator's costs and accuracy.
pub struct CostRow {
    pub estimator: String,
    pub learning: String,
    pub learning_seconds: f64,
    pub inference_micros: f64,
    pub accuracy: f64,
}

pub fn cost_table(rows: &[CostRow], frames: usize, objects: usize) -> String {
    let mut out = format!(
        "| estimator | learns by | learning time | inference per frame | accuracy on {frames} held-out frames ({objects} objects) |\n|---|---|---:|---:|---:|\n"
    );
    for r in rows {
        let learning =
            if r.learning_seconds < 1.0 { format!("{:.2} ms", r.learning_seconds * 1e3) } else { format!("{:.1} s", r.learning_seconds) };
        out += &format!("| {} | {} | {learning} | {:.1} µs | {:.3} |\n", r.estimator, r.learning, r.inference_micros, r.accuracy);
    }
    out
}

fn cell(e: &Estimate, digits: usize) -> String {
    if e.ci95.is_finite() { format!("{:.digits$} ± {:.digits$}", e.mean, e.ci95) } else { format!("{:.digits$}", e.mean) }
}

/// One row of a results table.
pub struct Row {
    pub policy: String,
    pub model: String,
    pub summary: Summary,
}

/// A Markdown table of Success, SPL, SoftSPL and DTS (mean ± 95% CI), with the paper's row last.
pub fn metrics_table(rows: &[Row], paper: Option<&PaperFigures>) -> String {
    let mut out = String::from("| policy | model | episodes | Success | SPL | SoftSPL | DTS (m) |\n|---|---|---:|---|---|---|---|\n");
    for r in rows {
        let s = &r.summary;
        out += &format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            r.policy,
            r.model,
            s.episodes,
            cell(&s.success, 3),
            cell(&s.spl, 3),
            cell(&s.soft_spl, 3),
            cell(&s.dts, 2)
        );
    }
    if let Some(p) = paper {
        out += &format!("| {} | | | {:.3} | {:.3} | {:.3} | {:.2} |\n", p.label, p.success, p.spl, p.soft_spl, p.dts);
    }
    out
}

/// One ablation setting and its summary.
pub struct AblationRow {
    pub scope: EstimationScope,
    pub max_distance: f64,
    pub k: usize,
    pub summary: Summary,
}

/// The ablation grid: one row per (scope, d, k).
pub fn ablation_table(rows: &[AblationRow]) -> String {
    let mut out = String::from("| estimation over | d (m) | k | Success | SPL | SoftSPL | DTS (m) |\n|---|---:|---:|---|---|---|---|\n");
    for r in rows {
        let s = &r.summary;
        let scope = match r.scope {
            EstimationScope::Memory => "remembered objects",
            EstimationScope::Frame => "each frame",
        };
        out += &format!(
            "| {scope} | {} | {} | {} | {} | {} | {} |\n",
            r.max_distance,
            r.k,
            cell(&s.success, 3),
            cell(&s.spl, 3),
            cell(&s.soft_spl, 3),
            cell(&s.dts, 2)
        );
    }
    out
}

/// A paired difference of per-episode SPL on the same episodes, with its 95% interval.
#[derive(Clone, Copy, Debug)]
pub struct Paired {
    pub difference: Estimate,
}

impl Paired {
    /// `a` minus `b`, episode by episode (the two lists hold the same episodes in one order).
    pub fn spl(a: &[super::EpisodeResult], b: &[super::EpisodeResult]) -> Paired {
        debug_assert!(a.iter().zip(b).all(|(x, y)| (x.scene.as_str(), x.episode) == (y.scene.as_str(), y.episode)));
        Paired { difference: Estimate::of(a.iter().zip(b).map(|(x, y)| super::metrics::spl(&x.outcome) - super::metrics::spl(&y.outcome))) }
    }

    /// "better", "worse" or "no significant difference", at 95%.
    pub fn verdict(&self) -> &'static str {
        let d = &self.difference;
        if d.mean - d.ci95 > 0.0 {
            "better"
        } else if d.mean + d.ci95 < 0.0 {
            "worse"
        } else {
            "no significant difference"
        }
    }
}

/// Where each policy's goals went and why its episodes ended.
pub struct GoalRow {
    pub policy: String,
    pub outcomes: Vec<super::EpisodeOutcome>,
}

/// A Markdown table: per policy, the share of its goals that were regions, frontiers and seen
/// targets, and the share of episodes ending each way.
pub fn goal_table(rows: &[GoalRow]) -> String {
    use super::metrics::EndReason;
    let mut out = String::from("| policy | region goals | frontier goals | target goals |");
    for reason in EndReason::ALL {
        out += &format!(" {} |", reason.name());
    }
    out += "\n|---|---:|---:|---:|";
    out += &"---:|".repeat(EndReason::ALL.len());
    out += "\n";
    for r in rows {
        let (regions, frontiers, targets) = r.outcomes.iter().fold((0u64, 0u64, 0u64), |(a, b, c), o| {
            (a + u64::from(o.goals.regions), b + u64::from(o.goals.frontiers), c + u64::from(o.goals.targets))
        });
        let goals = (regions + frontiers + targets).max(1) as f64;
        let share = |n: u64| if regions + frontiers + targets == 0 { "-".to_string() } else { format!("{:.2}", n as f64 / goals) };
        out += &format!("| {} | {} | {} | {} |", r.policy, share(regions), share(frontiers), share(targets));
        let n = r.outcomes.len().max(1) as f64;
        for reason in EndReason::ALL {
            let count = r.outcomes.iter().filter(|o| o.ended == Some(reason)).count();
            out += &format!(" {:.2} |", count as f64 / n);
        }
        out += "\n";
    }
    out
}

/// Shares of all steps, and of all path length, that each policy spent on each activity
/// (random-actions books none: it has no goals).
pub fn effort_table(rows: &[GoalRow]) -> String {
    use super::metrics::Activity;
    let mut out = String::from("| policy |");
    for activity in Activity::ALL {
        out += &format!(" steps {} |", activity.name());
    }
    for activity in Activity::ALL.iter().filter(|a| **a != Activity::LookingAround) {
        out += &format!(" path {} |", activity.name());
    }
    out += &format!("\n|---|{}\n", "---:|".repeat(2 * Activity::ALL.len() - 1));
    for r in rows {
        let (mut steps, mut metres) = ([0u64; 4], [0f64; 4]);
        for o in &r.outcomes {
            for i in 0..4 {
                steps[i] += u64::from(o.effort.steps[i]);
                metres[i] += o.effort.metres[i];
            }
        }
        let (all_steps, all_metres) = (steps.iter().sum::<u64>(), metres.iter().sum::<f64>());
        let share = |part: f64, whole: f64| if whole > 0.0 { format!("{:.2}", part / whole) } else { "-".into() };
        out += &format!("| {} |", r.policy);
        for s in steps {
            out += &format!(" {} |", share(s as f64, all_steps as f64));
        }
        for m in &metres[..3] {
            out += &format!(" {} |", share(*m, all_metres));
        }
        out += "\n";
    }
    out
}

#[cfg(test)]
mod aim_tests {
    use super::*;

    fn paired(mean: f64, ci95: f64) -> Paired {
        Paired { difference: Estimate { mean, ci95 } }
    }

    #[test]
    fn aims_are_judged_on_the_paired_interval() {
        let gain = Aim { versus: Policy::Frontier, min_gain: 0.08, not_worse: false };
        assert!(gain.judge(&paired(0.09, 0.02)).0);
        let (met, why) = gain.judge(&paired(0.07, 0.02));
        assert!(!met && why.contains("+0.070") && why.contains("0.08"), "{why}");
        let (met, why) = gain.judge(&paired(0.09, 0.10));
        assert!(!met && why.contains("not better"), "{why}");
        let not_worse = Aim { versus: Policy::Frontier, min_gain: 0.0, not_worse: true };
        assert!(not_worse.judge(&paired(-0.01, 0.05)).0);
        assert!(!not_worse.judge(&paired(-0.08, 0.05)).0);
        assert!(Aim { versus: Policy::Paper, min_gain: 0.0, not_worse: false }.judge(&paired(0.01, 0.005)).0);
        assert!(gain.judge(&paired(0.5, f64::NAN)).1.contains("not measured"));
    }
}
