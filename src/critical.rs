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

#[derive(Clone, Copy)]
struct NodeState {
    delta: f64,
    step: Step,
}

/// δ*_ν for every node, the search tree of critical paths, and the grouping
/// of nodes into candidate cage sets.
pub struct CriticalDistances {
    state: Vec<NodeState>,
    /// Representative of each node's group: nodes with a common δ* > 0
    /// joined by edges lighter than it.
    group: Vec<u32>,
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

fn find(parent: &mut [u32], mut x: usize) -> usize {
    while parent[x] as usize != x {
        let up = parent[parent[x] as usize];
        parent[x] = up;
        x = up as usize;
    }
    x
}

impl CriticalDistances {
    /// Runs the bottleneck search over `graph` from the escapable diagonal
    /// nodes of `space`.
    ///
    /// Guarantees: `delta(ν)` is the least, over node paths from an escapable
    /// node, of the largest edge weight; following [`Self::step`] from ν
    /// reaches an escapable node along such a path; `group(ν) == group(μ)`
    /// exactly when ν and μ share a δ* > 0 and are joined by a path of edges
    /// lighter than it.
    pub fn search<const D: usize, F: FreeSpace<D>>(space: &F, graph: &Graph) -> Self {
        let n = graph.node_count();
        assert!(n < NONE as usize, "too many nodes for 32-bit indices");
        let unreached = NodeState {
            delta: f64::INFINITY,
            step: Step {
                from: NONE,
                portal: NONE,
            },
        };
        let mut state = vec![unreached; n];
        let mut group: Vec<u32> = (0..n as u32).collect();
        let mut heap = BinaryHeap::new();
        for k in 0..graph.cell_count() {
            if space.is_escapable(k) {
                let v = node_index(k, k);
                state[v].delta = 0.0;
                heap.push(Entry(0.0, v as u32));
            }
        }
        // Nodes reached at the level being settled go on a stack instead of
        // the heap: with max in place of +, most relaxations do not raise the
        // value, and those nodes are final at once. An edge lighter than the
        // level joins its two nodes' groups: both end at that level (a node
        // below it would have lowered this one through the same edge).
        let mut level = Vec::new();
        let mut relax = |v: usize,
                         d: f64,
                         level: &mut Vec<usize>,
                         heap: &mut BinaryHeap<Entry>,
                         state: &mut [NodeState]| {
            let (a, b) = node_cells(v);
            for (moving, fixed) in [(a, b), (b, a)] {
                for (slot, &w) in graph
                    .slots(moving)
                    .iter()
                    .zip(graph.weights_against(moving, fixed))
                {
                    let next = node_index(slot.other as usize, fixed);
                    let nd = d.max(w);
                    if nd < state[next].delta {
                        state[next] = NodeState {
                            delta: nd,
                            step: Step {
                                from: v as u32,
                                portal: slot.portal,
                            },
                        };
                        if nd == d {
                            level.push(next);
                        } else {
                            heap.push(Entry(nd, next as u32));
                        }
                    }
                    if w < d {
                        let (ra, rb) = (find(&mut group, v), find(&mut group, next));
                        if ra != rb {
                            group[ra.max(rb)] = ra.min(rb) as u32;
                        }
                    }
                }
                if a == b {
                    break;
                }
            }
        };
        while let Some(Entry(d, v)) = heap.pop() {
            if d > state[v as usize].delta {
                continue; // stale entry
            }
            level.push(v as usize);
            while let Some(v) = level.pop() {
                relax(v, d, &mut level, &mut heap, &mut state);
            }
        }
        // Unreached nodes: one group per connected piece.
        for v in 0..n {
            if state[v].delta.is_infinite() {
                relax(v, f64::INFINITY, &mut level, &mut heap, &mut state);
            }
        }
        for v in 0..n {
            let r = find(&mut group, v);
            group[v] = r as u32;
        }
        CriticalDistances { state, group }
    }

    /// δ*_ν of a node (∞ when no escapable node is reachable).
    pub fn delta(&self, node: usize) -> f64 {
        self.state[node].delta
    }

    /// The group representative of a node (meaningful where δ* > 0).
    pub fn group(&self, node: usize) -> usize {
        self.group[node] as usize
    }

    /// The previous node on the critical path to `node` and the portal
    /// crossed, or `None` for an escapable or unreachable node.
    pub fn step(&self, node: usize) -> Option<Step> {
        let s = self.state[node].step;
        (s.from != NONE).then_some(s)
    }
}
