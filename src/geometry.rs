//! Small f64 vector helpers shared by both dimensions; the planar
//! predicates and closest-point routines the 2-D stages use; the spatial
//! predicates the mesh checks use.
//!
//! Orientation tests go through `robust` (Shewchuk's adaptive predicates), so
//! every "does it cross / is it collinear / is it coplanar" decision is exact
//! for the input coordinates.

/// A point or vector in `D` dimensions.
pub type Point<const D: usize> = [f64; D];

/// `a - b`.
pub fn sub<const D: usize>(a: Point<D>, b: Point<D>) -> Point<D> {
    std::array::from_fn(|i| a[i] - b[i])
}

/// `a + s * d`.
pub fn add_scaled<const D: usize>(a: Point<D>, s: f64, d: Point<D>) -> Point<D> {
    std::array::from_fn(|i| a[i] + s * d[i])
}

/// The vertex of `points` farthest along `dir` (the first of ties).
pub fn farthest<const D: usize>(points: &[Point<D>], dir: Point<D>) -> usize {
    let mut best = (f64::NEG_INFINITY, 0);
    for (i, &p) in points.iter().enumerate() {
        let h = dot(p, dir);
        if h > best.0 {
            best = (h, i);
        }
    }
    best.1
}

/// Dot product.
pub fn dot<const D: usize>(a: Point<D>, b: Point<D>) -> f64 {
    (0..D).map(|i| a[i] * b[i]).sum()
}

/// Cross product.
pub fn cross(a: Point<3>, b: Point<3>) -> Point<3> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `v` scaled to unit length, `None` for the zero vector.
pub fn normalized<const D: usize>(v: Point<D>) -> Option<Point<D>> {
    let l = dot(v, v).sqrt();
    (l > 0.0).then(|| v.map(|c| c / l))
}

/// Euclidean distance between two points, without overflow or underflow
/// for any finite coordinates.
pub fn distance<const D: usize>(a: Point<D>, b: Point<D>) -> f64 {
    let d = sub(a, b);
    let m = d.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    if (1e-150..1e150).contains(&m) {
        return dot(d, d).sqrt();
    }
    let s = d.map(|c| c / m);
    m * dot(s, s).sqrt()
}

/// `(1 - t) a + t b`, returning the endpoints exactly at `t = 0` and `t = 1`.
pub fn lerp<const D: usize>(a: Point<D>, b: Point<D>, t: f64) -> Point<D> {
    if t <= 0.0 {
        a
    } else if t >= 1.0 {
        b
    } else {
        std::array::from_fn(|i| a[i] + t * (b[i] - a[i]))
    }
}

/// The largest coordinate accepted, of an object or of a placement: its
/// square, and the products of the orientation tests, stay far inside the
/// range of `f64`.
pub const MAX_COORDINATE: f64 = 1e100;

/// True when every coordinate is finite.
pub fn is_finite<const D: usize>(p: Point<D>) -> bool {
    p.iter().all(|c| c.is_finite())
}

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb<const D: usize> {
    pub min: Point<D>,
    pub max: Point<D>,
}

impl<const D: usize> Aabb<D> {
    /// The smallest box holding all `points`; `None` for no points.
    pub fn of_points(points: impl IntoIterator<Item = Point<D>>) -> Option<Self> {
        let mut it = points.into_iter();
        let first = it.next()?;
        Some(it.fold(
            Aabb {
                min: first,
                max: first,
            },
            |b, p| Aabb {
                min: std::array::from_fn(|i| b.min[i].min(p[i])),
                max: std::array::from_fn(|i| b.max[i].max(p[i])),
            },
        ))
    }

    /// The box grown by `margin` on every side.
    pub fn expanded(&self, margin: f64) -> Self {
        Aabb {
            min: std::array::from_fn(|i| self.min[i] - margin),
            max: std::array::from_fn(|i| self.max[i] + margin),
        }
    }

    /// The length of the longest side.
    pub fn longest_side(&self) -> f64 {
        (0..D)
            .map(|i| self.max[i] - self.min[i])
            .fold(0.0, f64::max)
    }

    /// The nearest point of the box to `p` (Euclidean projection).
    pub fn clamp(&self, p: Point<D>) -> Point<D> {
        std::array::from_fn(|i| p[i].clamp(self.min[i], self.max[i]))
    }

    /// The parameters t in `[t0, t1]` at which `p + t d` lies in the
    /// closed box (a slab test in floating point), as an interval; `None`
    /// when there are none.
    pub fn clip_line(&self, p: Point<D>, d: Point<D>, t0: f64, t1: f64) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (t0, t1);
        for k in 0..D {
            if d[k] == 0.0 {
                if p[k] < self.min[k] || p[k] > self.max[k] {
                    return None;
                }
                continue;
            }
            let (s0, s1) = ((self.min[k] - p[k]) / d[k], (self.max[k] - p[k]) / d[k]);
            lo = lo.max(s0.min(s1));
            hi = hi.min(s0.max(s1));
        }
        (lo <= hi).then_some((lo, hi))
    }

    /// True when `p` lies in the closed box.
    pub fn contains(&self, p: Point<D>) -> bool {
        (0..D).all(|i| p[i] >= self.min[i] && p[i] <= self.max[i])
    }

    /// Distance between two boxes (0 when they overlap).
    pub fn distance(&self, other: &Self) -> f64 {
        let gap: Point<D> = std::array::from_fn(|i| {
            (other.min[i] - self.max[i])
                .max(self.min[i] - other.max[i])
                .max(0.0)
        });
        dot(gap, gap).sqrt()
    }
}

/// A closest pair between two sets: `on_first` in the first, `on_second` in
/// the second, `distance` between them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closest<const D: usize> {
    pub distance: f64,
    pub on_first: Point<D>,
    pub on_second: Point<D>,
}

impl<const D: usize> Closest<D> {
    /// The pair `(a, b)`.
    pub fn between(a: Point<D>, b: Point<D>) -> Self {
        Closest {
            distance: distance(a, b),
            on_first: a,
            on_second: b,
        }
    }

    /// The same pair seen from the other side.
    pub fn swapped(self) -> Self {
        Closest {
            distance: self.distance,
            on_first: self.on_second,
            on_second: self.on_first,
        }
    }

    /// The closer of two pairs.
    pub fn min(self, other: Self) -> Self {
        if other.distance < self.distance {
            other
        } else {
            self
        }
    }
}

/// The point of segment `[a, b]` nearest to `p`.
pub fn closest_on_segment<const D: usize>(p: Point<D>, a: Point<D>, b: Point<D>) -> Point<D> {
    let d = sub(b, a);
    let len2 = dot(d, d);
    if len2 == 0.0 {
        return a;
    }
    lerp(a, b, dot(sub(p, a), d) / len2)
}

/// Exact orientation of `c` against the directed line `a → b`: positive when
/// `c` is to the left (counter-clockwise), zero when collinear.
pub fn orient(a: Point<2>, b: Point<2>, c: Point<2>) -> f64 {
    robust::orient2d(
        robust::Coord { x: a[0], y: a[1] },
        robust::Coord { x: b[0], y: b[1] },
        robust::Coord { x: c[0], y: c[1] },
    )
}

/// True when `p`, known to be collinear with `[a, b]`, lies on the closed segment.
fn within_collinear(p: Point<2>, a: Point<2>, b: Point<2>) -> bool {
    p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

/// Exact test: do the closed segments `[a, b]` and `[c, d]` share a point?
pub fn segments_meet(a: Point<2>, b: Point<2>, c: Point<2>, d: Point<2>) -> bool {
    let o1 = orient(a, b, c);
    let o2 = orient(a, b, d);
    let o3 = orient(c, d, a);
    let o4 = orient(c, d, b);
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    (o1 == 0.0 && within_collinear(c, a, b))
        || (o2 == 0.0 && within_collinear(d, a, b))
        || (o3 == 0.0 && within_collinear(a, c, d))
        || (o4 == 0.0 && within_collinear(b, c, d))
}

/// Closest pair between two convex polygons (or a segment, as a 2-gon, and
/// a convex polygon) whose interiors are disjoint: the nearest of the
/// vertex-to-edge pairs either way. Exact zero where they share a vertex.
pub fn convex_convex(p: &[Point<2>], q: &[Point<2>]) -> Closest<2> {
    let mut best = Closest {
        distance: f64::INFINITY,
        on_first: p[0],
        on_second: q[0],
    };
    let mut best2 = f64::INFINITY;
    let mut visit = |from: &[Point<2>], to: &[Point<2>], flip: bool| {
        let m = to.len();
        for &v in from {
            for i in 0..m {
                let (a, b) = (to[i], to[(i + 1) % m]);
                let c = closest_on_segment(v, a, b);
                let d = sub(v, c);
                let d2 = dot(d, d);
                if d2 < best2 {
                    best2 = d2;
                    best = if flip {
                        Closest {
                            distance: 0.0,
                            on_first: c,
                            on_second: v,
                        }
                    } else {
                        Closest {
                            distance: 0.0,
                            on_first: v,
                            on_second: c,
                        }
                    };
                }
            }
        }
    };
    visit(p, q, false);
    visit(q, p, true);
    best.distance = best2.sqrt();
    best
}

/// Convex polygons laid out for distance queries against all of them at
/// once: every vertex with the edge to the next vertex of its polygon, as a
/// structure of arrays.
#[derive(Debug, Default)]
pub struct ConvexSet {
    /// Polygon k's vertices are `start[k]..start[k + 1]`.
    start: Vec<usize>,
    x: Vec<f64>,
    y: Vec<f64>,
    /// The next vertex round the polygon.
    nx: Vec<f64>,
    ny: Vec<f64>,
    /// The edge to it, `next - vertex`, and its squared length.
    dx: Vec<f64>,
    dy: Vec<f64>,
    len2: Vec<f64>,
}

/// The squared distance from `(px, py)` to the segment from `(ax, ay)` to
/// `(bx, by)` with `(dx, dy) = b - a` and `len2 = |d|²`, bit for bit as
/// [`closest_on_segment`] and the squared norm of the difference give it,
/// without branches.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn segment_distance2(
    px: f64,
    py: f64,
    ax: f64,
    ay: f64,
    bx: f64,
    by: f64,
    dx: f64,
    dy: f64,
    len2: f64,
) -> f64 {
    let (wx, wy) = (px - ax, py - ay);
    let s = wx * dx + wy * dy;
    let t = s / len2;
    // `closest_on_segment`: a when len2 is 0, else `lerp(a, b, s / len2)`.
    let at_a = len2 == 0.0 || t <= 0.0;
    let at_b = !at_a && t >= 1.0;
    let cx = if at_a {
        ax
    } else if at_b {
        bx
    } else {
        ax + t * dx
    };
    let cy = if at_a {
        ay
    } else if at_b {
        by
    } else {
        ay + t * dy
    };
    let (ex, ey) = (px - cx, py - cy);
    ex * ex + ey * ey
}

/// The distance between two segments, bit for bit
/// `convex_convex(p, q).distance` (each a 2-gon), without the closest points.
pub fn segment_segment_distance(p: &[Point<2>; 2], q: &[Point<2>; 2]) -> f64 {
    let mut best2 = f64::INFINITY;
    for (from, to) in [(p, q), (q, p)] {
        let [[ax, ay], [bx, by]] = *to;
        let (dx, dy) = (bx - ax, by - ay);
        let len2 = dx * dx + dy * dy;
        for &[vx, vy] in from {
            best2 = best2
                .min(segment_distance2(vx, vy, ax, ay, bx, by, dx, dy, len2))
                .min(segment_distance2(vx, vy, bx, by, ax, ay, -dx, -dy, len2));
        }
    }
    best2.sqrt()
}

impl ConvexSet {
    /// The set of `polygons`, each with at least one vertex.
    pub fn new(polygons: &[Vec<Point<2>>]) -> Self {
        let mut set = ConvexSet {
            start: vec![0],
            ..ConvexSet::default()
        };
        for poly in polygons {
            let n = poly.len();
            for (i, &v) in poly.iter().enumerate() {
                let next = poly[(i + 1) % n];
                let d = sub(next, v);
                set.x.push(v[0]);
                set.y.push(v[1]);
                set.nx.push(next[0]);
                set.ny.push(next[1]);
                set.dx.push(d[0]);
                set.dy.push(d[1]);
                set.len2.push(dot(d, d));
            }
            set.start.push(set.x.len());
        }
        set
    }

    /// `convex_convex(polygon a, polygon b).distance`, bit for bit.
    pub fn distance(&self, a: usize, b: usize) -> f64 {
        let mut best2 = f64::INFINITY;
        for (from, to) in [(a, b), (b, a)] {
            for i in self.start[from]..self.start[from + 1] {
                let (px, py) = (self.x[i], self.y[i]);
                for j in self.start[to]..self.start[to + 1] {
                    let d2 = segment_distance2(
                        px,
                        py,
                        self.x[j],
                        self.y[j],
                        self.nx[j],
                        self.ny[j],
                        self.dx[j],
                        self.dy[j],
                        self.len2[j],
                    );
                    best2 = best2.min(d2);
                }
            }
        }
        best2.sqrt()
    }

    /// `out[k]` is set to `convex_convex(segment, polygon k).distance`, bit
    /// for bit (the same vertex-to-edge pairs, each computed the same way),
    /// for every polygon k; `out` holds one entry per polygon.
    pub fn segment_distances(&self, segment: &[Point<2>; 2], out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2, as just checked.
            unsafe { self.segment_distances_avx2(segment, out) };
            return;
        }
        self.segment_distances_plain(segment, out);
    }

    /// [`Self::segment_distances`] compiled for AVX2 (the same operations,
    /// four lanes at a time; no fused multiply-add, so the same bits).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn segment_distances_avx2(&self, segment: &[Point<2>; 2], out: &mut [f64]) {
        self.segment_distances_plain(segment, out);
    }

    #[inline(always)]
    fn segment_distances_plain(&self, segment: &[Point<2>; 2], out: &mut [f64]) {
        let [[ax, ay], [bx, by]] = *segment;
        let (sx, sy) = (bx - ax, by - ay);
        let slen2 = sx * sx + sy * sy;
        let n = self.x.len();
        let (x, y, nx, ny) = (&self.x[..n], &self.y[..n], &self.nx[..n], &self.ny[..n]);
        let (dx, dy, len2) = (&self.dx[..n], &self.dy[..n], &self.len2[..n]);
        // Per vertex of every polygon: the segment's ends to its edge, and
        // the vertex to the segment both ways round (as `convex_convex`
        // visits a 2-gon's two sides).
        let mut least = vec![0.0f64; n];
        for j in 0..n {
            let e1 = segment_distance2(ax, ay, x[j], y[j], nx[j], ny[j], dx[j], dy[j], len2[j]);
            let e2 = segment_distance2(bx, by, x[j], y[j], nx[j], ny[j], dx[j], dy[j], len2[j]);
            let e3 = segment_distance2(x[j], y[j], ax, ay, bx, by, sx, sy, slen2);
            let e4 = segment_distance2(x[j], y[j], bx, by, ax, ay, -sx, -sy, slen2);
            least[j] = e1.min(e2).min(e3.min(e4));
        }
        for (k, o) in out.iter_mut().enumerate() {
            let range = self.start[k]..self.start[k + 1];
            *o = least[range]
                .iter()
                .fold(f64::INFINITY, |m, &d| m.min(d))
                .sqrt();
        }
    }
}

/// Twice the signed area of a ring (positive when counter-clockwise).
pub fn signed_area2(ring: &[Point<2>]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let p = ring[i];
            let q = ring[(i + 1) % n];
            p[0] * q[1] - q[0] * p[1]
        })
        .sum()
}

/// Even-odd test of `p` against a ring. Points on the ring count as outside;
/// callers only ask about points known not to lie on it.
pub fn inside_ring(p: Point<2>, ring: &[Point<2>]) -> bool {
    let n = ring.len();
    let mut inside = false;
    for i in 0..n {
        let a = ring[i];
        let b = ring[(i + 1) % n];
        if (a[1] > p[1]) != (b[1] > p[1]) {
            // Edge straddles the horizontal through p: is p left of it?
            let o = orient(a, b, p);
            if (o > 0.0) == (b[1] > a[1]) {
                inside = !inside;
            }
        }
    }
    inside
}

/// Convex hull (counter-clockwise, collinear points dropped) of a point set.
pub fn convex_hull(points: &[Point<2>]) -> Vec<Point<2>> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut hull: Vec<Point<2>> = Vec::with_capacity(pts.len() + 1);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Point<2>>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && orient(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

// ---------------------------------------------------------------------------
// Spatial predicates: exact for the input coordinates, like the planar ones.

fn coord(p: Point<3>) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// Exact orientation of `d` against the plane through `a, b, c`: negative
/// when `d` is on the side the normal `(b − a) × (c − a)` points to,
/// positive on the other side, zero when coplanar (`robust::orient3d`).
pub fn orient3d(a: Point<3>, b: Point<3>, c: Point<3>, d: Point<3>) -> f64 {
    robust::orient3d(coord(a), coord(b), coord(c), coord(d))
}

/// `p` projected along coordinate `axis` onto the plane of the other two,
/// in cyclic order, so the projected orientation of a triangle has the sign
/// of its normal's `axis` component. Exact.
pub fn drop_axis(p: Point<3>, axis: usize) -> Point<2> {
    match axis {
        0 => [p[1], p[2]],
        1 => [p[2], p[0]],
        _ => [p[0], p[1]],
    }
}

/// Exact: are three points collinear? (True when all three projections on
/// the coordinate planes are.)
pub fn collinear(a: Point<3>, b: Point<3>, c: Point<3>) -> bool {
    (0..3).all(|k| orient(drop_axis(a, k), drop_axis(b, k), drop_axis(c, k)) == 0.0)
}

/// A coordinate axis along which the non-degenerate triangle `a, b, c`
/// projects without degenerating (the one its normal is most aligned with,
/// unless rounding says otherwise).
pub fn projection_axis(a: Point<3>, b: Point<3>, c: Point<3>) -> usize {
    let n = cross(sub(b, a), sub(c, a));
    let mut axes = [0, 1, 2];
    axes.sort_by(|&i, &j| n[j].abs().total_cmp(&n[i].abs()));
    axes.into_iter()
        .find(|&k| orient(drop_axis(a, k), drop_axis(b, k), drop_axis(c, k)) != 0.0)
        .unwrap_or(axes[0])
}

/// Exact: is `p` in the closed planar triangle `a, b, c` (either
/// orientation, non-degenerate)?
fn in_triangle_2d(p: Point<2>, a: Point<2>, b: Point<2>, c: Point<2>) -> bool {
    let d = [orient(a, b, p), orient(b, c, p), orient(c, a, p)];
    !(d.iter().any(|&x| x < 0.0) && d.iter().any(|&x| x > 0.0))
}

/// Exact: does the closed segment `p q` meet the closed triangle `t`
/// (non-degenerate; `p ≠ q`)?
pub fn segment_meets_triangle(p: Point<3>, q: Point<3>, t: [Point<3>; 3]) -> bool {
    let [a, b, c] = t;
    let op = orient3d(a, b, c, p);
    let oq = orient3d(a, b, c, q);
    if (op > 0.0 && oq > 0.0) || (op < 0.0 && oq < 0.0) {
        return false;
    }
    let axis = || projection_axis(a, b, c);
    let inside = |x: Point<3>, k: usize| {
        in_triangle_2d(
            drop_axis(x, k),
            drop_axis(a, k),
            drop_axis(b, k),
            drop_axis(c, k),
        )
    };
    match (op == 0.0, oq == 0.0) {
        (true, true) => {
            // Coplanar: the segment meets the triangle iff an endpoint is
            // inside or it crosses an edge.
            let k = axis();
            let (p2, q2) = (drop_axis(p, k), drop_axis(q, k));
            inside(p, k)
                || inside(q, k)
                || [(a, b), (b, c), (c, a)]
                    .iter()
                    .any(|&(u, v)| segments_meet(p2, q2, drop_axis(u, k), drop_axis(v, k)))
        }
        (true, false) => inside(p, axis()),
        (false, true) => inside(q, axis()),
        (false, false) => {
            // The segment crosses the plane at one point: inside the closed
            // triangle iff the line p q passes no edge on the wrong side.
            let s = [
                orient3d(p, q, a, b),
                orient3d(p, q, b, c),
                orient3d(p, q, c, a),
            ];
            !(s.iter().any(|&x| x < 0.0) && s.iter().any(|&x| x > 0.0))
        }
    }
}

/// Exact: do the closed triangles `t` and `u` (non-degenerate) meet?
pub fn triangles_meet(t: [Point<3>; 3], u: [Point<3>; 3]) -> bool {
    let strictly_one_side = |plane: [Point<3>; 3], other: [Point<3>; 3]| {
        let o = other.map(|p| orient3d(plane[0], plane[1], plane[2], p));
        o.iter().all(|&x| x > 0.0) || o.iter().all(|&x| x < 0.0)
    };
    if strictly_one_side(t, u) || strictly_one_side(u, t) {
        return false;
    }
    (0..3).any(|k| segment_meets_triangle(t[k], t[(k + 1) % 3], u))
        || (0..3).any(|k| segment_meets_triangle(u[k], u[(k + 1) % 3], t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convex_distance_matches_hand_values() {
        let seg = |a: Point<2>, b: Point<2>| [a, b];
        let c = convex_convex(&seg([0.0, 0.0], [1.0, 0.0]), &seg([0.5, 2.0], [3.0, 2.0]));
        assert_eq!(c.distance, 2.0);
        assert_eq!(c.on_first[1], 0.0);
        assert_eq!(c.on_second[1], 2.0);
        let t = convex_convex(&seg([0.0, 0.0], [1.0, 1.0]), &seg([1.0, 1.0], [2.0, 0.0]));
        assert_eq!(t.distance, 0.0);
        let sq = [[2.0, 0.0], [3.0, 0.0], [3.0, 1.0], [2.0, 1.0]];
        let tri = [[0.0, 0.0], [1.0, 0.5], [0.0, 1.0]];
        let d = convex_convex(&tri, &sq);
        assert_eq!(d.distance, 1.0);
        assert_eq!(d.on_first, [1.0, 0.5]);
        assert_eq!(d.on_second, [2.0, 0.5]);
        // Edge against edge, parallel: the distance between the lines.
        let p = convex_convex(&seg([0.0, 0.0], [2.0, 0.0]), &seg([1.0, 1.0], [3.0, 1.0]));
        assert_eq!(p.distance, 1.0);
    }

    /// Deterministic points: on a coarse grid scaled by 0.1 (so shared
    /// vertices, collinear sides and touching pairs are common, and the
    /// coordinates are not exact binary fractions), or anywhere.
    fn points(state: &mut u64, n: usize, grid: bool) -> Vec<Point<2>> {
        let mut next = || {
            *state ^= *state << 13;
            *state ^= *state >> 7;
            *state ^= *state << 17;
            *state
        };
        (0..n)
            .map(|_| {
                if grid {
                    [(next() % 9) as f64 * 0.1, (next() % 9) as f64 * 0.1]
                } else {
                    [
                        (next() >> 11) as f64 / (1u64 << 53) as f64 * 3.0 - 1.0,
                        (next() >> 11) as f64 / (1u64 << 53) as f64 * 3.0 - 1.0,
                    ]
                }
            })
            .collect()
    }

    #[test]
    fn distance_kernels_give_the_closest_pairs_bits() {
        // Every fast routine claims the bits of `convex_convex`; the inputs
        // need not have disjoint interiors for that claim.
        let mut state = 0x9e3779b97f4a7c15u64;
        for round in 0..200 {
            let grid = round % 2 == 0;
            let polygons: Vec<Vec<Point<2>>> = (0..12)
                .map(|k| convex_hull(&points(&mut state, 3 + k % 6, grid)))
                .filter(|h| h.len() >= 3)
                .collect();
            let set = ConvexSet::new(&polygons);
            let mut segments: Vec<[Point<2>; 2]> = points(&mut state, 40, grid)
                .chunks(2)
                .map(|c| [c[0], c[1]])
                .collect();
            // Segments on polygon sides, from a vertex, and of length 0.
            if let Some(q) = polygons.first() {
                segments.push([q[0], q[1]]);
                segments.push([q[1], q[0]]);
                segments.push([q[0], [q[0][0] + 0.3, q[0][1] - 0.2]]);
                segments.push([q[2], q[2]]);
            }
            let mut out = vec![0.0; polygons.len()];
            let mut plain = vec![0.0; polygons.len()];
            for seg in &segments {
                set.segment_distances(seg, &mut out);
                set.segment_distances_plain(seg, &mut plain);
                for (k, q) in polygons.iter().enumerate() {
                    let want = convex_convex(seg, q).distance.to_bits();
                    assert_eq!(out[k].to_bits(), want, "{seg:?} to {q:?}");
                    assert_eq!(plain[k].to_bits(), want, "{seg:?} to {q:?}");
                }
                for other in &segments {
                    assert_eq!(
                        segment_segment_distance(seg, other).to_bits(),
                        convex_convex(seg, other).distance.to_bits(),
                        "{seg:?} to {other:?}"
                    );
                }
            }
            for a in 0..polygons.len() {
                for b in 0..polygons.len() {
                    let want = convex_convex(&polygons[a], &polygons[b]).distance;
                    assert_eq!(set.distance(a, b).to_bits(), want.to_bits());
                }
            }
        }
    }

    #[test]
    fn segment_distance_by_hand() {
        // Unit square; the segment from (2, 0.5) to (3, 2): its end (2, 0.5)
        // is 1 from the side x = 1, nothing nearer.
        let sq = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let tri = vec![[3.0, 3.0], [4.0, 3.0], [3.0, 4.0]];
        let set = ConvexSet::new(&[sq, tri]);
        let mut out = [0.0; 2];
        set.segment_distances(&[[2.0, 0.5], [3.0, 2.0]], &mut out);
        assert_eq!(out[0], 1.0);
        // To the triangle: the end (3, 2) is 1 below its vertex (3, 3).
        assert_eq!(out[1], 1.0);
        // Square to triangle: corner (1, 1) to corner (3, 3), 2√2.
        assert_eq!(set.distance(0, 1), 8f64.sqrt());
    }

    #[test]
    fn hull_drops_collinear_and_interior_points() {
        let h = convex_hull(&[
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [2.0, 2.0],
            [1.0, 1.0],
            [0.0, 2.0],
        ]);
        assert_eq!(h, vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]);
    }

    #[test]
    fn ring_membership() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!(inside_ring([0.5, 0.5], &sq));
        assert!(!inside_ring([1.5, 0.5], &sq));
        assert!(!inside_ring([0.5, -0.5], &sq));
        assert_eq!(signed_area2(&sq), 2.0);
    }
}
