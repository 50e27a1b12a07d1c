//! Matterport3D importer: the ASCII `.house` semantic file (version 1.1) and, when given,
//! the Matterport3D Simulator's panorama connectivity JSON.
//!
//! Line kinds read (field order from Matterport's `data_organization.md`):
//! `L` levels, `R` regions, `P` panoramas, `S`/`V` floor surfaces and their vertices,
//! `O` objects and `C` categories. `E` and `I` lines are not needed and skipped.
//!
//! Matterport3D has no walls, so the imported scene's walls are derived from the regions' floor
//! outlines, with doors where the navigation graph crosses them
//! ([`walls_from_floors`](super::walls_from_floors), [`DERIVED_DOOR_WIDTH`](super::DERIVED_DOOR_WIDTH)
//! wide): line of sight is then a ray cast against them, as in generated houses. `source` stays
//! `mp3d:<file>`; every Matterport3D scene's walls are derived.

use super::{Aabb, DERIVED_DOOR_WIDTH, NavGraph, Object, Point, Region, Scene, Waypoint, walls_from_floors};
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

/// Object categories that are structure or catch-alls rather than things to find.
pub const DEFAULT_SKIPPED_CATEGORIES: &[&str] = &[
    "void",
    "wall",
    "floor",
    "ceiling",
    "door",
    "window",
    "stairs",
    "column",
    "beam",
    "railing",
    "misc",
    "objects",
    "unlabeled",
    "board_panel",
];

/// Matterport region codes and the label srgnav uses for each.
pub const REGION_CODES: &[(char, &str)] = &[
    ('a', "bathroom"),
    ('b', "bedroom"),
    ('c', "closet"),
    ('d', "dining_room"),
    ('e', "entryway"),
    ('f', "family_room"),
    ('g', "garage"),
    ('h', "hallway"),
    ('i', "library"),
    ('j', "laundry_room"),
    ('k', "kitchen"),
    ('l', "living_room"),
    ('m', "meeting_room"),
    ('n', "lounge"),
    ('o', "office"),
    ('p', "porch"),
    ('r', "rec_room"),
    ('s', "stairs"),
    ('t', "toilet"),
    ('u', "utility_room"),
    ('v', "tv_room"),
    ('w', "gym"),
    ('x', "outdoor"),
    ('y', "balcony"),
    ('z', "other_room"),
    ('B', "bar"),
    ('C', "classroom"),
    ('D', "dining_booth"),
    ('S', "spa"),
    ('Z', "junk"),
    ('-', "unlabeled"),
];

/// The region label for a Matterport region code.
pub fn region_label(code: &str) -> Option<&'static str> {
    let mut chars = code.chars();
    let (c, rest) = (chars.next()?, chars.next());
    if rest.is_some() {
        return None;
    }
    REGION_CODES.iter().find(|(k, _)| *k == c).map(|(_, name)| *name)
}

/// What to import and how.
#[derive(Clone, Debug)]
pub struct ImportOptions {
    /// Object categories (mpcat40 names) left out of the scene.
    pub skipped_categories: HashSet<String>,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions { skipped_categories: DEFAULT_SKIPPED_CATEGORIES.iter().map(|s| s.to_string()).collect() }
    }
}

/// The imported scene and what was read and left out, for the user to check.
#[derive(Clone, Debug)]
pub struct Import {
    pub scene: Scene,
    pub levels: usize,
    /// `P` lines in the `.house` file.
    pub panoramas: usize,
    /// Objects left out because their category is skipped, by category.
    pub skipped_objects: BTreeMap<String, usize>,
    /// Objects left out because they have no category or no region.
    pub unassigned_objects: usize,
}

/// Why an import failed: the file, where in it, and what is wrong.
#[derive(Debug, thiserror::Error)]
#[error("{}: {place}: {problem}", path.display())]
pub struct ImportError {
    pub path: PathBuf,
    /// `line N` or a JSON place such as `[3].pose`.
    pub place: String,
    pub problem: String,
}

/// Imports a `.house` file, with the navigation graph from `connectivity` when given.
/// Without it the scene has one waypoint per panorama and no edges.
pub fn import(house: &Path, connectivity: Option<&Path>, options: &ImportOptions) -> Result<Import, ImportError> {
    let read = |path: &Path| {
        std::fs::read_to_string(path).map_err(|e| ImportError { path: path.to_owned(), place: "file".into(), problem: e.to_string() })
    };
    let parsed = parse_house(&read(house)?).map_err(|(line, problem)| ImportError {
        path: house.to_owned(),
        place: format!("line {line}"),
        problem,
    })?;
    let links = match connectivity {
        Some(path) => Some((
            path,
            parse_connectivity(&read(path)?).map_err(|(place, problem)| ImportError { path: path.to_owned(), place, problem })?,
        )),
        None => None,
    };
    let name = house.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    build_scene(name, house, parsed, links, options)
}

struct HouseFile {
    levels: usize,
    regions: Vec<Region>,
    /// (name, region index or -1, position)
    panoramas: Vec<(String, i64, Point)>,
    /// surface index -> (region index, is floor)
    surfaces: HashMap<i64, (i64, bool)>,
    /// surface index -> vertices in file order
    vertices: BTreeMap<i64, Vec<[f64; 2]>>,
    /// (region index, category index, centre, size along its own axes, yaw)
    objects: Vec<(i64, i64, Point, [f64; 3], f64)>,
    /// category index -> mpcat40 name
    categories: HashMap<i64, String>,
}

/// Matterport3D's category mapping as a `.house` file's `C` lines list it: raw category name
/// (`#` in the file read as a space, lower case, spaces collapsed) -> mpcat40 name. Every
/// Matterport3D house carries the whole table; HM3DSem's annotations share its vocabulary.
pub fn category_mapping(house_text: &str) -> BTreeMap<String, String> {
    house_text
        .lines()
        .filter_map(|line| {
            let fields: Vec<&str> = line.split_whitespace().collect();
            match fields.as_slice() {
                ["C", _, _, raw, _, mpcat40, ..] => Some((normalised_name(&raw.replace('#', " ")), (*mpcat40).to_owned())),
                _ => None,
            }
        })
        .collect()
}

/// A raw category name as names are compared: lower case, single spaces, trimmed.
pub fn normalised_name(name: &str) -> String {
    name.split_whitespace().collect::<Vec<_>>().join(" ").to_lowercase()
}

type LineError = (usize, String);

fn parse_house(text: &str) -> Result<HouseFile, LineError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    match lines.next() {
        Some((_, first)) if first.trim_start().starts_with("ASCII") => {}
        _ => return Err((1, "not a Matterport .house file: the first line must be `ASCII 1.1`".into())),
    }
    let mut house = HouseFile {
        levels: 0,
        regions: Vec::new(),
        panoramas: Vec::new(),
        surfaces: HashMap::new(),
        vertices: BTreeMap::new(),
        objects: Vec::new(),
        categories: HashMap::new(),
    };
    let mut declared: Option<(usize, [usize; HEADER_COUNTS.len()])> = None;
    let mut counted = [0usize; HEADER_COUNTS.len()];
    for (number, line) in lines {
        let fields: Vec<&str> = line.split_whitespace().collect();
        let row = Row { fields: &fields, line: number };
        if let Some(kind) = fields.first().and_then(|f| HEADER_COUNTS.iter().position(|(k, _, _)| k == f)) {
            counted[kind] += 1;
        }
        match fields.first().copied() {
            Some("H") if declared.is_none() => declared = Some((number, row.header_counts()?)),
            Some("L") => house.levels += 1,
            Some("R") => house.regions.push(row.region(house.regions.len())?),
            // portals are `P` lines too, the first `#portals` of them (Matterport's house viewer reads them so)
            Some("P") if counted[P_LINES] <= declared.map_or(0, |(_, d)| d[PORTALS]) => {}
            Some("P") => house.panoramas.push((row.text(1)?.to_owned(), row.int(3)?, row.point(5)?)),
            Some("S") => {
                house.surfaces.insert(row.int(1)?, (row.int(2)?, row.text(4)? == "F"));
            }
            Some("V") => {
                let p = row.point(4)?;
                house.vertices.entry(row.int(2)?).or_default().push([p.x, p.y]);
            }
            Some("O") => {
                let (size, yaw) = row.object_box()?;
                house.objects.push((row.int(2)?, row.int(3)?, row.point(4)?, size, yaw));
            }
            Some("C") => {
                house.categories.insert(row.int(1)?, row.text(5)?.to_owned());
            }
            _ => {}
        }
    }
    let Some((header_line, declared)) = declared else {
        return Err((1, "no `H` header line: the file is not a whole Matterport .house file".into()));
    };
    // a file cut short, or with lines lost, still parses row by row: the header's counts tell
    let mut expected = declared;
    expected[P_LINES] += declared[PORTALS];
    expected[PORTALS] = counted[PORTALS];
    for ((kind, what, _), (declared, counted)) in HEADER_COUNTS.iter().zip(expected.iter().zip(counted)) {
        if *declared != counted {
            return Err((
                header_line,
                format!("the header declares {declared} `{kind}` ({what}) lines, the file has {counted}: it is cut short or damaged"),
            ));
        }
    }
    Ok(house)
}

/// The `H` line's counts: (line kind, what it holds, field of the count in the `H` line).
/// Portals have no line kind of their own: they are the first `P` lines, before the panoramas.
const HEADER_COUNTS: [(&str, &str, usize); 10] = [
    ("I", "image", 3),
    ("P", "panorama and portal", 4),
    ("V", "vertex", 5),
    ("S", "surface", 6),
    ("E", "segment", 7),
    ("O", "object", 8),
    ("C", "category", 9),
    ("R", "region", 10),
    ("", "portal", 11),
    ("L", "level", 12),
];
/// Where `P` lines and portals are in [`HEADER_COUNTS`].
const P_LINES: usize = 1;
const PORTALS: usize = 8;

/// One whitespace-split line, with typed field access that reports the line on failure.
struct Row<'a> {
    fields: &'a [&'a str],
    line: usize,
}

impl Row<'_> {
    fn text(&self, i: usize) -> Result<&str, LineError> {
        self.fields
            .get(i)
            .copied()
            .ok_or_else(|| (self.line, format!("`{}` line has {} fields, field {} is missing", self.fields[0], self.fields.len(), i + 1)))
    }
    /// The counts the `H` line declares, in [`HEADER_COUNTS`] order.
    fn header_counts(&self) -> Result<[usize; HEADER_COUNTS.len()], LineError> {
        let mut counts = [0; HEADER_COUNTS.len()];
        for (count, (_, _, field)) in counts.iter_mut().zip(HEADER_COUNTS) {
            let text = self.text(field)?;
            *count = text.parse().map_err(|_| (self.line, format!("header field {} is `{text}`, expected a count", field + 1)))?;
        }
        Ok(counts)
    }

    fn int(&self, i: usize) -> Result<i64, LineError> {
        let text = self.text(i)?;
        text.parse().map_err(|_| (self.line, format!("field {} is `{text}`, expected an integer", i + 1)))
    }
    fn float(&self, i: usize) -> Result<f64, LineError> {
        let text = self.text(i)?;
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err((self.line, format!("field {} is `{text}`, expected a finite number", i + 1))),
        }
    }
    fn point(&self, i: usize) -> Result<Point, LineError> {
        Ok(Point::new(self.float(i)?, self.float(i + 1)?, self.float(i + 2)?))
    }
    /// `R index level 0 0 label px py pz xlo ylo zlo xhi yhi zhi height ...`
    fn region(&self, expected_index: usize) -> Result<Region, LineError> {
        let index = self.int(1)?;
        if index != expected_index as i64 {
            return Err((self.line, format!("region index {index} out of order, expected {expected_index}")));
        }
        let code = self.text(5)?;
        let label = region_label(code).ok_or_else(|| (self.line, format!("unknown region code `{code}`")))?;
        Ok(Region {
            id: expected_index,
            label: label.to_owned(),
            level: usize::try_from(self.int(2)?).map_err(|_| (self.line, "negative level index".to_string()))?,
            center: self.point(6)?,
            bbox: Aabb { min: self.point(9)?, max: self.point(12)? },
            floor_polygon: None,
        })
    }
    /// `O index region category px py pz a0x a0y a0z a1x a1y a1z r0 r1 r2 ...`: an oriented box.
    /// Where its third axis stands (nearly) upright, as furniture's does, its size is taken
    /// along its own axes with the yaw of its first; otherwise as the extent of its
    /// axis-aligned bound, with no yaw.
    fn object_box(&self) -> Result<([f64; 3], f64), LineError> {
        let a0 = nalgebra::Vector3::new(self.float(7)?, self.float(8)?, self.float(9)?);
        let a1 = nalgebra::Vector3::new(self.float(10)?, self.float(11)?, self.float(12)?);
        let a2 = a0.cross(&a1);
        let radii = [self.float(13)?, self.float(14)?, self.float(15)?];
        if a2.norm() > 0.0 && (a2.z / a2.norm()).abs() >= UPRIGHT_COSINE {
            return Ok((radii.map(|r| 2.0 * r), a0.y.atan2(a0.x)));
        }
        let bound = std::array::from_fn(|axis| 2.0 * (a0[axis].abs() * radii[0] + a1[axis].abs() * radii[1] + a2[axis].abs() * radii[2]));
        Ok((bound, 0.0))
    }
}

/// A box whose third axis is within about 8 degrees of vertical stands upright.
const UPRIGHT_COSINE: f64 = 0.99;

/// A connectivity entry: panorama name, whether it is included, and its link rows.
struct Panorama {
    name: String,
    included: bool,
    unobstructed: Vec<bool>,
    visible: Vec<bool>,
}

fn parse_connectivity(text: &str) -> Result<Vec<Panorama>, (String, String)> {
    #[derive(serde::Deserialize)]
    struct Entry {
        image_id: String,
        included: bool,
        unobstructed: Vec<bool>,
        visible: Vec<bool>,
    }
    let entries: Vec<Entry> =
        serde_json::from_str(text).map_err(|e| (format!("line {}, column {}", e.line(), e.column()), e.to_string()))?;
    let n = entries.len();
    for (i, e) in entries.iter().enumerate() {
        if e.unobstructed.len() != n || e.visible.len() != n {
            return Err((format!("[{i}]"), format!("link rows must have {n} entries, one per panorama")));
        }
    }
    Ok(entries
        .into_iter()
        .map(|e| Panorama { name: e.image_id, included: e.included, unobstructed: e.unobstructed, visible: e.visible })
        .collect())
}

fn build_scene(
    name: String,
    house_path: &Path,
    mut house: HouseFile,
    links: Option<(&Path, Vec<Panorama>)>,
    options: &ImportOptions,
) -> Result<Import, ImportError> {
    let region_count = house.regions.len() as i64;
    let region_of = |r: i64| (0..region_count).contains(&r).then_some(r as usize);
    attach_floor_polygons(&mut house);

    let mut objects = Vec::new();
    let mut skipped_objects = BTreeMap::new();
    let mut unassigned_objects = 0;
    for &(region, category, position, size, yaw) in &house.objects {
        let (Some(region), Some(category)) = (region_of(region), house.categories.get(&category)) else {
            unassigned_objects += 1;
            continue;
        };
        if options.skipped_categories.contains(category) {
            *skipped_objects.entry(category.clone()).or_insert(0) += 1;
            continue;
        }
        objects.push(Object { id: objects.len(), category: category.clone(), position, size, region, yaw });
    }

    let panoramas: HashMap<&str, (i64, Point)> = house.panoramas.iter().map(|(n, r, p)| (n.as_str(), (*r, *p))).collect();
    let nav = match links {
        Some((links_path, links)) => nav_from_links(&links, &panoramas, &region_of).map_err(|(place, problem)| ImportError {
            path: links_path.to_owned(),
            place,
            problem: format!("{problem} (house {})", house_path.display()),
        })?,
        None => NavGraph {
            waypoints: house
                .panoramas
                .iter()
                .filter_map(|(n, r, p)| Some(Waypoint { name: n.clone(), position: *p, region: region_of(*r)? }))
                .collect(),
            ..NavGraph::default()
        },
    };

    let mut scene = Scene {
        name,
        source: format!("mp3d:{}", house_path.file_name().unwrap_or_default().to_string_lossy()),
        regions: house.regions,
        objects,
        nav,
        walls: Vec::new(),
    };
    scene.validate().map_err(|e| ImportError { path: house_path.to_owned(), place: e.place, problem: e.problem })?;
    // The file has no walls: derive them from the floor outlines (see the module doc).
    if scene.walls.is_empty() {
        scene.walls = walls_from_floors(&scene, DERIVED_DOOR_WIDTH);
    }
    Ok(Import { scene, levels: house.levels, panoramas: house.panoramas.len(), skipped_objects, unassigned_objects })
}

/// Each region's floor outline: the vertices of its `F` surface.
fn attach_floor_polygons(house: &mut HouseFile) {
    for (surface, (region, is_floor)) in &house.surfaces {
        let (Ok(region), true) = (usize::try_from(*region), *is_floor) else { continue };
        if let (Some(r), Some(vertices)) = (house.regions.get_mut(region), house.vertices.get(surface))
            && r.floor_polygon.is_none()
            && vertices.len() >= 3
        {
            r.floor_polygon = Some(vertices.clone());
        }
    }
}

/// Waypoints are the included panoramas that lie in a region; edges their `unobstructed` links,
/// visibility their `visible` links.
fn nav_from_links(
    links: &[Panorama],
    panoramas: &HashMap<&str, (i64, Point)>,
    region_of: &dyn Fn(i64) -> Option<usize>,
) -> Result<NavGraph, (String, String)> {
    let mut index_of = vec![None; links.len()];
    let mut waypoints = Vec::new();
    let mut listed = std::collections::HashSet::new();
    for (i, pano) in links.iter().enumerate() {
        if !listed.insert(pano.name.as_str()) {
            return Err((format!("[{i}].image_id"), format!("panorama `{}` is listed twice", pano.name)));
        }
        if !pano.included {
            continue;
        }
        // a connectivity file of another scene names panoramas this house does not have
        let &(region, position) = panoramas.get(pano.name.as_str()).ok_or_else(|| {
            let problem = format!("panorama `{}` has no P line in the house: is this the connectivity file of another scene?", pano.name);
            (format!("[{i}].image_id"), problem)
        })?;
        if let Some(region) = region_of(region) {
            index_of[i] = Some(waypoints.len());
            waypoints.push(Waypoint { name: pano.name.clone(), position, region });
        }
    }
    let pairs = |row: fn(&Panorama) -> &Vec<bool>| {
        let mut out = Vec::new();
        for i in 0..links.len() {
            for j in i + 1..links.len() {
                let linked = row(&links[i])[j] || row(&links[j])[i];
                if let (true, Some(a), Some(b)) = (linked, index_of[i], index_of[j]) {
                    out.push([a, b]);
                }
            }
        }
        out
    };
    Ok(NavGraph { edges: pairs(|p| &p.unobstructed), visible: pairs(|p| &p.visible), waypoints })
}
