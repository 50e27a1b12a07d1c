//! The Spatial Relational Graph (method step 2).
//!
//! Nodes are region classes and object classes. Two kinds of weighted edge:
//! - `includes` (region -> object): the number of regions of class R that contain at least
//!   one object of class o, over all scene graphs, divided by the number of regions of class R.
//!   That is the paper's count(o in R) / count(R) read as "in how many R is there an o", so the
//!   weight is the probability p(o | R) that Algorithm 1 multiplies.
//! - `adjacent` (region - region): the number of valid paths on which Ri is passed right next
//!   to Rj, divided by min(freq Ri, freq Rj), where freq R is the number of paths passing R.
//!   Counting per path keeps the weight within 0..1.
//!
//! The raw counts are kept, so graphs learnt from different scene sets merge by addition.

use crate::scene::Scene;
use crate::scene::hm3dsem::{Home, HomesPart};
use crate::trajectory::Trajectory;
use crate::versioned::{check_header, syntax_place};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Value of an SRG file's `format` field.
pub const SRG_FORMAT: &str = "srgnav-srg";
pub const SRG_FORMAT_VERSION: u32 = 1;

/// What [`CoOccurrence`] says of one target class.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetCoOccurrence {
    target: String,
    /// The share of regions holding the target.
    base: f64,
    /// class -> p(target in the region | the class in it), smoothed.
    given: BTreeMap<String, f64>,
}

impl TargetCoOccurrence {
    /// The chance a region holds the target with nothing else known of it.
    pub fn base_rate(&self) -> f64 {
        self.base
    }

    /// The chance a region holds the target given that it holds the classes `seen`: the mean
    /// of p(target | class) over the distinct classes seen other than the target (a class never
    /// counted gives the base rate). With nothing else seen, the base rate.
    pub fn given(&self, seen: &[impl AsRef<str>]) -> f64 {
        let mut distinct: Vec<&str> = seen.iter().map(AsRef::as_ref).filter(|c| *c != self.target).collect();
        distinct.sort_unstable();
        distinct.dedup();
        if distinct.is_empty() {
            return self.base;
        }
        distinct.iter().map(|c| self.given.get(*c).copied().unwrap_or(self.base)).sum::<f64>() / distinct.len() as f64
    }
}

/// Pseudo-regions at the base rate in [`CoOccurrence::for_target`]'s m-estimate: one, as in
/// Algorithm 1's default smoothing (`Smoothing::Background(1.0)`, the same m-estimate).
pub const CO_OCCURRENCE_SMOOTHING: f64 = 1.0;

/// Raw counts behind the SRG's edge weights.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Srg {
    /// Scene graphs counted.
    pub scenes: u64,
    /// count(R): region instances of each class.
    pub region_instances: BTreeMap<String, u64>,
    /// R -> o -> regions of class R holding at least one o.
    pub regions_containing: BTreeMap<String, BTreeMap<String, u64>>,
    /// R -> o -> object instances of class o in regions of class R (kept for reference).
    pub object_instances: BTreeMap<String, BTreeMap<String, u64>>,
    /// Valid paths counted.
    pub paths: u64,
    /// R -> paths passing a region of class R.
    pub path_frequency: BTreeMap<String, u64>,
    /// Ri -> Rj (Ri < Rj) -> paths on which the two are passed one right after the other.
    pub path_adjacency: BTreeMap<String, BTreeMap<String, u64>>,
    /// Which object classes share a region, over every region counted, labelled or not.
    #[serde(default, skip_serializing_if = "CoOccurrence::is_empty")]
    pub co_occurrence: CoOccurrence,
    /// Where the counts came from, in the order they were added (`srgnav srg` records them;
    /// absent in files made before it did).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sources: Vec<CountSource>,
}

/// One input an SRG's counts were taken from.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CountSource {
    pub kind: SourceKind,
    /// The file or folder, as given.
    pub path: String,
    /// The file's SHA-256 (none for a folder of scenes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sha256: Option<String>,
    /// How many scenes, homes or trajectories were counted.
    pub counted: u64,
    /// For homes, which part of which seeded split.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub split: Option<HomesSplit>,
}

/// A part of a seeded split of scanned homes (`scene::hm3dsem::homes_in`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HomesSplit {
    pub part: HomesPart,
    pub seed: u64,
    pub held_out_share: f64,
}

impl Eq for HomesSplit {}

/// What kind of input a [`CountSource`] is, and so which counts it added.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SourceKind {
    /// Scene graphs: `includes`, the instance counts and co-occurrence.
    Scenes,
    /// Scanned homes' per-region statistics: the same, labelled regions only for `includes`.
    Homes,
    /// Valid trajectories: `adjacent` and the path counts.
    Trajectories,
}

/// Same-region co-occurrence of object classes: what else is found in the room of a sink. It
/// needs no room label, so regions whose class is unknown count too.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CoOccurrence {
    /// Regions counted.
    pub regions: u64,
    /// o -> regions holding at least one o.
    pub containing: BTreeMap<String, u64>,
    /// a -> b -> regions holding both (a != b; both orders are kept).
    pub together: BTreeMap<String, BTreeMap<String, u64>>,
}

impl CoOccurrence {
    pub fn is_empty(&self) -> bool {
        self.regions == 0
    }

    /// Adds one region holding the object classes `classes`.
    pub fn add_region<'a>(&mut self, classes: impl IntoIterator<Item = &'a str> + Clone) {
        self.regions += 1;
        for a in classes.clone() {
            *self.containing.entry(a.to_owned()).or_insert(0) += 1;
            let partners = self.together.entry(a.to_owned()).or_default();
            for b in classes.clone().into_iter().filter(|b| *b != a) {
                *partners.entry(b.to_owned()).or_insert(0) += 1;
            }
        }
    }

    /// p(a `b` in the region | an `a` in it); 0 when no region held an `a`.
    pub fn weight(&self, a: &str, b: &str) -> f64 {
        let holding = self.containing.get(a).copied().unwrap_or(0);
        let both = self.together.get(a).and_then(|m| m.get(b)).copied().unwrap_or(0);
        if holding == 0 { 0.0 } else { both as f64 / holding as f64 }
    }

    /// The share of counted regions holding a `target`: the chance a region holds one when
    /// nothing else is known of it; 0 with nothing counted.
    pub fn base_rate(&self, target: &str) -> f64 {
        let holding = self.containing.get(target).copied().unwrap_or(0);
        if self.regions == 0 { 0.0 } else { holding as f64 / self.regions as f64 }
    }

    /// What the counts say of one `target`: its base rate, and p(target | class) for every
    /// class counted, each an m-estimate with [`CO_OCCURRENCE_SMOOTHING`] pseudo-regions at the
    /// base rate, so that a class counted in few regions says little.
    pub fn for_target(&self, target: &str) -> TargetCoOccurrence {
        let base = self.base_rate(target);
        let m = CO_OCCURRENCE_SMOOTHING;
        let given = self
            .containing
            .iter()
            .filter(|(class, _)| *class != target)
            .map(|(class, &holding)| {
                let both = self.together.get(class).and_then(|p| p.get(target)).copied().unwrap_or(0) as f64;
                (class.clone(), (both + m * base) / (holding as f64 + m))
            })
            .collect();
        TargetCoOccurrence { target: target.to_owned(), base, given }
    }

    fn merge(&mut self, other: &CoOccurrence) {
        self.regions += other.regions;
        add_counts(&mut self.containing, &other.containing);
        for (a, partners) in &other.together {
            add_counts(self.together.entry(a.clone()).or_default(), partners);
        }
    }

    fn check(&self) -> Result<(), (String, String)> {
        for (a, &holding) in &self.containing {
            if holding > self.regions {
                return Err((format!("co_occurrence.containing.{a}"), format!("{holding} regions, but only {} counted", self.regions)));
            }
        }
        for (a, partners) in &self.together {
            for (b, &both) in partners {
                let rarer = self.containing.get(a).copied().unwrap_or(0).min(self.containing.get(b).copied().unwrap_or(0));
                let back = self.together.get(b).and_then(|m| m.get(a)).copied().unwrap_or(0);
                if both > rarer || both != back {
                    return Err((
                        format!("co_occurrence.together.{a}.{b}"),
                        format!("{both} regions hold both, where {rarer} hold the rarer and {back} are counted the other way round"),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The two edge kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EdgeKind {
    Includes,
    Adjacent,
}

/// A weighted SRG edge between two nodes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Edge {
    pub kind: EdgeKind,
    /// A region class.
    pub from: String,
    /// An object class (`includes`) or a region class (`adjacent`).
    pub to: String,
    pub weight: f64,
}

impl Srg {
    /// Learns the `includes` edges from scene graphs alone.
    pub fn from_scenes<'a>(scenes: impl IntoIterator<Item = &'a Scene>) -> Srg {
        let mut srg = Srg::default();
        for scene in scenes {
            srg.add_scene(scene);
        }
        srg
    }

    /// Adds one scene graph's regions and objects.
    pub fn add_scene(&mut self, scene: &Scene) {
        self.scenes += 1;
        let mut contents: Vec<BTreeMap<&str, u64>> = vec![BTreeMap::new(); scene.regions.len()];
        for object in &scene.objects {
            *contents[object.region].entry(&object.category).or_insert(0) += 1;
        }
        for (region, objects) in scene.regions.iter().zip(&contents) {
            self.add_region(Some(&region.label), objects);
        }
    }

    /// Adds the regions of scanned homes (HM3DSem's statistics): a home is a scene graph, a
    /// region with a room class counts for `includes`, and every region for co-occurrence.
    pub fn add_homes<'a>(&mut self, homes: impl IntoIterator<Item = &'a Home>) {
        for home in homes {
            self.scenes += 1;
            for region in &home.regions {
                let objects: BTreeMap<&str, u64> = region.objects.iter().map(|(o, n)| (o.as_str(), *n)).collect();
                self.add_region(region.proposal.as_deref(), &objects);
            }
        }
    }

    /// Adds one region of class `label` (`None`: unknown, co-occurrence only) holding
    /// `objects` (class -> instances).
    fn add_region(&mut self, label: Option<&str>, objects: &BTreeMap<&str, u64>) {
        self.co_occurrence.add_region(objects.iter().filter(|(_, n)| **n > 0).map(|(o, _)| *o));
        let Some(label) = label else { return };
        *self.region_instances.entry(label.to_owned()).or_insert(0) += 1;
        let containing = self.regions_containing.entry(label.to_owned()).or_default();
        let instances = self.object_instances.entry(label.to_owned()).or_default();
        for (&category, &count) in objects.iter().filter(|(_, n)| **n > 0) {
            *containing.entry(category.to_owned()).or_insert(0) += 1;
            *instances.entry(category.to_owned()).or_insert(0) += count;
        }
    }

    /// Adds the `adjacent` counts of valid paths.
    pub fn add_trajectories<'a>(&mut self, trajectories: impl IntoIterator<Item = &'a Trajectory>) {
        for t in trajectories {
            self.paths += 1;
            for label in t.regions.iter().collect::<BTreeSet<_>>() {
                *self.path_frequency.entry(label.clone()).or_insert(0) += 1;
            }
            let pairs: BTreeSet<(&String, &String)> =
                t.regions.windows(2).filter(|w| w[0] != w[1]).map(|w| if w[0] < w[1] { (&w[0], &w[1]) } else { (&w[1], &w[0]) }).collect();
            for (a, b) in pairs {
                *self.path_adjacency.entry(a.clone()).or_default().entry(b.clone()).or_insert(0) += 1;
            }
        }
    }

    /// Adds another graph's counts to this one.
    pub fn merge(&mut self, other: &Srg) {
        self.sources.extend(other.sources.iter().cloned());
        self.scenes += other.scenes;
        self.paths += other.paths;
        self.co_occurrence.merge(&other.co_occurrence);
        add_counts(&mut self.region_instances, &other.region_instances);
        add_counts(&mut self.path_frequency, &other.path_frequency);
        for (mine, theirs) in [
            (&mut self.regions_containing, &other.regions_containing),
            (&mut self.object_instances, &other.object_instances),
            (&mut self.path_adjacency, &other.path_adjacency),
        ] {
            for (key, counts) in theirs {
                add_counts(mine.entry(key.clone()).or_default(), counts);
            }
        }
    }

    /// Region classes, sorted: every class seen in a scene or on a path.
    pub fn region_labels(&self) -> Vec<String> {
        let seen: BTreeSet<&String> = self.region_instances.keys().chain(self.path_frequency.keys()).collect();
        seen.into_iter().cloned().collect()
    }

    /// Object classes, sorted.
    pub fn object_labels(&self) -> Vec<String> {
        let seen: BTreeSet<&String> = self.regions_containing.values().flat_map(|m| m.keys()).collect();
        seen.into_iter().cloned().collect()
    }

    /// `includes` weight, p(o | R); 0 when R was never seen.
    ///
    /// # Example
    /// ```
    /// use srgnav::srg::Srg;
    /// let mut srg = Srg::default();
    /// srg.region_instances.insert("kitchen".into(), 4);
    /// srg.regions_containing.entry("kitchen".into()).or_default().insert("sink".into(), 3);
    /// assert_eq!(srg.includes_weight("kitchen", "sink"), 0.75);
    /// assert_eq!(srg.includes_weight("kitchen", "bed"), 0.0);
    /// ```
    pub fn includes_weight(&self, region: &str, object: &str) -> f64 {
        let regions = self.region_instances.get(region).copied().unwrap_or(0);
        let containing = self.regions_containing.get(region).and_then(|m| m.get(object)).copied().unwrap_or(0);
        if regions == 0 { 0.0 } else { containing as f64 / regions as f64 }
    }

    /// `adjacent` weight between two region classes (symmetric); 0 without paths.
    ///
    /// # Example
    /// ```
    /// use srgnav::srg::Srg;
    /// use srgnav::trajectory::Trajectory;
    /// let path = |regions: &[&str]| Trajectory {
    ///     scene: "s".into(), start_waypoint: "w".into(), target: "sink".into(), target_object: 0,
    ///     geodesic_distance: 1.0, regions: regions.iter().map(|r| r.to_string()).collect(),
    ///     region_ids: (0..regions.len()).collect(),
    /// };
    /// let mut srg = Srg::default();
    /// srg.add_trajectories(&[path(&["hallway", "kitchen"]), path(&["hallway", "bedroom"])]);
    /// // kitchen is on 1 path, hallway on 2; they are neighbours on 1: 1 / min(1, 2)
    /// assert_eq!(srg.adjacent_weight("kitchen", "hallway"), 1.0);
    /// ```
    pub fn adjacent_weight(&self, a: &str, b: &str) -> f64 {
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        let together = self.path_adjacency.get(lo).and_then(|m| m.get(hi)).copied().unwrap_or(0);
        let frequency = |r: &str| self.path_frequency.get(r).copied().unwrap_or(0);
        let rarer = frequency(lo).min(frequency(hi));
        if rarer == 0 { 0.0 } else { together as f64 / rarer as f64 }
    }

    /// Every edge with a non-zero weight, `includes` first, each list sorted by its labels.
    pub fn edges(&self) -> Vec<Edge> {
        let includes = self.regions_containing.iter().flat_map(|(region, objects)| {
            objects.keys().map(move |object| Edge {
                kind: EdgeKind::Includes,
                from: region.clone(),
                to: object.clone(),
                weight: self.includes_weight(region, object),
            })
        });
        let adjacent = self.path_adjacency.iter().flat_map(|(a, partners)| {
            partners.keys().map(move |b| Edge {
                kind: EdgeKind::Adjacent,
                from: a.clone(),
                to: b.clone(),
                weight: self.adjacent_weight(a, b),
            })
        });
        includes.chain(adjacent).filter(|e| e.weight > 0.0).collect()
    }

    /// The SRG as its versioned JSON document.
    pub fn to_json(&self) -> String {
        #[derive(Serialize)]
        struct Out<'a> {
            format: &'static str,
            version: u32,
            #[serde(flatten)]
            srg: &'a Srg,
        }
        serde_json::to_string_pretty(&Out { format: SRG_FORMAT, version: SRG_FORMAT_VERSION, srg: self }).expect("counts always serialise")
    }

    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        std::fs::write(path, self.to_json())
    }

    pub fn load(path: &Path) -> Result<Srg, SrgFileError> {
        #[derive(Deserialize)]
        struct In {
            #[serde(flatten)]
            srg: Srg,
        }
        let fail = |place: String, problem: String| SrgFileError { path: path.into(), place, problem };
        let text = std::fs::read_to_string(path).map_err(|e| fail("file".into(), e.to_string()))?;
        check_header(&text, SRG_FORMAT, SRG_FORMAT_VERSION).map_err(|(place, problem)| fail(place, problem))?;
        let file: In = serde_json::from_str(&text).map_err(|e| fail(syntax_place(&e), e.to_string()))?;
        file.srg.check().map_err(|(place, problem)| fail(place, problem))?;
        Ok(file.srg)
    }

    /// Counts that no set of scenes and paths could give are refused, naming the place: more
    /// regions of a class holding an object than regions of that class, fewer instances than
    /// regions holding them, a region class passed on more paths than there are, two classes
    /// next to each other on more paths than either is passed on.
    pub fn check(&self) -> Result<(), (String, String)> {
        for (region, objects) in &self.regions_containing {
            let regions = self.region_instances.get(region).copied().unwrap_or(0);
            for (object, &holding) in objects {
                let place = format!("regions_containing.{region}.{object}");
                if holding > regions {
                    return Err((place, format!("{holding} regions hold it, but only {regions} `{region}` regions were counted")));
                }
                let instances = self.object_instances.get(region).and_then(|m| m.get(object)).copied().unwrap_or(0);
                if instances < holding {
                    return Err((place, format!("{holding} regions hold it, but object_instances counts only {instances} instances")));
                }
            }
        }
        self.co_occurrence.check()?;
        for (region, &paths) in &self.path_frequency {
            if paths > self.paths {
                return Err((
                    format!("path_frequency.{region}"),
                    format!("{paths} paths pass it, but only {} paths were counted", self.paths),
                ));
            }
        }
        for (a, partners) in &self.path_adjacency {
            for (b, &together) in partners {
                let rarer = self.path_frequency.get(a).copied().unwrap_or(0).min(self.path_frequency.get(b).copied().unwrap_or(0));
                if together > rarer {
                    return Err((
                        format!("path_adjacency.{a}.{b}"),
                        format!("{together} paths pass the two together, more than the {rarer} that pass the rarer of them"),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// An SRG file that cannot be read.
#[derive(Debug, thiserror::Error)]
#[error("SRG file {}: {place}: {problem}", path.display())]
pub struct SrgFileError {
    pub path: PathBuf,
    pub place: String,
    pub problem: String,
}

fn add_counts(into: &mut BTreeMap<String, u64>, from: &BTreeMap<String, u64>) {
    for (key, count) in from {
        *into.entry(key.clone()).or_insert(0) += count;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::hm3dsem::RegionContents;

    #[test]
    fn includes_count_the_labelled_regions_of_homes_and_co_occurrence_every_region() {
        // a bathroom (two sinks, a toilet), a kitchen (a sink, an appliance), and a region of
        // no class (a toilet, a sink)
        let regions = vec![
            RegionContents::of(Some("bathroom"), &[("sink", 2), ("toilet", 1)]),
            RegionContents::of(Some("kitchen"), &[("sink", 1), ("appliances", 1)]),
            RegionContents::of(None, &[("toilet", 1), ("sink", 1)]),
        ];
        let mut srg = Srg::default();
        srg.add_homes(&[Home { name: "h".into(), regions, rooms: BTreeMap::new() }]);
        assert_eq!(srg.scenes, 1);
        // includes: the bathroom and the kitchen only
        assert_eq!(srg.region_instances, BTreeMap::from([("bathroom".to_string(), 1), ("kitchen".to_string(), 1)]));
        assert_eq!(srg.includes_weight("bathroom", "sink"), 1.0);
        assert_eq!(srg.includes_weight("kitchen", "toilet"), 0.0);
        assert_eq!(srg.object_instances["bathroom"]["sink"], 2);
        // co-occurrence: all three regions hold a sink, two of them a toilet too
        let c = &srg.co_occurrence;
        assert_eq!((c.regions, c.containing["sink"], c.containing["toilet"]), (3, 3, 2));
        assert_eq!(c.weight("toilet", "sink"), 1.0, "every region with a toilet has a sink");
        assert!((c.weight("sink", "toilet") - 2.0 / 3.0).abs() < 1e-12);
        assert!((c.weight("sink", "appliances") - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(c.weight("bed", "sink"), 0.0);
        assert_eq!(srg.check(), Ok(()));
        // merged twice, the weights stay and the counts double
        let mut twice = srg.clone();
        twice.merge(&srg);
        assert_eq!((twice.co_occurrence.regions, twice.co_occurrence.weight("sink", "toilet")), (6, c.weight("sink", "toilet")));
        // counts no regions could give are refused
        twice.co_occurrence.together.get_mut("sink").unwrap().insert("toilet".into(), 9);
        assert!(twice.check().unwrap_err().0.starts_with("co_occurrence.together.sink.toilet"));
    }

    #[test]
    fn a_target_is_likelier_in_a_region_with_what_it_is_found_with_and_a_rarely_counted_class_says_little() {
        let mut c = CoOccurrence::default();
        // four regions: sink+toilet twice, sink+oven, bed alone
        for classes in [&["sink", "toilet"][..], &["sink", "toilet"], &["sink", "oven"], &["bed"]] {
            c.add_region(classes.iter().copied());
        }
        // base rate of a toilet: 2 of 4 regions
        assert_eq!(c.base_rate("toilet"), 0.5);
        assert_eq!(c.for_target("toilet").given(&[] as &[&str]), 0.5);
        assert_eq!(c.for_target("toilet").given(&["toilet"]), 0.5, "the target's own class tells nothing of it");
        // a sink: (2 + 1 * 0.5) / (3 + 1); an oven: (0 + 0.5) / (1 + 1); a bed the same
        assert!((c.for_target("toilet").given(&["sink"]) - 2.5 / 4.0).abs() < 1e-12);
        assert!((c.for_target("toilet").given(&["oven"]) - 0.25).abs() < 1e-12);
        // the mean over distinct classes: a sink seen twice counts once
        let both = (2.5 / 4.0 + 0.25) / 2.0;
        assert!((c.for_target("toilet").given(&["sink", "oven", "sink"]) - both).abs() < 1e-12);
        // a class never counted is the base rate
        assert_eq!(c.for_target("toilet").given(&["spaceship"]), 0.5);
        assert_eq!(CoOccurrence::default().for_target("toilet").given(&["sink"]), 0.0);
    }
}
