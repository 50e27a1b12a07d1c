//! HM3DSem v0.2's per-region statistics: what the regions of 181 scanned homes hold, without
//! geometry (`../shared/data/hm3dsem/README.md` describes the files).
//!
//! Read from three of its CSV files:
//! - `Per_Scene_Region_Neighborhoods.csv`: per region, its object instances, `name_id` entries
//!   joined by `:`. Names are free text (1,542 of them); a [`NameMap`] maps them onto the
//!   model's object classes, and the names it leaves unmapped are counted ([`NameCounts`]).
//! - `Per_Scene_Region_Votes.csv`: per region, the room proposal. Proposals are **voted from
//!   the names of the region's objects** (a region with a `bath` is voted a bathroom), so a room
//!   class learned from them partly learns the voting rule. Unknown rooms and ties map to no
//!   class: such a region still counts for co-occurrence, which needs no room label.
//! - `Per_Scene_Total_Votes.csv`: per home, how many rooms of each type it has.
//!
//! A row that cannot be read is named and skipped ([`Skipped`]); the rest is imported.

use super::mp3d::normalised_name;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// The statistics file's name for each of the three tables read.
pub const REGION_OBJECTS_FILE: &str = "Per_Scene_Region_Neighborhoods.csv";
pub const REGION_VOTES_FILE: &str = "Per_Scene_Region_Votes.csv";
pub const HOME_ROOMS_FILE: &str = "Per_Scene_Total_Votes.csv";

/// How raw names become the model's classes: `config/hm3dsem_names.yaml`,
/// over Matterport3D's own category mapping where it is given ([`NameMap::extend_with`]).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NameMap {
    /// The object classes a category mapping's names are taken for; names of its other classes
    /// (walls, doors, `objects`) stay unmapped.
    #[serde(default)]
    pub keep: BTreeSet<String>,
    /// Raw object name -> object class: names the category mapping lacks or that this map
    /// decides otherwise. Names are compared lower case with single spaces.
    #[serde(default)]
    pub classes: BTreeMap<String, String>,
    /// Room proposal (as in the files, e.g. `Hall/stairwell`) -> region class. Proposals not
    /// listed (`Unknown room`, ties) give no region class.
    pub rooms: BTreeMap<String, String>,
}

impl NameMap {
    /// Reads a name map (YAML).
    pub fn parse(text: &str) -> Result<NameMap, serde_yaml_ng::Error> {
        let mut map: NameMap = serde_yaml_ng::from_str(text)?;
        map.classes = map.classes.into_iter().map(|(name, class)| (normalised_name(&name), class)).collect();
        Ok(map)
    }

    /// Adds a category mapping's names (raw name -> class, as [`mp3d::category_mapping`] reads
    /// them) for the classes in `keep`, where this map has no entry of its own; returns how many
    /// it added.
    pub fn extend_with(&mut self, mapping: &BTreeMap<String, String>) -> usize {
        let before = self.classes.len();
        for (name, class) in mapping.iter().filter(|(_, class)| self.keep.contains(*class)) {
            self.classes.entry(normalised_name(name)).or_insert_with(|| class.clone());
        }
        self.classes.len() - before
    }

    /// The class of a raw name, if it has one.
    pub fn class_of(&self, raw: &str) -> Option<&str> {
        self.classes.get(&normalised_name(raw)).map(String::as_str)
    }
}

/// One region of a home, its objects mapped onto the model's classes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegionContents {
    /// The region's number in its home.
    pub region: u32,
    /// The region class its proposal maps to; `None` for an unknown room or a tie.
    pub proposal: Option<String>,
    /// Object class -> instances in the region (mapped names only).
    pub objects: BTreeMap<String, u64>,
}

#[cfg(test)]
impl RegionContents {
    /// Region 0 with `proposal` and `objects` (class, instances): for the tests of what reads regions.
    pub(crate) fn of(proposal: Option<&str>, objects: &[(&str, u64)]) -> RegionContents {
        RegionContents {
            region: 0,
            proposal: proposal.map(str::to_owned),
            objects: objects.iter().map(|(c, n)| (c.to_string(), *n)).collect(),
        }
    }
}

/// One scanned home.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Home {
    /// The scene name, e.g. `00006-HkseAnWCgqk`.
    pub name: String,
    pub regions: Vec<RegionContents>,
    /// Region class -> rooms of it in the home, from its totals (mapped room types only).
    pub rooms: BTreeMap<String, u64>,
}

/// How many raw names, and instances of them, the name map took and left.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NameCounts {
    /// Raw name -> instances, of the names mapped onto a class.
    pub mapped: BTreeMap<String, u64>,
    /// Raw name -> instances, of the names left unmapped.
    pub unmapped: BTreeMap<String, u64>,
}

impl NameCounts {
    pub fn mapped_instances(&self) -> u64 {
        self.mapped.values().sum()
    }

    pub fn unmapped_instances(&self) -> u64 {
        self.unmapped.values().sum()
    }

    /// The unmapped names with the most instances, most first (ties by name).
    pub fn most_unmapped(&self, count: usize) -> Vec<(&str, u64)> {
        most_common(self.unmapped.iter(), count)
    }
}

/// The `count` names with the most instances of `names` (name, instances), most first (ties
/// by name).
pub fn most_common<'a>(names: impl Iterator<Item = (&'a String, &'a u64)>, count: usize) -> Vec<(&'a str, u64)> {
    let mut names: Vec<(&str, u64)> = names.map(|(n, c)| (n.as_str(), *c)).collect();
    names.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
    names.truncate(count);
    names
}

/// A row that could not be read, and why.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Skipped {
    pub file: String,
    /// 1-based line of the file (the header is line 1).
    pub line: u64,
    pub problem: String,
}

/// What an import gives: the homes, the names counted and the rows skipped.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HomeStatistics {
    pub homes: Vec<Home>,
    pub names: NameCounts,
    pub skipped: Vec<Skipped>,
}

/// A statistics file is unreadable as a whole (a missing column, say): nothing is imported.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {problem}")]
pub struct StatisticsError {
    pub file: String,
    pub problem: String,
}

impl HomeStatistics {
    /// Imports the three tables' texts with `names`.
    pub fn import(region_objects: &str, region_votes: &str, home_rooms: &str, names: &NameMap) -> Result<HomeStatistics, StatisticsError> {
        let mut out = HomeStatistics::default();
        let proposals = read_proposals(region_votes, &mut out.skipped)?;
        let rooms = read_home_rooms(home_rooms, names, &mut out.skipped)?;
        let mut homes: BTreeMap<String, Vec<RegionContents>> = BTreeMap::new();
        for_rows(
            REGION_OBJECTS_FILE,
            region_objects,
            &["Scene Name", "Region #", "Object Instances in Region"],
            &mut out.skipped,
            |row| {
                let (home, region) = (row[0].trim().to_string(), parse_region(row[1])?);
                let mut objects = BTreeMap::new();
                for entry in row[2].split(':').map(str::trim).filter(|e| !e.is_empty()) {
                    let name = normalised_name(raw_name(entry));
                    match names.class_of(&name) {
                        Some(class) => {
                            *objects.entry(class.to_owned()).or_insert(0) += 1;
                            *out.names.mapped.entry(name).or_insert(0) += 1;
                        }
                        None => *out.names.unmapped.entry(name).or_insert(0) += 1,
                    }
                }
                let proposal = proposals.get(&(home.clone(), region)).and_then(|p| names.rooms.get(p)).cloned();
                homes.entry(home).or_default().push(RegionContents { region, proposal, objects });
                Ok(())
            },
        )?;
        out.homes = homes
            .into_iter()
            .map(|(name, mut regions)| {
                regions.sort_by_key(|r| r.region);
                let rooms = rooms.get(&name).cloned().unwrap_or_default();
                Home { name, regions, rooms }
            })
            .collect();
        Ok(out)
    }
}

/// Value of a homes file's `format` field.
pub const HOMES_FORMAT: &str = "srgnav-homes";
pub const HOMES_FORMAT_VERSION: u32 = 1;

/// Where an import's inputs came from, recorded in the homes file and, through the SRG, in a
/// model trained on it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The statistics (zip or folder) read.
    pub statistics: String,
    /// The name map, and the category mapping it was extended with (if any).
    pub names: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub category_mapping: Option<String>,
    /// Names the category mapping added to the name map.
    #[serde(default)]
    pub names_from_category_mapping: usize,
}

/// A homes file that cannot be read.
#[derive(Debug, thiserror::Error)]
#[error("homes file {}: {place}: {problem}", path.display())]
pub struct HomesFileError {
    pub path: std::path::PathBuf,
    pub place: String,
    pub problem: String,
}

/// The homes file: an import's homes with where they came from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HomesFile {
    pub provenance: Provenance,
    #[serde(flatten)]
    pub statistics: HomeStatistics,
}

impl HomesFile {
    pub fn save(&self, path: &std::path::Path) -> std::io::Result<()> {
        #[derive(Serialize)]
        struct Out<'a> {
            format: &'static str,
            version: u32,
            #[serde(flatten)]
            file: &'a HomesFile,
        }
        let text = serde_json::to_string(&Out { format: HOMES_FORMAT, version: HOMES_FORMAT_VERSION, file: self })
            .expect("homes always serialise");
        std::fs::write(path, text)
    }

    pub fn load(path: &std::path::Path) -> Result<HomesFile, HomesFileError> {
        let fail = |place: String, problem: String| HomesFileError { path: path.into(), place, problem };
        let text = std::fs::read_to_string(path).map_err(|e| fail("file".into(), e.to_string()))?;
        crate::versioned::check_header(&text, HOMES_FORMAT, HOMES_FORMAT_VERSION).map_err(|(place, problem)| fail(place, problem))?;
        serde_json::from_str(&text).map_err(|e| fail(crate::versioned::syntax_place(&e), e.to_string()))
    }
}

/// Which part of a seeded split of the homes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HomesPart {
    Train,
    HeldOut,
    All,
}

impl std::str::FromStr for HomesPart {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "train" => Ok(HomesPart::Train),
            "held-out" => Ok(HomesPart::HeldOut),
            "all" => Ok(HomesPart::All),
            _ => Err(format!("unknown part `{s}` of the homes (expected train, held-out or all)")),
        }
    }
}

/// A held-out share outside 0..=1 (or NaN) is refused, naming it.
pub fn check_held_out_share(share: f64) -> Result<(), crate::error::ParamError> {
    if (0.0..=1.0).contains(&share) {
        Ok(())
    } else {
        Err(crate::error::ParamError::new("held_out_share", format!("must be within 0..=1, got {share}")))
    }
}

/// The rule that splits homes: each home's key is the SHA-256 of the seed (8 bytes, little
/// endian) followed by its name; the `held_out_share` of the homes with the smallest keys,
/// rounded to the nearest whole home, are held out. Returns the homes of `part`, in file order.
pub fn homes_in(homes: &[Home], seed: u64, held_out_share: f64, part: HomesPart) -> Vec<&Home> {
    use sha2::{Digest, Sha256};
    let key = |name: &str| {
        let mut hash = Sha256::new();
        hash.update(seed.to_le_bytes());
        hash.update(name.as_bytes());
        hash.finalize()
    };
    let mut order: Vec<(_, usize)> = homes.iter().enumerate().map(|(i, h)| (key(&h.name), i)).collect();
    order.sort();
    let held = (held_out_share.clamp(0.0, 1.0) * homes.len() as f64).round() as usize;
    let mut held_out = vec![false; homes.len()];
    for &(_, i) in &order[..held] {
        held_out[i] = true;
    }
    homes
        .iter()
        .zip(held_out)
        .filter(|(_, held)| match part {
            HomesPart::All => true,
            HomesPart::HeldOut => *held,
            HomesPart::Train => !*held,
        })
        .map(|(home, _)| home)
        .collect()
}

/// A raw name from a `name_id` entry: all before the last `_` when a number follows it.
fn raw_name(entry: &str) -> &str {
    match entry.rsplit_once('_') {
        Some((name, id)) if !id.is_empty() && id.chars().all(|c| c.is_ascii_digit()) => name.trim(),
        _ => entry,
    }
}

fn parse_region(text: &str) -> Result<u32, String> {
    text.trim().parse().map_err(|_| format!("region number `{}` is not a whole number", text.trim()))
}

/// (home, region) -> the room proposal, trimmed.
fn read_proposals(text: &str, skipped: &mut Vec<Skipped>) -> Result<BTreeMap<(String, u32), String>, StatisticsError> {
    let mut proposals = BTreeMap::new();
    for_rows(REGION_VOTES_FILE, text, &["Scene Name", "Region #", "Room Proposal"], skipped, |row| {
        proposals.insert((row[0].trim().to_string(), parse_region(row[1])?), row[2].trim().to_string());
        Ok(())
    })?;
    Ok(proposals)
}

/// home -> region class -> rooms, from the `# <Type>s` columns of the totals.
fn read_home_rooms(
    text: &str,
    names: &NameMap,
    skipped: &mut Vec<Skipped>,
) -> Result<BTreeMap<String, BTreeMap<String, u64>>, StatisticsError> {
    // the totals' columns are plurals ("# Bathrooms", "# Hall/stairwells"): the room type + "s"
    let columns: Vec<(String, String)> = names.rooms.iter().map(|(room, class)| (format!("# {room}s"), class.clone())).collect();
    let mut wanted: Vec<&str> = vec!["Scene Name"];
    wanted.extend(columns.iter().map(|(c, _)| c.as_str()));
    let mut homes = BTreeMap::new();
    for_rows(HOME_ROOMS_FILE, text, &wanted, skipped, |row| {
        let mut rooms = BTreeMap::new();
        for ((column, class), value) in columns.iter().zip(&row[1..]) {
            let count: u64 = value.trim().parse().map_err(|_| format!("`{column}` is `{}`, not a count", value.trim()))?;
            *rooms.entry(class.clone()).or_insert(0) += count;
        }
        homes.insert(row[0].trim().to_string(), rooms);
        Ok(())
    })?;
    Ok(homes)
}

/// Calls `each` with the `columns` of every data row of the CSV `text`, in that order; a row
/// `each` refuses, or one too short, is skipped with its line and reason. A missing column
/// fails the file.
fn for_rows(
    file: &str,
    text: &str,
    columns: &[&str],
    skipped: &mut Vec<Skipped>,
    mut each: impl FnMut(&[&str]) -> Result<(), String>,
) -> Result<(), StatisticsError> {
    let error = |problem: String| StatisticsError { file: file.to_string(), problem };
    let mut reader = csv::ReaderBuilder::new().flexible(true).from_reader(text.as_bytes());
    let header = reader.headers().map_err(|e| error(format!("unreadable header: {e}")))?.clone();
    let positions: Vec<usize> = columns
        .iter()
        .map(|c| header.iter().position(|h| h.trim() == *c).ok_or_else(|| error(format!("no column `{c}` in the header"))))
        .collect::<Result<_, _>>()?;
    for record in reader.records() {
        let (line, fields) = match record {
            Ok(r) => (r.position().map_or(0, |p| p.line()), r),
            Err(e) => {
                let line = e.position().map_or(0, |p| p.line());
                skipped.push(Skipped { file: file.into(), line, problem: format!("unreadable row: {e}") });
                continue;
            }
        };
        let row: Option<Vec<&str>> = positions.iter().map(|&i| fields.get(i)).collect();
        let result = match row {
            Some(row) => each(&row),
            None => Err(format!("{} fields, too few for the header's {} columns", fields.len(), header.len())),
        };
        if let Err(problem) = result {
            skipped.push(Skipped { file: file.into(), line, problem });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::mp3d;

    /// Three regions of one home: a bathroom (two sinks, a toilet, a wall), a kitchen (a sink,
    /// a fridge-like `refrigerator`, an unmapped `pan`) and a region voted a tie (a toilet and a
    /// sink). Names in the map: sink, washbasin, toilet, refrigerator; rooms: Bathroom, Kitchen.
    const OBJECTS: &str = "Scene Name,Region #,# Unique Categories,# Objects,Object Instances in Region,Category\n\
        00001-home,0,3,4,sink_1:washbasin_2:toilet_3:wall_4:\n\
        00001-home,1,3,3,sink_5:refrigerator_6:pan_7\n\
        00001-home,2,2,2,toilet_8:sink_9:\n";
    const VOTES: &str = "Scene Name,Region #,Bathroom,Kitchen,Unknown room,Room Proposal\n\
        00001-home,0,3,0,1, Bathroom\n\
        00001-home,1,0,2,1, Kitchen\n\
        00001-home,2,1,1,0, Tie: Bathroom & Kitchen\n";
    const TOTALS: &str = "Scene Name,# Bathrooms,# Kitchens,# Unknown rooms\n00001-home,1,1,1\n";

    fn names() -> NameMap {
        NameMap::parse(
            "classes: {sink: sink, washbasin: sink, toilet: toilet, refrigerator: appliances}\n\
             rooms: {Bathroom: bathroom, Kitchen: kitchen}\n",
        )
        .unwrap()
    }

    #[test]
    fn names_map_onto_classes_and_the_unmapped_ones_are_counted() {
        let stats = HomeStatistics::import(OBJECTS, VOTES, TOTALS, &names()).unwrap();
        assert!(stats.skipped.is_empty(), "{:?}", stats.skipped);
        let names = &stats.names;
        assert_eq!(names.unmapped, BTreeMap::from([("wall".to_string(), 1), ("pan".to_string(), 1)]));
        assert_eq!((names.mapped_instances(), names.unmapped_instances()), (7, 2));
        assert_eq!(names.mapped["sink"], 3);
        let home = &stats.homes[0];
        assert_eq!(home.name, "00001-home");
        assert_eq!(home.regions[0].objects, BTreeMap::from([("sink".to_string(), 2), ("toilet".to_string(), 1)]));
        let proposals: Vec<Option<&str>> = home.regions.iter().map(|r| r.proposal.as_deref()).collect();
        assert_eq!(proposals, vec![Some("bathroom"), Some("kitchen"), None], "a tie has no class");
        assert_eq!(home.rooms, BTreeMap::from([("bathroom".to_string(), 1), ("kitchen".to_string(), 1)]));
    }

    #[test]
    fn a_row_that_cannot_be_read_is_named_and_skipped_and_a_missing_column_fails_the_file() {
        let objects = format!("{OBJECTS}00001-home,two,1,1,sink_10\n00001-home\n");
        let stats = HomeStatistics::import(&objects, VOTES, TOTALS, &names()).unwrap();
        assert_eq!(stats.homes[0].regions.len(), 3, "the three good rows are imported");
        let lines: Vec<(u64, &str)> = stats.skipped.iter().map(|s| (s.line, s.problem.as_str())).collect();
        assert_eq!(lines.len(), 2, "{lines:?}");
        assert_eq!(lines[0].0, 5);
        assert!(lines[0].1.contains("`two` is not a whole number"), "{lines:?}");
        assert!(lines[1].1.contains("too few"), "{lines:?}");
        assert!(stats.skipped.iter().all(|s| s.file == REGION_OBJECTS_FILE));
        let err = HomeStatistics::import("Scene Name,Region #\n", VOTES, TOTALS, &names()).unwrap_err();
        assert_eq!(err.to_string(), format!("{REGION_OBJECTS_FILE}: no column `Object Instances in Region` in the header"));
    }

    #[test]
    fn a_category_mappings_names_are_taken_for_the_kept_classes_and_the_maps_own_entries_win() {
        let house = "ASCII 1.1\nC  0  1 bathroom#sink  15 sink  0 0 0 0 0\nC  1  2 wall  1 wall  0 0 0 0 0\n\
                     C  2  3 Toilet  18 toilet  0 0 0 0 0\nC  3  4 washbasin  39 objects  0 0 0 0 0\n";
        let table = mp3d::category_mapping(house);
        assert_eq!(table["bathroom sink"], "sink");
        assert_eq!(table["toilet"], "toilet", "names compare lower case");
        let mut map = NameMap::parse("keep: [sink, toilet]\nclasses: {washbasin: sink}\nrooms: {}\n").unwrap();
        assert_eq!(map.extend_with(&table), 2, "bathroom sink and toilet; wall is no kept class");
        assert_eq!(map.class_of("Bathroom  Sink"), Some("sink"));
        assert_eq!(map.class_of("wall"), None);
        assert_eq!(map.class_of("washbasin"), Some("sink"), "the map's own entry, not the table's `objects`");
    }

    #[test]
    fn a_seeded_split_holds_out_the_share_asked_for_and_the_two_parts_make_the_whole() {
        let homes: Vec<Home> =
            (0..181).map(|i| Home { name: format!("{i:05}-home"), regions: Vec::new(), rooms: BTreeMap::new() }).collect();
        let names =
            |part: HomesPart, seed: u64| -> Vec<String> { homes_in(&homes, seed, 0.2, part).iter().map(|h| h.name.clone()).collect() };
        let (train, held) = (names(HomesPart::Train, 1), names(HomesPart::HeldOut, 1));
        assert_eq!((train.len(), held.len()), (145, 36), "20% of 181, rounded");
        assert!(held.iter().all(|h| !train.contains(h)));
        assert_eq!(names(HomesPart::All, 1).len(), 181);
        assert_eq!(names(HomesPart::HeldOut, 1), held, "the same seed, the same split");
        assert_ne!(names(HomesPart::HeldOut, 2), held, "another seed, another split");
    }

    #[test]
    fn a_raw_name_is_what_comes_before_its_instance_number() {
        assert_eq!(raw_name("ceiling lamp_13"), "ceiling lamp");
        assert_eq!(raw_name("cabinet /otherroom_61"), "cabinet /otherroom");
        assert_eq!(raw_name("shower hose/head"), "shower hose/head");
        assert_eq!(raw_name("tv_stand"), "tv_stand", "no number after the last `_`");
    }
}
