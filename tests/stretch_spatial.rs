//! Stretching cages of polyhedra: a box with a square hole in its lid in
//! closed form, shapes with no stretching cage, a sealed cavity, rigid
//! motions, box margin, and stretching escape paths.

mod common;

use cagecheck::cage::Placement;
use cagecheck::decompose::space::SpatialFreeSpace;
use cagecheck::free_space::{CellTable, Cells, FreeSpace};
use cagecheck::geometry::Closest;
use cagecheck::object::mesh_format::{parse_obj, RawMesh};
use cagecheck::object::space::{GrownPolyhedron, PolyhedralObject};
use cagecheck::solve::{solve_spatial, SolverOptions, SpatialSolution};
use cagecheck::stretch::{StretchAnswer, StretchMap};
use common::solid::*;
use common::{assert_same_stretch, pair_widest, solve3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A closed box with cavity K = [-w, w]² × [0, h], walls of thickness t,
/// and a square hole [-n, n]² through its lid.
fn lidded_box(w: f64, h: f64, n: f64, t: f64) -> RawMesh {
    let xs = [-w - t, -w, -n, n, w, w + t];
    grid_solid(&xs, &xs, &[-t, 0.0, h, h + t], |i, j, k| {
        let cavity = (1..=3).contains(&i) && (1..=3).contains(&j) && k == 1;
        let hole = i == 2 && j == 2 && k == 2;
        !cavity && !hole
    })
}

fn at(s: &SpatialSolution, a: [f64; 3], b: [f64; 3]) -> StretchAnswer {
    s.stretch
        .query(s.map.space(), &Placement { a, b })
        .unwrap_or_else(|e| panic!("placement {a:?} {b:?}: {e}"))
}

fn random_in(rng: &mut ChaCha8Rng, lo: [f64; 3], hi: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| lo[i] + (hi[i] - lo[i]) * rng.random::<f64>())
}

fn dist(p: [f64; 3], q: [f64; 3]) -> f64 {
    (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>().sqrt()
}

/// Both fingers in K. The first finger to leave K crosses the entrance
/// E = [-n, n]² × {h} with the other still in K, so σ*(x) ≤ min([x], S),
/// S = max over E × K of the separation: from e = (x, y, h) the farthest
/// point of K is the bottom corner (∓w, ∓w, 0), at
/// √((w + |x|)² + (w + |y|)² + h²), widest at the corners of E:
/// S = √(2(w + n)² + h²).
/// And σ*(x) ≥ min([x], S): the ascent (K is convex) takes x to a corner
/// pair without narrowing; moving one finger along edges of K to the
/// corner opposite the other only widens (each step moves one coordinate
/// away from the other finger's); of a space-diagonal pair one finger is on
/// the lid's underside, and moving it straight to the nearest corner of E
/// narrows monotonically to S ((x + w)² + (y + w)² + h² falls as x, y fall
/// from w to n); from there it rises through the hole, away from the other.
/// The widest grasp is the space diagonal √(8w² + h²).
#[test]
fn lidded_box_closed_form() {
    let (w, h, n, t) = (1.0, 1.2, 0.3, 0.25);
    let s = solve3(&lidded_box(w, h, n, t));
    let sigma = (2.0 * (w + n).powi(2) + h * h).sqrt();
    let widest = (8.0 * w * w + h * h).sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for _ in 0..1500 {
        let a = random_in(&mut rng, [-w, -w, 0.0], [w, w, h]);
        let b = random_in(&mut rng, [-w, -w, 0.0], [w, w, h]);
        let f = dist(a, b);
        let ans = at(&s, a, b);
        let want = f.min(sigma);
        assert!(
            (ans.critical_distance - want).abs() <= 1e-9,
            "at {a:?} {b:?}: σ* {} want {want}",
            ans.critical_distance
        );
        assert_eq!(ans.caged, f > sigma + 1e-9);
        if ans.caged {
            let set = &s.stretch.stretching_sets()[ans.stretching_set.expect("a set")];
            assert!((set.critical_distance - sigma).abs() <= 1e-9, "{set:?}");
            assert!((set.widest.separation() - widest).abs() <= 1e-9, "{set:?}");
        }
    }
}

/// A convex solid cages nothing (both fingers outside a convex K escape by
/// a translation along the sum of the outward normals at their nearest
/// points, at constant separation); a cup's mouth is a whole side of its
/// box-shaped cavity, so there S is the cavity's diagonal, the widest grasp
/// in it. A sealed cavity shuts a finger in: σ* = −∞.
#[test]
fn convex_open_and_sealed_solids() {
    let cube = grid_solid(&[0.0, 1.0], &[0.0, 1.0], &[0.0, 1.0], |_, _, _| true);
    for mesh in [cube, cup(2.0, 1.0, 0.5, 3.0)] {
        let s = solve3(&mesh);
        assert!(
            s.stretch.stretching_sets().is_empty(),
            "{:?}",
            s.stretch.stretching_sets()
        );
        let tris = triangles(&fan(mesh.clone()));
        let b = s.map.space().bounds();
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        let mut checked = 0;
        while checked < 300 {
            let (a, c) = (
                random_in(&mut rng, b.min, b.max),
                random_in(&mut rng, b.min, b.max),
            );
            if inside(&tris, a) || inside(&tris, c) {
                continue;
            }
            checked += 1;
            let ans = at(&s, a, c);
            assert!(!ans.caged && (ans.critical_distance - ans.separation).abs() <= 1e-9);
        }
    }
    let xs = [-1.5, -0.5, 0.5, 1.5];
    let hollow = grid_solid(&xs, &xs, &xs, |i, j, k| !(i == 1 && j == 1 && k == 1));
    let s = solve3(&hollow);
    let ans = at(&s, [0.1, 0.0, 0.2], [3.0, 0.0, 0.0]);
    assert!(ans.caged && ans.critical_distance == f64::NEG_INFINITY);
    assert!(s
        .stretch
        .stretching_sets()
        .iter()
        .any(|t| t.critical_distance == f64::NEG_INFINITY));
    assert!(s
        .stretch
        .escape_path(
            s.map.space(),
            &Placement {
                a: [0.1, 0.0, 0.2],
                b: [3.0, 0.0, 0.0]
            }
        )
        .is_err());
}

#[test]
fn rigid_motion_and_margin_change_nothing() {
    let mesh = lidded_box(1.0, 1.2, 0.3, 0.25);
    let base = solve3(&mesh);
    let motion = random_rigid(5);
    let moved = solve3(&map_mesh(&mesh, &motion));
    let (object, _) = PolyhedralObject::new(&mesh).expect("valid");
    let wide = solve_spatial(
        &object,
        0.0,
        &SolverOptions {
            box_margin: 2.0,
            ..Default::default()
        },
    )
    .expect("solvable");
    let close = |x: f64, y: f64| x == y || (x - y).abs() <= 1e-8 * x.abs().max(1.0);
    let sigmas = |s: &SpatialSolution| {
        let mut v: Vec<f64> = s
            .stretch
            .stretching_sets()
            .iter()
            .map(|t| t.critical_distance)
            .collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let want = sigmas(&base);
    assert!(!want.is_empty());
    for other in [&moved, &wide] {
        let got = sigmas(other);
        assert_eq!(want.len(), got.len(), "{want:?} vs {got:?}");
        assert!(
            want.iter().zip(&got).all(|(x, y)| close(*x, *y)),
            "{want:?} vs {got:?}"
        );
    }
    let tris = triangles(&fan(mesh.clone()));
    let b = base.map.space().bounds();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let mut checked = 0;
    while checked < 300 {
        let (a, c) = (
            random_in(&mut rng, b.min, b.max),
            random_in(&mut rng, b.min, b.max),
        );
        if inside(&tris, a) || inside(&tris, c) {
            continue;
        }
        checked += 1;
        let x = at(&base, a, c).critical_distance;
        let y = at(&moved, motion(a), motion(c)).critical_distance;
        let z = at(&wide, a, c).critical_distance;
        assert!(close(x, y) && close(x, z), "{x} {y} {z} at {a:?} {c:?}");
    }
}

/// Paths move one finger at a time, never narrower than σ*(x), and end
/// with a finger on the box wall.
#[test]
fn stretching_escape_paths_in_space() {
    let s = solve3(&lidded_box(1.0, 1.2, 0.3, 0.25));
    let space = s.map.space();
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    for _ in 0..60 {
        let a = random_in(&mut rng, [-1.0, -1.0, 0.0], [1.0, 1.0, 1.2]);
        let b = random_in(&mut rng, [-1.0, -1.0, 0.0], [1.0, 1.0, 1.2]);
        let x = Placement { a, b };
        let sigma = at(&s, a, b).critical_distance;
        let path = s.stretch.escape_path(space, &x).expect("an escape");
        assert_eq!(path.waypoints[0], x);
        for w in path.waypoints.windows(2) {
            let (p, q) = (&w[0], &w[1]);
            assert!(
                p.a == q.a || p.b == q.b,
                "one finger at a time: {p:?} → {q:?}"
            );
            for k in 0..=32 {
                let t = k as f64 / 32.0;
                let m = |u: [f64; 3], v: [f64; 3]| -> [f64; 3] {
                    std::array::from_fn(|i| u[i] + t * (v[i] - u[i]))
                };
                assert!(dist(m(p.a, q.a), m(p.b, q.b)) >= sigma - 1e-9);
            }
        }
        let end = path.waypoints.last().expect("nonempty");
        assert!(
            space.on_box_wall(end.a) || space.on_box_wall(end.b),
            "{end:?}"
        );
    }
}

/// Möller–Trumbore with the triangle grown by `eps` (grazing counts): true
/// when segment pq meets the triangle.
fn segment_meets(p: [f64; 3], q: [f64; 3], t: &[[f64; 3]; 3], eps: f64) -> bool {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let d = sub(q, p);
    let (e1, e2) = (sub(t[1], t[0]), sub(t[2], t[0]));
    let h = cross(d, e2);
    let a = dot(e1, h);
    if a.abs() < 1e-14 {
        // Parallel: the grid's moves never run inside a face's plane here
        // except along walls, which the end points' containment settles.
        return false;
    }
    let f = 1.0 / a;
    let s = sub(p, t[0]);
    let u = f * dot(s, h);
    let qv = cross(s, e1);
    let v = f * dot(d, qv);
    let w = f * dot(e2, qv);
    u >= -eps && v >= -eps && u + v <= 1.0 + eps && (-eps..=1.0 + eps).contains(&w)
}

/// A voxel oracle for stretching, independent of the solver: a jittered
/// grid, one finger at a time along 26-neighbourhood moves that meet no
/// triangle, a move's value its least separation, targets a finger at a
/// border point (outside the object's bounding box) with the other in the
/// outer component, widest paths by a max–min Dijkstra. Every grid path is
/// a real motion, so the solver's σ* is never below the oracle's.
#[test]
fn lidded_box_never_below_voxel_oracle() {
    let mesh = lidded_box(1.0, 1.2, 0.3, 0.25);
    let s = solve3(&mesh);
    let tris = triangles(&fan(mesh.clone()));
    let (h, margin): (f64, f64) = (0.27, 0.3);
    let (lo, hi): ([f64; 3], [f64; 3]) = ([-1.25, -1.25, -0.25], [1.25, 1.25, 1.45]);
    let n: [usize; 3] =
        std::array::from_fn(|i| ((hi[i] - lo[i] + 2.0 * margin) / h).ceil() as usize + 1);
    let mut rng = ChaCha8Rng::seed_from_u64(25);
    let mut id = vec![usize::MAX; n[0] * n[1] * n[2]];
    let (mut points, mut border) = (Vec::new(), Vec::new());
    let cell = |i: usize, j: usize, k: usize| (k * n[1] + j) * n[0] + i;
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let ijk = [i, j, k];
                let p: [f64; 3] = std::array::from_fn(|c| {
                    lo[c] - margin + ijk[c] as f64 * h + (rng.random::<f64>() - 0.5) * 0.2 * h
                });
                if inside(&tris, p) {
                    continue;
                }
                id[cell(i, j, k)] = points.len();
                if (0..3).any(|c| ijk[c] == 0 || ijk[c] + 1 == n[c]) {
                    border.push(points.len());
                }
                points.push(p);
            }
        }
    }
    let g = points.len();
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); g];
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let u = id[cell(i, j, k)];
                if u == usize::MAX {
                    continue;
                }
                for dk in -1i64..=1 {
                    for dj in -1i64..=1 {
                        for di in -1i64..=1 {
                            let (ii, jj, kk) = (i as i64 + di, j as i64 + dj, k as i64 + dk);
                            if (di, dj, dk) <= (0, 0, 0)
                                || ii < 0
                                || jj < 0
                                || kk < 0
                                || ii >= n[0] as i64
                                || jj >= n[1] as i64
                                || kk >= n[2] as i64
                            {
                                continue;
                            }
                            let v = id[cell(ii as usize, jj as usize, kk as usize)];
                            if v != usize::MAX
                                && !tris
                                    .iter()
                                    .any(|t| segment_meets(points[u], points[v], t, 1e-9))
                            {
                                adj[u].push(v as u32);
                                adj[v].push(u as u32);
                            }
                        }
                    }
                }
            }
        }
    }
    let value = pair_widest(&points, &adj, &border);
    let mut caged_in_oracle = 0;
    for u in 0..g {
        for v in 0..g {
            let o = value[u * g + v];
            let d = at(&s, points[u], points[v]).critical_distance;
            assert!(
                d >= o - 1e-9,
                "solver σ* {d} below the oracle's {o} at {:?} {:?}",
                points[u],
                points[v]
            );
            caged_in_oracle += (o < dist(points[u], points[v]) - 1e-9) as usize;
        }
    }
    assert!(caged_in_oracle > 0, "the grid reaches into the cavity");
}

/// The spatial free space with every method but `ray_to_box` forwarded: a
/// stretching search over it is shown no node that leaves at its peak, so
/// it refines every node and sweeps every portal face.
struct NoRays<'a>(&'a SpatialFreeSpace);

impl FreeSpace<3> for NoRays<'_> {
    type Obstacle = GrownPolyhedron;
    fn cell_table(&self) -> &CellTable<3> {
        self.0.cell_table()
    }
    fn portal_to_cell(&self, portal: usize, cell: usize) -> Closest<3> {
        self.0.portal_to_cell(portal, cell)
    }
    fn cell_to_cell(&self, a: usize, b: usize) -> Closest<3> {
        self.0.cell_to_cell(a, b)
    }
    fn wall_to_wall(&self, a: usize, b: usize) -> f64 {
        self.0.wall_to_wall(a, b)
    }
    fn outside_by(&self, cell: usize, p: [f64; 3]) -> f64 {
        self.0.outside_by(cell, p)
    }
    fn cell_vertices(&self, cell: usize) -> &[[f64; 3]] {
        self.0.cell_vertices(cell)
    }
    fn cell_edges(&self, cell: usize) -> &[[u32; 2]] {
        self.0.cell_edges(cell)
    }
    fn portal_vertices(&self, portal: usize) -> &[[f64; 3]] {
        self.0.portal_vertices(portal)
    }
    fn locate(&self, p: [f64; 3]) -> Option<usize> {
        self.0.locate(p)
    }
    fn cells_at(&self, p: [f64; 3]) -> Cells {
        self.0.cells_at(p)
    }
}

/// Nodes that leave at their peaks (every local maximum of the skeleton
/// leaves by one finger's straight move away from the other) are neither
/// refined nor swept. Against the search shown none: on the lidded box (a
/// stretching cage), the cup for point and round fingers and the sandwiched
/// I-beam, the same stretching sets (σ*, widest grasp, nodes) and, at
/// random placements, the same σ*, cage and set, and the σ* of the refined
/// node to within the tie tolerance. On the torus of tests/data, whose 29 sets are shallow
/// rounding artefacts, the sets kept are sets of the full search, and a set
/// dropped has a widest grasp that escapes without narrowing: a straight
/// move out that meets no triangle. Escape paths never narrow below σ*(x)
/// and end with a finger on the box wall.
#[test]
fn nodes_leaving_at_their_peaks_change_no_answer() {
    let torus = {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/meshes/torus_textured.obj"
        );
        parse_obj(&std::fs::read_to_string(path).expect("the torus is in tests/data"))
            .expect("an OBJ file")
    };
    let meshes = [
        ("lidded box", lidded_box(1.0, 1.2, 0.3, 0.25), 0.0, true),
        ("cup", cup(1.0, 0.7, 0.3, 1.5), 0.0, true),
        ("cup, round fingers", cup(1.0, 0.7, 0.3, 1.5), 0.05, true),
        (
            "sandwiched I-beam",
            sandwiched_i_beam(2.0, 0.4, 0.3, 2.0, 2.0, 0.3),
            0.0,
            true,
        ),
        ("torus", torus, 0.0, false),
    ];
    for (name, mesh, radius, same) in meshes {
        let (object, _) = PolyhedralObject::new(&mesh).expect("valid");
        let s = solve_spatial(&object, radius, &SolverOptions::default()).expect("solvable");
        let space = s.map.space();
        let plain = NoRays(space);
        let all = StretchMap::new(&plain);
        let fast = &s.stretch;
        assert!(
            fast.stats().refined_nodes < all.stats().refined_nodes,
            "{name}"
        );
        let tris = triangles(&fan(mesh.clone()));
        let b = space.bounds();
        // A path never narrower than `level`, one finger at a time, ending
        // on the box wall; a last move onto the wall meets no triangle.
        let check_path = |x: &Placement<3>, level: f64, at: &str| {
            let path = fast.escape_path(space, x).expect("an escape");
            assert_eq!(path.waypoints[0], *x, "{at}");
            assert!(path.min_separation >= level - 1e-9, "{at}");
            for w in path.waypoints.windows(2) {
                assert!(w[0].a == w[1].a || w[0].b == w[1].b, "{at}");
            }
            let end = path.waypoints.last().expect("nonempty");
            assert!(
                space.on_box_wall(end.a) || space.on_box_wall(end.b),
                "{at}: {end:?}"
            );
            if radius == 0.0 && path.waypoints.len() >= 2 {
                let w = &path.waypoints[path.waypoints.len() - 2..];
                let (from, to) = if w[0].a == w[1].a {
                    (w[0].b, w[1].b)
                } else {
                    (w[0].a, w[1].a)
                };
                let start: [f64; 3] = std::array::from_fn(|k| from[k] + 1e-6 * (to[k] - from[k]));
                let out = space.on_box_wall(to) && !space.on_box_wall(from);
                assert!(!out || !segment_crosses(&tris, start, to), "{at}: {w:?}");
            }
        };
        let sets = |m: &StretchMap<3>| -> Vec<_> {
            m.stretching_sets()
                .iter()
                .map(|t| (t.critical_distance.to_bits(), t.widest, t.nodes.clone()))
                .collect()
        };
        let (kept, full) = (sets(fast), sets(&all));
        if same {
            assert_eq!(kept, full, "{name}");
        } else {
            assert!(kept.iter().all(|k| full.contains(k)), "{name}");
            assert!(
                kept.len() < full.len(),
                "{name}: the shortcut drops artefacts"
            );
            for dropped in full.iter().filter(|f| !kept.contains(f)) {
                let x = dropped.1;
                let at = format!("{name}: dropped set at {x:?}");
                let got = fast.query(space, &x).expect("a free placement");
                assert!(!got.caged, "{at}");
                check_path(&x, x.separation(), &at);
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(26);
        let mut checked = 0;
        while checked < 400 {
            let x = Placement {
                a: random_in(&mut rng, b.min, b.max),
                b: random_in(&mut rng, b.min, b.max),
            };
            let (Ok(got), Ok(want)) = (fast.query(space, &x), all.query(&plain, &x)) else {
                continue;
            };
            checked += 1;
            let at = format!("{name} at {x:?}");
            if same || !want.caged {
                assert_same_stretch(&got, &want, space.tolerance(), &at);
            } else {
                assert!(got.critical_distance >= want.critical_distance, "{at}");
            }
            if got.critical_distance > f64::NEG_INFINITY {
                check_path(&x, got.critical_distance, &at);
            }
        }
    }
}
