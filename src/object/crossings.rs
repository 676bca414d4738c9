//! The winding number of a closed surface by counting a ray's signed
//! crossings.
//!
//! For a 2-cycle of triangles (every edge used as often in each direction,
//! as a polyhedral object's triangles and caps are), the winding number of
//! a point off the surface is the signed number of times any ray from it
//! crosses the surface: +1 leaving through a triangle's outer side, −1
//! entering. With the triangles' boxes in an R-tree that costs a few box
//! tests and the triangles along one ray, against a solid angle per
//! triangle for the sum. A crossing that rounding could misjudge (the ray
//! through an edge or a vertex, along a triangle's plane, or the point on
//! the surface) makes the count unclear, and another ray is tried.

use std::fmt;

use crate::free_space::BoxIndex;
use crate::geometry::{cross, dot, normalized, sub, Aabb, Point};

/// Rays tried in turn, skew to the axes and to each other, so that a mesh's
/// axis-aligned or symmetric features seldom lie along one.
const DIRECTIONS: [Point<3>; 3] = [
    [0.9131, 0.3517, 0.2053],
    [-0.2749, 0.8867, 0.3718],
    [0.3301, -0.4283, 0.8413],
];

/// A barycentric coordinate within this of 0 (beyond rounding) puts the
/// ray on an edge or a vertex.
const EDGE_MARGIN: f64 = 1e-9;

/// A closed surface's triangles, indexed for ray crossings.
#[derive(Clone)]
pub struct Crossings {
    triangles: Vec<[Point<3>; 3]>,
    index: BoxIndex<3>,
    /// Distances along the ray within which a crossing is unclear: 1e-9 of
    /// the surface's size.
    reach: f64,
}

impl fmt::Debug for Crossings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Crossings")
            .field("triangles", &self.triangles.len())
            .finish()
    }
}

/// How a ray meets one triangle.
enum Crossing {
    None,
    /// Through the side the counter-clockwise normal points to.
    Out,
    In,
    /// Too close to call in floating point.
    Unclear,
}

impl Crossings {
    /// The index of `triangles` (counter-clockwise seen from the side they
    /// face), which should form a 2-cycle.
    pub fn new(triangles: Vec<[Point<3>; 3]>) -> Self {
        let size =
            Aabb::of_points(triangles.iter().flatten().copied()).map_or(0.0, |b| b.longest_side());
        let reach = 1e-9 * size;
        let index = BoxIndex::new(triangles.iter().map(|t| {
            Aabb::of_points(t.iter().copied())
                .expect("three points")
                .expanded(reach)
        }));
        Crossings {
            triangles,
            index,
            reach,
        }
    }

    /// The winding number of `p`, counted along the first ray whose every
    /// crossing is clear; `None` when no ray's is (`p` on or within
    /// rounding of the surface, or rays through its edges).
    pub fn winding_number(&self, p: Point<3>) -> Option<i64> {
        DIRECTIONS.iter().find_map(|&d| {
            let d = normalized(d).expect("a nonzero direction");
            let mut w = 0;
            for k in self.index.along(p, d) {
                match crossing(p, d, &self.triangles[k], self.reach) {
                    Crossing::None => {}
                    Crossing::Out => w += 1,
                    Crossing::In => w -= 1,
                    Crossing::Unclear => return None,
                }
            }
            Some(w)
        })
    }
}

/// How the ray from `p` along the unit vector `d` meets triangle `t`
/// (Möller–Trumbore), with margins for the rounding of each quantity.
fn crossing(p: Point<3>, d: Point<3>, t: &[Point<3>; 3], reach: f64) -> Crossing {
    let [a, b, c] = *t;
    let (e1, e2) = (sub(b, a), sub(c, a));
    let n = cross(e1, e2);
    let area2 = dot(n, n).sqrt();
    if area2 == 0.0 {
        // No area: no solid angle, and a ray through it passes along the
        // edges of its neighbours.
        return Crossing::None;
    }
    let s = sub(p, a);
    let h = cross(d, e2);
    let det = dot(e1, h);
    let (ls, le1, le2) = (len(s), len(e1), len(e2));
    // Bounds on the rounding of the barycentric coordinates (`slack`) and
    // of the distance along the ray (`near`, with the tolerance), each
    // product's error a few ε of its factors' lengths, over |det|.
    let k = 64.0 * f64::EPSILON / det.abs();
    let slack = k * (ls + le1 + le2) * le1.max(le2);
    if slack.is_nan() || slack >= 1e-3 {
        // Along the plane (or nearly): unclear near it, missed elsewhere.
        let off = (dot(s, n) / area2).abs();
        return if off <= reach {
            Crossing::Unclear
        } else {
            Crossing::None
        };
    }
    let u = dot(s, h) / det;
    let q = cross(s, e1);
    let v = dot(d, q) / det;
    let w = 1.0 - u - v;
    let margin = EDGE_MARGIN + slack;
    if u < -margin || v < -margin || w < -margin {
        return Crossing::None;
    }
    let along = dot(e2, q) / det;
    let near = reach + k * le1 * le2 * (2.0 * ls + le1 + le2);
    if along < -near {
        return Crossing::None;
    }
    if along <= near || u <= margin || v <= margin || w <= margin {
        return Crossing::Unclear;
    }
    // det = −d · n: negative when the ray leaves through the outer side.
    if det < 0.0 {
        Crossing::Out
    } else {
        Crossing::In
    }
}

fn len(v: Point<3>) -> f64 {
    dot(v, v).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube's 12 triangles, counter-clockwise from outside.
    fn cube() -> Vec<[Point<3>; 3]> {
        let v = |i: usize| -> Point<3> { std::array::from_fn(|k| ((i >> k) & 1) as f64) };
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        quads
            .iter()
            .flat_map(|q| [[v(q[0]), v(q[1]), v(q[2])], [v(q[0]), v(q[2]), v(q[3])]])
            .collect()
    }

    #[test]
    fn a_cube_winds_once_inside_and_never_outside() {
        let c = Crossings::new(cube());
        assert_eq!(c.winding_number([0.5, 0.5, 0.5]), Some(1));
        // The centre's rays pass near no edge; so do those of these points.
        assert_eq!(c.winding_number([0.25, 0.7, 0.4]), Some(1));
        assert_eq!(c.winding_number([1.5, 0.5, 0.5]), Some(0));
        assert_eq!(c.winding_number([-0.5, 0.2, 0.9]), Some(0));
        // Inside out, and on the surface.
        let inverted: Vec<_> = cube().into_iter().map(|[a, b, c]| [a, c, b]).collect();
        assert_eq!(
            Crossings::new(inverted).winding_number([0.5, 0.5, 0.5]),
            Some(-1)
        );
        assert_eq!(c.winding_number([0.5, 0.5, 1.0]), None);
        assert_eq!(c.winding_number([1.0, 1.0, 0.3]), None);
    }
}
