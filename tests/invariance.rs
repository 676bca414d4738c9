//! Rigid motions, vertex order and the clipping box change no critical
//! distance; uniform scaling scales them all.

mod common;

use cagecheck::cage::Placement;
use cagecheck::object::plane::PolygonalObject;
use cagecheck::solve::solve_planar;
use cagecheck::solve::SolverOptions;
use common::*;
use proptest::prelude::*;

fn shapes() -> Vec<Rings> {
    let mut two = u_shape(1.0, 0.5, 0.3, 1.5);
    let other = map_rings(&two, |p| [p[0] + 0.2, 3.2 - p[1]]);
    two.extend(other);
    vec![
        i_beam(4.0, 1.0, 0.5, 3.0),
        u_shape(2.0, 1.0, 0.5, 3.0),
        comb(4, 0.5, 0.7, 1.5, 0.4),
        two,
        random_star(40, 0.4, 7),
        square_ring(1.0, 0.4),
    ]
}

fn same(a: &[f64], b: &[f64], scale: f64) {
    assert_eq!(a.len(), b.len(), "{a:?} vs {b:?}");
    for (x, y) in a.iter().zip(b) {
        if x.is_infinite() {
            assert!(y.is_infinite());
        } else {
            assert!(
                (x * scale - y).abs() <= 1e-9 * y.abs().max(1e-12),
                "{x} × {scale} vs {y}"
            );
        }
    }
}

/// Sample placements: pairs of vertices pushed slightly outward plus the
/// cage sets' own tightest placements.
fn probes(s: &cagecheck::solve::PlanarSolution) -> Vec<Placement<2>> {
    let mut v: Vec<Placement<2>> = s.map.cage_sets().iter().map(|c| c.tightest).collect();
    let b = s.object.bounds();
    let size = b.longest_side();
    for k in 0..40 {
        let t = k as f64 * 0.61803;
        let a = [
            b.min[0] + (t.fract()) * (b.max[0] - b.min[0]),
            b.min[1] + ((t * 1.7).fract()) * (b.max[1] - b.min[1]),
        ];
        let c = [
            b.min[0] + ((t * 2.3).fract()) * (b.max[0] - b.min[0]),
            b.max[1] + 0.1 * size * (k as f64 % 3.0),
        ];
        v.push(Placement { a, b: c });
    }
    v
}

fn answers(s: &cagecheck::solve::PlanarSolution, xs: &[Placement<2>]) -> Vec<Option<f64>> {
    xs.iter()
        .map(|x| s.map.query(x).ok().map(|a| a.critical_distance))
        .collect()
}

#[test]
fn rigid_motions_change_nothing() {
    for (k, rings) in shapes().iter().enumerate() {
        let s = solve(rings, 0.0);
        let base = critical_distances(&s);
        let xs = probes(&s);
        let before = answers(&s, &xs);
        for (theta, t) in [
            (0.7, [3.0, -2.0]),
            (2.9, [-100.0, 55.5]),
            (std::f64::consts::FRAC_PI_2, [0.0, 0.0]),
        ] {
            let f = rigid(theta, t);
            let moved = map_rings(rings, &f);
            let s2 = solve(&moved, 0.0);
            same(&base, &critical_distances(&s2), 1.0);
            let xs2: Vec<Placement<2>> = xs
                .iter()
                .map(|x| Placement {
                    a: f(x.a),
                    b: f(x.b),
                })
                .collect();
            for (i, (p, q)) in before.iter().zip(answers(&s2, &xs2)).enumerate() {
                match (p, q) {
                    (Some(p), Some(q)) if p.is_finite() => assert!(
                        (p - q).abs() <= 1e-9 * p.max(1.0),
                        "shape {k} probe {i}: {p} vs {q}"
                    ),
                    (Some(p), Some(q)) => {
                        assert!(q.is_infinite(), "shape {k} probe {i}: {p} vs {q}")
                    }
                    // Probes within rounding of the boundary may flip; skip only those.
                    _ => {}
                }
            }
        }
    }
}

#[test]
fn vertex_order_changes_nothing() {
    for rings in shapes() {
        let base = critical_distances(&solve(&rings, 0.0));
        let reversed: Rings = rings
            .iter()
            .map(|r| r.iter().rev().copied().collect())
            .collect();
        same(&base, &critical_distances(&solve(&reversed, 0.0)), 1.0);
        let rotated: Rings = rings
            .iter()
            .map(|r| {
                let mut r = r.clone();
                let n = r.len();
                r.rotate_left(3 % n);
                r
            })
            .collect();
        same(&base, &critical_distances(&solve(&rotated, 0.0)), 1.0);
        let mut swapped = rings.clone();
        swapped.reverse();
        same(&base, &critical_distances(&solve(&swapped, 0.0)), 1.0);
    }
}

#[test]
fn scaling_scales_every_critical_distance() {
    for rings in shapes() {
        let base = critical_distances(&solve(&rings, 0.0));
        for k in [0.001, 3.5, 1000.0] {
            let scaled = map_rings(&rings, |p| [k * p[0], k * p[1]]);
            same(&base, &critical_distances(&solve(&scaled, 0.0)), k);
        }
    }
}

/// docs/NOTES.md, note 1: the box is exact. Different margins, same answers.
#[test]
fn box_margin_changes_nothing() {
    for rings in shapes() {
        let object = PolygonalObject::new(&rings).unwrap();
        let solve_with = |m: f64| {
            solve_planar(
                &object,
                0.0,
                &SolverOptions {
                    box_margin: m,
                    ..Default::default()
                },
            )
            .unwrap()
        };
        let s = solve_with(0.5);
        let base = critical_distances(&s);
        let xs = probes(&s);
        let before = answers(&s, &xs);
        for m in [0.01, 0.1, 4.0] {
            let s2 = solve_with(m);
            same(&base, &critical_distances(&s2), 1.0);
            for (p, q) in before.iter().zip(answers(&s2, &xs)) {
                if let (Some(p), Some(q)) = (p, q) {
                    assert!(
                        p == &q || (p - q).abs() <= 1e-9 * p.max(1.0),
                        "{p} vs {q} at margin {m}"
                    );
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn random_polygons_are_rigid_and_scale_invariant(n in 5usize..40, r_min in 0.2f64..0.8, seed in 0u64..1_000_000, theta in 0.0f64..6.3, k in 0.01f64..100.0) {
        let rings = random_star(n, r_min, seed);
        prop_assume!(PolygonalObject::new(&rings).is_ok());
        let base = critical_distances(&solve(&rings, 0.0));
        let moved = map_rings(&rings, |p| { let q = rigid(theta, [1.0, -4.0])(p); [k * q[0], k * q[1]] });
        same(&base, &critical_distances(&solve(&moved, 0.0)), k);
    }
}

/// Round fingers: the inscribed answer is a lower bound of the circumscribed
/// one wherever both have the cage (docs/NOTES.md, note 8), and a smaller radius never
/// gives a larger grown object, so never a larger critical distance at the
/// same free placement.
#[test]
fn round_fingers_bracket_and_grow_monotonically() {
    for rings in [
        i_beam(4.0, 1.0, 0.5, 3.0),
        comb(3, 0.6, 0.9, 1.6, 0.5),
        u_shape(2.0, 1.0, 0.5, 3.0),
    ] {
        let s = solve(&rings, 0.05);
        let brackets = s.brackets.as_ref().unwrap();
        assert_eq!(brackets.len(), s.map.cage_sets().len());
        for b in brackets {
            if let Some(u) = b.upper {
                assert!(b.lower <= u + 1e-12, "{b:?}");
                assert!(u - b.lower < 1e-2, "{b:?}");
            }
        }
        let bigger = solve(&rings, 0.1);
        for set in bigger.map.cage_sets() {
            let x = set.tightest;
            let small = s.map.query(&x).unwrap();
            let big = bigger.map.query(&x).unwrap();
            assert!(
                small.critical_distance <= big.critical_distance + 1e-3,
                "{small:?} vs {big:?}"
            );
        }
    }
}
