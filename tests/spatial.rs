//! The polyhedral solver: hand-derived cases, the decomposition's
//! invariants, distances against brute force, the voxel oracle, rigid
//! invariance, and prisms that must give the planar answer.

mod common;

use cagecheck::cage::Placement;
use cagecheck::free_space::FreeSpace;
use cagecheck::object::space::PolyhedralObject;
use cagecheck::polytope::{closest_features, Features};
use common::solid::*;
use common::*;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

/// Sandwiched I-beam (flange width W, web w, flange thickness t, plates p):
/// a finger leaving its pocket must pass the plane x = ∓W/2 outside the
/// beam's outline, either beyond a flange (√(((W+w)/2)² + t²)) or beyond a
/// plate (√(((W+w)/2)² + p²)) while the other waits in its pocket; or both
/// leave, at W. The tightest grasp squeezes the web.
#[test]
fn sandwiched_i_beam_closed_form() {
    for (wf, w, t, h, l, p) in [
        (4.0, 1.0, 0.5, 3.0, 2.0, 0.3),
        (4.0, 1.0, 0.5, 3.0, 2.0, 0.8),
        (3.0, 0.6, 0.4, 2.0, 3.0, 0.2),
    ] {
        let s = solve3(&sandwiched_i_beam(wf, w, t, h, l, p));
        let half = (wf + w) / 2.0;
        let expected = (half * half + t.min(p).powi(2)).sqrt().min(wf);
        let sets = s.map.cage_sets();
        assert_eq!(sets.len(), 1, "{:?}", critical_distances(&s));
        assert!(
            close(sets[0].critical_distance, expected),
            "{} vs {expected}",
            sets[0].critical_distance
        );
        assert!(close(sets[0].tightest.separation(), w));
        let x = Placement {
            a: [-(w + wf) / 4.0, 0.0, 0.0],
            b: [(w + wf) / 4.0, 0.0, 0.0],
        };
        let q = s.map.query(&x).unwrap();
        assert!(q.caged && close(q.critical_distance, expected));
    }
}

/// Cup (outer half-width l, cavity half-width c, bottom b, height h): the
/// lower finger must round a bottom edge while the upper waits in the
/// cavity's corner, √((l−c)² + b²), unless leaving over the rim (≥ h) is
/// cheaper. As the planar U, with edges for corners.
#[test]
fn cup_closed_form() {
    for (l, c, b, h) in [
        (2.0, 1.0, 0.5, 3.0),
        (1.5, 1.2, 0.1, 0.8),
        (3.0, 1.0, 0.5, 1.2),
    ] {
        let s = solve3(&cup(l, c, b, h));
        let expected = ((l - c).powi(2) + b * b).sqrt().min(h);
        let sets = s.map.cage_sets();
        assert_eq!(sets.len(), 1, "{:?}", critical_distances(&s));
        assert!(
            close(sets[0].critical_distance, expected),
            "cup {l} {c} {b} {h}: {} vs {expected}",
            sets[0].critical_distance
        );
        assert!(close(sets[0].tightest.separation(), b));
    }
}

/// The cup's closed form holds at every accepted size, from just above
/// the least (`SIZE_RANGE`) to just below the greatest, with coordinates
/// rounded by the scaling (a power of ten, not of two), and sizes outside
/// are refused rather than answered. At 1e-8 the splitting planes' sections
/// once carried an absolute term, which rounded their points to about 1e-16
/// whatever the object's size, and the cup gained false shallow sets.
#[test]
fn the_cup_scales_across_the_accepted_sizes() {
    use cagecheck::object::space::{MeshError, SIZE_RANGE};
    let (l, c, b, h) = (2.0, 1.0, 0.5, 3.0);
    let unit = cup(l, c, b, h);
    let size = 2.0 * l;
    let expected = ((l - c).powi(2) + b * b).sqrt();
    let scaled = |k: f64| map_mesh(&unit, |p| p.map(|x| x * k));
    for k in [
        1.01 * SIZE_RANGE.0 / size,
        1e-20,
        1.3e-8,
        1e-8,
        1e-3,
        1e3,
        1e12,
        0.99 * SIZE_RANGE.1 / size,
    ] {
        let s = solve3(&scaled(k));
        let sets = s.map.cage_sets();
        assert_eq!(sets.len(), 1, "scale {k:e}: {:?}", critical_distances(&s));
        assert!(
            close(sets[0].critical_distance / k, expected),
            "scale {k:e}: {} vs {}",
            sets[0].critical_distance / k,
            expected
        );
        assert!(close(sets[0].tightest.separation() / k, b), "scale {k:e}");
        assert!(s.stretch.stretching_sets().is_empty(), "scale {k:e}");
    }
    for k in [
        0.99 * SIZE_RANGE.0 / size,
        1e-40,
        1.01 * SIZE_RANGE.1 / size,
    ] {
        let m = scaled(k);
        for got in [
            PolyhedralObject::new(&m).map(|_| ()),
            PolyhedralObject::repaired(&m).map(|_| ()),
        ] {
            assert!(
                matches!(got, Err(MeshError::Size { size }) if (size / (k * 4.0) - 1.0).abs() < 1e-12),
                "scale {k:e}: {got:?}"
            );
        }
    }
}

#[test]
fn convex_solids_cage_nothing_and_cavities_shut_in() {
    let cube = grid_solid(&[0.0, 1.0], &[0.0, 1.0], &[0.0, 1.0], |_, _, _| true);
    let s = solve3(&cube);
    assert!(s.map.cage_sets().is_empty());
    let q = s
        .map
        .query(&Placement {
            a: [-0.5, 0.5, 0.5],
            b: [1.5, 0.5, 0.5],
        })
        .unwrap();
    assert!(!q.caged && close(q.critical_distance, 2.0));

    let xs = [-1.0, -0.5, 0.5, 1.0];
    let hollow = grid_solid(&xs, &xs, &xs, |i, j, k| !(i == 1 && j == 1 && k == 1));
    let s = solve3(&hollow);
    for (a, b) in [
        ([0.0, 0.0, 0.0], [2.0, 0.0, 0.0]),
        ([0.1, 0.0, 0.2], [-0.2, 0.3, 0.0]),
    ] {
        let q = s.map.query(&Placement { a, b }).unwrap();
        assert!(q.caged && q.critical_distance.is_infinite());
    }
    assert!(s
        .map
        .escape_path(&Placement {
            a: [0.0; 3],
            b: [2.0, 0.0, 0.0]
        })
        .is_err());
}

/// Every cell convex, interiors disjoint, volumes add up to box minus
/// object, every portal on the boundary of both its cells.
#[test]
fn decomposition_invariants() {
    for mesh in [
        sandwiched_i_beam(4.0, 1.0, 0.5, 3.0, 2.0, 0.3),
        cup(2.0, 1.0, 0.5, 3.0),
        map_mesh(&cup(2.0, 1.0, 0.5, 3.0), random_rigid(3)),
    ] {
        let (object, _) = PolyhedralObject::new(&mesh).unwrap();
        let s = cagecheck::solve::solve_spatial(&object, 0.0, &Default::default()).unwrap();
        let space = s.map.space();
        let planes = space.planes();
        let eps = 1e-9 * space.bounds().longest_side();
        let mut total = 0.0;
        for (k, cell) in space.cells().iter().enumerate() {
            let v = cell.volume();
            assert!(v > 0.0);
            total += v;
            // Convex: every vertex on the inner side of every face plane.
            for f in &cell.faces {
                for g in &cell.faces {
                    for &p in &g.points {
                        let sd = planes[f.plane].signed(p) * if f.outward { 1.0 } else { -1.0 };
                        assert!(sd <= eps, "cell {k} is not convex");
                    }
                }
            }
            // Disjoint: no other cell holds this cell's centre.
            let c = cell.centre(eps);
            for (j, other) in space.cells().iter().enumerate() {
                if j != k {
                    assert!(
                        other.outside_by(c, planes) > eps,
                        "cells {k} and {j} overlap"
                    );
                }
            }
        }
        let b = space.bounds();
        let box_volume: f64 = (0..3).map(|i| b.max[i] - b.min[i]).product();
        assert!(
            (total - (box_volume - object.volume())).abs() <= 1e-9 * box_volume,
            "{total} vs {}",
            box_volume - object.volume()
        );
        for (p, poly) in space.portals().iter().zip(space.portal_polygons()) {
            for &c in &p.cells {
                for &v in poly {
                    assert!(
                        space.cells()[c].outside_by(v, planes).abs() <= 1e-7,
                        "portal vertex off cell {c}"
                    );
                }
            }
        }
    }
}

/// Exact convex–convex distances against dense sampling of both sets.
#[test]
fn portal_cell_distances_match_brute_force() {
    let s = solve3(&sandwiched_i_beam(4.0, 1.0, 0.5, 3.0, 2.0, 0.3));
    let space = s.map.space();
    let planes = space.planes();
    let sample_polygon = |poly: &[[f64; 3]]| -> Vec<[f64; 3]> {
        let mut out = Vec::new();
        let o = poly[0];
        for i in 1..poly.len() - 1 {
            for a in 0..=12 {
                for b in 0..=(12 - a) {
                    let (u, v) = (a as f64 / 12.0, b as f64 / 12.0);
                    out.push(std::array::from_fn(|k| {
                        o[k] + u * (poly[i][k] - o[k]) + v * (poly[i + 1][k] - o[k])
                    }));
                }
            }
        }
        out
    };
    let mut checked = 0;
    for (p, poly) in space.portal_polygons().iter().enumerate().take(12) {
        let ps = sample_polygon(poly);
        for k in 0..space.cell_count() {
            let exact = space.portal_to_cell(p, k);
            let cs: Vec<[f64; 3]> = space.cells()[k]
                .faces
                .iter()
                .flat_map(|f| sample_polygon(&f.points))
                .collect();
            let brute = ps
                .iter()
                .flat_map(|a| {
                    cs.iter()
                        .map(move |b| cagecheck::geometry::distance(*a, *b))
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                exact.distance <= brute + 1e-12,
                "exact {} above a sampled pair {brute}",
                exact.distance
            );
            let diam = space.cells()[k].bounds().longest_side().max(1.0);
            assert!(
                brute - exact.distance <= 0.2 * diam,
                "exact {} far below sampling {brute}",
                exact.distance
            );
            assert!(space.cells()[k].outside_by(exact.on_second, planes) <= 1e-9);
            checked += 1;
        }
    }
    assert!(checked > 0);
    // Skew edges: the case vertex–face enumeration misses.
    let a = Features::of_polygon(
        &[[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, -1.0, -1.0]],
        [0.0, -0.7071067811865475, 0.7071067811865475],
    );
    let b = Features::of_polygon(
        &[[0.0, -1.0, 1.0], [0.0, 1.0, 1.0], [-1.0, 1.0, 2.0]],
        [0.7071067811865475, 0.0, 0.7071067811865475],
    );
    let c = closest_features(&a, &b);
    assert!(close(c.distance, 1.0), "{}", c.distance);
}

/// Solver ≤ oracle at every grid placement; within a few h on the cup.
#[test]
fn voxel_oracle_bounds_the_solver() {
    for (mesh, h, wide) in [
        (cup(2.0, 1.0, 0.5, 3.0), 0.45, true),
        (sandwiched_i_beam(4.0, 1.0, 0.5, 3.0, 2.0, 0.3), 0.5, false),
    ] {
        let s = solve3(&mesh);
        let oracle = Oracle3::new(&mesh, h, 0.6, 11);
        let g = oracle.len();
        let mut gap: f64 = 0.0;
        for u in 0..g {
            for v in 0..g {
                let x = Placement {
                    a: oracle.points[u],
                    b: oracle.points[v],
                };
                let d = s
                    .map
                    .query(&x)
                    .expect("grid points are free")
                    .critical_distance;
                let o = oracle.at(u, v);
                assert!(
                    d <= o * (1.0 + 1e-9) + 1e-12,
                    "solver {d} above oracle {o} at {x:?}"
                );
                if o.is_finite() {
                    gap = gap.max(o - d);
                }
            }
        }
        if wide {
            assert!(gap <= 3.0 * h, "oracle exceeds solver by {gap} > 3h");
        }
    }
}

/// Random rigid motions change no critical distance (1e-9 relative).
#[test]
fn rigid_motions_change_nothing() {
    for mesh in [
        sandwiched_i_beam(4.0, 1.0, 0.5, 3.0, 2.0, 0.3),
        cup(2.0, 1.0, 0.5, 3.0),
    ] {
        let base = critical_distances(&solve3(&mesh));
        for seed in 0..4 {
            let moved = critical_distances(&solve3(&map_mesh(&mesh, random_rigid(seed))));
            assert_eq!(base.len(), moved.len(), "{base:?} vs {moved:?}");
            for (a, b) in base.iter().zip(&moved) {
                assert!((a - b).abs() <= 1e-9 * a.max(1.0), "{a} vs {b}");
            }
        }
    }
}

/// An orthogonal polygon extruded between plates that overhang it by more
/// than any planar critical distance: motions inside the slab project onto
/// planar motions and planar motions lift to z = 0, so every planar cage
/// set's tightest placement, lifted, has the planar critical distance.
#[test]
fn plated_prisms_recover_the_planar_answer() {
    // Cells of a planar grid, and the same shape as rings.
    type Filled = Box<dyn Fn(usize, usize) -> bool>;
    let cases: Vec<(Vec<f64>, Vec<f64>, Filled, Rings)> = vec![
        (
            vec![-2.0, -0.5, 0.5, 2.0],
            vec![-1.5, -1.0, 1.0, 1.5],
            Box::new(|i, j| !((i == 0 || i == 2) && j == 1)),
            i_beam(4.0, 1.0, 0.5, 3.0),
        ),
        (
            vec![-2.0, -1.0, 1.0, 2.0],
            vec![0.0, 0.5, 3.0],
            Box::new(|i, j| !(i == 1 && j == 1)),
            u_shape(2.0, 1.0, 0.5, 3.0),
        ),
    ];
    for (xs, ys, filled, rings) in cases {
        let planar = solve(&rings, 0.0);
        let spatial = solve3(&plated_prism(&xs, &ys, filled, 2.0, 1.0, 6.0));
        assert!(!planar.map.cage_sets().is_empty());
        for set in planar.map.cage_sets() {
            let lift = |p: [f64; 2]| [p[0], p[1], 0.0];
            let x = Placement {
                a: lift(set.tightest.a),
                b: lift(set.tightest.b),
            };
            let q = spatial.map.query(&x).unwrap();
            assert!(
                close(q.critical_distance, set.critical_distance),
                "prism {} vs planar {}",
                q.critical_distance,
                set.critical_distance
            );
        }
    }
}

/// Round fingers on the cup: as the planar U, the lower centre rounds the
/// quarter-cylinder of radius r about the bottom edge while the upper waits
/// at the shrunk cavity's edge; the farthest point of that arc is
/// |(l, 0) − (c − r, b + r)| + r away. Inscribed and circumscribed
/// icospheres bracket it.
#[test]
fn cup_round_fingers_bracket_the_exact_value() {
    let (l, c, b, h, r) = (2.0, 1.0, 0.5, 3.0, 0.05);
    let (object, _) = PolyhedralObject::new(&cup(l, c, b, h)).unwrap();
    let exact = ((l - c + r).powi(2) + (b + r).powi(2)).sqrt() + r;
    let mut widths = Vec::new();
    for level in [0, 1] {
        let options = cagecheck::solve::SolverOptions {
            sphere_subdivisions: Some(level),
            ..Default::default()
        };
        let s = cagecheck::solve::solve_spatial(&object, r, &options).unwrap();
        let sets = s.map.cage_sets();
        assert_eq!(sets.len(), 1, "level {level}: {:?}", critical_distances(&s));
        let bracket = s.brackets.as_ref().unwrap()[0];
        let upper = bracket.upper.expect("the cage survives the larger object");
        assert!(
            bracket.lower <= exact && exact <= upper,
            "level {level}: {exact} not in [{}, {upper}]",
            bracket.lower
        );
        // The inscribed ball stand-in reaches between r(1 − error) and r.
        let err = cagecheck::object::space::Ball::icosphere(
            1.0,
            level,
            cagecheck::object::Fit::Inscribed,
        )
        .error(1.0);
        let t = sets[0].tightest.separation();
        assert!(
            t <= b + 2.0 * r + 1e-12 && t >= b + 2.0 * r * (1.0 - err),
            "tightest {t}"
        );
        widths.push(upper - bracket.lower);
    }
    assert!(
        widths[1] < widths[0],
        "a finer ball narrows the bracket: {widths:?}"
    );
}

/// The solution holds the grown object: for round fingers a point within
/// the ball's inner radius of the cup's surface is inside it, one beyond
/// the ball is not, and the circumscribed growth reaches farther.
#[test]
fn solution_holds_the_grown_polyhedron() {
    use cagecheck::object::Fit;
    let (object, _) = PolyhedralObject::new(&cup(2.0, 1.0, 0.5, 3.0)).unwrap();
    let r = 0.05;
    let s = cagecheck::solve::solve_spatial(&object, r, &Default::default()).unwrap();
    let top = object.bounds().max[2];
    let centre_x = object.bounds().max[0] - 0.25;
    let above = |h: f64| [centre_x, 0.0, top + h];
    assert!(!object.contains(above(0.5 * r)));
    assert!(s.grown.contains(above(0.5 * r)));
    assert!(!s.grown.contains(above(1.5 * r)));
    assert!(!s.grown.pieces().is_empty());
    assert_eq!(s.grown.reflex_edge_count(), object.reflex_edge_count());
    let outer = object.grown(r, 1, Fit::Circumscribed).unwrap();
    assert!(outer.bounds().max[2] > s.grown.bounds().max[2]);
    // Point fingers: the object itself.
    let point = object.grown(0.0, 1, Fit::Inscribed).unwrap();
    assert!(point.pieces().is_empty());
    assert_eq!(point.facets().len(), object.triangles().len());
    assert!(object.grown(-1.0, 1, Fit::Inscribed).is_err());
}
