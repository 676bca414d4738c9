//! Cage-set depth (δ* minus the tightest separation): closed forms derived
//! by hand, its bounds and meaning on random polygons, the listing's order
//! and threshold, the JSON, and the solver's progress hook.

mod common;

use cagecheck::cage::{CageOrder, CageSet, Placement};
use cagecheck::report::{json, Listing};
use cagecheck::solve::{solve_planar_with_progress, Pass, Progress, Stage};
use common::solid::{cup, grid_solid, sandwiched_i_beam};
use common::*;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

fn only<const D: usize>(sets: &[CageSet<D>]) -> &CageSet<D> {
    assert_eq!(sets.len(), 1, "expected one cage set");
    &sets[0]
}

/// Two U's open upwards, far apart, as one object (A: outer half-width 2,
/// cavity half-width 1, bottom 1, height 3, centred at x = 0; B: 1.8, 1,
/// 0.1, 3, centred at x = 10). Each cages as the lone U of
/// tests/closed_form.rs: δ* = √((l−c)² + b²) (below the height 3), the
/// tightest grasp across the bottom, separation b. So A: δ* = √2,
/// depth √2 − 1 ≈ 0.414; B: δ* = √0.65 ≈ 0.806, depth √0.65 − 0.1 ≈ 0.706.
/// A is stronger, B deeper. The object's size is its width, 13.8.
fn two_us() -> Rings {
    let mut rings = u_shape(2.0, 1.0, 1.0, 3.0);
    rings.extend(map_rings(&u_shape(1.8, 1.0, 0.1, 3.0), |p| {
        [p[0] + 10.0, p[1]]
    }));
    rings
}

const TWO_US_SIZE: f64 = 13.8;

fn two_us_depths() -> (f64, f64) {
    (2f64.sqrt() - 1.0, 0.65f64.sqrt() - 0.1)
}

/// Depth of the I-beam and the U from their hand-derived critical distances
/// and tightest grasps (tests/closed_form.rs): I-beam δ* =
/// min(√(((W+w)/2)² + t²), W), tightest w; U δ* = min(√((l−c)² + b²), h),
/// tightest b.
#[test]
fn planar_closed_forms() {
    for (wf, w, t, h) in [(4.0, 1.0, 0.5, 3.0), (3.0, 0.4, 0.2, 2.0)] {
        let s = solve(&i_beam(wf, w, t, h), 0.0);
        let delta = (((wf + w) / 2.0f64).powi(2) + t * t).sqrt().min(wf);
        let depth = only(s.map.cage_sets()).depth();
        assert!(close(depth, delta - w), "I-beam {wf} {w} {t} {h}: {depth}");
    }
    for (l, c, b, h) in [(2.0, 1.0, 0.5, 3.0), (3.0, 1.0, 0.5, 1.2)] {
        let s = solve(&u_shape(l, c, b, h), 0.0);
        let delta = ((l - c).powi(2) + b * b).sqrt().min(h);
        let depth = only(s.map.cage_sets()).depth();
        assert!(close(depth, delta - b), "U {l} {c} {b} {h}: {depth}");
    }
}

/// The sandwiched I-beam (δ* = min(√(((W+w)/2)² + min(t, p)²), W), tightest
/// w) and the cup (as the U) of tests/spatial.rs.
#[test]
fn spatial_closed_forms() {
    let (wf, w, t, h, l, p) = (4.0, 1.0, 0.5, 3.0, 2.0, 0.3);
    let s = solve3(&sandwiched_i_beam(wf, w, t, h, l, p));
    let half = (wf + w) / 2.0;
    let delta = (half * half + t.min(p).powi(2)).sqrt().min(wf);
    assert!(close(only(s.map.cage_sets()).depth(), delta - w));
    let (l, c, b, h) = (2.0, 1.0, 0.5, 3.0);
    let s = solve3(&cup(l, c, b, h));
    let delta = ((l - c).powi(2) + b * b).sqrt().min(h);
    assert!(close(only(s.map.cage_sets()).depth(), delta - b));
}

/// A finger shut in a hole or cavity: δ* is infinite, and so is the depth
/// (written "inf" in JSON, as δ* is).
#[test]
fn shut_in_sets_are_infinitely_deep() {
    let s = solve(&square_ring(1.0, 0.5), 0.0);
    assert!(!s.map.cage_sets().is_empty());
    for c in s.map.cage_sets() {
        assert!(c.critical_distance.is_infinite() && c.depth().is_infinite());
    }
    let listing = Listing {
        order: CageOrder::Depth,
        min_depth: Some(0.5),
    };
    assert_eq!(listing.shown(s.map.cage_sets(), 2.0).len(), 2);
    let v = json::planar_listed(&s, &listing);
    for c in v["cage_sets"].as_array().expect("cage sets") {
        assert_eq!(c["depth"], "inf", "{c}");
        assert_eq!(c["below_min_depth"], false, "{c}");
    }
    let xs = [-1.0, -0.5, 0.5, 1.0];
    let hollow = grid_solid(&xs, &xs, &xs, |i, j, k| !(i == 1 && j == 1 && k == 1));
    let s = solve3(&hollow);
    assert!(!s.map.cage_sets().is_empty());
    assert!(s.map.cage_sets().iter().all(|c| c.depth().is_infinite()));
}

/// A stretching set's depth is its widest separation minus σ*. The bottle
/// of tests/stretch.rs (cavity [-1, 1] × [0, 1.5], neck half-width 0.3)
/// has, derived there, a set with σ* = S = √((w + n)² + h²) = √3.94 whose
/// widest grasp is the cavity's diagonal √(4w² + h²) = 2.5: depth
/// 2.5 − √3.94. A finger shut in a hole gives σ* = −∞ and infinite depth,
/// never hidden. The listing orders, hides and marks stretching sets as
/// it does cage sets.
#[test]
fn stretching_sets_have_depths_and_follow_the_listing() {
    let s = solve(&bottle(1.0, 1.5, 0.3, 0.25), 0.0);
    let sigma = 3.94f64.sqrt();
    let sets = s.stretch.stretching_sets();
    let main = sets
        .iter()
        .find(|t| close(t.critical_distance, sigma) && close(t.widest.separation(), 2.5))
        .expect("the set of the closed form");
    assert!(close(main.depth(), 2.5 - sigma), "{}", main.depth());
    assert!(sets.iter().all(|t| t.depth() > 0.0));
    let size = s.object.bounds().longest_side();
    let f = main.depth() / size;
    for (threshold, hidden) in [(0.5 * f, false), (1.5 * f, true)] {
        let listing = Listing {
            order: CageOrder::Depth,
            min_depth: Some(threshold),
        };
        let shown = listing.shown(sets, size);
        assert_eq!(!shown.iter().any(|t| t.id == main.id), hidden);
        assert!(shown.iter().all(|t| t.depth() >= threshold * size));
        let v = json::planar_listed(&s, &listing);
        let listed = v["stretching_sets"].as_array().expect("stretching sets");
        assert_eq!(listed.len(), sets.len(), "the JSON keeps every set");
        let depths: Vec<f64> = listed.iter().map(|t| num(&t["depth"])).collect();
        assert!(depths.windows(2).all(|w| w[0] >= w[1]), "{depths:?}");
        for t in listed {
            let deep = num(&t["depth"]) >= threshold * size;
            assert_eq!(t["below_min_depth"], !deep, "{t}");
        }
        assert_eq!(
            json::planar_listed_text(&s, &listing),
            v.to_string(),
            "text and value agree"
        );
    }

    let s = solve(&square_ring(1.0, 0.5), 0.0);
    let shut = s.stretch.stretching_sets();
    assert!(!shut.is_empty());
    assert!(shut
        .iter()
        .all(|t| t.critical_distance == f64::NEG_INFINITY && t.depth() == f64::INFINITY));
    let listing = Listing {
        order: CageOrder::Depth,
        min_depth: Some(1.0),
    };
    assert_eq!(listing.shown(shut, 2.0).len(), shut.len());
    let v = json::planar_listed(&s, &listing);
    for t in v["stretching_sets"].as_array().expect("stretching sets") {
        assert_eq!(t["depth"], "inf", "{t}");
        assert_eq!(t["below_min_depth"], false, "{t}");
    }
}

/// Round fingers of radius r on the U (tests/closed_form.rs): exactly, δ* =
/// |(l, 0) − (c − r, b + r)| + r and the tightest grasp spans the bottom
/// between centres r off each side, b + 2r. The reported depth (inner
/// solution) is within the chord tolerance of the exact one; the
/// bracket's upper depth (the tightest grasp with δ* at the bracket's top)
/// bounds it from above, since the inner tightest separation is at most
/// the exact one.
#[test]
fn round_finger_depth_and_its_bracket() {
    let (l, c, b, h) = (2.0, 1.0, 0.5, 3.0);
    for r in [0.02, 0.1] {
        let s = solve(&u_shape(l, c, b, h), r);
        let exact = ((l - c + r).powi(2) + (b + r).powi(2)).sqrt() + r - (b + 2.0 * r);
        let set = only(s.map.cage_sets());
        // Chord tolerance 1e-4 of the size 4, on δ* and on each side of the grasp.
        assert!(
            (set.depth() - exact).abs() < 4e-3,
            "r = {r}: {} vs {exact}",
            set.depth()
        );
        let v = json::planar_solution(&s);
        let bracket = v["cage_sets"][0]["depth_bracket"]
            .as_array()
            .expect("depth_bracket")
            .clone();
        assert!(close(num(&bracket[0]), set.depth()), "{bracket:?}");
        assert!(exact <= num(&bracket[1]) + 1e-12, "{bracket:?} vs {exact}");
    }
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Sorting: by δ* the two U's come A, B (the ids' order); by depth B, A.
/// The threshold hides exactly the sets shallower than min_depth × size.
#[test]
fn two_us_sort_and_threshold() {
    let s = solve(&two_us(), 0.0);
    let sets = s.map.cage_sets();
    assert_eq!(sets.len(), 2);
    let (deep_a, deep_b) = two_us_depths();
    let a = sets.iter().find(|c| c.tightest.a[0] < 5.0).expect("A");
    let b = sets.iter().find(|c| c.tightest.a[0] > 5.0).expect("B");
    assert!(close(a.critical_distance, 2f64.sqrt()) && close(a.depth(), deep_a));
    assert!(close(b.critical_distance, 0.65f64.sqrt()) && close(b.depth(), deep_b));
    let ids = |v: Vec<&CageSet<2>>| v.iter().map(|c| c.id).collect::<Vec<_>>();
    assert_eq!(ids(CageOrder::CriticalDistance.sorted(sets)), [a.id, b.id]);
    assert_eq!(ids(CageOrder::Depth.sorted(sets)), [b.id, a.id]);
    let size = s.object.bounds().longest_side();
    assert!(close(size, TWO_US_SIZE));
    for (f, shown) in [
        (0.0, vec![b.id, a.id]),
        ((deep_a + deep_b) / 2.0 / TWO_US_SIZE, vec![b.id]),
        (1.0, vec![]),
    ] {
        let listing = Listing {
            order: CageOrder::Depth,
            min_depth: Some(f),
        };
        assert_eq!(ids(listing.shown(sets, size)), shown, "min_depth {f}");
        // The JSON keeps every set, in the listing's order, marking the hidden.
        let v = json::planar_listed(&s, &listing);
        let listed: Vec<(u64, bool)> = v["cage_sets"]
            .as_array()
            .expect("cage sets")
            .iter()
            .map(|c| {
                (
                    c["id"].as_u64().expect("id"),
                    c["below_min_depth"].as_bool().expect("flag"),
                )
            })
            .collect();
        let expected: Vec<(u64, bool)> = [b.id, a.id]
            .iter()
            .map(|&id| (id as u64, !shown.contains(&id)))
            .collect();
        assert_eq!(listed, expected, "min_depth {f}");
        assert_eq!(v["order"], "depth");
        assert!(close(num(&v["min_depth"]["relative"]), f));
        assert!(close(num(&v["min_depth"]["absolute"]), f * TWO_US_SIZE));
    }
    let v = json::planar_solution(&s);
    assert_eq!(v["order"], "critical_distance");
    assert!(v["min_depth"].is_null());
}

/// Bad thresholds are refused.
#[test]
fn listing_rejects_bad_thresholds() {
    for f in [-1e-9, -1.0, f64::NAN, f64::INFINITY] {
        let listing = Listing {
            order: CageOrder::Depth,
            min_depth: Some(f),
        };
        assert!(listing.check().is_err(), "{f}");
    }
    for f in [None, Some(0.0), Some(1e-3), Some(5.0)] {
        let listing = Listing {
            order: CageOrder::CriticalDistance,
            min_depth: f,
        };
        assert!(listing.check().is_ok(), "{f:?}");
    }
}

/// The JSON text writer gives the value's text byte for byte under every
/// listing, with point and round fingers, infinite sets and in 3-D.
#[test]
fn listed_text_is_the_value_text() {
    let listings = [
        Listing::default(),
        Listing {
            order: CageOrder::Depth,
            min_depth: Some(0.05),
        },
        Listing {
            order: CageOrder::CriticalDistance,
            min_depth: Some(0.0),
        },
    ];
    let planar = [
        solve(&two_us(), 0.0),
        solve(&u_shape(2.0, 1.0, 0.5, 3.0), 0.1),
        solve(&square_ring(1.0, 0.5), 0.0),
        solve(&random_star(80, 0.4, 3), 0.0),
    ];
    let spatial = solve3(&cup(2.0, 1.0, 0.5, 2.0));
    for listing in &listings {
        for s in &planar {
            assert_eq!(
                json::planar_listed_text(s, listing),
                json::planar_listed(s, listing).to_string()
            );
        }
        assert_eq!(
            json::spatial_listed_text(&spatial, listing),
            json::spatial_listed(&spatial, listing).to_string()
        );
    }
}

/// Every stage is heard starting then finishing, in the pipeline's order,
/// with counts that match the solution; round fingers add the bracket's
/// pass.
#[test]
fn progress_hook_hears_every_stage() {
    use std::sync::Mutex;
    let rings = u_shape(2.0, 1.0, 0.5, 3.0);
    let object = cagecheck::object::plane::PolygonalObject::new(&rings).expect("valid");
    for radius in [0.0, 0.1] {
        let events = Mutex::new(Vec::new());
        let hook = |p: Progress| events.lock().expect("not poisoned").push(p);
        let s = solve_planar_with_progress(&object, radius, &Default::default(), &hook)
            .expect("solvable");
        let events = events.into_inner().expect("not poisoned");
        // A slow moment may let a stage be heard running: only between its
        // start and finish, within its work.
        let mut open = None;
        for e in &events {
            match *e {
                Progress::Started { pass, stage, .. } => open = Some((pass, stage)),
                Progress::Running { pass, stage, count } => {
                    assert_eq!(open, Some((pass, stage)), "{e:?} outside its stage");
                    assert!(count.of.is_none_or(|of| count.done <= of), "{e:?}");
                }
                Progress::Finished { .. } => open = None,
            }
        }
        let events: Vec<Progress> = events
            .into_iter()
            .filter(|e| !matches!(e, Progress::Running { .. }))
            .collect();
        let mut heard = Vec::new();
        for pair in events.chunks(2) {
            let (
                Progress::Started { pass, stage, work },
                Progress::Finished {
                    pass: p2,
                    stage: s2,
                    count,
                    ..
                },
            ) = (pair[0], pair[1])
            else {
                panic!("a start then its finish: {pair:?}");
            };
            assert_eq!((pass, stage), (p2, s2));
            heard.push((pass, stage));
            if pass == Pass::Answer {
                let (space, graph) = (s.map.space(), s.map.graph());
                use cagecheck::free_space::FreeSpace;
                let expected = match stage {
                    Stage::Simplify | Stage::Grow => None,
                    Stage::Decompose => Some(space.cell_count()),
                    Stage::Graph | Stage::Search => Some(graph.edge_count()),
                    Stage::CageSets | Stage::Stretch => Some(graph.node_count()),
                };
                assert_eq!(count, expected, "{stage:?}");
                if matches!(stage, Stage::Graph | Stage::Search) {
                    assert_eq!(work, Some(graph.edge_count()));
                }
                if matches!(stage, Stage::CageSets | Stage::Stretch) {
                    assert_eq!(work, Some(graph.node_count()));
                }
            }
        }
        let pipeline = [
            Stage::Decompose,
            Stage::Graph,
            Stage::Search,
            Stage::CageSets,
        ];
        let mut expected = vec![(Pass::Answer, Stage::Grow)];
        if radius > 0.0 {
            expected.push((Pass::Bracket, Stage::Grow));
        }
        expected.extend(pipeline.map(|st| (Pass::Answer, st)));
        // The stretching search runs on the answer only.
        expected.push((Pass::Answer, Stage::Stretch));
        if radius > 0.0 {
            expected.extend(pipeline.map(|st| (Pass::Bracket, st)));
        }
        assert_eq!(heard, expected, "radius {radius}");
    }
}

/// Depth on random polygons: tolerance < depth ≤ δ*, depth = δ* − the
/// tightest separation, and no sampled placement of a set lies farther
/// below δ* than its depth (the tightest grasp is the least separation in
/// the set). Both orders list every set once: by δ* in id order, δ* not
/// increasing; by depth, depth not increasing. Returns how many sampled
/// placements were caged.
fn check_depths(rings: &Rings, seed: u64) -> usize {
    let s = solve(rings, 0.0);
    let sets = s.map.cage_sets();
    let size = s.object.bounds().longest_side();
    let tie = 1e-9 * size;
    for c in sets {
        let d = c.depth();
        assert!(d > tie && d <= c.critical_distance, "set {}: {d}", c.id);
        assert_eq!(d, c.critical_distance - c.tightest.separation());
        for p in [c.tightest.a, c.tightest.b] {
            assert!(!inside(rings, p) || !segment_clear(rings, p, p, 1e-9));
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut caged = 0;
    for _ in 0..3000 {
        let mut pick = || [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let x = Placement {
            a: pick(),
            b: pick(),
        };
        if inside(rings, x.a) || inside(rings, x.b) {
            continue;
        }
        let Ok(q) = s.map.query(&x) else { continue };
        if let Some(k) = q.cage_set {
            caged += 1;
            let c = &sets[k];
            assert!(
                c.critical_distance - x.separation() <= c.depth() + tie,
                "{x:?} in set {k}: {} below δ*, depth {}",
                c.critical_distance - x.separation(),
                c.depth()
            );
        }
    }
    let by_id = CageOrder::CriticalDistance.sorted(sets);
    assert!(by_id.iter().enumerate().all(|(k, c)| c.id == k));
    assert!(by_id
        .windows(2)
        .all(|w| w[0].critical_distance >= w[1].critical_distance));
    let by_depth = CageOrder::Depth.sorted(sets);
    assert_eq!(by_depth.len(), sets.len());
    let mut ids: Vec<usize> = by_depth.iter().map(|c| c.id).collect();
    ids.sort_unstable();
    assert!(ids.iter().enumerate().all(|(k, &id)| id == k));
    assert!(by_depth.windows(2).all(|w| w[0].depth() >= w[1].depth()));
    caged
}

/// On random stars, ordering by depth differs from ordering by δ* (the
/// option is not idle), and the sample meets caged placements.
#[test]
fn random_star_depth_order_differs() {
    let s = solve(&random_star(120, 0.4, 11), 0.0);
    let sets = s.map.cage_sets();
    assert!(sets.len() > 2);
    let ids = |v: Vec<&CageSet<2>>| v.iter().map(|c| c.id).collect::<Vec<_>>();
    assert_ne!(
        ids(CageOrder::Depth.sorted(sets)),
        ids(CageOrder::CriticalDistance.sorted(sets))
    );
    assert!(check_depths(&random_star(120, 0.4, 11), 5) > 0);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn random_polygons_have_sound_depths(n in 5usize..60, r_min in 0.2f64..0.8, seed in 0u64..1_000_000) {
        let rings = random_star(n, r_min, seed);
        prop_assume!(cagecheck::object::plane::PolygonalObject::new(&rings).is_ok());
        check_depths(&rings, seed);
    }
}
