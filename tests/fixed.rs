//! Fixed-separation escape paths: every path found is checked against the
//! object with this file's own geometry (point-in-object and segment
//! clearance tests sharing no code with the solver); formations the
//! solver proves caged (squeezing or stretching, note 7) never get a path;
//! uncaged formations in narrow passages do.

mod common;

use cagecheck::cage::Placement;
use cagecheck::fixed::{
    escape_path, guided_escape_path, FixedPath, FixedPathError, FixedPathOptions,
};
use cagecheck::free_space::FreeSpace;
use cagecheck::solve::PlanarSolution;
use common::solid;
use common::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn bounds2(rings: &Rings) -> ([f64; 2], [f64; 2]) {
    let pts = rings.iter().flatten();
    let lo = pts
        .clone()
        .fold([f64::INFINITY; 2], |m, p| [m[0].min(p[0]), m[1].min(p[1])]);
    let hi = pts.fold([f64::NEG_INFINITY; 2], |m, p| {
        [m[0].max(p[0]), m[1].max(p[1])]
    });
    (lo, hi)
}

fn outside_box<const D: usize>(p: [f64; D], lo: [f64; D], hi: [f64; D]) -> bool {
    (0..D).any(|i| p[i] < lo[i] || p[i] > hi[i])
}

/// The path's promises, checked against the polygon itself: fixed
/// separation at every waypoint, short clear straight moves for each
/// finger, and an end with both fingers beyond the object's bounds.
fn check_planar(rings: &Rings, x: &Placement<2>, path: &FixedPath<2>, resolution: f64) {
    let d = x.separation();
    let w = &path.waypoints;
    assert_eq!(w[0], *x, "the path starts at the placement");
    for p in w {
        assert!(
            (p.separation() - d).abs() <= 1e-9 * d,
            "separation {} at a waypoint, started at {d}",
            p.separation()
        );
        assert!(
            !inside(rings, p.a) && !inside(rings, p.b),
            "finger in the object at {p:?}"
        );
    }
    for s in w.windows(2) {
        for (p, q) in [(s[0].a, s[1].a), (s[0].b, s[1].b)] {
            let len = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            assert!(len <= resolution * (1.0 + 1e-9), "a move of {len}");
            assert!(
                segment_clear(rings, p, q, 0.0),
                "the move {p:?} → {q:?} crosses the object"
            );
        }
    }
    let (lo, hi) = bounds2(rings);
    let last = w.last().expect("a path has waypoints");
    assert!(
        outside_box(last.a, lo, hi) && outside_box(last.b, lo, hi),
        "the path ends with a finger over the object: {last:?}"
    );
}

fn resolution_of(s: &PlanarSolution, o: &FixedPathOptions) -> f64 {
    o.resolution * s.map.space().bounds().longest_side()
}

#[test]
fn a_formation_leaves_a_c_lengthwise_through_its_narrow_mouth() {
    // The mouth is 0.6 wide and 0.5 deep; a formation of separation 1
    // inside the cavity can turn level with the mouth and slide out along
    // it, but only nearly level: its direction must stay within about
    // atan(0.6 / 0.5) of the x axis while both fingers are in the mouth.
    let rings = c_shape(-0.3, 0.3);
    let s = solve(&rings, 0.0);
    let o = FixedPathOptions::default();
    for (a, b) in [
        ([-0.5, -0.5], [0.2, 0.2]),
        ([-1.2, 1.0], [-1.2, 0.0]),
        ([0.0, -1.0], [1.0, -1.0]),
    ] {
        let x = Placement { a, b };
        let path = escape_path(s.map.space(), &x, &[], &o)
            .unwrap_or_else(|e| panic!("from {a:?} {b:?}: {e}"));
        check_planar(&rings, &x, &path, resolution_of(&s, &o));
    }
}

#[test]
fn the_same_seed_finds_the_same_path() {
    let rings = c_shape(-0.3, 0.3);
    let s = solve(&rings, 0.0);
    let x = Placement {
        a: [-0.5, -0.5],
        b: [0.2, 0.2],
    };
    let o = FixedPathOptions::default();
    let p = escape_path(s.map.space(), &x, &[], &o).expect("a path");
    let q = escape_path(s.map.space(), &x, &[], &o).expect("a path");
    assert_eq!(p.waypoints, q.waypoints);
    let other =
        escape_path(s.map.space(), &x, &[], &FixedPathOptions { seed: 1, ..o }).expect("a path");
    check_planar(&rings, &x, &other, resolution_of(&s, &o));
}

/// Random placements in the free space of `rings`: each one the solver
/// calls caged at its fixed separation (squeezing or stretching, by a
/// margin) must get no path, and every path found (guided by the
/// squeezing and stretching escape paths) must check out; returns how many
/// clearly uncaged placements got a path, and of how many.
fn consistent_with_the_solver(rings: &Rings, seed: u64, count: usize) -> (usize, usize) {
    let s = solve(rings, 0.0);
    let space = s.map.space();
    let o = FixedPathOptions {
        max_samples: 3_000,
        ..Default::default()
    };
    let res = resolution_of(&s, &o);
    let (lo, hi) = bounds2(rings);
    let pad = 0.3 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut point = || loop {
        let p = [
            rng.random_range(lo[0] - pad..hi[0] + pad),
            rng.random_range(lo[1] - pad..hi[1] + pad),
        ];
        if !inside(rings, p) {
            return p;
        }
    };
    let margin = 0.02 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let (mut free, mut found) = (0, 0);
    let mut tested = 0;
    while tested < count {
        let x = Placement {
            a: point(),
            b: point(),
        };
        let d = x.separation();
        let Ok(squeeze) = s.map.query(&x) else {
            continue;
        };
        let Ok(stretch) = s.stretch.query(space, &x) else {
            continue;
        };
        tested += 1;
        let squeeze_caged = d < squeeze.node_critical_distance - margin;
        let stretch_caged = d > stretch.node_critical_distance + margin;
        let clearly_free = d > squeeze.node_critical_distance + margin
            && d < stretch.node_critical_distance - margin;
        // The planner itself, guided as `guided_escape_path` guides it but
        // without its cage check: it must find nothing where the solver
        // says caged.
        let squeezing = s
            .map
            .escape_path(&x)
            .map(|p| p.waypoints)
            .unwrap_or_default();
        let stretching = s
            .stretch
            .escape_path(space, &x)
            .map(|p| p.waypoints)
            .unwrap_or_default();
        if squeeze.caged || stretch.caged {
            assert!(matches!(
                guided_escape_path(&s.map, &s.stretch, &x, &o),
                Err(FixedPathError::Caged { .. })
            ));
        }
        match escape_path(space, &x, &[&squeezing, &stretching], &o) {
            Ok(path) => {
                assert!(
                    !squeeze_caged && !stretch_caged,
                    "a fixed path from {x:?} (d = {d}), which the solver calls caged: δ*_ν = {}, σ*_ν = {}",
                    squeeze.node_critical_distance,
                    stretch.node_critical_distance
                );
                check_planar(rings, &x, &path, res);
                found += usize::from(clearly_free);
            }
            Err(FixedPathError::NotFound { .. }) => {}
            Err(e) => panic!("{x:?}: {e}"),
        }
        free += usize::from(clearly_free);
    }
    (found, free)
}

#[test]
fn caged_formations_get_no_path_and_free_ones_in_a_c_do() {
    let (found, free) = consistent_with_the_solver(&c_shape(-0.3, 0.3), 11, 60);
    assert!(free >= 10, "only {free} clearly free placements drawn");
    assert!(
        found * 10 >= free * 9,
        "paths for {found} of {free} clearly free placements"
    );
}

#[test]
fn caged_formations_get_no_path_in_an_i_beam_and_a_comb() {
    for (rings, seed) in [
        (i_beam(4.0, 1.0, 0.5, 3.0), 3),
        (comb(4, 0.4, 0.5, 1.5, 0.5), 5),
    ] {
        let (found, free) = consistent_with_the_solver(&rings, seed, 40);
        assert!(
            found * 10 >= free * 8,
            "paths for {found} of {free} clearly free placements"
        );
    }
}

#[test]
fn the_tightest_grasp_of_a_squeezing_cage_gets_no_path() {
    // Below δ* no motion keeping the separation at most [x] frees the
    // object (the I-beam's closed form is in tests/closed_form.rs), so none
    // at exactly [x] does.
    let s = solve(&i_beam(4.0, 1.0, 0.5, 3.0), 0.0);
    let set = s
        .map
        .cage_sets()
        .iter()
        .find(|c| c.depth() > 0.1)
        .expect("the I-beam has a deep cage set");
    let o = FixedPathOptions {
        max_samples: 4_000,
        ..Default::default()
    };
    assert!(matches!(
        escape_path(s.map.space(), &set.tightest, &[], &o),
        Err(FixedPathError::NotFound { samples: 4_000 })
    ));
}

#[test]
fn bad_placements_are_named() {
    let s = solve(&c_shape(-0.3, 0.3), 0.0);
    let o = FixedPathOptions::default();
    let inside = Placement {
        a: [1.75, 1.0],
        b: [0.0, 0.0],
    };
    assert!(matches!(
        escape_path(s.map.space(), &inside, &[], &o),
        Err(FixedPathError::Placement(_))
    ));
    let same = Placement {
        a: [0.0, 0.0],
        b: [0.0, 0.0],
    };
    assert_eq!(
        escape_path(s.map.space(), &same, &[], &o).unwrap_err(),
        FixedPathError::Coincident
    );
    let nan = Placement {
        a: [f64::NAN, 0.0],
        b: [0.0, 0.0],
    };
    assert!(matches!(
        escape_path(s.map.space(), &nan, &[], &o),
        Err(FixedPathError::Placement(_))
    ));
}

#[test]
fn a_formation_climbs_out_of_a_cup() {
    // Cup: outer [-1, 1]² × [0, 2], cavity [-0.6, 0.6]² × [0.4, 2]. A
    // formation of separation 0.5 lying across the floor is neither kind
    // of cage: it can rise out of the open top as it is.
    let mesh = solid::cup(1.0, 0.6, 0.4, 2.0);
    let tris = solid::triangles(&mesh);
    let s = solve3(&mesh);
    let o = FixedPathOptions::default();
    let x = Placement {
        a: [-0.25, 0.1, 0.6],
        b: [0.25, 0.0, 0.6],
    };
    let path = escape_path(s.map.space(), &x, &[], &o).expect("a path out of the cup");
    let d = x.separation();
    let res = o.resolution * s.map.space().bounds().longest_side();
    for p in &path.waypoints {
        assert!((p.separation() - d).abs() <= 1e-9 * d);
        assert!(!solid::inside(&tris, p.a) && !solid::inside(&tris, p.b));
    }
    for w in path.waypoints.windows(2) {
        for (p, q) in [(w[0].a, w[1].a), (w[0].b, w[1].b)] {
            assert!(cagecheck::geometry::distance(p, q) <= res * (1.0 + 1e-9));
            assert!(
                !solid::segment_crosses(&tris, p, q),
                "the move {p:?} → {q:?} crosses the cup"
            );
        }
    }
    let last = path.waypoints.last().expect("waypoints");
    let (lo, hi) = ([-1.0, -1.0, 0.0], [1.0, 1.0, 2.0]);
    assert!(outside_box(last.a, lo, hi) && outside_box(last.b, lo, hi));
}
