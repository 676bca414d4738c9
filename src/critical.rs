//! Critical distances of all nodes (§IV, eq. 2) and the cage-set groups, by
//! one Kruskal sweep over the edges in ascending weight.
//!
//! δ*_ν = min over node paths from an escapable node to ν of the largest
//! edge weight on the path. The escapable nodes hold a placement with both
//! fingers at one point in the unbounded free component: the diagonal nodes
//! W_k × W_k, and the nodes of two cells at most the tolerance apart
//! ([`FreeSpace::coincident_pairs`]), with or without a portal between
//! them; they start at 0. Nodes never reached keep δ* = ∞: one finger is
//! shut in a bounded component (inside a hole or cavity).
//!
//! A minimax path lies on a minimum spanning forest, so δ*_ν is the weight
//! at which Kruskal's algorithm first joins ν to an escapable node. The
//! sweep keeps a union–find over nodes whose sets are *live* (not yet joined
//! to an escapable node) or *frozen*. The sources start frozen at 0. An edge
//! of weight w joining a live set to a frozen one freezes the live set at
//! δ* = w; an edge joining two live sets merges them. Frozen sets never
//! merge again, so each frozen set is a *group*: nodes with a common δ* > 0
//! joined by edges lighter than it. Edges of exactly equal weight are taken
//! as one batch, every endpoint's set found before any changes: the live
//! sets a batch joins to a frozen one each freeze at w as groups of their
//! own (they are joined only by edges of weight w, not lighter), and live
//! sets it joins only to each other merge. Sets still live at the end are
//! the unreached nodes, grouped by connectivity.
//!
//! Alongside, every set is a tree of [`Step`]s (the critical-path tree): on
//! a merge the smaller tree is re-rooted at the edge's endpoint and hung on
//! the other; on freezing, the set's tree is re-rooted at the freezing
//! edge's endpoint and hung on the frozen side. Every step crosses an edge
//! no heavier than the node's δ*, and leads to a node frozen earlier or in
//! the same batch, so following steps reaches an escapable node along a
//! path whose heaviest edge is δ*.
//!
//! The sweep is one thread's work. While it runs, another core sorts the
//! edge buckets ahead of it ([`CriticalDistances::sort_and_search`]), then
//! bounds the distance between the two cells' walls of node after node, for
//! the cage sets' wall test ([`crate::cage::CageMap::new`]), and stops when
//! the sweep does.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::free_space::{FreeSpace, Portal};
use crate::graph::{node_cells, node_count, node_index, Bucketed, Edge, Graph};

/// How the search reached a node: from `from` through `portal`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step {
    pub from: u32,
    pub portal: u32,
}

const NONE: u32 = u32::MAX;

/// Marks a union–find root whose set is frozen.
const FROZEN: u32 = 1 << 31;
/// How many edges ahead of the sweep the endpoints' entries are prefetched.
const AHEAD: usize = 8;
/// Batches with up to this many joins of live sets resolve their freezes
/// by rescanning; larger ones by a search over the sets they join.
const SMALL_BATCH: usize = 32;
/// Crossings held between the two prefetch stages and the edge's turn:
/// more than the 2·[`AHEAD`] + 1 edges from the first stage to the turn.
const RING: usize = 32;

/// One node's entry, 16 bytes (four to a cache line, never straddling
/// one): everything a query reads, and the escape step.
///
/// During the sweep the entry is also the node's union–find state, so each
/// endpoint of an edge costs one cache line: `tag` is the link (the node
/// itself at a root, marked [`FROZEN`] when frozen); `value` is δ* at a
/// frozen root and `size << 32 | lightest` at a live root.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(crate) struct NodeState {
    /// δ*_ν's bits (after the sweep).
    value: u64,
    /// The node's cage set, `NO_SET` when it holds no caged placement
    /// (filled in by [`crate::cage::CageMap::new`]; until then, after the
    /// sweep, the bits of an f32 bound on its group's lightest edge).
    tag: u32,
    /// `portal << 1 | side`: the finger in the node's lower (side 0) or
    /// higher (side 1) cell crosses `portal`; `NONE` at a tree root.
    step: u32,
}

impl NodeState {
    /// δ*_ν.
    pub(crate) fn delta(&self) -> f64 {
        f64::from_bits(self.value)
    }

    /// The node's cage set, or [`NO_SET`].
    pub(crate) fn set(&self) -> u32 {
        self.tag
    }

    pub(crate) fn set_set(&mut self, set: u32) {
        self.tag = set;
    }

    /// Until the cage sets are built: at least the weight of the lightest
    /// internal edge of the node's group (∞ for a lone node).
    pub(crate) fn lightest_bound(&self) -> f32 {
        f32::from_bits(self.tag)
    }
}

/// No cage set.
pub(crate) const NO_SET: u32 = u32::MAX;

/// Each node's group, for [`crate::cage::CageMap::new`].
pub(crate) struct Groups {
    /// The group's least node (its representative), for every node.
    pub(crate) root: Vec<u32>,
    /// At a root: the position in [`Graph::edges`] of the group's lightest
    /// internal edge, `u32::MAX` for a lone node.
    pub(crate) lightest: Vec<u32>,
    /// For the first nodes (as many as were reached while the sweep ran),
    /// a lower bound on the distance between the two cells' walls.
    pub(crate) wall_gaps: Vec<f32>,
}

/// δ*_ν for every node, the critical-path tree, and (until the cage sets
/// are built from it) each node's group.
pub struct CriticalDistances {
    nodes: Vec<NodeState>,
    portals: Vec<[u32; 2]>,
    groups: Option<Groups>,
}

#[inline(always)]
fn prefetch<T>(slice: &[T], i: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(x) = slice.get(i) {
        // SAFETY: a prefetch has no effect on memory; the address is valid.
        unsafe {
            core::arch::x86_64::_mm_prefetch::<{ core::arch::x86_64::_MM_HINT_T0 }>(
                (x as *const T).cast(),
            )
        };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (slice, i);
}

/// The step code for a node whose finger in `moving` crosses `portal` while
/// the other stays in `fixed`.
fn step_code(portal: u32, moving: u32, fixed: u32) -> u32 {
    portal << 1 | (moving > fixed) as u32
}

/// The node a step leads to, and the step back from there.
fn follow(portals: &[[u32; 2]], node: u32, code: u32) -> (u32, u32) {
    let (lo, hi) = node_cells(node as usize);
    let portal = code >> 1;
    let (moving, fixed) = if code & 1 == 0 { (lo, hi) } else { (hi, lo) };
    let [a, b] = portals[portal as usize];
    let to = if a as usize == moving { b } else { a };
    let fixed = fixed as u32;
    (
        node_index(to as usize, fixed as usize) as u32,
        step_code(portal, to, fixed),
    )
}

/// One edge of the sweep: the nodes it joins and, for each, the cell whose
/// finger crosses the portal.
#[derive(Clone, Copy, Default)]
struct Crossing {
    pos: u32,
    portal: u32,
    cell: u32,
    moving: [u32; 2],
    node: [u32; 2],
}

/// A batch edge that joins two live sets (their roots before the batch).
#[derive(Clone, Copy)]
struct Join {
    c: Crossing,
    root: [u32; 2],
    done: bool,
}

/// The sweep's state. The union–find lives in the node table rather than
/// in [`crate::union_find::DisjointSets`], for speed: the frozen mark and
/// the set's size and lightest edge share the link's cache line, so a lone
/// node costs one memory access and can be prefetched; links are joined
/// towards the smaller index as there, so every link points at or below
/// its node and one ascending pass resolves all roots at the end.
struct Sweep<'a> {
    portals: &'a [[u32; 2]],
    /// As [`Graph::id_shift`].
    shift: u32,
    nodes: Vec<NodeState>,
    /// Lightest internal edge of frozen sets of more than one node, at
    /// their roots.
    lightest: Vec<u32>,
    joins: Vec<Join>,
}

fn live_root(size: u32, lightest: u32) -> u64 {
    (size as u64) << 32 | lightest as u64
}

impl<'a> Sweep<'a> {
    /// Every node alone and live, except the escapable ones of `space`
    /// (diagonal nodes and [`FreeSpace::coincident_pairs`]), frozen at 0.
    fn new<const D: usize, F: FreeSpace<D>>(
        space: &F,
        portals: &'a [[u32; 2]],
        shift: u32,
    ) -> Self {
        let m = space.cell_count();
        let n = node_count(m);
        let mut sweep = Sweep {
            portals,
            shift,
            nodes: (0..n as u32)
                .map(|v| NodeState {
                    value: live_root(1, NONE),
                    tag: v,
                    step: NONE,
                })
                .collect(),
            lightest: vec![NONE; n],
            joins: Vec::new(),
        };
        for k in 0..m {
            if space.is_escapable(k) {
                let v = node_index(k, k) as u32;
                sweep.freeze(v, 0.0);
            }
        }
        for (i, j) in space.coincident_pairs() {
            sweep.freeze(node_index(i, j) as u32, 0.0);
        }
        sweep
    }

    fn crossing(&self, pos: usize, e: &Edge) -> Crossing {
        let (p, k) = e.portal_and_cell(self.shift);
        let [a, b] = self.portals[p];
        let k = k as u32;
        Crossing {
            pos: pos as u32,
            portal: p as u32,
            cell: k,
            moving: [a, b],
            node: [
                node_index(a as usize, k as usize) as u32,
                node_index(b as usize, k as usize) as u32,
            ],
        }
    }

    fn find(&mut self, mut x: u32) -> u32 {
        loop {
            let p = self.nodes[x as usize].tag & !FROZEN;
            if p == x {
                return x;
            }
            let g = self.nodes[p as usize].tag & !FROZEN;
            if g == p {
                return p;
            }
            // Path halving; g is a plain link (p is not a root).
            self.nodes[x as usize].tag = g;
            x = g;
        }
    }

    fn frozen(&self, root: u32) -> bool {
        self.nodes[root as usize].tag & FROZEN != 0
    }

    /// Freezes live root `root` at δ* = `w`.
    fn freeze(&mut self, root: u32, w: f64) {
        let r = &mut self.nodes[root as usize];
        let lightest = r.value as u32;
        if lightest != NONE {
            self.lightest[root as usize] = lightest;
        }
        r.value = w.to_bits();
        r.tag = root | FROZEN;
    }

    /// Re-roots `x`'s tree at `x` and gives `x` the step `code`.
    fn reroot(&mut self, x: u32, code: u32) {
        let (mut at, mut carry) = (x, code);
        loop {
            let old = self.nodes[at as usize].step;
            self.nodes[at as usize].step = carry;
            if old == NONE {
                return;
            }
            (at, carry) = follow(self.portals, at, old);
        }
    }

    /// Hangs endpoint `s` of `c`'s tree on the other endpoint.
    fn hang_tree(&mut self, c: &Crossing, s: usize) {
        let code = step_code(c.portal, c.moving[s], c.cell);
        self.reroot(c.node[s], code);
    }

    /// Merges the live sets of roots `r` joined by `c`: the smaller tree
    /// hangs on the larger; the smaller root is kept.
    fn merge(&mut self, c: &Crossing, r: [u32; 2]) {
        let [v0, v1] = r.map(|x| self.nodes[x as usize].value);
        let (s0, s1) = ((v0 >> 32) as u32, (v1 >> 32) as u32);
        self.hang_tree(c, if s0 <= s1 { 0 } else { 1 });
        let lightest = (v0 as u32).min(v1 as u32).min(c.pos);
        let (keep, gone) = (r[0].min(r[1]), r[0].max(r[1]));
        self.nodes[gone as usize].tag = keep;
        self.nodes[keep as usize].value = live_root(s0 + s1, lightest);
    }

    /// An edge taken on its own: no other edge has its weight.
    fn single(&mut self, c: &Crossing, w: f64) {
        let r = [self.find(c.node[0]), self.find(c.node[1])];
        if r[0] == r[1] {
            return;
        }
        match (self.frozen(r[0]), self.frozen(r[1])) {
            (true, true) => {}
            (false, true) => {
                self.freeze(r[0], w);
                self.hang_tree(c, 0);
            }
            (true, false) => {
                self.freeze(r[1], w);
                self.hang_tree(c, 1);
            }
            (false, false) => self.merge(c, r),
        }
    }

    /// A batch of edges of one weight, from position `start`. Joins of a
    /// live set to a frozen one freeze it at once (freezing changes no
    /// root, so every set found is still the one from before the batch);
    /// joins of two live sets wait until every freeze the batch makes is
    /// known, and merge only sets left live.
    fn batch(&mut self, start: usize, batch: &[Edge]) {
        let w = batch[0].weight();
        let mut joins = std::mem::take(&mut self.joins);
        joins.clear();
        for (i, e) in batch.iter().enumerate() {
            let c = self.crossing(start + i, e);
            let root = [self.find(c.node[0]), self.find(c.node[1])];
            if root[0] == root[1] {
                continue;
            }
            match (self.frozen(root[0]), self.frozen(root[1])) {
                (true, true) => {}
                (false, true) => {
                    self.freeze(root[0], w);
                    self.hang_tree(&c, 0);
                }
                (true, false) => {
                    self.freeze(root[1], w);
                    self.hang_tree(&c, 1);
                }
                (false, false) => joins.push(Join {
                    c,
                    root,
                    done: false,
                }),
            }
        }
        if !joins.is_empty() {
            // Live sets joined to sets frozen in this batch freeze too.
            if joins.len() <= SMALL_BATCH {
                let mut changed = true;
                while changed {
                    changed = false;
                    for j in joins.iter_mut().filter(|j| !j.done) {
                        let f = j.root.map(|r| self.frozen(r));
                        if f[0] != f[1] {
                            let s = f[0] as usize;
                            self.freeze(j.root[s], w);
                            self.hang_tree(&j.c, s);
                            j.done = true;
                            changed = true;
                        }
                    }
                }
            } else {
                self.freeze_reached(&mut joins, w);
            }
            // The rest join live sets only to each other (they merge), or
            // sets frozen in this batch.
            for j in joins.iter().filter(|j| !j.done) {
                let r = [self.find(j.c.node[0]), self.find(j.c.node[1])];
                if r[0] != r[1] && !self.frozen(r[0]) {
                    self.merge(&j.c, r);
                }
            }
        }
        self.joins = joins;
    }

    /// The freezes of a large batch, by a breadth-first search from the
    /// frozen sets over the sets the batch joins.
    fn freeze_reached(&mut self, joins: &mut [Join], w: f64) {
        let mut roots: Vec<u32> = joins.iter().flat_map(|j| j.root).collect();
        roots.sort_unstable();
        roots.dedup();
        let local = |r: u32| roots.binary_search(&r).expect("listed root");
        // (join, side leading into the set reached)
        let mut adjacent: Vec<Vec<(usize, usize)>> = vec![Vec::new(); roots.len()];
        for (i, j) in joins.iter().enumerate() {
            adjacent[local(j.root[0])].push((i, 1));
            adjacent[local(j.root[1])].push((i, 0));
        }
        let mut seen: Vec<bool> = roots.iter().map(|&r| self.frozen(r)).collect();
        let mut queue: VecDeque<usize> = (0..roots.len()).filter(|&l| seen[l]).collect();
        while let Some(l) = queue.pop_front() {
            for &(i, s) in &adjacent[l] {
                let j = &mut joins[i];
                j.done = true;
                let o = local(j.root[s]);
                if !seen[o] {
                    seen[o] = true;
                    self.freeze(j.root[s], w);
                    let c = j.c;
                    self.hang_tree(&c, s);
                    queue.push_back(o);
                }
            }
        }
    }

    /// Takes `edges`, which follow every edge taken so far in ascending
    /// weight and start at position `offset` of the table; an edge of
    /// their last weight is the last of that weight.
    fn run(&mut self, offset: usize, edges: &[Edge]) {
        // Two prefetch stages: the endpoints' entries 2·AHEAD edges ahead,
        // and AHEAD edges ahead (by then in cache) their links' targets,
        // which are the roots of all but deep sets. Each edge's crossing is
        // worked out once, at the first stage, into a ring.
        let mut ring = [Crossing::default(); RING];
        let (mut near, mut far) = (0, 0);
        let mut i = 0;
        while i < edges.len() {
            let key = edges[i].key();
            let mut j = i + 1;
            while j < edges.len() && edges[j].key() == key {
                j += 1;
            }
            let near_end = (j + AHEAD).min(edges.len());
            while far < (j + 2 * AHEAD).min(edges.len()) {
                let c = self.crossing(offset + far, &edges[far]);
                for v in c.node {
                    prefetch(&self.nodes, v as usize);
                }
                ring[far % RING] = c;
                far += 1;
                while near + AHEAD < far && near < near_end {
                    self.prefetch_links(&ring[near % RING]);
                    near += 1;
                }
            }
            while near < near_end {
                self.prefetch_links(&ring[near % RING]);
                near += 1;
            }
            if j == i + 1 {
                let c = ring[i % RING];
                self.single(&c, edges[i].weight());
            } else {
                self.batch(offset + i, &edges[i..j]);
            }
            i = j;
        }
    }

    /// Prefetches the entries the links of `c`'s endpoints lead to.
    fn prefetch_links(&self, c: &Crossing) {
        for v in c.node {
            let up = self.nodes[v as usize].tag & !FROZEN;
            prefetch(&self.nodes, up as usize);
        }
    }

    /// Every node's root and δ* after the sweep, in one ascending pass
    /// (links point downwards, so a node's root is resolved before it).
    /// Each node's tag is left holding its group's lightest internal edge
    /// weight rounded up to f32 (∞ for a lone node), for
    /// [`crate::cage::CageMap::new`] to read in order.
    fn finish(self, edges: &[Edge]) -> (Vec<NodeState>, Groups) {
        let Sweep {
            mut nodes,
            mut lightest,
            ..
        } = self;
        let bound = |l: u32| match l {
            NONE => f32::INFINITY,
            l => {
                let w = edges[l as usize].weight();
                let f = w as f32;
                if (f as f64) < w {
                    // The next f32 up (f is non-negative and finite).
                    f32::from_bits(f.to_bits() + 1)
                } else {
                    f
                }
            }
        };
        let mut root = vec![0u32; nodes.len()];
        for v in 0..nodes.len() {
            let link = nodes[v].tag;
            let p = (link & !FROZEN) as usize;
            debug_assert!(p <= v);
            if p == v {
                root[v] = v as u32;
                if link & FROZEN == 0 {
                    lightest[v] = nodes[v].value as u32;
                    nodes[v].value = f64::INFINITY.to_bits();
                }
                nodes[v].tag = bound(lightest[v]).to_bits();
            } else {
                let r = nodes[root[p] as usize];
                root[v] = root[p];
                nodes[v].value = r.value;
                nodes[v].tag = r.tag;
            }
        }
        let groups = Groups {
            root,
            lightest,
            wall_gaps: Vec::new(),
        };
        (nodes, groups)
    }
}

/// Raises its flag when dropped: at the sweep's end, even by a panic.
struct SweepEnd<'a>(&'a AtomicBool);

impl Drop for SweepEnd<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// How often [`wall_gaps`] looks for the end of the sweep, in nodes.
const GAP_CHECK: usize = 64;

/// For nodes in order, [`FreeSpace::wall_to_wall`] rounded down to `f32`
/// (a lower bound), for as many nodes as it reaches before `stop`.
fn wall_gaps<const D: usize, F: FreeSpace<D>>(space: &F, m: usize, stop: &AtomicBool) -> Vec<f32> {
    let mut gaps = Vec::with_capacity(node_count(m));
    for hi in 0..m {
        for lo in 0..=hi {
            if gaps.len() % GAP_CHECK == 0 && stop.load(Ordering::Relaxed) {
                return gaps;
            }
            gaps.push(f32_below(space.wall_to_wall(lo, hi)));
        }
    }
    gaps
}

/// The largest `f32` at most `w` (`w` ≥ 0 or ∞).
fn f32_below(w: f64) -> f32 {
    let f = w as f32;
    if f as f64 > w {
        // f > w ≥ 0, so f is positive and has a predecessor.
        f32::from_bits(f.to_bits() - 1)
    } else {
        f
    }
}

/// Each portal's two cells.
fn portal_cells(portals: &[Portal]) -> Vec<[u32; 2]> {
    portals.iter().map(|p| p.cells.map(|c| c as u32)).collect()
}

impl CriticalDistances {
    /// Runs the sweep over `graph` from the escapable nodes of `space`
    /// (diagonal nodes and [`FreeSpace::coincident_pairs`]).
    ///
    /// Guarantees: `delta(ν)` is the least, over node paths from an
    /// escapable node, of the largest edge weight (∞ when there is no such
    /// path); following [`Self::step`] from ν reaches an escapable node
    /// along a path whose largest edge weight is `delta(ν)`; two nodes share
    /// a group exactly when they share a δ* > 0 and are joined by a path of
    /// edges lighter than it, or are both unreached and joined at all.
    pub fn search<const D: usize, F: FreeSpace<D>>(space: &F, graph: &Graph) -> Self {
        let portals = portal_cells(graph.portals());
        let mut sweep = Sweep::new(space, &portals, graph.id_shift());
        // The sweep is one thread's work; meanwhile the other core bounds
        // the nodes' wall distances for the cage sets, until the sweep ends.
        let stop = AtomicBool::new(false);
        let ((), wall_gaps) = rayon::join(
            || {
                let _end = SweepEnd(&stop);
                sweep.run(0, graph.edges());
            },
            || wall_gaps(space, graph.cell_count(), &stop),
        );
        let (nodes, groups) = sweep.finish(graph.edges());
        Self::new(nodes, portals, groups, wall_gaps)
    }

    /// [`Graph::build`] and [`Self::search`] on the bucketed graph, with
    /// the buckets sorted one by one on the other core while the sweep
    /// takes them, instead of all before it: the same graph and the same
    /// distances, steps and groups.
    pub fn sort_and_search<const D: usize, F: FreeSpace<D>>(
        space: &F,
        graph: Bucketed,
    ) -> (Graph, Self) {
        let portals = portal_cells(graph.portals());
        let mut sweep = Sweep::new(space, &portals, graph.id_shift());
        let m = graph.cell_count();
        let (started, stop) = (AtomicBool::new(false), AtomicBool::new(false));
        let (graph, (), wall_gaps) = graph.sorted_while(
            |buckets| {
                started.store(true, Ordering::Relaxed);
                let _end = SweepEnd(&stop);
                for (at, bucket) in buckets {
                    sweep.run(at, bucket);
                }
            },
            // Without a second thread the sweep has not begun: bounds
            // worked out before it would only delay it.
            || {
                if started.load(Ordering::Relaxed) {
                    wall_gaps(space, m, &stop)
                } else {
                    Vec::new()
                }
            },
        );
        let (nodes, groups) = sweep.finish(graph.edges());
        let critical = Self::new(nodes, portals, groups, wall_gaps);
        (graph, critical)
    }

    /// The sweep's result, with the wall bounds in its groups.
    fn new(
        nodes: Vec<NodeState>,
        portals: Vec<[u32; 2]>,
        mut groups: Groups,
        wall_gaps: Vec<f32>,
    ) -> Self {
        groups.wall_gaps = wall_gaps;
        CriticalDistances {
            nodes,
            portals,
            groups: Some(groups),
        }
    }

    /// δ*_ν of a node (∞ when no escapable node is reachable).
    pub fn delta(&self, node: usize) -> f64 {
        self.nodes[node].delta()
    }

    /// The previous node on the critical path to `node` and the portal
    /// crossed, or `None` for an escapable or unreachable node.
    pub fn step(&self, node: usize) -> Option<Step> {
        let state = &self.nodes[node];
        let code = state.step;
        (code != NONE && state.delta().is_finite()).then(|| {
            let (lo, hi) = node_cells(node);
            let portal = code >> 1;
            let (moving, fixed) = if code & 1 == 0 { (lo, hi) } else { (hi, lo) };
            let [a, b] = self.portals[portal as usize];
            let to = if a as usize == moving { b } else { a };
            Step {
                from: node_index(to as usize, fixed) as u32,
                portal,
            }
        })
    }

    /// A node's entry: δ* and cage set in one read.
    pub(crate) fn node(&self, node: usize) -> &NodeState {
        &self.nodes[node]
    }

    /// The node table, for filling in cage sets.
    pub(crate) fn nodes_mut(&mut self) -> &mut [NodeState] {
        &mut self.nodes
    }

    /// The groups, once (the cage sets are built from them).
    pub(crate) fn take_groups(&mut self) -> Option<Groups> {
        self.groups.take()
    }
}

#[cfg(test)]
impl CriticalDistances {
    /// The same search with its wall-distance bounds replaced by `gaps`.
    pub(crate) fn with_wall_gaps(mut self, gaps: Vec<f32>) -> Self {
        if let Some(g) = self.groups.as_mut() {
            g.wall_gaps = gaps;
        }
        self
    }
}

/// Wall-distance bounds for every node.
#[cfg(test)]
pub(crate) fn all_wall_gaps<const D: usize, F: FreeSpace<D>>(space: &F) -> Vec<f32> {
    wall_gaps(space, space.cell_count(), &AtomicBool::new(false))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decompose::plane::PlanarFreeSpace;
    use crate::object::plane::{scrambled_star, PolygonalObject};

    /// Sorting the buckets while the sweep takes them gives the graph and
    /// the search of sorting first: every edge in order, every δ*, step and
    /// group, on shapes with many cage sets and on a regular polygon (whose
    /// symmetry makes many equal weights), over one bucket and several,
    /// with two threads or one.
    #[test]
    fn sorting_during_the_sweep_changes_nothing() {
        let regular: Vec<[f64; 2]> = (0..240)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / 240.0;
                let r = if k % 2 == 0 { 1.0 } else { 0.6 };
                [r * t.cos(), r * t.sin()]
            })
            .collect();
        let shapes = [scrambled_star(80, 1), scrambled_star(300, 2), regular];
        let pools = [1, 2].map(|threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool")
        });
        for (s, ring) in shapes.iter().enumerate() {
            let object = PolygonalObject::new(std::slice::from_ref(ring)).expect("simple");
            let reach = object.bounds();
            let bounds = reach.expanded(0.5 * reach.longest_side());
            let space = PlanarFreeSpace::new(&object, bounds).expect("decomposable");
            let graph = Graph::build(&space);
            let want = CriticalDistances::search(&space, &graph);
            let buckets = Bucketed::build(&space).bucket_count();
            assert!(s == 0 || buckets > 1, "shape {s}: {buckets} buckets");
            let runs = pools.each_ref().map(|pool| {
                pool.install(|| CriticalDistances::sort_and_search(&space, Bucketed::build(&space)))
            });
            let ties = graph
                .edges()
                .windows(2)
                .filter(|w| w[0].key() == w[1].key())
                .count();
            assert!(s < 2 || ties > graph.edge_count() / 4, "{ties} ties");
            for (got_graph, got) in &runs {
                assert_eq!(got_graph.edges(), graph.edges(), "shape {s}");
                for v in 0..graph.node_count() {
                    assert_eq!(got.delta(v).to_bits(), want.delta(v).to_bits(), "shape {s}");
                    assert_eq!(got.step(v), want.step(v), "shape {s}");
                }
                let (g, w) = (got.groups.as_ref(), want.groups.as_ref());
                let (g, w) = (g.expect("groups"), w.expect("groups"));
                assert_eq!(g.root, w.root, "shape {s}");
                assert_eq!(g.lightest, w.lightest, "shape {s}");
            }
        }
    }

    #[test]
    fn f32_below_is_the_largest_f32_not_above() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(32);
        let mut values = vec![
            0.0,
            1.0,
            0.1,
            1e-45,
            1e-50,
            f64::from(f32::MAX),
            1e39,
            f64::INFINITY,
        ];
        // Every non-negative finite f64, by its bits.
        values.extend(
            (0..10_000)
                .map(|_| f64::from_bits(rng.random::<u64>() >> 1))
                .filter(|w| w.is_finite()),
        );
        for w in values {
            let f = f32_below(w);
            assert!(f as f64 <= w, "{w}: {f}");
            if f.is_finite() {
                let up = f32::from_bits(f.to_bits() + 1);
                assert!(up as f64 > w, "{w}: {f} is not the largest");
            }
        }
    }
}
