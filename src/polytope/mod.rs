//! Convex polytopes in 3-D, for the polyhedral object and its free space:
//! clipping by planes, and closest pairs between convex polygons and
//! polytopes (bounded by a slab across a GJK direction, `gjk`).
//! [`partition`] splits a box by a solid's facet planes into convex leaves:
//! the free ones become the cells of [`crate::decompose::space`], the solid
//! ones the object's convex pieces ([`crate::object::space`]).
//!
//! Every face lies on a plane from a shared table (`plane` indexes it), with
//! the face's outward normal either along the plane's normal (`outward =
//! true`) or against it. Points closer than `eps` to a plane count as on it.

use crate::geometry::{
    add_scaled, closest_on_segment, cross, distance, dot, lerp, normalized, sub, Aabb, Closest,
    Point,
};
use gjk::nearest_in_hulls;

mod gjk;
pub mod partition;

pub type P3 = Point<3>;

/// A plane `normal · x = offset`, `normal` of unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub normal: P3,
    pub offset: f64,
}

impl Plane {
    /// Signed distance of `p` (positive on the normal's side).
    pub fn signed(&self, p: P3) -> f64 {
        dot(self.normal, p) - self.offset
    }
}

/// A face: a convex polygon, counter-clockwise seen from outside.
#[derive(Clone, Debug)]
pub struct Face {
    pub plane: usize,
    pub outward: bool,
    pub points: Vec<P3>,
}

impl Face {
    /// The face's outward unit normal.
    pub fn normal(&self, planes: &[Plane]) -> P3 {
        let n = planes[self.plane].normal;
        if self.outward {
            n
        } else {
            [-n[0], -n[1], -n[2]]
        }
    }
}

/// A bounded convex polytope.
#[derive(Clone, Debug)]
pub struct Polytope {
    pub faces: Vec<Face>,
}

/// Sutherland–Hodgman: the part of a convex polygon with `sign · s(p) >= 0`,
/// where `s` is the signed distance to `plane`; points within `eps` of the
/// plane are snapped onto it.
pub fn clip_polygon(points: &[P3], plane: &Plane, sign: f64, eps: f64) -> Vec<P3> {
    let s: Vec<f64> = points
        .iter()
        .map(|&p| {
            let v = sign * plane.signed(p);
            if v.abs() <= eps {
                0.0
            } else {
                v
            }
        })
        .collect();
    let n = points.len();
    let mut out = Vec::with_capacity(n + 2);
    for i in 0..n {
        let (a, b) = (points[i], points[(i + 1) % n]);
        let (sa, sb) = (s[i], s[(i + 1) % n]);
        if sa >= 0.0 {
            out.push(a);
        }
        if (sa > 0.0 && sb < 0.0) || (sa < 0.0 && sb > 0.0) {
            out.push(lerp(a, b, sa / (sa - sb)));
        }
    }
    dedup_ring(&mut out, eps);
    out
}

/// Removes consecutive points closer than `eps` (cyclically).
pub fn dedup_ring(points: &mut Vec<P3>, eps: f64) {
    points.dedup_by(|b, a| distance(*a, *b) <= eps);
    while points.len() > 1 && distance(points[0], points[points.len() - 1]) <= eps {
        points.pop();
    }
}

/// Twice the area vector of a planar polygon (normal times twice the area).
pub fn area_vector(points: &[P3]) -> P3 {
    let mut acc = [0.0; 3];
    let o = points[0];
    for i in 1..points.len().saturating_sub(1) {
        let c = cross(sub(points[i], o), sub(points[i + 1], o));
        for k in 0..3 {
            acc[k] += c[k];
        }
    }
    acc
}

/// Unit normal of a planar polygon (counter-clockwise about it); `+z` for a
/// degenerate one.
pub fn polygon_normal(points: &[P3]) -> P3 {
    normalized(area_vector(points)).unwrap_or([0.0, 0.0, 1.0])
}

/// Area of a planar polygon.
pub fn area(points: &[P3]) -> f64 {
    if points.len() < 3 {
        return 0.0;
    }
    let a = area_vector(points);
    dot(a, a).sqrt() / 2.0
}

/// Orders coplanar points (on a plane of normal `normal`) counter-clockwise
/// about `normal` as their convex hull, dropping points within `eps` of a
/// hull edge or of another point.
pub fn planar_hull(points: &[P3], normal: P3, eps: f64) -> Vec<P3> {
    // A basis of the plane.
    let helper = if normal[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let u = {
        let c = cross(normal, helper);
        let l = dot(c, c).sqrt();
        [c[0] / l, c[1] / l, c[2] / l]
    };
    let v = cross(normal, u);
    let mut pts: Vec<([f64; 2], P3)> = points
        .iter()
        .map(|&p| ([dot(p, u), dot(p, v)], p))
        .collect();
    pts.sort_by(|a, b| a.0[0].total_cmp(&b.0[0]).then(a.0[1].total_cmp(&b.0[1])));
    let turn = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<([f64; 2], P3)> = Vec::with_capacity(pts.len() + 1);
    for pass in 0..2 {
        let start = hull.len();
        let seq: Vec<([f64; 2], P3)> = if pass == 0 {
            pts.clone()
        } else {
            pts.iter().rev().copied().collect()
        };
        for p in seq {
            while hull.len() >= start + 2 {
                let (o, a) = (hull[hull.len() - 2].0, hull[hull.len() - 1].0);
                let l = ((a[0] - o[0]).powi(2) + (a[1] - o[1]).powi(2))
                    .sqrt()
                    .max(f64::MIN_POSITIVE);
                // Keep only clear left turns (distance of p from line o-a > eps).
                if turn(o, a, p.0) / l <= eps {
                    hull.pop();
                } else {
                    break;
                }
            }
            hull.push(p);
        }
        hull.pop();
    }
    let mut out: Vec<P3> = hull.into_iter().map(|h| h.1).collect();
    dedup_ring(&mut out, eps);
    out
}

impl Polytope {
    /// The box as a polytope; its faces use planes `first_plane..first_plane + 6`
    /// in the order -x, +x, -y, +y, -z, +z, each with outward normal along
    /// the plane's normal.
    pub fn cuboid(b: &Aabb<3>, first_plane: usize) -> (Self, [Plane; 6]) {
        let (lo, hi) = (b.min, b.max);
        let planes = [
            Plane {
                normal: [-1.0, 0.0, 0.0],
                offset: -lo[0],
            },
            Plane {
                normal: [1.0, 0.0, 0.0],
                offset: hi[0],
            },
            Plane {
                normal: [0.0, -1.0, 0.0],
                offset: -lo[1],
            },
            Plane {
                normal: [0.0, 1.0, 0.0],
                offset: hi[1],
            },
            Plane {
                normal: [0.0, 0.0, -1.0],
                offset: -lo[2],
            },
            Plane {
                normal: [0.0, 0.0, 1.0],
                offset: hi[2],
            },
        ];
        let c = |x: usize, y: usize, z: usize| {
            [[lo[0], hi[0]][x], [lo[1], hi[1]][y], [lo[2], hi[2]][z]]
        };
        let quads = [
            [c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)],
            [c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)],
            [c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)],
            [c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)],
            [c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)],
            [c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)],
        ];
        let faces = quads
            .iter()
            .enumerate()
            .map(|(k, q)| Face {
                plane: first_plane + k,
                outward: true,
                points: q.to_vec(),
            })
            .collect();
        (Polytope { faces }, planes)
    }

    /// Distinct vertices.
    pub fn vertices(&self, eps: f64) -> Vec<P3> {
        let mut v: Vec<P3> = Vec::new();
        for f in &self.faces {
            for &p in &f.points {
                if !v.iter().any(|&q| distance(p, q) <= eps) {
                    v.push(p);
                }
            }
        }
        v
    }

    /// Distinct edges, each once.
    pub fn edges(&self, eps: f64) -> Vec<[P3; 2]> {
        let mut e: Vec<[P3; 2]> = Vec::new();
        for f in &self.faces {
            let n = f.points.len();
            for i in 0..n {
                let (a, b) = (f.points[i], f.points[(i + 1) % n]);
                if !e.iter().any(|[p, q]| {
                    distance(*p, b) <= eps && distance(*q, a) <= eps
                        || distance(*p, a) <= eps && distance(*q, b) <= eps
                }) {
                    e.push([a, b]);
                }
            }
        }
        e
    }

    /// The mean of the vertices: a point of the interior.
    pub fn centre(&self, eps: f64) -> P3 {
        mean(&self.vertices(eps))
    }

    /// Volume (divergence theorem over the faces).
    pub fn volume(&self) -> f64 {
        let mut v = 0.0;
        for f in &self.faces {
            let a = area_vector(&f.points);
            v += dot(a, f.points[0]);
        }
        v / 6.0
    }

    /// Bounding box.
    pub fn bounds(&self) -> Aabb<3> {
        Aabb::of_points(self.faces.iter().flat_map(|f| f.points.iter().copied()))
            .expect("polytope has faces")
    }

    /// Splits by `planes[id]`: the parts on its positive and negative sides,
    /// `None` where a side has no volume. The new faces lie on plane `id`.
    ///
    /// Each face is clipped by the plane; the cap on the plane is a large
    /// square on it clipped by every face's half-space, so it is the exact
    /// cross-section of the face planes whatever the rounding of the faces'
    /// vertices.
    pub fn split(
        &self,
        id: usize,
        planes: &[Plane],
        eps: f64,
    ) -> (Option<Polytope>, Option<Polytope>) {
        let plane = planes[id];
        let s: Vec<f64> = self
            .faces
            .iter()
            .flat_map(|f| f.points.iter().map(|&p| plane.signed(p)))
            .collect();
        if s.iter().all(|&v| v <= eps) {
            return (None, Some(self.clone()));
        }
        if s.iter().all(|&v| v >= -eps) {
            return (Some(self.clone()), None);
        }
        // The cross-section, counter-clockwise about the plane's normal.
        let n = plane.normal;
        let b = self.bounds();
        let centre: P3 = std::array::from_fn(|i| (b.min[i] + b.max[i]) / 2.0);
        let on = add_scaled(centre, -plane.signed(centre), n);
        let helper = if n[0].abs() < 0.6 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let u = {
            let c = cross(n, helper);
            let l = dot(c, c).sqrt();
            [c[0] / l, c[1] / l, c[2] / l]
        };
        let v = cross(n, u);
        // A square past the polytope's box on every side, sized to the
        // polytope alone: an absolute term would round the section's
        // points at its own scale, not the polytope's.
        let r = match b.longest_side() {
            s if s > 0.0 => 4.0 * s,
            _ => 1.0,
        };
        let mut section: Vec<P3> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|&(x, y)| std::array::from_fn(|i| on[i] + r * (x * u[i] + y * v[i])))
            .collect();
        for f in &self.faces {
            let fp = planes[f.plane];
            let sign = if f.outward { -1.0 } else { 1.0 };
            section = clip_polygon(&section, &fp, sign, eps);
            if section.len() < 3 {
                break;
            }
        }
        let side = |sign: f64| {
            let mut faces = Vec::new();
            for f in &self.faces {
                let c = clip_polygon(&f.points, &plane, sign, eps);
                if c.len() >= 3 && area(&c) > eps * eps {
                    faces.push(Face {
                        plane: f.plane,
                        outward: f.outward,
                        points: c,
                    });
                }
            }
            // The cap faces away from this side.
            if section.len() >= 3 && area(&section) > eps * eps {
                let points = if sign > 0.0 {
                    section.iter().rev().copied().collect()
                } else {
                    section.clone()
                };
                faces.push(Face {
                    plane: id,
                    outward: sign < 0.0,
                    points,
                });
            }
            let p = Polytope { faces };
            (p.faces.len() >= 4 && p.volume() > eps * eps * eps).then_some(p)
        };
        (side(1.0), side(-1.0))
    }

    /// How far `p` lies outside the polytope, given its planes: the largest
    /// signed distance to a face plane (outward positive), so at most 0
    /// exactly when `p` is in the closed polytope.
    pub fn outside_by(&self, p: P3, planes: &[Plane]) -> f64 {
        self.faces
            .iter()
            .map(|f| {
                let s = planes[f.plane].signed(p);
                if f.outward {
                    s
                } else {
                    -s
                }
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Closest point of a convex planar polygon (counter-clockwise about
/// `normal`) to `p`.
pub fn closest_on_polygon(p: P3, poly: &[P3], normal: P3) -> P3 {
    let n = poly.len();
    if n == 1 {
        return poly[0];
    }
    if n == 2 {
        return closest_on_segment(p, poly[0], poly[1]);
    }
    let inside = (0..n).all(|i| {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        dot(cross(sub(b, a), sub(p, a)), normal) >= 0.0
    });
    if inside {
        let h = dot(sub(p, poly[0]), normal);
        return add_scaled(p, -h, normal);
    }
    let mut best = poly[0];
    let mut bd = f64::INFINITY;
    for i in 0..n {
        let c = closest_on_segment(p, poly[i], poly[(i + 1) % n]);
        let d = distance(p, c);
        if d < bd {
            bd = d;
            best = c;
        }
    }
    best
}

/// The projection of `p` onto the plane of a convex polygon
/// (counter-clockwise about `normal`) when it falls in the polygon, as
/// [`closest_on_polygon`] gives it then (a polygon of one or two points:
/// its closest point to `p`, always).
fn projection_inside(p: P3, poly: &[P3], normal: P3) -> Option<P3> {
    let n = poly.len();
    if n <= 2 {
        return Some(closest_on_polygon(p, poly, normal));
    }
    (0..n)
        .all(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            dot(cross(sub(b, a), sub(p, a)), normal) >= 0.0
        })
        .then(|| add_scaled(p, -dot(sub(p, poly[0]), normal), normal))
}

/// Closest pair of two segments in 3-D.
pub fn segment_segment(a0: P3, a1: P3, b0: P3, b1: P3) -> Closest<3> {
    let d1 = sub(a1, a0);
    let d2 = sub(b1, b0);
    let r = sub(a0, b0);
    let (a, e, f) = (dot(d1, d1), dot(d2, d2), dot(d2, r));
    let (s, t);
    if a <= f64::MIN_POSITIVE && e <= f64::MIN_POSITIVE {
        return Closest::between(a0, b0);
    }
    if a <= f64::MIN_POSITIVE {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = dot(d1, r);
        if e <= f64::MIN_POSITIVE {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = dot(d1, d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    Closest::between(lerp(a0, a1, s), lerp(b0, b1, t))
}

/// Features of a convex polygon or polytope for distance queries.
#[derive(Clone, Debug)]
pub struct Features {
    pub vertices: Vec<P3>,
    pub edges: Vec<[P3; 2]>,
    /// Faces with their outward unit normals.
    pub faces: Vec<(Vec<P3>, P3)>,
    /// `normal · point` of each face.
    offsets: Vec<f64>,
    /// Bounding box of each edge.
    edge_bounds: Vec<Aabb<3>>,
    /// Bounding box of each face.
    face_bounds: Vec<Aabb<3>>,
    /// Bounding box of every point of the features (empty for none).
    bounds: Aabb<3>,
    /// How far the features' points lie beyond their own face planes, at
    /// most (0 when every point is within them): every point of the
    /// features lies in the face planes' half-spaces moved out by it.
    slack: f64,
    /// How far a face's own points lie off its plane, at most.
    flatness: f64,
    /// Every distinct point of the features; the vertices, the edges' ends
    /// and the faces' points as indices into it.
    points: Vec<P3>,
    vertex_ids: Vec<u32>,
    edge_ids: Vec<[u32; 2]>,
    face_ids: Vec<Vec<u32>>,
}

impl Features {
    /// The bounding box of every point of the features (empty for none).
    pub fn bounds(&self) -> &Aabb<3> {
        &self.bounds
    }

    fn new(vertices: Vec<P3>, edges: Vec<[P3; 2]>, faces: Vec<(Vec<P3>, P3)>) -> Self {
        let offsets: Vec<f64> = faces.iter().map(|(poly, n)| dot(*n, poly[0])).collect();
        let edge_bounds = edges
            .iter()
            .map(|e| Aabb::of_points(e.iter().copied()).expect("edge has points"))
            .collect();
        let empty = Aabb {
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
        };
        let face_bounds = faces
            .iter()
            .map(|(poly, _)| Aabb::of_points(poly.iter().copied()).unwrap_or(empty))
            .collect();
        let flatness = faces
            .iter()
            .zip(&offsets)
            .flat_map(|((poly, n), off)| poly.iter().map(move |p| (dot(*n, *p) - off).abs()))
            .fold(0.0, f64::max);
        let mut points: Vec<P3> = (vertices.iter())
            .chain(edges.iter().flatten())
            .chain(faces.iter().flat_map(|(poly, _)| poly))
            .copied()
            .collect();
        let bits = |p: &P3| p.map(f64::to_bits);
        points.sort_unstable_by_key(bits);
        points.dedup_by_key(|p| bits(p));
        let id = |p: &P3| {
            points
                .binary_search_by_key(&bits(p), bits)
                .expect("every point is listed") as u32
        };
        let bounds = Aabb::of_points(points.iter().copied()).unwrap_or(empty);
        let vertex_ids = vertices.iter().map(id).collect();
        let edge_ids = edges.iter().map(|e| e.each_ref().map(id)).collect();
        let face_ids = faces
            .iter()
            .map(|(poly, _)| poly.iter().map(id).collect())
            .collect();
        let mut f = Features {
            vertices,
            edges,
            faces,
            offsets,
            edge_bounds,
            face_bounds,
            bounds,
            slack: 0.0,
            flatness,
            points,
            vertex_ids,
            edge_ids,
            face_ids,
        };
        f.slack = (f.points.iter())
            .map(|&p| f.beyond_planes(p))
            .fold(0.0, f64::max);
        f
    }

    /// The largest signed distance of `p` beyond a face plane (−∞ with no
    /// faces).
    fn beyond_planes(&self, p: P3) -> f64 {
        self.faces
            .iter()
            .zip(&self.offsets)
            .map(|((_, n), &off)| dot(*n, p) - off)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// A lower bound on the distance from `p` to every point of the
    /// features: how far it lies beyond a face plane, less the slack.
    fn gap_to(&self, p: P3) -> f64 {
        self.beyond_planes(p) - self.slack
    }

    /// A lower bound on the distance from the segment `p`–`q` to every
    /// point of the features: how far it lies wholly beyond a face plane,
    /// less the slack.
    fn gap_to_segment(&self, p: P3, q: P3) -> f64 {
        self.faces
            .iter()
            .zip(&self.offsets)
            .map(|((_, n), &off)| (dot(*n, p) - off).min(dot(*n, q) - off))
            .fold(f64::NEG_INFINITY, f64::max)
            - self.slack
    }

    /// Features of a polytope.
    pub fn of_polytope(p: &Polytope, planes: &[Plane], eps: f64) -> Self {
        let faces = p
            .faces
            .iter()
            .map(|f| {
                let n = planes[f.plane].normal;
                (
                    f.points.clone(),
                    if f.outward { n } else { [-n[0], -n[1], -n[2]] },
                )
            })
            .collect();
        Features::new(p.vertices(eps), p.edges(eps), faces)
    }

    /// Features of a convex planar polygon with unit normal `normal`
    /// (counter-clockwise about it). Both sides of a polygon face outward.
    pub fn of_polygon(points: &[P3], normal: P3) -> Self {
        let n = points.len();
        let back = [-normal[0], -normal[1], -normal[2]];
        let rev: Vec<P3> = points.iter().rev().copied().collect();
        Features::new(
            points.to_vec(),
            (0..n).map(|i| [points[i], points[(i + 1) % n]]).collect(),
            vec![(points.to_vec(), normal), (rev, back)],
        )
    }
}

/// Distance from `p` to the box `b`: a lower bound on its distance to any
/// point of the box (∞ for an empty box).
fn box_gap(b: &Aabb<3>, p: P3) -> f64 {
    let gap: P3 = std::array::from_fn(|i| (b.min[i] - p[i]).max(p[i] - b.max[i]).max(0.0));
    dot(gap, gap).sqrt()
}

/// The closest pair of vertices, first of `a`, second of `b` (the first
/// of ties in `a`'s, then `b`'s order).
fn closest_vertices(a: &[P3], b: &[P3]) -> Closest<3> {
    let (mut at, mut least) = ((0, 0), f64::INFINITY);
    for (i, &v) in a.iter().enumerate() {
        for (j, &w) in b.iter().enumerate() {
            let d = sub(v, w);
            let d2 = dot(d, d);
            if d2 < least {
                least = d2;
                at = (i, j);
            }
        }
    }
    if least == 0.0 || (1e-290..1e290).contains(&least) {
        return Closest::between(a[at.0], b[at.1]);
    }
    // Squares out of range: compare the (scaled) distances themselves.
    let mut best = Closest::between(a[0], b[0]);
    for &v in a {
        for &w in b {
            best = best.min(Closest::between(v, w));
        }
    }
    best
}

/// How far behind a face's plane, relative to the largest coordinate of
/// either set, a vertex still counts as facing the face: far above the
/// rounding of a point computed on the plane.
const ROUNDING: f64 = 1e-14;

/// How much a slab bound must exceed the best distance so far, relative to
/// the largest coordinate (besides the faces' flatness), for the pair it
/// bounds to be left out: far above the rounding of either.
const SLAB_MARGIN: f64 = 1e-12;

/// Heights of a feature set's points along a direction, above the lowest
/// of them, and the least height of each edge and face.
#[derive(Default)]
struct Heights {
    points: Vec<f64>,
    edges: Vec<f64>,
    faces: Vec<f64>,
}

impl Heights {
    /// Fills the heights of `f` along `dir`; returns the lowest point's
    /// `dir · p`.
    fn fill(&mut self, f: &Features, dir: P3) -> f64 {
        self.points.clear();
        self.points.extend(f.points.iter().map(|&p| dot(dir, p)));
        let low = self.points.iter().copied().fold(f64::INFINITY, f64::min);
        for h in &mut self.points {
            *h -= low;
        }
        let h = &self.points;
        self.edges.clear();
        self.edges.extend(
            f.edge_ids
                .iter()
                .map(|&[i, j]| h[i as usize].min(h[j as usize])),
        );
        self.faces.clear();
        self.faces.extend(f.face_ids.iter().map(|ids| {
            ids.iter()
                .map(|&i| h[i as usize])
                .fold(f64::INFINITY, f64::min)
        }));
        low
    }
}

/// Lower bounds on the distance of a feature of one set to a feature of
/// the other, from a slab between them: along a unit direction `u`, every
/// point x of the first and y of the second have `u · (x − y)` at least
/// `gap` plus x's height above the first set's lowest point plus y's depth
/// below the second set's highest.
struct Slab {
    first: Heights,
    second: Heights,
    gap: f64,
    /// Buffers: the edges of each set that may come near the other.
    near: [Vec<u32>; 2],
}

thread_local! {
    /// Each thread's buffers for [`closest_features`].
    static SLAB: std::cell::RefCell<Slab> = std::cell::RefCell::new(Slab {
        first: Heights::default(),
        second: Heights::default(),
        gap: 0.0,
        near: [Vec::new(), Vec::new()],
    });
}

impl Slab {
    /// The slab of `a` and `b` across unit direction `u` (from `b`
    /// towards `a`).
    fn fill(&mut self, a: &Features, b: &Features, u: P3) {
        let low = self.first.fill(a, u);
        let high = -self.second.fill(b, [-u[0], -u[1], -u[2]]);
        self.gap = low - high;
    }
}

/// The largest coordinate of two feature sets, in magnitude.
fn scale(a: &Features, b: &Features) -> f64 {
    [a.bounds.min, a.bounds.max, b.bounds.min, b.bounds.max]
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| m.max(x.abs()))
}

/// How far the GJK pair's distance may exceed its support planes' gap,
/// relative to the largest coordinate of either set, for it to be taken as
/// the closest pair's: ten times the rounding (`ROUNDING`), and far below
/// the free space's tie tolerance (10⁻⁹ of the object's size).
const CERTIFIED: f64 = 1e-13;

/// Closest pair of two convex sets with disjoint interiors, from their
/// features: its distance exceeds the least one by at most `CERTIFIED`
/// times the largest coordinate (besides the rounding of the features' own
/// points).
///
/// First the GJK iteration over every point of the features (a vertex
/// as each face holds it, which may differ from the vertex list by the
/// partition's snapping), from the nearest vertex pair: its pair is an
/// upper bound, and the gap between the support planes of those points
/// across its direction a lower bound; when the two are within
/// `CERTIFIED` times the largest coordinate, that pair is the answer.
/// Otherwise (GJK stopped short, about 1% of a real mesh's pairs) the
/// answer is `in_slab`'s, the minimum over every candidate feature
/// pair.
pub fn closest_features(a: &Features, b: &Features) -> Closest<3> {
    let nearest = closest_vertices(&a.vertices, &b.vertices);
    match certified(a, b, nearest) {
        Ok(pair) => pair,
        Err(direction) => in_slab(a, b, nearest, direction),
    }
}

/// The GJK pair of [`closest_features`] from the nearest vertex pair
/// `nearest` when its support planes certify it (or the sets touch),
/// else the direction of the slab for the feature pairs.
fn certified(a: &Features, b: &Features, nearest: Closest<3>) -> Result<Closest<3>, P3> {
    if nearest.distance == 0.0 {
        return Ok(nearest);
    }
    let hulls = nearest_in_hulls(&a.points, &b.points, (nearest.on_first, nearest.on_second));
    if hulls.distance == 0.0 {
        return Ok(hulls);
    }
    let unit = |c: &Closest<3>| {
        let d = sub(c.on_first, c.on_second);
        (c.distance > 0.0 && c.distance.is_finite()).then(|| d.map(|x| x / c.distance))
    };
    match unit(&hulls) {
        Some(u) if hulls.distance - support_gap(a, b, u) <= CERTIFIED * scale(a, b) => Ok(hulls),
        Some(u) => Err(u),
        None => Err(unit(&nearest).unwrap_or([1.0, 0.0, 0.0])),
    }
}

/// The gap along unit `u` between the lowest point of `a`'s features and
/// the highest of `b`'s: a lower bound on the distance of any point of one
/// to any point of the other.
fn support_gap(a: &Features, b: &Features, u: P3) -> f64 {
    let low = a
        .points
        .iter()
        .map(|&p| dot(u, p))
        .fold(f64::INFINITY, f64::min);
    let high = (b.points.iter().map(|&p| dot(u, p))).fold(f64::NEG_INFINITY, f64::max);
    low - high
}

/// Exact closest pair of two convex sets with disjoint interiors, from
/// their features and their nearest vertex pair `nearest` (apart): the nearest of vertex pairs, vertex–face pairs both ways
/// where the vertex projects into the face, and edge–edge pairs (which hold
/// every vertex–edge pair, a vertex being an end of its edges). A closest
/// pair of convex polytopes is one of these: a vertex whose nearest point
/// of a face lies on the face's boundary is nearest to one of its edges.
///
/// Pairs are skipped only on a valid lower bound, against the best pair so
/// far: first a slab across `direction` (any unit vector; the tightest is
/// the one GJK gives), which leaves out at a few operations each the
/// features far from the other set, then a vertex or an edge farther from
/// the other set's box, or wholly beyond one of its face planes by more
/// (less the slack by which its own points stick out of those planes); a
/// face facing away from the vertex by more than the rounding (`ROUNDING`
/// of the largest coordinate) and the faces' own flatness (a vertex on a
/// face touches it, wherever rounding puts it), or farther by its plane
/// (less that slack) or its box; an edge pair whose boxes are farther
/// apart. A slab leaves out only pairs farther than the best so far by
/// `SLAB_MARGIN` of the largest coordinate plus both sets' flatness, so
/// the answer is the one the other bounds alone give, bit for bit. The
/// distance is that of the unpruned minimum over every candidate pair; the
/// points are a pair at that distance.
fn in_slab(a: &Features, b: &Features, nearest: Closest<3>, direction: P3) -> Closest<3> {
    SLAB.with_borrow_mut(|slab| {
        slab.fill(a, b, direction);
        closest_in_slab(a, b, nearest, slab)
    })
}

/// [`in_slab`] with the slab filled.
fn closest_in_slab(a: &Features, b: &Features, nearest: Closest<3>, slab: &mut Slab) -> Closest<3> {
    let scale = scale(a, b);
    let margin = SLAB_MARGIN * scale + a.flatness + b.flatness;
    nearest_pair(a, b, nearest, ROUNDING * scale, slab, margin)
}

/// Whether [`closest_features`]`(a, b).distance <= reach`, given a
/// `slack` not below `reach` such that a distance above `slack` is above
/// `reach` by far more than the rounding of either. Without trying feature
/// pairs when the nearest vertex pair is within reach (then so is the
/// closest pair), when GJK's pair is certified, or when the slab is wider
/// than `slack` (every pair of features is at least that far apart).
pub fn features_within(a: &Features, b: &Features, reach: f64, slack: f64) -> bool {
    let nearest = closest_vertices(&a.vertices, &b.vertices);
    if nearest.distance <= reach {
        return true;
    }
    match certified(a, b, nearest) {
        Ok(pair) => pair.distance <= reach,
        Err(direction) => SLAB.with_borrow_mut(|slab| {
            slab.fill(a, b, direction);
            slab.gap <= slack && closest_in_slab(a, b, nearest, slab).distance <= reach
        }),
    }
}

/// The nearest of `start` and the candidate pairs of [`closest_features`],
/// leaving out pairs whose slab bound exceeds the best so far by more than
/// `margin`.
fn nearest_pair(
    a: &Features,
    b: &Features,
    start: Closest<3>,
    rounding: f64,
    slab: &mut Slab,
    margin: f64,
) -> Closest<3> {
    let mut best = start;
    let Slab {
        first: ha,
        second: hb,
        gap,
        near: [near_a, near_b],
    } = slab;
    let (ha, hb, gap) = (&*ha, &*hb, *gap);
    let far = |bound: f64, best: &Closest<3>| {
        let far = gap + bound > best.distance + margin;
        #[cfg(test)]
        tests::SLAB_SKIPS.with(|n| n.set(n.get() + far as usize));
        far
    };
    let vertex_faces = |(verts, ids): (&[P3], &[u32]),
                        (heights, other_heights): (&Heights, &Heights),
                        other: &Features,
                        best: &mut Closest<3>,
                        flip: bool| {
        for (&v, &id) in verts.iter().zip(ids) {
            let hv = heights.points[id as usize];
            if far(hv, best)
                || box_gap(&other.bounds, v) >= best.distance
                || other.gap_to(v) >= best.distance
            {
                continue;
            }
            let faces = other
                .faces
                .iter()
                .zip(&other.offsets)
                .zip(&other.face_bounds)
                .zip(&other_heights.faces);
            for ((((poly, n), &off), fb), &hf) in faces {
                if far(hv + hf, best) {
                    continue;
                }
                let h = dot(*n, v) - off;
                if h < -(rounding + other.flatness)
                    || h - other.slack >= best.distance
                    || box_gap(fb, v) >= best.distance
                {
                    continue;
                }
                // Off the face's interior the nearest point is on its
                // boundary: a vertex–edge pair, which the edge pairs hold.
                let Some(q) = projection_inside(v, poly, *n) else {
                    continue;
                };
                let c = if flip {
                    Closest::between(q, v)
                } else {
                    Closest::between(v, q)
                };
                *best = best.min(c);
            }
        }
    };
    vertex_faces((&a.vertices, &a.vertex_ids), (ha, hb), b, &mut best, false);
    vertex_faces((&b.vertices, &b.vertex_ids), (hb, ha), a, &mut best, true);
    near_edges(a, b, best.distance, |i| !far(ha.edges[i], &best), near_a);
    near_edges(b, a, best.distance, |i| !far(hb.edges[i], &best), near_b);
    for &i in near_a.iter() {
        let ([p, q], ba, hi) = (
            a.edges[i as usize],
            &a.edge_bounds[i as usize],
            ha.edges[i as usize],
        );
        for &j in near_b.iter() {
            let ([r, s], bb) = (b.edges[j as usize], &b.edge_bounds[j as usize]);
            if far(hi + hb.edges[j as usize], &best) || ba.distance(bb) >= best.distance {
                continue;
            }
            best = best.min(segment_segment(p, q, r, s));
        }
    }
    best
}

/// Into `out`, in order, the edges of `of` that `keep` keeps and whose box
/// and face-plane lower bounds on their distance to `other` are below
/// `bound`.
fn near_edges(
    of: &Features,
    other: &Features,
    bound: f64,
    keep: impl Fn(usize) -> bool,
    out: &mut Vec<u32>,
) {
    out.clear();
    for (i, ([p, q], eb)) in of.edges.iter().zip(&of.edge_bounds).enumerate() {
        if keep(i) && eb.distance(&other.bounds) < bound && other.gap_to_segment(*p, *q) < bound {
            out.push(i as u32);
        }
    }
}

/// The mean of `points` (of [`Polytope::vertices`], its centre).
pub fn mean(points: &[P3]) -> P3 {
    let k = points.len() as f64;
    let mut c = [0.0; 3];
    for p in points {
        for i in 0..3 {
            c[i] += p[i] / k;
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> (Polytope, Vec<Plane>) {
        let (p, planes) = Polytope::cuboid(
            &Aabb {
                min: [0.0; 3],
                max: [1.0; 3],
            },
            0,
        );
        (p, planes.to_vec())
    }

    #[test]
    fn cuboid_volume_and_split() {
        let (b, mut planes) = unit_box();
        assert!((b.volume() - 1.0).abs() < 1e-12);
        planes.push(Plane {
            normal: [1.0, 0.0, 0.0],
            offset: 0.25,
        });
        let (front, back) = b.split(6, &planes, 1e-9);
        let (f, k) = (front.unwrap(), back.unwrap());
        assert!((f.volume() - 0.75).abs() < 1e-12 && (k.volume() - 0.25).abs() < 1e-12);
        assert_eq!(f.faces.len(), 6);
        assert!(f.outside_by([0.5, 0.5, 0.5], &planes) < 0.0);
        assert!(k.outside_by([0.5, 0.5, 0.5], &planes) > 0.0);
        // A plane missing the box leaves one side empty.
        planes.push(Plane {
            normal: [0.0, 0.0, 1.0],
            offset: 2.0,
        });
        let (above, below) = b.split(7, &planes, 1e-9);
        assert!(above.is_none() && below.is_some());
    }

    #[test]
    fn skew_edges_are_found() {
        // Two unit squares' edges crossing at right angles, 1 apart: the
        // closest pair is edge–edge, interior to both edges.
        let a = Features::of_polygon(&[[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [0.0, 0.0, 1.0]);
        let b = Features::of_polygon(&[[0.0, -1.0, 1.0], [0.0, 1.0, 1.0]], [0.0, 0.0, 1.0]);
        let c = closest_features(&a, &b);
        assert!((c.distance - 1.0).abs() < 1e-15);
        assert!(distance(c.on_first, [0.0, 0.0, 0.0]) < 1e-15);
    }

    /// The unpruned minimum over the candidates `closest_features` takes:
    /// every vertex pair, every vertex–face pair (faces facing the vertex,
    /// to within the rounding and their flatness) whose projection falls in
    /// the face, every edge pair.
    fn unpruned(a: &Features, b: &Features) -> f64 {
        unpruned_with(a, b, projection_inside)
    }

    /// The same with every vertex–face pair, the vertex's nearest point of
    /// the face wherever it lies: in exact arithmetic the same minimum.
    fn every_pair(a: &Features, b: &Features) -> f64 {
        unpruned_with(a, b, |v, poly, n| Some(closest_on_polygon(v, poly, n)))
    }

    fn unpruned_with(
        a: &Features,
        b: &Features,
        on_face: impl Fn(P3, &[P3], P3) -> Option<P3>,
    ) -> f64 {
        let mut best = f64::INFINITY;
        for &v in &a.vertices {
            for &w in &b.vertices {
                best = best.min(distance(v, w));
            }
        }
        let behind = ROUNDING * scale(a, b);
        for (verts, other) in [(&a.vertices, b), (&b.vertices, a)] {
            for &v in verts {
                for (poly, n) in &other.faces {
                    if dot(*n, sub(v, poly[0])) >= -(behind + other.flatness) {
                        if let Some(q) = on_face(v, poly, *n) {
                            best = best.min(distance(v, q));
                        }
                    }
                }
            }
        }
        for [p, q] in &a.edges {
            for [r, s] in &b.edges {
                best = best.min(segment_segment(*p, *q, *r, *s).distance);
            }
        }
        best
    }

    /// Every point of the features.
    fn points(f: &Features) -> impl Iterator<Item = P3> + '_ {
        (f.vertices.iter())
            .chain(f.edges.iter().flatten())
            .chain(f.faces.iter().flat_map(|(poly, _)| poly))
            .copied()
    }

    /// Whether two convex polytopes lie apart: some face normal or cross
    /// product of edge directions separates their points by more than
    /// 1e-9 (the separating axis theorem).
    fn apart(a: &Features, b: &Features) -> bool {
        let mut axes: Vec<P3> = a.faces.iter().chain(&b.faces).map(|f| f.1).collect();
        for [p, q] in &a.edges {
            for [r, s] in &b.edges {
                axes.push(cross(sub(*q, *p), sub(*s, *r)));
            }
        }
        axes.iter().filter_map(|&n| normalized(n)).any(|n| {
            let span = |f: &Features| {
                points(f)
                    .map(|x| dot(n, x))
                    .fold((f64::MAX, f64::MIN), |(lo, hi), h| (lo.min(h), hi.max(h)))
            };
            let ((alo, ahi), (blo, bhi)) = (span(a), span(b));
            alo > bhi + 1e-9 || blo > ahi + 1e-9
        })
    }

    /// A random convex polytope: a box of random size and place cut by
    /// `cuts` random planes through points near its centre, keeping the
    /// side holding the centre.
    fn random_polytope(rng: &mut impl rand::Rng, cuts: usize) -> (Polytope, Vec<Plane>) {
        let c: P3 = std::array::from_fn(|_| rng.random_range(-3.0..3.0));
        let h: P3 = std::array::from_fn(|_| rng.random_range(0.2..1.5));
        let (mut p, planes) = Polytope::cuboid(
            &Aabb {
                min: std::array::from_fn(|i| c[i] - h[i]),
                max: std::array::from_fn(|i| c[i] + h[i]),
            },
            0,
        );
        let mut planes = planes.to_vec();
        for _ in 0..cuts {
            let n = normalized(std::array::from_fn(|_| rng.random_range(-1.0..1.0)))
                .unwrap_or([1.0, 0.0, 0.0]);
            let at: P3 = std::array::from_fn(|i| c[i] + 0.6 * h[i] * rng.random_range(-1.0..1.0));
            planes.push(Plane {
                normal: n,
                offset: dot(n, at),
            });
            // The positive side holds the centre when `at` lies beyond it.
            let keep_positive = dot(n, c) > dot(n, at);
            if let (Some(pos), Some(neg)) = p.split(planes.len() - 1, &planes, 1e-12) {
                p = if keep_positive { pos } else { neg };
            }
        }
        (p, planes)
    }

    /// Trial `trial`'s two random polytopes, with their planes and
    /// features.
    fn random_pair(
        rng: &mut impl rand::Rng,
        trial: usize,
    ) -> [(Polytope, Vec<Plane>, Features); 2] {
        [trial % 9, (trial / 3) % 9].map(|cuts| {
            let (p, planes) = random_polytope(rng, cuts);
            let f = Features::of_polytope(&p, &planes, 1e-12);
            (p, planes, f)
        })
    }

    /// `f` with every point moved by `shift`, each copy of it (in the
    /// vertex list, an edge, a face) on its own.
    fn moved(f: &Features, mut shift: impl FnMut(P3) -> P3) -> Features {
        Features::new(
            f.vertices.iter().map(|&p| shift(p)).collect(),
            f.edges.iter().map(|e| e.map(&mut shift)).collect(),
            f.faces
                .iter()
                .map(|(poly, n)| (poly.iter().map(|&p| shift(p)).collect(), *n))
                .collect(),
        )
    }

    #[test]
    fn pruning_keeps_the_unpruned_distance() {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut checked = 0;
        for trial in 0..400 {
            let [(pa, planes_a, a), (pb, planes_b, b)] = random_pair(&mut rng, trial);
            // Interiors may overlap: keep the disjoint pairs, where the
            // routine is exact (vertices outside each other are not
            // enough: edges may still cross faces).
            if !apart(&a, &b) {
                continue;
            }
            // A face of the first as a portal polygon against the second.
            let face = &pa.faces[trial % pa.faces.len()];
            let poly = Features::of_polygon(&face.points, face.normal(&planes_a));
            let (in_a, in_b) = ((&pa, &planes_a), (&pb, &planes_b));
            let cases = [
                (&a, &b, in_a, in_b),
                (&b, &a, in_b, in_a),
                (&poly, &b, in_a, in_b),
                (&b, &poly, in_b, in_a),
            ];
            for (x, y, (px, planes_x), (py, planes_y)) in cases {
                let got = closest_features(x, y);
                // Each point lies in its own set.
                assert!(
                    px.outside_by(got.on_first, planes_x) <= 1e-9,
                    "trial {trial}"
                );
                assert!(
                    py.outside_by(got.on_second, planes_y) <= 1e-9,
                    "trial {trial}"
                );
                let want = unpruned(x, y);
                for d in [got.distance, enumerated(x, y).distance] {
                    assert!(
                        (d - want).abs() <= 1e-12 * (1.0 + want),
                        "trial {trial}: {d} vs {want}"
                    );
                }
                // Leaving out the vertex–face pairs off the faces' interiors
                // loses nothing.
                let all = every_pair(x, y);
                assert!(
                    (got.distance - all).abs() <= 1e-12 * (1.0 + all),
                    "trial {trial}: {} vs {all} over every pair",
                    got.distance
                );
                // The pair is a pair of points at that distance.
                assert!((distance(got.on_first, got.on_second) - got.distance).abs() <= 1e-12);
                checked += 1;
            }
        }
        assert!(checked > 200, "{checked}");
    }

    thread_local! {
        /// How many times a slab bound left a feature or a pair out.
        pub(super) static SLAB_SKIPS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    }

    /// The exact minimum over the candidate pairs ([`in_slab`] across
    /// GJK's direction), whether or not GJK's pair is certified.
    fn enumerated(a: &Features, b: &Features) -> Closest<3> {
        let nearest = closest_vertices(&a.vertices, &b.vertices);
        if nearest.distance == 0.0 {
            return nearest;
        }
        let hulls = nearest_in_hulls(&a.points, &b.points, (nearest.on_first, nearest.on_second));
        let direction = normalized(sub(hulls.on_first, hulls.on_second)).unwrap_or([1.0, 0.0, 0.0]);
        in_slab(a, b, nearest, direction)
    }

    /// [`enumerated`] without the slab: every pair the other bounds let
    /// through.
    fn without_slab(a: &Features, b: &Features) -> Closest<3> {
        let nearest = closest_vertices(&a.vertices, &b.vertices);
        if nearest.distance == 0.0 {
            return nearest;
        }
        SLAB.with_borrow_mut(|slab| {
            slab.fill(a, b, [1.0, 0.0, 0.0]);
            slab.gap = f64::NEG_INFINITY;
            nearest_pair(a, b, nearest, ROUNDING * scale(a, b), slab, 0.0)
        })
    }

    #[test]
    fn the_slab_changes_no_bit_of_the_answer() {
        // Random polytopes apart, touching and overlapping, faces of them
        // as portal polygons, points jittered off their planes: the pair
        // with the slab is the pair without it, to the last bit.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
        SLAB_SKIPS.with(|n| n.set(0));
        for trial in 0..400 {
            let [(pa, planes_a, a), (_, _, b)] = random_pair(&mut rng, trial);
            let face = &pa.faces[trial % pa.faces.len()];
            let poly = Features::of_polygon(&face.points, face.normal(&planes_a));
            // Half the trials exact, a quarter moved by up to 1e-6 and a
            // quarter by up to 0.05, far off their faces' planes.
            let jitter = [0.0, 1e-6, 0.0, 0.05][trial % 4];
            let mut shift =
                |p: P3| -> P3 { std::array::from_fn(|i| p[i] + jitter * rng.random::<f64>()) };
            let (a, b) = (moved(&a, &mut shift), moved(&b, &mut shift));
            for (x, y) in [(&a, &b), (&b, &a), (&poly, &b), (&b, &poly), (&a, &poly)] {
                let (got, want) = (enumerated(x, y), without_slab(x, y));
                assert_eq!(
                    got.distance.to_bits(),
                    want.distance.to_bits(),
                    "trial {trial}"
                );
                assert_eq!(got.on_first, want.on_first, "trial {trial}");
                assert_eq!(got.on_second, want.on_second, "trial {trial}");
            }
        }
        // The slab did leave features and pairs out (the search without
        // it never does).
        let skipped = SLAB_SKIPS.with(|n| n.get());
        assert!(skipped > 10_000, "{skipped}");
    }

    #[test]
    fn the_gjk_pair_is_taken_only_when_its_planes_certify_it() {
        // Random polytopes apart, faces of them as polygons, and copies
        // with every point moved (each face's copy of a vertex apart from
        // the vertex list's, as the partition's snapping leaves them): a
        // certified GJK pair is within CERTIFIED of the exact minimum over
        // the candidate pairs, and the same pair otherwise, to the last bit.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let (mut taken, mut refused, mut gap) = (0, 0, 0.0f64);
        for trial in 0..600 {
            let [(pa, planes_a, a), (_, _, b)] = random_pair(&mut rng, trial);
            let face = &pa.faces[trial % pa.faces.len()];
            let poly = Features::of_polygon(&face.points, face.normal(&planes_a));
            let jitter = [0.0, 0.0, 1e-9, 1e-3][trial % 4];
            let mut shift = |p: P3| -> P3 {
                std::array::from_fn(|i| p[i] + jitter * rng.random_range(-1.0..1.0))
            };
            let (a, b, poly) = (
                moved(&a, &mut shift),
                moved(&b, &mut shift),
                moved(&poly, &mut shift),
            );
            for (x, y) in [(&a, &b), (&b, &a), (&poly, &b), (&b, &poly)] {
                if !apart(x, y) {
                    continue;
                }
                let (got, exact) = (closest_features(x, y), enumerated(x, y));
                let nearest = closest_vertices(&x.vertices, &y.vertices);
                if certified(x, y, nearest).is_ok() {
                    // Never farther than the candidate pairs but for the
                    // faces' flatness (a point projected on a face's plane
                    // may lie off the points' hull by it); as near as them
                    // when the features are a convex polytope's, else
                    // within the points' moves.
                    let margin = (CERTIFIED + 1e-15) * scale(x, y);
                    let (d, e) = (got.distance, exact.distance);
                    let flat = x.flatness + y.flatness;
                    assert!(d <= e + margin + flat, "trial {trial}: {d} vs {e}");
                    assert!(d >= e - margin - 8.0 * jitter, "trial {trial}: {d} vs {e}");
                    assert!((distance(got.on_first, got.on_second) - d).abs() <= 1e-15);
                    if jitter == 0.0 {
                        gap = gap.max((d - e).abs() / scale(x, y));
                    }
                    taken += 1;
                } else {
                    assert_eq!(
                        got.distance.to_bits(),
                        exact.distance.to_bits(),
                        "trial {trial}"
                    );
                    assert_eq!(
                        (got.on_first, got.on_second),
                        (exact.on_first, exact.on_second)
                    );
                    refused += 1;
                }
            }
        }
        // Nearly every pair is certified, moved points or not.
        assert!(
            taken > 2000 && refused < taken / 100,
            "{taken} taken, {refused} refused"
        );
        assert!(gap < CERTIFIED, "{gap}");
    }

    #[test]
    fn the_support_gap_is_below_every_pair_of_points() {
        // Random polytopes with every point moved (so the edges' and faces'
        // copies of a vertex stick out of the vertex list's hull), across
        // the direction between their centres and random directions: the
        // gap never exceeds the distance of a point of one to a point of
        // the other, and along the centres' direction it is often positive.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(18);
        let mut positive = 0;
        for trial in 0..300 {
            let [(_, _, a), (_, _, b)] = random_pair(&mut rng, trial);
            let mut shift = |p: P3| -> P3 {
                std::array::from_fn(|i| p[i] + 1e-3 * rng.random_range(-1.0..1.0))
            };
            let (a, b) = (moved(&a, &mut shift), moved(&b, &mut shift));
            let least = (a.points.iter())
                .flat_map(|&p| b.points.iter().map(move |&q| distance(p, q)))
                .fold(f64::INFINITY, f64::min);
            let towards = normalized(sub(mean(&a.points), mean(&b.points)));
            let random = normalized(std::array::from_fn(|_| rng.random_range(-1.0..1.0)));
            for u in [towards, random].into_iter().flatten() {
                let gap = support_gap(&a, &b, u);
                assert!(
                    gap <= least + 1e-15 * scale(&a, &b),
                    "trial {trial}: {gap} > {least}"
                );
                positive += usize::from(gap > 0.0);
            }
        }
        assert!(positive > 100, "{positive}");
    }

    #[test]
    fn features_within_reach_as_the_closest_pair_says() {
        // Random polytopes and faces of them as polygons (as walls are),
        // apart, touching and overlapping, against reaches around their
        // distance (none within the slack below it): the answer is the
        // closest pair's.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(16);
        let tol = 1e-9;
        let (mut checked, mut beyond) = (0, 0);
        for trial in 0..300 {
            let [(pa, planes_a, a), (pb, planes_b, b)] = random_pair(&mut rng, trial);
            let fa = &pa.faces[trial % pa.faces.len()];
            let fb = &pb.faces[trial % pb.faces.len()];
            let wa = Features::of_polygon(&fa.points, fa.normal(&planes_a));
            let wb = Features::of_polygon(&fb.points, fb.normal(&planes_b));
            for (x, y) in [(&a, &b), (&wa, &wb), (&wa, &b), (&wb, &a)] {
                let d = closest_features(x, y).distance;
                for reach in [
                    d,
                    d * (1.0 - 1e-6),
                    d - 2.0 * tol,
                    d * rng.random_range(0.0..1.0),
                    d * rng.random_range(1.0..2.0),
                    -1.0,
                ] {
                    let slack = reach + tol;
                    let got = features_within(x, y, reach, slack);
                    assert_eq!(
                        got,
                        d <= reach,
                        "trial {trial}, reach {reach}, distance {d}"
                    );
                    checked += 1;
                    beyond += usize::from(d > slack);
                }
            }
        }
        assert!(checked > 5000 && beyond > 1000, "{checked} {beyond}");
    }

    #[test]
    fn a_polygon_of_many_edges_against_polytopes() {
        // 600 edges, more than any cell: the edge filter still keeps the
        // nearest pair.
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
        let ring: Vec<P3> = (0..600)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / 600.0;
                [8.0 + 2.0 * t.cos(), 2.0 * t.sin(), 0.3 * t.cos()]
            })
            .collect();
        let poly = Features::of_polygon(&ring, polygon_normal(&ring));
        let mut checked = 0;
        for trial in 0..60 {
            let [(_, _, cell), _] = random_pair(&mut rng, trial);
            if !apart(&poly, &cell) {
                continue;
            }
            checked += 1;
            for (x, y) in [(&poly, &cell), (&cell, &poly)] {
                let (got, want) = (closest_features(x, y).distance, unpruned(x, y));
                assert!(
                    (got - want).abs() <= 1e-12 * (1.0 + want),
                    "trial {trial}: {got} vs {want}"
                );
            }
        }
        assert!(checked > 40, "{checked}");
    }

    #[test]
    fn a_vertex_touching_a_face_is_at_distance_zero() {
        // A triangle with one vertex inside a face of a random polytope (a
        // convex combination of the face's points, so off its plane by
        // rounding, behind it about half the time) and the others above
        // it: the two touch, as a cell touches a portal at a T-junction of
        // the decomposition. A face facing away by rounding is not skipped.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let mut behind = 0;
        for trial in 0..300 {
            let (pa, planes) = random_polytope(&mut rng, 3 + trial % 6);
            let cell = Features::of_polytope(&pa, &planes, 1e-12);
            let face = &pa.faces[trial % pa.faces.len()];
            let n = face.normal(&planes);
            let weights: Vec<f64> = face
                .points
                .iter()
                .map(|_| rng.random::<f64>() + 0.1)
                .collect();
            let total: f64 = weights.iter().sum();
            let q: P3 = std::array::from_fn(|k| {
                face.points
                    .iter()
                    .zip(&weights)
                    .map(|(p, w)| p[k] * w)
                    .sum::<f64>()
                    / total
            });
            let tangent = normalized(cross(n, [0.3, -0.5, 0.7])).expect("not parallel");
            let up = |t: f64| -> P3 { std::array::from_fn(|k| q[k] + 0.7 * n[k] + t * tangent[k]) };
            let tri = [q, up(0.5), up(-0.5)];
            let poly = Features::of_polygon(&tri, polygon_normal(&tri));
            if dot(n, q) < dot(n, face.points[0]) {
                behind += 1;
            }
            for (x, y) in [(&poly, &cell), (&cell, &poly)] {
                let got = closest_features(x, y).distance;
                assert!(got <= 1e-12, "trial {trial}: {got}");
            }
        }
        // The hazard is real: rounding put the vertex behind the plane.
        assert!(behind > 30, "{behind}");
    }

    #[test]
    fn pruning_allows_for_points_off_their_planes() {
        // Faces meeting in ill-conditioned lines carry vertices off their
        // own planes: every point of a random polytope moved up to 1e-3
        // (faces keep their planes' normals), against another and against
        // a jittered polygon. The face-plane bounds less the slack still
        // never prune the nearest pair.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let jitter = |f: &Features, rng: &mut rand_chacha::ChaCha8Rng| {
            moved(f, |p| {
                std::array::from_fn(|i| p[i] + rng.random_range(-1e-3..1e-3))
            })
        };
        let mut slack = 0.0f64;
        for trial in 0..300 {
            let (pa, planes_a) = random_polytope(&mut rng, trial % 7);
            let (pb, planes_b) = random_polytope(&mut rng, (trial / 2) % 7);
            let a = jitter(&Features::of_polytope(&pa, &planes_a, 1e-12), &mut rng);
            let b = jitter(&Features::of_polytope(&pb, &planes_b, 1e-12), &mut rng);
            let face = &pa.faces[trial % pa.faces.len()];
            let poly = jitter(
                &Features::of_polygon(&face.points, face.normal(&planes_a)),
                &mut rng,
            );
            slack = slack.max(a.slack);
            for (x, y) in [(&a, &b), (&b, &a), (&poly, &b), (&b, &poly)] {
                let (got, want) = (enumerated(x, y).distance, unpruned(x, y));
                assert!(
                    (got - want).abs() <= 1e-12 * (1.0 + want),
                    "trial {trial}: {got} vs {want}"
                );
            }
        }
        assert!(slack > 1e-4, "{slack}");
    }
}
