//! The graph over cell pairs (paper §IV, §V.B–C).
//!
//! A *node* is an unordered cell pair ν_ij = W_i × W_j (the two fingers are
//! interchangeable, so W_i × W_j and W_j × W_i are one node). For every portal
//! W_i ∩ W_j and every cell W_k there is an edge {W_i × W_k, W_j × W_k}: one
//! finger crosses the portal while the other stays in W_k. Its weight δ_E is
//! the least separation on the crossing, the distance between the portal and
//! W_k. Edges where both fingers change cell at once are not needed (§V.C).
//!
//! Weights are stored per cell: for cell a with portals (its *slots*)
//! s = 0..deg(a), the weights of all its slots against cell k sit side by
//! side, so relaxing every edge of a node leaving one cell reads one run of
//! memory.

use rayon::prelude::*;

use crate::free_space::{FreeSpace, Portal};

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

/// One portal of a cell, seen from that cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Slot {
    /// The portal's index.
    pub portal: u32,
    /// The cell on the portal's other side.
    pub other: u32,
}

/// The graph: portals, their incidence, and every edge weight δ_E.
pub struct Graph {
    cells: usize,
    portals: Vec<Portal>,
    /// Slots of cell a are `slots[start[a]..start[a + 1]]`.
    start: Vec<usize>,
    slots: Vec<Slot>,
    /// Cell a's weights begin at `m * start[a]`; the weight of its slot s
    /// against cell k is at `m * start[a] + k * deg(a) + s`.
    weights: Vec<f64>,
}

impl Graph {
    /// Builds the graph and computes all `portals × cells` edge weights
    /// (in parallel). A portal's distance to its own two cells is 0.
    pub fn build<const D: usize, F: FreeSpace<D>>(space: &F) -> Self {
        let m = space.cell_count();
        let portals = space.portals().to_vec();
        let mut incident: Vec<Vec<Slot>> = vec![Vec::new(); m];
        for (p, portal) in portals.iter().enumerate() {
            let [a, b] = portal.cells;
            incident[a].push(Slot {
                portal: p as u32,
                other: b as u32,
            });
            incident[b].push(Slot {
                portal: p as u32,
                other: a as u32,
            });
        }
        let mut start = Vec::with_capacity(m + 1);
        start.push(0);
        for list in &incident {
            start.push(start.last().copied().unwrap_or(0) + list.len());
        }
        let slots: Vec<Slot> = incident.into_iter().flatten().collect();
        // One row of distances per portal, then regrouped per cell.
        let mut rows = vec![0.0; portals.len() * m];
        if m > 0 {
            rows.par_chunks_mut(m).enumerate().for_each(|(p, row)| {
                let own = portals[p].cells;
                for (k, w) in row.iter_mut().enumerate() {
                    *w = if own.contains(&k) {
                        0.0
                    } else {
                        space.portal_to_cell(p, k).distance
                    };
                }
            });
        }
        let mut weights = vec![0.0; slots.len() * m];
        let mut blocks: Vec<&mut [f64]> = Vec::with_capacity(m);
        let mut rest = weights.as_mut_slice();
        for a in 0..m {
            let (block, tail) = rest.split_at_mut((start[a + 1] - start[a]) * m);
            blocks.push(block);
            rest = tail;
        }
        blocks.into_par_iter().enumerate().for_each(|(a, block)| {
            let own = &slots[start[a]..start[a + 1]];
            let deg = own.len();
            for (s, slot) in own.iter().enumerate() {
                let row = &rows[slot.portal as usize * m..(slot.portal as usize + 1) * m];
                for (k, &w) in row.iter().enumerate() {
                    block[k * deg + s] = w;
                }
            }
        });
        Graph {
            cells: m,
            portals,
            start,
            slots,
            weights,
        }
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
        self.portals.len() * self.cells
    }

    /// The portals.
    pub fn portals(&self) -> &[Portal] {
        &self.portals
    }

    /// The portals of a cell.
    pub fn slots(&self, cell: usize) -> &[Slot] {
        &self.slots[self.start[cell]..self.start[cell + 1]]
    }

    /// The weights of every portal of `cell` against cell `k`, in slot order.
    pub fn weights_against(&self, cell: usize, k: usize) -> &[f64] {
        let deg = self.start[cell + 1] - self.start[cell];
        let at = self.cells * self.start[cell] + k * deg;
        &self.weights[at..at + deg]
    }

    /// δ_E for the edge of portal `p` and cell `k`.
    pub fn weight(&self, portal: usize, cell: usize) -> f64 {
        let a = self.portals[portal].cells[0];
        let s = self
            .slots(a)
            .iter()
            .position(|s| s.portal as usize == portal)
            .expect("portal is incident to its cell");
        self.weights_against(a, cell)[s]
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
}
