//! The nearest pair of points of two convex hulls in 3-D, by the
//! Gilbert–Johnson–Keerthi iteration over their Minkowski difference:
//! each step moves a simplex of at most four difference points towards the
//! origin, to the support point along the current nearest point.
//! [`crate::polytope::closest_features`] takes its pair where
//! the support planes across it certify it, else only its direction, whose
//! slab bounds the feature pairs it need not try.

use crate::geometry::{cross, dot, farthest, sub, Closest};

use super::P3;

/// Iterations at most; each one moves the simplex to a support point.
const ITERATIONS: usize = 64;
/// The iteration stops once the gap between the current distance and the
/// support plane's is below this fraction of the distance.
const GAP: f64 = 1e-14;

/// A point of the Minkowski difference, as a point of each set.
#[derive(Clone, Copy)]
struct Vertex {
    a: P3,
    b: P3,
    w: P3,
}

impl Vertex {
    fn new(a: P3, b: P3) -> Self {
        Vertex { a, b, w: sub(a, b) }
    }
}

/// A simplex of the difference with the barycentric weights of its point
/// nearest the origin.
#[derive(Clone, Copy)]
struct Simplex {
    vertices: [Vertex; 4],
    weights: [f64; 4],
    len: usize,
}

impl Simplex {
    fn of(vertices: &[Vertex], weights: &[f64]) -> Self {
        let mut s = Simplex {
            vertices: [vertices[0]; 4],
            weights: [0.0; 4],
            len: vertices.len(),
        };
        s.vertices[..vertices.len()].copy_from_slice(vertices);
        s.weights[..weights.len()].copy_from_slice(weights);
        s
    }

    /// The weighted sum of the vertices' difference points, and of their
    /// points of each set.
    fn points(&self) -> [P3; 3] {
        let mut p = [[0.0; 3]; 3];
        for (v, &l) in self.vertices[..self.len].iter().zip(&self.weights) {
            for (sum, x) in p.iter_mut().zip([v.w, v.a, v.b]) {
                for (s, c) in sum.iter_mut().zip(x) {
                    *s += l * c;
                }
            }
        }
        p
    }

    fn point(&self) -> P3 {
        self.points()[0]
    }
}

/// The sub-simplex of segment `[x, y]` nearest the origin.
fn nearest_on_segment(x: Vertex, y: Vertex) -> Simplex {
    let d = sub(y.w, x.w);
    let t = -dot(x.w, d);
    if t <= 0.0 {
        return Simplex::of(&[x], &[1.0]);
    }
    let len2 = dot(d, d);
    if t >= len2 {
        return Simplex::of(&[y], &[1.0]);
    }
    let t = t / len2;
    Simplex::of(&[x, y], &[1.0 - t, t])
}

/// The sub-simplex of triangle `x y z` nearest the origin, by its Voronoi
/// regions (as in Ericson, *Real-Time Collision Detection*, §5.1.5).
fn nearest_on_triangle(x: Vertex, y: Vertex, z: Vertex) -> Simplex {
    let (a, b, c) = (x.w, y.w, z.w);
    let ab = sub(b, a);
    let ac = sub(c, a);
    let d1 = -dot(ab, a);
    let d2 = -dot(ac, a);
    if d1 <= 0.0 && d2 <= 0.0 {
        return Simplex::of(&[x], &[1.0]);
    }
    let d3 = -dot(ab, b);
    let d4 = -dot(ac, b);
    if d3 >= 0.0 && d4 <= d3 {
        return Simplex::of(&[y], &[1.0]);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        return Simplex::of(&[x, y], &[1.0 - t, t]);
    }
    let d5 = -dot(ab, c);
    let d6 = -dot(ac, c);
    if d6 >= 0.0 && d5 <= d6 {
        return Simplex::of(&[z], &[1.0]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let t = d2 / (d2 - d6);
        return Simplex::of(&[x, z], &[1.0 - t, t]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return Simplex::of(&[y, z], &[1.0 - t, t]);
    }
    let sum = va + vb + vc;
    let (v, w) = (vb / sum, vc / sum);
    Simplex::of(&[x, y, z], &[1.0 - v - w, v, w])
}

/// The sub-simplex of tetrahedron `s` nearest the origin: the nearest of
/// the faces the origin lies beyond (of every face, when the tetrahedron
/// is flat), else the whole tetrahedron, weighted by the origin's
/// barycentric coordinates.
fn nearest_on_tetrahedron(s: &[Vertex; 4]) -> Simplex {
    let faces = [[0, 1, 2, 3], [0, 2, 3, 1], [0, 3, 1, 2], [1, 3, 2, 0]];
    let mut best: Option<(f64, Simplex)> = None;
    for [i, j, k, opposite] in faces {
        let (a, b, c, d) = (s[i].w, s[j].w, s[k].w, s[opposite].w);
        let n = cross(sub(b, a), sub(c, a));
        let side_opposite = dot(n, sub(d, a));
        if -dot(n, a) * side_opposite >= 0.0 && side_opposite != 0.0 {
            continue;
        }
        let t = nearest_on_triangle(s[i], s[j], s[k]);
        let p = t.point();
        let d2 = dot(p, p);
        if best.as_ref().is_none_or(|(b, _)| d2 < *b) {
            best = Some((d2, t));
        }
    }
    if let Some((_, t)) = best {
        return t;
    }
    let [a, b, c, d] = s.map(|v| v.w);
    let volume = |p: P3, q: P3, r: P3| dot(sub(p, d), cross(sub(q, d), sub(r, d)));
    let whole = volume(a, b, c);
    let o = [0.0; 3];
    let la = volume(o, b, c) / whole;
    let lb = volume(a, o, c) / whole;
    let lc = volume(a, b, o) / whole;
    Simplex::of(s, &[la, lb, lc, 1.0 - la - lb - lc])
}

/// The pair of points, one in the convex hull of `a` and one in that of
/// `b` (both non-empty), the GJK iteration from `start` (a point of each)
/// ends at.
///
/// Guarantees: each point is a convex combination of its set's points (in
/// the hull but for rounding), and the pair is no farther apart than
/// `start`. It is the nearest pair of the hulls when the iteration
/// converges, which it does in a few steps unless a simplex degenerates.
pub fn nearest_in_hulls(a: &[P3], b: &[P3], start: (P3, P3)) -> Closest<3> {
    let mut simplex = Simplex::of(&[Vertex::new(start.0, start.1)], &[1.0]);
    let mut v = simplex.point();
    let mut vv = dot(v, v);
    for _ in 0..ITERATIONS {
        if vv == 0.0 {
            break;
        }
        let w = Vertex::new(a[farthest(a, [-v[0], -v[1], -v[2]])], b[farthest(b, v)]);
        if vv - dot(v, w.w) <= GAP * vv
            || simplex.vertices[..simplex.len].iter().any(|x| x.w == w.w)
        {
            break;
        }
        let s = &simplex.vertices;
        let next = match simplex.len {
            1 => nearest_on_segment(s[0], w),
            2 => nearest_on_triangle(s[0], s[1], w),
            _ => nearest_on_tetrahedron(&[s[0], s[1], s[2], w]),
        };
        let p = next.point();
        let pp = dot(p, p);
        // No progress, or NaN or negative weights (a degenerate simplex):
        // stop at the last good simplex.
        let progress = pp.partial_cmp(&vv) == Some(std::cmp::Ordering::Less);
        let weighted = next.weights[..next.len].iter().all(|l| *l >= 0.0);
        if !(progress && weighted) {
            break;
        }
        (simplex, v, vv) = (next, p, pp);
    }
    let [_, pa, pb] = simplex.points();
    Closest::between(pa, pb).min(Closest::between(start.0, start.1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::distance;
    use rand::{Rng, SeedableRng};

    fn cube(c: P3, h: f64) -> Vec<P3> {
        (0..8)
            .map(|i| std::array::from_fn(|k| c[k] + if i >> k & 1 == 1 { h } else { -h }))
            .collect()
    }

    /// Whether `p` lies within the support planes of `points` along `dirs`.
    fn within_support(points: &[P3], p: P3, dirs: &[P3]) -> bool {
        dirs.iter().all(|&d| {
            let most = points.iter().map(|&x| dot(x, d)).fold(f64::MIN, f64::max);
            dot(p, d) <= most + 1e-12
        })
    }

    #[test]
    fn nearest_pair_of_cubes_face_to_face_and_edge_to_edge() {
        // Face to face, offset sideways: 3 apart along x.
        let (a, b) = (cube([0.0; 3], 1.0), cube([5.0, 0.5, -0.25], 1.0));
        let c = nearest_in_hulls(&a, &b, (a[0], b[0]));
        assert!((c.distance - 3.0).abs() <= 1e-12, "{}", c.distance);
        assert!((c.on_first[0] - 1.0).abs() <= 1e-12 && (c.on_second[0] - 4.0).abs() <= 1e-12);
        // Edge to edge: the second cube turned 45° about z, then about x,
        // its nearest edge crossing the first's face at right angles.
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let turned: Vec<P3> = cube([0.0; 3], 1.0)
            .iter()
            .map(|p| {
                let (x, y) = (s * (p[0] - p[1]), s * (p[0] + p[1]));
                let (y, z) = (s * (y - p[2]), s * (y + p[2]));
                [x + 4.0, y, z]
            })
            .collect();
        let c = nearest_in_hulls(&a, &turned, (a[0], turned[0]));
        let nearest_x = turned.iter().map(|p| p[0]).fold(f64::MAX, f64::min);
        assert!(
            (c.distance - (nearest_x - 1.0)).abs() <= 1e-12,
            "{} vs {}",
            c.distance,
            nearest_x - 1.0
        );
    }

    #[test]
    fn witnesses_lie_in_their_hulls_and_no_farther_than_the_start() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let dirs: Vec<P3> = (0..40)
            .map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)))
            .collect();
        let negated: Vec<P3> = dirs.iter().map(|d| d.map(|x| -x)).collect();
        for trial in 0..400 {
            let shift = if trial % 2 == 0 { 3.0 } else { 0.5 };
            let a: Vec<P3> = (0..3 + trial % 9)
                .map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)))
                .collect();
            let b: Vec<P3> = (0..3 + trial % 7)
                .map(|_| {
                    std::array::from_fn(|k| rng.random_range(-1.0..1.0) + [shift, 0.0, 0.0][k])
                })
                .collect();
            let start = (a[1], b[2]);
            let c = nearest_in_hulls(&a, &b, start);
            assert!(c.distance <= distance(start.0, start.1));
            for (set, p) in [(&a, c.on_first), (&b, c.on_second)] {
                assert!(within_support(set, p, &dirs) && within_support(set, p, &negated));
            }
            let vertex_pairs = a
                .iter()
                .flat_map(|&x| b.iter().map(move |&y| distance(x, y)))
                .fold(f64::MAX, f64::min);
            assert!(c.distance <= vertex_pairs + 1e-15);
        }
    }

    #[test]
    fn overlapping_hulls_meet() {
        let a = cube([0.0; 3], 1.0);
        let b: Vec<P3> = a.iter().map(|p| [p[0] + 0.5, p[1] + 0.25, p[2]]).collect();
        assert!(nearest_in_hulls(&a, &b, (a[0], b[7])).distance <= 1e-12);
    }
}
