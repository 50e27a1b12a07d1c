//! `srgnav estimate` and `srgnav rank`: the online decision on a JSON frame of detections.

use anyhow::{Context, bail};
use clap::Args;
use serde::{Deserialize, Serialize};
use srgnav::decision::{Detection, Estimate, EstimatorParams, IgnoreReason, Ranker, RegionEstimator, Smoothing};
use srgnav::model::Model;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::PathBuf;

/// Options shared by `estimate` and `rank`.
#[derive(Args, Debug)]
pub struct FrameArgs {
    /// Model file from `srgnav train`.
    #[arg(long)]
    model: PathBuf,
    /// Detections JSON (docs/cli-json.md); `-` or absent reads standard input.
    #[arg(long)]
    detections: Option<PathBuf>,
    /// Neighbours used as evidence besides the object itself.
    #[arg(long, default_value_t = EstimatorParams::default().k)]
    k: usize,
    /// Farthest neighbour used as evidence, metres.
    #[arg(long, default_value_t = EstimatorParams::default().max_distance)]
    max_distance: f64,
    /// Smoothing of p(object | region): `background` (towards the share of all regions holding
    /// the object) or `additive` (Laplace-Lidstone).
    #[arg(long, value_enum, default_value_t = SmoothingKind::Background)]
    smoothing: SmoothingKind,
    /// Smoothing strength: m of the background m-estimate, α of additive smoothing.
    #[arg(long, default_value_t = 1.0)]
    smoothing_strength: f64,
    /// Weight each detection's evidence by its confidence.
    #[arg(long)]
    confidence_weighting: bool,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum SmoothingKind {
    Background,
    Additive,
}

/// Estimate visible regions (Algorithm 1) for a frame of detections; JSON to standard output.
#[derive(Args, Debug)]
pub struct EstimateCmd {
    #[command(flatten)]
    frame: FrameArgs,
}

/// Estimate visible regions and rank them against a target object class; JSON to standard output.
#[derive(Args, Debug)]
pub struct RankCmd {
    #[command(flatten)]
    frame: FrameArgs,
    /// Target object class, e.g. `sink`.
    #[arg(long)]
    target: String,
    /// Print a short table for people instead of JSON.
    #[arg(long)]
    summary: bool,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum DetectionsInput {
    Wrapped { detections: Vec<Detection> },
    Bare(Vec<Detection>),
}

struct Frame {
    model: Model,
    estimator: RegionEstimator,
    detections: Vec<Detection>,
}

impl FrameArgs {
    fn load(&self) -> anyhow::Result<Frame> {
        let model = Model::load(&self.model)?;
        let params = EstimatorParams {
            k: self.k,
            max_distance: self.max_distance,
            smoothing: match self.smoothing {
                SmoothingKind::Background => Smoothing::Background(self.smoothing_strength),
                SmoothingKind::Additive => Smoothing::Additive(self.smoothing_strength),
            },
            confidence_weighting: self.confidence_weighting,
        };
        let estimator = RegionEstimator::new(&model.srg, params).map_err(anyhow::Error::msg).context("estimator parameters")?;
        let (name, text) = match self.detections.as_deref() {
            None => ("standard input".to_string(), read_stdin()?),
            Some(p) if p.as_os_str() == "-" => ("standard input".to_string(), read_stdin()?),
            Some(p) => (p.display().to_string(), std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?),
        };
        let detections = match serde_json::from_str(&text) {
            Ok(DetectionsInput::Wrapped { detections } | DetectionsInput::Bare(detections)) => detections,
            Err(e) => bail!(
                "detections {name}: line {}, column {}: expected {{\"detections\": [{{\"label\", \"position\": [x, y, z], \"confidence\"?}}]}} or a bare array: {e}",
                e.line(),
                e.column()
            ),
        };
        Ok(Frame { model, estimator, detections })
    }
}

fn read_stdin() -> anyhow::Result<String> {
    let mut text = String::new();
    std::io::stdin().read_to_string(&mut text).context("reading standard input")?;
    Ok(text)
}

#[derive(Serialize)]
struct ObjectOut<'a> {
    detection: usize,
    label: &'a str,
    region: &'a str,
    probability: f64,
    distribution: BTreeMap<&'a str, f64>,
    evidence: &'a [usize],
}

#[derive(Serialize)]
struct RegionOut<'a> {
    region: &'a str,
    members: &'a [usize],
    centroid: [f64; 3],
    confidence: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    score: Option<f64>,
}

#[derive(Serialize)]
struct IgnoredOut {
    detection: usize,
    reason: IgnoreReason,
}

#[derive(Serialize)]
struct EstimateOut<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    target: Option<&'a str>,
    objects: Vec<ObjectOut<'a>>,
    /// Highest score first when ranked; by region class otherwise.
    visible_regions: Vec<RegionOut<'a>>,
    ignored: Vec<IgnoredOut>,
}

fn report<'a>(frame: &'a Frame, estimate: &'a Estimate, target: Option<&'a str>, scores: Option<&[f64]>) -> EstimateOut<'a> {
    let labels = frame.estimator.region_labels();
    let objects = estimate
        .objects
        .iter()
        .map(|o| ObjectOut {
            detection: o.detection,
            label: &frame.detections[o.detection].label,
            region: o.region.label(labels),
            probability: o.distribution[o.region.index()],
            distribution: labels.iter().map(String::as_str).zip(o.distribution.iter().copied()).collect(),
            evidence: &o.evidence,
        })
        .collect();
    let region = |i: usize, score: Option<f64>| {
        let r = &estimate.regions[i];
        RegionOut { region: r.region.label(labels), members: &r.members, centroid: r.centroid, confidence: r.confidence, score }
    };
    let visible_regions = match scores {
        Some(scores) => {
            let ranker = Ranker::from_model(&frame.model, frame.estimator.region_labels());
            ranker.rank(scores, &estimate.regions).into_iter().map(|r| region(r.visible, Some(r.score))).collect()
        }
        None => (0..estimate.regions.len()).map(|i| region(i, None)).collect(),
    };
    let ignored = estimate.ignored.iter().map(|&(detection, reason)| IgnoredOut { detection, reason }).collect();
    EstimateOut { target, objects, visible_regions, ignored }
}

impl EstimateCmd {
    pub fn run(self) -> anyhow::Result<()> {
        let frame = self.frame.load()?;
        let estimate = frame.estimator.estimate(&frame.detections);
        print_json(&report(&frame, &estimate, None, None))
    }
}

impl RankCmd {
    pub fn run(self) -> anyhow::Result<()> {
        let frame = self.frame.load()?;
        let ranker = Ranker::from_model(&frame.model, frame.estimator.region_labels());
        let Some(scores) = ranker.target_scores(&self.target) else {
            bail!("target `{}` is not an object class of the model; known classes: {}", self.target, frame.model.object_labels.join(", "));
        };
        let estimate = frame.estimator.estimate(&frame.detections);
        let out = report(&frame, &estimate, Some(&self.target), Some(&scores));
        if !self.summary {
            return print_json(&out);
        }
        println!("visible regions, most likely to lead to a {} first:", self.target);
        for r in &out.visible_regions {
            let objects: Vec<&str> = r.members.iter().map(|&m| frame.detections[m].label.as_str()).collect();
            println!("  {:<14} score {:+.3}  from {}", r.region, r.score.unwrap_or(f64::NAN), objects.join(", "));
        }
        Ok(())
    }
}

fn print_json(value: &impl Serialize) -> anyhow::Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}
