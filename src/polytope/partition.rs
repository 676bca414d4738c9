//! The autopartition of a box by the planes of a solid's facets, and the
//! greedy convex merging of its leaves (paper §V.A in 3-D).
//!
//! Splitting only by planes of facets that cross the current region, every
//! leaf lies entirely inside or outside the solid, so the free leaves
//! partition the box minus the solid exactly and the solid leaves the solid.
//! Leaves meet in planar convex portals found by intersecting opposite faces
//! on each plane; neighbours are merged while their union stays convex
//! (tested against each other's face planes). The free space merges its free
//! leaves into cells; the object's convex pieces are its merged solid leaves.

use rayon::prelude::*;

use crate::free_space::BoxIndex;
use crate::geometry::{cross, distance, dot, normalized, sub, Aabb};
use crate::polytope::{
    area, clip_polygon, mean, planar_hull, polygon_normal, Face, Plane, Polytope, P3,
};
use crate::tally::Tally;
use crate::union_find::DisjointSets;

/// Whether a point is inside the solid; shared by the partition's threads.
pub type Solid<'a> = dyn Fn(P3) -> bool + Sync + 'a;

/// An autopartition: its plane table and every leaf.
pub struct Partition {
    /// The facets' distinct planes, then the box's six.
    pub planes: Vec<Plane>,
    /// How many of `planes` are facet planes.
    pub facet_planes: usize,
    /// Every leaf, with whether it is free (outside the solid).
    pub leaves: Vec<(Polytope, bool)>,
}

/// A portal between two leaves: a convex polygon of positive area on
/// `plane` where opposite faces of the two overlap.
pub struct LeafPortal {
    pub leaves: [usize; 2],
    pub plane: usize,
    pub polygon: Vec<P3>,
}

/// Leaves merged into convex shapes.
pub struct Merged {
    /// The merged shape of each set of leaves, at its representative (least)
    /// leaf; `None` at the other leaves.
    pub shapes: Vec<Option<Polytope>>,
    /// The portals between the leaves, largest first.
    pub portals: Vec<LeafPortal>,
    /// Which leaves were merged.
    pub sets: DisjointSets,
}

/// Partitions `bounds` by the planes of `facets` (planar polygons on the
/// solid's boundary); `solid` tells whether a point is inside.
///
/// Guarantees: the leaves are convex polytopes with disjoint interiors,
/// each wholly inside or outside the solid (as `solid` says of its centre),
/// covering the box but for slivers whose faces do not close up and that
/// `solid` finds on both sides (`classify`): within rounding of the
/// surface, neither free nor solid. Points within `eps` of a plane count as
/// on it. Each leaf found (and each sliver left out) adds one to `tally`.
pub fn autopartition(
    facets: Vec<Vec<P3>>,
    solid: &Solid,
    bounds: &Aabb<3>,
    eps: f64,
    tally: &Tally,
) -> Partition {
    let (mut planes, plane_of) = polygon_planes(&facets, eps);
    let facet_planes = planes.len();
    let (root, box_planes) = Polytope::cuboid(bounds, facet_planes);
    planes.extend(box_planes);
    let pieces: Vec<Piece> = facets
        .into_iter()
        .zip(plane_of)
        .map(|(points, plane)| Piece { plane, points })
        .collect();
    let leaves = region((solid, tally), &planes, root, pieces, eps, 0);
    Partition {
        planes,
        facet_planes,
        leaves,
    }
}

/// A convex decomposition of a solid: the solid leaves of its
/// autopartition in `bounds` (which must contain it), merged while convex,
/// over the partition's plane table.
pub fn convex_decomposition(
    facets: Vec<Vec<P3>>,
    solid: &Solid,
    bounds: &Aabb<3>,
    eps: f64,
) -> (Vec<Polytope>, Vec<Plane>) {
    let p = autopartition(facets, solid, bounds, eps, &Tally::default());
    let inside: Vec<Polytope> = p.leaves.into_iter().filter(|l| !l.1).map(|l| l.0).collect();
    let merged = merge_leaves(inside, &p.planes, eps);
    (merged.shapes.into_iter().flatten().collect(), p.planes)
}

/// A piece of a facet still crossing the region being split.
struct Piece {
    plane: usize,
    points: Vec<P3>,
}

/// Distinct planes of a set of planar polygons (coplanar ones share one),
/// and each polygon's plane.
fn polygon_planes(polygons: &[Vec<P3>], eps: f64) -> (Vec<Plane>, Vec<usize>) {
    let mut planes: Vec<Plane> = Vec::new();
    let mut of = Vec::with_capacity(polygons.len());
    for poly in polygons {
        let n = polygon_normal(poly);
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

/// Whether a polygon has points on the positive and on the negative side of
/// a plane, by more than `eps`.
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

/// At most this many distinct planes are scored when choosing a split.
const MAX_CANDIDATES: usize = 256;
/// At least this many distinct planes are scored, however many pieces the
/// region holds.
const MIN_CANDIDATES: usize = 12;
/// The plane × piece side tests a region may spend on choosing its split
/// (fewer candidates where a region holds many pieces).
const SCORING_BUDGET: usize = 1 << 18;
/// Regions needing at least this many side tests to choose their plane
/// score the candidates on several threads.
const PARALLEL_SCORING: usize = 1 << 15;
/// How much a cut piece weighs against one piece of imbalance.
const CUT_WEIGHT: usize = 10;
/// Regions with at least this many pieces split on two threads
/// ([`region`]), down to [`PARALLEL_DEPTH`] splits (the partitions of real
/// meshes are deep and lopsided: a shallower limit leaves one thread most
/// of the work).
const PARALLEL_PIECES: usize = 16;
const PARALLEL_DEPTH: usize = 200;

/// The plane a region holding `pieces` is split by: among the first
/// distinct planes of its pieces (at most [`MAX_CANDIDATES`], fewer where
/// the pieces are many), the one minimising `CUT_WEIGHT` × (pieces cut) +
/// |pieces in front − pieces behind|; ties go to the earlier candidate.
fn choose_plane(pieces: &[Piece], planes: &[Plane], eps: f64) -> usize {
    let wanted = (SCORING_BUDGET / pieces.len().max(1)).clamp(MIN_CANDIDATES, MAX_CANDIDATES);
    let mut seen = vec![false; planes.len()];
    let mut candidates: Vec<usize> = Vec::with_capacity(wanted);
    for p in pieces {
        if !std::mem::replace(&mut seen[p.plane], true) {
            candidates.push(p.plane);
            if candidates.len() == wanted {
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
        CUT_WEIGHT * cut + front.abs_diff(back)
    };
    // The least (score, position): the first of the best, as one thread
    // would find it; scored on several threads where the region is large.
    let scored = |(k, &c): (usize, &usize)| (score(c), k);
    let best = if pieces.len() * candidates.len() >= PARALLEL_SCORING {
        candidates.par_iter().enumerate().map(scored).min()
    } else {
        candidates.iter().enumerate().map(scored).min()
    };
    candidates[best.expect("pieces have planes").1]
}

/// Whether a leaf lies outside the solid (`Some(true)`), inside it
/// (`Some(false)`), or is a sliver on both sides (`None`). A closed leaf is
/// decided at its centre: no facet crosses it, so the solid does not change
/// across it. A leaf whose faces do not close up (a sliver between nearly
/// coincident planes loses faces thinner than `eps`, and its vertices may
/// then span more than the region, across facets that were never split
/// off) is solid if its centre is; it is free only if the points a tenth
/// and half of the way from each vertex to the centre are outside too, and
/// otherwise on both sides.
fn classify(leaf: &Polytope, solid: &Solid, eps: f64) -> Option<bool> {
    let vertices = leaf.vertices(eps);
    let centre = mean(&vertices);
    if solid(centre) {
        return Some(false);
    }
    let outside = is_closed(leaf, vertices.len(), eps)
        || vertices.iter().all(|&v| {
            [0.1, 0.5]
                .iter()
                .all(|&t| !solid(std::array::from_fn(|i| v[i] + t * (centre[i] - v[i]))))
        });
    outside.then_some(true)
}

/// Whether a polytope with `vertices` distinct vertices (within `eps`)
/// has faces that close up: every side of a face is a side of exactly one
/// other face (points within `eps` count as one), and vertices − edges +
/// faces = 2.
fn is_closed(poly: &Polytope, vertices: usize, eps: f64) -> bool {
    let same = |p: P3, q: P3| distance(p, q) <= eps;
    let mut edges: Vec<([P3; 2], usize)> = Vec::new();
    for f in &poly.faces {
        let n = f.points.len();
        for i in 0..n {
            let (a, b) = (f.points[i], f.points[(i + 1) % n]);
            match edges
                .iter_mut()
                .find(|([p, q], _)| same(*p, b) && same(*q, a) || same(*p, a) && same(*q, b))
            {
                Some((_, uses)) => *uses += 1,
                None => edges.push(([a, b], 1)),
            }
        }
    }
    edges.iter().all(|&(_, uses)| uses == 2) && vertices + poly.faces.len() == edges.len() + 2
}

/// The leaves of a region of the binary space partition, but the slivers
/// on both sides of the solid, with whether each is free (outside the
/// solid), in depth-first order (the back of each split before its
/// front). The two sides of a split go to two threads while the region
/// holds many pieces and `depth` (the splits above it) is small, then one
/// thread takes the rest by a stack: the leaves come in the same order
/// either way.
fn region(
    (solid, tally): (&Solid, &Tally),
    planes: &[Plane],
    poly: Polytope,
    pieces: Vec<Piece>,
    eps: f64,
    depth: usize,
) -> Vec<(Polytope, bool)> {
    if pieces.len() < PARALLEL_PIECES || depth >= PARALLEL_DEPTH {
        let mut leaves = Vec::new();
        let mut stack = vec![(poly, pieces)];
        while let Some((poly, pieces)) = stack.pop() {
            match split(solid, planes, poly, pieces, eps) {
                Split::Leaf(leaf) => {
                    tally.add(1);
                    leaves.extend(leaf)
                }
                Split::One(only) => stack.push(only),
                Split::Two { front, back } => {
                    stack.push(front);
                    stack.push(back);
                }
            }
        }
        return leaves;
    }
    match split(solid, planes, poly, pieces, eps) {
        Split::Leaf(leaf) => {
            tally.add(1);
            leaf.into_iter().collect()
        }
        Split::One((poly, pieces)) => region((solid, tally), planes, poly, pieces, eps, depth + 1),
        Split::Two { front, back } => {
            let (mut leaves, more) = rayon::join(
                || region((solid, tally), planes, back.0, back.1, eps, depth + 1),
                || region((solid, tally), planes, front.0, front.1, eps, depth + 1),
            );
            leaves.extend(more);
            leaves
        }
    }
}

/// What one step of the partition makes of a region.
enum Split {
    /// No piece crosses it: a leaf, unless a sliver on both sides.
    Leaf(Option<(Polytope, bool)>),
    /// The chosen plane misses its interior: the region with its pieces.
    One((Polytope, Vec<Piece>)),
    Two {
        front: (Polytope, Vec<Piece>),
        back: (Polytope, Vec<Piece>),
    },
}

/// Splits a region by the plane [`choose_plane`] picks among its pieces,
/// and the pieces with it.
fn split(solid: &Solid, planes: &[Plane], poly: Polytope, pieces: Vec<Piece>, eps: f64) -> Split {
    if pieces.is_empty() {
        return Split::Leaf(classify(&poly, solid, eps).map(|free| (poly, free)));
    }
    let id = choose_plane(&pieces, planes, eps);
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
        (Some(f), Some(b)) => Split::Two {
            front: (f, fp),
            back: (b, bp),
        },
        // The plane misses the region's interior: nothing to split.
        (Some(only), None) | (None, Some(only)) => {
            Split::One((only, fp.into_iter().chain(bp).collect()))
        }
        (None, None) => Split::Leaf(None),
    }
}

/// The intersection of two convex coplanar polygons (`b` counter-clockwise
/// about `normal_b`).
pub fn intersect_coplanar(a: &[P3], b: &[P3], normal_b: P3, eps: f64) -> Vec<P3> {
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

/// Portals between leaves: for each plane, opposite faces of different
/// leaves overlapping with positive area.
fn find_portals(leaves: &[Polytope], planes: &[Plane], eps: f64) -> Vec<LeafPortal> {
    let mut by_plane: Vec<Vec<(usize, usize)>> = vec![Vec::new(); planes.len()];
    for (c, leaf) in leaves.iter().enumerate() {
        for (f, face) in leaf.faces.iter().enumerate() {
            by_plane[face.plane].push((c, f));
        }
    }
    let per_plane: Vec<Vec<LeafPortal>> = by_plane
        .par_iter()
        .enumerate()
        .map(|(plane, faces)| {
            // Faces in the order of their boxes' least x (ties in face
            // order): pairs are taken in that order, earlier face first.
            let mut boxes: Vec<(Aabb<3>, usize, usize)> = faces
                .iter()
                .map(|&(c, f)| (face_box(&leaves[c].faces[f], eps), c, f))
                .collect();
            boxes.sort_by(|x, y| x.0.min[0].total_cmp(&y.0.min[0]));
            let index = BoxIndex::new(boxes.iter().map(|b| widened(&b.0, eps)));
            let mut out = Vec::new();
            let mut meeting = Vec::new();
            for (i, &(bi, ci, fi)) in boxes.iter().enumerate() {
                meeting.clear();
                meeting.extend(index.meeting(&bi).filter(|&j| {
                    let (bj, cj, fj) = boxes[j];
                    j > i
                        && bj.min[0] <= bi.max[0]
                        && bi.distance(&bj) <= 0.0
                        && cj != ci
                        && leaves[ci].faces[fi].outward != leaves[cj].faces[fj].outward
                }));
                meeting.sort_unstable();
                for &j in &meeting {
                    let (_, cj, fj) = boxes[j];
                    let (x, y) = (&leaves[ci].faces[fi], &leaves[cj].faces[fj]);
                    let polygon = intersect_coplanar(&x.points, &y.points, y.normal(planes), eps);
                    if polygon.len() >= 3 && area(&polygon) > eps * eps * 1e3 {
                        out.push(LeafPortal {
                            leaves: [ci, cj],
                            plane,
                            polygon,
                        });
                    }
                }
            }
            out
        })
        .collect();
    per_plane.into_iter().flatten().collect()
}

/// A face's box, grown by `eps`.
fn face_box(face: &Face, eps: f64) -> Aabb<3> {
    Aabb::of_points(face.points.iter().copied())
        .expect("face has points")
        .expanded(eps)
}

/// `b` grown by a thousandth of `eps` (and at least 1e-150): boxes whose
/// gap [`Aabb::distance`] rounds to zero meet it.
fn widened(b: &Aabb<3>, eps: f64) -> Aabb<3> {
    b.expanded((1e-3 * eps).max(1e-150))
}

/// For each face of each of `shapes`, the area of it that faces of
/// `others` cover from the other side (opposite faces on the same plane).
pub fn covered_by(
    shapes: &[Polytope],
    others: &[Polytope],
    planes: &[Plane],
    eps: f64,
) -> Vec<Vec<f64>> {
    let mut by_plane: Vec<Vec<(Aabb<3>, &Face)>> = vec![Vec::new(); planes.len()];
    for o in others {
        for f in &o.faces {
            by_plane[f.plane].push((face_box(f, eps), f));
        }
    }
    let index: Vec<BoxIndex<3>> = by_plane
        .par_iter()
        .map(|faces| BoxIndex::new(faces.iter().map(|(b, _)| widened(b, eps))))
        .collect();
    shapes
        .par_iter()
        .map_init(Vec::new, |meeting, s| {
            s.faces
                .iter()
                .map(|f| {
                    let b = face_box(f, eps);
                    let faces = &by_plane[f.plane];
                    meeting.clear();
                    meeting.extend(index[f.plane].meeting(&b).filter(|&j| {
                        let (ob, g) = faces[j];
                        g.outward != f.outward && ob.distance(&b) <= 0.0
                    }));
                    // Summed in the order of `others`.
                    meeting.sort_unstable();
                    meeting
                        .iter()
                        .map(|&j| {
                            let g = faces[j].1;
                            area(&intersect_coplanar(
                                &f.points,
                                &g.points,
                                g.normal(planes),
                                eps,
                            ))
                        })
                        .sum()
                })
                .collect()
        })
        .collect()
}

/// The union of two convex leaves (or merged shapes) meeting across
/// `plane`, if it is convex.
fn merged(a: &Shape, b: &Shape, plane: usize, planes: &[Plane], eps: f64) -> Option<Shape> {
    let (va, vb) = (&a.vertices, &b.vertices);
    let (a, b, volume) = (&a.poly, &b.poly, a.volume + b.volume);
    let inside = |p: &Polytope, others: &[P3]| {
        p.faces.iter().filter(|f| f.plane != plane).all(|f| {
            let n = f.normal(planes);
            let off = dot(n, f.points[0]);
            others.iter().all(|&q| dot(n, q) - off <= eps)
        })
    };
    if !inside(a, vb) || !inside(b, va) {
        return None;
    }
    let all: Vec<P3> = va.iter().chain(vb).copied().collect();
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
        let n = if out {
            planes[pl].normal
        } else {
            planes[pl].normal.map(|c| -c)
        };
        let on: Vec<P3> = all
            .iter()
            .copied()
            .filter(|&p| planes[pl].signed(p).abs() <= eps)
            .collect();
        let poly = planar_hull(&on, n, eps);
        if poly.len() >= 3 && area(&poly) > eps * eps {
            faces.push(Face {
                plane: pl,
                outward: out,
                points: poly,
            });
        }
    }
    let m = Polytope { faces };
    let (vm, vs) = (m.volume(), volume);
    ((vm - vs).abs() <= 1e-9 * vs.max(eps * eps * eps)).then(|| Shape {
        vertices: m.vertices(eps),
        volume: vm,
        poly: m,
    })
}

/// A leaf or merged shape with its vertices and volume, worked out once
/// for all the merges it is tried in.
struct Shape {
    poly: Polytope,
    vertices: Vec<P3>,
    volume: f64,
}

impl Shape {
    fn new(poly: Polytope, eps: f64) -> Self {
        Shape {
            vertices: poly.vertices(eps),
            volume: poly.volume(),
            poly,
        }
    }
}

/// Greedy merging of leaves across their largest portals while the union
/// stays convex.
pub fn merge_leaves(leaves: Vec<Polytope>, planes: &[Plane], eps: f64) -> Merged {
    let mut portals = find_portals(&leaves, planes, eps);
    portals.sort_by(|x, y| area(&y.polygon).total_cmp(&area(&x.polygon)));
    let mut sets = DisjointSets::new(leaves.len());
    let mut shapes: Vec<Option<Shape>> = leaves
        .into_par_iter()
        .map(|l| Some(Shape::new(l, eps)))
        .collect();
    for p in &portals {
        let [ra, rb] = p.leaves.map(|l| sets.find(l));
        if ra == rb {
            continue;
        }
        let (Some(pa), Some(pb)) = (&shapes[ra], &shapes[rb]) else {
            continue;
        };
        if let Some(m) = merged(pa, pb, p.plane, planes, eps) {
            let (keep, gone) = sets.union(ra, rb).expect("distinct roots");
            shapes[keep] = Some(m);
            shapes[gone] = None;
        }
    }
    Merged {
        shapes: shapes.into_iter().map(|s| s.map(|s| s.poly)).collect(),
        portals,
        sets,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_cube() -> Polytope {
        let b = Aabb {
            min: [0.0; 3],
            max: [1.0; 3],
        };
        Polytope::cuboid(&b, 0).0
    }

    /// 27 boxes, each a little skewed from its grid place, their 162 faces
    /// as facets: the partition split on two threads gives the leaves one
    /// thread gives, in the same order, bit for bit.
    #[test]
    fn the_leaves_are_the_same_on_one_thread_and_on_two() {
        let eps = 1e-10;
        let boxes: Vec<Aabb<3>> = (0..27)
            .map(|i| {
                let g = [i % 3, i / 3 % 3, i / 9].map(|c| 2.0 * c as f64);
                let min = [g[0] + 0.1 * g[1], g[1] + 0.2 * g[2], g[2] + 0.3 * g[0]];
                Aabb {
                    min,
                    max: min.map(|c| c + 1.0),
                }
            })
            .collect();
        let facets: Vec<Vec<P3>> = boxes
            .iter()
            .flat_map(|b| Polytope::cuboid(b, 0).0.faces.into_iter().map(|f| f.points))
            .collect();
        let solid = |p: P3| {
            boxes
                .iter()
                .any(|b| (0..3).all(|i| b.min[i] < p[i] && p[i] < b.max[i]))
        };
        let bounds = Aabb {
            min: [-1.0; 3],
            max: [8.0; 3],
        };
        let tally = Tally::default();
        tally.start(crate::tally::Unit::Leaves, None);
        let two = autopartition(facets.clone(), &solid, &bounds, eps, &tally);
        // Boxes leave no slivers: one count a leaf.
        assert_eq!(tally.read().map(|c| c.done), Some(two.leaves.len()));
        // One thread: the same region from a depth past the limit.
        let (root, _) = Polytope::cuboid(&bounds, two.facet_planes);
        let (_, plane_of) = polygon_planes(&facets, eps);
        let pieces: Vec<Piece> = facets
            .into_iter()
            .zip(plane_of)
            .map(|(points, plane)| Piece { plane, points })
            .collect();
        assert!(pieces.len() >= 10 * PARALLEL_PIECES);
        let one = region(
            (&solid, &Tally::default()),
            &two.planes,
            root,
            pieces,
            eps,
            PARALLEL_DEPTH,
        );
        // Each leaf as numbers: free, then each face's plane, side, number
        // of points and coordinates' bits.
        let bits = |leaves: &[(Polytope, bool)]| -> Vec<Vec<u64>> {
            leaves
                .iter()
                .map(|(l, free)| {
                    let faces = l.faces.iter().flat_map(|f| {
                        let points = f.points.iter().flatten().map(|c| c.to_bits());
                        let head = [f.plane as u64, f.outward as u64, f.points.len() as u64];
                        head.into_iter().chain(points)
                    });
                    std::iter::once(*free as u64).chain(faces).collect()
                })
                .collect()
        };
        assert!(two.leaves.len() > 100, "{}", two.leaves.len());
        assert_eq!(bits(&two.leaves), bits(&one));
        // Each box is one solid leaf.
        let solid_leaves = two.leaves.iter().filter(|l| !l.1).count();
        assert_eq!(solid_leaves, 27);
    }

    #[test]
    fn a_leaf_that_does_not_close_up_is_sampled_between_its_vertices_and_centre() {
        let eps = 1e-10;
        // Solid only near the face x = 1: a closed leaf is decided at its
        // centre, which is free.
        let near_x1 = |p: P3| p[0] > 0.9;
        let never = |_: P3| false;
        let cube = unit_cube();
        assert!(is_closed(&cube, cube.vertices(eps).len(), eps));
        assert_eq!(classify(&cube, &near_x1, eps), Some(true));
        // Without its face x = 1 (as a sliver loses faces thinner than the
        // tolerance) its faces do not close up; the points a tenth of the
        // way in from the vertices at x = 1 are solid, the centre is not:
        // on both sides.
        let mut open = unit_cube();
        open.faces.retain(|f| f.points.iter().any(|p| p[0] < 0.5));
        assert_eq!(open.faces.len(), 5);
        assert!(!is_closed(&open, open.vertices(eps).len(), eps));
        assert_eq!(classify(&open, &near_x1, eps), None);
        assert_eq!(classify(&open, &never, eps), Some(true));
        // A solid centre makes any leaf solid.
        let centre = |p: P3| distance(p, [0.5; 3]) < 0.1;
        assert_eq!(classify(&cube, &centre, eps), Some(false));
        assert_eq!(classify(&open, &centre, eps), Some(false));
        // A face split in two along a diagonal still closes up.
        let mut split = unit_cube();
        let f = split.faces.remove(0);
        let (p, q) = (f.points.clone(), f.points.clone());
        split.faces.push(Face {
            points: vec![p[0], p[1], p[2]],
            ..f.clone()
        });
        split.faces.push(Face {
            points: vec![q[0], q[2], q[3]],
            ..f
        });
        assert!(is_closed(&split, split.vertices(eps).len(), eps));
    }
}
