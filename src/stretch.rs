//! Stretching cages: the stretching critical distance σ*(x), stretching
//! sets, queries and stretching escape paths (docs/NOTES.md, note 14).
//!
//! σ*(x) is the largest s such that some escape path from x keeps the
//! separation f = ‖a − b‖ ≥ s throughout; x is stretch-caged when
//! \[x\] > σ*(x). Escape is reaching a *target*: a finger on the wall of the
//! clip box while the other is in the unbounded free component (from there
//! the finger on the wall moves straight out, which only widens the grasp,
//! the other walks out, and the two leave the box's convex hull for good).
//! Every escape passes through a target before any finger leaves the box,
//! so σ* is exact for any box strictly holding the object.
//!
//! Inside a node N = W_i × W_j the set {f ≥ s} need not be connected. Its
//! pieces are read off the node's *skeleton*: the vertices (p, q) of N (a
//! vertex of each cell) joined by moving one finger along a cell edge, each
//! skeleton edge weighted by the least separation along it. Every piece of
//! N ∩ {f ≥ s} holds a vertex, reached from any of its placements by the
//! *ascent* (each finger in turn to the vertex of its cell farthest along
//! a − b), and two vertices share a piece exactly when a skeleton path with
//! f ≥ s joins them. The *refined nodes* are the births of a descending
//! union–find over the skeleton (its local maxima); two refined nodes of a
//! node are joined by *saddle* edges at their merge levels. Between nodes,
//! a portal P between W_i and W_k and a cell W_j give the face P × W_j of
//! nodes (i, j) and (k, j): each local maximum w of its skeleton, ascended
//! in both nodes, gives an edge of weight f(w). One Kruskal sweep in
//! descending weight, the mirror of [`crate::critical`], freezes each set
//! at the weight where it first reaches a target: σ* of its refined nodes.
//! Frozen sets are the groups; a group holding a placement wider than its
//! σ* is a *stretching set*. Sets never reaching a target (a finger shut
//! in a bounded component) have σ* = −∞.
//!
//! Most nodes *leave at their peaks*: at every local maximum of the
//! skeleton one finger can move straight to the box wall through the free
//! space without narrowing the grasp ([`FreeSpace::ray_to_box`]), so every
//! refined node of the node freezes at its own peak, which no edge into it
//! exceeds. Such a node is not refined: it is one refined node with one
//! target edge at its widest separation, and a portal face between two of
//! them is not swept (its edges could only join frozen sets). A query in
//! it refines its skeleton then, for the σ* of the refined node holding
//! the placement: its peak.

use std::collections::VecDeque;

use rayon::prelude::*;

use crate::cage::{shut_in, Finger, Placement, PlacementError};
use crate::free_space::{Cells, FreeSpace};
use crate::geometry::{closest_on_segment, distance, dot, farthest, sub, Aabb, Point};
use crate::graph::{node_cells, node_index};
use crate::tally::{Tally, Unit};
use crate::union_find::DisjointSets;

const NONE: u32 = u32::MAX;
/// Portals whose faces with every cell are found together.
const FACE_BLOCK: usize = 64;

/// The sweep tells its tally of every this many edges.
const TALLY_EDGES: usize = 1 << 16;

/// One stretching set: a group of refined nodes sharing σ*, joined by
/// edges wider than it, holding placements wider than σ*.
#[derive(Clone, Debug)]
pub struct StretchingSet<const D: usize> {
    pub id: usize,
    /// σ* shared by the set's placements; −∞ when a finger is shut in a
    /// bounded free component.
    pub critical_distance: f64,
    /// The widest placement of the set (a vertex of one of its nodes): the
    /// stretching grasp it opens to.
    pub widest: Placement<D>,
    /// The cell pairs `(i, j)`, `i <= j`, of the set's refined nodes that
    /// hold caged placements, ascending, each once.
    pub nodes: Vec<(usize, usize)>,
}

impl<const D: usize> StretchingSet<D> {
    /// The set's depth: the separation of its widest placement minus σ*,
    /// how far the fingers may close from the grasp the set opens to
    /// before the cage breaks. ∞ when σ* is −∞.
    pub fn depth(&self) -> f64 {
        self.widest.separation() - self.critical_distance
    }
}

impl<const D: usize> crate::cage::Ranked for StretchingSet<D> {
    fn id(&self) -> usize {
        self.id
    }

    fn depth(&self) -> f64 {
        StretchingSet::depth(self)
    }
}

/// The answer to a stretching query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StretchAnswer {
    pub separation: f64,
    /// σ*(x) = min(\[x\], σ* of the refined node holding x); −∞ when a finger
    /// is shut in a bounded free component.
    pub critical_distance: f64,
    /// σ* of the refined node holding x.
    pub node_critical_distance: f64,
    /// \[x\] > σ*(x) by more than the tie tolerance: every motion keeping the
    /// separation at least \[x\] keeps the object caged.
    pub caged: bool,
    /// The stretching set holding x, when caged.
    pub stretching_set: Option<usize>,
}

/// A motion from a placement to a target with separation never below the
/// start's σ*.
#[derive(Clone, Debug)]
pub struct StretchPath<const D: usize> {
    /// Waypoints joined by straight moves of one finger at a time, each
    /// inside one cell; the first is the queried placement, the last has a
    /// finger on the box wall (or beyond) and the other in the unbounded
    /// component, from where the first moves straight out of the box.
    pub waypoints: Vec<Placement<D>>,
    /// The least separation along the motion; equals σ*(x).
    pub min_separation: f64,
}

/// Why no stretching escape path exists.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StretchPathError {
    #[error(transparent)]
    Placement(#[from] PlacementError),
    /// The named fingers are in bounded free regions (holes, sealed
    /// cavities) they can never leave: no separation escapes.
    #[error(
        "no stretching escape: {} in a bounded free region (a hole or sealed cavity), so the stretching critical distance is -inf",
        shut_in(.fingers)
    )]
    ShutIn { fingers: Vec<Finger> },
}

/// Sizes of the stretching search.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StretchStats {
    /// Refined nodes (at least one per node).
    pub refined_nodes: usize,
    /// Nodes split into more than one refined node.
    pub split_nodes: usize,
    /// Nodes that leave at their peaks, neither refined nor swept.
    pub leaving_nodes: usize,
    /// Edges of the sweep: between refined nodes (saddles and portal
    /// faces) and to the targets.
    pub edges: usize,
}

/// σ* of every refined node and the stretching sets.
pub struct StretchMap<const D: usize> {
    /// Nodes with more than one refined node, ascending by node.
    split: Vec<Split>,
    /// One bit per node, set for the nodes in `split`, 64 nodes a word,
    /// each word with the count of split nodes before it.
    split_bits: Vec<(u64, u32)>,
    /// Local refined index of every skeleton vertex of the split nodes.
    maps: VertexMaps,
    /// The peak (separation, skeleton vertex) of every refined node of
    /// the split nodes.
    peaks: Vec<(f64, u32)>,
    /// σ* of every refined node (nodes first, then the split nodes' extra
    /// refined nodes in order).
    sigma: Vec<f64>,
    /// The stretching set of every refined node, or `NONE`.
    set: Vec<u32>,
    sets: Vec<StretchingSet<D>>,
    /// One bit per node, set for the nodes that *leave at their peaks*:
    /// every local maximum of the skeleton leaves at its separation by one
    /// finger's straight move away from the other ([`leaving`]). Such a
    /// node is one refined node frozen at its widest separation; the σ* a
    /// query reports for it is that of the refined node holding the
    /// placement, its peak, worked out when asked.
    leaves: Vec<u64>,
    /// The factor [`Self::scale_critical_distances`] applied.
    factor: f64,
    stats: StretchStats,
}

/// A node with more than one refined node.
#[derive(Clone, Copy, Debug)]
struct Split {
    node: u32,
    /// The refined id of its local refined node 1 (0 is the node's id).
    base: u32,
    /// Where its skeleton vertices start in [`StretchMap::maps`] (among
    /// the wide maps when `wide`).
    map: u32,
    wide: bool,
    /// Where its refined nodes' peaks start in [`StretchMap::peaks`].
    peaks: u32,
}

impl Split {
    /// The refined id of its local refined node `l`.
    fn refined(&self, l: u32) -> u32 {
        if l == 0 {
            self.node
        } else {
            self.base + l - 1
        }
    }
}

/// A ball holding a cell's vertices: the centre of their box and the
/// farthest vertex's distance from it, rounded up.
#[derive(Clone, Copy)]
struct Ball<const D: usize> {
    centre: Point<D>,
    radius: f64,
}

impl<const D: usize> Ball<D> {
    fn around(points: &[Point<D>]) -> Self {
        let b = Aabb::of_points(points.iter().copied()).unwrap_or(Aabb {
            min: [0.0; D],
            max: [0.0; D],
        });
        let centre = std::array::from_fn(|i| b.min[i] + 0.5 * (b.max[i] - b.min[i]));
        let radius = points
            .iter()
            .map(|&p| distance(p, centre))
            .fold(0.0, f64::max);
        Ball {
            centre,
            radius: radius * (1.0 + 1e-9),
        }
    }
}

/// A node's skeleton: vertex (p, q) is the p-th vertex of the first cell
/// (lower index) and the q-th of the second, numbered `p * kb + q`.
struct Skeleton<'a, const D: usize> {
    va: &'a [Point<D>],
    vb: &'a [Point<D>],
    ea: &'a [[u32; 2]],
    eb: &'a [[u32; 2]],
    /// Both fingers in one cell: (p, q) and (q, p) are one placement.
    diagonal: bool,
}

/// A skeleton edge: its two vertices and its least separation.
type SkeletonEdge = (u32, u32, f64);

/// A skeleton edge's least separation, worked out when asked for.
#[derive(Clone, Copy)]
enum Least<const D: usize> {
    /// From the moving finger's segment (the last two) to the fixed one.
    Segment(Point<D>, Point<D>, Point<D>),
    Value(f64),
}

impl<const D: usize> Least<D> {
    fn value(self) -> f64 {
        match self {
            Least::Segment(p, a, b) => distance(p, closest_on_segment(p, a, b)),
            Least::Value(w) => w,
        }
    }
}

impl<'a, const D: usize> Skeleton<'a, D> {
    fn of_node<F: FreeSpace<D>>(space: &'a F, lo: usize, hi: usize) -> Self {
        Skeleton {
            va: space.cell_vertices(lo),
            vb: space.cell_vertices(hi),
            ea: space.cell_edges(lo),
            eb: space.cell_edges(hi),
            diagonal: lo == hi,
        }
    }

    fn len(&self) -> usize {
        self.va.len() * self.vb.len()
    }

    fn split(&self, v: usize) -> (usize, usize) {
        (v / self.vb.len(), v % self.vb.len())
    }

    fn index(&self, p: usize, q: usize) -> usize {
        p * self.vb.len() + q
    }

    /// The separation at every vertex, in vertex order, into `out`.
    fn separations_into(&self, out: &mut Vec<f64>) {
        out.clear();
        out.reserve(self.len());
        for &a in self.va {
            out.extend(self.vb.iter().map(|&b| distance(a, b)));
        }
    }

    /// The separation at vertex `v`, as [`Self::separations_into`] gives it.
    fn separation(&self, v: usize) -> f64 {
        let (p, q) = self.split(v);
        distance(self.va[p], self.vb[q])
    }

    fn placement(&self, v: usize) -> Placement<D> {
        let (p, q) = self.split(v);
        Placement {
            a: self.va[p],
            b: self.vb[q],
        }
    }

    /// Every skeleton edge once, with, for each end, whether the separation
    /// is non-decreasing from it along the edge (then the edge's weight is
    /// that end's separation). Swap edges of a diagonal node join (p, q)
    /// and (q, p) at their common separation.
    fn for_each_edge(&self, mut visit: impl FnMut(usize, usize, bool, bool, Least<D>)) {
        for &[p, p2] in self.ea {
            let (p, p2) = (p as usize, p2 as usize);
            let (a0, a1) = (self.va[p], self.va[p2]);
            let d = sub(a1, a0);
            for (q, &b) in self.vb.iter().enumerate() {
                let up0 = dot(d, sub(a0, b)) >= 0.0;
                let up1 = dot(d, sub(b, a1)) >= 0.0;
                let least = Least::Segment(b, a0, a1);
                visit(self.index(p, q), self.index(p2, q), up0, up1, least);
            }
        }
        for &[q, q2] in self.eb {
            let (q, q2) = (q as usize, q2 as usize);
            let (b0, b1) = (self.vb[q], self.vb[q2]);
            let d = sub(b1, b0);
            for (p, &a) in self.va.iter().enumerate() {
                let up0 = dot(d, sub(b0, a)) >= 0.0;
                let up1 = dot(d, sub(a, b1)) >= 0.0;
                let least = Least::Segment(a, b0, b1);
                visit(self.index(p, q), self.index(p, q2), up0, up1, least);
            }
        }
        if self.diagonal {
            for p in 0..self.va.len() {
                for q in p + 1..self.va.len() {
                    let w = distance(self.va[p], self.va[q]);
                    visit(
                        self.index(p, q),
                        self.index(q, p),
                        true,
                        true,
                        Least::Value(w),
                    );
                }
            }
        }
    }

    /// The skeleton's one local maximum (as [`Self::local_maxima`] finds
    /// them), when the two cells are far apart for their size; `None` when
    /// that is not shown, which says nothing. `ba` and `bb` hold the two
    /// cells' vertices; `beaten` is scratch.
    ///
    /// Let p0 be the vertex of the first cell farthest along c_a − c_b (the
    /// balls' centres). Every other vertex p needs a *witness* w with
    /// ⟨w − p, p − q⟩ ≥ τ for every vertex q of the second cell: a
    /// neighbour along a cell edge or p0 with ⟨w − p, p − c_b⟩ − ‖w − p‖ r_b
    /// ≥ τ, or else p0 checked against each q. Then at every vertex (p, q)
    /// with p ≠ p0 the ascent's first step moves finger a to a vertex at
    /// least as far along p − q as w, raising the squared separation by at
    /// least 2τ. Likewise q0 in the second cell: every vertex (p0, q) with
    /// q ≠ q0 steps finger b up. So (p0, q0) is the only local maximum, and
    /// the vertex of greatest separation. τ is 10⁻¹¹ of the largest squared
    /// vertex norm, thousands of times any rounding in those dot products
    /// and distances, so the steps are taken in floating point too.
    fn lone_peak(&self, ba: &Ball<D>, bb: &Ball<D>, beaten: &mut Vec<bool>) -> Option<usize> {
        if self.diagonal || self.len() == 0 {
            return None;
        }
        let norm = |b: &Ball<D>| dot(b.centre, b.centre).sqrt() + b.radius;
        let largest = norm(ba).max(norm(bb));
        if !(1e-60..1e60).contains(&largest) {
            return None;
        }
        let tau = 1e-11 * largest * largest;
        let mut top = |points: &[Point<D>],
                       edges: &[[u32; 2]],
                       own: &Ball<D>,
                       other: &Ball<D>,
                       others: &[Point<D>]| {
            let beats = |w: Point<D>, p: Point<D>| {
                let step = sub(w, p);
                dot(step, sub(p, other.centre)) - dot(step, step).sqrt() * other.radius >= tau
            };
            let beats_all = |w: Point<D>, p: Point<D>| {
                let step = sub(w, p);
                let h = others
                    .iter()
                    .fold(f64::NEG_INFINITY, |h, &q| h.max(dot(step, q)));
                dot(step, p) - h >= tau
            };
            beaten.clear();
            beaten.resize(points.len(), false);
            for &[u, v] in edges {
                let (u, v) = (u as usize, v as usize);
                beaten[u] |= beats(points[v], points[u]);
                beaten[v] |= beats(points[u], points[v]);
            }
            let top = farthest(points, sub(own.centre, other.centre));
            let p0 = points[top];
            (0..points.len())
                .all(|i| i == top || beaten[i] || beats(p0, points[i]) || beats_all(p0, points[i]))
                .then_some(top)
        };
        let p0 = top(self.va, self.ea, ba, bb, self.vb)?;
        let q0 = top(self.vb, self.eb, bb, ba, self.va)?;
        Some(self.index(p0, q0))
    }

    /// The first step of the ascent from vertex `v` (finger a to the vertex
    /// of its set farthest along a − b, else b to the one farthest along
    /// b − a), when it raises the separation; `None` at the ascent's end.
    /// The step is a straight move in a convex set along which the
    /// separation never decreases: a real motion whatever edges the
    /// skeleton has. At a vertex with no skeleton edge going up it finds
    /// edges the cell's edge list lacks (a sliver cell's faces thinner than
    /// the partition's tolerance are dropped with their edges).
    fn ascent_step(&self, f: &[f64], v: usize) -> Option<usize> {
        let (p, q) = self.split(v);
        let (a, b) = (self.va[p], self.vb[q]);
        let (out_a, out_b) = (sub(a, b), sub(b, a));
        let p2 = farthest(self.va, out_a);
        let q2 = farthest(self.vb, out_b);
        [
            (dot(self.va[p2], out_a) > dot(a, out_a)).then(|| self.index(p2, q)),
            (dot(self.vb[q2], out_b) > dot(b, out_b)).then(|| self.index(p, q2)),
        ]
        .into_iter()
        .flatten()
        .find(|&t| f[t] > f[v])
    }

    /// The local maxima: vertices with no skeleton edge along which the
    /// separation is non-decreasing towards a vertex of greater key
    /// (separation, then index), and at which the ascent ends. Following
    /// such edges and ascent steps from any vertex only raises the key,
    /// never lowers the separation, and ends at one. Written to `out`, the
    /// ascent steps from the other vertices with no such edge to `climbs`,
    /// with `has_up` as scratch.
    fn local_maxima(
        &self,
        f: &[f64],
        has_up: &mut Vec<bool>,
        out: &mut Vec<usize>,
        climbs: &mut Vec<(u32, u32)>,
    ) {
        // The edges of `for_each_edge` with the same tests, written out
        // without branches: this runs on every node and every portal face.
        has_up.clear();
        has_up.resize(self.len(), false);
        let mark = |u: usize, v: usize, up0: bool, up1: bool, has_up: &mut Vec<bool>| {
            let v_above = (f[v] > f[u]) | ((f[v] == f[u]) & (v > u));
            let u_above = (f[u] > f[v]) | ((f[u] == f[v]) & (u > v));
            has_up[u] |= up0 & v_above;
            has_up[v] |= up1 & u_above;
        };
        for &[p, p2] in self.ea {
            let (p, p2) = (p as usize, p2 as usize);
            let (a0, a1) = (self.va[p], self.va[p2]);
            let d = sub(a1, a0);
            for (q, &b) in self.vb.iter().enumerate() {
                let up0 = dot(d, sub(a0, b)) >= 0.0;
                let up1 = dot(d, sub(b, a1)) >= 0.0;
                mark(self.index(p, q), self.index(p2, q), up0, up1, has_up);
            }
        }
        for &[q, q2] in self.eb {
            let (q, q2) = (q as usize, q2 as usize);
            let (b0, b1) = (self.vb[q], self.vb[q2]);
            let d = sub(b1, b0);
            for (p, &a) in self.va.iter().enumerate() {
                let up0 = dot(d, sub(b0, a)) >= 0.0;
                let up1 = dot(d, sub(a, b1)) >= 0.0;
                mark(self.index(p, q), self.index(p, q2), up0, up1, has_up);
            }
        }
        if self.diagonal {
            for p in 0..self.va.len() {
                for q in p + 1..self.va.len() {
                    mark(self.index(p, q), self.index(q, p), true, true, has_up);
                }
            }
        }
        out.clear();
        climbs.clear();
        for v in (0..self.len()).filter(|&v| !has_up[v]) {
            match self.ascent_step(f, v) {
                Some(t) => climbs.push((v as u32, t as u32)),
                None => out.push(v),
            }
        }
    }

    /// The peak separation of the refined node holding vertex `v`, as
    /// [`Self::refine`] finds it, without sorting: the greatest separation
    /// over the vertices joined to `v` by skeleton edges and ascent steps
    /// no narrower than `v` (the set the descending union–find holds `v`
    /// in when it reaches `v`).
    fn piece_peak(&self, v: usize) -> f64 {
        let mut scratch = Scratch::default();
        scratch.find_maxima(self);
        let Scratch {
            f, climbs, sets, ..
        } = &mut scratch;
        let level = f[v];
        sets.reset(self.len());
        self.for_each_edge(|u, w, up0, _, least| {
            // The weights `refine_found` gives.
            let weight = if up0 { f[u] } else { least.value() };
            if weight >= level {
                sets.union(u, w);
            }
        });
        for &(u, t) in climbs.iter() {
            if f[u as usize] >= level {
                sets.union(u as usize, t as usize);
            }
        }
        let root = sets.find(v);
        (0..self.len())
            .filter(|&u| f[u] >= level && sets.find(u) == root)
            .map(|u| f[u])
            .fold(level, f64::max)
    }

    /// The refined nodes of the skeleton by a descending union–find.
    fn refine(&self) -> Local {
        self.refine_with(&mut Scratch::default())
    }

    /// [`Self::refine`] with buffers from `scratch` (its `f` moves into the
    /// answer: hand it back to reuse it).
    fn refine_with(&self, scratch: &mut Scratch) -> Local {
        scratch.find_maxima(self);
        self.refine_found(scratch)
    }

    /// [`Self::refine_with`] where `scratch` already holds the separations,
    /// the local maxima and the ascent steps.
    fn refine_found(&self, scratch: &mut Scratch) -> Local {
        let n = self.len();
        let f = std::mem::take(&mut scratch.f);
        let maxima = &scratch.maxima;
        if maxima.len() <= 1 {
            let top = maxima.first().copied().unwrap_or(0);
            return Local {
                f,
                births: vec![top as u32],
                of_vertex: Vec::new(),
                saddles: Vec::new(),
            };
        }
        // Edges keyed so that one integer order is (weight descending, then
        // the ends ascending), and vertices (separation, then index, both
        // descending): weights and separations are distances, never −0 or
        // NaN, so their bits order like the values and the orders are those
        // of `total_cmp`.
        let Scratch {
            keys,
            order,
            sets,
            top,
            rec,
            local,
            climbs,
            ..
        } = scratch;
        keys.clear();
        self.for_each_edge(|u, v, up0, _, w| {
            // Along an edge where the separation does not decrease from u,
            // the closest point is u's end exactly: `w.value()` would give
            // f[u] bit for bit (where the segment's squared length is finite;
            // past that its projection is NaN and `w.value()` 0).
            let w = if up0 { f[u] } else { w.value() };
            debug_assert!(w.is_sign_positive() && !w.is_nan());
            keys.push(((!w.to_bits()) as u128) << 64 | (u as u128) << 32 | v as u128)
        });
        // An ascent step never lowers the separation: its weight is its
        // start's.
        keys.extend(climbs.iter().map(|&(u, v)| {
            ((!f[u as usize].to_bits()) as u128) << 64 | (u as u128) << 32 | v as u128
        }));
        keys.sort_unstable();
        let edge = |k: u128| -> SkeletonEdge {
            (
                ((k >> 32) as u32),
                k as u32,
                f64::from_bits(!((k >> 64) as u64)),
            )
        };
        // Both orders are total (ties only between equal items): unstable
        // sorts give the stable order.
        order.clear();
        order.extend((0..n).map(|v| !((f[v].to_bits() as u128) << 64 | v as u128)));
        order.sort_unstable();
        let vertex = |k: u128| !k as u64 as usize;
        let above = |u: usize, v: usize| f[u] > f[v] || (f[u] == f[v] && u > v);
        sets.reset(n);
        // The highest vertex of each set, at its root.
        top.clear();
        top.extend(0..n as u32);
        rec.clear();
        rec.resize(n, NONE);
        let mut saddles = Vec::new();
        let mut next = 0;
        let mut merge = |e: SkeletonEdge, sets: &mut DisjointSets, top: &mut Vec<u32>| {
            let (ru, rv) = (sets.find(e.0 as usize), sets.find(e.1 as usize));
            if ru == rv {
                return;
            }
            let (tu, tv) = (top[ru] as usize, top[rv] as usize);
            let (hi, lo) = if above(tu, tv) { (tu, tv) } else { (tv, tu) };
            if f[lo] > e.2 {
                saddles.push((hi as u32, lo as u32, e.2));
            }
            let (keep, _) = sets.union(ru, rv).expect("two sets");
            top[keep] = hi as u32;
        };
        for &k in order.iter() {
            let v = vertex(k);
            while next < keys.len() && edge(keys[next]).2 >= f[v] {
                merge(edge(keys[next]), sets, top);
                next += 1;
            }
            rec[v] = top[sets.find(v)];
        }
        for &k in &keys[next..] {
            merge(edge(k), sets, top);
        }
        // Births (vertices heading their set when they entered), highest
        // first, numbered locally.
        local.clear();
        local.resize(n, NONE);
        let mut births = Vec::new();
        for &k in order.iter() {
            let v = vertex(k);
            if rec[v] as usize == v {
                local[v] = births.len() as u32;
                births.push(v as u32);
            }
        }
        let of_vertex = (0..n).map(|v| local[rec[v] as usize]).collect();
        let saddles = saddles
            .into_iter()
            .map(|(a, b, w)| (local[a as usize], local[b as usize], w))
            .collect();
        Local {
            f,
            births,
            of_vertex,
            saddles,
        }
    }
}

/// A node's refined nodes.
struct Local {
    /// The separation at every skeleton vertex.
    f: Vec<f64>,
    /// The peak vertex of each refined node, highest first.
    births: Vec<u32>,
    /// The refined node of every vertex (empty when there is one): the
    /// vertex lies in its piece of {f ≥ s} for every s up to its own f.
    of_vertex: Vec<u32>,
    /// Saddle edges between refined nodes (local indices) at merge levels.
    saddles: Vec<SkeletonEdge>,
}

impl Local {
    fn of(&self, v: usize) -> u32 {
        if self.of_vertex.is_empty() {
            0
        } else {
            self.of_vertex[v]
        }
    }
}

/// The ascent from a placement with finger `a` in cell `ca` and `b` in
/// `cb`: `a` to the vertex of its cell farthest along a − b, then `b` to
/// the vertex of its cell farthest along b − a'. The separation never
/// decreases on either straight move (it is convex along each, with a
/// non-negative initial slope). Returns the two vertex indices.
fn ascend<const D: usize, F: FreeSpace<D>>(
    space: &F,
    ca: usize,
    a: Point<D>,
    cb: usize,
    b: Point<D>,
) -> (usize, usize) {
    let va = space.cell_vertices(ca);
    let p = farthest(va, sub(a, b));
    let q = farthest(space.cell_vertices(cb), sub(b, va[p]));
    (p, q)
}

/// The skeleton vertex of node (min, max) of the cells for finger a at
/// vertex p of `ca` and b at vertex q of `cb`.
fn node_vertex<const D: usize, F: FreeSpace<D>>(
    space: &F,
    ca: usize,
    p: usize,
    cb: usize,
    q: usize,
) -> usize {
    if ca <= cb {
        p * space.cell_vertices(cb).len() + q
    } else {
        q * space.cell_vertices(ca).len() + p
    }
}

/// How the skeleton vertex `v` of node (lo, hi) leaves at its separation,
/// if [`FreeSpace::ray_to_box`] shows it: the finger (0 at the lower cell's
/// vertex, 1 at the other's) that moves straight to the box wall through
/// the free space, and where it reaches the wall. A finger at p moving
/// along w with w·(p − q) ≥ 0 (q the other) never narrows the grasp, the
/// separation being convex along the move with a non-negative initial
/// slope; and both fingers are in the unbounded component, so the end is a
/// target no narrower than the start. Tried in turn: each finger straight
/// away from the other, then each along the axis most nearly orthogonal to
/// p − q, signed to make w·(p − q) ≥ 0 (out of a flat object's plane).
fn leaving<const D: usize, F: FreeSpace<D>>(
    space: &F,
    s: &Skeleton<'_, D>,
    [lo, hi]: [usize; 2],
    v: usize,
) -> Option<(usize, Point<D>)> {
    // Both cells escapable: a finger in a bounded component may touch the
    // outside at a point (a cavity pinched to the outside at a vertex),
    // where the decomposition's components, joined by portals only, part.
    if !(space.is_escapable(lo) && space.is_escapable(hi)) {
        return None;
    }
    let (p, q) = s.split(v);
    let (a, b) = (s.va[p], s.vb[q]);
    let d = sub(a, b);
    let flat = (0..D)
        .min_by(|&i, &j| d[i].abs().total_cmp(&d[j].abs()))
        .unwrap_or(0);
    let w: Point<D> = std::array::from_fn(|i| match (i == flat, d[i] < 0.0) {
        (false, _) => 0.0,
        (true, false) => 1.0,
        (true, true) => -1.0,
    });
    let by = |k: usize, from: Point<D>, along: Point<D>, cell: usize| {
        space.ray_to_box(cell, from, along).map(|end| (k, end))
    };
    by(0, a, d, lo)
        .or_else(|| by(1, b, d.map(|c| -c), hi))
        .or_else(|| by(0, a, w, lo))
        .or_else(|| by(1, b, w.map(|c| -c), hi))
}

/// The greatest distance between a point of `a` and one of `b` (−∞ when
/// either is empty).
fn widest<const D: usize>(a: &[Point<D>], b: &[Point<D>]) -> f64 {
    let (mut at, mut most) = ((0, 0), f64::NEG_INFINITY);
    for (i, &p) in a.iter().enumerate() {
        for (j, &q) in b.iter().enumerate() {
            let d = sub(p, q);
            let d2 = dot(d, d);
            if d2 > most {
                most = d2;
                at = (i, j);
            }
        }
    }
    if most == f64::NEG_INFINITY {
        return most;
    }
    if most == 0.0 || (1e-290..1e290).contains(&most) {
        return distance(a[at.0], b[at.1]);
    }
    // Squares out of range: compare the (scaled) distances themselves.
    a.iter()
        .flat_map(|&p| b.iter().map(move |&q| distance(p, q)))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The sides of a portal's vertex ring as index pairs (one for a segment).
fn portal_ring(n: usize) -> Vec<[u32; 2]> {
    match n {
        0 | 1 => Vec::new(),
        2 => vec![[0, 1]],
        n => (0..n as u32).map(|i| [i, (i + 1) % n as u32]).collect(),
    }
}

/// Buffers reused across nodes and faces.
#[derive(Default)]
struct Scratch {
    f: Vec<f64>,
    has_up: Vec<bool>,
    maxima: Vec<usize>,
    /// Ascent steps from vertices with no skeleton edge going up.
    climbs: Vec<(u32, u32)>,
    /// Skeleton edges as sort keys.
    keys: Vec<u128>,
    /// Skeleton vertices as sort keys.
    order: Vec<u128>,
    sets: DisjointSets,
    top: Vec<u32>,
    rec: Vec<u32>,
    local: Vec<u32>,
}

impl Scratch {
    /// The separations of `s` into `f`, its local maxima into `maxima` and
    /// its ascent steps into `climbs` ([`Skeleton::local_maxima`]).
    fn find_maxima<const D: usize>(&mut self, s: &Skeleton<'_, D>) {
        s.separations_into(&mut self.f);
        s.local_maxima(
            &self.f,
            &mut self.has_up,
            &mut self.maxima,
            &mut self.climbs,
        );
    }
}

/// The local maxima of the face skeleton of portal × cell, as (portal
/// vertex, cell vertex) pairs; `ring` is [`portal_ring`] of the portal.
fn face_maxima<'s, const D: usize, F: FreeSpace<D>>(
    space: &F,
    portal: usize,
    (ring, cell): (&[[u32; 2]], usize),
    [portal_ball, cell_ball]: [&Ball<D>; 2],
    scratch: &'s mut Scratch,
) -> impl Iterator<Item = (usize, usize)> + 's {
    let s = Skeleton {
        va: space.portal_vertices(portal),
        vb: space.cell_vertices(cell),
        ea: ring,
        eb: space.cell_edges(cell),
        diagonal: false,
    };
    match s.lone_peak(portal_ball, cell_ball, &mut scratch.has_up) {
        Some(v) => {
            scratch.maxima.clear();
            scratch.maxima.push(v);
        }
        None => {
            scratch.find_maxima(&s);
        }
    }
    let kb = s.vb.len();
    scratch.maxima.iter().map(move |&v| (v / kb, v % kb))
}

/// Per node: the target value of each refined node (the widest target
/// vertex it holds), for nodes where a finger can be on the box wall.
fn targets<const D: usize, F: FreeSpace<D>>(
    space: &F,
    [lo, hi]: [usize; 2],
    walled: &[bool],
    s: &Skeleton<'_, D>,
    local: &Local,
) -> Vec<(u32, f64)> {
    let wall_a = walled[lo] && space.is_escapable(hi);
    let wall_b = walled[hi] && space.is_escapable(lo);
    if !wall_a && !wall_b {
        return Vec::new();
    }
    let on_a: Vec<bool> =
        s.va.iter()
            .map(|&p| wall_a && space.on_box_wall(p))
            .collect();
    let on_b: Vec<bool> =
        s.vb.iter()
            .map(|&p| wall_b && space.on_box_wall(p))
            .collect();
    if !on_a.contains(&true) && !on_b.contains(&true) {
        return Vec::new();
    }
    let mut best = vec![f64::NEG_INFINITY; local.births.len()];
    for v in 0..s.len() {
        let (p, q) = s.split(v);
        if on_a[p] || on_b[q] {
            let r = local.of(v) as usize;
            best[r] = best[r].max(local.f[v]);
        }
    }
    best.into_iter()
        .enumerate()
        .filter(|(_, t)| t.is_finite())
        .map(|(r, t)| (r as u32, t))
        .collect()
}

/// What the node pass finds in one node.
struct NodeFacts {
    node: u32,
    /// Local refined index and target value.
    targets: Vec<(u32, f64)>,
    split: Option<SplitFacts>,
    /// The node leaves at its peak (its one target is its widest
    /// separation).
    leaves: bool,
}

/// The local refined index of every skeleton vertex of a split node: a
/// byte each for a node of at most 256 refined nodes.
enum VertexMap {
    Narrow(Vec<u8>),
    Wide(Vec<u32>),
}

impl VertexMap {
    /// The map of local indices `of_vertex`, below `refined`.
    fn new(of_vertex: Vec<u32>, refined: usize) -> Self {
        if refined <= 256 {
            VertexMap::Narrow(of_vertex.iter().map(|&l| l as u8).collect())
        } else {
            VertexMap::Wide(of_vertex)
        }
    }
}

/// Every split node's [`VertexMap`], one after another.
#[derive(Default)]
struct VertexMaps {
    narrow: Vec<u8>,
    wide: Vec<u32>,
}

impl VertexMaps {
    /// Appends `map`; returns where it starts and whether it is wide.
    fn push(&mut self, map: &VertexMap) -> (u32, bool) {
        match map {
            VertexMap::Narrow(l) => {
                self.narrow.extend_from_slice(l);
                ((self.narrow.len() - l.len()) as u32, false)
            }
            VertexMap::Wide(l) => {
                self.wide.extend_from_slice(l);
                ((self.wide.len() - l.len()) as u32, true)
            }
        }
    }

    /// Entry `v` of the map starting at `at`.
    fn get(&self, at: u32, wide: bool, v: usize) -> u32 {
        let i = at as usize + v;
        if wide {
            self.wide[i]
        } else {
            u32::from(self.narrow[i])
        }
    }
}

/// What a split node keeps: the local index of every vertex, the saddles,
/// and the peak (separation, vertex) of each refined node.
struct SplitFacts {
    of_vertex: VertexMap,
    saddles: Vec<SkeletonEdge>,
    peaks: Vec<(f64, u32)>,
}

impl<const D: usize> StretchMap<D> {
    /// Runs the stretching search over `space`.
    ///
    /// Guarantees: for every placement x of the box, [`Self::query`] gives
    /// σ*(x), the largest s such that a motion from x with separation at
    /// least s throughout reaches a finger on the box wall with the other
    /// in the unbounded component (−∞ when none exists at any s); the
    /// stretching sets are the groups holding placements wider than their
    /// σ* by more than the tolerance, ordered by σ* ascending (−∞ first),
    /// then by first node.
    pub fn new<F: FreeSpace<D>>(space: &F) -> Self {
        Self::new_counted(space, &Tally::default())
    }

    /// [`Self::new`], counting its work in `tally` in three phases: the
    /// nodes, the portal faces (every portal with every cell), then the
    /// edges of the sweep.
    pub fn new_counted<F: FreeSpace<D>>(space: &F, tally: &Tally) -> Self {
        let m = space.cell_count();
        let n_nodes = m * (m + 1) / 2;
        // Cells with a vertex on the box wall.
        let walled: Vec<bool> = (0..m)
            .map(|c| space.cell_vertices(c).iter().any(|&p| space.on_box_wall(p)))
            .collect();
        let walled = &walled;
        let balls: Vec<Ball<D>> = (0..m)
            .map(|c| Ball::around(space.cell_vertices(c)))
            .collect();
        let balls = &balls;
        // Node pass: refined nodes and targets, in node order.
        tally.start(Unit::Nodes, Some(n_nodes));
        let facts: Vec<NodeFacts> = (0..m)
            .into_par_iter()
            .flat_map_iter(|hi| {
                let mut scratch = Scratch::default();
                (0..=hi).filter_map(move |lo| {
                    if lo == hi {
                        tally.add(hi + 1);
                    }
                    let s = Skeleton::of_node(space, lo, hi);
                    if s.len() == 0 {
                        return None;
                    }
                    let node = node_index(lo, hi) as u32;
                    let leaves_at = |peak: f64| NodeFacts {
                        node,
                        targets: vec![(0, peak)],
                        split: None,
                        leaves: true,
                    };
                    let lone = s.lone_peak(&balls[lo], &balls[hi], &mut scratch.has_up);
                    if let Some(top) = lone {
                        if leaving(space, &s, [lo, hi], top).is_some() {
                            return Some(leaves_at(s.separation(top)));
                        }
                    }
                    let mut local = match lone {
                        Some(top) => {
                            // The separations only where targets may need them.
                            let mut f = std::mem::take(&mut scratch.f);
                            f.clear();
                            if walled[lo] || walled[hi] {
                                s.separations_into(&mut f);
                            }
                            Local {
                                f,
                                births: vec![top as u32],
                                of_vertex: Vec::new(),
                                saddles: Vec::new(),
                            }
                        }
                        None => {
                            scratch.find_maxima(&s);
                            let f = &scratch.f;
                            if scratch
                                .maxima
                                .iter()
                                .all(|&v| leaving(space, &s, [lo, hi], v).is_some())
                            {
                                let peak = scratch.maxima.iter().map(|&v| f[v]).fold(0.0, f64::max);
                                return Some(leaves_at(peak));
                            }
                            s.refine_found(&mut scratch)
                        }
                    };
                    let t = targets(space, [lo, hi], walled, &s, &local);
                    if local.births.len() == 1 {
                        scratch.f = std::mem::take(&mut local.f);
                    }
                    let split = (local.births.len() > 1).then(|| {
                        let peaks = local
                            .births
                            .iter()
                            .map(|&v| (local.f[v as usize], v))
                            .collect();
                        SplitFacts {
                            of_vertex: VertexMap::new(local.of_vertex, local.births.len()),
                            saddles: local.saddles,
                            peaks,
                        }
                    });
                    (!t.is_empty() || split.is_some()).then_some(NodeFacts {
                        node,
                        targets: t,
                        split,
                        leaves: false,
                    })
                })
            })
            .collect();
        let mut split = Vec::new();
        let mut maps = VertexMaps::default();
        let mut peaks = Vec::new();
        let mut next = n_nodes as u32;
        for nf in &facts {
            if let Some(SplitFacts {
                of_vertex: map,
                peaks: node_peaks,
                ..
            }) = &nf.split
            {
                let (at, wide) = maps.push(map);
                split.push(Split {
                    node: nf.node,
                    base: next,
                    map: at,
                    wide,
                    peaks: peaks.len() as u32,
                });
                peaks.extend_from_slice(node_peaks);
                next += node_peaks.len() as u32 - 1;
            }
        }
        let total = next as usize;
        let target = total as u32;
        let mut split_bits = vec![(0u64, 0u32); n_nodes.div_ceil(64)];
        for sp in &split {
            split_bits[sp.node as usize / 64].0 |= 1 << (sp.node % 64);
        }
        let mut before = 0;
        for word in &mut split_bits {
            word.1 = before;
            before += word.0.count_ones();
        }
        let mut leaves = vec![0u64; n_nodes.div_ceil(64)];
        for nf in facts.iter().filter(|nf| nf.leaves) {
            leaves[nf.node as usize / 64] |= 1 << (nf.node % 64);
        }
        let mut map = StretchMap {
            split,
            split_bits,
            maps,
            peaks,
            sigma: Vec::new(),
            set: Vec::new(),
            sets: Vec::new(),
            leaves,
            factor: 1.0,
            stats: StretchStats::default(),
        };
        // Edges: saddles, targets, portal faces.
        let mut edges: Vec<(f64, u32, u32)> = Vec::new();
        for nf in &facts {
            for &(l, t) in &nf.targets {
                edges.push((t, map.refined(nf.node as usize, l), target));
            }
            if let Some(SplitFacts { saddles, .. }) = &nf.split {
                for &(x, y, w) in saddles {
                    let node = nf.node as usize;
                    edges.push((w, map.refined(node, x), map.refined(node, y)));
                }
            }
        }
        drop(facts);
        let portals = space.portals();
        // Blocks of portals, cell by cell across each block, so that a
        // cell's vertices and edges, and its nodes' entries, are read from
        // memory once per block; the order the edges come in is undone by
        // the sort below.
        tally.start(Unit::Faces, Some(portals.len() * m));
        let blocks = portals.len().div_ceil(FACE_BLOCK);
        let faces = (0..blocks).into_par_iter().flat_map_iter(|block| {
            let map = &map;
            let block = block * FACE_BLOCK..((block + 1) * FACE_BLOCK).min(portals.len());
            let rings: Vec<(Vec<[u32; 2]>, Ball<D>)> = block
                .clone()
                .map(|p| {
                    let v = space.portal_vertices(p);
                    (portal_ring(v.len()), Ball::around(v))
                })
                .collect();
            let mut scratch = Scratch::default();
            let mut out = Vec::new();
            let faces = (0..m).flat_map(|j| block.clone().zip(&rings).map(move |pr| (j, pr)));
            for (j, (p, (ring, ball))) in faces {
                let [i, k] = portals[p].cells;
                let (n1, n2) = (node_index(i, j), node_index(k, j));
                if map.leaves_at_peak(n1) && map.leaves_at_peak(n2) {
                    // Both nodes freeze at their peaks, which no edge of
                    // the face is wider than: its edges join frozen sets.
                    continue;
                }
                let (s1, s2) = (map.split_of(n1), map.split_of(n2));
                if s1.is_none() && s2.is_none() {
                    // Every edge of the face joins the two nodes' only
                    // refined nodes; to the descending sweep all but the
                    // widest are no-ops, and the widest is the face's
                    // widest vertex pair (a local maximum, of greatest key).
                    let w = widest(space.portal_vertices(p), space.cell_vertices(j));
                    if w > f64::NEG_INFINITY {
                        out.push((w, n1.min(n2) as u32, n1.max(n2) as u32));
                    }
                    continue;
                }
                let balls = [ball, &balls[j]];
                for (r, q) in face_maxima(space, p, (ring, j), balls, &mut scratch) {
                    let a = space.portal_vertices(p)[r];
                    let b = space.cell_vertices(j)[q];
                    // A node that is one refined node needs no ascent.
                    let at = |c: usize, node: usize, split: Option<&Split>| match split {
                        None => node as u32,
                        Some(sp) => map.refined_in_split(space, c, a, j, b, sp),
                    };
                    let (u, u2) = (at(i, n1, s1), at(k, n2, s2));
                    if u != u2 {
                        out.push((distance(a, b), u.min(u2), u.max(u2)));
                    }
                }
            }
            tally.add(block.len() * m);
            out
        });
        edges.par_extend(faces);
        // Weight descending, then the ends ascending, as one integer key:
        // weights are separations, never −0 or NaN, so their bits order
        // like the values (the order of `total_cmp`).
        edges.par_sort_unstable_by_key(|&(w, u, v)| {
            debug_assert!(w.is_sign_positive() && !w.is_nan());
            ((!w.to_bits()) as u128) << 64 | (u as u128) << 32 | v as u128
        });
        edges.dedup();
        map.stats = StretchStats {
            refined_nodes: total,
            split_nodes: map.split.len(),
            leaving_nodes: map.leaves.iter().map(|w| w.count_ones() as usize).sum(),
            edges: edges.len(),
        };
        tally.start(Unit::Edges, Some(edges.len()));
        let (sigma, root) = sweep(total, &edges, tally);
        drop(edges);
        map.sigma = sigma;
        map.build_sets(space, balls, &root);
        map
    }

    /// The refined id of local refined node `l` of `node`.
    fn refined(&self, node: usize, l: u32) -> u32 {
        if l == 0 {
            return node as u32;
        }
        self.split_of(node).expect("a split node").refined(l)
    }

    /// Whether `node` leaves at its peak (see [`StretchMap::leaves`]).
    fn leaves_at_peak(&self, node: usize) -> bool {
        self.leaves[node / 64] >> (node % 64) & 1 == 1
    }

    fn split_of(&self, node: usize) -> Option<&Split> {
        self.split_index(node).map(|i| &self.split[i])
    }

    /// Where `node` is in `split`, if it is split.
    fn split_index(&self, node: usize) -> Option<usize> {
        let (bits, before) = self.split_bits[node / 64];
        let bit = 1u64 << (node % 64);
        (bits & bit != 0).then(|| (before + (bits & (bit - 1)).count_ones()) as usize)
    }

    /// The local refined index of skeleton vertex `v` of split node `s`.
    fn local_of(&self, s: &Split, v: usize) -> u32 {
        self.maps.get(s.map, s.wide, v)
    }

    /// The refined node of a skeleton vertex.
    fn refined_of_vertex(&self, node: usize, v: usize) -> u32 {
        self.split_of(node)
            .map_or(node as u32, |s| s.refined(self.local_of(s, v)))
    }

    /// The refined node holding placement (a in `ca`, b in `cb`) after the
    /// ascent.
    fn refined_at<F: FreeSpace<D>>(
        &self,
        space: &F,
        ca: usize,
        a: Point<D>,
        cb: usize,
        b: Point<D>,
    ) -> u32 {
        match self.split_of(node_index(ca, cb)) {
            None => node_index(ca, cb) as u32,
            Some(split) => self.refined_in_split(space, ca, a, cb, b, split),
        }
    }

    /// [`Self::refined_at`] where the node is known to be split as `split`
    /// says.
    fn refined_in_split<F: FreeSpace<D>>(
        &self,
        space: &F,
        ca: usize,
        a: Point<D>,
        cb: usize,
        b: Point<D>,
        split: &Split,
    ) -> u32 {
        let (p, q) = ascend(space, ca, a, cb, b);
        let v = node_vertex(space, ca, p, cb, q);
        split.refined(self.local_of(split, v))
    }

    /// σ* of the refined node holding placement (a in `ca`, b in `cb`),
    /// `r` as [`Self::refined_at`] gives it: the sweep's, or for a node
    /// that leaves at its peak the peak of the refined node the ascent
    /// reaches ([`Skeleton::piece_peak`]).
    fn sigma_at<F: FreeSpace<D>>(
        &self,
        space: &F,
        ca: usize,
        a: Point<D>,
        cb: usize,
        b: Point<D>,
        r: u32,
    ) -> f64 {
        if !self.leaves_at_peak(node_index(ca, cb)) {
            return self.sigma[r as usize];
        }
        let s = Skeleton::of_node(space, ca.min(cb), ca.max(cb));
        let (p, q) = ascend(space, ca, a, cb, b);
        self.factor * s.piece_peak(node_vertex(space, ca, p, cb, q))
    }

    /// The node of a refined id and its local index.
    fn node_of_refined(&self, r: u32, nodes: usize) -> (usize, u32) {
        if (r as usize) < nodes {
            return (r as usize, 0);
        }
        let i = self.split.partition_point(|s| s.base <= r) - 1;
        let s = &self.split[i];
        (s.node as usize, r - s.base + 1)
    }

    /// The stretching sets from the sweep's groups.
    fn build_sets<F: FreeSpace<D>>(&mut self, space: &F, balls: &[Ball<D>], root: &[u32]) {
        let m = space.cell_count();
        let tie = space.tolerance();
        let this = &*self;
        // The peak of every refined node: (node, peak separation, vertex).
        // Kept only where wider than σ*: the others hold no caged placement.
        let peaks: Vec<(u32, f64, u32, u32)> = (0..m)
            .into_par_iter()
            .flat_map_iter(|hi| {
                let (mut f, mut out, mut beaten) = (Vec::new(), Vec::new(), Vec::new());
                for lo in 0..=hi {
                    let node = node_index(lo, hi);
                    if let Some(i) = this.split_index(node) {
                        let sp = &this.split[i];
                        let from = sp.peaks as usize;
                        let to = this
                            .split
                            .get(i + 1)
                            .map_or(this.peaks.len(), |next| next.peaks as usize);
                        for (l, &(f, v)) in this.peaks[from..to].iter().enumerate() {
                            out.push((sp.refined(l as u32), f, v, node as u32));
                        }
                    } else if !this.leaves_at_peak(node) {
                        // The widest vertex, the first of equals.
                        let s = Skeleton::of_node(space, lo, hi);
                        let top = match s.lone_peak(&balls[lo], &balls[hi], &mut beaten) {
                            Some(v) => Some((v, s.separation(v))),
                            None => {
                                s.separations_into(&mut f);
                                f.iter()
                                    .enumerate()
                                    .max_by(|x, y| x.1.total_cmp(y.1).then(y.0.cmp(&x.0)))
                                    .map(|(v, &w)| (v, w))
                            }
                        };
                        if let Some((v, w)) = top {
                            out.push((node as u32, w, v as u32, node as u32));
                        }
                    }
                }
                out.retain(|&(r, f, _, _)| f > this.sigma[r as usize] + tie);
                out
            })
            .collect();
        // Group by root: the widest peak and the member nodes.
        let mut by_root: Vec<(u32, u32, f64, u32)> = peaks
            .iter()
            .enumerate()
            .map(|(i, &(r, f, _, node))| (root[r as usize], node, f, i as u32))
            .collect();
        by_root.par_sort_unstable_by(|x, y| x.0.cmp(&y.0).then(x.1.cmp(&y.1)));
        struct Group<const D: usize> {
            root: u32,
            first: u32,
            sigma: f64,
            widest: (f64, Placement<D>),
            nodes: Vec<(usize, usize)>,
        }
        let mut groups: Vec<Group<D>> = Vec::new();
        for &(g, node, f, i) in &by_root {
            let (r, _, v, _) = peaks[i as usize];
            if groups.last().is_none_or(|x| x.root != g) {
                groups.push(Group {
                    root: g,
                    first: node,
                    sigma: self.sigma[r as usize],
                    widest: (
                        f64::NEG_INFINITY,
                        Placement {
                            a: [0.0; D],
                            b: [0.0; D],
                        },
                    ),
                    nodes: Vec::new(),
                });
            }
            let grp = groups.last_mut().expect("a group");
            if f > grp.widest.0 {
                let (lo, hi) = node_cells(node as usize);
                grp.widest = (f, Skeleton::of_node(space, lo, hi).placement(v as usize));
            }
            let cells = node_cells(node as usize);
            if grp.nodes.last() != Some(&cells) {
                grp.nodes.push(cells);
            }
        }
        groups.sort_by(|x, y| x.sigma.total_cmp(&y.sigma).then(x.first.cmp(&y.first)));
        let mut ids: Vec<(u32, u32)> = groups
            .iter()
            .enumerate()
            .map(|(id, g)| (g.root, id as u32))
            .collect();
        ids.sort_unstable();
        // Refined nodes never wider than their σ* hold no caged placement
        // and belong to no set.
        self.set = vec![NONE; root.len()];
        for &(r, _, _, _) in &peaks {
            let g = root[r as usize];
            let at = ids.partition_point(|&(x, _)| x < g);
            self.set[r as usize] = ids[at].1;
        }
        self.sets = groups
            .into_iter()
            .enumerate()
            .map(|(id, g)| StretchingSet {
                id,
                critical_distance: g.sigma,
                widest: g.widest.1,
                nodes: g.nodes,
            })
            .collect();
    }

    /// Multiplies every σ* (of the refined nodes and of the sets) by
    /// `factor`: a deliberately wrong answer, with which a validation must
    /// find violations (`tests/wrong_answers.rs`).
    pub fn scale_critical_distances(&mut self, factor: f64) {
        self.factor *= factor;
        for s in &mut self.sigma {
            *s *= factor;
        }
        for set in &mut self.sets {
            set.critical_distance *= factor;
        }
    }

    /// Every stretching set.
    pub fn stretching_sets(&self) -> &[StretchingSet<D>] {
        &self.sets
    }

    /// Sizes of the search.
    pub fn stats(&self) -> StretchStats {
        self.stats
    }

    /// The cells holding each finger ([`FreeSpace::cells_at`]), or `None`
    /// for a finger outside the box.
    fn locate<F: FreeSpace<D>>(
        space: &F,
        x: &Placement<D>,
    ) -> Result<[Option<Cells>; 2], PlacementError> {
        let mut cells = [None, None];
        for (k, (finger, p)) in [(Finger::A, x.a), (Finger::B, x.b)].into_iter().enumerate() {
            PlacementError::check(finger, p)?;
            if space.bounds().contains(p) {
                let at = space.cells_at(p);
                if at.is_empty() {
                    return Err(PlacementError::InsideObject {
                        finger,
                        point: p.to_vec(),
                    });
                }
                cells[k] = Some(at);
            }
        }
        Ok(cells)
    }

    /// The node of x with the greatest σ*: its σ*, and its cells and
    /// refined node when both fingers are in the box. Of the cells holding
    /// each finger, the pair whose refined node after the ascent has the
    /// greatest σ* (the first such in ascending order): a finger where
    /// cells of different components touch escapes through the one it can
    /// leave. A finger outside the box is already at a target.
    fn best<F: FreeSpace<D>>(&self, space: &F, x: &Placement<D>) -> Result<Best, PlacementError> {
        Ok(match Self::locate(space, x)? {
            [Some(a), Some(b)] => {
                let (sigma, refined) = a
                    .iter()
                    .flat_map(|&ca| b.iter().map(move |&cb| (ca, cb)))
                    .map(|(ca, cb)| {
                        let r = self.refined_at(space, ca, x.a, cb, x.b);
                        (self.sigma_at(space, ca, x.a, cb, x.b, r), ([ca, cb], r))
                    })
                    .reduce(|best, c| if c.0 > best.0 { c } else { best })
                    .expect("both fingers in cells");
                Best {
                    sigma,
                    refined: Some(refined),
                }
            }
            [Some(c), None] | [None, Some(c)] if !c.iter().any(|&c| space.is_escapable(c)) => {
                Best {
                    sigma: f64::NEG_INFINITY,
                    refined: None,
                }
            }
            _ => Best {
                sigma: x.separation(),
                refined: None,
            },
        })
    }

    /// σ*(x) and stretch-cage membership of a placement: point location,
    /// the ascent in its node (linear in the node's vertex count) and a
    /// look-up.
    ///
    /// A finger outside the box is already at a target: σ*(x) = \[x\] unless
    /// the other finger is shut in a bounded component (−∞).
    pub fn query<F: FreeSpace<D>>(
        &self,
        space: &F,
        x: &Placement<D>,
    ) -> Result<StretchAnswer, PlacementError> {
        let Best {
            sigma: node_sigma,
            refined,
        } = self.best(space, x)?;
        let separation = x.separation();
        let caged = node_sigma < separation - space.tolerance();
        Ok(StretchAnswer {
            separation,
            critical_distance: separation.min(node_sigma),
            node_critical_distance: node_sigma,
            caged,
            stretching_set: refined
                .filter(|_| caged)
                .map(|(_, r)| self.set[r as usize])
                .filter(|&s| s != NONE)
                .map(|s| s as usize),
        })
    }

    /// A stretching escape path: the ascent, then through refined nodes
    /// along edges no narrower than σ*(x), crossing each portal face at the
    /// placement that made the edge, and inside each node along skeleton
    /// edges, to a target.
    pub fn escape_path<F: FreeSpace<D>>(
        &self,
        space: &F,
        x: &Placement<D>,
    ) -> Result<StretchPath<D>, StretchPathError> {
        let Best {
            sigma: node_sigma,
            refined,
        } = self.best(space, x)?;
        let separation = x.separation();
        let level = separation.min(node_sigma);
        if level == f64::NEG_INFINITY {
            // A finger none of whose cells is escapable never leaves them
            // (a finger beyond the box, on no cell, is already out).
            let shut = |p: Point<D>| {
                let cells = space.cells_at(p);
                !cells.is_empty() && !cells.iter().any(|&c| space.is_escapable(c))
            };
            let fingers = [(Finger::A, x.a), (Finger::B, x.b)]
                .into_iter()
                .filter(|&(_, p)| shut(p))
                .map(|(f, _)| f)
                .collect();
            return Err(StretchPathError::ShutIn { fingers });
        }
        let Some(([ca, cb], _)) = refined else {
            return Ok(StretchPath {
                waypoints: vec![*x],
                min_separation: separation,
            });
        };
        let mut walk = Walk {
            space,
            map: self,
            level,
            state: State {
                cells: [ca, cb],
                points: [x.a, x.b],
            },
            waypoints: vec![*x],
            portals_of: {
                let mut of = vec![Vec::new(); space.cell_count()];
                for (p, portal) in space.portals().iter().enumerate() {
                    for &c in &portal.cells {
                        of[c].push(p);
                    }
                }
                of
            },
        };
        walk.ascend();
        walk.search();
        let min_separation = walk
            .waypoints
            .windows(2)
            .map(|w| move_minimum(&w[0], &w[1]))
            .fold(separation, f64::min);
        Ok(StretchPath {
            waypoints: walk.waypoints,
            min_separation,
        })
    }
}

/// The node [`StretchMap::best`] picks for a placement.
struct Best {
    /// σ* of its refined node; the placement's separation, or −∞ for a
    /// finger shut in, when a finger is outside the box.
    sigma: f64,
    /// The cells of both fingers and the refined node, when both are in
    /// the box.
    refined: Option<([usize; 2], u32)>,
}

/// The least separation along a straight move between two placements that
/// differ in one finger.
fn move_minimum<const D: usize>(x: &Placement<D>, y: &Placement<D>) -> f64 {
    if x.a == y.a {
        distance(x.a, closest_on_segment(x.a, x.b, y.b))
    } else if x.b == y.b {
        distance(x.b, closest_on_segment(x.b, x.a, y.a))
    } else {
        x.separation().min(y.separation())
    }
}

/// The descending sweep over edges `(weight, u, v)` sorted widest first,
/// where `v == total` is the target. Returns σ* of every refined node and
/// its group's root.
fn sweep(total: usize, edges: &[(f64, u32, u32)], tally: &Tally) -> (Vec<f64>, Vec<u32>) {
    let mut sets = DisjointSets::new(total + 1);
    // σ* at frozen roots; NaN at live ones.
    let mut sigma = vec![f64::NAN; total + 1];
    sigma[total] = f64::INFINITY;
    let mut i = 0;
    let mut joins: Vec<[usize; 2]> = Vec::new();
    let mut counted = 0;
    while i < edges.len() {
        let w = edges[i].0;
        let mut j = i;
        joins.clear();
        while j < edges.len() && edges[j].0 == w {
            let (_, u, v) = edges[j];
            let r = [sets.find(u as usize), sets.find(v as usize)];
            j += 1;
            if r[0] == r[1] {
                continue;
            }
            match (sigma[r[0]].is_nan(), sigma[r[1]].is_nan()) {
                (false, false) => {}
                (true, false) => sigma[r[0]] = w,
                (false, true) => sigma[r[1]] = w,
                (true, true) => joins.push(r),
            }
        }
        if !joins.is_empty() {
            // Live sets joined in this batch to a set frozen in it freeze
            // at w too, each a group of its own.
            let mut roots: Vec<usize> = joins.iter().flatten().copied().collect();
            roots.sort_unstable();
            roots.dedup();
            let at = |r: usize| roots.binary_search(&r).expect("a listed root");
            let mut adjacent = vec![Vec::new(); roots.len()];
            for jn in &joins {
                adjacent[at(jn[0])].push(at(jn[1]));
                adjacent[at(jn[1])].push(at(jn[0]));
            }
            let mut queue: VecDeque<usize> = (0..roots.len())
                .filter(|&l| !sigma[roots[l]].is_nan())
                .collect();
            while let Some(l) = queue.pop_front() {
                for &o in &adjacent[l] {
                    if sigma[roots[o]].is_nan() {
                        sigma[roots[o]] = w;
                        queue.push_back(o);
                    }
                }
            }
            for jn in &joins {
                let r = [sets.find(jn[0]), sets.find(jn[1])];
                if r[0] != r[1] && sigma[r[0]].is_nan() && sigma[r[1]].is_nan() {
                    sets.union(r[0], r[1]);
                }
            }
        }
        if j / TALLY_EDGES > i / TALLY_EDGES {
            tally.add(j - counted);
            counted = j;
        }
        i = j;
    }
    tally.add(edges.len() - counted);
    let root: Vec<u32> = (0..total).map(|x| sets.find(x) as u32).collect();
    let out = root
        .iter()
        .map(|&r| {
            let s = sigma[r as usize];
            if s.is_nan() {
                f64::NEG_INFINITY
            } else {
                s
            }
        })
        .collect();
    (out, root)
}

/// Where a stretching escape path is: the fingers' cells and points.
#[derive(Clone, Copy, Debug)]
struct State<const D: usize> {
    cells: [usize; 2],
    points: [Point<D>; 2],
}

/// Builds a stretching escape path at one level.
struct Walk<'a, const D: usize, F: FreeSpace<D>> {
    space: &'a F,
    map: &'a StretchMap<D>,
    level: f64,
    state: State<D>,
    waypoints: Vec<Placement<D>>,
    /// The portals of each cell.
    portals_of: Vec<Vec<usize>>,
}

/// Where a stretching escape path ends in the last node of its search.
#[derive(Clone, Copy)]
enum Goal {
    /// A skeleton vertex with a finger on the box wall.
    Vertex(usize),
    /// A local maximum, then one finger straight to the box wall.
    Leave,
}

/// A refined node on the search: its node and local index.
type Refined = (usize, u32);

/// How the search reached a refined node: from which, and through which
/// face placement (fingers' cells after the crossing and the points).
#[derive(Clone, Copy)]
struct Reached<const D: usize> {
    from: u32,
    /// For a portal crossing: the moving finger's cell before and after,
    /// the fixed finger's cell, and the face placement (moving, fixed).
    crossing: Option<(usize, usize, usize, Point<D>, Point<D>)>,
}

impl<const D: usize, F: FreeSpace<D>> Walk<'_, D, F> {
    fn push(&mut self) {
        let [a, b] = self.state.points;
        let x = Placement { a, b };
        if self.waypoints.last() != Some(&x) {
            self.waypoints.push(x);
        }
    }

    /// Moves finger `k` straight to `p`.
    fn move_to(&mut self, k: usize, p: Point<D>) {
        self.state.points[k] = p;
        self.push();
    }

    /// The ascent from the current placement to a vertex of its node.
    fn ascend(&mut self) {
        let State { cells, points } = self.state;
        let (p, q) = ascend(self.space, cells[0], points[0], cells[1], points[1]);
        self.move_to(0, self.space.cell_vertices(cells[0])[p]);
        self.move_to(1, self.space.cell_vertices(cells[1])[q]);
    }

    /// The node of a state and its skeleton vertex (the fingers sit at
    /// vertices of their cells: the nearest vertex of each is taken).
    fn vertex_of(&self, state: &State<D>) -> (usize, usize) {
        let [ca, cb] = state.cells;
        let find = |c: usize, p: Point<D>| {
            let v = self.space.cell_vertices(c);
            (0..v.len())
                .min_by(|&i, &j| distance(v[i], p).total_cmp(&distance(v[j], p)))
                .unwrap_or(0)
        };
        let (p, q) = (find(ca, state.points[0]), find(cb, state.points[1]));
        (node_index(ca, cb), node_vertex(self.space, ca, p, cb, q))
    }

    /// The refined nodes next to `r` at the level, with how to cross.
    fn neighbours(&self, r: Refined, out: &mut Vec<(Refined, Reached<D>)>, id: u32) {
        let space = self.space;
        let (node, l) = r;
        let (lo, hi) = node_cells(node);
        if self.map.split_of(node).is_some() {
            let local = Skeleton::of_node(space, lo, hi).refine();
            for &(x, y, w) in &local.saddles {
                if w >= self.level && (x == l || y == l) {
                    let o = if x == l { y } else { x };
                    out.push((
                        (node, o),
                        Reached {
                            from: id,
                            crossing: None,
                        },
                    ));
                }
            }
        }
        let portals = space.portals();
        for (moving, fixed) in [(lo, hi), (hi, lo)] {
            for &p in &self.portals_of[moving] {
                let to = portals[p].other(moving);
                let ring = portal_ring(space.portal_vertices(p).len());
                let mut scratch = Scratch::default();
                let balls = [
                    Ball::around(space.portal_vertices(p)),
                    Ball::around(space.cell_vertices(fixed)),
                ];
                let maxima: Vec<(usize, usize)> = face_maxima(
                    space,
                    p,
                    (&ring, fixed),
                    [&balls[0], &balls[1]],
                    &mut scratch,
                )
                .collect();
                for (rv, q) in maxima {
                    let a = space.portal_vertices(p)[rv];
                    let b = space.cell_vertices(fixed)[q];
                    if distance(a, b) < self.level {
                        continue;
                    }
                    let here = self.map.refined_at(space, moving, a, fixed, b);
                    if self.map.node_of_refined(here, self.nodes()) != r {
                        continue;
                    }
                    let there = self.map.refined_at(space, to, a, fixed, b);
                    out.push((
                        self.map.node_of_refined(there, self.nodes()),
                        Reached {
                            from: id,
                            crossing: Some((moving, to, fixed, a, b)),
                        },
                    ));
                }
            }
        }
    }

    fn nodes(&self) -> usize {
        let m = self.space.cell_count();
        m * (m + 1) / 2
    }

    /// A target vertex of refined node `r` at the level, if any, or
    /// [`Goal::Leave`] for a node that leaves at its peak.
    fn target_in(&self, r: Refined) -> Option<Goal> {
        let (node, l) = r;
        if self.map.leaves_at_peak(node) {
            return Some(Goal::Leave);
        }
        let (lo, hi) = node_cells(node);
        let s = Skeleton::of_node(self.space, lo, hi);
        let local = s.refine();
        (0..s.len())
            .find(|&v| {
                let (p, q) = s.split(v);
                local.of(v) == l
                    && local.f[v] >= self.level
                    && ((self.space.is_escapable(hi) && self.space.on_box_wall(s.va[p]))
                        || (self.space.is_escapable(lo) && self.space.on_box_wall(s.vb[q])))
            })
            .map(Goal::Vertex)
    }

    /// Breadth-first search over refined nodes at the level from the
    /// current one to one holding a target vertex, then the motion.
    fn search(&mut self) {
        let (node, v) = self.vertex_of(&self.state);
        let start_id = self.map.refined_of_vertex(node, v);
        let start = self.map.node_of_refined(start_id, self.nodes());
        let mut seen = std::collections::HashSet::new();
        let mut found: Vec<(Refined, Reached<D>)> = vec![(
            start,
            Reached {
                from: NONE,
                crossing: None,
            },
        )];
        seen.insert(start);
        let mut queue = VecDeque::from([0u32]);
        let mut end = None;
        let mut next = Vec::new();
        while let Some(i) = queue.pop_front() {
            let r = found[i as usize].0;
            if let Some(t) = self.target_in(r) {
                end = Some((i, t));
                break;
            }
            next.clear();
            self.neighbours(r, &mut next, i);
            for &(o, reached) in &next {
                if seen.insert(o) {
                    queue.push_back(found.len() as u32);
                    found.push((o, reached));
                }
            }
        }
        let (mut i, t) = end.expect("a refined node at σ*(x) reaches a target at that level");
        let mut chain = vec![];
        while i != NONE {
            chain.push(found[i as usize].1);
            i = found[i as usize].1.from;
        }
        chain.reverse();
        for reached in chain.iter().skip(1) {
            // A saddle needs no move of its own: the skeleton walk to the
            // next crossing goes over it.
            let Some((moving, to, fixed, a, b)) = reached.crossing else {
                continue;
            };
            // To the vertex the face placement ascends to here, back down
            // that ascent to the face placement, across, and up the ascent
            // on the other side.
            let (pm, qf) = ascend(self.space, moving, a, fixed, b);
            let here = node_vertex(self.space, moving, pm, fixed, qf);
            let (first, _) = self.skeleton_walk(Some(here));
            let km = if moving <= fixed { first } else { 1 - first };
            let kf = 1 - km;
            self.move_to(kf, b);
            self.move_to(km, a);
            self.state.cells[km] = to;
            let (pt, qt) = ascend(self.space, to, a, fixed, b);
            self.move_to(km, self.space.cell_vertices(to)[pt]);
            self.move_to(kf, self.space.cell_vertices(fixed)[qt]);
        }
        match t {
            Goal::Vertex(t) => {
                self.skeleton_walk(Some(t));
            }
            Goal::Leave => self.leave(),
        }
    }

    /// From the current vertex of a node that leaves at its peak: up the
    /// skeleton to a local maximum, then one finger straight to the box
    /// wall as [`leaving`] finds.
    fn leave(&mut self) {
        let (first, v) = self.skeleton_walk(None);
        let [ca, cb] = self.state.cells;
        let (lo, hi) = (ca.min(cb), ca.max(cb));
        let s = Skeleton::of_node(self.space, lo, hi);
        let (k, end) = leaving(self.space, &s, [lo, hi], v)
            .expect("every local maximum of a node that leaves at its peak leaves");
        self.move_to(if k == 0 { first } else { 1 - first }, end);
    }

    /// Walks the current node's skeleton at the level from the current
    /// vertex to vertex `goal` (in node orientation), or with `None` to the
    /// nearest local maximum, by breadth-first search; swap edges of a
    /// diagonal node relabel the fingers. Returns the finger (0 or 1) at
    /// the lower cell's vertex of the vertex reached, and that vertex.
    fn skeleton_walk(&mut self, goal: Option<usize>) -> (usize, usize) {
        let [ca, cb] = self.state.cells;
        let (lo, hi) = (ca.min(cb), ca.max(cb));
        let s = Skeleton::of_node(self.space, lo, hi);
        let (_, start) = self.vertex_of(&self.state);
        // Finger in the node's lower cell: 0 when ca is lower (or equal).
        let mut first = if ca <= cb { 0 } else { 1 };
        if goal == Some(start) {
            return (first, start);
        }
        let n = s.len();
        let mut adjacent: Vec<Vec<u32>> = vec![Vec::new(); n];
        let level = self.level;
        s.for_each_edge(|u, v, _, _, w| {
            if w.value() >= level {
                adjacent[u].push(v as u32);
                adjacent[v].push(u as u32);
            }
        });
        // The ascent steps the refinement joined vertices by (one finger's
        // straight move each, never below its start's separation).
        let (mut f, mut has_up, mut maxima, mut climbs) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        s.separations_into(&mut f);
        s.local_maxima(&f, &mut has_up, &mut maxima, &mut climbs);
        for &(u, v) in &climbs {
            if f[u as usize] >= level {
                adjacent[u as usize].push(v);
                adjacent[v as usize].push(u);
            }
        }
        let is_goal = |v: usize| goal.map_or_else(|| maxima.contains(&v), |g| g == v);
        let mut prev = vec![NONE; n];
        prev[start] = start as u32;
        let mut queue = VecDeque::from([start]);
        let mut reached = None;
        while let Some(u) = queue.pop_front() {
            if is_goal(u) {
                reached = Some(u);
                break;
            }
            for &v in &adjacent[u] {
                if prev[v as usize] == NONE {
                    prev[v as usize] = u as u32;
                    queue.push_back(v as usize);
                }
            }
        }
        let goal =
            reached.expect("vertices of one refined node are joined on the skeleton at its level");
        let mut route = vec![goal];
        while *route.last().expect("nonempty") != start {
            let u = *route.last().expect("nonempty");
            route.push(prev[u] as usize);
        }
        route.reverse();
        for w in route.windows(2) {
            let ((p0, q0), (p1, q1)) = (s.split(w[0]), s.split(w[1]));
            if s.diagonal && p0 == q1 && q0 == p1 && p0 != p1 {
                first = 1 - first;
            } else if p0 != p1 {
                self.move_to(first, s.va[p1]);
            } else {
                self.move_to(1 - first, s.vb[q1]);
            }
        }
        (first, goal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(lo: [f64; 2], side: f64) -> Vec<Point<2>> {
        vec![
            lo,
            [lo[0] + side, lo[1]],
            [lo[0] + side, lo[1] + side],
            [lo[0], lo[1] + side],
        ]
    }

    const SIDES: [[u32; 2]; 4] = [[0, 1], [1, 2], [2, 3], [3, 0]];

    /// Both fingers in the square [0, 3]²: for s > 3 a placement with
    /// |a − b| ≥ s has both |dx| and |dy| positive (each is at most 3), so
    /// the sign of dx·dy splits it into the NE–SW and NW–SE classes (each
    /// one placement up to swapping the fingers), peaking at the diagonal
    /// 3√2. At s = 3 they meet: a at a corner, b sliding along the far side
    /// keeps distance 3. So two refined nodes and one saddle of weight 3.
    #[test]
    fn a_square_node_splits_into_its_two_diagonals() {
        let w = square([0.0, 0.0], 3.0);
        let s = Skeleton {
            va: &w,
            vb: &w,
            ea: &SIDES,
            eb: &SIDES,
            diagonal: true,
        };
        let local = s.refine();
        assert_eq!(local.births.len(), 2);
        for &b in &local.births {
            assert!((local.f[b as usize] - 18f64.sqrt()).abs() < 1e-12);
        }
        assert_eq!(local.saddles.len(), 1);
        assert!((local.saddles[0].2 - 3.0).abs() < 1e-12);
        // Opposite corners of one diagonal share a refined node, swapped
        // or not; the two diagonals differ.
        let ne_sw = local.of(s.index(2, 0));
        assert_eq!(local.of(s.index(0, 2)), ne_sw);
        assert_ne!(local.of(s.index(1, 3)), ne_sw);
        assert_eq!(local.of(s.index(3, 1)), local.of(s.index(1, 3)));
    }

    /// Two unit squares far apart: D = W_i − W_j is a small square far from
    /// the origin, whose distance from the origin has one maximum on its
    /// boundary: one refined node, no saddle.
    #[test]
    fn distant_cells_stay_one_refined_node() {
        let (wa, wb) = (square([0.0, 0.0], 1.0), square([10.0, 3.0], 1.0));
        let s = Skeleton {
            va: &wa,
            vb: &wb,
            ea: &SIDES,
            eb: &SIDES,
            diagonal: false,
        };
        let local = s.refine();
        assert_eq!(local.births.len(), 1);
        assert!(local.of_vertex.is_empty() && local.saddles.is_empty());
        // The peak is the widest vertex pair: (0, 0) against (11, 4).
        assert_eq!(local.births[0] as usize, s.index(0, 2));
    }

    /// The sweep on a hand-made graph (node 5 is the target): node 0 meets
    /// the target at 5; nodes 1 and 2 join it only at 4, in one batch, so
    /// both freeze at 4, each a group of its own; nodes 3 and 4 never reach
    /// it (σ* = −∞) and form one group.
    #[test]
    fn the_sweep_freezes_at_the_first_target_meeting() {
        let edges: [(f64, u32, u32); 4] = [(5.0, 0, 5), (4.0, 0, 1), (4.0, 1, 2), (3.5, 3, 4)];
        let mut sorted = edges.to_vec();
        sorted.sort_by(|x, y| y.0.total_cmp(&x.0));
        let (sigma, root) = sweep(5, &sorted, &Tally::default());
        assert_eq!(&sigma[..3], &[5.0, 4.0, 4.0]);
        assert_eq!(sigma[3], f64::NEG_INFINITY);
        assert_eq!(sigma[4], f64::NEG_INFINITY);
        assert!(root[0] != root[1] && root[1] != root[2] && root[0] != root[2]);
        assert_eq!(root[3], root[4]);
    }

    /// Narrow and wide vertex maps, one after another, give back every
    /// local index; a node of 257 refined nodes is stored wide.
    #[test]
    fn vertex_maps_give_back_every_local_index() {
        let mut maps = VertexMaps::default();
        let lists: Vec<(Vec<u32>, usize)> = vec![
            ((0..40).map(|v| v % 3).collect(), 3),
            ((0..600).map(|v| (v * 7) % 257).collect(), 257),
            ((0..300).map(|v| 255 - v % 256).collect(), 256),
            ((0..5).collect(), 300),
        ];
        let mut stored = Vec::new();
        for (of_vertex, refined) in &lists {
            let map = VertexMap::new(of_vertex.clone(), *refined);
            assert_eq!(matches!(map, VertexMap::Wide(_)), *refined > 256);
            stored.push(maps.push(&map));
        }
        for ((of_vertex, _), &(at, wide)) in lists.iter().zip(&stored) {
            for (v, &l) in of_vertex.iter().enumerate() {
                assert_eq!(maps.get(at, wide, v), l);
            }
        }
    }

    /// The local maxima by the definition: every skeleton edge of
    /// `for_each_edge` visited, none skipped.
    fn maxima_by_definition<const D: usize>(s: &Skeleton<'_, D>, f: &[f64]) -> Vec<usize> {
        let key_above = |u: usize, v: usize| f[u] > f[v] || (f[u] == f[v] && u > v);
        let mut has_up = vec![false; s.len()];
        s.for_each_edge(|u, v, up0, up1, _| {
            has_up[u] |= up0 && key_above(v, u);
            has_up[v] |= up1 && key_above(u, v);
        });
        (0..s.len()).filter(|&v| !has_up[v]).collect()
    }

    /// Random point sets with every pair joined (and grids, with ties of
    /// separation; some with loops), as both kinds of node: the
    /// written-out local maxima are those of the definition.
    #[test]
    fn local_maxima_match_their_definition() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
        let mut split = 0;
        for trial in 0..300 {
            let grid = trial % 3 == 0;
            let mut cell = |n: usize| -> Vec<Point<3>> {
                (0..n)
                    .map(|_| {
                        std::array::from_fn(|_| {
                            if grid {
                                rng.random_range(0..3) as f64
                            } else {
                                rng.random_range(-1.0..1.0)
                            }
                        })
                    })
                    .collect()
            };
            let (va, vb) = (cell(2 + trial % 6), cell(1 + trial % 5));
            // Some with an edge from each vertex to itself, which joins no
            // two vertices.
            let loops = trial % 4 == 1;
            let all_pairs = |n: usize| -> Vec<[u32; 2]> {
                let from = |i| if loops { i } else { i + 1 };
                (0..n as u32)
                    .flat_map(|i| (from(i)..n as u32).map(move |j| [i, j]))
                    .collect()
            };
            let (ea, eb) = (all_pairs(va.len()), all_pairs(vb.len()));
            for diagonal in [false, true] {
                let s = Skeleton {
                    va: &va,
                    vb: if diagonal { &va } else { &vb },
                    ea: &ea,
                    eb: if diagonal { &ea } else { &eb },
                    diagonal,
                };
                let mut f = Vec::new();
                s.separations_into(&mut f);
                let (mut has_up, mut got, mut climbs) = (Vec::new(), Vec::new(), Vec::new());
                s.local_maxima(&f, &mut has_up, &mut got, &mut climbs);
                // With every vertex pair an edge, every ascent step is one.
                assert!(climbs.is_empty(), "trial {trial}");
                assert_eq!(got, maxima_by_definition(&s, &f), "trial {trial}");
                split += usize::from(got.len() > 1);
            }
        }
        // Nodes with several maxima were among them.
        assert!(split > 20, "{split}");
    }

    /// The separations of `s` and its local maxima.
    fn separations_and_maxima(s: &Skeleton<'_, 3>) -> (Vec<f64>, Vec<usize>) {
        let mut f = Vec::new();
        s.separations_into(&mut f);
        let (mut has_up, mut got, mut climbs) = (Vec::new(), Vec::new(), Vec::new());
        s.local_maxima(&f, &mut has_up, &mut got, &mut climbs);
        (f, got)
    }

    /// Wherever `lone_peak` answers, `local_maxima` finds that vertex and no
    /// other, and it is the strictly widest: over point clouds far apart,
    /// near and overlapping, on a grid (ties: aligned cubes have four
    /// widest pairs), with repeated points, far from the origin, and with
    /// every vertex pair an edge or only a ring of edges.
    #[test]
    fn a_lone_peak_is_the_only_local_maximum() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
        let (mut shown, mut lone, mut trials) = (0, 0, 0);
        for trial in 0..4000 {
            let grid = trial % 5 == 0;
            let far = [0.0, 1e3, 1e6][trial % 3];
            let gap = [0.0, 0.5, 1.0, 2.0, 4.0, 10.0, 100.0][trial % 7];
            let dir: Point<3> = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let mut cell = |n: usize, shift: f64| -> Vec<Point<3>> {
                let mut pts: Vec<Point<3>> = (0..n)
                    .map(|_| {
                        std::array::from_fn(|i| {
                            let c = if grid {
                                rng.random_range(0..2) as f64
                            } else {
                                rng.random_range(-1.0..1.0) * [1.0, 0.3, 0.05][i]
                            };
                            far + shift * dir[i] + c
                        })
                    })
                    .collect();
                if trial % 11 == 0 {
                    pts.push(pts[0]);
                }
                pts
            };
            let (va, vb) = (cell(1 + trial % 8, 0.0), cell(1 + trial % 6, gap));
            let edges = |n: usize| -> Vec<[u32; 2]> {
                if trial % 2 == 0 {
                    (0..n as u32)
                        .flat_map(|i| (i + 1..n as u32).map(move |j| [i, j]))
                        .collect()
                } else {
                    (1..n as u32).map(|i| [i - 1, i]).collect()
                }
            };
            let (ea, eb) = (edges(va.len()), edges(vb.len()));
            let s = Skeleton {
                va: &va,
                vb: &vb,
                ea: &ea,
                eb: &eb,
                diagonal: false,
            };
            let (f, got) = separations_and_maxima(&s);
            let mut has_up = Vec::new();
            trials += 1;
            lone += usize::from(got.len() == 1);
            let (ba, bb) = (Ball::around(&va), Ball::around(&vb));
            if let Some(v) = s.lone_peak(&ba, &bb, &mut has_up) {
                shown += 1;
                assert_eq!(got, [v], "trial {trial}");
                assert!((0..f.len()).all(|u| u == v || f[u] < f[v]), "trial {trial}");
                assert_eq!(s.separation(v), f[v]);
            }
        }
        // It answers for most nodes with one maximum, not for all.
        assert!(
            shown > trials / 4 && shown < lone,
            "{shown} of {lone} of {trials}"
        );
        // Two unit cubes side by side, aligned: four widest pairs of equal
        // separation, each a local maximum.
        let cube: Vec<Point<3>> = (0..8)
            .map(|i| [(i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2 & 1) as f64])
            .collect();
        let edges: Vec<[u32; 2]> = (0..8u32)
            .flat_map(|i| [1, 2, 4].map(|b| [i, i ^ b]))
            .filter(|[i, j]| i < j)
            .collect();
        let other: Vec<Point<3>> = cube.iter().map(|p| [p[0] + 3.0, p[1], p[2]]).collect();
        let s = Skeleton {
            va: &cube,
            vb: &other,
            ea: &edges,
            eb: &edges,
            diagonal: false,
        };
        let (_, got) = separations_and_maxima(&s);
        let mut has_up = Vec::new();
        assert_eq!(got.len(), 4);
        let balls = (Ball::around(&cube), Ball::around(&other));
        assert_eq!(s.lone_peak(&balls.0, &balls.1, &mut has_up), None);
        // Moved along the diagonal instead, only the far corners (0, 0, 0)
        // and (4, 4, 4) form a local maximum (every a − b points into the
        // negative octant), and it is shown so.
        let other: Vec<Point<3>> = cube.iter().map(|p| p.map(|c| c + 3.0)).collect();
        let s = Skeleton { vb: &other, ..s };
        assert_eq!(separations_and_maxima(&s).1, [s.index(0, 7)]);
        let bb = Ball::around(&other);
        assert_eq!(s.lone_peak(&balls.0, &bb, &mut has_up), Some(s.index(0, 7)));
    }

    /// Finger a at the origin, b at `vb` with edges `eb` only.
    fn from_origin<'a>(vb: &'a [Point<3>], eb: &'a [[u32; 2]]) -> Skeleton<'a, 3> {
        const ORIGIN: [Point<3>; 1] = [[0.0; 3]];
        Skeleton {
            va: &ORIGIN,
            vb,
            ea: &[],
            eb,
            diagonal: false,
        }
    }

    #[test]
    fn the_ascent_climbs_where_an_edge_is_missing() {
        // Finger a at the origin, b in the triangle (1, 0), (3, 0), (1, 1)
        // whose edge list has only its side (1, 0)–(1, 1), as a sliver
        // cell's may lack sides: along the skeleton b at (1, 1) is a peak
        // beside the true one at (3, 0), but b's straight move from (1, 1)
        // to (3, 0) only widens the grasp, so the two are one refined node.
        let vb = [[1.0, 0.0, 0.0], [3.0, 0.0, 0.0], [1.0, 1.0, 0.0]];
        let s = from_origin(&vb, &[[0, 2]]);
        let mut f = Vec::new();
        s.separations_into(&mut f);
        let (mut has_up, mut got, mut climbs) = (Vec::new(), Vec::new(), Vec::new());
        s.local_maxima(&f, &mut has_up, &mut got, &mut climbs);
        assert_eq!(got, vec![1]);
        assert_eq!(climbs, vec![(2, 1)]);
        let local = s.refine();
        assert_eq!(local.births, vec![1]);
        assert!(local.saddles.is_empty());
        // Without the ascent, (1, 1) would head a refined node of its own.
        assert_eq!(maxima_by_definition(&s, &f), vec![1, 2]);
    }

    #[test]
    fn an_ascent_step_joins_its_start_to_a_peak_above_a_saddle() {
        // b in the triangle (-3, 1), (3.5, 1), (-2, 0.5) with only its side
        // 0–1 (nearest the origin at separation 1): two peaks, (3.5, 1) and
        // (-3, 1), meet at that side's saddle 1, and (-2, 0.5) reaches
        // (-3, 1) by b's straight move, at its own separation √4.25 > 1, so
        // it is in that peak's refined node.
        let vb = [[-3.0, 1.0, 0.0], [3.5, 1.0, 0.0], [-2.0, 0.5, 0.0]];
        let s = from_origin(&vb, &[[0, 1]]);
        let local = s.refine();
        assert_eq!(local.births, vec![1, 0]);
        assert_eq!(local.of_vertex, vec![1, 0, 1]);
        assert_eq!(local.saddles, vec![(0, 1, 1.0)]);
    }
}
