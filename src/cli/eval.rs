//! `srgnav eval`: runs an evaluation plan and writes the Markdown report with its figures.

use super::plot::{Series, TopDown, bar_chart, line_chart, top_down};
use anyhow::{Context, bail};
use clap::Args;
use srgnav::decision::frames::{Frame, accuracy, frames};
use srgnav::decision::per_detection;
use srgnav::decision::{Detection, EstimatorParams, NaiveBayes, Rcn, RcnLabeler, RegionEstimator, RoomEstimator, RoomModel, RoomParams};
use srgnav::evaluation::metrics::{spl, success_within};
use srgnav::evaluation::report::{
    AblationRow, AimCheck, Bootstrap, CostPlan, CostRow, GoalRow, HeadroomRow, HomeRegionRow, HomeRegionsPlan, Plan, QualityRow, Row,
    SplitPlan, ablation_table, aims_table, cost_table, effort_table, goal_table, headroom_table, home_region_table, metrics_table,
    paired_comparisons, quality_table, stops_table,
};
use srgnav::evaluation::{
    DetectorPreset, Episode, EpisodeResult, EvalConfig, Knowledge, Policy, Summary, World, evaluate, make_episodes, read_episodes,
    trace_episode, write_episodes, write_results,
};
use srgnav::evaluation::{fit_room_params, label_quality};
use srgnav::model::Model;
use srgnav::navigator::RegionLabeler;
use srgnav::scene::{Scene, WallMap, load_scenes};
use srgnav::srg::Srg;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Region-class probabilities for each detection of a frame (`None`: not labelled).
type FrameLabeler<'a> = dyn Fn(&[Detection]) -> Vec<Option<Vec<f64>>> + 'a;

/// Run an ObjectNav evaluation plan (config/evaluation.yaml): every policy on every split's
/// episodes, the ablations, and a Markdown report with plots and top-down pictures.
///
/// The report's tables are also printed, so the numbers in the report are the ones shown.
#[derive(Args, Debug)]
pub struct Eval {
    /// The evaluation plan (YAML).
    #[arg(long, default_value = "config/evaluation.yaml")]
    plan: PathBuf,
    /// Where to write the Markdown report.
    #[arg(long, default_value = "docs/results.md")]
    report: PathBuf,
    /// Folder for the report's pictures (linked relative to the report).
    #[arg(long, default_value = "docs/results")]
    figures: PathBuf,
    /// Folder for episode files and per-episode results.
    #[arg(long, default_value = "runs/eval")]
    work_dir: PathBuf,
}

struct SplitRun {
    plan: SplitPlan,
    scenes: Vec<Scene>,
    episodes: Vec<Episode>,
    /// (policy, model) -> results
    results: BTreeMap<(Policy, String), Vec<EpisodeResult>>,
}

impl Eval {
    pub fn run(self) -> anyhow::Result<()> {
        let text = std::fs::read_to_string(&self.plan).with_context(|| format!("reading {}", self.plan.display()))?;
        let plan: Plan = serde_yaml_ng::from_str(&text).with_context(|| format!("plan {}", self.plan.display()))?;
        if plan.version != 1 {
            bail!("plan {}: version is {}, this build reads 1", self.plan.display(), plan.version);
        }
        let mut models = BTreeMap::new();
        for (name, path) in &plan.models {
            models.insert(name.clone(), Model::load(path).with_context(|| format!("model `{name}`"))?);
        }
        let mut rcns = BTreeMap::new();
        for (name, path) in &plan.rcn {
            rcns.insert(name.clone(), Arc::new(Rcn::load(path).with_context(|| format!("RCN of model `{name}`"))?.labeler()));
        }
        let models = Models { models, rcns };
        for dir in [&self.figures, &self.work_dir] {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let mut config = EvalConfig { seed: plan.seed, ..EvalConfig::default() };
        config.sim.detector = plan.detector;
        let mut report = String::new();
        writeln!(report, "# Evaluation results\n")?;
        writeln!(
            report,
            "Written by `srgnav eval --plan {}` ({}); every number below is what that command printed. \
             How episodes are simulated and scored: [evaluation.md](evaluation.md). Every table is measured under the \
             `{}` detector (config/detector.yaml){}.\n",
            self.plan.display(),
            env!("CARGO_PKG_VERSION"),
            plan.detector.name(),
            if plan.also_under.is_empty() {
                String::new()
            } else {
                let others: Vec<&str> = plan.also_under.iter().map(|d| d.name()).collect();
                format!(", and each split's metrics with its first model also under `{}`, in a table beside", others.join("`, `"))
            }
        )?;
        writeln!(report, "{}", tuning_summary(&plan, &models.models))?;
        let mut runs = Vec::new();
        for split in &plan.splits {
            runs.push(self.run_split(split, &plan, &models, &config, &mut report)?);
        }
        headroom_section(&runs, &models.models, &Bootstrap::seeded(plan.seed), &mut report)?;
        aims_section(&runs, &Bootstrap::seeded(plan.seed), &mut report)?;
        if let Some(ablation) = &plan.ablation {
            let run = runs
                .iter()
                .find(|r| r.plan.name == ablation.split)
                .with_context(|| format!("ablation names unknown split `{}`", ablation.split))?;
            let model = models.models.get(&ablation.model).with_context(|| format!("ablation names unknown model `{}`", ablation.model))?;
            let mut rows = Vec::new();
            let mut settings = Vec::new();
            for (i, &scope) in ablation.estimation_scope.iter().enumerate() {
                for &d in &ablation.max_distance {
                    for &k in &ablation.k {
                        // the grid under the first scope; the other scopes at the defaults
                        let default = EstimatorParams::default();
                        if i == 0 || (d == default.max_distance && k == default.k) {
                            settings.push((scope, d, k));
                        }
                    }
                }
            }
            for (scope, max_distance, k) in settings {
                let mut c = config.clone();
                c.estimator.max_distance = max_distance;
                c.estimator.k = k;
                c.navigator.estimation_scope = scope;
                // Algorithm 1 labels the paper's regions (srgnav labels rooms its own way)
                let results = evaluate(model, &run.scenes, &run.episodes, Policy::Paper, &c)?;
                rows.push(AblationRow { scope, max_distance, k, summary: Summary::of(results.iter().map(|r| &r.outcome)) });
            }
            let table = ablation_table(&rows);
            writeln!(
                report,
                "## Ablation: Algorithm 1's d and k, and what it runs on (policy paper, {}, model `{}`)\n\n{table}",
                ablation.split, ablation.model
            )?;
            println!("ablation ({}):\n{table}", ablation.split);
        }
        if let Some(cost) = &plan.estimation_cost {
            self.estimation_cost(cost, &models, &config, &mut report)?;
        }
        if let Some(homes) = &plan.home_regions {
            home_regions_section(homes, &models, &mut report)?;
        }
        if let Some(first) = runs.first() {
            self.figures_for(first, &plan, &models, &config, &mut report)?;
        }
        for run in runs.iter().skip(1) {
            // one episode of each other split, one that explored frontiers where there is one
            let srg = run.results.get(&(Policy::Srgnav, run.plan.models[0].clone())).map(Vec::as_slice).unwrap_or_default();
            if let Some(result) = srg.iter().find(|r| r.outcome.success && r.outcome.goals.frontiers > 0).or(srg.first()) {
                writeln!(report, "### {}\n", run.plan.name)?;
                let tag = if result.outcome.success { "success" } else { "failure" };
                self.draw_episode(run, &models, result, &format!("episode_{}", slug(&run.plan.name)), tag, &config, &mut report)?;
            }
        }
        std::fs::write(&self.report, report).with_context(|| format!("writing {}", self.report.display()))?;
        println!("report -> {}", self.report.display());
        Ok(())
    }

    fn run_split(
        &self,
        split: &SplitPlan,
        plan: &Plan,
        models: &Models,
        config: &EvalConfig,
        report: &mut String,
    ) -> anyhow::Result<SplitRun> {
        if let Some(unknown) = split.seen_in_training.iter().find(|m| !split.models.contains(m)) {
            bail!("split `{}`: seen_in_training names `{unknown}`, which is not one of its models", split.name);
        }
        let scenes = load_scenes(&split.scenes).with_context(|| format!("split `{}`", split.name))?;
        let first_model = split
            .models
            .first()
            .and_then(|m| models.models.get(m))
            .with_context(|| format!("split `{}` names no known model", split.name))?;
        let episodes = match &split.episodes {
            Some(path) => read_episodes(path)?,
            None => {
                let mut episodes = Vec::new();
                for scene in &scenes {
                    let world = World::new(scene, config.sim.clone());
                    episodes.extend(make_episodes(&world, plan.episodes_per_scene, plan.seed, None, |c| {
                        first_model.object_labels.iter().any(|l| l == c)
                    }));
                }
                let path = self.work_dir.join(format!("{}.episodes.jsonl", slug(&split.name)));
                write_episodes(&path, &episodes).with_context(|| format!("writing {}", path.display()))?;
                episodes
            }
        };
        if episodes.is_empty() {
            bail!("split `{}`: no episode could be made (no target category the model knows?)", split.name);
        }
        let mut results = BTreeMap::new();
        let mut rows = Vec::new();
        for model_name in &split.models {
            let knowledge =
                models.knowledge(model_name).with_context(|| format!("split `{}` names unknown model `{model_name}`", split.name))?;
            for &policy in &split.policies {
                if policy == Policy::Rcn && knowledge.rcn.is_none() {
                    eprintln!("  {:<28} rcn: no RCN for model `{model_name}` in the plan, skipped", split.name);
                    continue;
                }
                let started = Instant::now();
                let r = evaluate(knowledge, &scenes, &episodes, policy, config)?;
                let rate = r.len() as f64 / started.elapsed().as_secs_f64();
                eprintln!("  {:<28} {:<22} {:>6} episodes, {:>8.0} episodes/s", split.name, policy.name(), r.len(), rate);
                rows.push(Row {
                    policy: policy.name().into(),
                    model: split.model_label(model_name),
                    summary: Summary::of(r.iter().map(|x| &x.outcome)),
                });
                results.insert((policy, model_name.clone()), r);
            }
        }
        let mut table = metrics_table(&rows, split.paper.as_ref());
        for &detector in &plan.also_under {
            table += &format!("\nThe same episodes under the `{}` detector:\n\n", detector.name());
            table += &self.metrics_under(split, &scenes, &episodes, models, config, detector)?;
        }
        let verdicts = paired_comparisons(&results, &split.models[0], &Bootstrap::seeded(plan.seed))
            .with_context(|| format!("split `{}`", split.name))?;
        let goal_rows: Vec<GoalRow> = results
            .iter()
            .filter(|((_, m), _)| *m == split.models[0])
            .map(|((p, _), r)| GoalRow { policy: p.name().into(), outcomes: r.iter().map(|x| x.outcome.clone()).collect() })
            .collect();
        let goals = goal_table(&goal_rows);
        let stops = stops_table(&goal_rows);
        let effort = effort_table(&goal_rows);
        println!("{} ({} scenes, {} episodes):\n{table}\n{verdicts}\n{goals}\n{stops}\n{effort}", split.name, scenes.len(), episodes.len());
        writeln!(report, "## {} ({} scenes, {} episodes)\n\n{table}\n{verdicts}", split.name, scenes.len(), episodes.len())?;
        writeln!(
            report,
            "Where the goals went (shares of all goals each policy set: candidate regions, frontiers of its grid, seen targets) and how episodes ended \
             (shares of episodes; model `{}`):\n\n{goals}",
            split.models[0]
        )?;
        writeln!(
            report,
            "Stops (shares of episodes): a true stop is within 1.0 m of a true instance's box and in sight of it, the only success; \
             any other stop is false:\n\n{stops}"
        )?;
        writeln!(
            report,
            "Where the steps and the path went (shares of all steps, and of all metres walked, by what the robot was doing; \
             turning to face a goal counts towards that goal):\n\n{effort}"
        )?;
        let path = self.work_dir.join(format!("{}.results.jsonl", slug(&split.name)));
        let all: Vec<EpisodeResult> = results.values().flatten().cloned().collect();
        write_results(&path, &all).with_context(|| format!("writing {}", path.display()))?;
        Ok(SplitRun { plan: split.clone(), scenes, episodes, results })
    }

    /// The split's policies with its first model under another detector: a metrics table.
    fn metrics_under(
        &self,
        split: &SplitPlan,
        scenes: &[Scene],
        episodes: &[Episode],
        models: &Models,
        config: &EvalConfig,
        detector: DetectorPreset,
    ) -> anyhow::Result<String> {
        let mut config = config.clone();
        config.sim.detector = detector;
        let model_name = &split.models[0];
        let knowledge =
            models.knowledge(model_name).with_context(|| format!("split `{}` names unknown model `{model_name}`", split.name))?;
        let mut rows = Vec::new();
        for &policy in split.policies.iter().filter(|&&p| p != Policy::Rcn || knowledge.rcn.is_some()) {
            let r = evaluate(knowledge, scenes, episodes, policy, &config)?;
            rows.push(Row {
                policy: policy.name().into(),
                model: split.model_label(model_name),
                summary: Summary::of(r.iter().map(|x| &x.outcome)),
            });
        }
        Ok(metrics_table(&rows, None))
    }

    /// Success versus budget, SPL per scene, and top-down pictures of two episodes.
    /// The paper's H2: SRG estimation learns by counting, the RCN by gradient descent; both
    /// label the same held-out frames.
    fn estimation_cost(&self, plan: &CostPlan, models: &Models, config: &EvalConfig, report: &mut String) -> anyhow::Result<()> {
        let knowledge = models.knowledge(&plan.model).with_context(|| format!("estimation_cost names unknown model `{}`", plan.model))?;
        let train = load_scenes(&plan.train_scenes)?;
        let test = load_scenes(&plan.test_scenes)?;
        let frames: Vec<Frame> = test.iter().flat_map(|s| frames(s, config.sim.sight_range)).collect();
        let objects: usize = frames.iter().map(|f| f.detections.len()).sum();
        let timed = |run: &dyn Fn()| {
            let started = Instant::now();
            run();
            started.elapsed().as_secs_f64()
        };
        let counting = (0..5).map(|_| timed(&|| drop(std::hint::black_box(Srg::from_scenes(&train))))).fold(f64::INFINITY, f64::min);
        let estimator = RegionEstimator::new(&knowledge.model.srg, config.estimator.clone()).map_err(anyhow::Error::msg)?;
        let per_frame = |label: &FrameLabeler| {
            let seconds = timed(&|| {
                for f in &frames {
                    std::hint::black_box(label(&f.detections));
                }
            });
            seconds * 1e6 / frames.len().max(1) as f64
        };
        let srg_label = |d: &[Detection]| RegionLabeler::distributions(&estimator, d);
        let mut rows = vec![CostRow {
            estimator: "SRG (Algorithm 1)".into(),
            learning: format!("counting {} scenes", train.len()),
            learning_seconds: counting,
            inference_micros: per_frame(&srg_label),
            accuracy: accuracy(&frames, estimator.region_labels(), srg_label),
        }];
        if let Some(rcn) = knowledge.rcn {
            let rcn_label = |d: &[Detection]| rcn.distributions(d);
            let t = &rcn.rcn().training;
            rows.push(CostRow {
                estimator: "RCN (GCN over nearest objects)".into(),
                learning: format!("{} epochs on {} frames", t.epochs, t.frames),
                learning_seconds: t.seconds,
                inference_micros: per_frame(&rcn_label),
                accuracy: accuracy(&frames, rcn.region_labels(), rcn_label),
            });
        }
        let table = cost_table(&rows, frames.len(), objects);
        println!("estimation cost:\n{table}");
        let quality = self.estimation_quality(plan, knowledge, &estimator, &train, test, config)?;
        println!("estimation quality:\n{quality}");
        writeln!(
            report,
            "## Region estimation: cost and accuracy (model `{}`)\n\nEach estimator labels every object of the frames seen from the waypoints of the test scenes; \
             accuracy is the share labelled with the object's true region class. The RCN's learning time is the one recorded when it was trained.\n\n{table}",
            plan.model
        )?;
        writeln!(
            report,
            "Quality on the same frames, and on each further test set. A room is the objects of one scene region in one frame; its estimate is the mean of \
             its objects' distributions. The room estimators group objects into rooms themselves (linked within the link distance, unless a wall is \
             between) and give every object its room's posterior; naive Bayes scores the same rooms (link {} m) with instance counts only. The fitted \
             row's link distance and τ are those of least log loss on the training scenes' frames. \
             Brier: mean over objects of the squared error of the distribution (0 is perfect); calibration error: over ten bins of top-1 confidence, the \
             share-weighted gap between accuracy and confidence.\n\n{quality}",
            RoomParams::default().link_distance
        )?;
        Ok(())
    }

    /// Algorithm 1, the RCN, naive Bayes and the room posterior on held-out frames.
    fn estimation_quality(
        &self,
        plan: &CostPlan,
        knowledge: Knowledge,
        estimator: &RegionEstimator,
        train: &[Scene],
        test: Vec<Scene>,
        config: &EvalConfig,
    ) -> anyhow::Result<String> {
        let srg = &knowledge.model.srg;
        let walls_of =
            |scenes: &[Scene]| -> BTreeMap<String, WallMap> { scenes.iter().map(|s| (s.name.clone(), WallMap::new(&s.walls))).collect() };
        let train_walls = walls_of(train);
        let blocked =
            |walls: &BTreeMap<String, WallMap>, f: &Frame, a: [f64; 2], b: [f64; 2]| walls.get(&f.scene).is_some_and(|w| !w.clear(a, b));
        let train_frames: Vec<Frame> = train.iter().flat_map(|s| frames(s, config.sim.sight_range)).collect();
        let rooms = RoomEstimator::new(srg, RoomParams::default()).map_err(anyhow::Error::msg)?;
        let fitted = fit_room_params(&rooms, &train_frames, |f, a, b| blocked(&train_walls, f, a, b));
        let calibrated = rooms.with_params(fitted);
        let naive = NaiveBayes::new(srg).map_err(anyhow::Error::msg)?;
        let link = RoomParams::default().link_distance;
        let mut sets = vec![("held-out generated".to_string(), test)];
        for (name, paths) in &plan.quality_sets {
            sets.push((name.clone(), load_scenes(paths)?));
        }
        let mut rows = Vec::new();
        for (set, scenes) in &sets {
            let walls = walls_of(scenes);
            let frames: Vec<Frame> = scenes.iter().flat_map(|s| frames(s, config.sim.sight_range)).collect();
            let row = |estimator: String, labels: &[String], label: &dyn Fn(&Frame) -> Vec<Option<Vec<f64>>>| QualityRow {
                set: set.clone(),
                estimator,
                quality: label_quality(&frames, labels, label),
            };
            rows.push(row("Algorithm 1 (SRG)".into(), estimator.region_labels(), &|f| {
                RegionLabeler::distributions(estimator, &f.detections)
            }));
            if let Some(rcn) = knowledge.rcn {
                rows.push(row("RCN".into(), rcn.region_labels(), &|f| rcn.distributions(&f.detections)));
            }
            let by_rooms = |model: &dyn RoomModel, f: &Frame| per_detection(model, &f.detections, link, |a, b| blocked(&walls, f, a, b));
            rows.push(row("naive Bayes over rooms (yardstick)".into(), naive.region_labels(), &|f| by_rooms(&naive, f)));
            rows.push(row(format!("room posterior, τ = 1, link {link} m"), RoomModel::region_labels(&rooms), &|f| by_rooms(&rooms, f)));
            let label = format!("room posterior, τ = {:.1}, link {} m (fitted)", fitted.temperature, fitted.link_distance);
            let by_fitted = |f: &Frame| per_detection(&calibrated, &f.detections, fitted.link_distance, |a, b| blocked(&walls, f, a, b));
            rows.push(row(label, RoomModel::region_labels(&calibrated), &by_fitted));
        }
        let mut out =
            quality_table(&rows) + "\nAim: per-room top-1 of the room posterior srgnav uses (τ = 1) above the naive-Bayes yardstick's.\n\n";
        for (set, _) in &sets {
            let of = |prefix: &str| rows.iter().find(|r| r.set == *set && r.estimator.starts_with(prefix)).map(|r| r.quality.room_top1);
            if let (Some(ours), Some(naive)) = (of("room posterior, τ = 1,"), of("naive Bayes")) {
                let verdict = if ours > naive { "met" } else { "not met" };
                out += &format!("- {set}: {ours:.3} against {naive:.3}: {verdict}\n");
            }
        }
        Ok(out)
    }

    fn figures_for(&self, run: &SplitRun, plan: &Plan, models: &Models, config: &EvalConfig, report: &mut String) -> anyhow::Result<()> {
        let model_name = &run.plan.models[0];
        let of_model = |policy: Policy| run.results.get(&(policy, model_name.clone()));
        let budget = self.figures.join("success_vs_budget.png");
        let series: Vec<Series> = run
            .plan
            .policies
            .iter()
            .filter_map(|&p| {
                let r = of_model(p)?;
                Some(Series {
                    name: p.name().into(),
                    points: plan.budgets.iter().map(|&b| (f64::from(b), success_within(r.iter().map(|x| &x.outcome), b))).collect(),
                })
            })
            .collect();
        line_chart(&budget, &format!("Success within a step budget ({})", run.plan.name), "steps", "success", &series)
            .map_err(anyhow::Error::msg)?;

        let scene_names: Vec<String> = run.scenes.iter().map(|s| s.name.clone()).collect();
        let bars: Vec<(String, Vec<f64>)> = run
            .plan
            .policies
            .iter()
            .filter(|&&p| p != Policy::Oracle)
            .filter_map(|&p| {
                let r = of_model(p)?;
                let per_scene = scene_names
                    .iter()
                    .map(|name| Summary::of(r.iter().filter(|x| &x.scene == name).map(|x| &x.outcome)).spl.mean)
                    .collect();
                Some((p.name().to_string(), per_scene))
            })
            .collect();
        let per_scene = self.figures.join("spl_per_scene.png");
        bar_chart(&per_scene, &format!("SPL per scene ({})", run.plan.name), "SPL", &scene_names, &bars).map_err(anyhow::Error::msg)?;

        let rel = |p: &Path| relative(&self.report, p);
        writeln!(report, "## Figures ({}, model `{model_name}`)\n", run.plan.name)?;
        writeln!(report, "![success versus step budget]({})\n\n![SPL per scene]({})\n", rel(&budget), rel(&per_scene))?;

        let srg = of_model(Policy::Srgnav).map(Vec::as_slice).unwrap_or_default();
        for (tag, wanted) in [("success", true), ("failure", false)] {
            if let Some(result) = srg.iter().find(|r| r.outcome.success == wanted) {
                self.draw_episode(run, models, result, &format!("episode_{tag}"), tag, config, report)?;
            }
        }
        Ok(())
    }
}

impl Eval {
    /// Runs one srgnav episode again with its trace and draws it over the grid the robot built.
    #[allow(clippy::too_many_arguments)]
    fn draw_episode(
        &self,
        run: &SplitRun,
        models: &Models,
        result: &EpisodeResult,
        file: &str,
        tag: &str,
        config: &EvalConfig,
        report: &mut String,
    ) -> anyhow::Result<()> {
        let knowledge = models.knowledge(&run.plan.models[0]).expect("the split's models were checked");
        let episode = run.episodes.iter().find(|e| e.scene == result.scene && e.id == result.episode).expect("result of a known episode");
        let scene = run.scenes.iter().find(|s| s.name == episode.scene).expect("episode of a known scene");
        let traced = trace_episode(knowledge, scene, episode, Policy::Srgnav, config)?;
        let trace = traced.trace.unwrap_or_default();
        let targets: Vec<[f64; 3]> = scene.instances_of(&episode.target).map(|o| o.position.into()).collect();
        let path = self.figures.join(format!("{file}.png"));
        let title = format!(
            "{} episode {}: find a {} ({}, {} steps, SPL {:.2})",
            scene.name,
            episode.id,
            episode.target,
            tag,
            traced.outcome.steps,
            spl(&traced.outcome)
        );
        top_down(
            &path,
            &TopDown {
                scene,
                title: title.clone(),
                path: &trace.path,
                subgoals: &trace.subgoals,
                targets: &targets,
                map: trace.map.as_ref(),
            },
        )
        .map_err(anyhow::Error::msg)?;
        writeln!(
            report,
            "**{title}.** Blue: path from the start (dot); orange: region and target subgoals in order, purple: frontier subgoals; red: target instances; \
             under them the grid as the robot knew it at the end (white free, dark occupied, grey unknown) and the walls (black).\n\n![{tag}]({})\n",
            relative(&self.report, &path)
        )?;
        Ok(())
    }
}

/// How each model's estimates read the regions of held-out scanned homes: room top-1 against
/// HM3DSem's proposals, and the AUC of "the region holds the target" from its other objects.
fn home_regions_section(plan: &HomeRegionsPlan, models: &Models, report: &mut String) -> anyhow::Result<()> {
    use srgnav::evaluation::{HoldsScore, OBJECTNAV_CATEGORIES, holds_target_auc, proposal_top1};
    use srgnav::model::{ChoiceParams, GainSource};
    use srgnav::navigator::{Context, UtilityChooser};
    use srgnav::scene::hm3dsem::{HomesFile, HomesPart, homes_in};
    srgnav::scene::hm3dsem::check_held_out_share(plan.held_out_share).context("home_regions")?;
    let file = HomesFile::load(&plan.homes)?;
    let homes_sha256 = srgnav::model::sha256_file(&plan.homes).with_context(|| format!("reading {}", plan.homes.display()))?;
    let held_out = homes_in(&file.statistics.homes, plan.split_seed, plan.held_out_share, HomesPart::HeldOut);
    let regions: Vec<_> = held_out.iter().flat_map(|h| &h.regions).collect();
    let mut rows = Vec::new();
    for name in &plan.models {
        let model = models.models.get(name).with_context(|| format!("home_regions names unknown model `{name}`"))?;
        let srg = &model.srg;
        check_homes_unseen(name, srg, plan, &homes_sha256)?;
        let rooms = RoomEstimator::new(srg, RoomParams::default()).map_err(anyhow::Error::msg)?;
        let naive = NaiveBayes::new(srg).map_err(anyhow::Error::msg)?;
        let targets: Vec<&str> = OBJECTNAV_CATEGORIES.iter().copied().filter(|c| model.object_labels.iter().any(|l| l == c)).collect();
        let labels = RoomModel::region_labels(&rooms).to_vec();
        let by_naive = |others: &[&str], target: &str| -> f64 {
            naive.posterior(others).iter().zip(naive.region_labels()).map(|(p, r)| p * srg.includes_weight(r, target)).sum()
        };
        // each gain source as the navigator reads it, with the model's tuned sharpness: a
        // region's context is its room posterior and its classes
        let gains: Vec<(GainSource, BTreeMap<&str, UtilityChooser>)> = GainSource::ALL
            .into_iter()
            .filter(|g| *g != GainSource::CoOccurrence || !srg.co_occurrence.is_empty())
            .map(|gain| {
                let params = ChoiceParams { gain, ..model.choice_params() };
                (gain, targets.iter().map(|t| (*t, UtilityChooser::with_params(model, params, &labels, t, false))).collect())
            })
            .collect();
        let by_gain = |choosers: &BTreeMap<&str, UtilityChooser>, others: &[&str], target: &str| {
            let classes: Vec<String> = others.iter().map(|c| c.to_string()).collect();
            choosers[target].gain(Context { rooms: Some(&rooms.posterior(others)), classes: &classes })
        };
        let scorers: Vec<Box<HoldsScore>> =
            gains.iter().map(|(_, choosers)| Box::new(move |o: &[&str], t: &str| by_gain(choosers, o, t)) as Box<HoldsScore>).collect();
        // (name, room top-1 against the proposals if it has a room posterior, score)
        type Scorer<'a> = (String, Option<(usize, f64)>, &'a HoldsScore<'a>);
        let rooms_top1 = proposal_top1(&rooms, &regions);
        let mut scorers: Vec<Scorer> = gains
            .iter()
            .zip(&scorers)
            .map(|((gain, _), score)| {
                let (what, top1) = match gain {
                    GainSource::Gcn => ("GCN similarity over the room posterior", Some(rooms_top1)),
                    GainSource::Includes => ("room posterior × includes", Some(rooms_top1)),
                    GainSource::CoOccurrence => ("co-occurrence with the classes seen (no room label)", None),
                };
                (format!("gain `{}`: {what}", gain.name()), top1, &**score)
            })
            .collect();
        scorers.push(("naive Bayes × includes (yardstick)".into(), Some(proposal_top1(&naive, &regions)), &by_naive));
        for (scorer, top1, score) in scorers {
            rows.push(HomeRegionRow { model: name.clone(), scorer, top1, auc: holds_target_auc(&regions, &targets, score) });
        }
    }
    let table = home_region_table(&rows);
    println!("held-out home regions:\n{table}");
    writeln!(
        report,
        "## Estimation on held-out scanned homes (HM3DSem v0.2)\n\n\
         The {} regions of the {} homes held out of {} by the seeded split (seed {}, {:.0}% held out; `srgnav::scene::hm3dsem::homes_in`), \
         from {}. They have no geometry: each region is the bag of its objects. Room top-1 is against HM3DSem's room proposals, \
         which it **voted from the same object names**, so it partly measures agreement with that vote; regions voted unknown or tied are not \
         counted. The AUC asks, for each ObjectNav target the model knows, whether the region's other objects (the target's own left out) rank \
         the regions holding it above the rest: no room label is involved. The mean over targets is shown. A model counts only the regions \
         whose proposal is one of its classes (the generated houses have no rec room), so the region counts of two models may differ.\n\n{table}",
        regions.len(),
        held_out.len(),
        file.statistics.homes.len(),
        plan.split_seed,
        100.0 * plan.held_out_share,
        plan.homes.display()
    )?;
    Ok(())
}

/// Refuses a model whose SRG says it counted homes the plan holds out: another homes file, any
/// part of another split, or more than the training part of this one. An SRG that records no
/// sources (made before they were recorded) cannot tell, and is warned of.
fn check_homes_unseen(name: &str, srg: &srgnav::srg::Srg, plan: &HomeRegionsPlan, homes_sha256: &str) -> anyhow::Result<()> {
    use srgnav::scene::hm3dsem::HomesPart;
    if srg.sources.is_empty() {
        eprintln!("home_regions: model `{name}` records no count sources: whether it counted the held-out homes is not checked");
    }
    for source in srg.sources.iter().filter(|s| s.kind == srgnav::srg::SourceKind::Homes) {
        let training_part = |s: &srgnav::srg::HomesSplit| {
            s.part == HomesPart::Train && s.seed == plan.split_seed && s.held_out_share == plan.held_out_share
        };
        let unseen = source.sha256.as_deref() == Some(homes_sha256) && source.split.as_ref().is_some_and(training_part);
        anyhow::ensure!(
            unseen,
            "home_regions: model `{name}` counted homes of {} as {:?}, but the plan holds out {:.0}% of {} by split seed {}: \
             its figures could be on homes it has seen",
            source.path,
            source.split,
            100.0 * plan.held_out_share,
            plan.homes.display(),
            plan.split_seed
        );
    }
    Ok(())
}

/// What a perfect prior could gain on each split, and how much of it srgnav takes.
fn headroom_section(runs: &[SplitRun], models: &BTreeMap<String, Model>, bootstrap: &Bootstrap, report: &mut String) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    for run in runs {
        let row = HeadroomRow::measure(&run.plan.name, &run.results, &run.plan.models[0], bootstrap);
        rows.extend(row.with_context(|| format!("split `{}`, headroom", run.plan.name))?);
    }
    if rows.is_empty() {
        return Ok(());
    }
    let table = headroom_table(&rows);
    println!("headroom:\n{table}");
    // perfect-labels needs a gain that reads rooms (srgnav::evaluation's navigator)
    let swapped: Vec<&str> = runs
        .iter()
        .map(|run| run.plan.models[0].as_str())
        .filter(|m| models.get(*m).is_some_and(|m| m.choice_params().gain == srgnav::model::GainSource::CoOccurrence))
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    let swapped = if swapped.is_empty() {
        String::new()
    } else {
        format!(
            " Model{} `{}` tuned srgnav's gain to co-occurrence, which reads no rooms: there `perfect-labels` reads them through room \
             posterior × includes, with that model's sharpness and standoff (not tuned for it), so its row mixes a change of gain with \
             perfect labels.",
            if swapped.len() > 1 { "s" } else { "" },
            swapped.join("`, `")
        )
    };
    writeln!(
        report,
        "## Headroom\n\n\
         Paired SPL differences over nearest-frontier (srgnav's explorer blind to semantics), mean [95% interval], on the same episodes. \
         `perfect-prior` is srgnav's choice with each goal's gain the truth (1 when a target instance lies in the unknown space reached \
         through the frontier first, else 0; docs/evaluation.md says what it cannot see): the ceiling for a prior that knows where the unseen \
         targets are. `perfect-labels` is srgnav's choice with the true room class of every \
         seen object: the ceiling for estimation alone.{swapped} A share is the policy's gain over the headroom's, \
         (policy − nearest-frontier) / (perfect-prior − nearest-frontier).\n\n{table}"
    )?;
    Ok(())
}

/// The aims of every split, judged together (one Holm family for the whole report).
fn aims_section(runs: &[SplitRun], bootstrap: &Bootstrap, report: &mut String) -> anyhow::Result<()> {
    let mut checks = Vec::new();
    for run in runs {
        for aim in &run.plan.aims {
            let check = AimCheck::measure(&run.plan.name, aim, &run.results, &run.plan.models[0], bootstrap);
            checks.push(check.with_context(|| format!("split `{}`, aim `{}`", run.plan.name, aim.wording()))?);
        }
    }
    if checks.is_empty() {
        return Ok(());
    }
    let table = aims_table(&checks);
    println!("aims:\n{table}");
    writeln!(report, "## Aims\n\n{table}")?;
    Ok(())
}

/// The plan's models and RCNs, by model name.
struct Models {
    models: BTreeMap<String, Model>,
    rcns: BTreeMap<String, Arc<RcnLabeler>>,
}

impl Models {
    fn knowledge(&self, name: &str) -> Option<Knowledge<'_>> {
        Some(Knowledge { model: self.models.get(name)?, rcn: self.rcns.get(name) })
    }
}

/// What each model's tuned policies were tuned to, and with how many candidates: every policy
/// with parameters gets the same budget on the training scenes.
fn tuning_summary(plan: &Plan, models: &BTreeMap<String, Model>) -> String {
    let mut out = String::from("Tuning on the training houses (`srgnav tune`), the same budget for every policy with parameters:\n\n");
    for name in plan.models.keys() {
        let Some(model) = models.get(name) else { continue };
        let mut tuned = Vec::new();
        match &model.choice {
            Some(c) => tuned.push(format!(
                "srgnav's choice gains by {}, sharpness {} and standoff {} m (SPL {:.3}, {} candidates)",
                c.params.gain.name(),
                c.params.sharpness,
                c.params.standoff,
                c.spl,
                c.candidates
            )),
            None => tuned.push("srgnav's choice untuned".into()),
        }
        for (policy, fit) in &model.baselines {
            let p = fit.params;
            // each with the parameters its grid searched
            let params = if policy == Policy::NearestFrontier.name() {
                format!("min_frontier_size {} m, standoff {} m", p.min_frontier_size, p.standoff)
            } else {
                format!("min_frontier_size {} m, potential_scale {}, gain_scale {}", p.min_frontier_size, p.potential_scale, p.gain_scale)
            };
            tuned.push(format!("{policy} {params} (SPL {:.3}, {} candidates)", fit.spl, fit.candidates));
        }
        if model.baselines.is_empty() {
            tuned.push("baselines untuned (explore_lite's parameters)".into());
        }
        match &model.verification_fit {
            Some(v) => tuned.push(format!(
                "every policy's stop verified by min_sightings {}, min_viewpoints {}, close_look_decisions {} (srgnav's SPL {:.3}, false stops {:.3} under {}, {} candidates)",
                v.params.min_sightings, v.params.min_viewpoints, v.params.close_look_decisions, v.spl, v.false_stops, v.detector, v.candidates
            )),
            None => tuned.push("the stop's verification unfitted (its defaults)".into()),
        }
        out += &format!("- model `{name}`: {}\n", tuned.join("; "));
    }
    out
}

fn slug(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect()
}

/// `target` as a link from the folder of `from`.
fn relative(from: &Path, target: &Path) -> String {
    let base = from.parent().unwrap_or(Path::new(""));
    target.strip_prefix(base).map(|p| p.display().to_string()).unwrap_or_else(|_| target.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use srgnav::scene::hm3dsem::HomesPart;
    use srgnav::srg::{CountSource, HomesSplit, SourceKind, Srg};

    fn counted(part: HomesPart, seed: u64, sha256: &str) -> Srg {
        let split = Some(HomesSplit { part, seed, held_out_share: 0.2 });
        let source = CountSource { kind: SourceKind::Homes, path: "homes.json".into(), sha256: Some(sha256.into()), counted: 1, split };
        Srg { sources: vec![source], ..Srg::default() }
    }

    #[test]
    fn a_model_that_counted_held_out_homes_is_refused_and_one_of_the_training_part_is_not() {
        let plan = HomeRegionsPlan { homes: "homes.json".into(), split_seed: 1, held_out_share: 0.2, models: vec![] };
        assert!(check_homes_unseen("m", &counted(HomesPart::Train, 1, "ab"), &plan, "ab").is_ok());
        assert!(check_homes_unseen("m", &Srg::default(), &plan, "ab").is_ok(), "no sources: warned, not refused");
        for (srg, why) in [
            (counted(HomesPart::All, 1, "ab"), "every home"),
            (counted(HomesPart::HeldOut, 1, "ab"), "the held-out part"),
            (counted(HomesPart::Train, 2, "ab"), "another split"),
            (counted(HomesPart::Train, 1, "cd"), "another homes file"),
        ] {
            let error = check_homes_unseen("m", &srg, &plan, "ab").expect_err(why).to_string();
            assert!(error.contains("model `m` counted homes of homes.json"), "{why}: {error}");
        }
    }
}
