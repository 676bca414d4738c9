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

use crate::free_space::{CellTable, FreeSpace, Portal, ZOrder};
use crate::geometry::{convex_convex, convex_hull, dot, orient, sub, Aabb, Closest, Point};
use crate::object::plane::PolygonalObject;

/// Why the plane could not be decomposed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DecomposeError {
    #[error("the box {bounds:?} does not strictly contain the object")]
    BoxTooSmall { bounds: Aabb<2> },
    #[error("coordinates out of the triangulation's range: {0}")]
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
    table: CellTable<2>,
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
        Ok(PlanarFreeSpace {
            cells,
            walls,
            segments,
            cell_edges,
            table,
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
    Cdt::bulk_load_cdt(vertices, edges).map_err(|e| DecomposeError::Range(format!("{e:?}")))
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

    fn cell_to_cell(&self, a: usize, b: usize) -> Closest<2> {
        convex_convex(&self.cells[a], &self.cells[b])
    }

    fn wall_to_wall(&self, a: usize, b: usize) -> f64 {
        let mut best = f64::INFINITY;
        for p in &self.walls[a] {
            for q in &self.walls[b] {
                best = best.min(convex_convex(p, q).distance);
            }
        }
        best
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
