//! Data commands: import, generate, trajectories, SRG.

use anyhow::{Context, bail};
use clap::Args;
use srgnav::scene::generator::{self, HousePriors};
use srgnav::scene::hm3dsem::HomesPart;
use srgnav::scene::{Scene, load_scenes, mp3d};
use srgnav::srg::{CountSource, HomesSplit, SourceKind, Srg};
use srgnav::trajectory::{TrajectoryOptions, read_jsonl, valid_trajectories, write_jsonl};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Import Matterport3D scenes (.house files with their connectivity JSON) as scene files: one
/// scene with `--house`, or a whole download with `--scans`.
///
/// Region codes become region labels (a -> bathroom, b -> bedroom, ...); object categories are
/// the C lines' mpcat40 names; structural categories are skipped. The navigation graph comes
/// from the connectivity file's `unobstructed` links between `included` panoramas.
///
/// With `--scans DIR --connectivity-dir DIR -o OUT_DIR`, every DIR/<id>/house_segmentations/<id>.house
/// is imported, in sorted order, with <connectivity-dir>/<id>_connectivity.json, to OUT_DIR/<id>.json.
/// A scene that fails is named with its reason and skipped; the exit status is non-zero if any was.
#[derive(Args, Debug)]
pub struct ImportMp3d {
    /// The scene's .house file.
    #[arg(long, required_unless_present = "scans", conflicts_with = "scans")]
    house: Option<PathBuf>,
    /// The Matterport3D Simulator's <scan>_connectivity.json for the same scene.
    #[arg(long, conflicts_with = "scans")]
    connectivity: Option<PathBuf>,
    /// Matterport3D's scans/ folder, holding <id>/house_segmentations/<id>.house: import every scene in it.
    #[arg(long, requires = "connectivity_dir")]
    scans: Option<PathBuf>,
    /// The Matterport3D Simulator's connectivity/ folder, holding <id>_connectivity.json (with --scans).
    #[arg(long, requires = "scans", conflicts_with = "house")]
    connectivity_dir: Option<PathBuf>,
    /// Object categories to skip, comma-separated (default: structure and catch-alls, see
    /// docs/scene-format.md). Give an empty string to keep every category.
    #[arg(long, value_delimiter = ',')]
    skip: Option<Vec<String>>,
    /// Where to write the scene file; with --scans, the folder for the scene files (created if missing).
    #[arg(short, long)]
    output: PathBuf,
}

impl ImportMp3d {
    pub fn run(self) -> anyhow::Result<()> {
        let mut options = mp3d::ImportOptions::default();
        if let Some(skip) = self.skip {
            options.skipped_categories = skip.into_iter().filter(|s| !s.is_empty()).collect();
        }
        match (&self.house, &self.scans, &self.connectivity_dir) {
            (Some(house), _, _) => {
                println!("{}", import_scene(house, self.connectivity.as_deref(), &options, &self.output)?);
                Ok(())
            }
            (None, Some(scans), Some(connectivity_dir)) => import_scans(scans, connectivity_dir, &options, &self.output),
            // clap's required_unless_present and requires rule this out
            _ => bail!("give --house, or --scans with --connectivity-dir"),
        }
    }
}

/// Import HM3DSem v0.2's per-region statistics (181 scanned homes, no geometry) as a homes
/// file: each region's objects mapped onto the model's classes, its room proposal, and each
/// home's room counts.
///
/// Object names are mapped by `--names` (config/hm3dsem_names.yaml), over Matterport3D's own
/// category mapping when `--category-mapping` gives a .house file to read it from. Rows that
/// cannot be read are named and skipped; the summary says how many names and instances were
/// mapped and which unmapped names are most common. Room proposals are voted by HM3DSem from
/// object names: a room class learned from them partly learns that vote.
#[derive(Args, Debug)]
pub struct ImportHm3dsem {
    /// HM3DSem-v0.2-statistics.zip, or a folder holding its CSV files.
    #[arg(long)]
    statistics: PathBuf,
    /// The name map.
    #[arg(long, default_value = "config/hm3dsem_names.yaml")]
    names: PathBuf,
    /// A Matterport3D .house file whose C lines give Matterport's category mapping.
    #[arg(long)]
    category_mapping: Option<PathBuf>,
    /// Where to write the homes file.
    #[arg(short, long)]
    output: PathBuf,
}

impl ImportHm3dsem {
    pub fn run(self) -> anyhow::Result<()> {
        use srgnav::scene::hm3dsem::{
            HOME_ROOMS_FILE, HomeStatistics, HomesFile, NameMap, Provenance, REGION_OBJECTS_FILE, REGION_VOTES_FILE,
        };
        let text = std::fs::read_to_string(&self.names).with_context(|| format!("reading {}", self.names.display()))?;
        let mut names = NameMap::parse(&text).with_context(|| format!("name map {}", self.names.display()))?;
        let table = match &self.category_mapping {
            Some(house) => {
                let text = std::fs::read_to_string(house).with_context(|| format!("reading {}", house.display()))?;
                let table = mp3d::category_mapping(&text);
                if table.is_empty() {
                    bail!("{}: no `C` category lines: not a Matterport3D .house file", house.display());
                }
                table
            }
            None => Default::default(),
        };
        let added = names.extend_with(&table);
        let read = |file: &str| read_statistics_file(&self.statistics, file);
        let statistics = HomeStatistics::import(&read(REGION_OBJECTS_FILE)?, &read(REGION_VOTES_FILE)?, &read(HOME_ROOMS_FILE)?, &names)?;
        let provenance = Provenance {
            statistics: self.statistics.display().to_string(),
            names: self.names.display().to_string(),
            category_mapping: self.category_mapping.as_ref().map(|p| p.display().to_string()),
            names_from_category_mapping: added,
        };
        print!("{}", import_summary(&statistics, (names.classes.len(), added), &table));
        let file = HomesFile { provenance, statistics };
        file.save(&self.output).with_context(|| format!("writing {}", self.output.display()))?;
        println!("-> {}", self.output.display());
        Ok(())
    }
}

/// What an HM3DSem import took and left, for the terminal.
fn import_summary(
    statistics: &srgnav::scene::hm3dsem::HomeStatistics,
    (map_size, from_mapping): (usize, usize),
    table: &std::collections::BTreeMap<String, String>,
) -> String {
    let regions: Vec<_> = statistics.homes.iter().flat_map(|h| &h.regions).collect();
    let labelled = regions.iter().filter(|r| r.proposal.is_some()).count();
    let mut by_class: std::collections::BTreeMap<&str, usize> = Default::default();
    for r in &regions {
        *by_class.entry(r.proposal.as_deref().unwrap_or("(no class: unknown room or tie)")).or_insert(0) += 1;
    }
    let names = &statistics.names;
    let (mapped, unmapped) = (names.mapped_instances(), names.unmapped_instances());
    let share = |n: u64| 100.0 * n as f64 / (mapped + unmapped).max(1) as f64;
    let mut out = format!(
        "{} homes, {} regions ({labelled} with a room class, voted by HM3DSem from object names)\n",
        statistics.homes.len(),
        regions.len()
    );
    for (class, count) in by_class {
        out += &format!("  {class}: {count}\n");
    }
    out += &format!(
        "names: {} seen and mapped (by a name map of {}, {from_mapping} of them from the category mapping), {mapped} instances ({:.1}%); \
         {} unmapped, {unmapped} instances ({:.1}%)\n",
        names.mapped.len(),
        map_size,
        share(mapped),
        names.unmapped.len(),
        share(unmapped)
    );
    // unmapped names the category mapping knows are of classes the model does not have
    // (structure, `objects`); the rest no mapping names
    let (known, unknown): (Vec<_>, Vec<_>) = names.unmapped.iter().partition(|(n, _)| table.contains_key(*n));
    let instances = |names: &[(&String, &u64)]| names.iter().map(|(_, c)| **c).sum::<u64>();
    out += &format!(
        "  of the unmapped, {} names ({} instances) are of other mpcat40 classes in the category mapping, {} names ({} instances) in no mapping\n",
        known.len(),
        instances(&known),
        unknown.len(),
        instances(&unknown)
    );
    let common: Vec<String> = names.most_unmapped(15).iter().map(|(n, c)| format!("{n} {c}")).collect();
    out += &format!("  most common unmapped: {}\n", common.join(", "));
    let nowhere: Vec<String> =
        srgnav::scene::hm3dsem::most_common(unknown.into_iter(), 15).iter().map(|(n, c)| format!("{n} {c}")).collect();
    out += &format!("  most common in no mapping: {}\n", nowhere.join(", "));
    out += &format!("rows skipped: {}\n", statistics.skipped.len());
    for s in statistics.skipped.iter().take(10) {
        out += &format!("  {} line {}: {}\n", s.file, s.line, s.problem);
    }
    if statistics.skipped.len() > 10 {
        out += &format!("  ... and {} more\n", statistics.skipped.len() - 10);
    }
    out
}

/// One CSV file of HM3DSem's statistics, from its zip (entries under `__MACOSX/` ignored) or
/// from a folder.
fn read_statistics_file(statistics: &Path, file: &str) -> anyhow::Result<String> {
    if statistics.is_dir() {
        let path = statistics.join(file);
        return std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()));
    }
    let opened = std::fs::File::open(statistics).with_context(|| format!("opening {}", statistics.display()))?;
    let mut archive = zip::ZipArchive::new(opened).with_context(|| format!("{}: not a zip file", statistics.display()))?;
    let name = archive
        .file_names()
        .filter_map(Result::ok)
        .map(|n| n.into_owned())
        .find(|n| !n.starts_with("__MACOSX") && (n == file || n.ends_with(&format!("/{file}"))))
        .with_context(|| format!("{}: no {file} in it", statistics.display()))?;
    let mut text = String::new();
    std::io::Read::read_to_string(&mut archive.by_name(&name)?, &mut text)
        .with_context(|| format!("{}: reading {name}", statistics.display()))?;
    Ok(text)
}

/// Imports one scene to `output` and returns the line that describes it.
fn import_scene(house: &Path, connectivity: Option<&Path>, options: &mp3d::ImportOptions, output: &Path) -> anyhow::Result<String> {
    let import = mp3d::import(house, connectivity, options)?;
    let scene = &import.scene;
    save_scene(scene, output)?;
    let skipped: usize = import.skipped_objects.values().sum();
    Ok(format!(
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
        output.display()
    ))
}

/// The batch form: imports every scan, skipping (and naming) the ones that fail, so one bad
/// scene does not cost the rest; fails at the end if any was skipped, so scripts notice.
fn import_scans(scans: &Path, connectivity_dir: &Path, options: &mp3d::ImportOptions, out_dir: &Path) -> anyhow::Result<()> {
    let found = find_scans(scans)?;
    if found.is_empty() {
        bail!("imported 0 of 0 scenes: no <id>/house_segmentations/<id>.house under {}", scans.display());
    }
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let mut skipped = Vec::new();
    for (id, house) in &found {
        match import_scan(id, house, connectivity_dir, options, out_dir) {
            Ok(line) => println!("{line}"),
            Err(error) => {
                let reason = format!("{error:#}");
                eprintln!("{id}: skipped: {reason}");
                skipped.push((id.as_str(), reason));
            }
        }
    }
    let summary = batch_summary(found.len(), &skipped);
    if !skipped.is_empty() {
        bail!(summary);
    }
    println!("{summary}");
    Ok(())
}

/// The scan ids under `scans` that have `<id>/house_segmentations/<id>.house`, sorted, with that path.
fn find_scans(scans: &Path) -> anyhow::Result<Vec<(String, PathBuf)>> {
    let listing = std::fs::read_dir(scans).with_context(|| format!("reading {}", scans.display()))?;
    let mut found = Vec::new();
    for entry in listing {
        let entry = entry.with_context(|| format!("reading {}", scans.display()))?;
        let id = entry.file_name().to_string_lossy().into_owned();
        let house = entry.path().join("house_segmentations").join(format!("{id}.house"));
        if house.is_file() {
            found.push((id, house));
        }
    }
    found.sort();
    Ok(found)
}

/// One scan of the batch: its connectivity file is required, since without it the scene would
/// have no navigation edges and so no trajectories to train on.
fn import_scan(id: &str, house: &Path, connectivity_dir: &Path, options: &mp3d::ImportOptions, out_dir: &Path) -> anyhow::Result<String> {
    let connectivity = connectivity_dir.join(format!("{id}_connectivity.json"));
    if !connectivity.is_file() {
        bail!("no connectivity file {}", connectivity.display());
    }
    import_scene(house, Some(&connectivity), options, &out_dir.join(format!("{id}.json")))
}

/// `imported N of M scenes; skipped K: id1 (reason), id2 (reason)`.
fn batch_summary(total: usize, skipped: &[(&str, String)]) -> String {
    let mut summary = format!("imported {} of {total} scenes; skipped {}", total - skipped.len(), skipped.len());
    if !skipped.is_empty() {
        let named: Vec<String> = skipped.iter().map(|(id, reason)| format!("{id} ({reason})")).collect();
        summary.push_str(&format!(": {}", named.join(", ")));
    }
    summary
}

/// Generate seeded houses (scene files home_<seed>.json, or house_<seed>.json in the hub
/// layout) from per-region priors.
#[derive(Args, Debug)]
pub struct Generate {
    /// Seed of the first house; house i has seed `seed + i`.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// How many houses.
    #[arg(long, default_value_t = 40)]
    count: usize,
    /// `home`: a public zone, rooms off rooms and corridors (6..=24 rooms); `hub`: every room
    /// off one hallway or living room (4..=20 rooms), the layout of earlier results.
    #[arg(long, default_value = "home")]
    layout: generator::LayoutKind,
    /// Fewest rooms per house, corridors and hub included.
    #[arg(long, default_value_t = 6)]
    min_rooms: usize,
    /// Most rooms per house.
    #[arg(long, default_value_t = 14)]
    max_rooms: usize,
    /// Priors YAML (default: the shipped config/house_priors.yaml).
    #[arg(long)]
    priors: Option<PathBuf>,
    /// Folder for the scene files (created if missing).
    #[arg(long)]
    out_dir: PathBuf,
    /// A homes file (`srgnav import-hm3dsem`): each room takes the objects of a real region of
    /// its class from the homes of `--contents-part`, and each house the room count of one of
    /// them (within the layout's range); --min-rooms and --max-rooms are then not used. The
    /// houses are named <layout>_<seed>_real.
    #[arg(long)]
    contents: Option<PathBuf>,
    /// Which homes of the seeded split give the contents: train, held-out or all.
    #[arg(long, default_value = "held-out", requires = "contents")]
    contents_part: HomesPart,
    #[command(flatten)]
    split: HomesSplitArgs,
}

/// The seeded split of a homes file (the rule: srgnav::scene::hm3dsem::homes_in).
#[derive(Args, Debug)]
pub struct HomesSplitArgs {
    /// The split's seed.
    #[arg(long, default_value_t = 1)]
    split_seed: u64,
    /// The share of homes held out, 0 to 1.
    #[arg(long, default_value_t = 0.2)]
    held_out_share: f64,
}

impl Generate {
    pub fn run(self) -> anyhow::Result<()> {
        let priors = match &self.priors {
            Some(path) => HousePriors::load(path)?,
            None => HousePriors::builtin(),
        };
        std::fs::create_dir_all(&self.out_dir).with_context(|| format!("creating {}", self.out_dir.display()))?;
        let houses = match &self.contents {
            None => generator::generate_corpus(&priors, self.seed, self.count, (self.min_rooms, self.max_rooms), self.layout)?,
            Some(path) => {
                let homes = load_homes_part(path, self.contents_part, &self.split)?;
                let real = generator::RealContents::of(homes.iter());
                let mut houses = Vec::with_capacity(self.count);
                for i in 0..self.count as u64 {
                    let seed = self.seed.checked_add(i).with_context(|| format!("--seed {} + {i} is past the largest seed", self.seed))?;
                    let house = generator::generate_house_with_contents(&priors, seed, self.layout, &real);
                    houses.push(house.with_context(|| format!("{}: no homes in the `{:?}` part", path.display(), self.contents_part))?);
                }
                houses
            }
        };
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
    #[arg(long, num_args = 1.., required_unless_present = "homes")]
    scenes: Vec<PathBuf>,
    /// A homes file (`srgnav import-hm3dsem`): its regions count for `includes` (those with a
    /// room class) and for co-occurrence (all of them).
    #[arg(long)]
    homes: Option<PathBuf>,
    /// Which homes of the seeded split count: train, held-out or all.
    #[arg(long, default_value = "train", requires = "homes")]
    homes_part: HomesPart,
    #[command(flatten)]
    split: HomesSplitArgs,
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
        let mut srg = Srg::default();
        for path in &self.scenes {
            let scenes = load_scenes(std::slice::from_ref(path))?;
            scenes.iter().for_each(|scene| srg.add_scene(scene));
            srg.sources.push(source(SourceKind::Scenes, path, scenes.len())?);
        }
        if let Some(path) = &self.homes {
            let homes = load_homes_part(path, self.homes_part, &self.split)?;
            srg.add_homes(&homes);
            let mut counted = source(SourceKind::Homes, path, homes.len())?;
            counted.split =
                Some(HomesSplit { part: self.homes_part, seed: self.split.split_seed, held_out_share: self.split.held_out_share });
            srg.sources.push(counted);
        }
        if let Some(path) = &self.trajectories {
            let trajectories: Vec<srgnav::trajectory::Trajectory> = read_jsonl(path)?;
            srg.add_trajectories(&trajectories);
            srg.sources.push(source(SourceKind::Trajectories, path, trajectories.len())?);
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

/// A count source: the path as given, with its digest when it is a file.
fn source(kind: SourceKind, path: &Path, counted: usize) -> anyhow::Result<CountSource> {
    let sha256 =
        if path.is_file() { Some(srgnav::model::sha256_file(path).with_context(|| format!("reading {}", path.display()))?) } else { None };
    Ok(CountSource { kind, path: path.display().to_string(), sha256, counted: counted as u64, split: None })
}

/// The homes of one part of a homes file's seeded split, saying how many of how many.
fn load_homes_part(path: &Path, part: HomesPart, split: &HomesSplitArgs) -> anyhow::Result<Vec<srgnav::scene::hm3dsem::Home>> {
    use srgnav::scene::hm3dsem::{HomesFile, check_held_out_share, homes_in};
    check_held_out_share(split.held_out_share)?;
    let file = HomesFile::load(path)?;
    let homes: Vec<_> = homes_in(&file.statistics.homes, split.split_seed, split.held_out_share, part).into_iter().cloned().collect();
    println!(
        "{} of {} homes of {} ({part:?}, split seed {}, {:.0}% held out)",
        homes.len(),
        file.statistics.homes.len(),
        path.display(),
        split.split_seed,
        100.0 * split.held_out_share
    );
    Ok(homes)
}

fn save_scene(scene: &Scene, path: &Path) -> anyhow::Result<()> {
    scene.save(path).with_context(|| format!("writing {}", path.display()))
}
