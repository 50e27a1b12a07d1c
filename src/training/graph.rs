//! The SRG as a graph for the GCN: node indices and the normalised adjacency.

use crate::srg::Srg;
use std::collections::HashMap;

/// A node of the GCN's graph: an index into [`NodeSet`], region classes first. Not a
/// [`RegionClass`](crate::decision::RegionClass) (an estimator's label index) nor a region of a
/// scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct GcnNode(pub usize);

impl GcnNode {
    /// Its row in the adjacency and embedding matrices.
    pub fn index(self) -> usize {
        self.0
    }
}

/// GCN nodes: region classes first, then object classes, each sorted.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeSet {
    pub regions: Vec<String>,
    pub objects: Vec<String>,
    region_index: HashMap<String, usize>,
    object_index: HashMap<String, usize>,
}

impl NodeSet {
    pub fn new(regions: Vec<String>, objects: Vec<String>) -> Self {
        let region_index = regions.iter().enumerate().map(|(i, r)| (r.clone(), i)).collect();
        let object_index = objects.iter().enumerate().map(|(i, o)| (o.clone(), regions.len() + i)).collect();
        NodeSet { regions, objects, region_index, object_index }
    }

    pub fn from_srg(srg: &Srg) -> Self {
        NodeSet::new(srg.region_labels(), srg.object_labels())
    }

    pub fn len(&self) -> usize {
        self.regions.len() + self.objects.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The node of a region class.
    pub fn region(&self, label: &str) -> Option<GcnNode> {
        self.region_index.get(label).copied().map(GcnNode)
    }

    /// The node of an object class.
    pub fn object(&self, label: &str) -> Option<GcnNode> {
        self.object_index.get(label).copied().map(GcnNode)
    }
}

/// The SRG edges heavier than `prune_at` (the paper prunes weights <= 0.5) as a dense,
/// row-major, symmetric n x n matrix of their weights, without self loops.
pub fn pruned_adjacency(srg: &Srg, nodes: &NodeSet, prune_at: f64) -> Vec<f64> {
    let n = nodes.len();
    let mut a = vec![0.0f64; n * n];
    for edge in srg.edges() {
        if edge.weight <= prune_at {
            continue;
        }
        let from = nodes.region(&edge.from);
        let to = match edge.kind {
            crate::srg::EdgeKind::Includes => nodes.object(&edge.to),
            crate::srg::EdgeKind::Adjacent => nodes.region(&edge.to),
        };
        if let (Some(GcnNode(i)), Some(GcnNode(j))) = (from, to) {
            a[i * n + j] = edge.weight;
            a[j * n + i] = edge.weight;
        }
    }
    a
}

/// Kipf & Welling's propagation matrix D^-1/2 (A + I) D^-1/2 over [`pruned_adjacency`], dense
/// and row-major.
pub fn normalized_adjacency(srg: &Srg, nodes: &NodeSet, prune_at: f64) -> Vec<f32> {
    let n = nodes.len();
    let mut a = pruned_adjacency(srg, nodes, prune_at);
    for i in 0..n {
        a[i * n + i] = 1.0;
    }
    let inv_sqrt_degree: Vec<f64> = (0..n).map(|i| a[i * n..(i + 1) * n].iter().sum::<f64>().powf(-0.5)).collect();
    (0..n * n).map(|k| (a[k] * inv_sqrt_degree[k / n] * inv_sqrt_degree[k % n]) as f32).collect()
}
