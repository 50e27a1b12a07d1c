//! The evaluation plan (what to compare, `config/evaluation.yaml`) and the Markdown tables of
//! the report.

use super::metrics::{Estimate, Summary, spl};
pub use super::stats::HolmStep;
use super::{DetectorPreset, EpisodeResult, Policy, stats};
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
    /// Estimation on the regions of held-out scanned homes (no geometry).
    #[serde(default)]
    pub home_regions: Option<HomeRegionsPlan>,
    /// Step budgets for the success-versus-budget plot.
    #[serde(default = "default_budgets")]
    pub budgets: Vec<u32>,
    /// The detector every table is measured under (the headline).
    #[serde(default)]
    pub detector: DetectorPreset,
    /// Detectors each split's metrics are also measured under, in a table beside the headline.
    #[serde(default)]
    pub also_under: Vec<DetectorPreset>,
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
    /// Models trained with this split's own scenes: their rows are marked, as they measure a
    /// scene the model has seen.
    #[serde(default)]
    pub seen_in_training: Vec<String>,
}

impl SplitPlan {
    /// How a model is named in this split's tables.
    pub fn model_label(&self, model: &str) -> String {
        if self.seen_in_training.iter().any(|m| m == model) { format!("{model} (trained on this scene)") } else { model.to_owned() }
    }
}

/// An aim: srgnav's SPL minus `versus`'s, paired on the same episodes. Met when srgnav is
/// shown better (Holm over the report's aims, [`aims_table`]) by at least `min_gain` on
/// average, or, with `not_worse`, when it is not shown worse.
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
            (true, _) => format!("srgnav not worse than {} (paired)", self.versus.name()),
            (false, true) => format!("srgnav's SPL at least {} + {} (paired, shown better)", self.versus.name(), self.min_gain),
            (false, false) => format!("srgnav's SPL above {}'s (paired, shown better)", self.versus.name()),
        }
    }

    /// Whether `paired` (srgnav minus `versus`) meets it, given Holm's decision on it among the
    /// report's aims, and if not, why.
    pub fn judge(&self, paired: &Paired, holm: HolmStep) -> (bool, String) {
        let test = paired.test_wording(holm);
        match (paired.verdict(holm), self.not_worse) {
            (Verdict::NotMeasured, _) => (false, "not measured: too few paired episodes for an interval".into()),
            (Verdict::Worse, _) => (false, format!("not met: worse ({test})")),
            (_, true) => (true, "met".into()),
            (Verdict::Better, false) if paired.mean >= self.min_gain => (true, "met".into()),
            (Verdict::Better, false) => (false, format!("not met: better, but by {:+.3} on average, under {}", paired.mean, self.min_gain)),
            (Verdict::NoSignificantDifference, false) => (false, format!("not met: not shown better ({test})")),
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

/// The regions of a part of the HM3DSem homes, and the models whose estimates are measured on
/// them.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HomeRegionsPlan {
    /// A homes file (`srgnav import-hm3dsem`).
    pub homes: PathBuf,
    /// The seeded split (srgnav::scene::hm3dsem::homes_in); the held-out part is measured.
    #[serde(default = "default_split_seed")]
    pub split_seed: u64,
    #[serde(default = "default_held_out_share")]
    pub held_out_share: f64,
    /// Names from `models`.
    pub models: Vec<String>,
}

fn default_split_seed() -> u64 {
    1
}

fn default_held_out_share() -> f64 {
    0.2
}

/// One scorer's quality on the held-out homes' regions.
pub struct HomeRegionRow {
    pub model: String,
    pub scorer: String,
    /// Regions with a proposal among the model's classes, and the share the scorer's room
    /// posterior puts first (`None`: the scorer has no room posterior).
    pub top1: Option<(usize, f64)>,
    /// Targets counted, and the mean AUC of "the region holds the target".
    pub auc: (usize, f64),
}

/// The estimation table on held-out scanned homes' regions.
pub fn home_region_table(rows: &[HomeRegionRow]) -> String {
    let mut out = String::from(
        "| model | scorer | regions with a proposal | room top-1 against the proposal | targets | AUC: the region holds the target |\n\
         |---|---|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let (regions, top1) = match r.top1 {
            Some((n, share)) => (n.to_string(), format!("{share:.3}")),
            None => ("—".into(), "—".into()),
        };
        out += &format!("| {} | {} | {regions} | {top1} | {} | {:.3} |\n", r.model, r.scorer, r.auc.0, r.auc.1);
    }
    out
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

/// A Markdown table of Success (by a stop), the paper's success (within reach at any time),
/// SPL, SoftSPL and DTS (mean ± 95% CI), with the paper's row last.
pub fn metrics_table(rows: &[Row], paper: Option<&PaperFigures>) -> String {
    let mut out = String::from(
        "| policy | model | episodes | Success | Success (paper's rule) | SPL | SoftSPL | DTS (m) |\n|---|---|---:|---|---|---|---|---|\n",
    );
    for r in rows {
        let s = &r.summary;
        out += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.policy,
            r.model,
            s.episodes,
            cell(&s.success, 3),
            cell(&s.paper_success, 3),
            cell(&s.spl, 3),
            cell(&s.soft_spl, 3),
            cell(&s.dts, 2)
        );
    }
    if let Some(p) = paper {
        out += &format!("| {} | | | | {:.3} | {:.3} | {:.3} | {:.2} |\n", p.label, p.success, p.spl, p.soft_spl, p.dts);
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

/// The family-wise error rate of each Holm family: one list of paired differences, or all the
/// aims of a report.
pub const FAMILY_ALPHA: f64 = 0.05;

/// How the intervals and p-values of paired differences are resampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bootstrap {
    pub resamples: usize,
    pub seed: u64,
}

impl Bootstrap {
    pub const RESAMPLES: usize = 10_000;

    pub fn seeded(seed: u64) -> Bootstrap {
        Bootstrap { resamples: Bootstrap::RESAMPLES, seed }
    }
}

impl Default for Bootstrap {
    fn default() -> Self {
        Bootstrap::seeded(0)
    }
}

/// What a paired bootstrap resampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resampling {
    /// Whole scenes with all their episodes: episodes of one scene are not independent.
    Scenes,
    /// Episodes, the fallback with a single scene, where resampling scenes says nothing: the
    /// interval then leaves out how results vary from scene to scene.
    Episodes,
}

/// Two lists of results that should hold the same (scene, episode) in the same order do not.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum PairingError {
    #[error(
        "results are not paired: at position {index}, {policy} has scene `{scene}` episode {episode} but {other_policy} has scene `{other_scene}` episode {other_episode}"
    )]
    Mismatch {
        index: usize,
        policy: &'static str,
        scene: String,
        episode: usize,
        other_policy: &'static str,
        other_scene: String,
        other_episode: usize,
    },
    #[error("results are not paired: {policy}'s scene `{scene}` episode {episode} (position {index}) has no counterpart in the other list")]
    Unpaired { index: usize, policy: &'static str, scene: String, episode: usize },
}

/// The first (scene, episode) where `a` and `b` differ, as an error.
fn check_pairing(a: &[EpisodeResult], b: &[EpisodeResult]) -> Result<(), PairingError> {
    for (index, (x, y)) in a.iter().zip(b).enumerate() {
        if (x.scene.as_str(), x.episode) != (y.scene.as_str(), y.episode) {
            return Err(PairingError::Mismatch {
                index,
                policy: x.policy.name(),
                scene: x.scene.clone(),
                episode: x.episode,
                other_policy: y.policy.name(),
                other_scene: y.scene.clone(),
                other_episode: y.episode,
            });
        }
    }
    let longer = if a.len() > b.len() { a } else { b };
    match longer.get(a.len().min(b.len())) {
        Some(extra) => Err(PairingError::Unpaired {
            index: a.len().min(b.len()),
            policy: extra.policy.name(),
            scene: extra.scene.clone(),
            episode: extra.episode,
        }),
        None => Ok(()),
    }
}

/// A paired difference of per-episode SPL on the same episodes: its mean, its 95% percentile
/// bootstrap interval and two-sided bootstrap p-value (NaN when not measured: fewer than two
/// episodes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paired {
    pub mean: f64,
    pub low: f64,
    pub high: f64,
    pub p_value: f64,
    pub episodes: usize,
    pub scenes: usize,
    pub resampling: Resampling,
    pub resamples: usize,
}

/// Which way a comparison came out, after Holm's correction over its family.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Better,
    Worse,
    NoSignificantDifference,
    NotMeasured,
}

impl Paired {
    /// `a` minus `b`, episode by episode; the two lists must hold the same (scene, episode) in
    /// the same order. Scenes are resampled when there are two or more, else episodes.
    pub fn spl(a: &[EpisodeResult], b: &[EpisodeResult], bootstrap: &Bootstrap) -> Result<Paired, PairingError> {
        check_pairing(a, b)?;
        Ok(Paired::of_differences(a.iter().zip(b).map(|(x, y)| (x.scene.as_str(), spl(&x.outcome) - spl(&y.outcome))), bootstrap))
    }

    /// From (scene, difference) per episode.
    fn of_differences<'a>(differences: impl IntoIterator<Item = (&'a str, f64)>, bootstrap: &Bootstrap) -> Paired {
        let mut by_scene: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
        for (scene, d) in differences {
            by_scene.entry(scene).or_default().push(d);
        }
        let all: Vec<f64> = by_scene.values().flatten().copied().collect();
        let (episodes, scenes) = (all.len(), by_scene.len());
        let resampling = if scenes >= 2 { Resampling::Scenes } else { Resampling::Episodes };
        let clusters: Vec<Vec<f64>> = match resampling {
            Resampling::Scenes => by_scene.into_values().collect(),
            Resampling::Episodes => all.iter().map(|&d| vec![d]).collect(),
        };
        // one episode resamples to itself: no interval
        let means = if episodes >= 2 { stats::bootstrap_means(&clusters, bootstrap.resamples, bootstrap.seed) } else { Vec::new() };
        Paired {
            mean: if episodes == 0 { f64::NAN } else { all.iter().sum::<f64>() / episodes as f64 },
            low: stats::quantile(&means, 0.025),
            high: stats::quantile(&means, 0.975),
            p_value: stats::two_sided_p(&means),
            episodes,
            scenes,
            resampling,
            resamples: bootstrap.resamples,
        }
    }

    pub fn is_measured(&self) -> bool {
        self.p_value.is_finite()
    }

    /// Better or worse when Holm rejects "no difference" for it.
    pub fn verdict(&self, holm: HolmStep) -> Verdict {
        if !self.is_measured() {
            Verdict::NotMeasured
        } else if !holm.rejected || self.mean == 0.0 {
            Verdict::NoSignificantDifference
        } else if self.mean > 0.0 {
            Verdict::Better
        } else {
            Verdict::Worse
        }
    }

    /// The p-value against its Holm threshold, e.g. "p = 0.0002 ≤ 0.0250".
    fn test_wording(&self, holm: HolmStep) -> String {
        let (p, t) = (self.p_value, holm.threshold);
        match (holm.rejected, p <= t) {
            (true, _) => format!("p = {p:.4} ≤ {t:.4}"),
            (false, true) => format!("p = {p:.4} ≤ {t:.4}, but a smaller p-value of its family failed first"),
            (false, false) => format!("p = {p:.4} > {t:.4}"),
        }
    }

    /// "+0.066 [+0.040, +0.093]", the mean and its 95% interval.
    pub fn cell(&self) -> String {
        if self.is_measured() { format!("{:+.3} [{:+.3}, {:+.3}]", self.mean, self.low, self.high) } else { format!("{:+.3}", self.mean) }
    }

    /// Where the interval comes from, in words.
    pub fn interval_source(&self) -> String {
        match self.resampling {
            Resampling::Scenes => {
                format!("a paired bootstrap over the {} scenes ({} resamples of whole scenes)", self.scenes, self.resamples)
            }
            Resampling::Episodes => format!(
                "a paired bootstrap over the {} episodes ({} resamples; a single scene, so the interval leaves out how results vary between scenes)",
                self.episodes, self.resamples
            ),
        }
    }

    /// The same, in a few words for a table cell.
    fn interval_source_short(&self) -> String {
        match self.resampling {
            Resampling::Scenes => format!("{} scenes", self.scenes),
            Resampling::Episodes => format!("{} episodes of one scene (between-scene variation not included)", self.episodes),
        }
    }
}

/// Holm's decisions over one family of comparisons, in their order.
fn holm_over<'a>(family: impl IntoIterator<Item = &'a Paired>) -> (Vec<HolmStep>, usize) {
    let p_values: Vec<f64> = family.into_iter().map(|p| p.p_value).collect();
    (stats::holm(&p_values, FAMILY_ALPHA), stats::comparisons(&p_values))
}

/// One line of a list of paired differences.
struct ComparisonLine {
    label: String,
    /// Who is better or worse when the difference is significant.
    who: &'static str,
    paired: Paired,
}

/// The report's lists of paired SPL differences on the same episodes (model `model`): each
/// policy minus frontier, and srgnav minus each policy. Each list is one Holm family: its lines
/// are exploratory, and one list's verdicts do not depend on how many other lists there are.
pub fn paired_comparisons(
    results: &BTreeMap<(Policy, String), Vec<EpisodeResult>>,
    model: &str,
    bootstrap: &Bootstrap,
) -> Result<String, PairingError> {
    let mut out = String::new();
    for (reference, heading) in [(Policy::Frontier, "each policy minus frontier"), (Policy::Srgnav, "srgnav minus each policy")] {
        let Some(theirs) = results.get(&(reference, model.to_string())) else { continue };
        let mut lines = Vec::new();
        for ((policy, m), ours) in results {
            // the headroom's bounds are no competitors: the headroom table reads them
            if m != model || *policy == reference || policy.is_bound() {
                continue;
            }
            lines.push(match reference {
                Policy::Srgnav => {
                    ComparisonLine { label: format!("vs {}", policy.name()), who: "srgnav", paired: Paired::spl(theirs, ours, bootstrap)? }
                }
                _ => ComparisonLine { label: policy.name().into(), who: policy.name(), paired: Paired::spl(ours, theirs, bootstrap)? },
            });
        }
        out += &comparison_list(&format!("{heading}, on the same episodes (model `{model}`)"), &lines);
    }
    Ok(out)
}

/// One test set's headroom: what srgnav and the two bounds gain over its semantics-blind
/// twin, paired SPL differences on the same episodes.
pub struct HeadroomRow {
    pub set: String,
    pub model: String,
    /// srgnav minus nearest-frontier.
    pub srgnav: Paired,
    /// perfect-prior minus nearest-frontier: the headroom any prior has.
    pub perfect_prior: Paired,
    /// perfect-labels minus nearest-frontier: what exact estimation alone gives.
    pub perfect_labels: Paired,
}

impl HeadroomRow {
    /// The row of `set` from its results under `model`; `None` unless all four policies ran.
    pub fn measure(
        set: &str,
        results: &BTreeMap<(Policy, String), Vec<EpisodeResult>>,
        model: &str,
        bootstrap: &Bootstrap,
    ) -> Result<Option<HeadroomRow>, PairingError> {
        let get = |p: Policy| results.get(&(p, model.to_string()));
        let (Some(blind), Some(ours), Some(prior), Some(labels)) =
            (get(Policy::NearestFrontier), get(Policy::Srgnav), get(Policy::PerfectPrior), get(Policy::PerfectLabels))
        else {
            return Ok(None);
        };
        Ok(Some(HeadroomRow {
            set: set.to_string(),
            model: model.to_string(),
            srgnav: Paired::spl(ours, blind, bootstrap)?,
            perfect_prior: Paired::spl(prior, blind, bootstrap)?,
            perfect_labels: Paired::spl(labels, blind, bootstrap)?,
        }))
    }

    /// `gain` as a share of the headroom; `None` when there is no headroom to share (the
    /// perfect prior's gain not shown above zero by its interval).
    pub fn share(&self, gain: &Paired) -> Option<f64> {
        (self.perfect_prior.is_measured() && self.perfect_prior.low > 0.0).then(|| gain.mean / self.perfect_prior.mean)
    }
}

/// The headroom table: per test set, the SPL each of srgnav, the perfect prior and the perfect
/// labels gains over nearest-frontier, and the share of the headroom srgnav and the labels take.
pub fn headroom_table(rows: &[HeadroomRow]) -> String {
    let mut out = String::from(
        "| test set | model | srgnav − nearest-frontier | perfect-prior − nearest-frontier (the headroom) | perfect-labels − nearest-frontier | share srgnav takes | share perfect labels take | interval over |\n\
         |---|---|---|---|---|---:|---:|---|\n",
    );
    let share = |row: &HeadroomRow, gain: &Paired| match row.share(gain) {
        Some(s) => format!("{:.0}%", 100.0 * s),
        None => "no headroom shown".to_string(),
    };
    for row in rows {
        out += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
            row.set,
            row.model,
            row.srgnav.cell(),
            row.perfect_prior.cell(),
            row.perfect_labels.cell(),
            share(row, &row.srgnav),
            share(row, &row.perfect_labels),
            row.perfect_prior.interval_source_short()
        );
    }
    out
}

fn comparison_list(heading: &str, lines: &[ComparisonLine]) -> String {
    let Some(first) = lines.first() else { return String::new() };
    let (steps, m) = holm_over(lines.iter().map(|l| &l.paired));
    let mut out = format!(
        "Paired SPL differences, {heading}. Mean [95% interval]; intervals and two-sided p-values from {}; verdicts by Holm's correction \
         over this list's {m} {} at α = {FAMILY_ALPHA}:\n\n",
        first.paired.interval_source(),
        if m == 1 { "comparison" } else { "comparisons" }
    );
    for (line, step) in lines.iter().zip(steps) {
        let verdict = match line.paired.verdict(step) {
            Verdict::Better => format!("{} is better", line.who),
            Verdict::Worse => format!("{} is worse", line.who),
            Verdict::NoSignificantDifference => "no significant difference".into(),
            Verdict::NotMeasured => "not measured".into(),
        };
        let test = if line.paired.is_measured() { format!(" ({})", line.paired.test_wording(step)) } else { String::new() };
        out += &format!("- {}: {}, {verdict}{test}\n", line.label, line.paired.cell());
    }
    out + "\n"
}

/// One aim of one split, measured on srgnav minus the aim's policy (`None`: one of the two is
/// missing from the split).
pub struct AimCheck {
    pub split: String,
    pub model: String,
    pub aim: Aim,
    pub paired: Option<Paired>,
}

impl AimCheck {
    pub fn measure(
        split: &str,
        aim: &Aim,
        results: &BTreeMap<(Policy, String), Vec<EpisodeResult>>,
        model: &str,
        bootstrap: &Bootstrap,
    ) -> Result<AimCheck, PairingError> {
        let of = |policy: Policy| results.get(&(policy, model.to_string()));
        let paired = match (of(Policy::Srgnav), of(aim.versus)) {
            (Some(ours), Some(theirs)) => Some(Paired::spl(ours, theirs, bootstrap)?),
            _ => None,
        };
        Ok(AimCheck { split: split.into(), model: model.into(), aim: aim.clone(), paired })
    }
}

/// All the aims of a report, judged as one Holm family.
pub fn aims_table(checks: &[AimCheck]) -> String {
    let (steps, m) = holm_over(checks.iter().filter_map(|c| c.paired.as_ref()));
    let mut steps = steps.into_iter();
    let mut out = format!(
        "Each aim is judged on srgnav's paired SPL difference against the policy it names, on its split's episodes, with the interval and \
         two-sided p-value of the bootstrap ({resamples} resamples). All {m} measured {aims} of this report form one family under Holm's correction \
         at α = {FAMILY_ALPHA}: the aim with the i-th smallest p-value passes its test when that p-value is within {FAMILY_ALPHA} / ({m} − i + 1) \
         and every smaller one passed. An aim to be better needs the difference shown positive (and at least its gain on average); an aim not to be \
         worse is met unless the difference is shown negative.\n\n\
         | split | model | aim | srgnav minus it [95% interval] | resampled | p | Holm threshold | verdict |\n|---|---|---|---|---|---:|---:|---|\n",
        resamples = checks.iter().find_map(|c| c.paired).map_or(Bootstrap::RESAMPLES, |p| p.resamples),
        aims = if m == 1 { "aim" } else { "aims" },
    );
    for check in checks {
        let (split, model, wording) = (&check.split, &check.model, check.aim.wording());
        let Some(paired) = &check.paired else {
            out += &format!("| {split} | {model} | {wording} | - | - | - | - | not measured: a policy is missing from the split |\n");
            continue;
        };
        let step = steps.next().expect("one Holm step per measured aim");
        let (_, verdict) = check.aim.judge(paired, step);
        let number = |x: f64| if x.is_finite() { format!("{x:.4}") } else { "-".into() };
        out += &format!(
            "| {split} | {model} | {wording} | {} | {} | {} | {} | {verdict} |\n",
            paired.cell(),
            paired.interval_source_short(),
            number(paired.p_value),
            number(step.threshold)
        );
    }
    out + "\n"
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

/// Each policy's stops: true ones (at a true instance, in sight: successes) and false ones, as
/// shares of episodes, and the share of its stops that were true.
pub fn stops_table(rows: &[GoalRow]) -> String {
    use super::metrics::EndReason;
    let mut out = String::from("| policy | true stops | false stops | true share of stops |\n|---|---:|---:|---:|\n");
    for r in rows {
        let n = r.outcomes.len().max(1) as f64;
        let true_stops = r.outcomes.iter().filter(|o| o.success).count();
        let false_stops = r.outcomes.iter().filter(|o| o.ended == Some(EndReason::FalseStop)).count();
        let stops = true_stops + false_stops;
        let share = if stops == 0 { "-".to_string() } else { format!("{:.3}", true_stops as f64 / stops as f64) };
        out += &format!("| {} | {:.3} | {:.3} | {share} |\n", r.policy, true_stops as f64 / n, false_stops as f64 / n);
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
mod tests {
    use super::*;
    use crate::evaluation::EpisodeOutcome;

    /// A result of SPL 1 (a success along the shortest path) or 0 (a failure).
    fn result(policy: Policy, scene: &str, episode: usize, spl: f64) -> EpisodeResult {
        let outcome = EpisodeOutcome { success: spl == 1.0, shortest: 5.0, travelled: 5.0, ..EpisodeOutcome::default() };
        EpisodeResult { scene: scene.into(), episode, target: "bed".into(), policy, outcome }
    }

    /// srgnav and frontier results whose per-episode differences are `differences` per scene.
    fn pair(differences: &[(&str, usize, f64)]) -> (Vec<EpisodeResult>, Vec<EpisodeResult>) {
        let mut episode = 0;
        let (mut ours, mut theirs) = (Vec::new(), Vec::new());
        for &(scene, count, d) in differences {
            for _ in 0..count {
                ours.push(result(Policy::Srgnav, scene, episode, d.max(0.0)));
                theirs.push(result(Policy::Frontier, scene, episode, (-d).max(0.0)));
                episode += 1;
            }
        }
        (ours, theirs)
    }

    #[test]
    fn scenes_are_resampled_whole() {
        // 30 episodes of +1 in one scene, 10 of -1 in the other: episode-wise the mean 0.5 is
        // far from 0, but a resample is (a, a) = +1, (b, b) = -1 or (a, b) = +0.5, each of the
        // first two with chance 1/4, so both ends of the interval are reached
        let (ours, theirs) = pair(&[("a", 30, 1.0), ("b", 10, -1.0)]);
        let paired = Paired::spl(&ours, &theirs, &Bootstrap::default()).unwrap();
        assert_eq!((paired.mean, paired.low, paired.high), (0.5, -1.0, 1.0));
        assert_eq!((paired.resampling, paired.scenes, paired.episodes), (Resampling::Scenes, 2, 40));
        // the chance of a resample at or below 0 is 1/4: p near 2 / 4
        assert!((paired.p_value - 0.5).abs() < 0.03, "{}", paired.p_value);
        let episode_wise = Estimate::of(ours.iter().zip(&theirs).map(|(x, y)| spl(&x.outcome) - spl(&y.outcome)));
        assert!(episode_wise.mean - episode_wise.ci95 > 0.2, "{episode_wise:?}");
    }

    #[test]
    fn the_headroom_share_is_srgnavs_gain_over_the_perfect_priors_and_needs_a_headroom() {
        // per scene, SPL of nearest-frontier, srgnav, perfect-prior and perfect-labels: over
        // the blind twin, srgnav gains 0.25 on average, the perfect prior 0.75, the labels 0.5
        let scenes: [(&str, [f64; 4]); 4] =
            [("a", [0.0, 0.5, 1.0, 1.0]), ("b", [0.0, 0.0, 1.0, 0.0]), ("c", [1.0, 1.0, 1.0, 1.0]), ("d", [0.0, 0.5, 1.0, 1.0])];
        let policies = [Policy::NearestFrontier, Policy::Srgnav, Policy::PerfectPrior, Policy::PerfectLabels];
        let mut results: BTreeMap<(Policy, String), Vec<EpisodeResult>> = BTreeMap::new();
        for (episode, (scene, spls)) in scenes.iter().enumerate() {
            for (policy, &spl) in policies.iter().zip(spls) {
                let mut r = result(*policy, scene, episode, 0.0);
                r.outcome =
                    EpisodeOutcome { success: spl > 0.0, shortest: 5.0, travelled: 5.0 / spl.max(1e-9_f64), ..EpisodeOutcome::default() };
                results.entry((*policy, "m".into())).or_default().push(r);
            }
        }
        let row = HeadroomRow::measure("set", &results, "m", &Bootstrap::default()).unwrap().expect("all four ran");
        assert_eq!((row.srgnav.mean, row.perfect_prior.mean, row.perfect_labels.mean), (0.25, 0.75, 0.5));
        assert!((row.share(&row.srgnav).unwrap() - 1.0 / 3.0).abs() < 1e-12);
        let table = headroom_table(&[row]);
        assert!(table.contains("| 33% | 67% |"), "{table}");
        // no headroom shown (the perfect prior's interval reaches 0): no share
        let flat = HeadroomRow {
            perfect_prior: paired(0.02, 0.4),
            ..HeadroomRow::measure("set", &results, "m", &Bootstrap::default()).unwrap().unwrap()
        };
        assert_eq!(flat.share(&flat.srgnav), None);
        assert!(headroom_table(&[flat]).contains("no headroom shown"));
        // a policy missing: no row
        results.remove(&(Policy::PerfectPrior, "m".into()));
        assert!(HeadroomRow::measure("set", &results, "m", &Bootstrap::default()).unwrap().is_none());
    }

    #[test]
    fn the_same_seed_gives_the_same_interval() {
        let (ours, theirs) = pair(&[("a", 7, 1.0), ("a", 3, 0.0), ("b", 8, -1.0), ("b", 2, 1.0), ("c", 5, 0.0), ("c", 2, 1.0)]);
        let run = |seed| Paired::spl(&ours, &theirs, &Bootstrap::seeded(seed)).unwrap();
        assert_eq!(run(7), run(7));
        assert_ne!(run(7).p_value, run(8).p_value);
        assert!(run(7).low < run(7).mean && run(7).mean < run(7).high);
    }

    #[test]
    fn a_single_scene_falls_back_to_resampling_episodes_and_says_so() {
        let (ours, theirs) = pair(&[("17DRP5sb8fy", 8, 1.0), ("17DRP5sb8fy", 2, 0.0)]);
        let paired = Paired::spl(&ours, &theirs, &Bootstrap::default()).unwrap();
        assert_eq!((paired.resampling, paired.episodes), (Resampling::Episodes, 10));
        // episodes vary, so the interval has width, unlike a resample of the one scene
        assert!(paired.low < 0.8 && paired.high == 1.0, "{paired:?}");
        let results = BTreeMap::from([((Policy::Srgnav, "m".to_string()), ours), ((Policy::Frontier, "m".to_string()), theirs)]);
        let text = paired_comparisons(&results, "m", &Bootstrap::default()).unwrap();
        assert!(text.contains("over the 10 episodes (10000 resamples; a single scene, so the interval leaves out"), "{text}");
        assert!(text.contains("- srgnav: +0.800 [+"), "{text}");
        assert!(text.contains("srgnav is better"), "{text}");
    }

    #[test]
    fn a_pairing_mismatch_is_an_error_naming_the_episode() {
        let (ours, mut theirs) = pair(&[("a", 3, 1.0), ("b", 3, 0.0)]);
        theirs[4].episode = 40;
        let error = Paired::spl(&ours, &theirs, &Bootstrap::default()).unwrap_err();
        let text = error.to_string();
        assert!(text.contains("position 4") && text.contains("scene `b` episode 4") && text.contains("episode 40"), "{text}");
        let (_, paired_theirs) = pair(&[("a", 3, 1.0), ("b", 3, 0.0)]);
        let text = Paired::spl(&ours, &paired_theirs[..5], &Bootstrap::default()).unwrap_err().to_string();
        assert!(text.contains("srgnav's scene `b` episode 5 (position 5) has no counterpart"), "{text}");
        let results = BTreeMap::from([((Policy::Srgnav, "m".to_string()), ours), ((Policy::Frontier, "m".to_string()), theirs)]);
        let aim = Aim { versus: Policy::Frontier, min_gain: 0.0, not_worse: false };
        assert!(AimCheck::measure("s", &aim, &results, "m", &Bootstrap::default()).is_err());
        assert!(paired_comparisons(&results, "m", &Bootstrap::default()).is_err());
    }

    fn paired(mean: f64, p_value: f64) -> Paired {
        Paired {
            mean,
            low: mean - 0.05,
            high: mean + 0.05,
            p_value,
            episodes: 100,
            scenes: 10,
            resampling: Resampling::Scenes,
            resamples: 10_000,
        }
    }

    fn step(threshold: f64, rejected: bool) -> HolmStep {
        HolmStep { threshold, rejected }
    }

    #[test]
    fn aims_are_judged_on_holms_decision() {
        let gain = Aim { versus: Policy::Frontier, min_gain: 0.08, not_worse: false };
        assert!(gain.judge(&paired(0.09, 0.001), step(0.025, true)).0);
        let (met, why) = gain.judge(&paired(0.07, 0.001), step(0.025, true));
        assert!(!met && why.contains("+0.070") && why.contains("0.08"), "{why}");
        let (met, why) = gain.judge(&paired(0.09, 0.03), step(0.025, false));
        assert!(!met && why.contains("not shown better (p = 0.0300 > 0.0250)"), "{why}");
        let (met, why) = gain.judge(&paired(0.09, 0.04), step(0.05, false));
        assert!(!met && why.contains("a smaller p-value of its family failed first"), "{why}");
        let not_worse = Aim { versus: Policy::Frontier, min_gain: 0.0, not_worse: true };
        assert!(not_worse.judge(&paired(-0.01, 0.4), step(0.05, false)).0);
        assert!(!not_worse.judge(&paired(-0.08, 0.001), step(0.05, true)).0);
        assert!(Aim { versus: Policy::Paper, min_gain: 0.0, not_worse: false }.judge(&paired(0.01, 0.001), step(0.05, true)).0);
        assert!(gain.judge(&paired(0.5, f64::NAN), step(f64::NAN, false)).1.contains("not measured"));
    }

    #[test]
    fn the_aims_of_a_report_are_one_holm_family() {
        let check = |split: &str, mean, p| AimCheck {
            split: split.into(),
            model: "m".into(),
            aim: Aim { versus: Policy::Frontier, min_gain: 0.0, not_worse: false },
            paired: Some(paired(mean, p)),
        };
        let missing = AimCheck { paired: None, ..check("x", 0.0, 0.0) };
        // 0.01 <= 0.05 / 3 passes, 0.03 > 0.05 / 2 fails, and 0.04 is not tested
        let table = aims_table(&[check("a", 0.1, 0.01), check("b", 0.1, 0.04), missing, check("c", 0.1, 0.03)]);
        assert!(table.contains("All 3 measured aims of this report form one family"), "{table}");
        let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| split")).collect();
        assert!(rows[0].contains("| 0.0100 | 0.0167 | met |"), "{}", rows[0]);
        assert!(rows[1].contains("| 0.0400 | 0.0500 | not met: not shown better"), "{}", rows[1]);
        assert!(rows[2].contains("not measured: a policy is missing"), "{}", rows[2]);
        assert!(rows[3].contains("| 0.0300 | 0.0250 | not met"), "{}", rows[3]);
    }
}
