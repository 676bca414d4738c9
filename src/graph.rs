//! The graph over cell pairs (paper §IV, §V.B–C).
//!
//! A *node* is an unordered cell pair ν_ij = W_i × W_j (the two fingers are
//! interchangeable, so W_i × W_j and W_j × W_i are one node). For every portal
//! W_i ∩ W_j and every cell W_k there is an edge {W_i × W_k, W_j × W_k}: one
//! finger crosses the portal while the other stays in W_k. Its weight δ_E is
//! the least separation on the crossing, the distance between the portal and
//! W_k. Edges where both fingers change cell at once are not needed (§V.C).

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

/// The graph: portals, their incidence, and every edge weight δ_E.
pub struct Graph {
    cells: usize,
    portals: Vec<Portal>,
    /// Portals of each cell.
    incident: Vec<Vec<u32>>,
    /// `weights[p * m + k]` = distance between portal p and cell k.
    weights: Vec<f64>,
}

impl Graph {
    /// Builds the graph and computes all `portals × cells` edge weights
    /// (in parallel). A portal's distance to its own two cells is 0.
    pub fn build<const D: usize, F: FreeSpace<D>>(space: &F) -> Self {
        let m = space.cell_count();
        let portals = space.portals().to_vec();
        let mut incident = vec![Vec::new(); m];
        for (p, portal) in portals.iter().enumerate() {
            for &c in &portal.cells {
                incident[c].push(p as u32);
            }
        }
        let mut weights = vec![0.0; portals.len() * m];
        if m > 0 {
            weights.par_chunks_mut(m).enumerate().for_each(|(p, row)| {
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
        Graph {
            cells: m,
            portals,
            incident,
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

    /// Portals on the boundary of a cell.
    pub fn incident(&self, cell: usize) -> &[u32] {
        &self.incident[cell]
    }

    /// δ_E for the edge of portal `p` and cell `k`.
    pub fn weight(&self, portal: usize, cell: usize) -> f64 {
        self.weights[portal * self.cells + cell]
    }

    /// Calls `f(node_a, node_b, weight, portal, cell)` for every edge.
    pub fn for_each_edge(&self, mut f: impl FnMut(usize, usize, f64, usize, usize)) {
        for (p, portal) in self.portals.iter().enumerate() {
            let [i, j] = portal.cells;
            let row = &self.weights[p * self.cells..(p + 1) * self.cells];
            for (k, &w) in row.iter().enumerate() {
                f(node_index(i, k), node_index(j, k), w, p, k);
            }
        }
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
