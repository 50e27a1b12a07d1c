//! `srgnav train`: GCN embeddings into a model file.

use super::plot::{Series, line_chart};
use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use srgnav::model::{InputDigest, sha256_file};
use srgnav::srg::Srg;
use srgnav::training::{EpochRecord, FitOptions, GcnParams, fit};
use srgnav::training::{RcnParams, train_rcn};
use srgnav::trajectory::read_jsonl;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Train the GCN node embeddings (burn, pure-Rust CPU) and write the model file.
///
/// Pairs come from the valid trajectories: each intermediate region is pulled towards the last
/// region and its prefix, the last region towards the target, and regions swapped into invalid
/// prefixes are pushed away from the target. Held-out scenes are only measured.
#[derive(Args, Debug)]
pub struct Train {
    /// SRG file from `srgnav srg`.
    #[arg(long)]
    srg: PathBuf,
    /// Valid trajectories from `srgnav trajectories`.
    #[arg(long)]
    trajectories: PathBuf,
    #[arg(long, default_value_t = GcnParams::default().epochs)]
    epochs: usize,
    #[arg(long, default_value_t = GcnParams::default().learning_rate)]
    learning_rate: f64,
    #[arg(long, default_value_t = GcnParams::default().hidden_dim)]
    hidden_dim: usize,
    #[arg(long, default_value_t = GcnParams::default().embedding_dim)]
    embedding_dim: usize,
    /// Scales cosine similarity into the loss's logit.
    #[arg(long, default_value_t = GcnParams::default().temperature)]
    temperature: f64,
    /// Prune SRG edges of this weight or less.
    #[arg(long, default_value_t = GcnParams::default().prune_at)]
    prune_at: f64,
    #[arg(long, default_value_t = GcnParams::default().seed)]
    seed: u64,
    /// Share of scenes held out to measure positive/negative separation.
    #[arg(long, default_value_t = 0.2)]
    held_out: f64,
    /// Where to write the model file.
    #[arg(short, long)]
    output: PathBuf,
    /// Write the loss curve as CSV here.
    #[arg(long)]
    loss_csv: Option<PathBuf>,
    /// Plot the loss curve as PNG here.
    #[arg(long)]
    loss_png: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

impl Train {
    pub fn run(self) -> anyhow::Result<()> {
        let srg = Srg::load(&self.srg)?;
        let trajectories = read_jsonl(&self.trajectories)?;
        let digest = |role: &str, path: &Path| -> anyhow::Result<InputDigest> {
            let sha256 = sha256_file(path).with_context(|| format!("reading {}", path.display()))?;
            Ok(InputDigest { role: role.into(), path: path.display().to_string(), sha256 })
        };
        let options = FitOptions {
            params: GcnParams {
                epochs: self.epochs,
                learning_rate: self.learning_rate,
                hidden_dim: self.hidden_dim,
                embedding_dim: self.embedding_dim,
                temperature: self.temperature,
                prune_at: self.prune_at,
                seed: self.seed,
            },
            held_out_fraction: self.held_out,
            inputs: vec![digest("srg", &self.srg)?, digest("trajectories", &self.trajectories)?],
        };
        let bar = if self.quiet { ProgressBar::hidden() } else { ProgressBar::new(self.epochs as u64) };
        bar.set_style(ProgressStyle::with_template("training {bar:40} {pos}/{len} epochs  {msg}").expect("valid template"));
        let fitted = fit(&srg, &trajectories, &options, |r| {
            bar.set_position(r.epoch as u64);
            bar.set_message(format!("loss {:.4}", r.loss));
        })?;
        bar.finish_and_clear();
        fitted.model.save(&self.output).with_context(|| format!("writing {}", self.output.display()))?;
        if let Some(path) = &self.loss_csv {
            write_csv(path, &fitted.history).with_context(|| format!("writing {}", path.display()))?;
        }
        if let Some(path) = &self.loss_png {
            plot_history(path, &fitted.history).map_err(anyhow::Error::msg)?;
        }
        let (first, last) = (&fitted.model.training.first_epoch, &fitted.model.training.last_epoch);
        println!(
            "{} nodes, {} training pairs, {} held-out pairs; loss {:.4} -> {:.4}; held-out cosine positive {} -> {}, negative {} -> {} -> {}",
            srg.region_labels().len() + srg.object_labels().len(),
            fitted.model.training.training_pairs,
            fitted.model.training.held_out_pairs,
            first.loss,
            last.loss,
            show(first.held_out_positive),
            show(last.held_out_positive),
            show(first.held_out_negative),
            show(last.held_out_negative),
            self.output.display()
        );
        Ok(())
    }
}

fn show(value: Option<f64>) -> String {
    value.map_or_else(|| "n/a".into(), |v| format!("{v:.3}"))
}

fn write_csv(path: &Path, history: &[EpochRecord]) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "epoch,loss,held_out_positive,held_out_negative")?;
    for r in history {
        let cell = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
        writeln!(out, "{},{},{},{}", r.epoch, r.loss, cell(r.held_out_positive), cell(r.held_out_negative))?;
    }
    out.flush()
}

fn plot_history(path: &Path, history: &[EpochRecord]) -> Result<(), String> {
    let series = |name: &str, f: fn(&EpochRecord) -> Option<f64>| Series {
        name: name.into(),
        points: history.iter().filter_map(|r| Some((r.epoch as f64, f(r)?))).collect(),
    };
    line_chart(
        path,
        "GCN training",
        "epoch",
        "loss / cosine",
        &[
            series("training loss", |r| Some(r.loss)),
            series("held-out positive cosine", |r| r.held_out_positive),
            series("held-out negative cosine", |r| r.held_out_negative),
        ],
    )
}

/// Train the paper's RCN variant of region estimation: a GCN over the frames' k-nearest-object
/// graphs, one-hot object classes in, region classes out, on what the robot sees from every
/// waypoint of the scenes. Held-out scenes measure its per-object accuracy.
#[derive(Args, Debug)]
pub struct TrainRcn {
    /// Scene files or folders of them.
    #[arg(long, required = true, num_args = 1..)]
    scenes: Vec<PathBuf>,
    #[arg(long, default_value_t = RcnParams::default().epochs)]
    epochs: usize,
    #[arg(long, default_value_t = RcnParams::default().learning_rate)]
    learning_rate: f64,
    #[arg(long, default_value_t = RcnParams::default().hidden_dim)]
    hidden_dim: usize,
    /// Graph edges: each object's k nearest objects...
    #[arg(long, default_value_t = RcnParams::default().k)]
    k: usize,
    /// ...within this distance, metres.
    #[arg(long, default_value_t = RcnParams::default().max_distance)]
    max_distance: f64,
    #[arg(long, default_value_t = RcnParams::default().seed)]
    seed: u64,
    /// Share of scenes held out to measure accuracy.
    #[arg(long, default_value_t = RcnParams::default().held_out_fraction)]
    held_out: f64,
    /// Where to write the RCN file.
    #[arg(short, long)]
    output: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

impl TrainRcn {
    pub fn run(self) -> anyhow::Result<()> {
        let scenes = srgnav::scene::load_scenes(&self.scenes)?;
        let params = RcnParams {
            epochs: self.epochs,
            learning_rate: self.learning_rate,
            hidden_dim: self.hidden_dim,
            k: self.k,
            max_distance: self.max_distance,
            seed: self.seed,
            held_out_fraction: self.held_out,
            ..RcnParams::default()
        };
        let bar = if self.quiet { ProgressBar::hidden() } else { ProgressBar::new(self.epochs as u64) };
        bar.set_style(ProgressStyle::with_template("training RCN {bar:40} {pos}/{len} epochs  {msg}").expect("valid template"));
        let rcn = train_rcn(&scenes, &params, |epoch, loss| {
            bar.set_position(epoch as u64);
            bar.set_message(format!("loss {loss:.4}"));
        })?;
        bar.finish_and_clear();
        rcn.save(&self.output).with_context(|| format!("writing {}", self.output.display()))?;
        let t = &rcn.training;
        println!(
            "RCN: {} frames ({} held out), {} epochs in {:.1} s, loss {:.4}, held-out accuracy {} -> {}",
            t.frames,
            t.held_out_frames,
            t.epochs,
            t.seconds,
            t.final_loss,
            show(t.held_out_accuracy),
            self.output.display()
        );
        Ok(())
    }
}
