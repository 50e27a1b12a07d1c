//! Data commands: import, generate, trajectories, SRG.

use anyhow::{Context, bail};
use clap::Args;
use srgnav::scene::generator::{self, HousePriors};
use srgnav::scene::{Scene, load_scenes, mp3d};
use srgnav::srg::Srg;
use srgnav::trajectory::{TrajectoryOptions, read_jsonl, valid_trajectories, write_jsonl};
use std::collections::BTreeSet;
use std::path::PathBuf;

/// Import a Matterport3D scene (.house file, optional connectivity JSON) as a scene file.
///
/// Region codes become region labels (a -> bathroom, b -> bedroom, ...); object categories are
/// the C lines' mpcat40 names; structural categories are skipped. The navigation graph comes
/// from the connectivity file's `unobstructed` links between `included` panoramas.
#[derive(Args, Debug)]
pub struct ImportMp3d {
    /// The scene's .house file.
    #[arg(long)]
    house: PathBuf,
    /// The Matterport3D Simulator's <scan>_connectivity.json for the same scene.
    #[arg(long)]
    connectivity: Option<PathBuf>,
    /// Object categories to skip, comma-separated (default: structure and catch-alls, see
    /// docs/scene-format.md). Give an empty string to keep every category.
    #[arg(long, value_delimiter = ',')]
    skip: Option<Vec<String>>,
    /// Where to write the scene file.
    #[arg(short, long)]
    output: PathBuf,
}

impl ImportMp3d {
    pub fn run(self) -> anyhow::Result<()> {
        let mut options = mp3d::ImportOptions::default();
        if let Some(skip) = self.skip {
            options.skipped_categories = skip.into_iter().filter(|s| !s.is_empty()).collect();
        }
        let import = mp3d::import(&self.house, self.connectivity.as_deref(), &options)?;
        let scene = &import.scene;
        save_scene(scene, &self.output)?;
        let skipped: usize = import.skipped_objects.values().sum();
        println!(
            "{}: {} level(s), {} regions, {} objects ({} skipped by category, {} without category or region), \
             {} panoramas, {} waypoints, {} edges -> {}",
            scene.name,
            import.levels,
            scene.regions.len(),
            scene.objects.len(),
            skipped,
            import.unassigned_objects,
            import.panoramas,
            scene.nav.waypoints.len(),
            scene.nav.edges.len(),
            self.output.display()
        );
        Ok(())
    }
}

/// Generate seeded houses (scene files house_<seed>.json) from per-region priors.
#[derive(Args, Debug)]
pub struct Generate {
    /// Seed of the first house; house i has seed `seed + i`.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// How many houses.
    #[arg(long, default_value_t = 40)]
    count: usize,
    /// Fewest rooms per house, hub included (4..=20).
    #[arg(long, default_value_t = 6)]
    min_rooms: usize,
    /// Most rooms per house (4..=20).
    #[arg(long, default_value_t = 14)]
    max_rooms: usize,
    /// Priors YAML (default: the shipped config/house_priors.yaml).
    #[arg(long)]
    priors: Option<PathBuf>,
    /// Folder for the scene files (created if missing).
    #[arg(long)]
    out_dir: PathBuf,
}

impl Generate {
    pub fn run(self) -> anyhow::Result<()> {
        let priors = match &self.priors {
            Some(path) => HousePriors::load(path)?,
            None => HousePriors::builtin(),
        };
        std::fs::create_dir_all(&self.out_dir).with_context(|| format!("creating {}", self.out_dir.display()))?;
        let houses = generator::generate_corpus(&priors, self.seed, self.count, (self.min_rooms, self.max_rooms))?;
        let (mut rooms, mut objects) = (0, 0);
        for house in &houses {
            save_scene(house, &self.out_dir.join(format!("{}.json", house.name)))?;
            rooms += house.regions.len();
            objects += house.objects.len();
        }
        println!("{} houses, {rooms} rooms, {objects} objects -> {}", houses.len(), self.out_dir.display());
        Ok(())
    }
}

/// Make valid trajectories: shortest walks from starts in every region to the nearest instance of
/// each target category, as JSON lines.
#[derive(Args, Debug)]
pub struct Trajectories {
    /// Scene files or folders of them.
    #[arg(long, required = true, num_args = 1..)]
    scenes: Vec<PathBuf>,
    /// Start waypoints drawn per region.
    #[arg(long, default_value_t = 3, conflicts_with = "all_starts")]
    starts_per_region: usize,
    /// Start from every waypoint instead.
    #[arg(long)]
    all_starts: bool,
    /// Target categories, comma-separated (default: every category in each scene).
    #[arg(long, value_delimiter = ',')]
    targets: Option<Vec<String>>,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Where to write the JSON lines.
    #[arg(short, long)]
    output: PathBuf,
}

impl Trajectories {
    pub fn run(self) -> anyhow::Result<()> {
        let scenes = load_scenes(&self.scenes)?;
        let options = TrajectoryOptions {
            starts_per_region: (!self.all_starts).then_some(self.starts_per_region),
            targets: self.targets.map(|t| t.into_iter().collect::<BTreeSet<_>>()),
            seed: self.seed,
        };
        let mut all = Vec::new();
        for scene in &scenes {
            all.extend(valid_trajectories(scene, &options));
        }
        if all.is_empty() {
            bail!("no trajectory could be made: do the scenes have waypoints and the target categories?");
        }
        write_jsonl(&self.output, &all).with_context(|| format!("writing {}", self.output.display()))?;
        println!("{} trajectories from {} scenes -> {}", all.len(), scenes.len(), self.output.display());
        Ok(())
    }
}

/// Learn the Spatial Relational Graph: `includes` edges from the scenes, `adjacent` edges from
/// trajectories when given. Scenes alone are enough for region estimation.
#[derive(Args, Debug)]
pub struct LearnSrg {
    /// Scene files or folders of them.
    #[arg(long, required = true, num_args = 1..)]
    scenes: Vec<PathBuf>,
    /// Valid trajectories (JSON lines) for the `adjacent` edges.
    #[arg(long)]
    trajectories: Option<PathBuf>,
    /// Another SRG file whose counts are merged in.
    #[arg(long)]
    merge: Vec<PathBuf>,
    /// Where to write the SRG.
    #[arg(short, long)]
    output: PathBuf,
}

impl LearnSrg {
    pub fn run(self) -> anyhow::Result<()> {
        let scenes = load_scenes(&self.scenes)?;
        let mut srg = Srg::from_scenes(&scenes);
        if let Some(path) = &self.trajectories {
            srg.add_trajectories(&read_jsonl(path)?);
        }
        for path in &self.merge {
            srg.merge(&Srg::load(path)?);
        }
        srg.save(&self.output).with_context(|| format!("writing {}", self.output.display()))?;
        let edges = srg.edges();
        let strong = edges.iter().filter(|e| e.weight > 0.5).count();
        println!(
            "SRG: {} region classes, {} object classes, {} edges ({strong} above 0.5) from {} scenes and {} paths -> {}",
            srg.region_labels().len(),
            srg.object_labels().len(),
            edges.len(),
            srg.scenes,
            srg.paths,
            self.output.display()
        );
        Ok(())
    }
}

fn save_scene(scene: &Scene, path: &std::path::Path) -> anyhow::Result<()> {
    scene.save(path).with_context(|| format!("writing {}", path.display()))
}
