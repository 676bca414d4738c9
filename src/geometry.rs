//! Small f64 vector helpers shared by both dimensions, and the planar
//! predicates and closest-point routines the 2-D stages use.
//!
//! Orientation tests go through `robust` (Shewchuk's adaptive predicates), so
//! every "does it cross / is it collinear" decision is exact for the input
//! coordinates.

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

/// Dot product.
pub fn dot<const D: usize>(a: Point<D>, b: Point<D>) -> f64 {
    (0..D).map(|i| a[i] * b[i]).sum()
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
