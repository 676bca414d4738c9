//! Polygonal objects: rings checked, cleaned, oriented and nested; grown by
//! a finger radius.
//!
//! Rings follow the even-odd rule: a ring inside an odd number of other
//! rings bounds a hole. Separate outer rings are separate components moving
//! as one rigid body. Rings may not touch or cross, themselves or each other,
//! so the object's interior is an open set whose closure's complement is the
//! free space, and every free region is wider than a point.

use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::float::overlay::FloatOverlay;

use super::Fit;
use crate::geometry::{
    convex_hull, inside_ring, orient, segments_meet, signed_area2, Aabb, Point, MAX_COORDINATE,
};

/// What is wrong with a polygonal object. Ring and vertex indices count from
/// 0 in the order given in the input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PolygonError {
    #[error("the object has no rings")]
    Empty,
    #[error("ring {ring} vertex {vertex} has a non-finite coordinate {point:?}")]
    NonFinite {
        ring: usize,
        vertex: usize,
        point: [f64; 2],
    },
    #[error("ring {ring} vertex {vertex} {point:?} lies beyond ±1e100, too far out for the geometry's products")]
    OutOfRange {
        ring: usize,
        vertex: usize,
        point: [f64; 2],
    },
    #[error("ring {ring} has {distinct} distinct vertices; a ring needs at least 3")]
    TooFewVertices { ring: usize, distinct: usize },
    #[error("ring {ring} has zero area: all its vertices are collinear")]
    ZeroArea { ring: usize },
    #[error(
        "ring {ring} doubles back on itself at vertex {vertex} {point:?} (a zero-width spike)"
    )]
    Spike {
        ring: usize,
        vertex: usize,
        point: [f64; 2],
    },
    #[error(
        "ring {ring} intersects itself: edge {e1} (vertices {e1}-{e1n}) meets edge {e2} (vertices {e2}-{e2n})"
    )]
    SelfIntersecting {
        ring: usize,
        e1: usize,
        e1n: usize,
        e2: usize,
        e2n: usize,
    },
    #[error(
        "rings {r1} and {r2} touch or cross: edge {e1} of ring {r1} (vertices {e1}-{e1n}) meets edge {e2} of ring {r2} (vertices {e2}-{e2n})"
    )]
    RingsMeet {
        r1: usize,
        e1: usize,
        e1n: usize,
        r2: usize,
        e2: usize,
        e2n: usize,
    },
    #[error("finger radius {0} must be finite and at least 0")]
    BadRadius(f64),
    #[error("growing the object by the finger radius failed: {0}")]
    Grow(String),
}

/// A validated polygonal object.
#[derive(Clone, Debug)]
pub struct PolygonalObject {
    /// Cleaned rings: no repeated or collinear vertices; solid-bounding rings
    /// counter-clockwise, hole-bounding rings clockwise.
    rings: Vec<Vec<Point<2>>>,
}

/// One input ring after cleaning, with each kept vertex's input index.
struct Cleaned {
    points: Vec<Point<2>>,
    source: Vec<usize>,
}

fn clean_ring(ring_index: usize, ring: &[Point<2>]) -> Result<Cleaned, PolygonError> {
    for (v, &p) in ring.iter().enumerate() {
        if !crate::geometry::is_finite(p) {
            return Err(PolygonError::NonFinite {
                ring: ring_index,
                vertex: v,
                point: p,
            });
        }
        if p.iter().any(|c| c.abs() > MAX_COORDINATE) {
            return Err(PolygonError::OutOfRange {
                ring: ring_index,
                vertex: v,
                point: p,
            });
        }
    }
    let mut pts: Vec<(Point<2>, usize)> = ring.iter().copied().zip(0..).collect();
    pts.dedup_by(|b, a| a.0 == b.0);
    while pts.len() > 1 && pts[0].0 == pts[pts.len() - 1].0 {
        pts.pop();
    }
    let mut distinct: Vec<Point<2>> = pts.iter().map(|p| p.0).collect();
    distinct.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    distinct.dedup();
    if distinct.len() < 3 {
        return Err(PolygonError::TooFewVertices {
            ring: ring_index,
            distinct: distinct.len(),
        });
    }
    if convex_hull(&distinct).len() < 3 {
        return Err(PolygonError::ZeroArea { ring: ring_index });
    }
    // Drop collinear vertices lying between their neighbours until none is
    // left; a collinear vertex that is not between them is a spike.
    loop {
        let n = pts.len();
        let mut removed = false;
        let mut i = 0;
        while i < pts.len() && pts.len() >= 3 {
            let n_now = pts.len();
            let prev = pts[(i + n_now - 1) % n_now].0;
            let (cur, src) = pts[i];
            let next = pts[(i + 1) % n_now].0;
            if orient(prev, cur, next) == 0.0 {
                let between = (cur[0] - prev[0]) * (next[0] - cur[0])
                    + (cur[1] - prev[1]) * (next[1] - cur[1])
                    > 0.0;
                if !between {
                    return Err(PolygonError::Spike {
                        ring: ring_index,
                        vertex: src,
                        point: cur,
                    });
                }
                pts.remove(i);
                removed = true;
            } else {
                i += 1;
            }
        }
        if !removed || pts.len() == n {
            break;
        }
    }
    // A ring of positive hull area keeps at least 3 vertices here; a zero
    // signed area can only come from a self-intersection, reported later.
    if pts.len() < 3 {
        return Err(PolygonError::ZeroArea { ring: ring_index });
    }
    Ok(Cleaned {
        points: pts.iter().map(|p| p.0).collect(),
        source: pts.iter().map(|p| p.1).collect(),
    })
}

/// Checks that no two non-adjacent edges of the cleaned rings share a point.
fn check_crossings(rings: &[Cleaned]) -> Result<(), PolygonError> {
    struct Edge {
        ring: usize,
        index: usize,
        a: Point<2>,
        b: Point<2>,
        lo: f64,
        hi: f64,
    }
    let mut edges: Vec<Edge> = Vec::new();
    for (r, ring) in rings.iter().enumerate() {
        let n = ring.points.len();
        for i in 0..n {
            let a = ring.points[i];
            let b = ring.points[(i + 1) % n];
            edges.push(Edge {
                ring: r,
                index: i,
                a,
                b,
                lo: a[0].min(b[0]),
                hi: a[0].max(b[0]),
            });
        }
    }
    edges.sort_by(|x, y| x.lo.total_cmp(&y.lo));
    let endpoints = |e: &Edge| {
        let ring = &rings[e.ring];
        let n = ring.points.len();
        (ring.source[e.index], ring.source[(e.index + 1) % n])
    };
    for i in 0..edges.len() {
        let e = &edges[i];
        let (ylo, yhi) = (e.a[1].min(e.b[1]), e.a[1].max(e.b[1]));
        for f in edges[i + 1..].iter().take_while(|f| f.lo <= e.hi) {
            if f.a[1].min(f.b[1]) > yhi || f.a[1].max(f.b[1]) < ylo {
                continue;
            }
            if e.ring == f.ring {
                let n = rings[e.ring].points.len();
                let adjacent = (e.index + 1) % n == f.index || (f.index + 1) % n == e.index;
                if adjacent {
                    // Sharing their common vertex only is fine; after
                    // cleaning they cannot overlap further, unless n == 3.
                    continue;
                }
            }
            if segments_meet(e.a, e.b, f.a, f.b) {
                let (e1, e1n) = endpoints(e);
                let (e2, e2n) = endpoints(f);
                return Err(if e.ring == f.ring {
                    let (x, y) = if e1 <= e2 {
                        ((e1, e1n), (e2, e2n))
                    } else {
                        ((e2, e2n), (e1, e1n))
                    };
                    PolygonError::SelfIntersecting {
                        ring: e.ring,
                        e1: x.0,
                        e1n: x.1,
                        e2: y.0,
                        e2n: y.1,
                    }
                } else {
                    let (x, y) = if e.ring < f.ring {
                        ((e.ring, e1, e1n), (f.ring, e2, e2n))
                    } else {
                        ((f.ring, e2, e2n), (e.ring, e1, e1n))
                    };
                    PolygonError::RingsMeet {
                        r1: x.0,
                        e1: x.1,
                        e1n: x.2,
                        r2: y.0,
                        e2: y.1,
                        e2n: y.2,
                    }
                });
            }
        }
    }
    Ok(())
}

impl PolygonalObject {
    /// Validates and cleans rings given in any orientation.
    ///
    /// Accepts repeated consecutive vertices and collinear vertices (they are
    /// removed). Rejects, naming the ring and vertices: non-finite
    /// coordinates, fewer than 3 distinct vertices, zero area, spikes, a ring
    /// meeting itself, two rings touching or crossing.
    pub fn new(rings: &[Vec<Point<2>>]) -> Result<Self, PolygonError> {
        if rings.is_empty() {
            return Err(PolygonError::Empty);
        }
        let cleaned = rings
            .iter()
            .enumerate()
            .map(|(i, r)| clean_ring(i, r))
            .collect::<Result<Vec<_>, _>>()?;
        check_crossings(&cleaned)?;
        let mut out: Vec<Vec<Point<2>>> = cleaned.into_iter().map(|c| c.points).collect();
        let depths: Vec<usize> = (0..out.len())
            .map(|i| {
                (0..out.len())
                    .filter(|&j| j != i && inside_ring(out[i][0], &out[j]))
                    .count()
            })
            .collect();
        for (ring, depth) in out.iter_mut().zip(depths) {
            let ccw = signed_area2(ring) > 0.0;
            if ccw != (depth % 2 == 0) {
                ring.reverse();
            }
        }
        Ok(PolygonalObject { rings: out })
    }

    /// The cleaned, oriented rings.
    pub fn rings(&self) -> &[Vec<Point<2>>] {
        &self.rings
    }

    /// Total vertex count.
    pub fn vertex_count(&self) -> usize {
        self.rings.iter().map(Vec::len).sum()
    }

    /// Bounding box of all rings.
    pub fn bounds(&self) -> Aabb<2> {
        Aabb::of_points(self.rings.iter().flatten().copied())
            .expect("validated object has vertices")
    }

    /// True when `p` lies in the object's open interior (even-odd over all
    /// rings). Points on a ring count as outside.
    pub fn contains(&self, p: Point<2>) -> bool {
        self.rings.iter().filter(|r| inside_ring(p, r)).count() % 2 == 1
    }

    /// The object grown by a disc of `radius` (its Minkowski sum), with the
    /// disc replaced by a regular polygon of `sides` sides: inscribed in the
    /// disc (`Fit::Inscribed`, a subset of the exact sum) or circumscribed
    /// about it (`Fit::Circumscribed`, a superset).
    ///
    /// The union is computed by `i_overlay` on a 64-bit integer grid, which
    /// rounds vertices by about 1e-15 of the object's size.
    pub fn grown(&self, radius: f64, sides: usize, fit: Fit) -> Result<Self, PolygonError> {
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(PolygonError::BadRadius(radius));
        }
        if radius == 0.0 {
            return Ok(self.clone());
        }
        let sides = sides.max(3);
        let step = std::f64::consts::TAU / sides as f64;
        let reach = match fit {
            Fit::Inscribed => radius,
            Fit::Circumscribed => radius / (step / 2.0).cos(),
        };
        let disc: Vec<Point<2>> = (0..sides)
            .map(|k| {
                let t = k as f64 * step;
                [reach * t.cos(), reach * t.sin()]
            })
            .collect();
        let mut contours: Vec<Vec<Point<2>>> = self.rings.clone();
        for ring in &self.rings {
            let n = ring.len();
            for i in 0..n {
                let (a, b) = (ring[i], ring[(i + 1) % n]);
                let pts: Vec<Point<2>> = disc
                    .iter()
                    .flat_map(|d| [[a[0] + d[0], a[1] + d[1]], [b[0] + d[0], b[1] + d[1]]])
                    .collect();
                contours.push(convex_hull(&pts));
            }
        }
        let shapes = FloatOverlay::<Point<2>, i64>::from_subj(&contours)
            .overlay(OverlayRule::Subject, FillRule::NonZero);
        let rings: Vec<Vec<Point<2>>> = shapes.into_iter().flatten().collect();
        PolygonalObject::new(&rings).map_err(|e| PolygonError::Grow(e.to_string()))
    }
}

/// The number of polygon sides whose inscribed chords stay within
/// `tolerance` of a circle of `radius` (sagitta r(1 − cos(π/k)) ≤ tolerance).
pub fn sides_for_tolerance(radius: f64, tolerance: f64) -> usize {
    if radius <= 0.0 || tolerance >= radius {
        return 8;
    }
    let half = (1.0 - tolerance / radius).acos();
    ((std::f64::consts::PI / half).ceil() as usize).max(8)
}

/// A star-shaped polygon of `n` vertices, evenly spaced in angle, at radii
/// in [0.5, 1) scrambled by `seed`: a test shape with many cage sets.
#[cfg(test)]
pub(crate) fn scrambled_star(n: usize, seed: u64) -> Vec<Point<2>> {
    (0..n)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            let h = ((k as f64 + 0.5) * (12.9898 + seed as f64)).sin() * 43_758.545;
            let r = 0.5 + 0.5 * (h - h.floor());
            [r * t.cos(), r * t.sin()]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cleans_repeats_and_collinear_vertices() {
        let o = PolygonalObject::new(&[vec![
            [0.0, 0.0],
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [0.0, 1.0],
        ]])
        .unwrap();
        assert_eq!(o.rings()[0].len(), 4);
        assert!(signed_area2(&o.rings()[0]) > 0.0);
    }

    #[test]
    fn orients_holes_clockwise() {
        let outer = vec![[0.0, 0.0], [0.0, 4.0], [4.0, 4.0], [4.0, 0.0]];
        let hole = vec![[1.0, 1.0], [3.0, 1.0], [3.0, 3.0], [1.0, 3.0]];
        let o = PolygonalObject::new(&[outer, hole]).unwrap();
        assert!(signed_area2(&o.rings()[0]) > 0.0);
        assert!(signed_area2(&o.rings()[1]) < 0.0);
        assert!(o.contains([0.5, 0.5]));
        assert!(!o.contains([2.0, 2.0]));
    }

    #[test]
    fn growing_a_square_brackets_the_exact_area() {
        let sq =
            PolygonalObject::new(&[vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]]).unwrap();
        let r = 0.1;
        let exact = 1.0 + 4.0 * r + std::f64::consts::PI * r * r;
        let area =
            |o: &PolygonalObject| o.rings().iter().map(|r| signed_area2(r) / 2.0).sum::<f64>();
        let inner = sq.grown(r, 64, Fit::Inscribed).unwrap();
        let outer = sq.grown(r, 64, Fit::Circumscribed).unwrap();
        assert!(
            area(&inner) < exact && exact < area(&outer),
            "{} {} {}",
            area(&inner),
            exact,
            area(&outer)
        );
        assert!(area(&outer) - area(&inner) < 1e-3);
    }
}
