//! Critical distances derived by hand.

mod common;

use cagecheck::cage::Placement;
use common::*;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

fn only_set(s: &cagecheck::solve::PlanarSolution) -> (f64, f64) {
    let sets = s.map.cage_sets();
    assert_eq!(
        sets.len(),
        1,
        "expected one cage set, got {:?}",
        critical_distances(s)
    );
    (sets[0].critical_distance, sets[0].tightest.separation())
}

/// I-beam (flange width W, web w, flange thickness t): fingers either side
/// of the web escape when one leaves its pocket and passes a flange corner
/// while the other stays in its pocket, at √(((W+w)/2)² + t²), or when both
/// leave their pockets, at W. The tightest grasp squeezes the web: w.
#[test]
fn i_beam_critical_distance() {
    for (wf, w, t, h) in [
        (4.0, 1.0, 0.5, 3.0),
        (3.0, 0.4, 0.2, 2.0),
        (2.0, 0.2, 1.8, 4.6),
    ] {
        let s = solve(&i_beam(wf, w, t, h), 0.0);
        let expected = (((wf + w) / 2.0f64).powi(2) + t * t).sqrt().min(wf);
        let (d, tight) = only_set(&s);
        assert!(
            close(d, expected),
            "I-beam {wf} {w} {t} {h}: {d} vs {expected}"
        );
        assert!(close(tight, w));
        let x = Placement {
            a: [-(w / 2.0 + wf / 2.0) / 2.0, 0.0],
            b: [(w / 2.0 + wf / 2.0) / 2.0, 0.0],
        };
        let q = s.map.query(&x).unwrap();
        assert!(q.caged && q.cage_set == Some(0) && close(q.critical_distance, expected));
    }
}

/// U open upwards (outer half-width l, cavity half-width c, bottom b):
/// a finger in the cavity and one below are freed when the lower one rounds
/// a bottom corner while the upper one waits at the cavity's corner,
/// √((l−c)² + b²), unless the cavity is so shallow that leaving it from
/// the top (at least the height h) is cheaper.
#[test]
fn u_shape_critical_distance() {
    for (l, c, b, h) in [
        (2.0, 1.0, 0.5, 3.0),
        (1.5, 1.2, 0.1, 0.8),
        (3.0, 1.0, 0.5, 1.2),
    ] {
        let s = solve(&u_shape(l, c, b, h), 0.0);
        let expected = ((l - c).powi(2) + b * b).sqrt().min(h);
        let (d, tight) = only_set(&s);
        assert!(close(d, expected), "U {l} {c} {b} {h}: {d} vs {expected}");
        assert!(close(tight, b));
    }
}

/// Round fingers of radius r on the U: the lower centre must go round the
/// corner's arc of radius r about (l, 0) while the upper centre waits at the
/// shrunk cavity's corner q = (c − r, b + r); the farthest arc point from q
/// is |(l, 0) − q| + r away.
#[test]
fn u_shape_round_fingers_bracket_the_exact_value() {
    let (l, c, b, h) = (2.0, 1.0, 0.5, 3.0);
    for r in [0.02, 0.1] {
        let s = solve(&u_shape(l, c, b, h), r);
        let exact = ((l - c + r).powi(2) + (b + r).powi(2)).sqrt() + r;
        let sets = s.map.cage_sets();
        assert_eq!(sets.len(), 1);
        let bracket = s.brackets.as_ref().unwrap()[0];
        let upper = bracket.upper.expect("the cage survives the larger object");
        assert!(
            bracket.lower <= exact + 1e-12 && exact <= upper + 1e-12,
            "r = {r}: {exact} not in [{}, {upper}]",
            bracket.lower
        );
        // Chord tolerance 1e-4 of the size 4: the bracket is that tight.
        assert!(
            upper - bracket.lower < 4e-3,
            "bracket too wide: {bracket:?}"
        );
        assert!(
            close(sets[0].tightest.separation(), b + 2.0 * r)
                || (sets[0].tightest.separation() - (b + 2.0 * r)).abs() < 1e-3
        );
    }
}

/// A convex object cages nothing: every placement's critical distance is
/// its separation.
#[test]
fn convex_polygon_has_no_cage() {
    let hexagon: Vec<[f64; 2]> = (0..6)
        .map(|k| {
            let t = k as f64 * std::f64::consts::TAU / 6.0;
            [t.cos(), t.sin()]
        })
        .collect();
    let s = solve(&vec![hexagon], 0.0);
    assert!(s.map.cage_sets().is_empty());
    for (a, b) in [
        ([-1.5, 0.0], [1.5, 0.0]),
        ([0.0, 1.2], [0.0, -1.2]),
        ([2.0, 2.0], [-0.95, 0.1]),
    ] {
        let q = s.map.query(&Placement { a, b }).unwrap();
        assert!(!q.caged);
        assert!(close(q.critical_distance, q.separation));
    }
}

/// A finger inside a hole can never leave (docs/NOTES.md, note 6): infinite critical
/// distance, with one finger or both inside.
#[test]
fn hole_shuts_fingers_in() {
    let s = solve(&square_ring(1.0, 0.5), 0.0);
    for (a, b) in [([0.0, 0.0], [2.0, 0.0]), ([0.1, 0.1], [-0.2, 0.3])] {
        let q = s.map.query(&Placement { a, b }).unwrap();
        assert!(q.caged && q.critical_distance.is_infinite(), "{q:?}");
        assert!(q.cage_set.is_some());
    }
    let infinite = s
        .map
        .cage_sets()
        .iter()
        .filter(|c| c.critical_distance.is_infinite())
        .count();
    assert_eq!(infinite, 2, "both-inside and one-inside-one-outside");
    // The two fingers across the wall: tightest separation is the wall, 0.5.
    let across = s
        .map
        .cage_sets()
        .iter()
        .find(|c| c.tightest.separation() > 0.0)
        .unwrap();
    assert!(close(across.tightest.separation(), 0.5));
    assert!(s
        .map
        .escape_path(&Placement {
            a: [0.0, 0.0],
            b: [2.0, 0.0]
        })
        .is_err());
}

/// Escape paths: start at the placement, end with the fingers together,
/// largest separation equal to the critical distance, every straight move
/// collision-free (checked independently by sampling).
#[test]
fn escape_paths_are_real_and_critical() {
    let rings = i_beam(4.0, 1.0, 0.5, 3.0);
    let s = solve(&rings, 0.0);
    for (a, b) in [
        ([-1.0, 0.0], [1.0, 0.0]),
        ([-1.9, -0.9], [1.9, 0.9]),
        ([-3.0, 0.0], [0.0, 2.0]),
        ([-9.0, 0.0], [9.0, 1.0]),
    ] {
        let x = Placement { a, b };
        let q = s.map.query(&x).unwrap();
        let path = s.map.escape_path(&x).unwrap();
        assert_eq!(path.waypoints[0], x);
        let last = path.waypoints.last().unwrap();
        assert_eq!(last.a, last.b);
        assert!(
            close(path.max_separation, q.critical_distance),
            "{} vs {}",
            path.max_separation,
            q.critical_distance
        );
        for w in path.waypoints.windows(2) {
            for k in 0..=200 {
                let t = k as f64 / 200.0;
                for (p, q) in [(w[0].a, w[1].a), (w[0].b, w[1].b)] {
                    let m = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
                    assert!(
                        !inside(&rings, m) || on_boundary(&rings, m),
                        "path enters the object at {m:?}"
                    );
                }
                let sep = {
                    let a = [
                        w[0].a[0] + t * (w[1].a[0] - w[0].a[0]),
                        w[0].a[1] + t * (w[1].a[1] - w[0].a[1]),
                    ];
                    let b = [
                        w[0].b[0] + t * (w[1].b[0] - w[0].b[0]),
                        w[0].b[1] + t * (w[1].b[1] - w[0].b[1]),
                    ];
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
                };
                assert!(sep <= path.max_separation + 1e-9);
            }
        }
    }
}

fn on_boundary(rings: &Rings, p: [f64; 2]) -> bool {
    !segment_clear(rings, p, p, 1e-9)
}
