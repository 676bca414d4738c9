//! Critical distances of all nodes: the bottleneck (min–max) Dijkstra of §IV.
//!
//! δ*_ν = min over node paths from an escapable node to ν of the largest
//! edge weight on the path (eq. 2). The escapable nodes are the diagonal
//! nodes W_k × W_k of cells in the unbounded free component (both fingers at
//! one point); they start at 0. Nodes never reached keep δ* = ∞: one finger
//! is shut in a bounded component (inside a hole or cavity).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::free_space::FreeSpace;
use crate::graph::{node_cells, node_index, Graph};

/// How the search reached a node: from `from` through `portal`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step {
    pub from: u32,
    pub portal: u32,
}

const NONE: u32 = u32::MAX;

/// δ*_ν for every node, with the search tree of critical paths.
pub struct CriticalDistances {
    delta: Vec<f64>,
    step: Vec<Step>,
}

#[derive(PartialEq)]
struct Entry(f64, u32);

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // Reversed: BinaryHeap is a max-heap, we pop the least distance.
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl CriticalDistances {
    /// Runs the bottleneck search over `graph` from the escapable diagonal
    /// nodes of `space`.
    ///
    /// Guarantees: `delta(ν)` is the least, over node paths from an escapable
    /// node, of the largest edge weight; following [`Self::step`] from ν
    /// reaches an escapable node along such a path.
    pub fn search<const D: usize, F: FreeSpace<D>>(space: &F, graph: &Graph) -> Self {
        let n = graph.node_count();
        assert!(n < NONE as usize, "too many nodes for 32-bit indices");
        let mut delta = vec![f64::INFINITY; n];
        let mut step = vec![
            Step {
                from: NONE,
                portal: NONE
            };
            n
        ];
        let mut heap = BinaryHeap::new();
        for k in 0..graph.cell_count() {
            if space.is_escapable(k) {
                let v = node_index(k, k);
                delta[v] = 0.0;
                heap.push(Entry(0.0, v as u32));
            }
        }
        // Nodes reached at the level being settled go on a stack instead of
        // the heap: with max in place of +, most relaxations do not raise the
        // value, and those nodes are final at once.
        let mut level = Vec::new();
        while let Some(Entry(d, v)) = heap.pop() {
            if d > delta[v as usize] {
                continue; // stale entry
            }
            level.push(v as usize);
            while let Some(v) = level.pop() {
                let (a, b) = node_cells(v);
                // Finger in `moving` crosses portal p, the other stays in `fixed`.
                for (moving, fixed) in [(a, b), (b, a)] {
                    for &p in graph.incident(moving) {
                        let p = p as usize;
                        let next = node_index(graph.portals()[p].other(moving), fixed);
                        let nd = d.max(graph.weight(p, fixed));
                        if nd < delta[next] {
                            delta[next] = nd;
                            step[next] = Step {
                                from: v as u32,
                                portal: p as u32,
                            };
                            if nd == d {
                                level.push(next);
                            } else {
                                heap.push(Entry(nd, next as u32));
                            }
                        }
                    }
                    if a == b {
                        break;
                    }
                }
            }
        }
        CriticalDistances { delta, step }
    }

    /// δ*_ν of a node (∞ when no escapable node is reachable).
    pub fn delta(&self, node: usize) -> f64 {
        self.delta[node]
    }

    /// All δ*, indexed by node.
    pub fn deltas(&self) -> &[f64] {
        &self.delta
    }

    /// The previous node on the critical path to `node` and the portal
    /// crossed, or `None` for an escapable or unreachable node.
    pub fn step(&self, node: usize) -> Option<Step> {
        let s = self.step[node];
        (s.from != NONE).then_some(s)
    }
}
