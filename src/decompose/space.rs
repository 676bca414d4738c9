//! The spatial free space: a binary space partition of the box by the
//! object's facet planes, whose leaves outside the object are merged
//! greedily into convex cells.
//!
//! Every leaf of an autopartition (splitting only by planes of facets that
//! cross the current region) lies entirely inside or outside the object, so
//! the free leaves partition the box minus the object exactly. Leaves meet
//! in planar convex portals found by intersecting opposite faces on each
//! plane. Neighbouring cells are then merged while their union stays convex
//! (tested against each other's face planes), which cuts m, and with it the
//! m² nodes of the graph.

use rstar::{RTree, RTreeObject, AABB};

use crate::decompose::polytope::{
    area, clip_polygon, closest_features, cross, planar_hull, Features, Plane, Polytope, P3,
};
use crate::free_space::{nearest_holder, FreeSpace, Portal};
use crate::geometry::{dot, sub, Aabb, Closest, Point};
use crate::object::space::PolyhedralObject;

/// Why the space could not be decomposed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpatialDecomposeError {
    #[error("the box {bounds:?} does not strictly contain the object")]
    BoxTooSmall { bounds: Aabb<3> },
}

/// Sizes of the decomposition, for reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SpatialStats {
    /// Distinct facet planes of the object.
    pub planes: usize,
    /// Free leaves of the partition, before merging.
    pub leaves: usize,
    /// Reflex (concave) edges of the object, N.
    pub reflex_edges: usize,
    /// Free-space components (1 + number of sealed cavities).
    pub components: usize,
}

struct CellBox {
    cell: usize,
    envelope: AABB<[f64; 3]>,
}

impl RTreeObject for CellBox {
    type Envelope = AABB<[f64; 3]>;
    fn envelope(&self) -> Self::Envelope {
        self.envelope
    }
}

/// The decomposed spatial free space.
pub struct SpatialFreeSpace {
    planes: Vec<Plane>,
    cells: Vec<Polytope>,
    cell_features: Vec<Features>,
    cell_bounds: Vec<Aabb<3>>,
    walls: Vec<Vec<Features>>,
    portals: Vec<Portal>,
    portal_polygons: Vec<Vec<P3>>,
    portal_features: Vec<Features>,
    escapable: Vec<bool>,
    bounds: Aabb<3>,
    index: RTree<CellBox>,
    tolerance: f64,
    stats: SpatialStats,
}

/// A portal between two leaves: (leaf a, leaf b, plane, polygon).
type LeafPortal = (usize, usize, usize, Vec<P3>);

/// Tells whether a point lies in the obstacle's interior.
type Solidity<'a> = Box<dyn Fn(P3) -> bool + 'a>;

/// A piece of an object facet still crossing the region being split.
struct Piece {
    plane: usize,
    points: Vec<P3>,
}

fn normalized(v: P3) -> Option<P3> {
    let l = dot(v, v).sqrt();
    (l > 0.0).then(|| [v[0] / l, v[1] / l, v[2] / l])
}

/// Distinct planes of a set of planar polygons (coplanar ones share one),
/// and each polygon's plane.
fn polygon_planes(polygons: &[Vec<P3>], eps: f64) -> (Vec<Plane>, Vec<usize>) {
    let mut planes: Vec<Plane> = Vec::new();
    let mut of = Vec::with_capacity(polygons.len());
    for poly in polygons {
        let n =
            normalized(crate::decompose::polytope::area_vector(poly)).unwrap_or([0.0, 0.0, 1.0]);
        let plane = Plane {
            normal: n,
            offset: dot(n, poly[0]),
        };
        let same = planes.iter().position(|q| {
            dot(q.normal, n).abs() > 1.0 - 1e-12 && poly.iter().all(|&p| q.signed(p).abs() <= eps)
        });
        of.push(match same {
            Some(i) => i,
            None => {
                planes.push(plane);
                planes.len() - 1
            }
        });
    }
    (planes, of)
}

/// Signed distances of a polygon's points to a plane, snapped to 0 within eps.
fn sides(points: &[P3], plane: &Plane, eps: f64) -> (bool, bool) {
    let mut pos = false;
    let mut neg = false;
    for &p in points {
        let s = plane.signed(p);
        if s > eps {
            pos = true;
        } else if s < -eps {
            neg = true;
        }
    }
    (pos, neg)
}

/// The binary space partition: every leaf of the box, with whether it is
/// free (outside the object).
fn partition(
    solid: &dyn Fn(P3) -> bool,
    planes: &[Plane],
    box_poly: Polytope,
    pieces: Vec<Piece>,
    eps: f64,
) -> Vec<(Polytope, bool)> {
    let mut leaves = Vec::new();
    let mut stack = vec![(box_poly, pieces)];
    while let Some((poly, pieces)) = stack.pop() {
        if pieces.is_empty() {
            let free = !solid(poly.centre(eps));
            leaves.push((poly, free));
            continue;
        }
        // Choose among the first few distinct planes the one cutting the
        // fewest pieces, then the most balanced.
        let mut candidates: Vec<usize> = Vec::new();
        for p in &pieces {
            if !candidates.contains(&p.plane) {
                candidates.push(p.plane);
                if candidates.len() == 12 {
                    break;
                }
            }
        }
        let score = |id: usize| {
            let (mut cut, mut front, mut back) = (0usize, 0usize, 0usize);
            for p in pieces.iter().filter(|p| p.plane != id) {
                match sides(&p.points, &planes[id], eps) {
                    (true, true) => cut += 1,
                    (true, false) => front += 1,
                    (false, true) => back += 1,
                    (false, false) => {}
                }
            }
            (cut, front.abs_diff(back))
        };
        let id = candidates
            .iter()
            .copied()
            .min_by_key(|&c| score(c))
            .expect("pieces have planes");
        let plane = planes[id];
        let (front, back) = poly.split(id, planes, eps);
        let mut fp = Vec::new();
        let mut bp = Vec::new();
        for p in pieces {
            if p.plane == id {
                continue;
            }
            match sides(&p.points, &plane, eps) {
                (true, false) => fp.push(p),
                (false, true) => bp.push(p),
                (true, true) => {
                    let f = clip_polygon(&p.points, &plane, 1.0, eps);
                    let b = clip_polygon(&p.points, &plane, -1.0, eps);
                    if f.len() >= 3 && area(&f) > eps * eps {
                        fp.push(Piece {
                            plane: p.plane,
                            points: f,
                        });
                    }
                    if b.len() >= 3 && area(&b) > eps * eps {
                        bp.push(Piece {
                            plane: p.plane,
                            points: b,
                        });
                    }
                }
                (false, false) => {}
            }
        }
        match (front, back) {
            (Some(f), Some(b)) => {
                stack.push((f, fp));
                stack.push((b, bp));
            }
            // The plane misses the region's interior: nothing to split.
            (Some(only), None) => stack.push((only, fp.into_iter().chain(bp).collect())),
            (None, Some(only)) => stack.push((only, fp.into_iter().chain(bp).collect())),
            (None, None) => {}
        }
    }
    leaves
}

/// The intersection of two convex coplanar polygons (`b` counter-clockwise
/// about `normal_b`).
fn intersect_coplanar(a: &[P3], b: &[P3], normal_b: P3, eps: f64) -> Vec<P3> {
    let mut out = a.to_vec();
    let n = b.len();
    for i in 0..n {
        let e = sub(b[(i + 1) % n], b[i]);
        let Some(inward) = normalized(cross(normal_b, e)) else {
            continue;
        };
        out = clip_polygon(
            &out,
            &Plane {
                normal: inward,
                offset: dot(inward, b[i]),
            },
            1.0,
            eps,
        );
        if out.len() < 3 {
            return Vec::new();
        }
    }
    out
}

/// Faces' outward unit normal.
fn outward_normal(planes: &[Plane], plane: usize, outward: bool) -> P3 {
    let n = planes[plane].normal;
    if outward {
        n
    } else {
        [-n[0], -n[1], -n[2]]
    }
}

/// Portals between cells: for each plane, opposite faces of different cells
/// overlapping with positive area. Returns (cell a, cell b, plane, polygon).
fn find_portals(cells: &[Polytope], planes: &[Plane], eps: f64) -> Vec<LeafPortal> {
    let mut by_plane: Vec<Vec<(usize, usize)>> = vec![Vec::new(); planes.len()];
    for (c, cell) in cells.iter().enumerate() {
        for (f, face) in cell.faces.iter().enumerate() {
            by_plane[face.plane].push((c, f));
        }
    }
    let mut out = Vec::new();
    for (plane, faces) in by_plane.iter().enumerate() {
        let mut boxes: Vec<(Aabb<3>, usize, usize)> = faces
            .iter()
            .map(|&(c, f)| {
                (
                    Aabb::of_points(cells[c].faces[f].points.iter().copied())
                        .expect("face has points")
                        .expanded(eps),
                    c,
                    f,
                )
            })
            .collect();
        boxes.sort_by(|x, y| x.0.min[0].total_cmp(&y.0.min[0]));
        for i in 0..boxes.len() {
            let (bi, ci, fi) = boxes[i];
            for &(bj, cj, fj) in boxes[i + 1..]
                .iter()
                .take_while(|b| b.0.min[0] <= bi.max[0])
            {
                let (x, y) = (&cells[ci].faces[fi], &cells[cj].faces[fj]);
                if x.outward == y.outward || ci == cj || bi.distance(&bj) > 0.0 {
                    continue;
                }
                let poly = intersect_coplanar(
                    &x.points,
                    &y.points,
                    outward_normal(planes, plane, y.outward),
                    eps,
                );
                if poly.len() >= 3 && area(&poly) > eps * eps * 1e3 {
                    out.push((ci, cj, plane, poly));
                }
            }
        }
    }
    out
}

fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

/// The union of two convex cells meeting across `plane`, if it is convex.
fn merged(
    a: &Polytope,
    b: &Polytope,
    plane: usize,
    planes: &[Plane],
    eps: f64,
) -> Option<Polytope> {
    let va = a.vertices(eps);
    let vb = b.vertices(eps);
    let inside = |p: &Polytope, others: &[P3]| {
        p.faces.iter().filter(|f| f.plane != plane).all(|f| {
            let n = outward_normal(planes, f.plane, f.outward);
            let off = dot(n, f.points[0]);
            others.iter().all(|&q| dot(n, q) - off <= eps)
        })
    };
    if !inside(a, &vb) || !inside(b, &va) {
        return None;
    }
    let all: Vec<P3> = va.iter().chain(&vb).copied().collect();
    let mut keys: Vec<(usize, bool)> = a
        .faces
        .iter()
        .chain(&b.faces)
        .filter(|f| f.plane != plane)
        .map(|f| (f.plane, f.outward))
        .collect();
    keys.sort();
    keys.dedup();
    let mut faces = Vec::with_capacity(keys.len());
    for (pl, out) in keys {
        let n = outward_normal(planes, pl, out);
        let on: Vec<P3> = all
            .iter()
            .copied()
            .filter(|&p| planes[pl].signed(p).abs() <= eps)
            .collect();
        let poly = planar_hull(&on, n, eps);
        if poly.len() >= 3 && area(&poly) > eps * eps {
            faces.push(crate::decompose::polytope::Face {
                plane: pl,
                outward: out,
                points: poly,
            });
        }
    }
    let m = Polytope { faces };
    let (vm, vs) = (m.volume(), a.volume() + b.volume());
    ((vm - vs).abs() <= 1e-9 * vs.max(eps * eps * eps)).then_some(m)
}

/// What the fingers' centres must avoid.
#[derive(Clone, Copy)]
pub enum Obstacle<'a> {
    /// The object itself: point fingers.
    Object(&'a PolyhedralObject),
    /// The object grown by a convex polytope standing in for the finger's
    /// ball (its vertices, about the origin): the Minkowski sum.
    Grown(&'a PolyhedralObject, &'a Ball),
}

impl Obstacle<'_> {
    fn object(&self) -> &PolyhedralObject {
        match self {
            Obstacle::Object(o) | Obstacle::Grown(o, _) => o,
        }
    }

    fn bounds(&self) -> Aabb<3> {
        match self {
            Obstacle::Object(o) => o.bounds(),
            Obstacle::Grown(o, ball) => {
                let b = o.bounds();
                let reach = ball
                    .vertices
                    .iter()
                    .map(|v| dot(*v, *v).sqrt())
                    .fold(0.0, f64::max);
                b.expanded(reach)
            }
        }
    }
}

/// A convex polytope about the origin standing in for a ball.
#[derive(Clone, Debug)]
pub struct Ball {
    pub vertices: Vec<P3>,
    /// Outward unit normals of its faces.
    pub normals: Vec<P3>,
    /// Unit directions of its edges.
    pub edge_directions: Vec<P3>,
}

impl Ball {
    /// An icosahedron subdivided `level` times, projected onto the sphere of
    /// `radius` (inscribed), or scaled so that every face is tangent to the
    /// sphere (`circumscribed`, containing it).
    pub fn icosphere(radius: f64, level: u32, circumscribed: bool) -> Self {
        let t = (1.0 + 5f64.sqrt()) / 2.0;
        let mut v: Vec<P3> = [
            [-1.0, t, 0.0],
            [1.0, t, 0.0],
            [-1.0, -t, 0.0],
            [1.0, -t, 0.0],
            [0.0, -1.0, t],
            [0.0, 1.0, t],
            [0.0, -1.0, -t],
            [0.0, 1.0, -t],
            [t, 0.0, -1.0],
            [t, 0.0, 1.0],
            [-t, 0.0, -1.0],
            [-t, 0.0, 1.0],
        ]
        .iter()
        .map(|p| normalized(*p).expect("nonzero"))
        .collect();
        let mut f: Vec<[usize; 3]> = vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        for _ in 0..level {
            let mut mid = std::collections::HashMap::new();
            let mut half = |a: usize, b: usize, v: &mut Vec<P3>| {
                *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    let m = normalized([
                        (v[a][0] + v[b][0]) / 2.0,
                        (v[a][1] + v[b][1]) / 2.0,
                        (v[a][2] + v[b][2]) / 2.0,
                    ])
                    .expect("nonzero");
                    v.push(m);
                    v.len() - 1
                })
            };
            let mut next = Vec::with_capacity(f.len() * 4);
            for [a, b, c] in f {
                let (ab, bc, ca) = (half(a, b, &mut v), half(b, c, &mut v), half(c, a, &mut v));
                next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
            }
            f = next;
        }
        let normals: Vec<P3> = f
            .iter()
            .map(|&[a, b, c]| normalized(cross(sub(v[b], v[a]), sub(v[c], v[a]))).expect("nonzero"))
            .collect();
        let inradius = f
            .iter()
            .zip(&normals)
            .map(|(t, n)| dot(*n, v[t[0]]))
            .fold(f64::INFINITY, f64::min);
        let scale = if circumscribed {
            radius / inradius
        } else {
            radius
        };
        let mut edge_directions: Vec<P3> = Vec::new();
        for &[a, b, c] in &f {
            for (p, q) in [(a, b), (b, c), (c, a)] {
                let d = normalized(sub(v[q], v[p])).expect("nonzero");
                if !edge_directions
                    .iter()
                    .any(|e| dot(*e, d).abs() > 1.0 - 1e-12)
                {
                    edge_directions.push(d);
                }
            }
        }
        Ball {
            vertices: v
                .iter()
                .map(|p| [p[0] * scale, p[1] * scale, p[2] * scale])
                .collect(),
            normals,
            edge_directions,
        }
    }

    /// The largest distance from the sphere of `radius` to the polytope's
    /// surface, relative to `radius`: how far the stand-in can be off.
    pub fn error(&self, radius: f64) -> f64 {
        let far = self
            .vertices
            .iter()
            .map(|v| dot(*v, *v).sqrt())
            .fold(0.0, f64::max);
        let near = self
            .normals
            .iter()
            .map(|n| {
                self.vertices
                    .iter()
                    .map(|v| dot(*n, *v))
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .fold(f64::INFINITY, f64::min);
        ((far - radius).abs()).max((radius - near).abs()) / radius
    }
}

/// Greedy merging of free leaves across their largest portals while the
/// union stays convex. Returns the merged shapes (by representative leaf),
/// the leaf portals, and the union-find parents.
fn merge_leaves(
    leaves: Vec<Polytope>,
    planes: &[Plane],
    eps: f64,
) -> (Vec<Option<Polytope>>, Vec<LeafPortal>, Vec<usize>) {
    let mut leaf_portals = find_portals(&leaves, planes, eps);
    leaf_portals.sort_by(|x, y| area(&y.3).total_cmp(&area(&x.3)));
    let mut parent: Vec<usize> = (0..leaves.len()).collect();
    let mut shape: Vec<Option<Polytope>> = leaves.into_iter().map(Some).collect();
    for (a, b, plane, _) in &leaf_portals {
        let (ra, rb) = (find(&mut parent, *a), find(&mut parent, *b));
        if ra == rb {
            continue;
        }
        let (Some(pa), Some(pb)) = (&shape[ra], &shape[rb]) else {
            continue;
        };
        if let Some(m) = merged(pa, pb, *plane, planes, eps) {
            let (keep, gone) = (ra.min(rb), ra.max(rb));
            parent[gone] = keep;
            shape[keep] = Some(m);
            shape[gone] = None;
        }
    }
    (shape, leaf_portals, parent)
}

/// Convex pieces of the object grown by `ball`: a convex decomposition of
/// the object (the solid leaves of its partition, merged), each piece
/// summed with the ball. Each piece comes with its own plane table.
fn grown_pieces(
    object: &PolyhedralObject,
    ball: &Ball,
    bounds: &Aabb<3>,
    eps: f64,
) -> Vec<(Polytope, Vec<Plane>)> {
    let (pieces, planes) = solid_pieces(object, bounds, eps);
    pieces
        .iter()
        .map(|c| minkowski(c, &planes, ball, eps))
        .collect()
}

/// A convex decomposition of the object: the solid leaves of its partition,
/// merged while convex, over one plane table.
fn solid_pieces(
    object: &PolyhedralObject,
    bounds: &Aabb<3>,
    eps: f64,
) -> (Vec<Polytope>, Vec<Plane>) {
    let polygons = triangle_polygons(object);
    let (mut planes, plane_of) = polygon_planes(&polygons, eps);
    let (box_poly, box_planes) = Polytope::cuboid(bounds, planes.len());
    planes.extend(box_planes);
    let pieces: Vec<Piece> = polygons
        .into_iter()
        .zip(plane_of)
        .map(|(points, plane)| Piece { plane, points })
        .collect();
    let solid: Vec<Polytope> = partition(&|p| object.contains(p), &planes, box_poly, pieces, eps)
        .into_iter()
        .filter(|l| !l.1)
        .map(|l| l.0)
        .collect();
    let (shape, _, _) = merge_leaves(solid, &planes, eps);
    (shape.into_iter().flatten().collect(), planes)
}

/// The object's triangles as polygons.
fn triangle_polygons(object: &PolyhedralObject) -> Vec<Vec<P3>> {
    let v = object.vertices();
    object
        .triangles()
        .iter()
        .map(|t| vec![v[t[0]], v[t[1]], v[t[2]]])
        .collect()
}

/// The object's interior as convex polytopes, each given by its vertices.
/// For the physics engine's colliders.
pub fn convex_pieces(object: &PolyhedralObject) -> Vec<Vec<P3>> {
    let b = object.bounds();
    let bounds = b.expanded(b.longest_side().max(1.0));
    let eps = 1e-10 * bounds.longest_side();
    solid_pieces(object, &bounds, eps)
        .0
        .iter()
        .map(|p| p.vertices(eps))
        .collect()
}

/// The Minkowski sum of a convex polytope and a ball stand-in. Every facet
/// normal of the sum is a facet normal of a summand or the cross product of
/// an edge direction of each, and the sum's face for normal n is the sum of
/// the summands' faces for n; so each face is built directly, as the hull
/// of the sums of the two supporting point sets.
fn minkowski(c: &Polytope, planes: &[Plane], ball: &Ball, eps: f64) -> (Polytope, Vec<Plane>) {
    let verts = c.vertices(eps);
    let mut normals: Vec<P3> = c
        .faces
        .iter()
        .map(|f| outward_normal(planes, f.plane, f.outward))
        .collect();
    normals.extend(&ball.normals);
    let mut dirs: Vec<P3> = Vec::new();
    for [p, q] in c.edges(eps) {
        if let Some(d) = normalized(sub(q, p)) {
            if !dirs.iter().any(|e| dot(*e, d).abs() > 1.0 - 1e-12) {
                dirs.push(d);
            }
        }
    }
    for d in &dirs {
        for e in &ball.edge_directions {
            if let Some(n) = normalized(cross(*d, *e)) {
                normals.extend([n, [-n[0], -n[1], -n[2]]]);
            }
        }
    }
    let mut unique: Vec<P3> = Vec::new();
    for n in normals {
        if !unique.iter().any(|u| dot(*u, n) > 1.0 - 1e-12) {
            unique.push(n);
        }
    }
    // Supporting points: within a tolerance scaled to each set's size.
    let reach = ball
        .vertices
        .iter()
        .map(|v| dot(*v, *v).sqrt())
        .fold(0.0, f64::max);
    let support = |n: P3, pts: &[P3], tol: f64| {
        let h = pts
            .iter()
            .map(|p| dot(n, *p))
            .fold(f64::NEG_INFINITY, f64::max);
        (
            h,
            pts.iter()
                .copied()
                .filter(|p| dot(n, *p) >= h - tol)
                .collect::<Vec<P3>>(),
        )
    };
    let mut faces = Vec::new();
    let mut local = Vec::new();
    for n in unique {
        let (hc, fc) = support(n, &verts, eps);
        let (hb, fb) = support(n, &ball.vertices, 1e-9 * reach);
        let sums: Vec<P3> = fc
            .iter()
            .flat_map(|a| {
                fb.iter()
                    .map(move |b| [a[0] + b[0], a[1] + b[1], a[2] + b[2]])
            })
            .collect();
        let poly = planar_hull(&sums, n, eps);
        if poly.len() >= 3 && area(&poly) > 1e-12 * reach * reach {
            local.push(Plane {
                normal: n,
                offset: hc + hb,
            });
            faces.push(crate::decompose::polytope::Face {
                plane: local.len() - 1,
                outward: true,
                points: poly,
            });
        }
    }
    (Polytope { faces }, local)
}

/// Cell indices sorted along a Z-order curve of their centres.
fn z_order(centres: &[P3], b: &Aabb<3>) -> Vec<usize> {
    let spread = |v: u64| {
        let mut v = v & 0x1f_ffff;
        v = (v | (v << 32)) & 0x1f_0000_0000_ffff;
        v = (v | (v << 16)) & 0x1f_0000_ff00_00ff;
        v = (v | (v << 8)) & 0x100f_00f0_0f00_f00f;
        v = (v | (v << 4)) & 0x10c3_0c30_c30c_30c3;
        (v | (v << 2)) & 0x1249_2492_4924_9249
    };
    let code = |c: &P3| {
        let q = |i: usize| {
            (((c[i] - b.min[i]) / (b.max[i] - b.min[i])).clamp(0.0, 1.0) * 2_097_151.0) as u64
        };
        spread(q(0)) | (spread(q(1)) << 1) | (spread(q(2)) << 2)
    };
    let mut order: Vec<usize> = (0..centres.len()).collect();
    order.sort_by_key(|&i| code(&centres[i]));
    order
}

impl SpatialFreeSpace {
    /// Decomposes `bounds` minus the object into convex cells.
    ///
    /// Guarantees: cells are closed convex polytopes with disjoint interiors
    /// covering the box minus the object's interior; each portal is a convex
    /// polygon of positive area on the boundary of both its cells; cells of
    /// the component touching the box are escapable.
    pub fn new(obstacle: Obstacle<'_>, bounds: Aabb<3>) -> Result<Self, SpatialDecomposeError> {
        let object = obstacle.object();
        let ob = obstacle.bounds();
        if !(0..3).all(|i| bounds.min[i] < ob.min[i] && bounds.max[i] > ob.max[i]) {
            return Err(SpatialDecomposeError::BoxTooSmall { bounds });
        }
        let size = ob.longest_side();
        let eps = 1e-10 * bounds.longest_side();
        let (polygons, solid): (Vec<Vec<P3>>, Solidity<'_>) = match obstacle {
            Obstacle::Object(o) => (triangle_polygons(o), Box::new(|p| o.contains(p))),
            Obstacle::Grown(o, ball) => {
                let pieces = grown_pieces(o, ball, &bounds, eps);
                let polygons = pieces
                    .iter()
                    .flat_map(|(k, _)| k.faces.iter().map(|f| f.points.clone()))
                    .collect();
                (
                    polygons,
                    Box::new(move |p| {
                        pieces
                            .iter()
                            .any(|(k, planes)| k.outside_by(p, planes) < -eps)
                    }),
                )
            }
        };
        let (mut planes, plane_of) = polygon_planes(&polygons, eps);
        let object_planes = planes.len();
        let (box_poly, box_planes) = Polytope::cuboid(&bounds, planes.len());
        planes.extend(box_planes);
        let pieces: Vec<Piece> = polygons
            .into_iter()
            .zip(plane_of)
            .map(|(points, plane)| Piece { plane, points })
            .collect();

        let leaves: Vec<Polytope> = partition(&*solid, &planes, box_poly, pieces, eps)
            .into_iter()
            .filter(|l| l.1)
            .map(|l| l.0)
            .collect();
        let leaf_count = leaves.len();
        let (shape, leaf_portals, mut parent) = merge_leaves(leaves, &planes, eps);
        let roots: Vec<usize> = (0..shape.len()).filter(|&i| shape[i].is_some()).collect();
        let mut shape = shape;
        let centres: Vec<P3> = roots
            .iter()
            .map(|&r| shape[r].as_ref().map(|p| p.centre(eps)).unwrap_or([0.0; 3]))
            .collect();
        let order = z_order(&centres, &bounds);
        let mut cell_of_root = vec![usize::MAX; shape.len()];
        for (new, &o) in order.iter().enumerate() {
            cell_of_root[roots[o]] = new;
        }
        let cells: Vec<Polytope> = order
            .iter()
            .map(|&o| shape[roots[o]].take().expect("root has a shape"))
            .collect();

        // Portals between cells: the union of the leaf portals between them.
        let mut pairs: std::collections::BTreeMap<(usize, usize), (usize, Vec<P3>)> =
            Default::default();
        for (a, b, plane, poly) in leaf_portals {
            let (ca, cb) = (
                cell_of_root[find(&mut parent, a)],
                cell_of_root[find(&mut parent, b)],
            );
            if ca == cb {
                continue;
            }
            let e = pairs
                .entry((ca.min(cb), ca.max(cb)))
                .or_insert((plane, Vec::new()));
            e.1.extend(poly);
        }
        let mut portals = Vec::with_capacity(pairs.len());
        let mut portal_polygons = Vec::with_capacity(pairs.len());
        for ((a, b), (plane, pts)) in pairs {
            let poly = planar_hull(&pts, planes[plane].normal, eps);
            if poly.len() >= 3 {
                portals.push(Portal { cells: [a, b] });
                portal_polygons.push(poly);
            }
        }

        // Escapable: connected through portals to a cell on the box.
        let m = cells.len();
        let mut adj = vec![Vec::new(); m];
        for p in &portals {
            adj[p.cells[0]].push(p.cells[1]);
            adj[p.cells[1]].push(p.cells[0]);
        }
        let mut component = vec![usize::MAX; m];
        let mut components = 0;
        let on_box: Vec<bool> = cells
            .iter()
            .map(|c| c.faces.iter().any(|f| f.plane >= object_planes))
            .collect();
        let mut starts: Vec<usize> = (0..m).filter(|&c| on_box[c]).collect();
        starts.extend((0..m).filter(|&c| !on_box[c]));
        for s in starts {
            if component[s] != usize::MAX {
                continue;
            }
            let mut stack = vec![s];
            component[s] = components;
            while let Some(c) = stack.pop() {
                for &n in &adj[c] {
                    if component[n] == usize::MAX {
                        component[n] = components;
                        stack.push(n);
                    }
                }
            }
            components += 1;
        }
        let escapable: Vec<bool> = component
            .iter()
            .map(|&c| c == 0 && on_box.iter().any(|&b| b))
            .collect();

        // Walls: faces not wholly covered by portals.
        let mut covered: Vec<Vec<f64>> = cells.iter().map(|c| vec![0.0; c.faces.len()]).collect();
        for (p, poly) in portals.iter().zip(&portal_polygons) {
            let a = area(poly);
            for &c in &p.cells {
                let n = poly_normal(poly);
                if let Some(f) = cells[c].faces.iter().position(|f| {
                    (dot(outward_normal(&planes, f.plane, f.outward), n).abs() > 1.0 - 1e-9)
                        && planes[f.plane].signed(poly[0]).abs() <= eps
                }) {
                    covered[c][f] += a;
                }
            }
        }
        let walls: Vec<Vec<Features>> = cells
            .iter()
            .zip(&covered)
            .map(|(c, cov)| {
                c.faces
                    .iter()
                    .zip(cov)
                    .filter(|(f, &k)| area(&f.points) - k > 1e-9 * area(&f.points))
                    .map(|(f, _)| {
                        Features::of_polygon(&f.points, outward_normal(&planes, f.plane, f.outward))
                    })
                    .collect()
            })
            .collect();
        let cell_features: Vec<Features> = cells
            .iter()
            .map(|c| Features::of_polytope(c, &planes, eps))
            .collect();
        let portal_features: Vec<Features> = portal_polygons
            .iter()
            .map(|p| Features::of_polygon(p, poly_normal(p)))
            .collect();
        let cell_bounds: Vec<Aabb<3>> = cells.iter().map(Polytope::bounds).collect();
        let tolerance = 1e-9 * size;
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
        let stats = SpatialStats {
            planes: object_planes,
            leaves: leaf_count,
            reflex_edges: object.reflex_edge_count(),
            components,
        };
        Ok(SpatialFreeSpace {
            planes,
            cells,
            cell_features,
            cell_bounds,
            walls,
            portals,
            portal_polygons,
            portal_features,
            escapable,
            bounds,
            index,
            tolerance,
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

/// Unit normal of a planar polygon (counter-clockwise orientation).
fn poly_normal(poly: &[P3]) -> P3 {
    normalized(crate::decompose::polytope::area_vector(poly)).unwrap_or([0.0, 0.0, 1.0])
}

impl FreeSpace<3> for SpatialFreeSpace {
    fn cell_count(&self) -> usize {
        self.cells.len()
    }

    fn portals(&self) -> &[Portal] {
        &self.portals
    }

    fn is_escapable(&self, cell: usize) -> bool {
        self.escapable[cell]
    }

    fn portal_to_cell(&self, portal: usize, cell: usize) -> Closest<3> {
        closest_features(&self.portal_features[portal], &self.cell_features[cell])
    }

    fn cell_to_cell(&self, a: usize, b: usize) -> Closest<3> {
        closest_features(&self.cell_features[a], &self.cell_features[b])
    }

    fn cell_gap_lower_bound(&self, a: usize, b: usize) -> f64 {
        self.cell_bounds[a].distance(&self.cell_bounds[b])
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

    fn tolerance(&self) -> f64 {
        self.tolerance
    }

    fn bounds(&self) -> Aabb<3> {
        self.bounds
    }

    fn locate(&self, p: Point<3>) -> Option<usize> {
        let candidates = self
            .index
            .locate_in_envelope_intersecting(&AABB::from_point(p))
            .map(|c| c.cell);
        nearest_holder(
            candidates,
            |c| self.cells[c].outside_by(p, &self.planes),
            self.tolerance,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minkowski_of_a_cube_contains_its_inflated_corners() {
        let (cube, planes) = Polytope::cuboid(
            &Aabb {
                min: [0.0; 3],
                max: [1.0; 3],
            },
            0,
        );
        for level in 0..=1 {
            let ball = Ball::icosphere(0.1, level, false);
            let (k, local) = minkowski(&cube, &planes, &ball, 1e-10);
            // Steiner: V + S r + (π) r² × (edge length sum)/4... compare with the
            // polytope sum exactly: every cube vertex plus every ball vertex is inside.
            for c in cube.vertices(1e-10) {
                for b in &ball.vertices {
                    let p = [c[0] + b[0], c[1] + b[1], c[2] + b[2]];
                    assert!(
                        k.outside_by(p, &local) <= 1e-9,
                        "level {level}: {p:?} outside by {}",
                        k.outside_by(p, &local)
                    );
                }
            }
            assert!(k.outside_by([0.5, 0.5, 0.5], &local) < -0.5);
            assert!(k.outside_by([1.05, 0.5, 0.5], &local) < 0.0);
            let v = k.volume();
            assert!(
                v > 1.0 && v < 1.0 + 6.0 * 0.1 + 3.0 * std::f64::consts::PI * 0.01 + 4.2 * 0.001,
                "level {level}: volume {v}"
            );
        }
    }
}
