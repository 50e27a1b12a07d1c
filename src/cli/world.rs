//! Commands around simulators outside srgnav (the rclpy mock world): the world file, episodes,
//! in-process runs to compare with, results tables and episode pictures.

use anyhow::{bail, Context};
use clap::Args;
use srgnav::evaluation::metrics::{self, spl};
use srgnav::evaluation::report::{metrics_table, Row};
use srgnav::evaluation::{evaluate, make_episodes, read_episodes, read_results, write_episodes, write_results, Command, DetectorNoise, Episode, EpisodeOutcome, EpisodeSim, EvalConfig, Policy, SimParams, Summary, Trace, World};
use srgnav::exploration::OccupancyGrid;
use srgnav::model::Model;
use srgnav::plot::{top_down, TopDown};
use srgnav::scene::{load_scenes, Scene};
use serde::Deserialize;
use serde_json::json;
use std::io::{BufRead, Write};
use std::path::PathBuf;

/// The simulator's settings shared by every command that runs episodes.
#[derive(Args, Debug, Clone)]
pub struct SimArgs {
    /// Episode length limit in steps.
    #[arg(long, default_value_t = SimParams::default().max_steps)]
    max_steps: u32,
    /// Standard deviation of each detection's x and y, metres (seeded noise).
    #[arg(long, default_value_t = 0.0)]
    position_noise: f64,
    /// Chance that an object in view is not detected.
    #[arg(long, default_value_t = 0.0)]
    miss_rate: f64,
    /// Mean number of false detections per frame.
    #[arg(long, default_value_t = 0.0)]
    false_positives: f64,
    /// Seed of the detector noise (each episode mixes in its id).
    #[arg(long, default_value_t = 0)]
    noise_seed: u64,
}

impl SimArgs {
    fn params(&self) -> anyhow::Result<SimParams> {
        let noise = DetectorNoise { position: self.position_noise, miss_rate: self.miss_rate, false_positives: self.false_positives, seed: self.noise_seed };
        let params = SimParams { max_steps: self.max_steps, noise, ..SimParams::default() };
        params.validate().map_err(anyhow::Error::msg)?;
        Ok(params)
    }
}

/// Serve the simulator over standard input and output, one JSON object a line, for the rclpy
/// mock world (docs/world-format.md): `{"start": EPISODE}` puts the robot at an episode's
/// start, `{"command": {"mode", "goal", "look_around"}}` carries out one decision; each is
/// answered by `{"frame": ...}` while the episode runs and `{"end": ...}` when it is over.
#[derive(Args, Debug)]
pub struct SimServe {
    /// Scene files or folders.
    #[arg(long, required = true, num_args = 1..)]
    scenes: Vec<PathBuf>,
    #[command(flatten)]
    sim: SimArgs,
}

impl SimServe {
    pub fn run(self) -> anyhow::Result<()> {
        let scenes = load_scenes(&self.scenes)?;
        let params = self.sim.params()?;
        let worlds: Vec<World> = scenes.iter().map(|s| World::new(s, params.clone())).collect();
        let stdin = std::io::stdin();
        let stdout = std::io::stdout();
        serve(&worlds, stdin.lock(), stdout.lock())
    }
}

/// A request line of `srgnav sim-serve`.
#[derive(Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
enum Request {
    Start(Episode),
    Command(Command),
}

/// Answers requests until the input ends. A bad line is answered with `{"error": ...}` naming
/// it, and the session goes on.
fn serve(worlds: &[World], input: impl BufRead, mut output: impl Write) -> anyhow::Result<()> {
    let mut episode: Option<EpisodeSim> = None;
    let mut last_map: Option<OccupancyGrid> = None;
    for (number, line) in input.lines().enumerate() {
        let line = line.context("reading standard input")?;
        if line.trim().is_empty() {
            continue;
        }
        let reply = match serde_json::from_str::<Request>(&line) {
            Err(e) => json!({ "error": format!("line {}: {e}", number + 1) }),
            Ok(Request::Start(e)) => match worlds.iter().find(|w| w.scene.name == e.scene) {
                None => json!({ "error": format!("line {}: episode {} names scene `{}`, which is not served", number + 1, e.id, e.scene) }),
                Some(world) => match EpisodeSim::start(world, &e, true) {
                    Err(err) => json!({ "error": format!("line {}: {err}", number + 1) }),
                    Ok(sim) => {
                        last_map = None;
                        let reply = frame_reply(&sim, &mut last_map);
                        episode = Some(sim);
                        reply
                    }
                },
            },
            Ok(Request::Command(command)) => match episode.as_mut() {
                None => json!({ "error": format!("line {}: a command with no episode started", number + 1) }),
                Some(sim) => {
                    sim.apply(&command);
                    if sim.running() {
                        frame_reply(sim, &mut last_map)
                    } else {
                        let run = episode.take().expect("checked").finish();
                        let o = &run.outcome;
                        let scores = json!({ "success": metrics::success(o), "spl": metrics::spl(o), "soft_spl": metrics::soft_spl(o), "dts": metrics::dts(o) });
                        json!({ "end": { "outcome": o, "metrics": scores, "trace": run.trace } })
                    }
                }
            },
        };
        serde_json::to_writer(&mut output, &reply)?;
        output.write_all(b"\n")?;
        output.flush()?;
    }
    Ok(())
}

/// A frame, with the map only when it changed since the last one sent.
fn frame_reply(sim: &EpisodeSim, last_map: &mut Option<OccupancyGrid>) -> serde_json::Value {
    let frame = sim.frame();
    let changed = last_map.as_ref() != Some(frame.map);
    if changed {
        *last_map = Some(frame.map.clone());
    }
    json!({ "frame": {
        "position": frame.position,
        "heading": frame.heading,
        "steps": frame.steps,
        "detections": frame.detections,
        "map": if changed { serde_json::to_value(frame.map).unwrap_or_default() } else { serde_json::Value::Null },
    } })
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
    /// One of the policies of `srgnav eval` (srgnav, frontier, nearest, oracle, ...).
    #[arg(long, default_value = "srgnav", value_parser = parse_policy)]
    policy: Policy,
    #[command(flatten)]
    sim: SimArgs,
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
        let config = EvalConfig { sim: self.sim.params()?, ..EvalConfig::default() };
        let results = evaluate(&model, &scenes, &episodes, self.policy, &config)?;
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

/// Draw one episode of the mock world (its trace file) over its scene: the grid as the robot
/// knew it at the end, regions, path, subgoals and target instances.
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

/// What the mock world writes per episode with `--trace-dir` (sim/srgnav_sim/node.py): the
/// episode and what `sim-serve` ended it with.
#[derive(Deserialize)]
struct TraceFile {
    scene: String,
    episode: usize,
    target: String,
    outcome: EpisodeOutcome,
    trace: Trace,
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
        let picture = TopDown { scene: &scene, title, path: &trace.trace.path, subgoals: &trace.trace.subgoals, targets: &targets, map: trace.trace.map.as_ref() };
        top_down(&self.output, &picture).map_err(anyhow::Error::msg)?;
        println!("{}", self.output.display());
        Ok(())
    }
}

fn file_stem(path: &std::path::Path) -> String {
    path.file_stem().map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned())
}
