//! Commands around simulators outside srgnav (the rclpy mock world): the world file, episodes,
//! in-process runs to compare with, results tables and episode pictures.

use super::plot::{TopDown, top_down};
use anyhow::{Context, bail};
use clap::Args;
use serde::Deserialize;
use serde_json::json;
use srgnav::evaluation::metrics::{self, spl};
use srgnav::evaluation::report::{Row, metrics_table};
use srgnav::evaluation::{
    Command, DetectorNoise, DetectorPreset, Episode, EpisodeOutcome, EpisodeSim, EvalConfig, Policy, SimParams, Summary, Trace, World,
    evaluate, make_episodes, read_episodes, read_results, write_episodes, write_results,
};
use srgnav::model::Model;
use srgnav::scene::{Scene, load_scenes};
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
    /// The detector's error model (config/detector.yaml): exact, typical or harsh.
    #[arg(long, default_value = "exact")]
    detector: DetectorPreset,
    /// Seed of the detector noise (each episode mixes in its scene and id).
    #[arg(long, default_value_t = 0)]
    noise_seed: u64,
}

impl SimArgs {
    fn params(&self) -> anyhow::Result<SimParams> {
        let noise = DetectorNoise {
            position: self.position_noise,
            miss_rate: self.miss_rate,
            false_positives: self.false_positives,
            seed: self.noise_seed,
        };
        let params = SimParams { max_steps: self.max_steps, detector: self.detector, noise, ..SimParams::default() };
        params.validate().map_err(anyhow::Error::msg)?;
        Ok(params)
    }
}

/// Serve the simulator over standard input and output, one JSON object a line, for the rclpy
/// mock world (docs/world-format.md): `{"start": EPISODE}` puts the robot at an episode's
/// start, `{"command": {"mode", "goal", "facing", "look_around"}}` carries out one decision; each is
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
fn serve<'w, 'a>(worlds: &'w [World<'a>], input: impl BufRead, mut output: impl Write) -> anyhow::Result<()> {
    let mut episode: Option<EpisodeSim<'w, 'a>> = None;
    let mut last_sent: Option<u64> = None;
    for (number, line) in input.lines().enumerate() {
        let line = line.context("reading standard input")?;
        if line.trim().is_empty() {
            continue;
        }
        let error = |problem: String| json!({ "error": format!("line {}: {problem}", number + 1) });
        let reply = match serde_json::from_str::<Request>(&line) {
            Err(e) => error(e.to_string()),
            Ok(Request::Start(e)) => {
                // whatever becomes of this start, the episode before it is over
                (episode, last_sent) = (None, None);
                match worlds.iter().find(|w| w.scene.name == e.scene) {
                    None => error(format!("episode {} names scene `{}`, which is not served", e.id, e.scene)),
                    Some(world) => match EpisodeSim::start(world, &e, true) {
                        Err(err) => error(err.to_string()),
                        Ok(sim) => frame_reply(episode.insert(sim), &mut last_sent),
                    },
                }
            }
            Ok(Request::Command(command)) => match episode.as_mut() {
                None => error("a command with no episode started".into()),
                Some(sim) => {
                    sim.apply(&command);
                    if sim.running() { frame_reply(sim, &mut last_sent) } else { end_reply(episode.take().expect("checked").finish()) }
                }
            },
        };
        serde_json::to_writer(&mut output, &reply)?;
        output.write_all(b"\n")?;
        output.flush()?;
    }
    Ok(())
}

/// The end of an episode: its outcome, its metrics and its trace.
fn end_reply(run: srgnav::evaluation::EpisodeRun) -> serde_json::Value {
    let o = &run.outcome;
    let scores =
        json!({ "success": metrics::success(o), "spl": metrics::spl(o), "soft_spl": metrics::soft_spl(o), "dts": metrics::dts(o) });
    json!({ "end": { "outcome": o, "metrics": scores, "trace": run.trace } })
}

/// A frame, with the map only when it changed since the last one sent (`last_sent`: the
/// revision of the map last sent in this episode).
fn frame_reply(sim: &EpisodeSim, last_sent: &mut Option<u64>) -> serde_json::Value {
    let frame = sim.frame();
    let mut value = serde_json::to_value(&frame).unwrap_or_default();
    if *last_sent == Some(frame.map_revision) {
        value["map"] = serde_json::Value::Null;
    }
    *last_sent = Some(frame.map_revision);
    json!({ "frame": value })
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
    /// How the navigator's goals reach Nav2, as the node's `goal_interface`: with
    /// `navigate_to_pose` Nav2's feedback and results reach the navigator; with `goal_pose`
    /// it hears only what it senses (the reference for the mock world without --stack).
    #[arg(long, default_value = "navigate_to_pose", value_parser = ["navigate_to_pose", "goal_pose"])]
    goal_interface: String,
    #[arg(short, long)]
    output: PathBuf,
}

pub(crate) fn parse_policy(text: &str) -> Result<Policy, String> {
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
        let sim = SimParams { nav2_answers: self.goal_interface == "navigate_to_pose", ..self.sim.params()? };
        let config = EvalConfig { sim, ..EvalConfig::default() };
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
        let title = format!(
            "{} episode {}: find a {} ({verdict}, {} steps, SPL {:.2})",
            scene.name,
            trace.episode,
            trace.target,
            trace.outcome.steps,
            spl(&trace.outcome)
        );
        let picture = TopDown {
            scene: &scene,
            title,
            path: &trace.trace.path,
            subgoals: &trace.trace.subgoals,
            targets: &targets,
            map: trace.trace.map.as_ref(),
        };
        top_down(&self.output, &picture).map_err(anyhow::Error::msg)?;
        println!("{}", self.output.display());
        Ok(())
    }
}

/// Draw a scene from above: its rooms, walls and navigation graph.
#[derive(Args, Debug)]
pub struct PlotScene {
    #[arg(long)]
    scene: PathBuf,
    #[arg(short, long)]
    output: PathBuf,
}

impl PlotScene {
    pub fn run(self) -> anyhow::Result<()> {
        let scene = Scene::load(&self.scene)?;
        let title = format!("{}: {} rooms, {} objects", scene.name, scene.regions.len(), scene.objects.len());
        let picture = TopDown { scene: &scene, title, path: &[], subgoals: &[], targets: &[], map: None };
        top_down(&self.output, &picture).map_err(anyhow::Error::msg)?;
        println!("{}", self.output.display());
        Ok(())
    }
}

fn file_stem(path: &std::path::Path) -> String {
    path.file_stem().map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use srgnav::scene::generator::{HousePriors, LayoutKind, generate_corpus};

    /// The replies to `requests`, one JSON value a line.
    fn session(worlds: &[World], requests: &[String]) -> Vec<serde_json::Value> {
        let mut out = Vec::new();
        serve(worlds, requests.join("\n").as_bytes(), &mut out).unwrap();
        String::from_utf8(out).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect()
    }

    #[test]
    fn sim_serve_names_bad_lines_drops_the_episode_a_failed_start_replaces_and_sends_the_map_only_on_change() {
        let scene = generate_corpus(&HousePriors::builtin(), 900, 1, (6, 6), LayoutKind::Hub).unwrap().remove(0);
        let worlds = vec![World::new(&scene, SimParams::default())];
        let episode = make_episodes(&worlds[0], 1, 1, None, |_| true).remove(0);
        let start = |e: &Episode| json!({ "start": e }).to_string();
        let mut broken = episode.clone();
        broken.start_waypoint = "nowhere".into();
        let waypoint = scene.nav.waypoints.iter().find(|w| w.name == episode.start_waypoint).unwrap();
        let at = worlds[0].start_at(waypoint, &episode.target).unwrap();
        let stay = json!({ "command": { "mode": "exploring", "goal": [at[0], at[1], 0.0] } }).to_string();
        let replies = session(&worlds, &[start(&episode), "not json".into(), stay.clone(), start(&broken), stay.clone()]);
        let first = &replies[0]["frame"];
        let cells = first["map"]["data"].as_array().expect("the first frame carries the map").len() as u64;
        assert_eq!(cells, first["map"]["width"].as_u64().unwrap() * first["map"]["height"].as_u64().unwrap());
        assert!(replies[1]["error"].as_str().unwrap().starts_with("line 2:"), "{}", replies[1]);
        // staying where it has looked around already changes no cell
        assert!(replies[2]["frame"].is_object() && replies[2]["frame"]["map"].is_null(), "{}", replies[2]);
        assert!(replies[3]["error"].as_str().unwrap().contains("nowhere"), "{}", replies[3]);
        assert!(
            replies[4]["error"].as_str().unwrap().contains("no episode started"),
            "the failed start ended the episode before it: {}",
            replies[4]
        );
    }
}
