//! The spatial free space: the free leaves of an autopartition of the box
//! by the grown object's facet planes, merged greedily into convex cells
//! ([`crate::polytope::partition`]).
//!
//! Cells are the merged shapes, numbered in Z order; portals between cells
//! are the hulls of the leaf portals between them, and the parts of faces
//! that meet another cell across a gap the partition's rounding left
//! (`bridge_gaps`); walls are the cells' faces not covered by portals. Merging cuts m, and with it the m² nodes of
//! the graph.

use std::collections::BTreeMap;

use crate::free_space::{BoxIndex, CellTable, Cells, FreeSpace, Portal, RayWalk, Span, ZOrder};
use crate::geometry::{cross, distance, dot, normalized, sub, Aabb, Closest, Point};
use crate::object::space::{GrownPolyhedron, PolyhedralObject};
use crate::polytope::partition::{
    autopartition, covered_by, intersect_coplanar, merge_leaves, LeafPortal,
};
use crate::polytope::{
    area, clip_polygon, closest_features, features_within, planar_hull, polygon_normal, Face,
    Features, Plane, Polytope, P3,
};
use crate::tally::{Tally, Unit};
use crate::union_find::DisjointSets;

/// Why the space could not be decomposed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpatialDecomposeError {
    #[error("the box {bounds:?} does not strictly contain the object")]
    BoxTooSmall { bounds: Aabb<3> },
    /// Refused by the `fits` test of [`SpatialFreeSpace::within`].
    #[error(
        "{cells} cells meeting in at least {portals} portals are more than the solve may take"
    )]
    TooLarge { cells: usize, portals: usize },
}

/// Sizes of the decomposition, for reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SpatialStats {
    /// Distinct facet planes of the (grown) object.
    pub planes: usize,
    /// Free leaves of the partition, before merging.
    pub leaves: usize,
    /// Reflex (concave) edges of the obstacle's mesh, N, as
    /// `reflex_edge_count` counts them: of a union of overlapping parts
    /// (a simplification's boxes) the curves where parts meet are not.
    pub reflex_edges: usize,
    /// Free-space components (1 + number of sealed cavities).
    pub components: usize,
    /// Portals added across gaps the partition's rounding left between
    /// cells (a sliver cell is never taken for a sealed cavity).
    pub bridges: usize,
}

/// The decomposed spatial free space.
pub struct SpatialFreeSpace {
    /// The grown object, to tell points in the partition's gaps from
    /// points in the obstacle.
    obstacle: GrownPolyhedron,
    planes: Vec<Plane>,
    cells: Vec<Polytope>,
    cell_features: Vec<Features>,
    /// The faces of each cell not wholly covered by portals: on the object
    /// or the box.
    walls: Vec<Vec<Features>>,
    portal_polygons: Vec<Vec<P3>>,
    portal_features: Vec<Features>,
    /// The edges of each cell as index pairs into its feature vertices.
    cell_edges: Vec<Vec<[u32; 2]>>,
    /// The cells sharing a portal with each cell, each with the plane the
    /// portal lies on (`u32::MAX` for a portal bridging a rounding gap).
    neighbours: Vec<Vec<(u32, u32)>>,
    /// The outward plane (normal, offset) of each face of each cell: the
    /// plane table's, negated for faces on its back (the same bits as
    /// negating its signed distances).
    face_planes: Vec<Vec<(P3, f64, u32)>>,
    table: CellTable<3>,
    stats: SpatialStats,
}

impl SpatialFreeSpace {
    /// Decomposes `bounds` minus the grown object into convex cells.
    ///
    /// Guarantees: cells are closed convex polytopes with disjoint interiors
    /// covering the box minus the object's interior; each portal is a convex
    /// polygon of positive area on the boundary of both its cells, or, where
    /// it bridges a rounding gap, on one of them with probes from it reaching
    /// the other within 1e-5 of the object's size (a pair may have several
    /// portals); cells of the component touching the box are escapable.
    pub fn new(obstacle: &GrownPolyhedron, bounds: Aabb<3>) -> Result<Self, SpatialDecomposeError> {
        Self::within(obstacle, bounds, &|_, _| true)
    }

    /// [`Self::new`], giving up with [`SpatialDecomposeError::TooLarge`]
    /// as soon as the cells are merged when `fits(cells, portals)` is
    /// false. The portals counted then are those between the merged
    /// leaves; the gap bridging that follows only adds portals, so a free
    /// space refused here would have at least as many.
    pub fn within(
        obstacle: &GrownPolyhedron,
        bounds: Aabb<3>,
        fits: &dyn Fn(usize, usize) -> bool,
    ) -> Result<Self, SpatialDecomposeError> {
        Self::within_counted(obstacle, bounds, fits, &Tally::default())
    }

    /// [`Self::within`], counting the partition's leaves in `tally` as
    /// they are found.
    pub fn within_counted(
        obstacle: &GrownPolyhedron,
        bounds: Aabb<3>,
        fits: &dyn Fn(usize, usize) -> bool,
        tally: &Tally,
    ) -> Result<Self, SpatialDecomposeError> {
        let ob = obstacle.bounds();
        if !(0..3).all(|i| bounds.min[i] < ob.min[i] && bounds.max[i] > ob.max[i]) {
            return Err(SpatialDecomposeError::BoxTooSmall { bounds });
        }
        let eps = 1e-10 * bounds.longest_side();
        tally.start(Unit::Leaves, None);
        let partition = autopartition(
            obstacle.facets(),
            &|p| obstacle.contains(p),
            &bounds,
            eps,
            tally,
        );
        let planes = partition.planes;
        let (free, solid): (Vec<_>, Vec<_>) = partition.leaves.into_iter().partition(|l| l.1);
        let free: Vec<Polytope> = free.into_iter().map(|l| l.0).collect();
        let solid: Vec<Polytope> = solid.into_iter().map(|l| l.0).collect();
        let leaves = free.len();
        let mut merged = merge_leaves(free, &planes, eps);
        let (cells, cell_of_leaf) = number_cells(merged.shapes, &mut merged.sets, &bounds, eps);
        let (mut portals, mut portal_polygons) =
            cell_portals(&merged.portals, &cell_of_leaf, &planes, eps);
        if !fits(cells.len(), portals.len()) {
            return Err(SpatialDecomposeError::TooLarge {
                cells: cells.len(),
                portals: portals.len(),
            });
        }
        let on_box: Vec<bool> = cells
            .iter()
            .map(|c| c.faces.iter().any(|f| f.plane >= partition.facet_planes))
            .collect();
        let tolerance = 1e-9 * ob.longest_side();
        let on_obstacle = covered_by(&cells, &solid, &planes, eps);
        let bridges = bridge_gaps(
            obstacle,
            (&cells, &on_obstacle, partition.facet_planes),
            &planes,
            (&mut portals, &mut portal_polygons),
            &bounds,
            tolerance,
        );
        let walls = walls(&cells, &portals, &portal_polygons, &planes, eps);
        let cell_features: Vec<Features> = cells
            .iter()
            .map(|c| Features::of_polytope(c, &planes, eps))
            .collect();
        let weld = gap_width(tolerance);
        let cell_edges = cell_features
            .iter()
            .map(|f| edge_indices(&f.vertices, &f.edges, weld))
            .collect();
        let portal_features = portal_polygons
            .iter()
            .map(|p| Features::of_polygon(p, polygon_normal(p)))
            .collect();
        let face_planes = cells
            .iter()
            .map(|c| {
                c.faces
                    .iter()
                    .map(|f| {
                        let Plane { normal, offset } = planes[f.plane];
                        let k = f.plane as u32;
                        if f.outward {
                            (normal, offset, k)
                        } else {
                            (normal.map(|x| -x), -offset, k)
                        }
                    })
                    .collect()
            })
            .collect();
        let mut neighbours = vec![Vec::new(); cells.len()];
        for (p, polygon) in portals.iter().zip(&portal_polygons) {
            let [a, b] = p.cells;
            let plane = cells[a]
                .faces
                .iter()
                .map(|f| f.plane)
                .find(|&k| polygon.iter().all(|&x| planes[k].signed(x).abs() <= eps))
                .map_or(u32::MAX, |k| k as u32);
            neighbours[a].push((plane, b as u32));
            neighbours[b].push((plane, a as u32));
        }
        let table = CellTable::new(
            cells.iter().map(Polytope::bounds).collect(),
            portals,
            &on_box,
            bounds,
            tolerance,
        );
        let stats = SpatialStats {
            planes: partition.facet_planes,
            leaves,
            reflex_edges: obstacle.reflex_edge_count(),
            components: table.components(),
            bridges,
        };
        Ok(SpatialFreeSpace {
            obstacle: obstacle.clone(),
            planes,
            cells,
            cell_features,
            walls,
            portal_polygons,
            portal_features,
            cell_edges,
            neighbours,
            face_planes,
            table,
            stats,
        })
    }

    /// The cells.
    pub fn cells(&self) -> &[Polytope] {
        &self.cells
    }

    /// The polygon of each portal.
    pub fn portal_polygons(&self) -> &[Vec<P3>] {
        &self.portal_polygons
    }

    /// Sizes of the decomposition.
    pub fn stats(&self) -> SpatialStats {
        self.stats
    }

    /// The plane table the cells' faces refer to.
    pub fn planes(&self) -> &[Plane] {
        &self.planes
    }
}

/// The merged shapes as cells numbered in Z order, and the cell of each
/// leaf.
fn number_cells(
    shapes: Vec<Option<Polytope>>,
    sets: &mut DisjointSets,
    bounds: &Aabb<3>,
    eps: f64,
) -> (Vec<Polytope>, Vec<usize>) {
    let mut cell_of_root = vec![usize::MAX; shapes.len()];
    let (roots, cells): (Vec<usize>, Vec<Polytope>) = shapes
        .into_iter()
        .enumerate()
        .filter_map(|(leaf, s)| s.map(|s| (leaf, s)))
        .unzip();
    let centres: Vec<P3> = cells.iter().map(|c| c.centre(eps)).collect();
    let order = ZOrder::new(&centres, bounds);
    for (k, &root) in roots.iter().enumerate() {
        cell_of_root[root] = order.rank(k);
    }
    let cell_of_leaf = sets.roots().into_iter().map(|r| cell_of_root[r]).collect();
    (order.apply(cells), cell_of_leaf)
}

/// The portals between cells, one per cell pair (ordered by the pair), each
/// the hull of the leaf portals between them.
fn cell_portals(
    leaf_portals: &[LeafPortal],
    cell_of_leaf: &[usize],
    planes: &[Plane],
    eps: f64,
) -> (Vec<Portal>, Vec<Vec<P3>>) {
    let mut pairs: BTreeMap<(usize, usize), (usize, Vec<P3>)> = BTreeMap::new();
    for p in leaf_portals {
        let [a, b] = p.leaves.map(|l| cell_of_leaf[l]);
        if a != b {
            let e = pairs
                .entry((a.min(b), a.max(b)))
                .or_insert((p.plane, Vec::new()));
            e.1.extend(p.polygon.iter().copied());
        }
    }
    let mut portals = Vec::with_capacity(pairs.len());
    let mut polygons = Vec::with_capacity(pairs.len());
    for ((a, b), (plane, pts)) in pairs {
        let polygon = planar_hull(&pts, planes[plane].normal, eps);
        if polygon.len() >= 3 {
            portals.push(Portal { cells: [a, b] });
            polygons.push(polygon);
        }
    }
    (portals, polygons)
}

/// How far, in multiples of the tolerance, a probe walks out of a cell
/// looking for the free cell beyond a gap: 10⁰, 10¹, … 10⁴ (so at most
/// 1e-5 of the object's size).
const PROBE_STEPS: i32 = 5;

/// The widest gap between cells (or between copies of a cell's vertex)
/// the partition's rounding is taken to leave: the probe's last step,
/// 1e-5 of the object's size.
fn gap_width(tolerance: f64) -> f64 {
    tolerance * 10f64.powi(PROBE_STEPS - 1)
}

/// Joins cells that the partition's rounding left apart, so that free-space
/// components (and the paths through them) follow the obstacle, never the
/// size of a cell. Returns the number of portals added.
///
/// Nearly parallel facet planes meet in ill-conditioned lines: a leaf's
/// faces may then miss the faces of the leaves beyond by far more than the
/// partition's tolerance, leaving thin gaps of free space that no cell
/// covers; a sliver cell with no portal on that side would be taken for a
/// sealed cavity, and a missing portal lengthens escapes. So every face of
/// every cell that neither portals nor the solid leaves beyond it
/// (`on_obstacle`, its area covered by them) wholly cover, and that is not
/// on the box, is probed where no portal covers it: the face minus its
/// portals falls into convex pieces (the face itself when it has none;
/// on a face wider than the tolerance, pieces thinner than it are rounding
/// and left out), and from
/// each piece's centroid and from points halfway between it and each
/// corner a probe walks straight out along the
/// face's normal, 1, 10, … 10⁴ times `tolerance`, checking the obstacle at
/// each step and halfway to it. A probe that enters the obstacle shows a
/// wall; one that reaches another cell through free space shows a gap, and
/// the piece becomes a portal to that cell (its sample points within the
/// walk of it; the rest of the piece may lie against other cells or walls
/// the probes missed, as the whole face did before pieces). Where the
/// two cells share a portal already, the parts of the piece that faces of
/// the other cell face within the gap width (`against`) become portals too:
/// a sliver's face may meet a cell partly across a portal and partly
/// across a gap, and the portal alone would make a finger at the gap's end
/// walk to it. A pair of cells may so have several portals. A face may
/// also lie against several cells, only some
/// of them across a gap, and the samples may all fall where it meets the
/// others: so every face of a nearby cell that faces it within the gap
/// width (`facing_region`) is probed as well, from its overlap with the
/// face, and a probe reaching that cell makes the overlap a portal. A
/// sealed cavity keeps its walls, since every probe from it enters the
/// obstacle (walls thinner than the walk's steps aside).
fn bridge_gaps(
    obstacle: &GrownPolyhedron,
    (cells, on_obstacle, facet_planes): (&[Polytope], &[Vec<f64>], usize),
    planes: &[Plane],
    (portals, polygons): (&mut Vec<Portal>, &mut Vec<Vec<P3>>),
    bounds: &Aabb<3>,
    tolerance: f64,
) -> usize {
    let index = BoxIndex::new(cells.iter().map(Polytope::bounds));
    let mut pairs: std::collections::BTreeSet<(usize, usize)> = portals
        .iter()
        .map(|p| (p.cells[0].min(p.cells[1]), p.cells[0].max(p.cells[1])))
        .collect();
    let eps = 1e-10 * bounds.longest_side();
    let gap = gap_width(tolerance);
    let covering = faces_portals(cells, portals, polygons, planes, eps);
    let covered = covered_area(&covering, polygons);
    let mut added = 0;
    for (c, cell) in cells.iter().enumerate() {
        for (f, face) in cell.faces.iter().enumerate() {
            let a = area(&face.points);
            if face.plane >= facet_planes || a - covered[c][f] - on_obstacle[c][f] <= 1e-9 * a {
                continue;
            }
            let n = face.normal(planes);
            let covers = covering[c][f].iter().map(|&p| &polygons[p]);
            // On a face wider than the tolerance, pieces left by the
            // portals thinner than it are the rounding between a portal's
            // edge and the face's; a thin face (a sliver's) keeps all its
            // pieces, and a face with no portal is probed whole.
            let wide = |points: &[P3]| {
                let k = points.len();
                let perimeter: f64 = (0..k)
                    .map(|i| distance(points[i], points[(i + 1) % k]))
                    .sum();
                2.0 * area(points) > tolerance * perimeter
            };
            let keep_all = covering[c][f].is_empty() || !wide(&face.points);
            for piece in uncovered(&face.points, covers, eps)
                .into_iter()
                .filter(|piece| keep_all || wide(piece))
            {
                let mut beyond: Vec<usize> = Vec::new();
                for s in region_samples(&piece) {
                    let from = (c, None);
                    let reached = probe(
                        obstacle, cells, &index, planes, from, s, n, bounds, tolerance,
                    );
                    if let Some(d) = reached.filter(|d| !beyond.contains(d)) {
                        beyond.push(d);
                    }
                }
                for d in beyond {
                    let regions = if pairs.contains(&(c.min(d), c.max(d))) {
                        against(face, &piece, &cells[d], planes, gap, eps)
                    } else {
                        vec![piece.clone()]
                    };
                    for region in regions {
                        pairs.insert((c.min(d), c.max(d)));
                        portals.push(Portal { cells: [c, d] });
                        polygons.push(region);
                        added += 1;
                    }
                }
            }
            let near = Aabb::of_points(face.points.iter().copied())
                .expect("a face has points")
                .expanded(gap);
            for d in index.meeting(&near) {
                if d == c || pairs.contains(&(c.min(d), c.max(d))) {
                    continue;
                }
                for other in &cells[d].faces {
                    let Some(region) = facing_region(face, other, planes, gap, eps) else {
                        continue;
                    };
                    let reached = region_samples(&region).any(|s| {
                        let from = (c, Some(d));
                        probe(
                            obstacle, cells, &index, planes, from, s, n, bounds, tolerance,
                        ) == Some(d)
                    });
                    if reached {
                        pairs.insert((c.min(d), c.max(d)));
                        portals.push(Portal { cells: [c, d] });
                        polygons.push(region);
                        added += 1;
                        break;
                    }
                }
            }
        }
    }
    added
}

/// The part of `face` (of one cell) that `other` (a face of another cell,
/// turned towards it) overlaps within `gap`: `face` clipped to the prism
/// over `other` along its normal and to the slab within `gap` of its plane,
/// if that leaves a polygon of positive area.
fn facing_region(
    face: &Face,
    other: &Face,
    planes: &[Plane],
    gap: f64,
    eps: f64,
) -> Option<Vec<P3>> {
    let (n, m) = (face.normal(planes), other.normal(planes));
    if dot(n, m) >= -(1.0 - 1e-8) || face.plane == other.plane {
        return None;
    }
    facing_part(&face.points, &planes[face.plane], other, planes, gap, eps)
}

/// The parts of `piece` (of `face`) that faces of `cell` turned towards it
/// overlap within `gap`, as [`facing_region`] finds them, with normals
/// opposite within 1e-6 (so the faces of a gap between nearly parallel
/// planes count, and a crossing anywhere in a part is within about `gap`
/// of `cell`) and faces on the piece's own plane included.
fn against(
    face: &Face,
    piece: &[P3],
    cell: &Polytope,
    planes: &[Plane],
    gap: f64,
    eps: f64,
) -> Vec<Vec<P3>> {
    let n = face.normal(planes);
    cell.faces
        .iter()
        .filter(|other| dot(n, other.normal(planes)) < -(1.0 - 1e-6))
        .filter_map(|other| facing_part(piece, &planes[face.plane], other, planes, gap, eps))
        .collect()
}

/// `points` (a polygon on `plane`) clipped to the slab within `gap` of the
/// plane of `other` and to the shadow of `other` along its normal, if that
/// leaves a polygon of positive area.
fn facing_part(
    points: &[P3],
    plane: &Plane,
    other: &Face,
    planes: &[Plane],
    gap: f64,
    eps: f64,
) -> Option<Vec<P3>> {
    let m = other.normal(planes);
    let offset = dot(m, other.points[0]);
    let near = Plane {
        normal: m,
        offset: offset + gap,
    };
    let far = Plane {
        normal: m,
        offset: offset - gap,
    };
    let mut region = clip_polygon(points, &near, -1.0, eps);
    if region.len() >= 3 {
        region = clip_polygon(&region, &far, 1.0, eps);
    }
    if region.len() < 3 {
        return None;
    }
    // `other` along its own normal onto `plane`.
    let shadow: Vec<P3> = other
        .points
        .iter()
        .map(|&q| {
            let t = plane.signed(q) / dot(plane.normal, m);
            std::array::from_fn(|i| q[i] - t * m[i])
        })
        .collect();
    let region = intersect_coplanar(&region, &shadow, m, eps);
    (region.len() >= 3 && area(&region) > eps * eps * 1e3).then_some(region)
}

/// A polygon's centroid, then the points halfway from it to each corner.
fn region_samples(points: &[P3]) -> impl Iterator<Item = P3> + '_ {
    let k = points.len() as f64;
    let centroid: P3 = std::array::from_fn(|i| points.iter().map(|p| p[i]).sum::<f64>() / k);
    std::iter::once(centroid).chain(
        points
            .iter()
            .map(move |p| std::array::from_fn(|i| 0.5 * (p[i] + centroid[i]))),
    )
}

/// Walks from `start` on a face of cell `from` along its outward normal `n`:
/// the first other cell reached through free space, or `None` when the walk
/// enters the obstacle, leaves the box, or reaches no cell. With `want`, a
/// walk that reaches another cell first ends there before the obstacle is
/// tested (so `== Some(want)` answers as without it, sooner).
#[allow(clippy::too_many_arguments)]
fn probe(
    obstacle: &GrownPolyhedron,
    cells: &[Polytope],
    index: &BoxIndex<3>,
    planes: &[Plane],
    (from, want): (usize, Option<usize>),
    start: P3,
    n: P3,
    bounds: &Aabb<3>,
    tolerance: f64,
) -> Option<usize> {
    let mut last = 0.0;
    for step in 0..PROBE_STEPS {
        let h = tolerance * 10f64.powi(step);
        let at = |t: f64| -> P3 { std::array::from_fn(|i| start[i] + t * n[i]) };
        let q = at(h);
        let hit = || {
            index
                .meeting(&Aabb { min: q, max: q })
                .filter(|&d| d != from && cells[d].outside_by(q, planes) <= 0.0)
                .min()
        };
        let early = want.and_then(|_| hit());
        if early.is_some() && early != want {
            return early;
        }
        if !bounds.contains(q) || obstacle.contains(q) || obstacle.contains(at(0.5 * (last + h))) {
            return None;
        }
        last = h;
        let hit = if want.is_some() { early } else { hit() };
        if hit.is_some() {
            return hit;
        }
    }
    None
}

/// The area of each face of each cell covered by portals (`covering`, from
/// [`faces_portals`]).
fn covered_area(covering: &[Vec<Vec<usize>>], portal_polygons: &[Vec<P3>]) -> Vec<Vec<f64>> {
    covering
        .iter()
        .map(|faces| {
            faces
                .iter()
                .map(|on| on.iter().map(|&p| area(&portal_polygons[p])).sum())
                .collect()
        })
        .collect()
}

/// The portals on each face of each cell: those whose polygon lies in the
/// face's plane.
fn faces_portals(
    cells: &[Polytope],
    portals: &[Portal],
    portal_polygons: &[Vec<P3>],
    planes: &[Plane],
    eps: f64,
) -> Vec<Vec<Vec<usize>>> {
    let mut on: Vec<Vec<Vec<usize>>> = cells
        .iter()
        .map(|c| vec![Vec::new(); c.faces.len()])
        .collect();
    for (i, (p, poly)) in portals.iter().zip(portal_polygons).enumerate() {
        let n = polygon_normal(poly);
        for &c in &p.cells {
            if let Some(f) = cells[c].faces.iter().position(|f| {
                dot(f.normal(planes), n).abs() > 1.0 - 1e-9
                    && planes[f.plane].signed(poly[0]).abs() <= eps
            }) {
                on[c][f].push(i);
            }
        }
    }
    on
}

/// The convex pieces of the polygon `face` that none of the convex
/// polygons `covers` (in its plane) overlaps, with positive area: `face`
/// minus each cover in turn, as the parts outside one of its edges and
/// inside the edges before.
fn uncovered<'a>(face: &[P3], covers: impl Iterator<Item = &'a Vec<P3>>, eps: f64) -> Vec<Vec<P3>> {
    let mut pieces = vec![face.to_vec()];
    for q in covers {
        let nq = polygon_normal(q);
        let mut next = Vec::new();
        for piece in pieces {
            let mut inside = piece;
            for i in 0..q.len() {
                let e = sub(q[(i + 1) % q.len()], q[i]);
                let Some(inward) = normalized(cross(nq, e)) else {
                    continue;
                };
                let edge = Plane {
                    normal: inward,
                    offset: dot(inward, q[i]),
                };
                let out = clip_polygon(&inside, &edge, -1.0, eps);
                if out.len() >= 3 && area(&out) > eps * eps * 1e3 {
                    next.push(out);
                }
                inside = clip_polygon(&inside, &edge, 1.0, eps);
                if inside.len() < 3 {
                    break;
                }
            }
        }
        pieces = next;
    }
    pieces
}

/// The walls of each cell: its faces not wholly covered by portals.
fn walls(
    cells: &[Polytope],
    portals: &[Portal],
    portal_polygons: &[Vec<P3>],
    planes: &[Plane],
    eps: f64,
) -> Vec<Vec<Features>> {
    let covered = covered_area(
        &faces_portals(cells, portals, portal_polygons, planes, eps),
        portal_polygons,
    );
    cells
        .iter()
        .zip(&covered)
        .map(|(c, cov)| {
            c.faces
                .iter()
                .zip(cov)
                .filter(|(f, &k)| area(&f.points) - k > 1e-9 * area(&f.points))
                .map(|(f, _)| Features::of_polygon(&f.points, f.normal(planes)))
                .collect()
        })
        .collect()
}

/// A polytope's edges as index pairs into its vertices (each end the
/// nearest vertex), and a chord between every two vertices within `weld` of
/// each other.
///
/// Faces meeting in ill-conditioned lines (nearly parallel facet planes)
/// hold copies of one vertex far more than the partition's tolerance apart,
/// each copy on the edges of its own face only: the face edges alone may
/// then leave the 1-skeleton disconnected, or joined only through a detour
/// far from the vertex. The chords join the copies. Every chord is a
/// segment between two points of the convex cell, so it is a motion inside
/// the cell: it joins nothing that is not joined.
fn edge_indices(vertices: &[P3], edges: &[[P3; 2]], weld: f64) -> Vec<[u32; 2]> {
    let nearest = |p: P3| {
        (0..vertices.len())
            .min_by(|&i, &j| {
                crate::geometry::distance(p, vertices[i])
                    .total_cmp(&crate::geometry::distance(p, vertices[j]))
            })
            .map_or(0, |i| i as u32)
    };
    let mut out: Vec<[u32; 2]> = edges
        .iter()
        .map(|e| [nearest(e[0]), nearest(e[1])])
        .filter(|[a, b]| a != b)
        .map(|[a, b]| [a.min(b), a.max(b)])
        .collect();
    for i in 0..vertices.len() {
        for j in i + 1..vertices.len() {
            if crate::geometry::distance(vertices[i], vertices[j]) <= weld {
                out.push([i as u32, j as u32]);
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The object's interior as convex polytopes, each given by its vertices.
/// For the physics engine's colliders.
pub fn convex_pieces(object: &PolyhedralObject) -> Vec<Vec<P3>> {
    let (pieces, _, eps) = object.convex_pieces();
    pieces.iter().map(|p| p.vertices(eps)).collect()
}

impl FreeSpace<3> for SpatialFreeSpace {
    type Obstacle = GrownPolyhedron;

    fn cell_table(&self) -> &CellTable<3> {
        &self.table
    }

    fn portal_to_cell(&self, portal: usize, cell: usize) -> Closest<3> {
        closest_features(&self.portal_features[portal], &self.cell_features[cell])
    }

    fn portal_rows(&self, portals: std::ops::Range<usize>, out: &mut [f64]) {
        // Cell by cell across the block: a cell's features (its vertices,
        // edges, faces and their bounds, about a kilobyte) are read from
        // memory once for the block rather than once per portal.
        let m = self.cells.len();
        for (k, cell) in self.cell_features.iter().enumerate() {
            for (i, p) in portals.clone().enumerate() {
                out[i * m + k] = closest_features(&self.portal_features[p], cell).distance;
            }
        }
    }

    fn cell_to_cell(&self, a: usize, b: usize) -> Closest<3> {
        closest_features(&self.cell_features[a], &self.cell_features[b])
    }

    fn wall_to_wall(&self, a: usize, b: usize) -> f64 {
        let mut best = f64::INFINITY;
        for p in &self.walls[a] {
            for q in &self.walls[b] {
                best = best.min(closest_features(p, q).distance);
            }
        }
        best
    }

    fn walls_within(&self, a: usize, b: usize, reach: f64) -> bool {
        // Walls whose boxes, or slab, are farther apart than reach by more
        // than the tolerance (far above the rounding of either distance)
        // cannot be within reach; the first pair within it answers.
        let slack = reach + self.table.tolerance();
        self.walls[a].iter().any(|p| {
            self.walls[b].iter().any(|q| {
                p.bounds().distance(q.bounds()) <= slack && features_within(p, q, reach, slack)
            })
        })
    }

    fn outside_by(&self, cell: usize, p: Point<3>) -> f64 {
        self.cells[cell].outside_by(p, &self.planes)
    }

    fn cell_vertices(&self, cell: usize) -> &[Point<3>] {
        &self.cell_features[cell].vertices
    }

    fn cell_edges(&self, cell: usize) -> &[[u32; 2]] {
        &self.cell_edges[cell]
    }

    fn portal_vertices(&self, portal: usize) -> &[Point<3>] {
        &self.portal_polygons[portal]
    }

    /// Walked through the cells by [`RayWalk`], each span clipped by
    /// a cell's face planes and ending on the plane it leaves by; the
    /// neighbours across that plane are tried first. Cells sharing a face
    /// share its plane, so their spans meet at one parameter, bit for bit.
    fn ray_to_box(&self, cell: usize, p: Point<3>, d: Point<3>) -> Option<Point<3>> {
        let to_wall = RayWalk {
            bounds: FreeSpace::<3>::bounds(self),
            obstacle: self.obstacle.bounds(),
            gap: self.table.tolerance(),
            neighbours: &self.neighbours,
        };
        to_wall.walk(cell, p, d, |c, u, to| {
            let mut span = Span::new(to);
            self.face_planes[c]
                .iter()
                .all(|&(n, offset, plane)| span.cut(dot(n, p) - offset, dot(n, u), plane))
                .then_some(span)
        })
    }

    /// As the trait's, but a point of the box outside the obstacle that no
    /// cell holds (in a thin gap the partition's rounding left between
    /// cells, see [`SpatialStats::bridges`]) belongs to the nearest cell.
    fn locate(&self, p: Point<3>) -> Option<usize> {
        self.table.locate(p, |c| self.outside_by(c, p)).or_else(|| {
            (FreeSpace::<3>::bounds(self).contains(p) && !self.obstacle.contains(p))
                .then(|| {
                    (0..self.cells.len())
                        .map(|c| (self.outside_by(c, p), c))
                        .min_by(|x, y| x.0.total_cmp(&y.0))
                        .map(|(_, c)| c)
                })
                .flatten()
        })
    }

    /// As the trait's, with [`Self::locate`]'s nearest cell for a point in
    /// a rounding gap.
    fn cells_at(&self, p: Point<3>) -> Cells {
        let cells = self.table.cells_at(p, |c| self.outside_by(c, p));
        if cells.is_empty() {
            self.locate(p).into_iter().collect()
        } else {
            cells
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::union_find::DisjointSets;

    fn components(n: usize, edges: &[[u32; 2]]) -> usize {
        let mut sets = DisjointSets::new(n);
        for &[a, b] in edges {
            sets.union(a as usize, b as usize);
        }
        (0..n).filter(|&v| sets.find(v) == v).count()
    }

    /// The unit square minus a square in one corner and a triangle on the
    /// opposite side: disjoint convex pieces, none inside a cover, of total
    /// area 1 − 0.25 − 0.125.
    #[test]
    fn uncovered_pieces_are_the_face_minus_its_covers() {
        let face = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let corner = vec![
            [0.0, 0.0, 0.0],
            [0.5, 0.0, 0.0],
            [0.5, 0.5, 0.0],
            [0.0, 0.5, 0.0],
        ];
        // Clockwise about +z: the cover's orientation must not matter.
        let side = vec![[1.0, 0.5, 0.0], [0.5, 1.0, 0.0], [1.0, 1.0, 0.0]];
        let pieces = uncovered(&face, [&corner, &side].into_iter(), 1e-12);
        let total: f64 = pieces.iter().map(|p| area(p)).sum();
        assert!((total - 0.625).abs() < 1e-12, "{total}: {pieces:?}");
        let inside = |q: &[P3], p: P3| {
            let n = polygon_normal(q);
            (0..q.len()).all(|i| {
                let e = sub(q[(i + 1) % q.len()], q[i]);
                dot(cross(n, e), sub(p, q[i])) > 1e-9
            })
        };
        for piece in &pieces {
            let k = piece.len() as f64;
            let c: P3 = std::array::from_fn(|i| piece.iter().map(|p| p[i]).sum::<f64>() / k);
            assert!(!inside(&corner, c) && !inside(&side, c), "{piece:?}");
            assert!(inside(&face, c), "{piece:?}");
        }
        // Pieces are disjoint: their areas add up to the area of their union
        // on a fine grid.
        let n = 200;
        let mut hits = 0;
        for i in 0..n {
            for j in 0..n {
                let p = [
                    (i as f64 + 0.5) / n as f64,
                    (j as f64 + 0.5) / n as f64,
                    0.0,
                ];
                let count = pieces.iter().filter(|q| inside(q, p)).count();
                assert!(count <= 1, "{p:?} in {count} pieces");
                hits += count;
            }
        }
        let grid = hits as f64 / (n * n) as f64;
        assert!((grid - 0.625).abs() < 0.01, "{grid}");
    }

    /// A tetrahedron whose fourth face carries its own copies of three
    /// vertices, 1e-7 off (as faces meeting in ill-conditioned lines do):
    /// its face edges alone make two components, a triangle of copies
    /// apart from the rest. The chords join each copy to its vertex and
    /// nothing else.
    #[test]
    fn chords_join_the_copies_of_a_rounded_vertex() {
        let v = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let copy = |p: P3| -> P3 { [p[0] + 1e-7, p[1] - 1e-7, p[2] + 2e-7] };
        let mut vertices = v.to_vec();
        vertices.extend([copy(v[1]), copy(v[2]), copy(v[3])]);
        let tri = |a: P3, b: P3, c: P3| [[a, b], [b, c], [c, a]];
        let mut edges = Vec::new();
        edges.extend(tri(v[0], v[1], v[2]));
        edges.extend(tri(v[0], v[2], v[3]));
        edges.extend(tri(v[0], v[3], v[1]));
        edges.extend(tri(copy(v[1]), copy(v[3]), copy(v[2])));
        assert_eq!(components(7, &edge_indices(&vertices, &edges, 0.0)), 2);
        let welded = edge_indices(&vertices, &edges, 1e-5);
        assert_eq!(components(7, &welded), 1);
        for k in 1..4 {
            assert!(welded.contains(&[k, k + 3]), "{welded:?}");
        }
        // Six tetrahedron edges, three copy-triangle edges, three chords.
        assert_eq!(welded.len(), 12, "{welded:?}");
    }
}
