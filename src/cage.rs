//! Cage sets, placement queries and escape paths (paper §IV, end).
//!
//! A *cage set* is a connected set of placements sharing one critical
//! distance δ* and separated by less than it. On the graph it is a group of
//! nodes with equal δ*_ν joined by edges lighter than δ*: the placements of
//! each node with separation below δ* form a convex set, and an edge lighter
//! than δ* holds a placement of both nodes below δ*. A node whose fingers
//! can never come closer than δ*_ν holds no caged placement and belongs to no
//! cage set. Placements are taken up to swapping the fingers.
//!
//! Separations within [`FreeSpace::tolerance`] of a critical distance are
//! ties: such placements are reported free, and a set whose tightest
//! placement is that close to its critical distance (empty but for
//! rounding) is not reported.

use rayon::prelude::*;

use crate::critical::CriticalDistances;
use crate::free_space::FreeSpace;
use crate::geometry::{distance, Closest, Point};
use crate::graph::{node_cells, node_index, Graph};

/// Which finger.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Finger {
    A,
    B,
}

impl std::fmt::Display for Finger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Finger::A => "a",
            Finger::B => "b",
        })
    }
}

/// A finger placement x = (a, b).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement<const D: usize> {
    pub a: Point<D>,
    pub b: Point<D>,
}

impl<const D: usize> Placement<D> {
    /// The separation [x] = ‖a − b‖.
    pub fn separation(&self) -> f64 {
        distance(self.a, self.b)
    }
}

/// One squeezing cage set.
#[derive(Clone, Debug)]
pub struct CageSet<const D: usize> {
    pub id: usize,
    /// δ* shared by every placement of the set; ∞ when a finger is shut in a
    /// bounded free component.
    pub critical_distance: f64,
    /// The set's nodes as cell pairs `(i, j)`, `i <= j`, ascending.
    pub nodes: Vec<(usize, usize)>,
    /// The placement of least separation in the closure of the set: the
    /// squeezing grasp the set closes on.
    pub tightest: Placement<D>,
}

/// Why a placement cannot be answered.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlacementError {
    #[error("finger {finger} at {point:?} is inside the object")]
    InsideObject { finger: Finger, point: Vec<f64> },
    #[error("finger {finger} has a non-finite coordinate {point:?}")]
    NonFinite { finger: Finger, point: Vec<f64> },
}

/// The answer to a placement query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Answer {
    pub separation: f64,
    /// δ*(x) = max([x], δ*_ν).
    pub critical_distance: f64,
    /// δ*_ν of the node holding x: x is caged exactly when its separation is
    /// below this.
    pub node_critical_distance: f64,
    /// [x] < δ*_ν (by more than the tie tolerance): no motion keeping the
    /// separation at most [x] frees the object.
    pub caged: bool,
    /// The cage set holding x, when caged.
    pub cage_set: Option<usize>,
}

/// A witness motion from a placement to an escapable one.
#[derive(Clone, Debug)]
pub struct EscapePath<const D: usize> {
    /// Waypoints; the motion is the straight line between consecutive ones,
    /// each segment inside one node, so collision-free (Prop. 1). The first
    /// is the queried placement, the last has both fingers at one point.
    pub waypoints: Vec<Placement<D>>,
    /// The largest separation along the motion; equals the critical distance.
    pub max_separation: f64,
}

/// Why no escape path exists.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PathError {
    #[error(transparent)]
    Placement(#[from] PlacementError),
    #[error(
        "no escape: a finger is shut in a bounded free region, the critical distance is infinite"
    )]
    ShutIn,
}

/// The solved problem: every node's δ*, the cage sets, and the point
/// location that answers queries.
pub struct CageMap<const D: usize, F: FreeSpace<D>> {
    space: F,
    graph: Graph,
    critical: CriticalDistances,
    cage_sets: Vec<CageSet<D>>,
    /// Cage set of each node, `NO_SET` when it holds no caged placement.
    set_of: Vec<u32>,
}

const NO_SET: u32 = u32::MAX;

impl<const D: usize, F: FreeSpace<D>> CageMap<D, F> {
    /// Groups the searched nodes into cage sets.
    pub fn new(space: F, graph: Graph, critical: CriticalDistances) -> Self {
        let n = graph.node_count();
        let delta = |v: usize| critical.delta(v);
        let roots: Vec<u32> = (0..n).map(|v| critical.group(v) as u32).collect();
        let mut size = vec![0u32; n];
        for (v, &r) in roots.iter().enumerate() {
            if delta(v) > 0.0 {
                size[r as usize] += 1;
            }
        }
        // Least separation of each candidate node: exact where the node
        // joins others (for the tightest placement) or might hold a caged
        // placement; NaN where the node cannot.
        let tie = space.tolerance();
        let least: Vec<f64> = (0..n)
            .into_par_iter()
            .map(|v| {
                let d = delta(v);
                if d <= 0.0 {
                    return f64::NAN;
                }
                let (i, j) = node_cells(v);
                if size[roots[v] as usize] > 1 {
                    return space.cell_to_cell(i, j).distance;
                }
                // Alone: every edge of the node weighs at least d, so every
                // portal is at least d from the other cell, and only the
                // cells' walls can come closer.
                if space.cell_gap_lower_bound(i, j) >= d - tie
                    || space.wall_to_wall(i, j) >= d - tie
                {
                    f64::NAN
                } else {
                    space.cell_to_cell(i, j).distance
                }
            })
            .collect();
        // Group, keeping each group's tightest node.
        let mut group_of_root = vec![NO_SET; n];
        let mut groups: Vec<(usize, Vec<usize>, f64, usize)> = Vec::new(); // root, nodes, least, argmin
        for v in 0..n {
            if least[v].is_nan() {
                continue;
            }
            let r = roots[v] as usize;
            if group_of_root[r] == NO_SET {
                group_of_root[r] = groups.len() as u32;
                groups.push((r, Vec::new(), f64::INFINITY, v));
            }
            let g = &mut groups[group_of_root[r] as usize];
            g.1.push(v);
            if least[v] < g.2 {
                g.2 = least[v];
                g.3 = v;
            }
        }
        groups.retain(|g| g.2 < delta(g.0) - tie);
        // Deterministic order: strongest cage first, then by first node.
        groups.sort_by(|x, y| delta(y.0).total_cmp(&delta(x.0)).then(x.1[0].cmp(&y.1[0])));
        let mut set_of = vec![NO_SET; n];
        let cage_sets = groups
            .into_iter()
            .enumerate()
            .map(|(id, (root, nodes, _, arg))| {
                for &v in &nodes {
                    set_of[v] = id as u32;
                }
                let (i, j) = node_cells(arg);
                let c: Closest<D> = space.cell_to_cell(i, j);
                CageSet {
                    id,
                    critical_distance: delta(root),
                    nodes: nodes.into_iter().map(node_cells).collect(),
                    tightest: Placement {
                        a: c.on_first,
                        b: c.on_second,
                    },
                }
            })
            .collect();
        CageMap {
            space,
            graph,
            critical,
            cage_sets,
            set_of,
        }
    }

    /// The decomposed free space.
    pub fn space(&self) -> &F {
        &self.space
    }

    /// The graph over cell pairs.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// δ* of every node.
    pub fn critical(&self) -> &CriticalDistances {
        &self.critical
    }

    /// Every squeezing cage set.
    pub fn cage_sets(&self) -> &[CageSet<D>] {
        &self.cage_sets
    }

    /// The cells holding the two fingers, after projecting points outside
    /// the box onto it (which changes no answer: NOTES 1).
    fn locate(&self, x: &Placement<D>) -> Result<(Placement<D>, usize, usize), PlacementError> {
        let mut cells = [0; 2];
        let mut pts = [x.a, x.b];
        for (k, finger) in [Finger::A, Finger::B].into_iter().enumerate() {
            let p = pts[k];
            if !crate::geometry::is_finite(p) {
                return Err(PlacementError::NonFinite {
                    finger,
                    point: p.to_vec(),
                });
            }
            pts[k] = self.space.bounds().clamp(p);
            cells[k] = self
                .space
                .locate(pts[k])
                .ok_or(PlacementError::InsideObject {
                    finger,
                    point: p.to_vec(),
                })?;
        }
        Ok((
            Placement {
                a: pts[0],
                b: pts[1],
            },
            cells[0],
            cells[1],
        ))
    }

    /// Critical distance and cage membership of a placement, in time
    /// logarithmic in the cell count (point location plus a table look-up).
    pub fn query(&self, x: &Placement<D>) -> Result<Answer, PlacementError> {
        let (_, i, j) = self.locate(x)?;
        let node = node_index(i, j);
        let separation = x.separation();
        let d = self.critical.delta(node);
        let caged = separation < d - self.space.tolerance();
        let set = self.set_of[node];
        Ok(Answer {
            separation,
            critical_distance: separation.max(d),
            node_critical_distance: d,
            caged,
            cage_set: (caged && set != NO_SET).then_some(set as usize),
        })
    }

    /// The escape path of a placement: straight moves through the nodes of
    /// its critical path, crossing each edge at its least separation.
    pub fn escape_path(&self, x: &Placement<D>) -> Result<EscapePath<D>, PathError> {
        let (inside, mut ca, mut cb) = self.locate(x)?;
        let mut node = node_index(ca, cb);
        if self.critical.delta(node).is_infinite() {
            return Err(PathError::ShutIn);
        }
        let mut waypoints = vec![*x];
        if inside != *x {
            waypoints.push(inside);
        }
        let mut cur = inside;
        while cur.a != cur.b {
            let Some(step) = self.critical.step(node) else {
                break;
            };
            let portal = self.graph.portals()[step.portal as usize];
            let from = step.from as usize;
            let a_moves = portal.cells.contains(&ca) && node_index(portal.other(ca), cb) == from;
            if a_moves {
                let c = self.space.portal_to_cell(step.portal as usize, cb);
                cur = Placement {
                    a: c.on_first,
                    b: c.on_second,
                };
                ca = portal.other(ca);
            } else {
                let c = self.space.portal_to_cell(step.portal as usize, ca);
                cur = Placement {
                    a: c.on_second,
                    b: c.on_first,
                };
                cb = portal.other(cb);
            }
            waypoints.push(cur);
            node = from;
        }
        if cur.a != cur.b {
            waypoints.push(Placement { a: cur.a, b: cur.a });
        }
        let max_separation = waypoints
            .iter()
            .map(Placement::separation)
            .fold(0.0, f64::max);
        Ok(EscapePath {
            waypoints,
            max_separation,
        })
    }
}
