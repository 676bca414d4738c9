//! The winding number of a closed surface by counting a segment's signed
//! crossings.
//!
//! For a 2-cycle of triangles (every edge used as often in each direction),
//! the winding number of a point p off the surface is the signed number of
//! times a segment from p to a point q beyond the surface's box crosses it:
//! +1 leaving through a triangle's outer side, −1 entering. With the
//! triangles' boxes in an R-tree that costs a few box tests and the
//! triangles along one segment, against a solid angle per triangle for the
//! sum. Each crossing is decided by exact orientation predicates on p, q
//! and the triangle; a segment through an edge or a vertex, or from a point
//! on a triangle, makes the count unclear, and another direction is tried. A surface that is not exactly a 2-cycle (by its vertices'
//! coordinates) is never counted.

use std::collections::HashMap;
use std::fmt;

use crate::free_space::BoxIndex;
use crate::geometry::{collinear, distance, orient3d, segment_meets_triangle, Aabb, Point};

/// Directions tried in turn, skew to the axes and to each other, so that a
/// mesh's axis-aligned or symmetric features seldom lie along one.
const DIRECTIONS: [Point<3>; 3] = [
    [0.9131, 0.3517, 0.2053],
    [-0.2749, 0.8867, 0.3718],
    [0.3301, -0.4283, 0.8413],
];

/// A closed surface's triangles, indexed for segment crossings.
#[derive(Clone)]
pub struct Crossings {
    triangles: Vec<[Point<3>; 3]>,
    index: BoxIndex<3>,
    /// The centre of the triangles' box and its diagonal's length.
    centre: Point<3>,
    diagonal: f64,
    /// Every edge used as often in each direction.
    cycle: bool,
}

impl fmt::Debug for Crossings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Crossings")
            .field("triangles", &self.triangles.len())
            .field("cycle", &self.cycle)
            .finish()
    }
}

/// How a segment meets one triangle.
enum Crossing {
    None,
    /// From the side opposite the counter-clockwise normal to its side.
    Out,
    In,
    /// Through an edge or a vertex, or from a point on the triangle.
    Unclear,
}

impl Crossings {
    /// The index of `triangles` (counter-clockwise seen from the side they
    /// face).
    pub fn new(triangles: Vec<[Point<3>; 3]>) -> Self {
        let bounds = Aabb::of_points(triangles.iter().flatten().copied()).unwrap_or(Aabb {
            min: [0.0; 3],
            max: [0.0; 3],
        });
        // Grown well past the rounding of the R-tree's slab tests.
        let margin = 1e-9 * bounds.longest_side();
        let index = BoxIndex::new(triangles.iter().map(|t| {
            Aabb::of_points(t.iter().copied())
                .expect("three points")
                .expanded(margin)
        }));
        let cycle = is_cycle(&triangles);
        Crossings {
            triangles,
            index,
            centre: std::array::from_fn(|k| 0.5 * (bounds.min[k] + bounds.max[k])),
            diagonal: distance(bounds.min, bounds.max),
            cycle,
        }
    }

    /// The winding number of `p`, counted along the first segment whose
    /// every crossing is clear; `None` when none is (`p` on the surface, or
    /// segments through edges) or the surface is not a 2-cycle.
    pub fn winding_number(&self, p: Point<3>) -> Option<i64> {
        if !self.cycle {
            return None;
        }
        // q lies farther than half the diagonal from the centre: outside
        // the box, where the winding number is 0.
        let reach = 2.0 * (distance(p, self.centre) + self.diagonal) + 1.0;
        DIRECTIONS.iter().find_map(|&d| {
            let q: Point<3> = std::array::from_fn(|k| p[k] + reach * d[k]);
            let along: Point<3> = std::array::from_fn(|k| q[k] - p[k]);
            let mut w = 0;
            for k in self.index.along(p, along) {
                match crossing(p, q, &self.triangles[k]) {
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

/// How the segment `p q` meets triangle `t`, exactly.
fn crossing(p: Point<3>, q: Point<3>, t: &[Point<3>; 3]) -> Crossing {
    let [a, b, c] = *t;
    // Positive behind the triangle (opposite its normal), negative in front.
    let (sp, sq) = (orient3d(a, b, c, p), orient3d(a, b, c, q));
    if sp == 0.0 {
        // p on the plane: on the surface if in the triangle. A triangle of
        // no area has no solid angle (a segment through it meets its
        // neighbours' edges).
        return if !collinear(a, b, c) && segment_meets_triangle(p, q, *t) {
            Crossing::Unclear
        } else {
            Crossing::None
        };
    }
    if sq == 0.0 {
        return Crossing::Unclear;
    }
    if (sp > 0.0) == (sq > 0.0) {
        return Crossing::None;
    }
    // The segment meets the plane at one point: inside the triangle when
    // it passes every edge on the same side.
    let sides = [
        orient3d(p, q, a, b),
        orient3d(p, q, b, c),
        orient3d(p, q, c, a),
    ];
    if sides.iter().any(|&s| s > 0.0) && sides.iter().any(|&s| s < 0.0) {
        return Crossing::None;
    }
    if sides.contains(&0.0) {
        return Crossing::Unclear;
    }
    if sp > 0.0 {
        Crossing::Out
    } else {
        Crossing::In
    }
}

/// Whether every edge of `triangles` is used as often in each direction,
/// its ends compared by their coordinates.
fn is_cycle(triangles: &[[Point<3>; 3]]) -> bool {
    let key = |p: Point<3>| p.map(f64::to_bits);
    let mut net: HashMap<([u64; 3], [u64; 3]), i64> = HashMap::with_capacity(3 * triangles.len());
    for t in triangles {
        for k in 0..3 {
            let (u, v) = (key(t[k]), key(t[(k + 1) % 3]));
            let (edge, s) = if u < v { ((u, v), 1) } else { ((v, u), -1) };
            *net.entry(edge).or_insert(0) += s;
        }
    }
    net.values().all(|&n| n == 0)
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
        // A face missing: not a 2-cycle, never counted.
        let open: Vec<_> = cube().into_iter().skip(1).collect();
        assert_eq!(Crossings::new(open).winding_number([0.5, 0.5, 0.5]), None);
    }
}
