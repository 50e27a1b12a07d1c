//! Geodesic (walking) distances: shortest paths on the navigation graph, plus the last
//! straight leg from a waypoint to the object.

use super::{Object, Scene, planar_distance};
use petgraph::algo::dijkstra;
use petgraph::graph::{NodeIndex, UnGraph};
use petgraph::visit::EdgeRef;

/// Shortest paths over one scene's navigation graph.
pub struct Geodesics<'a> {
    scene: &'a Scene,
    graph: UnGraph<(), f64>,
    /// Waypoint indices in each region, to end a path in the object's own region.
    waypoints_by_region: Vec<Vec<usize>>,
}

/// Distances and predecessors from one start waypoint.
#[derive(Clone, Debug)]
pub struct ShortestPaths {
    pub start: usize,
    /// Metres to each waypoint; infinite where unreachable.
    pub distance: Vec<f64>,
    predecessor: Vec<Option<usize>>,
}

/// The shortest walk from a start waypoint to an object.
#[derive(Clone, Debug, PartialEq)]
pub struct GeodesicPath {
    pub object: usize,
    /// Metres along the graph plus the final straight leg.
    pub distance: f64,
    /// Waypoints from the start to the one the final leg leaves from, inclusive.
    pub waypoints: Vec<usize>,
}

impl<'a> Geodesics<'a> {
    pub fn new(scene: &'a Scene) -> Self {
        let waypoints = &scene.nav.waypoints;
        let mut graph = UnGraph::with_capacity(waypoints.len(), scene.nav.edges.len());
        for _ in waypoints {
            graph.add_node(());
        }
        for &[a, b] in &scene.nav.edges {
            let length = (waypoints[a].position - waypoints[b].position).norm();
            graph.add_edge(NodeIndex::new(a), NodeIndex::new(b), length);
        }
        let mut waypoints_by_region = vec![Vec::new(); scene.regions.len()];
        for (i, w) in waypoints.iter().enumerate() {
            waypoints_by_region[w.region].push(i);
        }
        Geodesics { scene, graph, waypoints_by_region }
    }

    /// Dijkstra from `start`, with predecessors recovered from the distances.
    pub fn from(&self, start: usize) -> ShortestPaths {
        let n = self.graph.node_count();
        let mut distance = vec![f64::INFINITY; n];
        for (node, d) in dijkstra(&self.graph, NodeIndex::new(start), None, |e| *e.weight()) {
            distance[node.index()] = d;
        }
        // A predecessor is a neighbour whose distance plus the edge gives exactly this distance
        // (the same sum Dijkstra computed); the lowest index wins, so paths are deterministic.
        let predecessor = (0..n)
            .map(|v| {
                if v == start || !distance[v].is_finite() {
                    return None;
                }
                self.graph
                    .edges(NodeIndex::new(v))
                    .map(|e| {
                        let u = if e.source().index() == v { e.target().index() } else { e.source().index() };
                        (u, distance[u] + *e.weight())
                    })
                    .filter(|&(_, d)| d == distance[v])
                    .map(|(u, _)| u)
                    .min()
            })
            .collect();
        ShortestPaths { start, distance, predecessor }
    }

    /// The shortest walk to `object`: through any waypoint of its region (any waypoint at all
    /// when its region has none), then straight to it. `None` when it cannot be reached.
    pub fn path_to_object(&self, paths: &ShortestPaths, object: &Object) -> Option<GeodesicPath> {
        let region_waypoints = &self.waypoints_by_region[object.region];
        let all: Vec<usize>;
        let candidates = if region_waypoints.is_empty() {
            all = (0..paths.distance.len()).collect();
            &all
        } else {
            region_waypoints
        };
        let waypoints = &self.scene.nav.waypoints;
        let (last, distance) = candidates
            .iter()
            .map(|&w| (w, paths.distance[w] + planar_distance(&waypoints[w].position, &object.position)))
            .filter(|(_, d)| d.is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        Some(GeodesicPath { object: object.id, distance, waypoints: paths.walk_to(last) })
    }

    /// The shortest walk to the nearest instance of `category`; ties go to the lowest object id.
    pub fn path_to_nearest(&self, paths: &ShortestPaths, category: &str) -> Option<GeodesicPath> {
        self.scene
            .instances_of(category)
            .filter_map(|o| self.path_to_object(paths, o))
            .min_by(|a, b| a.distance.total_cmp(&b.distance).then(a.object.cmp(&b.object)))
    }
}

impl ShortestPaths {
    /// The waypoint before `v` on a shortest walk from the start (`None` at the start or when
    /// unreachable). From a tree rooted at a destination, it is the next hop towards it.
    pub fn predecessor(&self, v: usize) -> Option<usize> {
        self.predecessor[v]
    }

    /// Waypoints from the start to `end`, inclusive; just `[end]` if unreachable.
    pub fn walk_to(&self, end: usize) -> Vec<usize> {
        let mut walk = vec![end];
        let mut at = end;
        while let Some(previous) = self.predecessor[at] {
            walk.push(previous);
            at = previous;
        }
        walk.reverse();
        walk
    }
}
