//! Cage sets, placement queries and escape paths (paper §IV, end).
//!
//! A *cage set* is a connected set of placements sharing one critical
//! distance δ* and separated by less than it. On the graph it is a group of
//! nodes with equal δ*_ν joined by edges lighter than δ*: the placements of
//! each node with separation below δ* form a convex set, and an edge lighter
//! than δ* holds a placement of both nodes below δ*. A node whose fingers
//! can never come closer than δ*_ν holds no caged placement and belongs to no
//! cage set. Placements are taken up to swapping the fingers. A set's
//! *depth*, δ* minus the separation of its tightest placement, is how far
//! the fingers may open from that grasp before the cage breaks.
//!
//! Separations within [`FreeSpace::tolerance`] of a critical distance are
//! ties: such placements are reported free, and a set whose tightest
//! placement is that close to its critical distance (empty but for
//! rounding) is not reported.

use rayon::prelude::*;

use crate::critical::{CriticalDistances, Groups, NodeState, NO_SET};
use crate::free_space::{Cells, FreeSpace};
use crate::geometry::{distance, Closest, Point};
use crate::graph::{node_cells, node_count, node_index, Graph};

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
    /// The separation \[x\] = ‖a − b‖.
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

impl<const D: usize> CageSet<D> {
    /// The set's depth: δ* minus the separation of its tightest placement,
    /// how far the fingers may open from the grasp the set closes on before
    /// the cage breaks. ∞ when δ* is. Every reported set has
    /// tolerance < depth ≤ δ* (a set shallower than the tie tolerance is
    /// empty but for rounding and is not reported), and no placement of the
    /// set is farther below δ* than this.
    pub fn depth(&self) -> f64 {
        if self.critical_distance.is_finite() {
            self.critical_distance - self.tightest.separation()
        } else {
            f64::INFINITY
        }
    }
}

/// A set a listing orders and filters: its id (strongest first) and its
/// depth. Cage sets and stretching sets are both.
pub trait Ranked {
    fn id(&self) -> usize;
    /// How far the fingers may move from the set's best grasp before the
    /// cage breaks; ∞ for a finger shut in.
    fn depth(&self) -> f64;
}

impl<const D: usize> Ranked for CageSet<D> {
    fn id(&self) -> usize {
        self.id
    }

    fn depth(&self) -> f64 {
        CageSet::depth(self)
    }
}

/// An order of cage sets (and of stretching sets).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CageOrder {
    /// Strongest first: larger δ* (∞ first), the order of the ids.
    #[default]
    CriticalDistance,
    /// Deepest first (∞ first), ties by id.
    Depth,
}

impl CageOrder {
    /// The order's name in reports: `critical_distance` or `depth`.
    pub fn name(self) -> &'static str {
        match self {
            CageOrder::CriticalDistance => "critical_distance",
            CageOrder::Depth => "depth",
        }
    }

    /// `sets` in this order.
    pub fn sorted<T: Ranked>(self, sets: &[T]) -> Vec<&T> {
        let mut out: Vec<&T> = sets.iter().collect();
        match self {
            CageOrder::CriticalDistance => out.sort_by_key(|c| c.id()),
            CageOrder::Depth => {
                out.sort_by(|x, y| y.depth().total_cmp(&x.depth()).then(x.id().cmp(&y.id())))
            }
        }
        out
    }
}

/// Why a placement cannot be answered.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlacementError {
    #[error("finger {finger} at {point:?} is inside the object (or, for round fingers, within a finger radius of it)")]
    InsideObject { finger: Finger, point: Vec<f64> },
    #[error("finger {finger} has a non-finite coordinate {point:?}")]
    NonFinite { finger: Finger, point: Vec<f64> },
    #[error(
        "finger {finger} at {point:?} lies beyond ±1e100, too far out for the geometry's products"
    )]
    TooFar { finger: Finger, point: Vec<f64> },
}

impl PlacementError {
    /// Refuses a finger with a coordinate that is not finite or lies
    /// beyond ±[`crate::geometry::MAX_COORDINATE`].
    pub(crate) fn check<const D: usize>(finger: Finger, p: Point<D>) -> Result<(), Self> {
        if !crate::geometry::is_finite(p) {
            Err(PlacementError::NonFinite {
                finger,
                point: p.to_vec(),
            })
        } else if p.iter().any(|c| c.abs() > crate::geometry::MAX_COORDINATE) {
            Err(PlacementError::TooFar {
                finger,
                point: p.to_vec(),
            })
        } else {
            Ok(())
        }
    }
}

/// The answer to a placement query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Answer {
    pub separation: f64,
    /// δ*(x) = max(\[x\], δ*_ν).
    pub critical_distance: f64,
    /// δ*_ν of the node holding x: x is caged exactly when its separation is
    /// below this.
    pub node_critical_distance: f64,
    /// \[x\] < δ*_ν (by more than the tie tolerance): no motion keeping the
    /// separation at most \[x\] frees the object.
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
    /// The placement is caged at any separation: the named fingers are in
    /// bounded free regions (holes, sealed cavities) they can never leave.
    #[error("no escape path: {} in a bounded free region (a hole or sealed cavity), so the critical distance is infinite", shut_in(.fingers))]
    ShutIn { fingers: Vec<Finger> },
}

/// "finger a is shut", or "both fingers are shut".
pub(crate) fn shut_in(fingers: &[Finger]) -> String {
    match fingers {
        [f] => format!("finger {f} is shut"),
        _ => "both fingers are shut".into(),
    }
}

/// The solved problem: every node's δ*, the cage sets, and the point
/// location that answers queries.
pub struct CageMap<const D: usize, F: FreeSpace<D>> {
    space: F,
    graph: Graph,
    /// δ* and cage set of every node (one entry each).
    critical: CriticalDistances,
    cage_sets: Vec<CageSet<D>>,
}

/// A group that may hold caged placements: where its least separation is.
struct Tightest<const D: usize> {
    /// The group's representative (least node).
    root: usize,
    /// The group's δ*.
    delta: f64,
    /// The closest pair of the first node reaching it.
    closest: Closest<D>,
}

impl<const D: usize, F: FreeSpace<D>> CageMap<D, F> {
    /// Builds the cage sets from the groups of a fresh search.
    ///
    /// Guarantees: each group of [`CriticalDistances::search`] with δ* > 0
    /// whose least separation (the least cell-to-cell distance of its
    /// nodes) is below δ* by more than [`FreeSpace::tolerance`] is one cage
    /// set, holding every node of the group; its tightest placement is the
    /// closest pair of the first node reaching that least separation. Sets
    /// are ordered strongest first (larger δ*; ∞ first), then by first
    /// node.
    ///
    /// Only some nodes need an exact distance: a placement lighter than the
    /// group's lightest internal edge cannot lie on a portal (every edge at
    /// a group node lighter than δ* is internal), so apart from that edge's
    /// two nodes only nodes whose walls come closer count (tested exactly
    /// where the search's lower bounds on wall distances allow it).
    ///
    /// # Panics
    /// When `critical` is not fresh from [`CriticalDistances::search`] (its
    /// groups were taken).
    pub fn new(space: F, graph: Graph, mut critical: CriticalDistances) -> Self {
        let Groups {
            root,
            lightest,
            wall_gaps,
        } = critical
            .take_groups()
            .expect("the groups of a fresh search");
        let m = graph.cell_count();
        let tie = space.tolerance();
        let edges = graph.edges();
        // Up to this, a separation of a node's group can only come from
        // walls or the group's lightest edge.
        let walls: Vec<(u32, u32)> = (0..m)
            .into_par_iter()
            .flat_map_iter(|hi| {
                let (space, root, critical, gaps) = (&space, &root, &critical, &wall_gaps);
                (0..=hi).filter_map(move |lo| {
                    let v = node_index(lo, hi);
                    let entry = critical.node(v);
                    let d = entry.delta();
                    if d <= 0.0 {
                        return None;
                    }
                    let below = (d - tie).min(entry.lightest_bound() as f64);
                    let gap = gaps.get(v).map_or(f64::NEG_INFINITY, |&g| g as f64);
                    (gap <= below
                        && space.cell_gap_lower_bound(lo, hi) <= below
                        && space.walls_within(lo, hi, below))
                    .then_some((root[v], v as u32))
                })
            })
            .collect();
        drop(wall_gaps);
        // Candidates per group: the lightest edge's two nodes and the nodes
        // with close walls, in order of group then node.
        let mut candidates: Vec<(u32, u32)> = (0..root.len())
            .filter(|&v| root[v] as usize == v && critical.delta(v) > 0.0)
            .filter_map(|r| {
                let l = lightest[r];
                (l != u32::MAX).then(|| {
                    graph
                        .endpoints(&edges[l as usize])
                        .map(|v| (r as u32, v as u32))
                })
            })
            .flatten()
            .chain(walls)
            .collect();
        candidates.par_sort_unstable();
        candidates.dedup();
        let starts: Vec<usize> = (0..candidates.len())
            .filter(|&i| i == 0 || candidates[i - 1].0 != candidates[i].0)
            .collect();
        let mut groups: Vec<Tightest<D>> = starts
            .par_iter()
            .enumerate()
            .filter_map(|(g, &start)| {
                let end = starts.get(g + 1).copied().unwrap_or(candidates.len());
                let r = candidates[start].0 as usize;
                let delta = critical.delta(r);
                // Nearest boxes first; a node whose boxes are farther apart
                // than the least so far (or than δ*) by more than the
                // tolerance, which is far above the rounding of either
                // distance, can neither improve on it nor matter.
                let mut by_bound: Vec<(f64, usize)> = candidates[start..end]
                    .iter()
                    .map(|&(_, v)| {
                        let (i, j) = node_cells(v as usize);
                        (space.cell_gap_lower_bound(i, j), v as usize)
                    })
                    .collect();
                by_bound.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
                let mut best: Option<(f64, usize)> = None;
                for (bound, v) in by_bound {
                    let reach = best.map_or(delta - tie, |b| b.0);
                    if bound > reach + tie {
                        break;
                    }
                    let (i, j) = node_cells(v);
                    let d = space.cell_distance(i, j);
                    if best.is_none_or(|b| (d, v) < b) {
                        best = Some((d, v));
                    }
                }
                best.filter(|b| b.0 < delta - tie).map(|(_, v)| {
                    let (i, j) = node_cells(v);
                    Tightest {
                        root: r,
                        delta,
                        closest: space.cell_to_cell(i, j),
                    }
                })
            })
            .collect();
        drop(candidates);
        // Deterministic order: strongest cage first, then by first node.
        groups.sort_by(|x, y| y.delta.total_cmp(&x.delta).then(x.root.cmp(&y.root)));
        // A set id per root, then every node labelled.
        let mut set_of_root = vec![NO_SET; root.len()];
        for (id, g) in groups.iter().enumerate() {
            set_of_root[g.root] = id as u32;
        }
        let members = label(critical.nodes_mut(), &root, &set_of_root, m, groups.len());
        drop(root);
        drop(lightest);
        let cage_sets = groups
            .into_iter()
            .zip(members)
            .enumerate()
            .map(|(id, (g, nodes))| CageSet {
                id,
                critical_distance: g.delta,
                nodes,
                tightest: Placement {
                    a: g.closest.on_first,
                    b: g.closest.on_second,
                },
            })
            .collect();
        CageMap {
            space,
            graph,
            critical,
            cage_sets,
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

    /// The cells of the two fingers, after projecting points outside the
    /// box onto it (which changes no answer: docs/NOTES.md, note 1): of the
    /// cells holding each finger ([`FreeSpace::cells_at`]), the pair whose
    /// node has the least δ* (the first such in ascending order). A finger
    /// where cells of different components touch escapes through the one
    /// it can leave.
    fn locate(&self, x: &Placement<D>) -> Result<(Placement<D>, usize, usize), PlacementError> {
        let mut cells = [Cells::new(), Cells::new()];
        let mut pts = [x.a, x.b];
        for (k, finger) in [Finger::A, Finger::B].into_iter().enumerate() {
            let p = pts[k];
            PlacementError::check(finger, p)?;
            pts[k] = self.space.bounds().clamp(p);
            cells[k] = self.space.cells_at(pts[k]);
            if cells[k].is_empty() {
                return Err(PlacementError::InsideObject {
                    finger,
                    point: p.to_vec(),
                });
            }
        }
        let (_, i, j) = cells[0]
            .iter()
            .flat_map(|&i| cells[1].iter().map(move |&j| (i, j)))
            .map(|(i, j)| (self.critical.delta(node_index(i, j)), i, j))
            .reduce(|best, c| if c.0 < best.0 { c } else { best })
            .expect("both fingers in cells");
        Ok((
            Placement {
                a: pts[0],
                b: pts[1],
            },
            i,
            j,
        ))
    }

    /// Critical distance and cage membership of a placement, in time
    /// logarithmic in the cell count (point location plus a table look-up).
    pub fn query(&self, x: &Placement<D>) -> Result<Answer, PlacementError> {
        let (_, i, j) = self.locate(x)?;
        let node = node_index(i, j);
        let separation = x.separation();
        let entry = self.critical.node(node);
        let (d, set) = (entry.delta(), entry.set());
        let caged = separation < d - self.space.tolerance();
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
    /// [`PathError::ShutIn`] when none exists (δ* is infinite), naming the
    /// fingers shut in.
    pub fn escape_path(&self, x: &Placement<D>) -> Result<EscapePath<D>, PathError> {
        let (inside, mut ca, mut cb) = self.locate(x)?;
        let mut node = node_index(ca, cb);
        if self.critical.delta(node).is_infinite() {
            // A node's δ* is infinite exactly when a finger's cell lies off
            // the escapable component: moves never change a finger's
            // component.
            let fingers = [(Finger::A, ca), (Finger::B, cb)]
                .into_iter()
                .filter(|&(_, c)| !self.space.is_escapable(c))
                .map(|(f, _)| f)
                .collect();
            return Err(PathError::ShutIn { fingers });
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
        if ca != cb && cur.a != cur.b {
            // A source of two cells at most the tolerance apart: both
            // fingers at once to their closest pair (a straight move inside
            // the node never widens past its ends), then together.
            let c = self.space.cell_to_cell(ca, cb);
            cur = Placement {
                a: c.on_first,
                b: c.on_second,
            };
            waypoints.push(cur);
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

/// Labels every node of `m` cells with its set (the set of its group's
/// root), and lists each of the `sets` sets' cell pairs in node order.
/// The nodes are split into runs of whole rows, one per thread (at most
/// eight): each run is labelled and its members counted, then listed into
/// vectors of exact size, which join in run order.
fn label(
    nodes: &mut [NodeState],
    root: &[u32],
    set_of_root: &[u32],
    m: usize,
    sets: usize,
) -> Vec<Vec<(usize, usize)>> {
    let runs = rayon::current_num_threads().clamp(1, 8);
    // First row of each run: the row of node r·total/runs, so runs hold
    // about equal node counts.
    let total = node_count(m);
    let mut rows: Vec<usize> = (0..runs)
        .map(|r| node_cells(total * r / runs).1.min(m))
        .collect();
    rows.push(m);
    rows.dedup();
    let mut slices: Vec<&mut [NodeState]> = Vec::with_capacity(rows.len());
    let mut rest = &mut *nodes;
    for w in rows.windows(2) {
        let (run, tail) = rest.split_at_mut(node_count(w[1]) - node_count(w[0]));
        slices.push(run);
        rest = tail;
    }
    let counts: Vec<Vec<u32>> = slices
        .into_par_iter()
        .zip(rows.par_windows(2))
        .map(|(run, w)| {
            let first = node_count(w[0]);
            let mut count = vec![0u32; sets];
            for (entry, &r) in run.iter_mut().zip(&root[first..]) {
                let set = set_of_root[r as usize];
                entry.set_set(set);
                if set != NO_SET {
                    count[set as usize] += 1;
                }
            }
            count
        })
        .collect();
    let nodes = &*nodes;
    // Each run's lists; a set's list in the first run holding any of its
    // nodes has room for all of them.
    let lists: Vec<Vec<Vec<(usize, usize)>>> = rows
        .par_windows(2)
        .enumerate()
        .map(|(r, w)| {
            let mut lists: Vec<Vec<(usize, usize)>> = (0..sets)
                .map(|s| {
                    let earlier = counts[..r].iter().any(|c| c[s] > 0);
                    let room = if earlier {
                        counts[r][s] as usize
                    } else if counts[r][s] > 0 {
                        counts[r..].iter().map(|c| c[s] as usize).sum()
                    } else {
                        0
                    };
                    Vec::with_capacity(room)
                })
                .collect();
            let mut v = node_count(w[0]);
            for hi in w[0]..w[1] {
                for lo in 0..=hi {
                    let set = nodes[v].set();
                    if set != NO_SET {
                        lists[set as usize].push((lo, hi));
                    }
                    v += 1;
                }
            }
            lists
        })
        .collect();
    let mut lists = lists.into_iter();
    let mut members = lists.next().unwrap_or_else(|| vec![Vec::new(); sets]);
    for later in lists {
        for (list, part) in members.iter_mut().zip(later) {
            if list.is_empty() {
                *list = part;
            } else {
                list.extend_from_slice(&part);
            }
        }
    }
    members
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::critical::all_wall_gaps;
    use crate::decompose::plane::PlanarFreeSpace;
    use crate::object::plane::{scrambled_star, PolygonalObject};

    /// The wall-distance bounds found while the sweep runs only spare exact
    /// wall tests: with bounds for every node or for none, every cage set
    /// and every node's set are the same.
    #[test]
    fn wall_bounds_change_no_cage_set() {
        for seed in 1..6u64 {
            let object = PolygonalObject::new(&[scrambled_star(60, seed)])
                .expect("star polygons are simple");
            let reach = object.bounds();
            let bounds = reach.expanded(0.5 * reach.longest_side());
            let maps: Vec<_> = [true, false]
                .into_iter()
                .map(|all| {
                    let space = PlanarFreeSpace::new(&object, bounds).expect("decomposable");
                    let graph = Graph::build(&space);
                    let gaps = if all {
                        all_wall_gaps(&space)
                    } else {
                        Vec::new()
                    };
                    let critical = CriticalDistances::search(&space, &graph).with_wall_gaps(gaps);
                    CageMap::new(space, graph, critical)
                })
                .collect();
            let (a, b) = (&maps[0], &maps[1]);
            assert!(!a.cage_sets().is_empty(), "seed {seed}");
            assert_eq!(a.cage_sets().len(), b.cage_sets().len(), "seed {seed}");
            for (x, y) in a.cage_sets().iter().zip(b.cage_sets()) {
                assert_eq!(x.critical_distance.to_bits(), y.critical_distance.to_bits());
                assert_eq!(x.nodes, y.nodes);
                assert_eq!(x.tightest, y.tightest);
            }
            for v in 0..a.graph().node_count() {
                assert_eq!(a.critical().node(v).set(), b.critical().node(v).set());
            }
        }
    }

    /// Labelling in runs gives every node the set of its root and lists
    /// each set's nodes in node order, as one ascending pass would, for
    /// any number of threads (runs of one row or less included).
    #[test]
    fn labelling_in_runs_is_one_ascending_pass() {
        use rand::{Rng, SeedableRng};
        let object = PolygonalObject::new(&[scrambled_star(40, 3)]).expect("simple");
        let reach = object.bounds();
        let bounds = reach.expanded(0.5 * reach.longest_side());
        let space = PlanarFreeSpace::new(&object, bounds).expect("decomposable");
        let graph = Graph::build(&space);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        // The first m cells' nodes are the first node_count(m) entries.
        for m in [0, 1, 2, 5, graph.cell_count()] {
            let n = node_count(m);
            for sets in [0usize, 1, 7, 300] {
                // Any root at or below its node; about half the roots in a
                // set.
                let root: Vec<u32> = (0..n).map(|v| rng.random_range(0..=v) as u32).collect();
                let set_of_root: Vec<u32> = (0..n)
                    .map(|_| match rng.random_range(0..2 * sets.max(1)) {
                        s if s < sets => s as u32,
                        _ => NO_SET,
                    })
                    .collect();
                let mut want = vec![Vec::new(); sets];
                let mut want_sets = Vec::with_capacity(n);
                for v in 0..n {
                    let set = set_of_root[root[v] as usize];
                    want_sets.push(set);
                    if set != NO_SET {
                        want[set as usize].push(node_cells(v));
                    }
                }
                for threads in [1, 2, 3, 5, 8] {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .build()
                        .expect("a thread pool");
                    let mut critical = CriticalDistances::search(&space, &graph);
                    let nodes = &mut critical.nodes_mut()[..n];
                    let got = pool.install(|| label(nodes, &root, &set_of_root, m, sets));
                    let what = format!("{m} cells, {sets} sets, {threads} threads");
                    assert_eq!(got, want, "{what}");
                    for (v, &set) in want_sets.iter().enumerate() {
                        assert_eq!(critical.node(v).set(), set, "{what}");
                    }
                }
            }
        }
    }
}
