//! The planar free space: a constrained Delaunay triangulation of the box
//! minus the object (spade), merged into convex cells by Hertel–Mehlhorn.
//!
//! Hertel–Mehlhorn removes every triangulation diagonal whose removal keeps
//! both its endpoints convex; the result has at most four times the fewest
//! convex cells possible. The diagonals left between free cells are the
//! portals.

use rstar::{RTree, RTreeObject, AABB};
use spade::handles::{FixedFaceHandle, InnerTag};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use crate::free_space::{nearest_holder, FreeSpace, Portal};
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

struct CellBox {
    cell: usize,
    envelope: AABB<[f64; 2]>,
}

impl RTreeObject for CellBox {
    type Envelope = AABB<[f64; 2]>;
    fn envelope(&self) -> Self::Envelope {
        self.envelope
    }
}

/// The decomposed planar free space.
pub struct PlanarFreeSpace {
    cells: Vec<Vec<Point<2>>>,
    cell_bounds: Vec<Aabb<2>>,
    /// The object or box edges on each cell's boundary.
    walls: Vec<Vec<[Point<2>; 2]>>,
    portals: Vec<Portal>,
    segments: Vec<[Point<2>; 2]>,
    escapable: Vec<bool>,
    bounds: Aabb<2>,
    index: RTree<CellBox>,
    tolerance: f64,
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
        if !(bounds.min[0] < ob.min[0]
            && bounds.min[1] < ob.min[1]
            && bounds.max[0] > ob.max[0]
            && bounds.max[1] > ob.max[1])
        {
            return Err(DecomposeError::BoxTooSmall { bounds });
        }
        let cdt = triangulate(object, &bounds)?;

        let faces = cdt.all_faces().len();
        let (free, component, components) = classify_faces(&cdt, faces);
        let removed = hertel_mehlhorn(&cdt, &free);

        // Cells: faces joined across removed diagonals.
        let mut cell_of = vec![usize::MAX; faces];
        let mut cells: Vec<Vec<Point<2>>> = Vec::new();
        let mut escapable = Vec::new();
        let mut walls: Vec<Vec<[Point<2>; 2]>> = Vec::new();
        for face in cdt.inner_faces() {
            let f = face.fix().index();
            if !free[f] || cell_of[f] != usize::MAX {
                continue;
            }
            let id = cells.len();
            let mut stack = vec![face.fix()];
            cell_of[f] = id;
            let mut points = Vec::new();
            let mut wall = Vec::new();
            while let Some(h) = stack.pop() {
                let fh = cdt.face(h);
                points.extend(fh.positions().iter().map(|p| [p.x, p.y]));
                for e in fh.adjacent_edges() {
                    if e.is_constraint_edge() {
                        let [p, q] = e.positions();
                        wall.push([[p.x, p.y], [q.x, q.y]]);
                    }
                    if removed[e.as_undirected().index()] {
                        if let Some(nb) = e.rev().face().as_inner() {
                            if cell_of[nb.fix().index()] == usize::MAX {
                                cell_of[nb.fix().index()] = id;
                                stack.push(nb.fix());
                            }
                        }
                    }
                }
            }
            cells.push(convex_hull(&points));
            walls.push(wall);
            escapable.push(component[f] == 0);
        }
        // Number cells along a Z-order curve of their centres, so that
        // neighbouring cells, and so neighbouring nodes, sit close in memory.
        let order = z_order(&cells, &bounds);
        let mut rank = vec![0; cells.len()];
        for (new, &old) in order.iter().enumerate() {
            rank[old] = new;
        }
        for c in cell_of.iter_mut().filter(|c| **c != usize::MAX) {
            *c = rank[*c];
        }
        let cells: Vec<Vec<Point<2>>> = order
            .iter()
            .map(|&o| std::mem::take(&mut cells[o]))
            .collect();
        let walls: Vec<Vec<[Point<2>; 2]>> = order
            .iter()
            .map(|&o| std::mem::take(&mut walls[o]))
            .collect();
        let escapable: Vec<bool> = order.iter().map(|&o| escapable[o]).collect();

        // Portals: kept diagonals between free faces, one per cell pair.
        let mut by_pair: std::collections::BTreeMap<(usize, usize), Vec<Point<2>>> =
            Default::default();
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
            let key = (c1.min(c2), c1.max(c2));
            by_pair
                .entry(key)
                .or_default()
                .extend(e.positions().iter().map(|p| [p.x, p.y]));
        }
        let mut portals = Vec::with_capacity(by_pair.len());
        let mut segments = Vec::with_capacity(by_pair.len());
        for ((c1, c2), pts) in by_pair {
            portals.push(Portal { cells: [c1, c2] });
            segments.push(farthest_pair(&pts));
        }

        let cell_bounds: Vec<Aabb<2>> = cells
            .iter()
            .map(|c| Aabb::of_points(c.iter().copied()).expect("cell has vertices"))
            .collect();
        let tolerance = 1e-9 * ob.longest_side();
        let index = RTree::bulk_load(
            cell_bounds
                .iter()
                .enumerate()
                .map(|(cell, b)| {
                    let g = b.expanded(tolerance);
                    CellBox {
                        cell,
                        envelope: AABB::from_corners(g.min, g.max),
                    }
                })
                .collect(),
        );
        let stats = PlanarStats {
            triangles: free.iter().filter(|&&f| f).count(),
            components,
        };
        Ok(PlanarFreeSpace {
            cells,
            cell_bounds,
            walls,
            portals,
            segments,
            escapable,
            bounds,
            index,
            tolerance,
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

    /// How far outside a convex cell `p` lies (≤ 0 inside).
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
    let faces = cdt.all_faces().len();
    let (free, _, _) = classify_faces(&cdt, faces);
    let mut solid = vec![false; faces];
    for f in cdt.inner_faces() {
        solid[f.fix().index()] = !free[f.fix().index()];
    }
    let removed = hertel_mehlhorn(&cdt, &solid);
    let mut seen = vec![false; faces];
    let mut pieces = Vec::new();
    for face in cdt.inner_faces() {
        let f = face.fix().index();
        if !solid[f] || seen[f] {
            continue;
        }
        seen[f] = true;
        let mut stack = vec![face.fix()];
        let mut points = Vec::new();
        while let Some(h) = stack.pop() {
            let fh = cdt.face(h);
            points.extend(fh.positions().iter().map(|p| [p.x, p.y]));
            for e in fh.adjacent_edges() {
                if removed[e.as_undirected().index()] {
                    if let Some(nb) = e.rev().face().as_inner() {
                        if !seen[nb.fix().index()] {
                            seen[nb.fix().index()] = true;
                            stack.push(nb.fix());
                        }
                    }
                }
            }
        }
        pieces.push(convex_hull(&points));
    }
    Ok(pieces)
}

/// Cell indices sorted by the Z-order (Morton) code of their vertex means.
fn z_order(cells: &[Vec<Point<2>>], bounds: &Aabb<2>) -> Vec<usize> {
    let spread = |v: u64| {
        let mut v = v & 0xffff_ffff;
        v = (v | (v << 16)) & 0x0000_ffff_0000_ffff;
        v = (v | (v << 8)) & 0x00ff_00ff_00ff_00ff;
        v = (v | (v << 4)) & 0x0f0f_0f0f_0f0f_0f0f;
        v = (v | (v << 2)) & 0x3333_3333_3333_3333;
        (v | (v << 1)) & 0x5555_5555_5555_5555
    };
    let code = |c: &Vec<Point<2>>| {
        let k = c.len() as f64;
        let q = |i: usize| {
            let mean = c.iter().map(|p| p[i]).sum::<f64>() / k;
            (((mean - bounds.min[i]) / (bounds.max[i] - bounds.min[i])).clamp(0.0, 1.0) * 65535.0)
                as u64
        };
        spread(q(0)) | (spread(q(1)) << 1)
    };
    let mut order: Vec<usize> = (0..cells.len()).collect();
    order.sort_by_key(|&i| code(&cells[i]));
    order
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

/// Marks free faces (outside the object) and their free components, by a
/// flood fill from the box that flips at every object edge. Component 0 is
/// the one touching the box.
fn classify_faces(cdt: &Cdt, faces: usize) -> (Vec<bool>, Vec<usize>, usize) {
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
    let mut component = vec![usize::MAX; faces];
    let mut count = 0;
    // Start with the box's face so that it gets component 0.
    let order = std::iter::once(start).chain(cdt.inner_faces());
    for face in order {
        let f = face.fix().index();
        if !free[f] || component[f] != usize::MAX {
            continue;
        }
        component[f] = count;
        let mut stack = vec![face.fix()];
        while let Some(h) = stack.pop() {
            for e in cdt.face(h).adjacent_edges() {
                if e.is_constraint_edge() {
                    continue;
                }
                if let Some(nb) = e.rev().face().as_inner() {
                    let i = nb.fix().index();
                    if free[i] && component[i] == usize::MAX {
                        component[i] = count;
                        stack.push(nb.fix());
                    }
                }
            }
        }
        count += 1;
    }
    (free, component, count)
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
    fn cell_count(&self) -> usize {
        self.cells.len()
    }

    fn portals(&self) -> &[Portal] {
        &self.portals
    }

    fn is_escapable(&self, cell: usize) -> bool {
        self.escapable[cell]
    }

    fn portal_to_cell(&self, portal: usize, cell: usize) -> Closest<2> {
        // The portal lies in the boundary of two other cells, so it cannot
        // enter this cell's interior.
        convex_convex(&self.segments[portal], &self.cells[cell])
    }

    fn cell_to_cell(&self, a: usize, b: usize) -> Closest<2> {
        convex_convex(&self.cells[a], &self.cells[b])
    }

    fn cell_gap_lower_bound(&self, a: usize, b: usize) -> f64 {
        self.cell_bounds[a].distance(&self.cell_bounds[b])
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

    fn tolerance(&self) -> f64 {
        self.tolerance
    }

    fn bounds(&self) -> Aabb<2> {
        self.bounds
    }

    fn locate(&self, p: Point<2>) -> Option<usize> {
        let candidates = self
            .index
            .locate_in_envelope_intersecting(&AABB::from_point(p))
            .map(|c| c.cell);
        nearest_holder(candidates, |c| self.outside_by(c, p), self.tolerance)
    }
}
