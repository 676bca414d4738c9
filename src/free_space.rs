//! The one interface between geometry and the dimension-free core.
//!
//! A [`FreeSpace`] is the workspace 𝕎 (everything outside the object's
//! interior, clipped to a box around the object) partitioned into closed
//! convex *cells* W_k. Two cells whose intersection has positive measure in
//! the common boundary (an edge in 2-D, a polygon in 3-D) meet in a *portal*
//! W_i ∩ W_j. Cells that touch only at a vertex (or an edge in 3-D) need no
//! portal: the cells around that feature connect them at no extra separation.
//!
//! The graph, the bottleneck search, the cage sets and the queries
//! ([`crate::graph`], [`crate::critical`], [`crate::cage`]) see nothing else.

use crate::geometry::{Closest, Point};

/// A portal `W_i ∩ W_j` between two distinct cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Portal {
    pub cells: [usize; 2],
}

impl Portal {
    /// The cell on the other side from `cell`, which must be one of the two.
    pub fn other(&self, cell: usize) -> usize {
        if self.cells[0] == cell {
            self.cells[1]
        } else {
            self.cells[0]
        }
    }
}

/// A decomposed free space in `D` dimensions.
pub trait FreeSpace<const D: usize>: Sync {
    /// Number of cells, m.
    fn cell_count(&self) -> usize;

    /// All portals; each lies on the boundary of both its cells.
    fn portals(&self) -> &[Portal];

    /// True when the cell lies in the unbounded free component (the one
    /// touching the box). Fingers in any other component can never leave it.
    fn is_escapable(&self, cell: usize) -> bool;

    /// The exact closest pair between a portal (first) and a cell (second).
    /// Distance 0 when they touch.
    fn portal_to_cell(&self, portal: usize, cell: usize) -> Closest<D>;

    /// The exact closest pair between two cells (0 when they touch).
    fn cell_to_cell(&self, a: usize, b: usize) -> Closest<D>;

    /// A lower bound on the distance between two cells, cheap to evaluate.
    fn cell_gap_lower_bound(&self, a: usize, b: usize) -> f64;

    /// The distance between the parts of two cells' boundaries that lie on
    /// the object or the box (not on portals); ∞ if either has none. The
    /// distance between the cells is the lesser of this and the distances
    /// from each cell's portals to the other cell.
    fn wall_to_wall(&self, a: usize, b: usize) -> f64;

    /// Separations closer than this are ties: 1e-9 of the object's size,
    /// well above the rounding of the geometry. A placement within it of
    /// its critical distance lies on the boundary of its cage set and is
    /// reported free; cage sets thinner than it are not reported.
    fn tolerance(&self) -> f64;

    /// The box the free space is clipped to.
    fn bounds(&self) -> crate::geometry::Aabb<D>;

    /// The cell holding a point of the box, or `None` when the point lies in
    /// the object's interior. Points on a shared boundary may report either
    /// cell: every query answer is the same for both.
    fn locate(&self, p: Point<D>) -> Option<usize>;
}

/// Point location over candidate cells: the first that holds the point
/// (`outside_by` at most 0), else the nearest within `tolerance`, else
/// `None`. Shared by the planar and spatial free spaces.
pub fn nearest_holder(
    candidates: impl Iterator<Item = usize>,
    outside_by: impl Fn(usize) -> f64,
    tolerance: f64,
) -> Option<usize> {
    let mut best: Option<(f64, usize)> = None;
    for cell in candidates {
        let out = outside_by(cell);
        if out <= 0.0 {
            return Some(cell);
        }
        if best.is_none_or(|(b, _)| out < b) {
            best = Some((out, cell));
        }
    }
    best.filter(|&(out, _)| out <= tolerance).map(|(_, c)| c)
}
