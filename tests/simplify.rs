//! Nested simplification (`[solver] simplify = K`): inner ⊆ object ⊆
//! outer, the bracket it gives, and its errors.
//!
//! The bracket rests on monotonicity in the object (docs/NOTES.md, note
//! 12): for A ⊆ B every escape path for B is one for A, so at a placement
//! free in B, δ*_A ≤ δ*_B. With I ⊆ object ⊆ O that gives, at every
//! placement y free in O, δ*_I(y) ≤ δ*(y) ≤ δ*_O(y); at a placement x free
//! in the object (not necessarily in O), δ*_I(x) ≤ δ*(x). These are checked
//! against the exact solver on meshes small enough to solve exactly: the
//! sandwiched I-beam and the cup, both under a rigid motion (so the grid
//! does not line up with their faces). As K grows the chosen levels never
//! get coarser and the levels nest, so at placements free in the coarsest
//! outer object the lower ends never fall and the upper ends never rise.

mod common;

use cagecheck::cage::Placement;
use cagecheck::free_space::FreeSpace;
use cagecheck::geometry::orient3d;
use cagecheck::object::mesh_format::{parse_obj, RawMesh};
use cagecheck::object::simplify::{simplify, Simplification, SimplifyError};
use cagecheck::object::space::PolyhedralObject;
use cagecheck::solve::{
    solve_spatial, MemoryEstimate, SolveError, SolverOptions, SpatialSolution, FALLBACK_TRIANGLES,
};
use common::cage_cli::*;
use common::solid::*;
use common::TempDir;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn object(m: &RawMesh) -> PolyhedralObject {
    PolyhedralObject::repaired(m)
        .unwrap_or_else(|e| panic!("a solid: {e}"))
        .0
}

fn torus() -> PolyhedralObject {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/meshes/torus_textured.obj"
    );
    let text = std::fs::read_to_string(path).expect("the torus mesh");
    object(&parse_obj(&text).expect("an OBJ file"))
}

/// The sandwiched I-beam of `tests/cli_spatial.rs`, moved rigidly.
fn moved_sandwich() -> PolyhedralObject {
    object(&map_mesh(
        &sandwiched_i_beam(4.0, 1.0, 0.5, 3.0, 2.0, 0.3),
        random_rigid(11),
    ))
}

/// The cup of `tests/spatial.rs` (outer [-2, 2]² × [0, 2], cavity
/// [-1, 1]² × [0.5, 2]), moved rigidly.
fn moved_cup() -> PolyhedralObject {
    object(&map_mesh(&cup(2.0, 1.0, 0.5, 2.0), random_rigid(5)))
}

fn solve(o: &PolyhedralObject) -> SpatialSolution {
    solve_spatial(o, 0.0, &SolverOptions::default()).expect("solvable")
}

fn simplified(o: &PolyhedralObject, k: usize) -> Simplification {
    simplify(o, k).unwrap_or_else(|e| panic!("simplify {k}: {e}"))
}

/// δ* of the placement in a solution, or `None` when it is not a free
/// placement there.
fn delta(s: &SpatialSolution, x: &Placement<3>) -> Option<f64> {
    s.map.query(x).ok().map(|a| a.critical_distance)
}

/// Random points in the object's box grown by a tenth of its size.
fn samples(o: &PolyhedralObject, n: usize, seed: u64) -> Vec<[f64; 3]> {
    let b = o.bounds().expanded(0.1 * o.bounds().longest_side());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| std::array::from_fn(|a| b.min[a] + rng.random::<f64>() * (b.max[a] - b.min[a])))
        .collect()
}

/// inside I ⇒ inside the object ⇒ inside O, by the winding number at
/// random points; each region is hit, so the check is not vacuous.
fn assert_nested(o: &PolyhedralObject, s: &Simplification, seed: u64) {
    let (mut inner, mut between, mut outside_o) = (0, 0, 0);
    for p in samples(o, 3000, seed) {
        let (i, x, u) = (
            s.inner.object.contains(p),
            o.contains(p),
            s.outer.object.contains(p),
        );
        assert!(
            !i || x,
            "{p:?} is in the inner approximation, not in the object"
        );
        assert!(
            !x || u,
            "{p:?} is in the object, not in the outer approximation"
        );
        inner += i as usize;
        between += (u && !i) as usize;
        outside_o += (!u) as usize;
    }
    assert!(
        inner > 0 && between > 0 && outside_o > 0,
        "{inner} {between} {outside_o}"
    );
}

#[test]
fn approximations_nest_around_the_object() {
    let cases = [
        ("torus", torus(), 200, 2000),
        ("sandwich", moved_sandwich(), 400, 3000),
        ("cup", moved_cup(), 400, 1500),
    ];
    for (name, o, small, large) in cases {
        let coarse = simplified(&o, small);
        let fine = simplified(&o, large);
        assert_nested(&o, &coarse, 1);
        assert_nested(&o, &fine, 2);
        for s in [&coarse, &fine] {
            assert!(
                s.inner.triangles() <= s.budget && s.outer.triangles() <= s.budget,
                "{name}"
            );
            assert!(s.inner.triangles() <= 12 * s.inner.boxes, "{name}");
            // The solids' volumes bracket the object's.
            assert!(s.inner.object.volume() <= o.volume(), "{name}");
            assert!(o.volume() <= s.outer.object.volume(), "{name}");
        }
        // Finer levels nest: I_coarse ⊆ I_fine and O_fine ⊆ O_coarse.
        assert!(coarse.inner.level <= fine.inner.level && coarse.outer.level <= fine.outer.level);
        for p in samples(&o, 2000, 3) {
            assert!(
                !coarse.inner.object.contains(p) || fine.inner.object.contains(p),
                "{name} {p:?}"
            );
            assert!(
                !fine.outer.object.contains(p) || coarse.outer.object.contains(p),
                "{name} {p:?}"
            );
        }
        assert!(
            fine.outer.object.volume() - fine.inner.object.volume()
                < coarse.outer.object.volume() - coarse.inner.object.volume(),
            "{name}"
        );
    }
}

#[test]
fn nesting_holds_under_rigid_motions() {
    // The same cup in six random poses: the grid meets its faces at every
    // angle, and inside I ⇒ inside the object ⇒ inside O at every sample.
    for seed in 20..26 {
        let o = object(&map_mesh(&cup(2.0, 1.0, 0.5, 2.0), random_rigid(seed)));
        let s = simplified(&o, 800);
        assert_nested(&o, &s, seed);
    }
}

#[test]
fn convex_object_holds_every_inner_vertex_and_outer_covers_it() {
    // A tetrahedron moved rigidly: convex, so the inner approximation lies
    // in it exactly when each of its vertices does (a bounded polyhedron is
    // in the convex hull of its vertices), decided by exact orientation.
    let f = random_rigid(7);
    let v = [
        [0.0, 0.0, 0.0],
        [3.0, 0.2, 0.1],
        [0.4, 2.5, 0.3],
        [0.5, 0.6, 2.8],
    ]
    .map(&f);
    let mesh = RawMesh {
        vertices: v.to_vec(),
        faces: vec![vec![0, 2, 1], vec![0, 1, 3], vec![1, 2, 3], vec![0, 3, 2]],
    };
    let o = object(&mesh);
    let s = simplified(&o, 1000);
    let faces = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
    // The sign of orient3d for a point inside, on each face's plane.
    let centroid: [f64; 3] = std::array::from_fn(|a| v.iter().map(|p| p[a]).sum::<f64>() / 4.0);
    assert!(!s.inner.object.vertices().is_empty());
    for p in s.inner.object.vertices() {
        for t in faces {
            let inside = orient3d(v[t[0]], v[t[1]], v[t[2]], centroid);
            let here = orient3d(v[t[0]], v[t[1]], v[t[2]], *p);
            assert!(
                here * inside > 0.0,
                "inner vertex {p:?} not strictly inside face {t:?}"
            );
        }
    }
    // Interior points of the tetrahedron (random barycentric combinations
    // with positive weights) are interior points of the outer union of
    // boxes, which contains the closed tetrahedron: inside by the winding
    // number.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..2000 {
        let w: [f64; 4] = std::array::from_fn(|_| rng.random::<f64>());
        let sum: f64 = w.iter().sum();
        let p: [f64; 3] = std::array::from_fn(|a| (0..4).map(|k| w[k] / sum * v[k][a]).sum());
        assert!(
            s.outer.object.contains(p),
            "{p:?} of the tetrahedron outside the outer"
        );
    }
}

/// The bracket on exactly solvable meshes, for growing K.
fn check_brackets(name: &str, o: &PolyhedralObject, budgets: &[usize]) {
    let tol = 1e-9 * o.bounds().longest_side();
    let exact = solve(o);
    assert!(!exact.map.cage_sets().is_empty(), "{name}: has cage sets");
    let mut levels = (0, 0);
    // Placements free in the coarsest outer object: its cage sets' tightest.
    let mut free_in_all: Vec<Placement<3>> = Vec::new();
    let mut previous: Option<Vec<(f64, f64)>> = None;
    let mut previous_exact: Option<Vec<f64>> = None;
    let mut widths: Vec<Vec<f64>> = Vec::new();
    for (n, &k) in budgets.iter().enumerate() {
        let options = SolverOptions {
            simplify: Some(k),
            ..Default::default()
        };
        let s = solve_spatial(o, 0.0, &options).unwrap_or_else(|e| panic!("{name} {k}: {e}"));
        let x = s.simplification.as_ref().expect("simplified");
        assert!(
            x.inner.level >= levels.0 && x.outer.level >= levels.1,
            "{name}: levels"
        );
        levels = (x.inner.level, x.outer.level);
        // The answer is on the inner object; the outer one solved alone
        // (the same box as the solver's outer pass: both are the outer
        // object's bounds grown by the margin).
        let (inner, outer) = (&s, solve(&x.outer.object));
        if n == 0 {
            free_in_all = outer.map.cage_sets().iter().map(|c| c.tightest).collect();
            assert!(
                !free_in_all.is_empty(),
                "{name}: the coarsest outer object cages"
            );
        }
        // Exact tightest placements (free in the object): δ*_I ≤ δ*.
        let lows: Vec<f64> = exact
            .map
            .cage_sets()
            .iter()
            .map(|c| {
                let lo = delta(inner, &c.tightest).expect("free in the inner object");
                assert!(
                    lo <= c.critical_distance + tol,
                    "{name} {k}: {lo} > {}",
                    c.critical_distance
                );
                lo
            })
            .collect();
        if let Some(p) = &previous_exact {
            for (a, b) in p.iter().zip(&lows) {
                assert!(b + tol >= *a, "{name} {k}: lower end fell from {a} to {b}");
            }
        }
        previous_exact = Some(lows);
        // Placements free in every outer object: the whole bracket.
        let ends: Vec<(f64, f64)> = free_in_all
            .iter()
            .map(|y| {
                let lo = delta(inner, y).expect("free in I");
                let hi = delta(&outer, y).expect("free in O");
                let d = delta(&exact, y).expect("free in the object");
                assert!(
                    lo <= d + tol && d <= hi + tol,
                    "{name} {k}: {d} not in [{lo}, {hi}]"
                );
                (lo, hi)
            })
            .collect();
        if let Some(p) = &previous {
            for (a, b) in p.iter().zip(&ends) {
                assert!(
                    b.0 + tol >= a.0 && b.1 <= a.1 + tol,
                    "{name} {k}: {a:?} then {b:?}"
                );
            }
        }
        widths.push(ends.iter().map(|e| e.1 - e.0).collect());
        previous = Some(ends);
        // Each reported bracket holds the exact δ* at the outer cage sets'
        // tightest placements that fall in its set.
        let brackets = s.brackets.as_ref().expect("brackets");
        for set in outer.map.cage_sets() {
            let y = &set.tightest;
            let Some(id) = s.map.query(y).ok().and_then(|a| a.cage_set) else {
                continue;
            };
            let b = brackets[id];
            let d = delta(&exact, y).expect("free in the object");
            let upper = b.upper.expect("matched");
            assert!(
                b.lower <= d + tol && d <= upper + tol,
                "{name} {k}: {d} not in {b:?}"
            );
        }
    }
    let (first, last) = (&widths[0], &widths[widths.len() - 1]);
    assert!(
        first.iter().zip(last).any(|(a, b)| b < a),
        "{name}: no bracket narrowed: {widths:?}"
    );
}

#[test]
fn bracket_holds_the_exact_answer_and_narrows_on_the_sandwich() {
    check_brackets("sandwich", &moved_sandwich(), &[400, 800, 3000]);
}

#[test]
fn bracket_holds_the_exact_answer_and_narrows_on_the_cup() {
    check_brackets("cup", &moved_cup(), &[400, 800, 1500]);
}

#[test]
fn round_fingers_combine_with_simplification() {
    // The answer is on the inner approximation grown by the inscribed
    // ball, a subset of the object grown by it: at the plain answer's
    // tightest placements (free in the object grown by the inscribed ball,
    // so in the smaller one) its δ* is at most the plain one.
    let o = object(&cup(2.0, 1.0, 0.5, 2.0));
    let tol = 1e-9 * o.bounds().longest_side();
    let r = 0.05;
    let plain = solve_spatial(&o, r, &SolverOptions::default()).expect("solvable");
    let options = SolverOptions {
        simplify: Some(400),
        ..Default::default()
    };
    let s = solve_spatial(&o, r, &options).expect("solvable");
    assert!(s.simplification.is_some());
    for set in plain.map.cage_sets() {
        let lo = delta(&s, &set.tightest).expect("free in the smaller grown object");
        assert!(
            lo <= set.critical_distance + tol,
            "{lo} > {}",
            set.critical_distance
        );
    }
    // Brackets come with the answer, and some are closed by the outer pass.
    let brackets = s.brackets.as_ref().expect("brackets");
    assert_eq!(brackets.len(), s.map.cage_sets().len());
    assert!(brackets.iter().any(|b| b.upper.is_some()));
    for b in brackets {
        assert!(b.upper.is_none_or(|u| b.lower <= u + tol), "{b:?}");
    }
}

#[test]
fn budgets_too_small_are_named() {
    let o = object(&cup(2.0, 1.0, 0.5, 2.0));
    assert_eq!(
        simplify(&o, 0).unwrap_err(),
        SimplifyError::TooFew { budget: 0 }
    );
    assert_eq!(
        simplify(&o, 11).unwrap_err(),
        SimplifyError::TooFew { budget: 11 }
    );
    let bad = SolverOptions {
        simplify: Some(0),
        ..Default::default()
    };
    let e = bad.check().expect_err("0 is refused");
    assert_eq!(e.key, "simplify");
    // 12 triangles (one box) is a valid budget, but the inner approximation
    // is empty at every level that fits: the error names the least budget
    // that works, and that budget does work.
    let SimplifyError::EmptyInner { least, budget, .. } = simplify(&o, 12).unwrap_err() else {
        panic!("an empty inner approximation");
    };
    assert_eq!(budget, 12);
    assert!(least > 12);
    let s = simplified(&o, least);
    assert!(s.inner.triangles() > 0 && s.inner.triangles() <= least);
    assert!(matches!(
        simplify(&o, least - 1),
        Err(SimplifyError::EmptyInner { .. })
    ));
    // Through the solver the error is a SolveError naming the budget.
    let options = SolverOptions {
        simplify: Some(12),
        ..Default::default()
    };
    let Err(e) = solve_spatial(&o, 0.0, &options) else {
        panic!("refused");
    };
    assert!(matches!(e, SolveError::Simplify(_)), "{e}");
    assert!(e.to_string().contains("simplify = 12") && e.to_string().contains(&least.to_string()));
}

#[test]
fn a_plate_thinner_than_the_finest_cell_is_refused() {
    // A 4 × 4 plate 1e-4 thick: a cell of the finest level (side 4/256)
    // always meets a face, so no inner cell exists at any level.
    let o = object(&box_tris([0.0, 0.0, 0.0], [4.0, 4.0, 1e-4]));
    assert!(matches!(
        simplify(&o, 100_000),
        Err(SimplifyError::TooThin { .. })
    ));
}

#[test]
fn an_open_surface_is_simplified_around_its_capped_solid() {
    // The box with no top and a skew rim (tests/soup.rs): its cap, a cone
    // from (0.5, 0.5, 1.3) over the rim, closes it (volume 1.3, the rim's
    // mean height). Cells met by the cap are surface cells, so the
    // approximations nest around the capped solid; marking only the
    // triangles' cells would let the grid's outside reach through the hole
    // into the box.
    let o = object(&saddle_rimmed_box(false));
    assert_eq!(o.repairs().open_edges, 4);
    assert!((o.volume() - 1.3).abs() < 1e-12, "{}", o.volume());
    for k in [200, 2000] {
        let s = simplified(&o, k);
        assert_nested(&o, &s, 4);
        assert!(s.inner.object.volume() <= 1.3 && 1.3 <= s.outer.object.volume());
    }
}

#[test]
fn polygons_are_not_simplified() {
    let o = cagecheck::object::plane::PolygonalObject::new(&[vec![
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 1.0],
        [0.0, 1.0],
    ]])
    .expect("a square");
    let options = SolverOptions {
        simplify: Some(100),
        ..Default::default()
    };
    let Err(e) = cagecheck::solve::solve_planar(&o, 0.0, &options) else {
        panic!("refused");
    };
    assert!(e.to_string().contains("polygons are solved exactly"), "{e}");
}

/// The estimate of the solve of a solution's (answer) free space.
fn estimate(s: &SpatialSolution, limit: f64) -> MemoryEstimate {
    MemoryEstimate::of(s.map.space(), limit)
}

/// The torus's exact solve's estimate, from a solve whose fallback fails
/// too (nothing fits in a kilobyte).
fn torus_estimate() -> MemoryEstimate {
    let tiny = SolverOptions {
        memory_limit_gb: 1e-6,
        ..Default::default()
    };
    match solve_spatial(&torus(), 0.0, &tiny) {
        // Halved to a budget whose inner approximation is empty.
        Err(SolveError::FallbackFailed { estimate, .. }) => estimate,
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("solved in 1 kB"),
    }
}

#[test]
fn over_the_memory_limit_a_mesh_is_solved_simplified() {
    // Just enough: the cup is solved as it is.
    let cup = moved_cup();
    let exact = solve(&cup);
    let e = estimate(&exact, f64::INFINITY);
    let enough = SolverOptions {
        memory_limit_gb: e.bytes / 1e9 * 1.0001,
        ..Default::default()
    };
    let s = solve_spatial(&cup, 0.0, &enough).expect("solvable");
    assert!(s.over_memory.is_none() && s.simplification.is_none());
    assert_eq!(s.map.cage_sets().len(), exact.map.cage_sets().len());
    // Just too little for the torus: nested approximations of
    // FALLBACK_TRIANGLES, halved until their solve fits, exactly as that
    // `simplify` gives.
    let o = torus();
    let full = torus_estimate();
    let limit = full.bytes * 0.9999;
    let short = SolverOptions {
        memory_limit_gb: limit / 1e9,
        ..Default::default()
    };
    let s = solve_spatial(&o, 0.0, &short).expect("solvable");
    let e = s.over_memory.expect("the exact solve's estimate");
    assert_eq!(
        (e.cells, e.portals, e.bytes),
        (full.cells, full.portals, full.bytes)
    );
    assert!(e.over());
    let budget = s.simplification.as_ref().expect("simplified").budget;
    assert!(
        (0..10).any(|j| budget == FALLBACK_TRIANGLES >> j),
        "budget {budget}"
    );
    assert!(!estimate(&s, limit).over(), "the fallback fits");
    if budget < FALLBACK_TRIANGLES {
        // Twice the budget does not fit.
        let larger = SolverOptions {
            simplify: Some(2 * budget),
            ..short
        };
        assert!(matches!(
            solve_spatial(&o, 0.0, &larger),
            Err(SolveError::OverMemory(_))
        ));
    }
    let asked = SolverOptions {
        simplify: Some(budget),
        ..Default::default()
    };
    let asked = solve_spatial(&o, 0.0, &asked).expect("solvable");
    let sets = |s: &SpatialSolution| -> Vec<(u64, Vec<(usize, usize)>)> {
        s.map
            .cage_sets()
            .iter()
            .map(|c| (c.critical_distance.to_bits(), c.nodes.clone()))
            .collect()
    };
    assert!(!sets(&s).is_empty());
    assert_eq!(sets(&s), sets(&asked));
    assert!(asked.over_memory.is_none());
}

#[test]
fn a_polygon_over_the_memory_limit_is_refused() {
    let o = cagecheck::object::plane::PolygonalObject::new(&common::random_star(300, 0.5, 2))
        .expect("a star");
    let options = SolverOptions {
        memory_limit_gb: 1e-3,
        ..Default::default()
    };
    let Err(SolveError::OverMemory(e)) = cagecheck::solve::solve_planar(&o, 0.0, &options) else {
        panic!("refused for memory");
    };
    let exact =
        cagecheck::solve::solve_planar(&o, 0.0, &SolverOptions::default()).expect("solvable");
    let space = exact.map.space();
    assert_eq!(
        (e.cells, e.portals),
        (space.cell_count(), space.portals().len())
    );
    assert_eq!(e.limit, 1e6);
    assert!(e.bytes > e.limit);
    let text = SolveError::OverMemory(e).to_string();
    assert!(
        text.contains(&format!("{} cells", e.cells)) && text.contains("memory_limit_gb = 0.001"),
        "{text}"
    );
}

// ---------------------------------------------------------------------------
// The binary.

/// A scenario of the cup of `tests/spatial.rs` with these `[solver]`
/// lines, written to `name`.
fn cup_scenario(dir: &TempDir, name: &str, solver: &str) -> std::path::PathBuf {
    dir.write("cup.obj", &to_obj(&cup(2.0, 1.0, 0.5, 2.0)));
    dir.write(name, &format!("[object]\nmesh = \"cup.obj\"\n{solver}"))
}

#[test]
fn cli_flag_and_scenario_key_simplify() {
    let dir = TempDir::new("simplify");
    let plain = cup_scenario(&dir, "plain.toml", "");
    let by_flag = run_ok(&[
        "solve".as_ref(),
        plain.as_os_str(),
        "--json".as_ref(),
        "--simplify".as_ref(),
        "200".as_ref(),
    ]);
    let v: serde_json::Value = serde_json::from_str(by_flag.trim()).expect("JSON");
    let x = &v["simplification"];
    assert_eq!(x["budget"], 200);
    for side in ["inner", "outer"] {
        assert!(num(&x[side]["triangles"]) <= 200.0, "{x}");
        assert!(
            num(&x[side]["triangles"]) <= 12.0 * num(&x[side]["boxes"]),
            "{x}"
        );
    }
    assert!(num(&x["inner"]["volume"]) <= num(&x["object_volume"]));
    assert!(num(&x["object_volume"]) <= num(&x["outer"]["volume"]));
    let sets = v["cage_sets"].as_array().expect("cage sets");
    assert!(!sets.is_empty());
    // The cup's δ* = sqrt((l − c)² + b²) = sqrt(1² + 0.5²) (derived as for
    // the U in tests/spatial.rs) lies in the bracket of the set caging a
    // finger in the cavity and one below.
    let exact = (1.25f64).sqrt();
    assert!(
        sets.iter().any(|s| {
            let b = &s["critical_distance_bracket"];
            b[1].is_number() && num(&b[0]) <= exact && exact <= num(&b[1])
        }),
        "{v}"
    );
    // The scenario key gives the same simplification.
    let by_key = cup_scenario(&dir, "key.toml", "[solver]\nsimplify = 200\n");
    let w = solve_json(&by_key);
    assert_eq!(w["simplification"], v["simplification"]);
    // Without it there is none.
    assert_eq!(
        solve_json(&plain)["simplification"],
        serde_json::Value::Null
    );
    // The summary says what was simplified.
    let text = run_ok(&["solve".as_ref(), by_key.as_os_str()]);
    assert!(
        text.contains("simplified to at most 200 triangles"),
        "{text}"
    );
    assert!(
        text.contains("inner: level") && text.contains("outer: level"),
        "{text}"
    );
}

#[test]
fn cli_memory_limit_falls_back_and_says_so() {
    let dir = TempDir::new("memory-limit");
    let torus = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/meshes/torus_textured.obj"
    );
    let plain = dir.write("plain.toml", &format!("[object]\nmesh = \"{torus}\"\n"));
    let full = torus_estimate();
    // What the summary says of it (under 1 GB, so in MB).
    assert!(full.bytes < 1e9);
    let needed = format!(
        "about {:.0} MB for {} cells and {} portals",
        full.bytes / 1e6,
        full.cells,
        full.portals
    );
    let limit = format!("{}", full.bytes / 1e9 * 0.9999);
    let by_flag = run_ok(&[
        "solve".as_ref(),
        plain.as_os_str(),
        "--json".as_ref(),
        "--memory-limit-gb".as_ref(),
        limit.as_ref(),
    ]);
    let v: serde_json::Value = serde_json::from_str(by_flag.trim()).expect("JSON");
    let x = &v["over_memory"];
    assert_eq!(
        (num(&x["cells"]), num(&x["portals"])),
        (full.cells as f64, full.portals as f64),
        "{x}"
    );
    assert_eq!(num(&x["estimated_bytes"]), full.bytes, "{x}");
    assert!(num(&x["estimated_bytes"]) > num(&x["limit_bytes"]), "{x}");
    assert!(v["simplification"]["budget"].is_number(), "{v}");
    // The scenario key does the same; the summary says why.
    let key = dir.write(
        "key.toml",
        &format!("[object]\nmesh = \"{torus}\"\n[solver]\nmemory_limit_gb = {limit}\n"),
    );
    assert_eq!(solve_json(&key)["over_memory"], v["over_memory"]);
    let text = run_ok(&["solve".as_ref(), key.as_os_str()]);
    assert!(
        text.contains(&format!("the exact solve would need {needed}"))
            && text.contains("solved on nested approximations instead"),
        "{text}"
    );
    // A limit nothing fits is refused, naming both failures.
    assert_rejected(
        &run(&[
            "solve".as_ref(),
            plain.as_os_str(),
            "--memory-limit-gb".as_ref(),
            "1e-6".as_ref(),
        ]),
        &[
            &format!("would need {needed}"),
            "solving nested approximations instead failed",
        ],
    );
    // Bad limits are bad input.
    let cup = cup_scenario(&dir, "cup.toml", "");
    for bad in ["0", "-1", "lots", "inf"] {
        assert_rejected(
            &run(&[
                "solve".as_ref(),
                cup.as_os_str(),
                "--memory-limit-gb".as_ref(),
                bad.as_ref(),
            ]),
            &[&format!("--memory-limit-gb {bad}")],
        );
    }
    let zero = cup_scenario(&dir, "zero.toml", "[solver]\nmemory_limit_gb = 0\n");
    assert_rejected(
        &run(&["solve".as_ref(), zero.as_os_str()]),
        &["memory_limit_gb", "greater than 0"],
    );
}

#[test]
fn cli_rejects_bad_budgets() {
    let dir = TempDir::new("simplify-bad");
    let s = cup_scenario(&dir, "plain.toml", "");
    let run_k = |k: &str| {
        run(&[
            "solve".as_ref(),
            s.as_os_str(),
            "--simplify".as_ref(),
            k.as_ref(),
        ])
    };
    assert_rejected(&run_k("0"), &["--simplify 0", "at least 12"]);
    assert_rejected(&run_k("ten"), &["--simplify ten", "not a whole number"]);
    assert_rejected(&run_k("12"), &["simplify = 12", "least budget"]);
    let key = cup_scenario(&dir, "key.toml", "[solver]\nsimplify = 3\n");
    assert_rejected(
        &run(&["solve".as_ref(), key.as_os_str()]),
        &["simplify", "at least 12"],
    );
}
