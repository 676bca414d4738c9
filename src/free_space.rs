//! The one interface between geometry and the dimension-free core.
//!
//! A [`FreeSpace`] is the workspace 𝕎 (everything outside the object's
//! interior, clipped to a box around the object) partitioned into closed
//! convex *cells* W_k. Two cells whose intersection has positive measure in
//! the common boundary (an edge in 2-D, a polygon in 3-D) meet in a *portal*
//! W_i ∩ W_j. Cells that touch only at a vertex (or an edge in 3-D) need no
//! portal: their node holds placements with both fingers at one point, so it
//! is a source of the search like a diagonal node
//! ([`FreeSpace::coincident_pairs`]).
//!
//! The graph, the bottleneck search, the cage sets and the queries
//! ([`crate::graph`], [`crate::critical`], [`crate::cage`]) see nothing else.
//!
//! What does not depend on the dimension is kept here once: a
//! [`CellTable`] of the cells' boxes (with an R-tree for point location),
//! the portals, the free components and the tie tolerance, and the
//! [`ZOrder`] numbering of cells. A decomposition builds its cells, numbers
//! them, and keeps only their geometry.

use rayon::prelude::*;
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, RTreeObject, SelectionFunction, AABB};

use crate::geometry::{dot, Aabb, Closest, Point};

/// The cells holding a point, ascending ([`FreeSpace::cells_at`]): one in
/// the interior of a cell, a few on a boundary.
pub type Cells = smallvec::SmallVec<[usize; 4]>;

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
///
/// A dimension supplies its cells' geometry (the closest pairs, the walls,
/// how far a point lies outside a cell) and a [`CellTable`] of everything
/// else; the remaining methods are answered from the table.
pub trait FreeSpace<const D: usize>: Sync {
    /// What the fingers' centres avoid: the object grown by the finger
    /// radius, which the free space is the complement of (in its box).
    type Obstacle: Sync;

    /// The cells' boxes, portals, components, box and tolerance.
    fn cell_table(&self) -> &CellTable<D>;

    /// The closest pair between a portal (first) and a cell (second), its
    /// distance the least one to within 10⁻¹³ of the largest coordinate
    /// (the rounding of the geometry, far below [`Self::tolerance`]).
    /// Distance 0 when they touch.
    fn portal_to_cell(&self, portal: usize, cell: usize) -> Closest<D>;

    /// Sets `out[k]` to `portal_to_cell(portal, k).distance`, bit for bit,
    /// for every cell k (`out` holds one entry per cell).
    fn portal_distances(&self, portal: usize, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.portal_to_cell(portal, k).distance;
        }
    }

    /// [`Self::portal_distances`] for a block of consecutive portals: row
    /// `i` of `out` (m entries, one per cell) for portal `portals.start + i`,
    /// bit for bit. By default row by row; a dimension may go cell by cell
    /// across the block instead, so that a cell's geometry is read once for
    /// the block.
    fn portal_rows(&self, portals: std::ops::Range<usize>, out: &mut [f64]) {
        let m = self.cell_count();
        for (p, row) in portals.zip(out.chunks_mut(m.max(1))) {
            self.portal_distances(p, row);
        }
    }

    /// The closest pair between two cells, as [`Self::portal_to_cell`]'s
    /// (0 when they touch).
    fn cell_to_cell(&self, a: usize, b: usize) -> Closest<D>;

    /// The distance between two cells: bit for bit
    /// `cell_to_cell(a, b).distance`, without the closest points.
    fn cell_distance(&self, a: usize, b: usize) -> f64 {
        self.cell_to_cell(a, b).distance
    }

    /// The distance between the parts of two cells' boundaries that lie on
    /// the object or the box (not on portals); ∞ if either has none. The
    /// distance between the cells is the lesser of this and the distances
    /// from each cell's portals to the other cell.
    fn wall_to_wall(&self, a: usize, b: usize) -> f64;

    /// Whether `wall_to_wall(a, b) <= reach`, the same answer, perhaps
    /// without computing the distance.
    fn walls_within(&self, a: usize, b: usize, reach: f64) -> bool {
        self.wall_to_wall(a, b) <= reach
    }

    /// How far `p` lies outside a cell: positive outside, at most 0 in the
    /// closed cell, and within rounding of the distance near its boundary.
    fn outside_by(&self, cell: usize, p: Point<D>) -> f64;

    /// Number of cells, m.
    fn cell_count(&self) -> usize {
        self.cell_table().cell_count()
    }

    /// All portals; each lies on the boundary of both its cells (a portal
    /// bridging a rounding gap, within the gap of one of them), and a pair
    /// of cells may have several.
    fn portals(&self) -> &[Portal] {
        &self.cell_table().portals
    }

    /// True when the cell lies in the unbounded free component (the one
    /// touching the box). Fingers in any other component can never leave it.
    fn is_escapable(&self, cell: usize) -> bool {
        self.cell_table().escapable[cell]
    }

    /// A lower bound on the distance between two cells, cheap to evaluate.
    fn cell_gap_lower_bound(&self, a: usize, b: usize) -> f64 {
        let t = self.cell_table();
        t.cell_bounds[a].distance(&t.cell_bounds[b])
    }

    /// Separations closer than this are ties: 1e-9 of the object's size,
    /// well above the rounding of the geometry. A placement within it of
    /// its critical distance lies on the boundary of its cage set and is
    /// reported free; cage sets thinner than it are not reported.
    fn tolerance(&self) -> f64 {
        self.cell_table().tolerance()
    }

    /// The box the free space is clipped to.
    fn bounds(&self) -> Aabb<D> {
        self.cell_table().bounds()
    }

    /// The cell holding a point of the box, or `None` when the point lies in
    /// the object's interior. Points on a shared boundary get the
    /// least-numbered cell holding them. Wherever [`CellTable::locate`]
    /// finds a cell this is that cell, by whatever index a dimension uses.
    fn locate(&self, p: Point<D>) -> Option<usize> {
        self.cell_table().locate(p, |c| self.outside_by(c, p))
    }

    /// Every cell holding a point of the box to within the tolerance
    /// (`outside_by` at most it), ascending; empty exactly when
    /// [`Self::locate`] is `None`, and holding its cell otherwise. A
    /// placement with a finger on several cells lies in every node they
    /// form: across a portal their answers agree, but cells that only touch
    /// (at a vertex, or a rounding gap apart) may lie in different free
    /// components, and the queries take the best answer over all of them.
    fn cells_at(&self, p: Point<D>) -> Cells {
        self.cell_table().cells_at(p, |c| self.outside_by(c, p))
    }

    /// The vertices of a cell; its convex hull is the cell.
    fn cell_vertices(&self, cell: usize) -> &[Point<D>];

    /// The edges of a cell as index pairs into [`Self::cell_vertices`]:
    /// their union holds the cell's 1-skeleton (an edge may be split at a
    /// vertex lying on it) and may add chords (segments inside the cell,
    /// such as those joining copies of one rounded vertex); the graph they
    /// make is connected.
    fn cell_edges(&self, cell: usize) -> &[[u32; 2]];

    /// The vertices of a portal in order round it (two in 2-D): each side
    /// of the ring is an edge of the portal, and its convex hull is the
    /// portal.
    fn portal_vertices(&self, portal: usize) -> &[Point<D>];

    /// Where a finger moving from `p`, a point of `cell`, straight along
    /// `d` first reaches the box wall, when the whole move runs through the
    /// cells (no gap between them longer than the tolerance): the moving
    /// finger stays in the free space and ends on the wall. `None` shows
    /// nothing; the default never shows it. The stretching search uses it
    /// to tell a node whose every local maximum leaves at its separation by
    /// one finger's straight move that does not narrow the grasp.
    fn ray_to_box(&self, cell: usize, p: Point<D>, d: Point<D>) -> Option<Point<D>> {
        let _ = (cell, p, d);
        None
    }

    /// The pairs `(i, j)`, `i < j`, of escapable cells at most the tolerance
    /// apart: their nodes hold placements with both fingers at one point
    /// (up to a tie), so they are escapable like the diagonal nodes, whether
    /// or not a portal joins the cells (cells meeting only at a vertex or an
    /// edge, or across a gap the decomposition's rounding left).
    fn coincident_pairs(&self) -> Vec<(usize, usize)> {
        let tol = self.tolerance();
        self.cell_table()
            .escapable_pairs_within(tol, |i, j| self.cell_gap_lower_bound(i, j))
            .into_par_iter()
            .filter(|&(i, j)| self.cell_distance(i, j) <= tol)
            .collect()
    }

    /// True when `p` lies on the wall of the box (within the tolerance).
    fn on_box_wall(&self, p: Point<D>) -> bool {
        let (b, t) = (self.bounds(), self.tolerance());
        (0..D).any(|i| (p[i] - b.min[i]).abs() <= t || (p[i] - b.max[i]).abs() <= t)
    }
}

/// What the cells of either dimension share: their boxes and an R-tree over
/// them for point location, the portals, the free components, the box and
/// the tie tolerance.
#[derive(Debug)]
pub struct CellTable<const D: usize> {
    cell_bounds: Vec<Aabb<D>>,
    /// The cell boxes grown by the tolerance.
    index: BoxIndex<D>,
    portals: Vec<Portal>,
    escapable: Vec<bool>,
    components: usize,
    bounds: Aabb<D>,
    tolerance: f64,
}

/// Numbered boxes in an R-tree.
#[derive(Clone, Debug)]
pub struct BoxIndex<const D: usize>(RTree<GeomWithData<Rectangle<[f64; D]>, usize>>);

/// The ray from `p` along `d` (t ≥ 0), as an R-tree search.
struct Ray<const D: usize> {
    p: Point<D>,
    d: Point<D>,
}

impl<const D: usize> Ray<D> {
    /// Whether the ray meets the closed box `[lo, hi]`.
    fn meets(&self, lo: [f64; D], hi: [f64; D]) -> bool {
        Aabb { min: lo, max: hi }
            .clip_line(self.p, self.d, 0.0, f64::INFINITY)
            .is_some()
    }
}

impl<const D: usize> SelectionFunction<GeomWithData<Rectangle<[f64; D]>, usize>> for Ray<D> {
    fn should_unpack_parent(&self, envelope: &AABB<[f64; D]>) -> bool {
        self.meets(envelope.lower(), envelope.upper())
    }

    fn should_unpack_leaf(&self, leaf: &GeomWithData<Rectangle<[f64; D]>, usize>) -> bool {
        let envelope = leaf.envelope();
        self.meets(envelope.lower(), envelope.upper())
    }
}

impl<const D: usize> BoxIndex<D> {
    /// The index of `boxes`, each numbered by its position.
    pub fn new(boxes: impl IntoIterator<Item = Aabb<D>>) -> Self {
        BoxIndex(RTree::bulk_load(
            boxes
                .into_iter()
                .enumerate()
                .map(|(k, b)| GeomWithData::new(Rectangle::from_corners(b.min, b.max), k))
                .collect(),
        ))
    }

    /// The numbers of the boxes meeting `b` (boxes closed), in no order.
    pub fn meeting(&self, b: &Aabb<D>) -> impl Iterator<Item = usize> + '_ {
        self.0
            .locate_in_envelope_intersecting(&AABB::from_corners(b.min, b.max))
            .map(|g| g.data)
    }

    /// The numbers of the boxes that the ray from `p` along `d` (t ≥ 0)
    /// meets (boxes closed, up to rounding of the slab test), in no order.
    pub fn along(&self, p: Point<D>, d: Point<D>) -> impl Iterator<Item = usize> + '_ {
        self.0
            .locate_with_selection_function(Ray { p, d })
            .map(|g| g.data)
    }
}

impl<const D: usize> CellTable<D> {
    /// The table of cells with boxes `cell_bounds` meeting in `portals`,
    /// where `on_box[k]` tells whether cell k touches the box `bounds`; ties
    /// within `tolerance`.
    ///
    /// Guarantees: the free components are the classes of cells joined by
    /// chains of portals, and a cell is escapable exactly when its component
    /// holds the first cell touching the box (all such cells share one
    /// component when the box strictly contains the object).
    pub fn new(
        cell_bounds: Vec<Aabb<D>>,
        portals: Vec<Portal>,
        on_box: &[bool],
        bounds: Aabb<D>,
        tolerance: f64,
    ) -> Self {
        let m = cell_bounds.len();
        let mut adjacent = vec![Vec::new(); m];
        for p in &portals {
            adjacent[p.cells[0]].push(p.cells[1]);
            adjacent[p.cells[1]].push(p.cells[0]);
        }
        // Flood fill through portals, from the cells on the box first, so
        // that their component is number 0.
        let mut component = vec![usize::MAX; m];
        let mut components = 0;
        let starts = (0..m)
            .filter(|&c| on_box[c])
            .chain((0..m).filter(|&c| !on_box[c]));
        for s in starts {
            if component[s] != usize::MAX {
                continue;
            }
            component[s] = components;
            let mut stack = vec![s];
            while let Some(c) = stack.pop() {
                for &n in &adjacent[c] {
                    if component[n] == usize::MAX {
                        component[n] = components;
                        stack.push(n);
                    }
                }
            }
            components += 1;
        }
        let any_on_box = on_box.iter().any(|&b| b);
        let escapable = component.iter().map(|&c| c == 0 && any_on_box).collect();
        let index = BoxIndex::new(cell_bounds.iter().map(|b| b.expanded(tolerance)));
        CellTable {
            cell_bounds,
            index,
            portals,
            escapable,
            components,
            bounds,
            tolerance,
        }
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.cell_bounds.len()
    }

    /// The tie tolerance.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The box the cells fill.
    pub fn bounds(&self) -> Aabb<D> {
        self.bounds
    }

    /// Number of free components (1 + the enclosed free regions).
    pub fn components(&self) -> usize {
        self.components
    }

    /// The pairs `(i, j)`, `i < j`, of escapable cells whose boxes are at
    /// most `reach` apart and for which `lower_bound` (a lower bound on
    /// their distance) is at most `reach`: the candidates for cells within
    /// `reach` of each other.
    pub fn escapable_pairs_within(
        &self,
        reach: f64,
        lower_bound: impl Fn(usize, usize) -> f64 + Sync,
    ) -> Vec<(usize, usize)> {
        (0..self.cell_count())
            .into_par_iter()
            .filter(|&i| self.escapable[i])
            .flat_map_iter(|i| {
                self.index
                    .meeting(&self.cell_bounds[i].expanded(reach))
                    .filter(|&j| {
                        j > i
                            && self.escapable[j]
                            && self.cell_bounds[i].distance(&self.cell_bounds[j]) <= reach
                            && lower_bound(i, j) <= reach
                    })
                    .map(|j| (i, j))
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    /// Point location through the R-tree: among the cells whose boxes grown
    /// by the tolerance hold `p`, the least-numbered that holds it
    /// (`outside_by` at most 0), else the one with the least `outside_by`
    /// (ties to the least number) if that is within the tolerance, else
    /// `None`.
    pub fn locate(&self, p: Point<D>, outside_by: impl Fn(usize) -> f64) -> Option<usize> {
        let mut inside = usize::MAX;
        let mut best = (f64::INFINITY, usize::MAX);
        for cell in self.index.meeting(&Aabb { min: p, max: p }) {
            if cell > inside {
                continue;
            }
            let out = outside_by(cell);
            if out <= 0.0 {
                inside = cell;
            } else if out < best.0 || (out == best.0 && cell < best.1) {
                best = (out, cell);
            }
        }
        if inside != usize::MAX {
            Some(inside)
        } else {
            (best.0 <= self.tolerance).then_some(best.1)
        }
    }

    /// Every cell whose box grown by the tolerance holds `p` and whose
    /// `outside_by` is at most the tolerance, ascending: the cells
    /// [`Self::locate`] chooses from.
    pub fn cells_at(&self, p: Point<D>, outside_by: impl Fn(usize) -> f64) -> Cells {
        let mut cells: Cells = self
            .index
            .meeting(&Aabb { min: p, max: p })
            .filter(|&cell| outside_by(cell) <= self.tolerance)
            .collect();
        cells.sort_unstable();
        cells
    }

    /// A cell's box grown by the tolerance, the box point location tests.
    pub fn grown_bounds(&self, cell: usize) -> Aabb<D> {
        self.cell_bounds[cell].expanded(self.tolerance)
    }
}

/// A straight move of one finger walked through the cells to the box wall,
/// for [`FreeSpace::ray_to_box`]: outside the obstacle's box every point of
/// the box is free; inside it the move goes from cell to neighbour across
/// portals.
pub struct RayWalk<'a, const D: usize> {
    /// The box the cells fill.
    pub bounds: Aabb<D>,
    /// A box holding the obstacle.
    pub obstacle: Aabb<D>,
    /// The longest gap between the spans of two cells taken as none.
    pub gap: f64,
    /// The cells sharing a portal with each cell, each with the id of the
    /// side of the first cell the portal lies on (`u32::MAX` for none).
    pub neighbours: &'a [Vec<(u32, u32)>],
}

impl<const D: usize> RayWalk<'_, D> {
    /// Where the move from `p`, a point of `cell`, along `d` reaches the
    /// box wall, when every point of it in the obstacle's box lies in a
    /// chain of cells joined by portals, each span starting within `gap`
    /// of where the one before ended. `span(c, u, to)` is the part of the
    /// move p + t·u (u the unit vector along `d`), t from 0 to `to`, in
    /// cell c, cut by [`Span::cut`] (the side it ends on `u32::MAX` at
    /// `to`), or `None` when the move misses c. Each step tries the neighbours across
    /// the side the last span ended on, then all, and goes on in the one
    /// whose span reaches farthest (after a side no portal lies on, none);
    /// each reaches farther than the last, so no cell is entered twice. A
    /// move blocked by the obstacle, or passing between cells that only
    /// touch, gives `None`.
    pub fn walk(
        &self,
        cell: usize,
        p: Point<D>,
        d: Point<D>,
        span: impl Fn(usize, Point<D>, f64) -> Option<Span>,
    ) -> Option<Point<D>> {
        let length = dot(d, d).sqrt();
        if !(length > 0.0 && length.is_finite()) {
            return None;
        }
        let u = d.map(|c| c / length);
        let (_, end) = self.bounds.clip_line(p, u, 0.0, f64::INFINITY)?;
        let wall = std::array::from_fn(|k| p[k] + end * u[k]);
        let Some((_, to)) = self.obstacle.clip_line(p, u, 0.0, end) else {
            return Some(wall);
        };
        let gap = self.gap;
        let (mut reach, mut exit) = match span(cell, u, to) {
            Some(s) if s.lo <= gap => (s.hi, s.exit),
            _ => (0.0, u32::MAX),
        };
        let step = |at: usize, reach: f64, across: Option<u32>| {
            self.neighbours[at]
                .iter()
                .filter(|&&(side, _)| across.is_none_or(|k| k == side))
                .filter_map(|&(_, c)| span(c as usize, u, to).map(|s| (c as usize, s)))
                .filter(|(_, s)| s.lo <= reach + gap && s.hi > reach)
                .max_by(|x, y| x.1.hi.total_cmp(&y.1.hi))
        };
        let mut at = cell;
        while reach < to - gap {
            let across = (exit != u32::MAX).then_some(exit);
            // A side no portal lies on is the obstacle's (or the box's,
            // past `to`): the others are tried only where one does, for a
            // move leaving through an edge or a corner.
            let portal = |side| self.neighbours[at].iter().any(|&(s, _)| s == side);
            let next = step(at, reach, across).or_else(|| {
                across
                    .is_some_and(portal)
                    .then(|| step(at, reach, None))
                    .flatten()
            });
            let (c, s) = next?;
            (at, reach, exit) = (c, s.hi, s.exit);
        }
        Some(wall)
    }
}

/// The part t ∈ [lo, hi] of a move p + t·u inside a convex cell, and the
/// id of the side it leaves by (`u32::MAX` for none).
#[derive(Clone, Copy, Debug)]
pub struct Span {
    pub lo: f64,
    pub hi: f64,
    pub exit: u32,
}

impl Span {
    /// The whole move up to `to`.
    pub fn new(to: f64) -> Self {
        Span {
            lo: 0.0,
            hi: to,
            exit: u32::MAX,
        }
    }

    /// Cuts the span to the half-space s + t·ds ≤ 0 of side `side`: false
    /// when nothing is left.
    pub fn cut(&mut self, s: f64, ds: f64, side: u32) -> bool {
        if ds > 0.0 {
            let t = -s / ds;
            if t < self.hi {
                (self.hi, self.exit) = (t, side);
            }
        } else if ds < 0.0 {
            self.lo = self.lo.max(-s / ds);
        } else if s > 0.0 {
            return false;
        }
        self.lo <= self.hi
    }
}

/// A numbering of cells along a Z-order (Morton) curve of their centres, so
/// that neighbouring cells, and so neighbouring nodes, sit close in memory.
pub struct ZOrder {
    /// The old index of each new cell.
    order: Vec<usize>,
    /// The new index of each old cell.
    rank: Vec<usize>,
}

impl ZOrder {
    /// Orders cells by the Morton code of their centres quantized in
    /// `bounds` (16 bits per axis in the plane, 21 in space); ties keep
    /// their order.
    pub fn new<const D: usize>(centres: &[Point<D>], bounds: &Aabb<D>) -> Self {
        let bits: u32 = if D <= 2 { 16 } else { 63 / D as u32 };
        let scale = ((1u64 << bits) - 1) as f64;
        let code = |c: &Point<D>| {
            let q: [u64; D] = std::array::from_fn(|i| {
                (((c[i] - bounds.min[i]) / (bounds.max[i] - bounds.min[i])).clamp(0.0, 1.0) * scale)
                    as u64
            });
            let mut code = 0u64;
            for b in 0..bits {
                for (i, &qi) in q.iter().enumerate() {
                    code |= ((qi >> b) & 1) << (b as usize * D + i);
                }
            }
            code
        };
        let mut order: Vec<usize> = (0..centres.len()).collect();
        order.sort_by_key(|&i| code(&centres[i]));
        let mut rank = vec![0; order.len()];
        for (new, &old) in order.iter().enumerate() {
            rank[old] = new;
        }
        ZOrder { order, rank }
    }

    /// The new index of the cell numbered `old` before.
    pub fn rank(&self, old: usize) -> usize {
        self.rank[old]
    }

    /// Per-cell items, renumbered.
    pub fn apply<T>(&self, items: Vec<T>) -> Vec<T> {
        let mut items: Vec<Option<T>> = items.into_iter().map(Some).collect();
        self.order
            .iter()
            .map(|&o| items[o].take().expect("a permutation"))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(lo: f64, hi: f64) -> Aabb<2> {
        Aabb {
            min: [lo; 2],
            max: [hi; 2],
        }
    }

    #[test]
    fn z_order_interleaves_x_then_y() {
        let centres = [[0.75, 0.75], [0.25, 0.75], [0.75, 0.25], [0.25, 0.25]];
        let z = ZOrder::new(&centres, &unit(0.0, 1.0));
        assert_eq!(z.apply(vec![0, 1, 2, 3]), vec![3, 2, 1, 0]);
        assert_eq!((0..4).map(|c| z.rank(c)).collect::<Vec<_>>(), [3, 2, 1, 0]);
        let space = [[0.9, 0.1, 0.1], [0.1, 0.1, 0.9], [0.1, 0.9, 0.1]];
        let box3 = Aabb {
            min: [0.0; 3],
            max: [1.0; 3],
        };
        assert_eq!(ZOrder::new(&space, &box3).apply(vec![0, 1, 2]), [0, 2, 1]);
    }

    #[test]
    fn a_ray_meets_the_boxes_ahead_of_it() {
        // Unit boxes from x = k, k = 0..5: rays from inside the third both
        // ways, along the boxes' top side, above them, and tilted up.
        let index = BoxIndex::new((0..5).map(|k| Aabb {
            min: [k as f64, 0.0],
            max: [k as f64 + 1.0, 1.0],
        }));
        let along = |p: Point<2>, d: Point<2>| {
            let mut hits: Vec<usize> = index.along(p, d).collect();
            hits.sort_unstable();
            hits
        };
        assert_eq!(along([2.5, 0.5], [1.0, 0.0]), [2, 3, 4]);
        assert_eq!(along([2.5, 0.5], [-1.0, 0.0]), [0, 1, 2]);
        assert_eq!(along([-1.0, 1.0], [1.0, 0.0]), [0, 1, 2, 3, 4]);
        assert!(along([-1.0, 1.5], [1.0, 0.0]).is_empty());
        assert_eq!(along([0.5, 0.5], [1.0, 1.0]), [0, 1]);
    }

    #[test]
    fn only_the_component_on_the_box_escapes() {
        // Cells 0-1-2 joined by portals with 2 on the box; 3-4 enclosed.
        let portal = |a, b| Portal { cells: [a, b] };
        let table = CellTable::new(
            (0..5).map(|k| unit(k as f64, k as f64 + 1.0)).collect(),
            vec![portal(0, 1), portal(1, 2), portal(3, 4)],
            &[false, false, true, false, false],
            unit(-1.0, 7.0),
            1e-9,
        );
        assert_eq!(table.components(), 2);
        assert_eq!(table.escapable, [true, true, true, false, false]);
        // Boxes 0 and 1 share the corner (1, 1): either holds it.
        assert!(matches!(table.locate([1.0, 1.0], |_| 0.0), Some(0 | 1)));
        assert_eq!(table.locate([0.5, 0.5], |_| 0.0), Some(0));
        assert_eq!(table.locate([0.5, 0.5], |_| 1e-10), Some(0));
        assert_eq!(table.locate([0.5, 0.5], |_| 1.0), None);
        // Cells of both components touch at (3, 3): both hold it, to
        // within the tolerance, ascending.
        assert_eq!(table.cells_at([3.0, 3.0], |_| 0.0).as_slice(), [2, 3]);
        let out = |far: f64| move |c: usize| if c == 2 { far } else { 0.0 };
        assert_eq!(table.cells_at([3.0, 3.0], out(1e-10)).as_slice(), [2, 3]);
        assert_eq!(table.cells_at([3.0, 3.0], out(1e-8)).as_slice(), [3]);
        assert!(table.cells_at([0.5, 0.5], |_| 1.0).is_empty());
    }
}
