//! The planar free space: a constrained Delaunay triangulation of the box
//! minus the object (spade), merged into convex cells by Hertel–Mehlhorn.
//!
//! Hertel–Mehlhorn removes every triangulation diagonal whose removal keeps
//! both its endpoints convex; the result has at most four times the fewest
//! convex cells possible. The diagonals left between free cells are the
//! portals.

use std::collections::BTreeMap;

use spade::handles::{FixedFaceHandle, InnerTag};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use crate::free_space::{CellTable, Cells, FreeSpace, Portal, ZOrder};
use crate::geometry::{
    convex_convex, convex_hull, distance, dot, orient, segment_segment_distance, sub, Aabb,
    Closest, ConvexSet, Point,
};
use crate::object::plane::PolygonalObject;

/// Why the plane could not be decomposed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DecomposeError {
    #[error("the box {bounds:?} does not strictly contain the object")]
    BoxTooSmall { bounds: Aabb<2> },
    #[error("{0}: out of the triangulation's range (give the polygon in another unit)")]
    Range(String),
}

/// Sizes of the decomposition, for reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PlanarStats {
    /// Free triangles of the constrained Delaunay triangulation.
    pub triangles: usize,
    /// Free-space components (1 + number of enclosed free regions).
    pub components: usize,
}

/// The decomposed planar free space.
pub struct PlanarFreeSpace {
    cells: Vec<Vec<Point<2>>>,
    /// The object or box edges on each cell's boundary.
    walls: Vec<Vec<[Point<2>; 2]>>,
    segments: Vec<[Point<2>; 2]>,
    /// The sides of each cell as vertex index pairs.
    cell_edges: Vec<Vec<[u32; 2]>>,
    /// The box of each cell's walls, `None` when it has none.
    wall_bounds: Vec<Option<Aabb<2>>>,
    /// The cells laid out for the edge weights.
    convex: ConvexSet,
    table: CellTable<2>,
    grid: CellGrid,
    stats: PlanarStats,
}

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

impl PlanarFreeSpace {
    /// Decomposes `bounds` minus the object into convex cells.
    ///
    /// Guarantees: cells are closed convex polygons (counter-clockwise) with
    /// disjoint interiors covering the box minus the object's interior; each
    /// portal is a segment on the boundary of both its cells; cells of the
    /// component touching the box are escapable.
    pub fn new(object: &PolygonalObject, bounds: Aabb<2>) -> Result<Self, DecomposeError> {
        let ob = object.bounds();
        if !(0..2).all(|i| bounds.min[i] < ob.min[i] && bounds.max[i] > ob.max[i]) {
            return Err(DecomposeError::BoxTooSmall { bounds });
        }
        let cdt = triangulate(object, &bounds)?;
        let free = free_faces(&cdt);
        let removed = hertel_mehlhorn(&cdt, &free);
        let merged = merge_faces(&cdt, &free, &removed);
        let order = ZOrder::new(
            &merged.polygons.iter().map(|c| mean(c)).collect::<Vec<_>>(),
            &bounds,
        );
        let cell_of: Vec<usize> = merged
            .cell_of
            .iter()
            .map(|&c| if c == usize::MAX { c } else { order.rank(c) })
            .collect();
        let cells = order.apply(merged.polygons);
        let walls = order.apply(merged.walls);
        let on_box = order.apply(merged.on_box);
        let (portals, segments) = kept_diagonals(&cdt, &removed, &cell_of);
        let cell_bounds = cells
            .iter()
            .map(|c| Aabb::of_points(c.iter().copied()).expect("cell has vertices"))
            .collect();
        let table = CellTable::new(
            cell_bounds,
            portals,
            &on_box,
            bounds,
            1e-9 * ob.longest_side(),
        );
        let stats = PlanarStats {
            triangles: free.iter().filter(|&&f| f).count(),
            components: table.components(),
        };
        let cell_edges = cells
            .iter()
            .map(|c| {
                let n = c.len() as u32;
                (0..n).map(|i| [i, (i + 1) % n]).collect()
            })
            .collect();
        let grid = CellGrid::new(&cells, &table);
        let convex = ConvexSet::new(&cells);
        let wall_bounds = walls
            .iter()
            .map(|w| Aabb::of_points(w.iter().flatten().copied()))
            .collect();
        Ok(PlanarFreeSpace {
            cells,
            walls,
            segments,
            cell_edges,
            wall_bounds,
            convex,
            table,
            grid,
            stats,
        })
    }

    /// The cells, each a counter-clockwise convex polygon.
    pub fn cells(&self) -> &[Vec<Point<2>>] {
        &self.cells
    }

    /// The segment of each portal.
    pub fn portal_segments(&self) -> &[[Point<2>; 2]] {
        &self.segments
    }

    /// Sizes of the decomposition.
    pub fn stats(&self) -> PlanarStats {
        self.stats
    }
}

/// The constrained Delaunay triangulation of the box with the object's
/// rings and the box's sides as constraints.
fn triangulate(object: &PolygonalObject, bounds: &Aabb<2>) -> Result<Cdt, DecomposeError> {
    let mut vertices = Vec::with_capacity(object.vertex_count() + 4);
    let mut edges = Vec::with_capacity(object.vertex_count() + 4);
    for ring in object.rings() {
        let base = vertices.len();
        let n = ring.len();
        vertices.extend(ring.iter().map(|p| Point2::new(p[0], p[1])));
        edges.extend((0..n).map(|i| [base + i, base + (i + 1) % n]));
    }
    let base = vertices.len();
    let (lo, hi) = (bounds.min, bounds.max);
    vertices.extend([
        Point2::new(lo[0], lo[1]),
        Point2::new(hi[0], lo[1]),
        Point2::new(hi[0], hi[1]),
        Point2::new(lo[0], hi[1]),
    ]);
    edges.extend((0..4).map(|i| [base + i, base + (i + 1) % 4]));
    Cdt::bulk_load_cdt(vertices, edges).map_err(|e| {
        DecomposeError::Range(match e {
            spade::InsertionError::TooSmall => format!(
                "a coordinate of the object or its box is nonzero but below {:e} in magnitude",
                spade::MIN_ALLOWED_VALUE
            ),
            spade::InsertionError::TooLarge => format!(
                "a coordinate of the object or its box lies beyond ±{:e}",
                spade::MAX_ALLOWED_VALUE
            ),
            spade::InsertionError::NAN => "a coordinate is not a number".to_string(),
        })
    })
}

/// The object's interior as convex polygons (counter-clockwise): its
/// triangles merged by Hertel–Mehlhorn. For the physics engine's colliders.
pub fn convex_pieces(object: &PolygonalObject) -> Result<Vec<Vec<Point<2>>>, DecomposeError> {
    let ob = object.bounds();
    let cdt = triangulate(object, &ob.expanded(ob.longest_side().max(1.0)))?;
    let free = free_faces(&cdt);
    let mut solid = vec![false; free.len()];
    for f in cdt.inner_faces() {
        solid[f.fix().index()] = !free[f.fix().index()];
    }
    let removed = hertel_mehlhorn(&cdt, &solid);
    Ok(merge_faces(&cdt, &solid, &removed).polygons)
}

/// The vertex mean of a polygon.
fn mean(polygon: &[Point<2>]) -> Point<2> {
    let k = polygon.len() as f64;
    std::array::from_fn(|i| polygon.iter().map(|p| p[i]).sum::<f64>() / k)
}

/// Faces of a triangulation joined into convex polygons.
struct MergedFaces {
    /// Each polygon, counter-clockwise.
    polygons: Vec<Vec<Point<2>>>,
    /// The constraint edges (object or box) on each polygon's boundary.
    walls: Vec<Vec<[Point<2>; 2]>>,
    /// Whether each polygon has an edge on the box.
    on_box: Vec<bool>,
    /// Each face's polygon, `usize::MAX` for faces not joined.
    cell_of: Vec<usize>,
}

/// Joins the faces marked in `member` across the `removed` diagonals,
/// numbering the polygons in order of their first face.
fn merge_faces(cdt: &Cdt, member: &[bool], removed: &[bool]) -> MergedFaces {
    let mut out = MergedFaces {
        polygons: Vec::new(),
        walls: Vec::new(),
        on_box: Vec::new(),
        cell_of: vec![usize::MAX; member.len()],
    };
    for face in cdt.inner_faces() {
        let f = face.fix().index();
        if !member[f] || out.cell_of[f] != usize::MAX {
            continue;
        }
        let id = out.polygons.len();
        out.cell_of[f] = id;
        let mut stack = vec![face.fix()];
        let mut points = Vec::new();
        let mut wall = Vec::new();
        let mut on_box = false;
        while let Some(h) = stack.pop() {
            let fh = cdt.face(h);
            points.extend(fh.positions().iter().map(|p| [p.x, p.y]));
            for e in fh.adjacent_edges() {
                if e.is_constraint_edge() {
                    let [p, q] = e.positions();
                    wall.push([[p.x, p.y], [q.x, q.y]]);
                    on_box |= e.rev().face().is_outer();
                }
                if removed[e.as_undirected().index()] {
                    if let Some(nb) = e.rev().face().as_inner() {
                        if out.cell_of[nb.fix().index()] == usize::MAX {
                            out.cell_of[nb.fix().index()] = id;
                            stack.push(nb.fix());
                        }
                    }
                }
            }
        }
        out.polygons.push(convex_hull(&points));
        out.walls.push(wall);
        out.on_box.push(on_box);
    }
    out
}

/// The portals: kept diagonals between faces of different cells, one per
/// cell pair (ordered by the pair), with each portal's segment.
fn kept_diagonals(
    cdt: &Cdt,
    removed: &[bool],
    cell_of: &[usize],
) -> (Vec<Portal>, Vec<[Point<2>; 2]>) {
    let mut by_pair: BTreeMap<(usize, usize), Vec<Point<2>>> = BTreeMap::new();
    for e in cdt.undirected_edges() {
        if e.is_constraint_edge() || removed[e.index()] {
            continue;
        }
        let [d, r] = [e.as_directed(), e.as_directed().rev()];
        let (Some(f1), Some(f2)) = (d.face().as_inner(), r.face().as_inner()) else {
            continue;
        };
        let (c1, c2) = (cell_of[f1.fix().index()], cell_of[f2.fix().index()]);
        if c1 == usize::MAX || c2 == usize::MAX || c1 == c2 {
            continue;
        }
        by_pair
            .entry((c1.min(c2), c1.max(c2)))
            .or_default()
            .extend(e.positions().iter().map(|p| [p.x, p.y]));
    }
    by_pair
        .into_iter()
        .map(|((c1, c2), pts)| (Portal { cells: [c1, c2] }, farthest_pair(&pts)))
        .unzip()
}

/// The two points of a collinear set farthest apart.
fn farthest_pair(pts: &[Point<2>]) -> [Point<2>; 2] {
    let mut best = [pts[0], pts[1]];
    let mut len = -1.0;
    for (i, &p) in pts.iter().enumerate() {
        for &q in &pts[i + 1..] {
            let d = dot(sub(p, q), sub(p, q));
            if d > len {
                len = d;
                best = [p, q];
            }
        }
    }
    best
}

/// Marks the free faces (outside the object) by a flood fill from the box
/// that flips at every object edge; indexed by face.
fn free_faces(cdt: &Cdt) -> Vec<bool> {
    let faces = cdt.all_faces().len();
    let mut free = vec![false; faces];
    let mut seen = vec![false; faces];
    let start = cdt
        .convex_hull()
        .next()
        .and_then(|e| e.rev().face().as_inner())
        .expect("the box has an inner face along its boundary");
    let mut stack: Vec<(FixedFaceHandle<InnerTag>, bool)> = vec![(start.fix(), true)];
    seen[start.fix().index()] = true;
    while let Some((h, is_free)) = stack.pop() {
        free[h.index()] = is_free;
        for e in cdt.face(h).adjacent_edges() {
            if let Some(nb) = e.rev().face().as_inner() {
                let i = nb.fix().index();
                if !seen[i] {
                    seen[i] = true;
                    stack.push((nb.fix(), is_free != e.is_constraint_edge()));
                }
            }
        }
    }
    free
}

/// Hertel–Mehlhorn: removes each diagonal between free faces whose removal
/// leaves both endpoints convex. Returns the removed flag per undirected edge.
fn hertel_mehlhorn(cdt: &Cdt, free: &[bool]) -> Vec<bool> {
    let mut removed = vec![false; cdt.num_undirected_edges()];
    for e in cdt.undirected_edges() {
        if e.is_constraint_edge() {
            continue;
        }
        let d = e.as_directed();
        let both_free = [d, d.rev()]
            .iter()
            .all(|h| h.face().as_inner().is_some_and(|f| free[f.fix().index()]));
        if !both_free {
            continue;
        }
        let convex_at =
            |h: spade::handles::DirectedEdgeHandle<'_, Point2<f64>, (), spade::CdtEdge<()>, ()>| {
                let mut f = h.ccw();
                while removed[f.as_undirected().index()] {
                    f = f.ccw();
                }
                let mut g = h.cw();
                while removed[g.as_undirected().index()] {
                    g = g.cw();
                }
                let u = h.from().position();
                let (pu, pf, pg) = ([u.x, u.y], f.to().position(), g.to().position());
                let (pf, pg) = ([pf.x, pf.y], [pg.x, pg.y]);
                let o = orient(pu, pg, pf);
                o > 0.0 || (o == 0.0 && dot(sub(pf, pu), sub(pg, pu)) < 0.0)
            };
        if convex_at(d) && convex_at(d.rev()) {
            removed[e.index()] = true;
        }
    }
    removed
}

impl FreeSpace<2> for PlanarFreeSpace {
    type Obstacle = PolygonalObject;

    fn cell_table(&self) -> &CellTable<2> {
        &self.table
    }

    fn portal_to_cell(&self, portal: usize, cell: usize) -> Closest<2> {
        // The portal lies in the boundary of two other cells, so it cannot
        // enter this cell's interior.
        convex_convex(&self.segments[portal], &self.cells[cell])
    }

    fn portal_distances(&self, portal: usize, out: &mut [f64]) {
        self.convex.segment_distances(&self.segments[portal], out);
    }

    fn cell_to_cell(&self, a: usize, b: usize) -> Closest<2> {
        convex_convex(&self.cells[a], &self.cells[b])
    }

    fn wall_to_wall(&self, a: usize, b: usize) -> f64 {
        let mut best = f64::INFINITY;
        for p in &self.walls[a] {
            for q in &self.walls[b] {
                best = best.min(segment_segment_distance(p, q));
            }
        }
        best
    }

    fn cell_distance(&self, a: usize, b: usize) -> f64 {
        self.convex.distance(a, b)
    }

    fn walls_within(&self, a: usize, b: usize, reach: f64) -> bool {
        // Walls whose boxes are farther apart than reach by more than the
        // tolerance (far above the rounding of either distance) cannot be
        // within reach.
        let slack = reach + self.table.tolerance();
        let (Some(ba), Some(bb)) = (&self.wall_bounds[a], &self.wall_bounds[b]) else {
            return false;
        };
        if ba.distance(bb) > slack {
            return false;
        }
        self.walls[a].iter().any(|p| {
            let bp = Aabb::of_points(p.iter().copied()).expect("two points");
            bp.distance(bb) <= slack
                && self.walls[b].iter().any(|q| {
                    let bq = Aabb::of_points(q.iter().copied()).expect("two points");
                    bp.distance(&bq) <= slack && segment_segment_distance(p, q) <= reach
                })
        })
    }

    fn locate(&self, p: Point<2>) -> Option<usize> {
        self.grid.locate(p, |c| self.outside_by(c, p))
    }

    fn cells_at(&self, p: Point<2>) -> Cells {
        self.grid.cells_at(p, |c| self.outside_by(c, p))
    }

    fn cell_vertices(&self, cell: usize) -> &[Point<2>] {
        &self.cells[cell]
    }

    fn cell_edges(&self, cell: usize) -> &[[u32; 2]] {
        &self.cell_edges[cell]
    }

    fn portal_vertices(&self, portal: usize) -> &[Point<2>] {
        &self.segments[portal]
    }

    fn outside_by(&self, cell: usize, p: Point<2>) -> f64 {
        let c = &self.cells[cell];
        let n = c.len();
        let mut worst: f64 = 0.0;
        for i in 0..n {
            let (a, b) = (c[i], c[(i + 1) % n]);
            let o = orient(a, b, p);
            if o < 0.0 {
                let e = sub(b, a);
                worst = worst.max(-o / dot(e, e).sqrt());
            }
        }
        worst
    }
}

/// Point location for planar cells: a uniform grid over the box, each
/// bucket listing (in ascending order) every cell that may hold a point of
/// the bucket or lie within the tolerance of one, by the cells' boxes and
/// their edges' lines; a bucket listing more than [`LEAF`] cells is refined
/// into a grid of its own while that thins it.
struct CellGrid {
    /// The cells' boxes grown by the tolerance, as point location tests them.
    grown: Vec<Aabb<2>>,
    /// Grid 0 is the top one.
    grids: Vec<Grid>,
    /// Per bucket of every grid: `(start, len)` in `cells`, or
    /// `(grid, REFINED)`.
    slots: Vec<(u32, u32)>,
    cells: Vec<u32>,
    /// Points outside this box hold no cell.
    reach: Aabb<2>,
    tolerance: f64,
    /// The most buckets the grids may hold.
    budget: usize,
}

/// One grid: `n` buckets per axis over `rect`, its slots from `first`.
struct Grid {
    rect: Aabb<2>,
    scale: [f64; 2],
    n: [usize; 2],
    first: usize,
}

/// A bucket's slot that points to a finer grid.
const REFINED: u32 = u32::MAX;
/// Buckets listing more cells than this are refined.
const LEAF: usize = 6;
/// Refinement stops at this depth below the top grid.
const DEPTH: usize = 4;
/// Refinement stops when the grids would hold more than this many buckets
/// per cell (plus a constant), whatever the shapes.
const BUCKETS_PER_CELL: usize = 64;

impl Grid {
    fn bucket(&self, p: Point<2>) -> usize {
        let ix = |k: usize| {
            let t = ((p[k] - self.rect.min[k]) * self.scale[k]).floor();
            (t.max(0.0) as usize).min(self.n[k] - 1)
        };
        self.first + ix(1) * self.n[0] + ix(0)
    }

    fn bucket_rect(&self, ix: usize, iy: usize) -> Aabb<2> {
        let side = |k: usize| (self.rect.max[k] - self.rect.min[k]) / self.n[k] as f64;
        let (sx, sy) = (side(0), side(1));
        Aabb {
            min: [
                self.rect.min[0] + ix as f64 * sx,
                self.rect.min[1] + iy as f64 * sy,
            ],
            max: [
                self.rect.min[0] + (ix + 1) as f64 * sx,
                self.rect.min[1] + (iy + 1) as f64 * sy,
            ],
        }
    }
}

impl CellGrid {
    /// The grid over `table`'s box for the counter-clockwise convex `cells`.
    ///
    /// Guarantees: [`Self::locate`] answers as [`CellTable::locate`] does.
    fn new(cells: &[Vec<Point<2>>], table: &CellTable<2>) -> Self {
        let tol = table.tolerance();
        let bounds = table.bounds();
        let diag = distance(bounds.min, bounds.max);
        // Rounding of the bucket arithmetic and of the edge-line test, far
        // below the tolerance for any box of sane coordinates.
        let slack = 1e-12
            * diag.max(
                bounds
                    .min
                    .iter()
                    .chain(&bounds.max)
                    .fold(0.0, |m, c| m.max(c.abs())),
            );
        let margin = 2.0 * tol + slack;
        let grown: Vec<Aabb<2>> = (0..cells.len()).map(|c| table.grown_bounds(c)).collect();
        let mut grid = CellGrid {
            grown,
            grids: Vec::new(),
            slots: Vec::new(),
            cells: Vec::new(),
            reach: bounds.expanded(margin),
            tolerance: tol,
            budget: BUCKETS_PER_CELL * cells.len() + (1 << 16),
        };
        let side = (cells.len() as f64).sqrt().ceil().max(1.0) as usize;
        let all: Vec<u32> = (0..cells.len() as u32).collect();
        grid.refine(cells, bounds, side, &all, 0, margin);
        grid
    }

    /// Adds a grid of `side` × `side` buckets over `rect` for the
    /// `candidates` (ascending), refining crowded buckets; returns its id.
    fn refine(
        &mut self,
        cells: &[Vec<Point<2>>],
        rect: Aabb<2>,
        side: usize,
        candidates: &[u32],
        depth: usize,
        margin: f64,
    ) -> u32 {
        let id = self.grids.len();
        let first = self.slots.len();
        let g = Grid {
            rect,
            scale: std::array::from_fn(|k| side as f64 / (rect.max[k] - rect.min[k])),
            n: [side; 2],
            first,
        };
        self.slots.resize(first + side * side, (0, 0));
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); side * side];
        for &c in candidates {
            let b = self.grown[c as usize].expanded(margin);
            let lo = g.bucket(b.min) - first;
            let hi = g.bucket(b.max) - first;
            let (x0, y0, x1, y1) = (lo % side, lo / side, hi % side, hi / side);
            for iy in y0..=y1 {
                for ix in x0..=x1 {
                    let r = g.bucket_rect(ix, iy).expanded(margin);
                    if may_meet(&cells[c as usize], &r, margin) {
                        lists[iy * side + ix].push(c);
                    }
                }
            }
        }
        self.grids.push(g);
        for (k, list) in lists.into_iter().enumerate() {
            let sub = (list.len() as f64).sqrt().ceil().clamp(2.0, 16.0) as usize;
            let slot = if list.len() > LEAF
                && depth < DEPTH
                && list.len() < candidates.len()
                && self.slots.len() + sub * sub <= self.budget
            {
                let r = self.grids[id].bucket_rect(k % side, k / side);
                (
                    self.refine(cells, r, sub, &list, depth + 1, margin),
                    REFINED,
                )
            } else {
                let start = self.cells.len() as u32;
                self.cells.extend_from_slice(&list);
                (start, list.len() as u32)
            };
            self.slots[first + k] = slot;
        }
        id as u32
    }

    /// The bucket list (ascending) of the bucket holding `p`; `None` when
    /// `p` lies outside the grid's reach.
    fn list(&self, p: Point<2>) -> Option<&[u32]> {
        if !self.reach.contains(p) {
            return None;
        }
        let mut g = &self.grids[0];
        let (start, len) = loop {
            let (a, b) = self.slots[g.bucket(p)];
            if b != REFINED {
                break (a as usize, b as usize);
            }
            g = &self.grids[a as usize];
        };
        Some(&self.cells[start..start + len])
    }

    /// As [`CellTable::locate`] with the same `outside_by`.
    fn locate(&self, p: Point<2>, outside_by: impl Fn(usize) -> f64) -> Option<usize> {
        let mut best = (f64::INFINITY, usize::MAX);
        for &c in self.list(p)? {
            let c = c as usize;
            if !self.grown[c].contains(p) {
                continue;
            }
            let out = outside_by(c);
            if out <= 0.0 {
                return Some(c);
            }
            if out < best.0 {
                best = (out, c);
            }
        }
        (best.0 <= self.tolerance).then_some(best.1)
    }

    /// As [`CellTable::cells_at`] with the same `outside_by`.
    fn cells_at(&self, p: Point<2>, outside_by: impl Fn(usize) -> f64) -> Cells {
        let Some(list) = self.list(p) else {
            return Cells::new();
        };
        list.iter()
            .map(|&c| c as usize)
            .filter(|&c| self.grown[c].contains(p) && outside_by(c) <= self.tolerance)
            .collect()
    }
}

/// False only when no point of `rect` lies within `margin` of the
/// counter-clockwise convex `cell`'s side of one of its edges' lines (so
/// within `margin` of the cell): the rectangle's corners all lie farther
/// out than that from one edge.
fn may_meet(cell: &[Point<2>], rect: &Aabb<2>, margin: f64) -> bool {
    let corners = [
        rect.min,
        [rect.max[0], rect.min[1]],
        rect.max,
        [rect.min[0], rect.max[1]],
    ];
    let Some(&last) = cell.last() else {
        return false;
    };
    let mut prev = last;
    for &next in cell {
        let e = sub(next, prev);
        let len = dot(e, e).sqrt();
        let inside = corners
            .iter()
            .map(|&c| {
                let w = sub(c, prev);
                e[0] * w[1] - e[1] * w[0]
            })
            .fold(f64::NEG_INFINITY, f64::max);
        if inside < -margin * len {
            return false;
        }
        prev = next;
    }
    true
}
