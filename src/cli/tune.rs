//! `srgnav tune`: learn how srgnav's choice reads the embeddings, on training scenes.

use anyhow::Context;
use clap::Args;
use srgnav::evaluation::{DetectorPreset, EvalConfig, Policy, World, make_episodes, tune_baseline, tune_choice, tune_verification};
use srgnav::model::Model;
use srgnav::scene::load_scenes;
use std::path::PathBuf;

/// Learn srgnav's choice on training scenes and write it into the model file.
///
/// Runs srgnav on episodes of the given (training) scenes for every candidate sharpness and
/// standoff (docs/method.md, "Choosing a goal"), prints each one's SPL, and records the best
/// in the model, which the evaluator and srgnav_node then use; or the same for a baseline's
/// parameters (`--policy`), or for the stop's verification (`--verification`). Never give it
/// test scenes.
#[derive(Args, Debug)]
pub struct Tune {
    /// Model file from `srgnav train`.
    #[arg(long)]
    model: PathBuf,
    /// Training scene files or folders (those the model was trained on).
    #[arg(long, required = true, num_args = 1..)]
    scenes: Vec<PathBuf>,
    /// Episodes per scene.
    #[arg(long, default_value_t = 20)]
    episodes_per_scene: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Where to write the tuned model (default: over `--model`).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// What to tune: srgnav (its choice), or a semantics-blind baseline (frontier:
    /// explore_lite's potential_scale, gain_scale and min_frontier_size; nearest-frontier: its
    /// min_frontier_size and standoff), each over the same number of candidates.
    #[arg(long, default_value = "srgnav", value_parser = super::world::parse_policy)]
    policy: Policy,
    /// The detector the candidates are compared under (config/detector.yaml).
    #[arg(long, default_value = "exact")]
    detector: DetectorPreset,
    /// Fit the stop's verification instead (min_sightings, min_viewpoints and
    /// close_look_decisions, run by srgnav): every policy's and srgnav_node's, as the stop is
    /// the navigator's. Fit it before the policies' parameters, under the noisy detector.
    #[arg(long, conflicts_with = "policy")]
    verification: bool,
}

impl Tune {
    pub fn run(self) -> anyhow::Result<()> {
        let mut model = Model::load(&self.model)?;
        let scenes = load_scenes(&self.scenes)?;
        let mut config = EvalConfig::default();
        config.sim.detector = self.detector;
        let known = |c: &str| model.object_labels.iter().any(|l| l == c);
        let episodes: Vec<_> = scenes
            .iter()
            .flat_map(|s| make_episodes(&World::new(s, config.sim.clone()), self.episodes_per_scene, self.seed, None, known))
            .collect();
        anyhow::ensure!(!episodes.is_empty(), "no episode could be made on the scenes given (no target the model knows?)");
        if self.verification {
            // an exact detector never errs: every candidate would tie, and the laxest would win
            anyhow::ensure!(
                self.detector != DetectorPreset::Exact,
                "--verification compares candidates under a detector that errs: pass --detector typical (or harsh)"
            );
            let (fit, candidates) = tune_verification(&model, &scenes, &episodes, &config)?;
            println!(
                "| min_sightings | min_viewpoints | close_look_decisions | Success | false stops | SPL |\n|---:|---:|---:|---|---|---|"
            );
            for c in &candidates {
                let (p, s) = (&c.params, &c.summary);
                println!(
                    "| {} | {} | {} | {:.3} ± {:.3} | {:.3} | {:.3} ± {:.3} |",
                    p.min_sightings,
                    p.min_viewpoints,
                    p.close_look_decisions,
                    s.success.mean,
                    s.success.ci95,
                    s.false_stops.mean,
                    s.spl.mean,
                    s.spl.ci95
                );
            }
            let p = &fit.params;
            println!(
                "chose min_sightings {}, min_viewpoints {}, close_look_decisions {} of {} candidates under {}: SPL {:.3}, false stops {:.3} on {} episodes of {} training scenes",
                p.min_sightings,
                p.min_viewpoints,
                p.close_look_decisions,
                fit.candidates,
                fit.detector,
                fit.spl,
                fit.false_stops,
                fit.episodes,
                fit.scenes
            );
            model.verification_fit = Some(fit);
            return self.save(&model);
        }
        if self.policy != Policy::Srgnav {
            let Some((fit, candidates)) = tune_baseline(&model, &scenes, &episodes, &config, self.policy)? else {
                anyhow::bail!("--policy {}: nothing to tune (srgnav, frontier or nearest-frontier)", self.policy.name());
            };
            println!(
                "| min_frontier_size (m) | potential_scale | gain_scale | standoff (m) | Success | SPL |\n|---:|---:|---:|---:|---|---|"
            );
            for c in &candidates {
                let (p, s, spl) = (&c.params, &c.summary.success, &c.summary.spl);
                println!(
                    "| {} | {} | {} | {} | {:.3} ± {:.3} | {:.3} ± {:.3} |",
                    p.min_frontier_size, p.potential_scale, p.gain_scale, p.standoff, s.mean, s.ci95, spl.mean, spl.ci95
                );
            }
            println!(
                "chose {:?} for {} of {} candidates: SPL {:.3} on {} episodes of {} training scenes",
                fit.params,
                self.policy.name(),
                fit.candidates,
                fit.spl,
                fit.episodes,
                fit.scenes
            );
            model.baselines.insert(self.policy.name().to_owned(), fit);
            return self.save(&model);
        }
        let (fit, candidates) = tune_choice(&model, &scenes, &episodes, &config)?;
        println!("| gain | sharpness | standoff (m) | Success | SPL |\n|---|---:|---:|---|---|");
        for c in &candidates {
            let (s, p, params) = (&c.summary.success, &c.summary.spl, &c.params);
            let gain = params.gain.name();
            println!(
                "| {gain} | {} | {} | {:.3} ± {:.3} | {:.3} ± {:.3} |",
                params.sharpness, params.standoff, s.mean, s.ci95, p.mean, p.ci95
            );
        }
        println!(
            "chose gains by {}, sharpness {} and standoff {} m of {} candidates: SPL {:.3} on {} episodes of {} training scenes",
            fit.params.gain.name(),
            fit.params.sharpness,
            fit.params.standoff,
            candidates.len(),
            fit.spl,
            fit.episodes,
            fit.scenes
        );
        model.choice = Some(fit);
        self.save(&model)
    }

    fn save(&self, model: &Model) -> anyhow::Result<()> {
        let output = self.output.as_ref().unwrap_or(&self.model);
        model.save(output).with_context(|| format!("writing {}", output.display()))?;
        println!("-> {}", output.display());
        Ok(())
    }
}
