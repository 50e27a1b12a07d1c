//! Scenes: labelled regions, objects inside them, and the navigation graph that joins them.
//!
//! A [`Scene`] is the one description of a world that every other part of srgnav reads:
//! training learns the SRG from it, the evaluator simulates in it, and the mock world is
//! exported from it. Region and object ids are their indices, so references are cheap and
//! checked once, when a scene is loaded or built ([`Scene::validate`]).

mod derived_walls;
mod footprint;
mod format;
pub mod generator;
mod geodesic;
pub mod hm3dsem;
pub mod mp3d;
mod visibility;

pub use derived_walls::{DERIVED_DOOR_WIDTH, walls_from_floors};
pub use footprint::Footprint;
pub use format::{SCENE_FORMAT, SCENE_FORMAT_VERSION, SceneLoadError, load_scenes};
pub use generator::{HousePriors, LayoutKind, RealContents, generate_corpus, generate_house, generate_house_with_contents};
pub use geodesic::{GeodesicPath, Geodesics, ShortestPaths};
pub use visibility::{WallMap, objects_in_sight, objects_in_sight_among, objects_in_sight_from};

use nalgebra::Point3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// A point in the scene's frame, metres, z up.
pub type Point = Point3<f64>;

/// An axis-aligned box.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    pub min: Point,
    pub max: Point,
}

impl Aabb {
    /// Whether `p` lies inside the box in the horizontal plane.
    pub fn contains_xy(&self, p: &Point) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }
}

/// A room or other labelled area.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// Index of this region in [`Scene::regions`].
    pub id: usize,
    /// Region class, e.g. `bedroom` (see `docs/scene-format.md` for the label set).
    pub label: String,
    /// Floor level index, 0 for the lowest.
    pub level: usize,
    pub center: Point,
    pub bbox: Aabb,
    /// Floor outline `[x, y]` in order, where the source knows it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor_polygon: Option<Vec<[f64; 2]>>,
}

impl Region {
    /// The floor outline, or the box's where the source has no outline of at least three
    /// vertices.
    pub fn footprint(&self) -> Vec<[f64; 2]> {
        match &self.floor_polygon {
            Some(p) if p.len() >= 3 => p.clone(),
            _ => {
                let (a, b) = (&self.bbox.min, &self.bbox.max);
                vec![[a.x, a.y], [b.x, a.y], [b.x, b.y], [a.x, b.y]]
            }
        }
    }
}

/// Whether `p` lies inside `polygon` (even-odd rule; a point on an edge may go either way).
pub fn point_in_polygon(polygon: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    let mut j = polygon.len().saturating_sub(1);
    for i in 0..polygon.len() {
        let (a, b) = (polygon[i], polygon[j]);
        if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0] {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// One object instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Object {
    /// Index of this object in [`Scene::objects`].
    pub id: usize,
    /// Object class, an mpcat40 name such as `chair`.
    pub category: String,
    pub position: Point,
    /// Extent along the object's own axes (x and y turned by `yaw`, then z), metres.
    pub size: [f64; 3],
    /// Id of the region that contains it.
    pub region: usize,
    /// Heading of the object's x axis, radians counter-clockwise from the scene's +x (0 for
    /// an axis-aligned box, as generated houses and files before oriented boxes have).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub yaw: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// A place the robot can stand.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Waypoint {
    /// Name from the source (a panorama id for Matterport3D), unique in the scene.
    pub name: String,
    pub position: Point,
    /// Id of the region it lies in.
    pub region: usize,
}

/// Waypoints and the straight, traversable edges between them (undirected).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NavGraph {
    pub waypoints: Vec<Waypoint>,
    /// Pairs of waypoint indices.
    pub edges: Vec<[usize; 2]>,
    /// Pairs of waypoint indices with a clear line of sight, where the source says so
    /// (Matterport3D's `visible` links). Empty when line of sight comes from walls.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub visible: Vec<[usize; 2]>,
}

/// A wall segment `[x, y]` to `[x, y]`; doors are gaps between segments.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    pub from: [f64; 2],
    pub to: [f64; 2],
}

/// A labelled scene: regions, objects, navigation graph and, for generated houses, walls.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    pub name: String,
    /// Where the scene came from (`mp3d:<file>`, `generated:seed=<n>`), for provenance.
    pub source: String,
    pub regions: Vec<Region>,
    pub objects: Vec<Object>,
    pub nav: NavGraph,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub walls: Vec<Wall>,
}

/// A broken reference or impossible value inside a scene.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{place}: {problem}")]
pub struct SceneError {
    /// Where in the scene, e.g. `objects[3].region`.
    pub place: String,
    pub problem: String,
}

impl Scene {
    /// Checks every id, reference and coordinate, so later code can index without checks.
    pub fn validate(&self) -> Result<(), SceneError> {
        let fail = |place: String, problem: String| Err(SceneError { place, problem });
        for (i, region) in self.regions.iter().enumerate() {
            if region.id != i {
                return fail(format!("regions[{i}].id"), format!("is {} but must equal its index {i}", region.id));
            }
            if region.label.trim().is_empty() {
                return fail(format!("regions[{i}].label"), "is empty".into());
            }
            if !finite(&region.center) || !finite(&region.bbox.min) || !finite(&region.bbox.max) {
                return fail(format!("regions[{i}]"), "has a non-finite coordinate".into());
            }
        }
        let region_ref = |r: usize| r < self.regions.len();
        for (i, object) in self.objects.iter().enumerate() {
            if object.id != i {
                return fail(format!("objects[{i}].id"), format!("is {} but must equal its index {i}", object.id));
            }
            if object.category.trim().is_empty() {
                return fail(format!("objects[{i}].category"), "is empty".into());
            }
            if !region_ref(object.region) {
                return fail(
                    format!("objects[{i}].region"),
                    format!("names region {} but the scene has {}", object.region, self.regions.len()),
                );
            }
            if !finite(&object.position) || object.size.iter().any(|s| !s.is_finite()) || !object.yaw.is_finite() {
                return fail(format!("objects[{i}]"), "has a non-finite coordinate".into());
            }
        }
        let mut names = BTreeSet::new();
        for (i, waypoint) in self.nav.waypoints.iter().enumerate() {
            if !region_ref(waypoint.region) {
                return fail(
                    format!("nav.waypoints[{i}].region"),
                    format!("names region {} but the scene has {}", waypoint.region, self.regions.len()),
                );
            }
            if !finite(&waypoint.position) {
                return fail(format!("nav.waypoints[{i}].position"), "is not finite".into());
            }
            if !names.insert(waypoint.name.as_str()) {
                return fail(format!("nav.waypoints[{i}].name"), format!("`{}` is used twice", waypoint.name));
            }
        }
        let n = self.nav.waypoints.len();
        for (list, pairs) in [("edges", &self.nav.edges), ("visible", &self.nav.visible)] {
            for (i, [a, b]) in pairs.iter().enumerate() {
                if *a >= n || *b >= n {
                    return fail(format!("nav.{list}[{i}]"), format!("names waypoint {} but the graph has {n}", a.max(b)));
                }
                if a == b {
                    return fail(format!("nav.{list}[{i}]"), "joins a waypoint to itself".into());
                }
            }
        }
        for (i, wall) in self.walls.iter().enumerate() {
            if wall.from.iter().chain(&wall.to).any(|c| !c.is_finite()) {
                return fail(format!("walls[{i}]"), "has a non-finite coordinate".into());
            }
        }
        Ok(())
    }

    /// Sorted, distinct region labels.
    pub fn region_labels(&self) -> BTreeSet<&str> {
        self.regions.iter().map(|r| r.label.as_str()).collect()
    }

    /// Sorted, distinct object categories.
    pub fn object_categories(&self) -> BTreeSet<&str> {
        self.objects.iter().map(|o| o.category.as_str()).collect()
    }

    /// Pairs of region ids `(a, b)`, `a < b`, joined by a navigation edge that crosses from one
    /// to the other: the scene's region adjacency.
    pub fn region_adjacency(&self) -> BTreeSet<(usize, usize)> {
        self.nav
            .edges
            .iter()
            .filter_map(|&[a, b]| {
                let (ra, rb) = (self.nav.waypoints[a].region, self.nav.waypoints[b].region);
                (ra != rb).then(|| (ra.min(rb), ra.max(rb)))
            })
            .collect()
    }

    /// Ids of the objects of one category.
    pub fn instances_of<'a>(&'a self, category: &'a str) -> impl Iterator<Item = &'a Object> + 'a {
        self.objects.iter().filter(move |o| o.category == category)
    }

    /// The objects in the robot's way ([`Object::obstructs`]), each judged against the floor
    /// of its region (the lowest point of the region's box; 0 when the region is unknown).
    pub fn obstacles(&self) -> impl Iterator<Item = &Object> + '_ {
        self.objects.iter().filter(move |o| {
            let floor = self.regions.iter().find(|r| r.id == o.region).map_or(0.0, |r| r.bbox.min.z);
            o.obstructs(floor)
        })
    }
}

fn finite(p: &Point) -> bool {
    p.iter().all(|c| c.is_finite())
}

/// Horizontal (x, y) distance, the one that matters for reaching things on a floor.
pub fn planar_distance(a: &Point, b: &Point) -> f64 {
    (a.x - b.x).hypot(a.y - b.y)
}

/// [`planar_distance`] for plain `[x, y, z]` arrays, as detections and goals carry them.
pub fn planar_xy(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Straight-line (3D) distance between `[x, y, z]` arrays.
pub fn distance_xyz(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}
