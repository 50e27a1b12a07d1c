//! Commands around simulators outside srgnav (the rclpy mock world): the world file, episodes,
//! in-process runs to compare with, results tables and episode pictures.

use anyhow::{bail, Context};
use clap::Args;
use srgnav::evaluation::metrics::spl;
use srgnav::evaluation::report::{metrics_table, Row};
use srgnav::evaluation::{evaluate, make_episodes, read_episodes, read_results, write_episodes, write_results, EpisodeOutcome, EvalConfig, Policy, SimParams, Summary, World, WorldFile};
use srgnav::model::Model;
use srgnav::plot::{top_down, TopDown};
use srgnav::scene::{load_scenes, Scene};
use serde::Deserialize;
use std::path::PathBuf;

/// Write the world file of a scene: what a simulator outside srgnav needs to move a robot and
/// detect objects as `srgnav eval` does (docs/world-format.md).
#[derive(Args, Debug)]
pub struct ExportWorld {
    /// Scene file.
    #[arg(long)]
    scene: PathBuf,
    /// Objects farther than this are not detected, metres.
    #[arg(long, default_value_t = SimParams::default().sight_range)]
    sight_range: f64,
    /// Horizontal field of view of the detector, degrees.
    #[arg(long, default_value_t = SimParams::default().field_of_view_deg)]
    field_of_view: f64,
    /// Episode length limit in steps.
    #[arg(long, default_value_t = SimParams::default().max_steps)]
    max_steps: u32,
    #[arg(short, long)]
    output: PathBuf,
}

impl ExportWorld {
    pub fn run(self) -> anyhow::Result<()> {
        let scene = Scene::load(&self.scene)?;
        if !(self.sight_range > 0.0 && self.field_of_view > 0.0 && self.field_of_view <= 360.0) {
            bail!("--sight-range must be > 0 and --field-of-view in (0, 360]");
        }
        let params = SimParams { sight_range: self.sight_range, field_of_view_deg: self.field_of_view, max_steps: self.max_steps, ..SimParams::default() };
        let world = WorldFile::new(&scene, params);
        std::fs::write(&self.output, world.to_json()).with_context(|| format!("writing {}", self.output.display()))?;
        println!("{}: {} waypoints, {} objects -> {}", scene.name, world.waypoints.len(), world.objects.len(), self.output.display());
        Ok(())
    }
}

/// Draw seeded ObjectNav episodes in scenes, for targets present there that the model knows.
#[derive(Args, Debug)]
pub struct Episodes {
    /// Scene files or folders.
    #[arg(long, required = true, num_args = 1..)]
    scenes: Vec<PathBuf>,
    /// Model whose object classes the targets are drawn from.
    #[arg(long)]
    model: PathBuf,
    /// Episodes per scene.
    #[arg(long, default_value_t = 10)]
    count: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(short, long)]
    output: PathBuf,
}

impl Episodes {
    pub fn run(self) -> anyhow::Result<()> {
        let model = Model::load(&self.model)?;
        let scenes = load_scenes(&self.scenes)?;
        let mut episodes = Vec::new();
        for scene in &scenes {
            let world = World::new(scene, SimParams::default());
            episodes.extend(make_episodes(&world, self.count, self.seed, None, |c| model.object_labels.iter().any(|l| l == c)));
        }
        if episodes.is_empty() {
            bail!("no episode could be drawn: do the scenes hold targets the model knows, reachable on their navigation graphs?");
        }
        write_episodes(&self.output, &episodes).with_context(|| format!("writing {}", self.output.display()))?;
        println!("{} episodes in {} scenes -> {}", episodes.len(), scenes.len(), self.output.display());
        Ok(())
    }
}

/// Run episodes in process under one policy and write per-episode results (the reference a
/// run over ROS is compared with).
#[derive(Args, Debug)]
pub struct RunEpisodes {
    #[arg(long)]
    model: PathBuf,
    /// Scene files or folders.
    #[arg(long, required = true, num_args = 1..)]
    scenes: Vec<PathBuf>,
    #[arg(long)]
    episodes: PathBuf,
    /// srgnav, ground-truth-regions, nearest, random or oracle.
    #[arg(long, default_value = "srgnav", value_parser = parse_policy)]
    policy: Policy,
    #[arg(short, long)]
    output: PathBuf,
}

fn parse_policy(text: &str) -> Result<Policy, String> {
    Policy::ALL.into_iter().find(|p| p.name() == text).ok_or_else(|| {
        let names: Vec<&str> = Policy::ALL.iter().map(|p| p.name()).collect();
        format!("unknown policy `{text}`: one of {}", names.join(", "))
    })
}

impl RunEpisodes {
    pub fn run(self) -> anyhow::Result<()> {
        let model = Model::load(&self.model)?;
        let scenes = load_scenes(&self.scenes)?;
        let episodes = read_episodes(&self.episodes)?;
        let results = evaluate(&model, &scenes, &episodes, self.policy, &EvalConfig::default())?;
        write_results(&self.output, &results).with_context(|| format!("writing {}", self.output.display()))?;
        let summary = Summary::of(results.iter().map(|r| &r.outcome));
        print!("{}", metrics_table(&[Row { policy: self.policy.name().into(), model: file_stem(&self.model), summary }], None));
        Ok(())
    }
}

/// Print Success, SPL, SoftSPL and DTS (mean ± 95% CI) of results files, a row each.
#[derive(Args, Debug)]
pub struct Summarize {
    /// Results files (JSON lines) from `srgnav run-episodes` or the mock world.
    #[arg(required = true, num_args = 1..)]
    results: Vec<PathBuf>,
}

impl Summarize {
    pub fn run(self) -> anyhow::Result<()> {
        let mut rows = Vec::new();
        for path in &self.results {
            let results = read_results(path)?;
            let policy = results.first().map_or("-", |r| r.policy.name()).to_string();
            rows.push(Row { policy, model: file_stem(path), summary: Summary::of(results.iter().map(|r| &r.outcome)) });
        }
        print!("{}", metrics_table(&rows, None).replacen("| model |", "| results |", 1));
        Ok(())
    }
}

/// Draw one episode of the mock world (its trace file) over its scene: regions, path,
/// subgoals and target instances.
#[derive(Args, Debug)]
pub struct PlotEpisode {
    /// Scene file of the episode.
    #[arg(long)]
    scene: PathBuf,
    /// Trace file written by the mock world (`--trace-dir`).
    #[arg(long)]
    trace: PathBuf,
    #[arg(short, long)]
    output: PathBuf,
}

/// What the mock world writes per episode with `--trace-dir` (sim/srgnav_sim/world.py).
#[derive(Deserialize)]
struct TraceFile {
    scene: String,
    episode: usize,
    target: String,
    path: Vec<[f64; 3]>,
    subgoals: Vec<[f64; 3]>,
    outcome: EpisodeOutcome,
}

impl PlotEpisode {
    pub fn run(self) -> anyhow::Result<()> {
        let scene = Scene::load(&self.scene)?;
        let text = std::fs::read_to_string(&self.trace).with_context(|| format!("reading {}", self.trace.display()))?;
        let trace: TraceFile = serde_json::from_str(&text).with_context(|| format!("trace {}", self.trace.display()))?;
        if trace.scene != scene.name {
            bail!("trace {} is of scene `{}`, not of `{}`", self.trace.display(), trace.scene, scene.name);
        }
        let targets: Vec<[f64; 3]> = scene.instances_of(&trace.target).map(|o| o.position.into()).collect();
        let verdict = if trace.outcome.success { "success" } else { "failure" };
        let title = format!("{} episode {}: find a {} ({verdict}, {} steps, SPL {:.2})", scene.name, trace.episode, trace.target, trace.outcome.steps, spl(&trace.outcome));
        let picture = TopDown { scene: &scene, title, path: &trace.path, subgoals: &trace.subgoals, targets: &targets };
        top_down(&self.output, &picture).map_err(anyhow::Error::msg)?;
        println!("{}", self.output.display());
        Ok(())
    }
}

fn file_stem(path: &std::path::Path) -> String {
    path.file_stem().map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned())
}
