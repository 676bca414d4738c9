//! Stretching cages in the plane: closed forms derived by hand, shapes with
//! no stretching cage, sealed holes, the brute-force grid oracle, escape
//! paths, and invariance under rigid motion, scale and box margin.

mod common;

use cagecheck::cage::Placement;
use cagecheck::free_space::FreeSpace;
use cagecheck::solve::{solve_planar, PlanarSolution, SolverOptions};
use common::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn stretch_at(s: &PlanarSolution, a: [f64; 2], b: [f64; 2]) -> cagecheck::stretch::StretchAnswer {
    s.stretch
        .query(s.map.space(), &Placement { a, b })
        .unwrap_or_else(|e| panic!("placement {a:?} {b:?}: {e}"))
}

fn random_in(rng: &mut ChaCha8Rng, lo: [f64; 2], hi: [f64; 2]) -> [f64; 2] {
    [
        lo[0] + (hi[0] - lo[0]) * rng.random::<f64>(),
        lo[1] + (hi[1] - lo[1]) * rng.random::<f64>(),
    ]
}

/// Fingers in a convex cavity K, reaching the outside only through a mouth
/// whose entrance is the segment E on ∂K. The first finger to leave K
/// crosses E while the other is still in K, so an escape at level s needs
/// a placement (e, k) ∈ E × K of separation at least s in the same piece
/// of {f ≥ s} as the start. Conversely from such (e, k) the finger at e
/// walks out through the mouth moving away from k, so the widest (e, k) of
/// the piece is its σ*.
///
/// For the C, K = [-1.5, 1.5]² (side 3) and E = {1.5} × [y0, y1]. For
/// s > 3, a placement with ‖a − b‖ ≥ s in K has |dx|, |dy| > 0 (each is at
/// most 3), so the sign of dx·dy is constant on each piece: fingers near
/// NE and SW corners (+), or near NW and SE (−); each class is one piece,
/// since the ascent takes any placement of it to its opposite corner pair
/// without narrowing. For e = (1.5, y): the widest partner of class + is
/// (-1.5, -1.5) (dy > 0), of class − is (-1.5, 1.5), so
/// σ+ = √(9 + (1.5 + y1)²) and σ− = √(9 + (1.5 − y0)²), both ≥ 3.
/// For s ≤ 3 the classes meet (adjacent corners are 3 apart), so a
/// placement of separation at most 3 has σ*(x) = [x]. Hence, for both
/// fingers in K: σ*(x) = [x] when [x] ≤ 3, else min([x], σ of its class).
fn c_closed_form(y0: f64, y1: f64) {
    let s = solve(&c_shape(y0, y1), 0.0);
    let plus = (9.0 + (1.5 + y1).powi(2)).sqrt();
    let minus = (9.0 + (1.5 - y0).powi(2)).sqrt();
    let tie = 1e-9;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..2000 {
        let a = random_in(&mut rng, [-1.5, -1.5], [1.5, 1.5]);
        let b = random_in(&mut rng, [-1.5, -1.5], [1.5, 1.5]);
        let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
        let f = (dx * dx + dy * dy).sqrt();
        let class = if dx * dy > 0.0 { plus } else { minus };
        let want = if f <= 3.0 { f } else { f.min(class) };
        let ans = stretch_at(&s, a, b);
        assert!(
            (ans.critical_distance - want).abs() <= 1e-9,
            "C({y0}, {y1}) at {a:?} {b:?}: σ* {} want {want}",
            ans.critical_distance
        );
        assert_eq!(ans.caged, f > want + tie, "at {a:?} {b:?}");
    }
    // One set per class, widest at the diagonal 3√2, freeing at σ±.
    let ne_sw = stretch_at(&s, [1.45, 1.45], [-1.45, -1.45]);
    let nw_se = stretch_at(&s, [-1.45, 1.45], [1.45, -1.45]);
    assert!(ne_sw.caged && nw_se.caged);
    assert_ne!(ne_sw.stretching_set, nw_se.stretching_set);
    for (ans, sigma) in [(ne_sw, plus), (nw_se, minus)] {
        let id = ans.stretching_set.expect("caged in a set");
        let set = &s.stretch.stretching_sets()[id];
        assert!((set.critical_distance - sigma).abs() <= 1e-9, "{set:?}");
        assert!(
            (set.widest.separation() - 18f64.sqrt()).abs() <= 1e-9,
            "{set:?}"
        );
    }
    // Swapping the fingers changes nothing.
    let swapped = stretch_at(&s, [-1.45, -1.45], [1.45, 1.45]);
    assert_eq!(swapped.stretching_set, ne_sw.stretching_set);
}

#[test]
fn c_with_narrow_centred_mouth() {
    c_closed_form(-0.5, 0.5);
}

#[test]
fn c_with_off_centre_mouth() {
    c_closed_form(0.2, 0.9);
}

/// The bottle, as the C: K = [-w, w] × [0, h] with 2w > h, E = [-n, n] ×
/// {h}. For s > 2w the pieces are the classes of sign(dx·dy); from
/// e = (x, h) the widest partner of class + is (-w, 0) (at
/// √((w + x)² + h²), widest at x = n), of class − it is (w, 0) (widest at
/// x = -n): both σ± = S = √((w + n)² + h²), below the diagonal
/// √(4w² + h²) exactly when n < w. For s ≤ 2w the classes meet in one
/// piece, whose widest (e, k) is again S. So σ*(x) = min([x], S) in K.
#[test]
fn bottle_closed_form() {
    let (w, h, n, t) = (1.0, 1.5, 0.3, 0.25);
    assert!(2.0 * w > h && n < w);
    let s = solve(&bottle(w, h, n, t), 0.0);
    let sigma = ((w + n).powi(2) + h * h).sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for _ in 0..2000 {
        let a = random_in(&mut rng, [-w, 0.0], [w, h]);
        let b = random_in(&mut rng, [-w, 0.0], [w, h]);
        let f = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        let want = f.min(sigma);
        let ans = stretch_at(&s, a, b);
        assert!(
            (ans.critical_distance - want).abs() <= 1e-9,
            "bottle at {a:?} {b:?}: σ* {} want {want}",
            ans.critical_distance
        );
    }
    let widest = (4.0 * w * w + h * h).sqrt();
    assert!(s
        .stretch
        .stretching_sets()
        .iter()
        .any(|t| (t.critical_distance - sigma).abs() <= 1e-9
            && (t.widest.separation() - widest).abs() <= 1e-9));
}

/// A convex object cages nothing by stretching: with both fingers outside
/// a convex K, let n_a, n_b be outward normals of K at their nearest
/// points; a translation t with t·n_a ≥ 0 and t·n_b ≥ 0 (n_a + n_b, or
/// orthogonal to n_a when that vanishes) keeps both outside K forever at a
/// constant separation. So σ*(x) = [x] everywhere and there is no set. A U
/// whose cavity is a rectangle open along a whole side is the same for
/// fingers inside it: the entrance E is a whole side of K, so S is the
/// diagonal of K, the widest grasp there.
#[test]
fn convex_and_open_shapes_have_no_stretching_cage() {
    let hexagon: Rings = vec![(0..6)
        .map(|k| {
            let t = k as f64 * std::f64::consts::PI / 3.0 + 0.1;
            [1.3 * t.cos(), t.sin()]
        })
        .collect()];
    for rings in [hexagon, u_shape(2.0, 1.0, 0.5, 3.0)] {
        let s = solve(&rings, 0.0);
        assert!(
            s.stretch.stretching_sets().is_empty(),
            "{:?}",
            s.stretch.stretching_sets()
        );
        let b = s.map.space().bounds();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut checked = 0;
        while checked < 500 {
            let a = random_in(&mut rng, b.min, b.max);
            let c = random_in(&mut rng, b.min, b.max);
            if inside(&rings, a) || inside(&rings, c) {
                continue;
            }
            let ans = stretch_at(&s, a, c);
            assert!(
                (ans.critical_distance - ans.separation).abs() <= 1e-9 && !ans.caged,
                "{ans:?} at {a:?} {c:?}"
            );
            checked += 1;
        }
    }
}

/// A finger in a sealed hole never escapes: σ* = −∞ and the placement is
/// stretch-caged at every separation, whatever the other finger does.
#[test]
fn finger_in_hole_is_stretch_caged_forever() {
    let s = solve(&square_ring(1.0, 0.6), 0.0);
    for (a, b) in [
        ([0.1, 0.2], [-0.3, -0.4]),
        ([0.1, 0.2], [1.5, 0.0]),
        ([0.1, 0.2], [9.0, 9.0]),
    ] {
        let ans = stretch_at(&s, a, b);
        assert_eq!(ans.critical_distance, f64::NEG_INFINITY, "{a:?} {b:?}");
        assert!(ans.caged);
    }
    assert!(s
        .stretch
        .stretching_sets()
        .iter()
        .any(|t| t.critical_distance == f64::NEG_INFINITY));
    // Both outside the ring: free.
    let ans = stretch_at(&s, [1.2, 0.0], [-1.2, 0.0]);
    assert!(!ans.caged && ans.critical_distance == ans.separation);
}

// ---- the grid oracle --------------------------------------------------------

/// An independent stretching oracle. A jittered grid over the object's
/// bounds grown by `margin`; one finger at a time moves along grid edges
/// that meet no object edge (common's clearance test); a move's value is
/// the least separation along it (the distance from the fixed finger to the
/// moving segment), a path's the least over its moves. Targets: a finger
/// at a border point of the grid (outside the object's bounding box, a
/// convex set holding the object, so a real escape: see note 11) with the
/// other in the outer component. The widest path from the targets by a
/// Dijkstra on the max–min; −∞ where no target is reachable. Every grid
/// path is a real motion, so the solver's σ* is at least the oracle's.
struct StretchOracle {
    points: Vec<[f64; 2]>,
    value: Vec<f64>,
}

impl StretchOracle {
    fn new(rings: &Rings, h: f64, margin: f64, seed: u64) -> Self {
        assert!(
            margin > 0.2 * h,
            "border points must lie outside the bounds"
        );
        let FreeGrid {
            points,
            adj,
            border,
        } = FreeGrid::new(rings, h, margin, seed);
        let value = pair_widest(&points, &adj, &border);
        StretchOracle { points, value }
    }

    /// Checks the solver against the oracle at every grid placement;
    /// returns the largest `solver − oracle` where the oracle is finite.
    fn check(&self, s: &PlanarSolution) -> f64 {
        let g = self.points.len();
        let mut gap: f64 = 0.0;
        for u in 0..g {
            for v in 0..g {
                let (a, b) = (self.points[u], self.points[v]);
                let d = stretch_at(s, a, b).critical_distance;
                let o = self.value[u * g + v];
                assert!(
                    d >= o - 1e-9,
                    "solver σ* {d} below the oracle's {o} at {a:?} {b:?}"
                );
                if o.is_finite() {
                    gap = gap.max(d - o);
                } else {
                    assert_eq!(d, f64::NEG_INFINITY, "shut in at {a:?} {b:?}");
                }
            }
        }
        gap
    }
}

fn close_to_oracle(rings: &Rings, cells_across: f64, seed: u64) {
    let s = solve(rings, 0.0);
    let size = s.object.bounds().longest_side();
    let h = size / cells_across;
    let oracle = StretchOracle::new(rings, h, 0.15 * size, seed);
    let gap = oracle.check(&s);
    assert!(
        gap <= 3.0 * h,
        "solver exceeds the oracle by {gap} > 3h = {}",
        3.0 * h
    );
}

#[test]
fn c_matches_oracle() {
    close_to_oracle(&c_shape(-0.5, 0.5), 24.0, 1);
}

#[test]
fn bottle_matches_oracle() {
    close_to_oracle(&bottle(1.0, 1.5, 0.3, 0.25), 22.0, 2);
}

#[test]
fn comb_matches_oracle() {
    close_to_oracle(&comb(3, 0.6, 0.9, 1.6, 0.5), 22.0, 3);
}

#[test]
fn hole_matches_oracle() {
    let rings = square_ring(1.0, 0.6);
    let s = solve(&rings, 0.0);
    StretchOracle::new(&rings, 0.11, 0.3, 4).check(&s);
}

#[test]
fn solver_never_below_oracle_on_random_polygons() {
    for seed in 0..12u64 {
        let rings = random_star(9, 0.3, seed);
        if cagecheck::object::plane::PolygonalObject::new(&rings).is_err() {
            continue;
        }
        let s = solve(&rings, 0.0);
        StretchOracle::new(&rings, 0.12, 0.2, seed).check(&s);
    }
}

// ---- invariance ---------------------------------------------------------------

fn sorted_sigmas(s: &PlanarSolution) -> Vec<f64> {
    let mut v: Vec<f64> = s
        .stretch
        .stretching_sets()
        .iter()
        .map(|t| t.critical_distance)
        .collect();
    v.sort_by(f64::total_cmp);
    v
}

#[test]
fn rigid_motion_scale_and_margin_change_nothing() {
    let rings = c_shape(0.2, 0.9);
    let base = solve(&rings, 0.0);
    let motion = rigid(0.7, [3.0, -1.5]);
    let moved = solve(&map_rings(&rings, &motion), 0.0);
    let k = 2.5;
    let scaled = solve(&map_rings(&rings, |p| [k * p[0], k * p[1]]), 0.0);
    let object = cagecheck::object::plane::PolygonalObject::new(&rings).expect("valid");
    let wide = solve_planar(
        &object,
        0.0,
        &SolverOptions {
            box_margin: 3.0,
            ..Default::default()
        },
    )
    .expect("solvable");
    let narrow = solve_planar(
        &object,
        0.0,
        &SolverOptions {
            box_margin: 0.05,
            ..Default::default()
        },
    )
    .expect("solvable");
    let close = |x: f64, y: f64| x == y || (x - y).abs() <= 1e-9 * x.abs().max(1.0);
    let base_sets = sorted_sigmas(&base);
    assert!(!base_sets.is_empty(), "the C has stretching cages");
    for (other, scale) in [(&moved, 1.0), (&scaled, k), (&wide, 1.0), (&narrow, 1.0)] {
        let sets = sorted_sigmas(other);
        assert_eq!(sets.len(), base_sets.len());
        for (x, y) in base_sets.iter().zip(&sets) {
            assert!(close(x * scale, *y), "{x} × {scale} vs {y}");
        }
    }
    let b = base.map.space().bounds();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut checked = 0;
    while checked < 400 {
        let a = random_in(&mut rng, b.min, b.max);
        let c = random_in(&mut rng, b.min, b.max);
        if inside(&rings, a) || inside(&rings, c) {
            continue;
        }
        checked += 1;
        let want = stretch_at(&base, a, c).critical_distance;
        let got = stretch_at(&moved, motion(a), motion(c)).critical_distance;
        assert!(close(want, got), "moved: {want} vs {got} at {a:?} {c:?}");
        let got = stretch_at(&scaled, [k * a[0], k * a[1]], [k * c[0], k * c[1]]);
        assert!(
            close(want * k, got.critical_distance),
            "scaled at {a:?} {c:?}"
        );
        for other in [&wide, &narrow] {
            let got = stretch_at(other, a, c).critical_distance;
            assert!(close(want, got), "margin: {want} vs {got} at {a:?} {c:?}");
        }
    }
}

// ---- escape paths ---------------------------------------------------------------

/// True when no point of segment pq lies in the object's interior, checked
/// at 64 samples (points within 1e-9 of an object edge count as outside:
/// moves may run along walls).
fn move_clear(rings: &Rings, p: [f64; 2], q: [f64; 2]) -> bool {
    (0..=64).all(|k| {
        let t = k as f64 / 64.0;
        let x = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
        !inside(rings, x)
            || rings
                .iter()
                .any(|r| (0..r.len()).any(|i| point_segment(x, r[i], r[(i + 1) % r.len()]) <= 1e-9))
    })
}

/// Every path: starts at the placement, moves one finger at a time along
/// clear segments, never narrows below σ*(x), and ends with a finger on the
/// box wall.
#[test]
fn stretching_escape_paths_are_valid() {
    for rings in [c_shape(0.2, 0.9), comb(3, 0.6, 0.9, 1.6, 0.5)] {
        let s = solve(&rings, 0.0);
        let space = s.map.space();
        let bounds = space.bounds();
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let mut checked = 0;
        while checked < 150 {
            let a = random_in(&mut rng, bounds.min, bounds.max);
            let b = random_in(&mut rng, bounds.min, bounds.max);
            if inside(&rings, a) || inside(&rings, b) {
                continue;
            }
            checked += 1;
            let x = Placement { a, b };
            let sigma = stretch_at(&s, a, b).critical_distance;
            let path = s.stretch.escape_path(space, &x).expect("an escape");
            assert_eq!(path.waypoints[0], x);
            assert!((path.min_separation - sigma).abs() <= 1e-9 || path.min_separation >= sigma);
            for w in path.waypoints.windows(2) {
                let (p, q) = (&w[0], &w[1]);
                let least = if p.a == q.a {
                    assert!(move_clear(&rings, p.b, q.b), "{p:?} → {q:?}");
                    point_segment(p.a, p.b, q.b)
                } else {
                    assert_eq!(p.b, q.b, "one finger at a time: {p:?} → {q:?}");
                    assert!(move_clear(&rings, p.a, q.a), "{p:?} → {q:?}");
                    point_segment(p.b, p.a, q.a)
                };
                assert!(least >= sigma - 1e-9, "narrows to {least} < σ* {sigma}");
            }
            let end = path.waypoints.last().expect("nonempty");
            assert!(
                space.on_box_wall(end.a) || space.on_box_wall(end.b),
                "ends at {end:?}"
            );
        }
    }
}

/// The JSON text written straight from the solution is the value's text,
/// stretching sets included (here the two facing U's of
/// scenarios/two-components.toml, which have one).
#[test]
fn json_text_matches_value_with_stretching_sets() {
    let rings: Rings = vec![
        vec![
            [-1.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.5],
            [0.5, 1.5],
            [0.5, 0.3],
            [-0.5, 0.3],
            [-0.5, 1.5],
            [-1.0, 1.5],
        ],
        vec![
            [-0.8, 3.2],
            [-0.8, 1.7],
            [-0.3, 1.7],
            [-0.3, 2.9],
            [0.7, 2.9],
            [0.7, 1.7],
            [1.2, 1.7],
            [1.2, 3.2],
        ],
    ];
    let s = solve(&rings, 0.0);
    assert_eq!(s.stretch.stretching_sets().len(), 1);
    let value = cagecheck::report::json::planar_solution(&s);
    assert_eq!(value["stretching_sets"].as_array().map(Vec::len), Some(1));
    assert_eq!(
        value.to_string(),
        cagecheck::report::json::planar_solution_text(&s)
    );
}

/// Round fingers: the centres avoid the object grown by the radius, a
/// larger obstacle, so every escape of the grown problem is one of the
/// point-finger problem and σ* can only fall (note 12). At placements in
/// the C's cavity shrunk by r, σ* for r = 0.05 is at most the point
/// fingers' σ*, and the far-corner placements stay stretch-caged.
#[test]
fn round_fingers_never_raise_sigma() {
    let rings = c_shape(-0.5, 0.5);
    let (point, round) = (solve(&rings, 0.0), solve(&rings, 0.05));
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for _ in 0..500 {
        let a = random_in(&mut rng, [-1.4, -1.4], [1.4, 1.4]);
        let b = random_in(&mut rng, [-1.4, -1.4], [1.4, 1.4]);
        let (p, r) = (stretch_at(&point, a, b), stretch_at(&round, a, b));
        assert!(
            r.critical_distance <= p.critical_distance + 1e-9,
            "round {} above point {} at {a:?} {b:?}",
            r.critical_distance,
            p.critical_distance
        );
    }
    assert!(stretch_at(&round, [1.4, 1.4], [-1.4, -1.4]).caged);
    assert!(!round.stretch.stretching_sets().is_empty());
}

/// The edge weights and the stretching search count their work to the
/// end, so a progress display ends at the whole; counting changes nothing.
#[test]
fn the_searches_count_their_work_to_the_end() {
    use cagecheck::graph::Bucketed;
    use cagecheck::stretch::StretchMap;
    use cagecheck::tally::{Tally, Unit};
    for rings in [c_shape(-0.25, 0.25), random_star(60, 0.4, 7)] {
        let s = solve(&rings, 0.0);
        let space = s.map.space();
        let tally = Tally::default();
        let graph = Bucketed::build_counted(space, &tally);
        let c = tally.read().expect("counted");
        let edges = space.portals().len() * space.cell_count();
        assert_eq!(graph.edge_count(), edges);
        assert_eq!((c.unit, c.done, c.of), (Unit::Edges, edges, Some(edges)));
        let tally = Tally::default();
        let counted = StretchMap::new_counted(space, &tally);
        let c = tally.read().expect("counted");
        let n = counted.stats().edges;
        assert_eq!((c.unit, c.done, c.of), (Unit::Edges, n, Some(n)));
        assert_eq!(counted.stats(), s.stretch.stats());
        assert_eq!(
            counted.stretching_sets().len(),
            s.stretch.stretching_sets().len()
        );
    }
}
