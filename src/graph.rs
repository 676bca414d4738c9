//! The graph over cell pairs (paper §IV, §V.B–C).
//!
//! A *node* is an unordered cell pair ν_ij = W_i × W_j (the two fingers are
//! interchangeable, so W_i × W_j and W_j × W_i are one node). For every portal
//! W_i ∩ W_j and every cell W_k there is an edge {W_i × W_k, W_j × W_k}: one
//! finger crosses the portal while the other stays in W_k. Its weight δ_E is
//! the least separation on the crossing, the distance between the portal and
//! W_k. Edges where both fingers change cell at once are not needed (§V.C).
//!
//! The edges are stored once, in ascending order of weight (ties by portal,
//! then cell), which is the order the Kruskal sweep of [`crate::critical`]
//! reads them in: one sequential pass. They are sorted by a counting scatter
//! into buckets of about sixteen thousand edges by weight ([`Bucketed`]),
//! then each bucket on its own, in cache, by a radix sort: all of them in
//! parallel, or one after another while the sweep reads the sorted ones.

use rayon::prelude::*;

use crate::free_space::{FreeSpace, Portal};
use crate::geometry::distance;
use crate::tally::{Tally, Unit};

/// Index of the unordered pair `{i, j}` among `m(m+1)/2` nodes.
pub fn node_index(i: usize, j: usize) -> usize {
    let (lo, hi) = if i <= j { (i, j) } else { (j, i) };
    hi * (hi + 1) / 2 + lo
}

/// The cell pair `(i, j)`, `i <= j`, of a node index.
pub fn node_cells(node: usize) -> (usize, usize) {
    // hi is the largest h with h(h+1)/2 <= node.
    let mut hi = (((8 * node + 1) as f64).sqrt() as usize).saturating_sub(1) / 2;
    while (hi + 1) * (hi + 2) / 2 <= node {
        hi += 1;
    }
    while hi * (hi + 1) / 2 > node {
        hi -= 1;
    }
    (node - hi * (hi + 1) / 2, hi)
}

/// Node count for `m` cells.
pub fn node_count(m: usize) -> usize {
    m * (m + 1) / 2
}

/// One edge: the portal crossed, the cell the other finger stays in, and
/// δ_E. Twelve bytes, so the sorted table streams through the cache.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Edge {
    /// The weight's f64 bits, high and low halves (weights are non-negative,
    /// so the bits order like the values).
    hi: u32,
    lo: u32,
    /// `portal << shift | cell`.
    id: u32,
}

impl Edge {
    /// The weight's bits: for non-negative weights, ordered like the weights.
    pub(crate) fn key(&self) -> u64 {
        (self.hi as u64) << 32 | self.lo as u64
    }

    /// δ_E.
    pub fn weight(&self) -> f64 {
        f64::from_bits(self.key())
    }

    /// The portal crossed and the cell the other finger stays in, for a
    /// graph whose ids put the portal `shift` bits up.
    pub(crate) fn portal_and_cell(&self, shift: u32) -> (usize, usize) {
        (
            (self.id >> shift) as usize,
            (self.id & ((1 << shift) - 1)) as usize,
        )
    }
}

/// The graph: portals and every edge, sorted by weight.
pub struct Graph {
    cells: usize,
    portals: Vec<Portal>,
    /// An edge's id is `portal << shift | cell`.
    shift: u32,
    edges: Vec<Edge>,
}

/// Fine weight bins of the counting scatter, at most.
const BINS: usize = 1 << 16;
/// Edges per bucket the scatter aims at: a bucket is sorted in cache.
const BUCKET: usize = 16 * 1024;
/// Edges the scatter gathers per bucket before writing them out.
const RUN: usize = 16;
/// Portals whose rows of weights are computed together
/// ([`FreeSpace::portal_rows`]).
const PORTAL_BLOCK: usize = 64;

impl Graph {
    /// Builds the graph: computes all `portals × cells` edge weights (in
    /// parallel; a portal's distance to its own two cells is 0) and sorts
    /// them.
    ///
    /// # Panics
    /// When an edge or node index does not fit 32 bits: more than about
    /// 65,000 cells, or portals.
    pub fn build<const D: usize, F: FreeSpace<D>>(space: &F) -> Self {
        Bucketed::build(space).sorted()
    }

    /// Number of cells, m.
    pub fn cell_count(&self) -> usize {
        self.cells
    }

    /// Number of nodes, m(m+1)/2.
    pub fn node_count(&self) -> usize {
        node_count(self.cells)
    }

    /// Number of edges, one per (portal, cell).
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// The portals.
    pub fn portals(&self) -> &[Portal] {
        &self.portals
    }

    /// Every edge, in ascending order of weight; equal weights in order of
    /// portal, then cell.
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// The portal an edge crosses and the cell the other finger stays in.
    pub fn portal_and_cell(&self, e: &Edge) -> (usize, usize) {
        e.portal_and_cell(self.shift)
    }

    /// How far up an edge's id holds its portal.
    pub(crate) fn id_shift(&self) -> u32 {
        self.shift
    }

    /// The two nodes an edge joins: the crossing finger on either side of
    /// the portal, the other in the edge's cell.
    pub fn endpoints(&self, e: &Edge) -> [usize; 2] {
        let (p, k) = self.portal_and_cell(e);
        let [a, b] = self.portals[p].cells;
        [node_index(a, k), node_index(b, k)]
    }
}

/// The graph before its last sorting step: every edge weight computed and
/// the edges scattered into buckets of ascending weight (every edge of a
/// bucket lighter than every edge of the next; equal weights share a
/// bucket), each bucket in id order but not yet sorted.
pub struct Bucketed {
    graph: Graph,
    /// Edges per bucket, in table order.
    bucket_len: Vec<usize>,
}

impl Bucketed {
    /// Computes every edge weight (in parallel) and scatters the edges into
    /// their buckets.
    ///
    /// # Panics
    /// As [`Graph::build`].
    pub fn build<const D: usize, F: FreeSpace<D>>(space: &F) -> Self {
        Self::build_counted(space, &Tally::default())
    }

    /// [`Self::build`], counting the edge weights in `tally` as they are
    /// computed.
    pub fn build_counted<const D: usize, F: FreeSpace<D>>(space: &F, tally: &Tally) -> Self {
        let m = space.cell_count();
        let portals = space.portals().to_vec();
        let shift = usize::BITS - m.max(1).leading_zeros();
        assert!(
            (portals.len() as u64) << shift <= u32::MAX as u64 && node_count(m) < 1 << 31,
            "too many cells for 32-bit edge and node indices"
        );
        let (edges, bucket_len) = if m == 0 || portals.is_empty() {
            (Vec::new(), Vec::new())
        } else {
            tally.start(Unit::Edges, Some(portals.len() * m));
            bucketed_edges(space, &portals, shift, tally)
        };
        Bucketed {
            graph: Graph {
                cells: m,
                portals,
                shift,
                edges,
            },
            bucket_len,
        }
    }

    /// Number of cells, m.
    pub fn cell_count(&self) -> usize {
        self.graph.cells
    }

    /// Number of edges, one per (portal, cell).
    pub fn edge_count(&self) -> usize {
        self.graph.edges.len()
    }

    /// The portals.
    pub fn portals(&self) -> &[Portal] {
        &self.graph.portals
    }

    /// As [`Graph::id_shift`].
    pub(crate) fn id_shift(&self) -> u32 {
        self.graph.shift
    }

    /// How many buckets.
    #[cfg(test)]
    pub(crate) fn bucket_count(&self) -> usize {
        self.bucket_len.len()
    }

    /// The graph, its buckets sorted in parallel.
    pub fn sorted(mut self) -> Graph {
        buckets(&mut self.graph.edges, &self.bucket_len)
            .into_par_iter()
            .for_each_init(Vec::new, |scratch, bucket| sort_bucket(bucket, scratch));
        self.graph
    }

    /// The graph, its buckets sorted one after another on the calling
    /// thread while `read` takes each, once sorted, in table order, with
    /// the position of its first edge in [`Graph::edges`] (`read` sees
    /// every edge by draining its iterator); once the last bucket is
    /// sorted, `then` runs on the calling thread. `read` runs on another
    /// thread when one is free, else after `then`, so `then` must not wait
    /// for it. Returns the sorted graph and both results.
    pub fn sorted_while<A: Send, B: Send>(
        mut self,
        read: impl FnOnce(&mut dyn Iterator<Item = (usize, &[Edge])>) -> A + Send,
        then: impl FnOnce() -> B + Send,
    ) -> (Graph, A, B) {
        let (sent, received) = std::sync::mpsc::channel::<(usize, &[Edge])>();
        let parts = buckets(&mut self.graph.edges, &self.bucket_len);
        // The sorting half goes first: it never waits, so the reading half,
        // which waits for it, always finishes.
        let (b, a) = rayon::join(
            move || {
                let mut scratch = Vec::new();
                let mut at = 0;
                for bucket in parts {
                    sort_bucket(bucket, &mut scratch);
                    let len = bucket.len();
                    // A reader that stopped early (or panicked, which the
                    // join passes on) leaves the rest to be sorted all the
                    // same.
                    let _ = sent.send((at, bucket));
                    at += len;
                }
                drop(sent);
                drop(scratch);
                then()
            },
            move || read(&mut received.iter()),
        );
        (self.graph, a, b)
    }
}

/// The table split into its buckets.
fn buckets<'e>(mut edges: &'e mut [Edge], lens: &[usize]) -> Vec<&'e mut [Edge]> {
    let mut parts = Vec::with_capacity(lens.len());
    for &len in lens {
        let (bucket, rest) = edges.split_at_mut(len);
        parts.push(bucket);
        edges = rest;
    }
    parts
}

/// All edges in buckets of ascending weight, and the buckets' lengths:
/// weights row by row in parallel with a histogram of fine bins per chunk
/// of rows; fine bins grouped into buckets of about [`BUCKET`] edges; each
/// chunk scattered to its share of every bucket (so each bucket holds its
/// edges in id order).
fn bucketed_edges<const D: usize, F: FreeSpace<D>>(
    space: &F,
    portals: &[Portal],
    shift: u32,
    tally: &Tally,
) -> (Vec<Edge>, Vec<usize>) {
    let m = space.cell_count();
    let count = portals.len() * m;
    let b = space.bounds();
    // Every weight is a distance inside the box.
    let reach = distance(b.min, b.max);
    // About sixteen edges a bin on average, so a bucket is never much
    // larger than BUCKET unless one bin is.
    let bins = (count / 16).next_power_of_two().clamp(256, BINS);
    let scale = if reach > 0.0 {
        bins as f64 / reach
    } else {
        0.0
    };
    let bin = |w: f64| ((w * scale) as usize).min(bins - 1);
    // Chunks of whole rows: enough for both cores, few enough that their
    // histograms stay small.
    let rows_per_chunk = portals.len().div_ceil(16).max(1);
    let mut weights = vec![0.0f64; count];
    let histograms: Vec<Vec<u32>> = weights
        .par_chunks_mut(rows_per_chunk * m)
        .enumerate()
        .map(|(c, chunk)| {
            let mut hist = vec![0u32; bins];
            for (b, block) in chunk.chunks_mut(PORTAL_BLOCK * m).enumerate() {
                let first = c * rows_per_chunk + b * PORTAL_BLOCK;
                space.portal_rows(first..first + block.len() / m, block);
                tally.add(block.len());
                for (r, row) in block.chunks_mut(m).enumerate() {
                    // The portal lies on its own two cells.
                    for k in portals[first + r].cells {
                        row[k] = 0.0;
                    }
                    for &w in row.iter() {
                        hist[bin(w)] += 1;
                    }
                }
            }
            hist
        })
        .collect();
    // Fine bins to buckets: consecutive bins up to about BUCKET edges.
    let mut bucket_of = vec![0u32; bins];
    let mut bucket_len: Vec<usize> = vec![0];
    for (f, slot) in bucket_of.iter_mut().enumerate() {
        let n: usize = histograms.iter().map(|h| h[f] as usize).sum();
        let last = bucket_len.last_mut().expect("one bucket");
        if *last > 0 && *last + n > BUCKET {
            bucket_len.push(n);
        } else {
            *last += n;
        }
        *slot = (bucket_len.len() - 1) as u32;
    }
    let buckets = bucket_len.len();
    // Each chunk's share of each bucket, in chunk order within the bucket.
    let shares: Vec<Vec<usize>> = histograms
        .iter()
        .map(|h| {
            let mut s = vec![0usize; buckets];
            for (f, &n) in h.iter().enumerate() {
                s[bucket_of[f] as usize] += n as usize;
            }
            s
        })
        .collect();
    drop(histograms);
    let mut edges = vec![Edge::default(); count];
    let mut targets: Vec<Vec<&mut [Edge]>> = (0..shares.len())
        .map(|_| Vec::with_capacity(buckets))
        .collect();
    {
        let mut rest = edges.as_mut_slice();
        for (bk, &len) in bucket_len.iter().enumerate() {
            let (mut bucket, tail) = rest.split_at_mut(len);
            rest = tail;
            for (c, share) in shares.iter().enumerate() {
                let (part, more) = bucket.split_at_mut(share[bk]);
                targets[c].push(part);
                bucket = more;
            }
        }
    }
    weights
        .par_chunks(rows_per_chunk * m)
        .zip(targets.par_iter_mut())
        .enumerate()
        .for_each(|(c, (chunk, parts))| {
            // Runs of RUN edges per bucket gather in cache and go out
            // together: one distant write per run, not per edge.
            let mut at = vec![0usize; buckets];
            let mut runs = vec![[Edge::default(); RUN]; buckets];
            let mut fill = vec![0u8; buckets];
            let first = (c * rows_per_chunk) as u32;
            for (r, row) in chunk.chunks(m).enumerate() {
                let base = (first + r as u32) << shift;
                for (k, &w) in row.iter().enumerate() {
                    let bk = bucket_of[bin(w)] as usize;
                    let bits = w.to_bits();
                    let f = fill[bk] as usize;
                    runs[bk][f] = Edge {
                        hi: (bits >> 32) as u32,
                        lo: bits as u32,
                        id: base | k as u32,
                    };
                    if f + 1 == RUN {
                        parts[bk][at[bk]..at[bk] + RUN].copy_from_slice(&runs[bk]);
                        at[bk] += RUN;
                        fill[bk] = 0;
                    } else {
                        fill[bk] = (f + 1) as u8;
                    }
                }
            }
            for bk in 0..buckets {
                let f = fill[bk] as usize;
                parts[bk][at[bk]..at[bk] + f].copy_from_slice(&runs[bk][..f]);
            }
        });
    drop(targets);
    (edges, bucket_len)
}

/// Sorts a bucket by weight, stably (its edges arrive in id order, so ties
/// stay in id order): a least-significant-digit radix sort over the bits in
/// which its weights differ, eleven at a time, in cache.
fn sort_bucket(bucket: &mut [Edge], scratch: &mut Vec<Edge>) {
    const DIGIT: u32 = 11;
    if bucket.len() < 64 {
        bucket.sort_by_key(Edge::key);
        return;
    }
    let (lo, hi) = bucket.iter().fold((u64::MAX, 0), |(lo, hi), e| {
        let k = e.key();
        (lo.min(k), hi.max(k))
    });
    // Keys between lo and hi agree above the highest bit where those two
    // differ.
    let bits = u64::BITS - (lo ^ hi).leading_zeros();
    scratch.clear();
    scratch.resize(bucket.len(), Edge::default());
    let mut in_scratch = false;
    let mut shift = 0;
    while shift < bits {
        let (src, dst): (&[Edge], &mut [Edge]) = if in_scratch {
            (scratch, bucket)
        } else {
            (bucket, scratch)
        };
        let digit = |e: &Edge| ((e.key() >> shift) & ((1 << DIGIT) - 1)) as usize;
        let mut at = [0usize; 1 << DIGIT];
        for e in src.iter() {
            at[digit(e)] += 1;
        }
        let mut sum = 0;
        for a in at.iter_mut() {
            let n = *a;
            *a = sum;
            sum += n;
        }
        for e in src.iter() {
            let d = digit(e);
            dst[at[d]] = *e;
            at[d] += 1;
        }
        in_scratch = !in_scratch;
        shift += DIGIT;
    }
    if in_scratch {
        bucket.copy_from_slice(scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_indexing_round_trips() {
        let mut seen = vec![false; node_count(60)];
        for j in 0..60 {
            for i in 0..=j {
                let n = node_index(j, i);
                assert_eq!(n, node_index(i, j));
                assert_eq!(node_cells(n), (i, j));
                assert!(!seen[n]);
                seen[n] = true;
            }
        }
        assert!(seen.iter().all(|&s| s));
        let big = node_index(70_000, 69_999);
        assert_eq!(node_cells(big), (69_999, 70_000));
    }

    #[test]
    fn buckets_sort_by_weight_then_id() {
        let mut state = 12345u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for len in [0, 1, 5, 63, 64, 1000, 20_000] {
            let mut v: Vec<Edge> = (0..len as u32)
                .map(|id| {
                    // Few distinct weights, so many ties.
                    let w = (next() % 97) as f64 * 0.013 + 0.5;
                    let bits = w.to_bits();
                    Edge {
                        hi: (bits >> 32) as u32,
                        lo: bits as u32,
                        id,
                    }
                })
                .collect();
            let mut want = v.clone();
            want.sort_by_key(|e| (e.key(), e.id));
            sort_bucket(&mut v, &mut Vec::new());
            assert_eq!(v, want, "{len} edges");
        }
    }
}
