//! Meshes that are not clean closed surfaces, repaired into solids, and
//! free-space components that follow the object, never the size of a cell.
//!
//! Soups are built from known solids: the sandwiched I-beam of the paper's
//! Fig. 1(b) (flange width W = 4, web w = 1, flange thickness t = 0.5,
//! height 3, length 2, end plates p = 0.3), whose critical distance
//! δ* = sqrt(((W + w)/2)² + p²) is derived in `tests/cli_spatial.rs`, written
//! as five overlapping boxes, with a face repeated, with a face missing;
//! and a hollow cube written as a box with an inverted copy inside. Each
//! must give the clean solid's answer: the closed form, the clean mesh's
//! cage sets, the voxel oracle's bound, its volume.

mod common;

use cagecheck::cage::Placement;
use cagecheck::decompose::space::{SpatialDecomposeError, SpatialFreeSpace};
use cagecheck::free_space::FreeSpace;
use cagecheck::geometry::{cross, dot, sub, Aabb};
use cagecheck::object::mesh_format::{parse_by_extension, parse_obj, RawMesh};
use cagecheck::object::space::{MeshError, PolyhedralObject};
use cagecheck::solve::{solve_spatial, SpatialSolution};
use common::solid::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::OnceLock;

/// δ* of the sandwiched I-beam, derived by hand (see the file's comment).
fn sandwich_critical() -> f64 {
    (2.5f64 * 2.5 + 0.3 * 0.3).sqrt()
}

fn clean_sandwich() -> RawMesh {
    sandwiched_i_beam(4.0, 1.0, 0.5, 3.0, 2.0, 0.3)
}

/// The sandwiched I-beam as five boxes, each overlapping its neighbours:
/// the flanges and the web run through the plates' whole length, the
/// plates cover the outline. Their union is exactly the clean solid.
fn boxed_sandwich() -> RawMesh {
    merge(&[
        box_tris([-2.0, 1.0, -1.3], [2.0, 1.5, 1.3]),
        box_tris([-2.0, -1.5, -1.3], [2.0, -1.0, 1.3]),
        box_tris([-0.5, -1.5, -1.3], [0.5, 1.5, 1.3]),
        box_tris([-2.0, -1.5, -1.3], [2.0, 1.5, -1.0]),
        box_tris([-2.0, -1.5, 1.0], [2.0, 1.5, 1.3]),
    ])
}

fn repaired(m: &RawMesh) -> PolyhedralObject {
    PolyhedralObject::repaired(m)
        .unwrap_or_else(|e| panic!("repairable: {e}"))
        .0
}

fn solve(o: &PolyhedralObject) -> SpatialSolution {
    solve_spatial(o, 0.0, &Default::default()).expect("solvable")
}

/// Sorted critical distances.
fn distances(s: &SpatialSolution) -> Vec<f64> {
    common::critical_distances(s)
}

#[track_caller]
fn close(got: f64, want: f64) {
    assert!(
        (got - want).abs() <= 1e-9 * want.abs().max(1.0),
        "{got} vs {want}"
    );
}

/// The free space of a point-finger object in the solver's own box.
fn free_space(o: &PolyhedralObject) -> SpatialFreeSpace {
    let grown = o.grown(0.0, 0, cagecheck::object::Fit::Inscribed).unwrap();
    let b = grown.bounds();
    let bounds: Aabb<3> = b.expanded(0.5 * b.longest_side());
    SpatialFreeSpace::new(&grown, bounds).expect("decomposes")
}

#[test]
fn overlapping_boxes_give_their_union() {
    let soup = boxed_sandwich();
    assert!(PolyhedralObject::new(&soup).is_err(), "strict refuses it");
    let o = repaired(&soup);
    let r = o.repairs();
    assert!(r.winding_solid);
    assert_eq!(r.unioned_components, 5, "{r:?}");
    assert!(r.intersecting_faces > 0);
    // Volume of the union: the outline 4 × 3 less the two pockets
    // 1.5 × 2 each, times the length 2, plus two plates 4 × 3 × 0.3.
    close(o.volume(), (12.0 - 6.0) * 2.0 + 2.0 * 12.0 * 0.3);

    answers_as_the_clean_sandwich(&solve(&o));
}

/// The answer of the clean sandwiched I-beam: the closed form for the
/// strongest set, every cage set's δ* as the clean mesh's, and at every
/// placement of the clean solid's voxel oracle a critical distance at most
/// the oracle's (every oracle path is a real escape of the clean solid).
#[track_caller]
fn answers_as_the_clean_sandwich(s: &SpatialSolution) {
    let d = distances(s);
    assert!(!d.is_empty());
    close(d[d.len() - 1], sandwich_critical());
    let clean = common::solve3(&clean_sandwich());
    let want = distances(&clean);
    assert_eq!(d.len(), want.len(), "{d:?} vs {want:?}");
    for (g, w) in d.iter().zip(&want) {
        close(*g, *w);
    }
    below_the_oracle(s, &Oracle3::new(&clean_sandwich(), 0.5, 0.6, 11));
}

/// At every placement of a clean solid's voxel oracle, a critical distance
/// at most the oracle's (every oracle path is a real escape of the solid).
#[track_caller]
fn below_the_oracle(s: &SpatialSolution, oracle: &Oracle3) {
    for u in 0..oracle.len() {
        for v in 0..oracle.len() {
            let x = Placement {
                a: oracle.points[u],
                b: oracle.points[v],
            };
            let got = s.map.query(&x).expect("free").critical_distance;
            let o = oracle.at(u, v);
            assert!(got <= o * (1.0 + 1e-9) + 1e-12, "{got} above {o} at {x:?}");
        }
    }
}

#[test]
fn moved_soups_have_no_sliver_components() {
    // Rounded by a rigid motion, the boxes' coplanar faces become nearly
    // parallel planes whose intersections are ill-conditioned, and the
    // partition leaves thin gaps between cells. The union encloses no
    // cavity, so its free space is one component, and every critical
    // distance is that of the clean beam at rest.
    let want = distances(&common::solve3(&clean_sandwich()));
    for seed in 0..6 {
        let moved = map_mesh(&boxed_sandwich(), random_rigid(seed));
        let o = repaired(&moved);
        let space = free_space(&o);
        assert_eq!(
            space.stats().components,
            1,
            "seed {seed}: {:?}",
            space.stats()
        );
        assert!((0..space.cell_count()).all(|c| space.is_escapable(c)));
        let d = distances(&solve(&o));
        assert_eq!(d.len(), want.len(), "seed {seed}: {d:?} vs {want:?}");
        for (g, w) in d.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-9 * w, "seed {seed}: {d:?} vs {want:?}");
        }
    }
}

#[test]
fn boxes_with_nearly_coincident_faces_leave_no_sliver_component() {
    // Three overlapping boxes whose faces lie a few 1e-9 apart: more than
    // the partition's tolerance (1e-10 of the box), so they are distinct
    // planes, and the partition cuts slivers between them (one of volume
    // about 5e-24) that meet their neighbours only along faces thinner
    // than the tolerance. The union encloses nothing: one free component.
    let soup = merge(&[
        box_tris(
            [1.0 + 1.7e-9, 0.5 + 6.1e-9, 1.0 + 7.0e-9],
            [2.0 + 3.1e-9, 1.5 + 1.46e-8, 1.5 + 8.8e-9],
        ),
        box_tris(
            [1.0 + 2.5e-9, 0.5 + 4.2e-9, 1.0 + 2.2e-9],
            [2.0 + 9.2e-9, 2.0 + 1.33e-8, 1.5 + 5.7e-9],
        ),
        box_tris(
            [1.0 + 9.5e-9, 0.5 + 2.7e-9, 0.5 + 5.4e-9],
            [2.0 + 1.79e-8, 1.5 + 7.4e-9, 1.5 + 6.0e-9],
        ),
    ]);
    let o = repaired(&soup);
    assert_eq!(o.cavity_count(), 0);
    let space = free_space(&o);
    assert_eq!(space.stats().components, 1, "{:?}", space.stats());
    assert!((0..space.cell_count()).all(|c| space.is_escapable(c)));
    let s = solve(&o);
    assert!(s
        .map
        .cage_sets()
        .iter()
        .all(|c| c.critical_distance.is_finite()));
}

#[test]
fn an_inverted_copy_inside_is_a_cavity() {
    // A 3-cube with an inverted unit cube at its centre: a hollow cube of
    // volume 27 − 1, whose cavity is a free component of its own, however
    // the mesh is moved.
    let hollow = merge(&[
        box_tris([0.0; 3], [3.0; 3]),
        reversed(box_tris([1.0; 3], [2.0; 3])),
    ]);
    for seed in [None, Some(3), Some(4)] {
        let m = match seed {
            Some(s) => map_mesh(&hollow, random_rigid(s)),
            None => hollow.clone(),
        };
        let o = repaired(&m);
        assert_eq!(o.cavity_count(), 1);
        close(o.volume(), 26.0);
        let space = free_space(&o);
        assert_eq!(space.stats().components, 2, "{seed:?}");
        // Fingers in the cavity never escape: δ* = ∞ there.
        let s = solve(&o);
        let centre = m.vertices[8..].iter().fold([0.0; 3], |acc, p| {
            std::array::from_fn(|k| acc[k] + p[k] / 8.0)
        });
        let near: [f64; 3] = std::array::from_fn(|k| centre[k] + 0.1 * (k as f64 - 1.0));
        let a = s
            .map
            .query(&Placement { a: centre, b: near })
            .expect("free");
        assert!(a.caged && a.critical_distance.is_infinite(), "{a:?}");
    }
}

#[test]
fn a_repeated_face_is_dropped() {
    let mut m = clean_sandwich();
    let copy = m.faces[7].clone();
    m.faces.push(copy);
    let reversed_pair: Vec<usize> = m.faces[9].iter().rev().copied().collect();
    m.faces.push(reversed_pair.clone());
    m.faces.push(reversed_pair.iter().rev().copied().collect());
    let n = m.faces.len();
    let o = repaired(&m);
    // The copy of face 7 goes; face 9, its reverse and face 9 again have
    // net orientation +1: one of the two like face 9 stays.
    let r = o.repairs();
    assert_eq!(r.repeated_faces, vec![n - 3, n - 2, n - 1], "{r:?}");
    assert!(!r.winding_solid, "the rest is the clean closed surface");
    answers_as_the_clean_sandwich(&solve(&o));
}

#[test]
fn a_small_hole_changes_nothing() {
    // One triangle of the top flange's outer face (y = 1.5) removed: its
    // cap (in the triangle's plane) closes the hole, so the solid is the
    // clean beam.
    let mut m = clean_sandwich();
    let top = m
        .faces
        .iter()
        .position(|f| f.iter().all(|&v| m.vertices[v][1] == 1.5))
        .expect("a face on y = 1.5");
    m.faces.remove(top);
    let o = repaired(&m);
    let r = o.repairs();
    assert_eq!(r.open_edges, 3, "{r:?}");
    assert!(r.winding_solid);
    close(o.volume(), (12.0 - 6.0) * 2.0 + 2.0 * 12.0 * 0.3);
    answers_as_the_clean_sandwich(&solve(&o));
}

#[test]
fn a_hole_is_closed_by_its_cap() {
    // The rim is not planar, so the open box's own winding number crosses
    // 1/2 on a curved surface that no plane of the partition follows, and
    // classifying a leaf at its centre was not exact there. Its caps (one
    // cone over the rim) count in the winding number: it is then an
    // integer off the surface and the caps, the solid is the roofed box
    // (volume: four roof triangles over quarters of the square, each of
    // mean height (1.3 + 1 + 1.6) / 3 = 1.3), the convex pieces (the
    // solver's cells' complement and the physics colliders) are exactly
    // that solid, and the answer is the roofed box's.
    let open = repaired(&saddle_rimmed_box(false));
    let r = open.repairs();
    assert_eq!(r.open_edges, 4, "{r:?}");
    assert!(r.winding_solid);
    close(open.volume(), 1.3);
    let (roofed, _) = PolyhedralObject::new(&saddle_rimmed_box(true)).expect("closed");
    close(roofed.volume(), 1.3);

    let (pieces, planes, eps) = open.convex_pieces();
    let roof = fan(saddle_rimmed_box(true));
    let walls = triangles(&roof);
    let mut checked = 0;
    let n = 24;
    for i in 0..=n {
        for j in 0..=n {
            for k in 0..=n {
                // A grid over [-0.1, 1.1]² × [-0.1, 1.9], shifted off the
                // planes of the walls and the roof.
                let p = [
                    -0.1 + 1.2 * (i as f64 + 0.31) / n as f64,
                    -0.1 + 1.2 * (j as f64 + 0.43) / n as f64,
                    -0.1 + 2.0 * (k as f64 + 0.27) / n as f64,
                ];
                // Off every triangle's plane (a coarser test than off
                // the triangle).
                let near = walls.iter().any(|t| {
                    let (u, v) = (sub(t[1], t[0]), sub(t[2], t[0]));
                    let n = cross(u, v);
                    dot(n, sub(p, t[0])).abs() < 1e-6 * dot(n, n).sqrt()
                });
                if near {
                    continue;
                }
                checked += 1;
                let w = open.winding_number(p);
                let inside = inside(&walls, p);
                assert!(
                    (w - if inside { 1.0 } else { 0.0 }).abs() < 1e-9,
                    "winding number {w} at {p:?}"
                );
                assert_eq!(open.contains(p), inside, "at {p:?}");
                let in_pieces = pieces.iter().any(|c| c.outside_by(p, &planes) < -eps);
                assert_eq!(in_pieces, inside, "convex pieces at {p:?}");
            }
        }
    }
    assert!(checked > 15_000, "{checked}");

    let s = solve(&open);
    let space = s.map.space();
    assert_eq!(space.stats().components, 1, "{:?}", space.stats());
    let got = distances(&s);
    let want = distances(&solve(&roofed));
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(&want) {
        close(*g, *w);
    }
    below_the_oracle(&s, &Oracle3::new(&roof, 0.2, 0.3, 5));
}

#[test]
fn open_components_are_oriented_with_their_caps() {
    // An open component's orientation comes from its signed volume, which
    // without its caps depends on the point it is taken about. A cup with
    // thin walls (outer [-2, 2]² × [0, 2], cavity [-1.9, 1.9]² × [0.1, 2],
    // volume 32 − 3.8² × 1.9 = 4.564) missing its whole side x = −2: the
    // cone from the box's centre over that side (8 × 2 / 3 = 5.33) is
    // larger than the solid, so it came out inward and no solid was left.
    // With its cap (flat, on the missing side) it is the cup, and answers
    // as the closed one.
    let clean = cup(2.0, 1.9, 0.1, 2.0);
    let mut open = clean.clone();
    open.faces
        .retain(|f| !f.iter().all(|&v| open.vertices[v][0] == -2.0));
    assert!(open.faces.len() < clean.faces.len());
    let o = repaired(&open);
    assert!(o.repairs().open_edges > 0, "{:?}", o.repairs());
    close(o.volume(), 32.0 - 3.8 * 3.8 * 1.9);
    assert!(o.contains([-1.95, 0.0, 1.0]) && !o.contains([0.0, 0.0, 1.0]));
    let (got, want) = (distances(&solve(&o)), distances(&common::solve3(&clean)));
    assert!(!want.is_empty());
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(&want) {
        close(*g, *w);
    }
    // An open tray (a slab [-5, 6]² × [10, 10.1] without its top) far above
    // a closed unit cube: both solids count, 1 + 11 × 11 × 0.1.
    let mut tray = box_quads([-5.0, -5.0, 10.0], [6.0, 6.0, 10.1]);
    tray.faces.remove(1);
    let o = repaired(&merge(&[box_quads([0.0; 3], [1.0; 3]), tray]));
    close(o.volume(), 1.0 + 12.1);
    assert!(o.contains([0.5, 0.5, 10.05]) && o.contains([0.5; 3]));
}

#[test]
fn random_open_solids_are_closed_by_their_caps() {
    // Random unions of grid cells (3 × 3 × 2, uneven spacing), each with
    // one to three of its quads removed and moved rigidly: at random
    // points off the triangles' and caps' planes the winding number is an
    // integer, `contains` says it is positive, and the convex pieces the
    // solver and the physics use hold exactly the points `contains` does.
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let mut checked = 0;
    for case in 0..24 {
        let filled: Vec<bool> = (0..18).map(|_| rng.random::<f64>() < 0.6).collect();
        if filled.iter().filter(|&&f| f).count() < 2 {
            continue;
        }
        let xs = [0.0, 1.0, 1.7, 3.0];
        let ys = [0.0, 0.8, 2.0, 2.6];
        let zs = [0.0, 1.1, 2.0];
        let mut m = grid_solid(&xs, &ys, &zs, |i, j, k| filled[(k * 3 + j) * 3 + i]);
        for _ in 0..rng.random_range(1..=3) {
            let f = rng.random_range(0..m.faces.len());
            m.faces.remove(f);
        }
        let m = map_mesh(&m, random_rigid(100 + case));
        let o = match PolyhedralObject::repaired(&m) {
            Ok((o, _)) => o,
            Err(MeshError::NoSolid { .. }) => continue,
            Err(e) => panic!("case {case}: {e}"),
        };
        let surface: Vec<[[f64; 3]; 3]> = o.closed_surface().collect();
        let (pieces, planes, eps) = o.convex_pieces();
        let b = o.bounds().expanded(0.2);
        for _ in 0..400 {
            let p: [f64; 3] =
                std::array::from_fn(|a| b.min[a] + rng.random::<f64>() * (b.max[a] - b.min[a]));
            let near = surface.iter().any(|t| {
                let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
                let l = dot(n, n).sqrt();
                l > 0.0 && dot(n, sub(p, t[0])).abs() < 1e-6 * l
            });
            if near {
                continue;
            }
            checked += 1;
            let w = o.winding_number(p);
            assert!(
                (w - w.round()).abs() < 1e-9,
                "case {case}: w = {w} at {p:?}"
            );
            assert_eq!(o.contains(p), w.round() >= 1.0, "case {case} at {p:?}");
            let in_pieces = pieces.iter().any(|c| c.outside_by(p, &planes) < -eps);
            assert_eq!(
                in_pieces,
                o.contains(p),
                "case {case}: convex pieces at {p:?}"
            );
        }
    }
    assert!(checked > 3000, "{checked}");
}

#[test]
fn a_t_junction_is_no_hole() {
    // The unit cube's bottom face split at a point of its edge y = z = 0
    // that the side face y = 0 does not use: that edge's net use is one
    // segment each way along one line, a boundary bounding nothing. No cap,
    // no extra cutting plane, under a rigid motion too.
    for seed in [None, Some(2)] {
        // box_quads: the bottom [0, 3, 2, 1], vertices 0 = (0, 0, 0) and
        // 1 = (1, 0, 0); the bottom as a fan from t = (0.37, 0, 0).
        let mut m = box_quads([0.0; 3], [1.0; 3]);
        assert_eq!(m.faces[0], [0, 3, 2, 1]);
        m.vertices.push([0.37, 0.0, 0.0]);
        let t = m.vertices.len() - 1;
        m.faces.remove(0);
        m.faces
            .extend([vec![t, 0, 3], vec![t, 3, 2], vec![t, 2, 1]]);
        let m = match seed {
            Some(s) => map_mesh(&m, random_rigid(s)),
            None => m,
        };
        let o = repaired(&m);
        let r = o.repairs();
        assert_eq!(r.cap_triangles, 0, "{seed:?}: {r:?}");
        close(o.volume(), 1.0);
        let space = free_space(&o);
        assert_eq!(space.stats().planes, 6, "{seed:?}: {:?}", space.stats());
    }
}

#[test]
fn near_duplicate_vertices_are_welded() {
    // Every vertex of the clean mesh duplicated 5e-18 away, each face
    // using one copy or the other: open in strict mode, closed once welded.
    let m = clean_sandwich();
    let k = m.vertices.len();
    let mut moved = m.clone();
    moved
        .vertices
        .extend(m.vertices.iter().map(|p| [p[0] + 5e-18, p[1], p[2]]));
    for (f, face) in moved.faces.iter_mut().enumerate() {
        if f % 2 == 1 {
            for v in face.iter_mut() {
                *v += k;
            }
        }
    }
    let o = repaired(&moved);
    assert!(o.repairs().welded_vertices > 0);
    assert!(!o.repairs().winding_solid);
    let d = distances(&solve(&o));
    close(d[d.len() - 1], sandwich_critical());
}

#[test]
fn non_planar_quads_are_triangulated() {
    // The cube's top face as a quad with one corner lifted by 1e-7: refused
    // strictly, triangulated when repaired.
    let mut m = box_quads([0.0; 3], [1.0; 3]);
    let top = m.faces[1].clone();
    let corner = top[0];
    m.vertices[corner][2] += 1e-7;
    assert!(matches!(
        PolyhedralObject::new(&m),
        Err(MeshError::NonPlanar { .. })
    ));
    let o = repaired(&m);
    assert!(
        o.repairs().non_planar_faces.contains(&1),
        "{:?}",
        o.repairs()
    );
    assert!((o.volume() - 1.0).abs() < 1e-6);
}

#[test]
fn meshes_without_a_solid_are_refused() {
    // A single triangle: its winding number stays below 1/2 everywhere.
    let sheet = RawMesh {
        vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        faces: vec![vec![0, 1, 2]],
    };
    assert!(matches!(
        PolyhedralObject::repaired(&sheet),
        Err(MeshError::NoSolid { .. })
    ));
    // A closed cube and its reverse: the faces cancel.
    let cancel = merge(&[unit_cube(), reversed(unit_cube())]);
    assert!(matches!(
        PolyhedralObject::repaired(&cancel),
        Err(MeshError::NoTriangles { .. })
    ));
    // Faces that all collapse.
    let flat = RawMesh {
        vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        faces: vec![vec![0, 1, 2], vec![0, 0, 1]],
    };
    assert!(matches!(
        PolyhedralObject::repaired(&flat),
        Err(MeshError::NoTriangles { dropped: 2 })
    ));
}

fn torus() -> RawMesh {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/meshes/torus_textured.obj"
    );
    parse_obj(&std::fs::read_to_string(path).expect("the torus is in tests/data")).unwrap()
}

#[test]
fn every_corpus_mesh_has_the_free_components_of_its_topology() {
    // Each real mesh in tests/data/meshes loads, and its free space has one
    // component outside plus one per cavity its components bound, whatever
    // slivers the partition makes. (A void enclosed by several overlapping
    // parts of a union is a cavity too but not counted so: Panda link 6 of
    // the fetched corpus has four, so such meshes do not belong in this
    // directory.) The torus encloses no cavity; its nearly coplanar
    // neighbouring facets once left a sliver cell (volume 7.5e-11) without
    // portals, taken for a sealed cavity.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/meshes");
    let mut meshes = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.to_string_lossy().into_owned();
        if !["obj", "off", "stl"].iter().any(|e| name.ends_with(e)) {
            continue;
        }
        meshes += 1;
        let raw = parse_by_extension(&name, &std::fs::read(&path).unwrap()).unwrap();
        let (o, _) = PolyhedralObject::repaired(&raw).unwrap_or_else(|e| panic!("{name}: {e}"));
        let space = free_space(&o);
        assert_eq!(
            space.stats().components,
            1 + o.cavity_count(),
            "{name}: {:?}",
            space.stats()
        );
    }
    assert!(meshes > 0);
    let (torus, notes) = PolyhedralObject::repaired(&torus()).unwrap();
    assert!(notes.is_empty() && torus.repairs().is_empty(), "{notes:?}");
    assert_eq!(torus.cavity_count(), 0);
}

/// The torus, solved once for the tests that read it.
fn solved_torus() -> &'static SpatialSolution {
    static TORUS: OnceLock<SpatialSolution> = OnceLock::new();
    TORUS.get_or_init(|| solve(&repaired(&torus())))
}

#[test]
fn the_torus_shuts_no_finger_in_for_stretching() {
    // The torus's free space is one component, so every placement escapes
    // with the separation never below 0 (at level 0 the whole free space
    // is connected to the box wall): σ* ≥ 0 everywhere, never −∞. Cells
    // whose faces carry copies of a rounded vertex once had a disconnected
    // skeleton, and thousands of refined nodes that never reached a target.
    let s = solved_torus();
    let space = s.map.space();
    assert_eq!(space.stats().components, 1);
    let sets = s.stretch.stretching_sets();
    assert!(!sets.is_empty());
    for set in sets {
        assert!(
            set.critical_distance >= 0.0,
            "set {}: {}",
            set.id,
            set.critical_distance
        );
    }
    // Every vertex of every cell (pulled a hundredth towards the cell's
    // centre, so inside it) against the centre of another cell.
    let m = space.cell_count();
    let mut queries = 0;
    for c in 0..m {
        let v = space.cell_vertices(c);
        let centre = |c: usize| -> [f64; 3] {
            let v = space.cell_vertices(c);
            std::array::from_fn(|i| v.iter().map(|p| p[i]).sum::<f64>() / v.len() as f64)
        };
        let (own, other) = (centre(c), centre((c * 7919 + 13) % m));
        for p in v {
            let a: [f64; 3] = std::array::from_fn(|i| p[i] + 0.01 * (own[i] - p[i]));
            for x in [Placement { a, b: other }, Placement { a: other, b: a }] {
                let answer = s.stretch.query(space, &x).expect("inside a free cell");
                assert!(answer.node_critical_distance >= 0.0, "{x:?}: {answer:?}");
                queries += 1;
            }
        }
    }
    assert!(queries > 10 * m, "{queries} queries");
}

#[test]
fn the_torus_has_no_cage_closing_on_coincident_fingers() {
    // Two fingers at one point cage nothing, and a node whose two cells
    // touch holds such a placement, so no cage set may hold that node or
    // close on a coincident grasp. Cells touching (or a rounding gap
    // apart) with no portal and no chain of cells round the contact once
    // gave such sets, as deep as 0.033.
    let s = solved_torus();
    let space = s.map.space();
    let tie = space.tolerance();
    assert!(space.stats().bridges > 0, "the partition leaves gaps here");
    for set in s.map.cage_sets() {
        assert!(
            set.tightest.separation() > tie,
            "set {}: {:?}",
            set.id,
            set.tightest
        );
        assert!(set.depth() > tie, "set {}: depth {}", set.id, set.depth());
        for &(i, j) in &set.nodes {
            let d = space.cell_to_cell(i, j).distance;
            assert!(d > tie, "set {}: cells {i} and {j} are {d} apart", set.id);
        }
    }
}

#[test]
fn beside_the_torus_a_straight_way_out_is_free() {
    // The torus lies in the x–z plane, its tube about a circle round the y
    // axis. At a vertex v of the outer half the surface is convex, and
    // along its normal n (the sum of its triangles' outward normals),
    // pointing away from the axis, the ray v + s n never meets the torus
    // again: fingers at (v + 1e-7 n, v + (1e-7 + 0.0015) n) move out along
    // n at constant separation, so they are not caged.
    let s = solved_torus();
    let o = &s.object;
    assert!(s
        .map
        .cage_sets()
        .iter()
        .all(|c| c.critical_distance.is_finite()));
    let vs = o.vertices();
    let mut normal = vec![[0.0f64; 3]; vs.len()];
    for t in o.triangles() {
        let [a, b, c] = t.map(|i| vs[i]);
        let (u, w) = (
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        let n = [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ];
        for &i in t {
            for k in 0..3 {
                normal[i][k] += n[k];
            }
        }
    }
    let mut tried = 0;
    for (v, n) in vs.iter().zip(&normal).step_by(5) {
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let n = n.map(|c| c / len);
        let radial = (v[0] * v[0] + v[2] * v[2]).sqrt();
        // Outward from the axis, more than 60° from the tube's top.
        if (n[0] * v[0] + n[2] * v[2]) / radial < 0.5 {
            continue;
        }
        tried += 1;
        let at = |t: f64| -> [f64; 3] { std::array::from_fn(|k| v[k] + t * n[k]) };
        let x = Placement {
            a: at(1e-7),
            b: at(1e-7 + 0.0015),
        };
        let a = s.map.query(&x).expect("beside the surface is free");
        assert!(!a.caged, "{x:?}: {a:?}");
    }
    assert!(tried > 20, "{tried} placements");
}

#[test]
fn round_fingers_grow_the_repaired_solid() {
    // The grown object is built from the solid's convex pieces (its solid
    // leaves), so the union of boxes grows exactly as the clean beam.
    let r = 0.05;
    let soup = solve_spatial(&repaired(&boxed_sandwich()), r, &Default::default()).unwrap();
    let (clean, _) = PolyhedralObject::new(&clean_sandwich()).unwrap();
    let clean = solve_spatial(&clean, r, &Default::default()).unwrap();
    let (got, want) = (distances(&soup), distances(&clean));
    assert!(!want.is_empty());
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(&want) {
        close(*g, *w);
    }
}

#[test]
fn a_face_against_two_cells_lets_the_fingers_through() {
    // A cell's face may lie against two cells, one across a rounding gap;
    // probing only the face's centre and corners once found the other and
    // missed that one, and the torus had a cage set of depth 5.8e-7 whose
    // tightest placement x escapes: moving both fingers straight towards y
    // keeps them outside the torus and closes them, so δ*(x) is at most
    // max(|x|, δ*(y)) whatever the decomposition.
    let s = solved_torus();
    let x = Placement {
        a: [
            -0.721454120275124,
            1.5695977824530963e-16,
            -0.1435092079129258,
        ],
        b: [
            -0.5808684013539442,
            0.22740832016706755,
            -0.11554386919045778,
        ],
    };
    let towards = Placement {
        a: [
            -0.7003750915281569,
            -2.142438619429088e-06,
            -0.24947963365301695,
        ],
        b: [
            -0.5698273152034214,
            0.2253890915113009,
            -0.24165587757678073,
        ],
    };
    let at = |t: f64| Placement {
        a: std::array::from_fn(|k| x.a[k] + t * (towards.a[k] - x.a[k])),
        b: std::array::from_fn(|k| x.b[k] + t * (towards.b[k] - x.b[k])),
    };
    let y = at(0.02);
    for k in 1..=2000 {
        let p = at(0.02 * k as f64 / 2000.0);
        assert!(!s.object.contains(p.a) && !s.object.contains(p.b), "{p:?}");
    }
    assert!(y.separation() < x.separation());
    let (qx, qy) = (s.map.query(&x).unwrap(), s.map.query(&y).unwrap());
    let tie = s.map.space().tolerance();
    assert!(
        qx.critical_distance <= x.separation().max(qy.critical_distance) + tie,
        "{qx:?} at x against {qy:?} at y"
    );
    assert!(!qx.caged, "{qx:?}");
}

#[test]
fn fingers_pressing_outward_cannot_hold_the_torus() {
    // Every vertical line (along the torus's axis, y) meets this torus in
    // at most one segment, and every such segment holds the height h of
    // the highest bottom (checked below on a grid of lines). So each
    // finger escapes vertically in at least one direction, upwards from
    // above the object's segment on its line and downwards from below it;
    // where the two directions agree both fingers translate together, and
    // where they differ the finger going up is above h and the other below
    // it, so moving them apart only widens the grasp. No placement is stretch-caged:
    // every stretching set is rounding, far shallower than the 1e-5 of the
    // object's size a bridge may move an edge's weight. Skeletons missing
    // a sliver cell's edges once gave 8,838 sets deeper than 1e-3.
    let s = solved_torus();
    let o = &s.object;
    let (vs, b) = (o.vertices(), o.bounds());
    let mut lines = 0;
    let (mut lowest_top, mut highest_bottom) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 1..60 {
        for k in 1..60 {
            let x = b.min[0] + (b.max[0] - b.min[0]) * (i as f64 + 0.013) / 60.0;
            let z = b.min[2] + (b.max[2] - b.min[2]) * (k as f64 + 0.029) / 60.0;
            // Where the line (x, ·, z) crosses each triangle's projection.
            let mut heights = Vec::new();
            for t in o.triangles() {
                let [p, q, r] = t.map(|j| [vs[j][0] - x, vs[j][2] - z]);
                let side = |u: [f64; 2], v: [f64; 2]| u[0] * v[1] - u[1] * v[0];
                let (s0, s1, s2) = (side(p, q), side(q, r), side(r, p));
                if (s0 > 0.0 && s1 > 0.0 && s2 > 0.0) || (s0 < 0.0 && s1 < 0.0 && s2 < 0.0) {
                    // The foot's barycentric weights are the opposite
                    // sub-triangles' areas.
                    let ys = t.map(|j| vs[j][1]);
                    heights.push((s1 * ys[0] + s2 * ys[1] + s0 * ys[2]) / (s0 + s1 + s2));
                }
            }
            assert!(heights.len() <= 2, "line at x {x}, z {z}: {heights:?}");
            if let [h0, h1] = heights[..] {
                lowest_top = lowest_top.min(h0.max(h1));
                highest_bottom = highest_bottom.max(h0.min(h1));
                lines += 1;
            }
        }
    }
    assert!(lines > 500, "{lines} lines through the torus");
    assert!(highest_bottom < lowest_top, "{highest_bottom} {lowest_top}");
    let size = b.longest_side();
    for set in s.stretch.stretching_sets() {
        let depth = set.widest.separation() - set.critical_distance;
        assert!(depth < 1e-5 * size, "set {}: depth {depth}", set.id);
    }
}

#[test]
fn stretching_escape_paths_walk_the_ascent_steps() {
    // Inside a node the escape path walks the skeleton, and the ascent steps
    // that join a sliver cell's vertex pairs to their refined nodes are
    // part of it: a walk on the cell edges alone once found no way between
    // two vertex pairs of one refined node here and panicked. From vertices
    // of every other cell (pulled a hundredth towards its centre) against
    // another cell's centre, every path is found and never narrower than σ*.
    let s = solved_torus();
    let space = s.map.space();
    let m = space.cell_count();
    let centre = |c: usize| -> [f64; 3] {
        let v = space.cell_vertices(c);
        std::array::from_fn(|i| v.iter().map(|p| p[i]).sum::<f64>() / v.len() as f64)
    };
    let tie = space.tolerance();
    let mut placements = vec![Placement {
        a: [0.5725836477094238, -0.9945310320967767, 1.485],
        b: [
            -0.49225616113272164,
            0.2274977169257522,
            -0.3282075461028475,
        ],
    }];
    for c in (0..m).step_by(2) {
        let (own, other) = (centre(c), centre((c * 7919 + 13) % m));
        for p in space.cell_vertices(c) {
            let a: [f64; 3] = std::array::from_fn(|i| p[i] + 0.01 * (own[i] - p[i]));
            placements.push(Placement { a, b: other });
        }
    }
    for x in &placements {
        let sigma = s.stretch.query(space, x).expect("free").critical_distance;
        let path = s
            .stretch
            .escape_path(space, x)
            .unwrap_or_else(|e| panic!("{x:?}: {e}"));
        assert!(path.min_separation >= sigma - tie, "{x:?}: {path:?}");
    }
    assert!(placements.len() > 3000, "{}", placements.len());
}

/// A 3-cube whose bottom face is fanned around P = (1.1, 1.6, 0), over a
/// cavity: an octahedron (half-axes 0.5, 0.5 and 1, centred 1 above P)
/// facing into itself, whose lowest vertex is P. The cavity touches the
/// outside at P alone; the mesh is not clean (P is a non-manifold vertex).
fn cavity_pinched_to_the_outside() -> (RawMesh, [f64; 3]) {
    let p = [1.1, 1.6, 0.0];
    let mut m = box_tris([0.0; 3], [3.0; 3]);
    let corners: Vec<usize> = (0..m.vertices.len())
        .filter(|&k| m.vertices[k][2] == 0.0)
        .collect();
    let bottom: Vec<Vec<usize>> = m
        .faces
        .iter()
        .filter(|f| f.iter().all(|k| corners.contains(k)))
        .cloned()
        .collect();
    // The bottom square's outer edges, in the faces' own orientation, each
    // fanned to P.
    let at = m.vertices.len();
    m.vertices.push(p);
    m.faces.retain(|f| !bottom.contains(f));
    for f in &bottom {
        for e in 0..3 {
            let (u, v) = (f[e], f[(e + 1) % 3]);
            let inner = bottom
                .iter()
                .any(|g| g != f && g.contains(&u) && g.contains(&v));
            if !inner {
                m.faces.push(vec![u, v, at]);
            }
        }
    }
    let o = m.vertices.len();
    m.vertices.extend([
        [p[0] + 0.5, p[1], 1.0],
        [p[0] - 0.5, p[1], 1.0],
        [p[0], p[1] + 0.5, 1.0],
        [p[0], p[1] - 0.5, 1.0],
        [p[0], p[1], 2.0],
    ]);
    let id = |k: usize| if k == 5 { at } else { o + k };
    // Each octant's face, wound clockwise seen from outside the octahedron:
    // facing into it.
    for t in [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ] {
        m.faces.push(vec![id(t[0]), id(t[2]), id(t[1])]);
    }
    (m, p)
}

/// The 24 rotations of the cube, as signed axis permutations.
fn cube_rotations() -> Vec<([usize; 3], [f64; 3])> {
    let perms = [
        ([0, 1, 2], 1.0),
        ([1, 2, 0], 1.0),
        ([2, 0, 1], 1.0),
        ([0, 2, 1], -1.0),
        ([2, 1, 0], -1.0),
        ([1, 0, 2], -1.0),
    ];
    let mut out = Vec::new();
    for (perm, parity) in perms {
        for bits in 0..8 {
            let s: [f64; 3] = std::array::from_fn(|k| if bits >> k & 1 == 1 { -1.0 } else { 1.0 });
            if parity * s[0] * s[1] * s[2] > 0.0 {
                out.push((perm, s));
            }
        }
    }
    out
}

#[test]
fn a_finger_where_a_cavity_touches_the_outside_leaves_through_the_outside() {
    // A finger at P lies in cells of both free components. Placed with the
    // other finger outside (or at P too) the object is not caged: the
    // fingers squeeze together outside, or pull apart to the box wall,
    // whichever cell the point location finds first. With the other
    // finger in the cavity it is shut in: δ* = ∞, σ* = −∞.
    let (m, p) = cavity_pinched_to_the_outside();
    let rotations = cube_rotations();
    assert_eq!(rotations.len(), 24);
    for (perm, sign) in rotations {
        // Exact in binary: a signed permutation and a shift by 1/4.
        let f = |q: [f64; 3]| -> [f64; 3] { std::array::from_fn(|k| sign[k] * q[perm[k]] + 0.25) };
        let moved = map_mesh(&m, f);
        let o = repaired(&moved);
        assert_eq!(o.cavity_count(), 1, "{perm:?} {sign:?}");
        close(o.volume(), 27.0 - 1.0 / 3.0);
        let s = solve(&o);
        assert_eq!(s.map.space().stats().components, 2);
        let (pin, below, above) = (f(p), f([p[0], p[1], -0.5]), f([p[0], p[1], 0.5]));
        for (b, free) in [(below, true), (pin, true), (above, false)] {
            let x = Placement { a: pin, b };
            let at = format!("{perm:?} {sign:?} b = {b:?}");
            let sq = s.map.query(&x).expect("free placement");
            let st = s.stretch.query(s.map.space(), &x).expect("free placement");
            if free {
                assert!(!sq.caged, "{at}: {sq:?}");
                close(sq.critical_distance, x.separation());
                assert!(!st.caged, "{at}: {st:?}");
                close(st.critical_distance, x.separation());
                let path = s.map.escape_path(&x).expect("an escape");
                close(path.max_separation, x.separation());
                let path = s.stretch.escape_path(s.map.space(), &x).expect("an escape");
                close(path.min_separation, x.separation());
            } else {
                assert!(
                    sq.caged && sq.critical_distance.is_infinite(),
                    "{at}: {sq:?}"
                );
                assert!(
                    st.caged && st.critical_distance == f64::NEG_INFINITY,
                    "{at}: {st:?}"
                );
            }
        }
    }
}

#[test]
fn containment_by_ray_crossings_is_the_winding_number() {
    // `contains` counts a ray's signed crossings of the triangles and caps
    // wherever each crossing is clear: it must agree with the solid-angle
    // sum off the surface. Points at random, and on lattices through the
    // meshes' own coordinates and their midpoints, where rays from
    // symmetric points graze edges and vertices: the torus (closed), the
    // boxed sandwich (overlapping parts), the skew-rimmed box (capped hole)
    // and the pinched cavity (a non-manifold vertex).
    let mut rng = ChaCha8Rng::seed_from_u64(59);
    let objects = [
        ("torus", repaired(&torus())),
        ("boxed sandwich", repaired(&boxed_sandwich())),
        ("skew rim", repaired(&saddle_rimmed_box(false))),
        (
            "pinched cavity",
            repaired(&cavity_pinched_to_the_outside().0),
        ),
    ];
    for (name, o) in &objects {
        let b = o.bounds().expanded(0.1 * o.bounds().longest_side());
        let mut points: Vec<[f64; 3]> = (0..3000)
            .map(|_| {
                std::array::from_fn(|a| b.min[a] + rng.random::<f64>() * (b.max[a] - b.min[a]))
            })
            .collect();
        let axis = |a: usize| {
            let mut c: Vec<f64> = o.vertices().iter().map(|v| v[a]).collect();
            c.sort_by(f64::total_cmp);
            c.dedup();
            let mids: Vec<f64> = c.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
            c.extend(mids);
            c
        };
        let (xs, ys, zs) = (axis(0), axis(1), axis(2));
        for _ in 0..3000 {
            points.push([
                xs[rng.random_range(0..xs.len())],
                ys[rng.random_range(0..ys.len())],
                zs[rng.random_range(0..zs.len())],
            ]);
        }
        let (mut inside, mut checked) = (0, 0);
        for p in points {
            let w = o.winding_number(p);
            if (w - w.round()).abs() > 1e-6 {
                continue; // on the surface: unspecified
            }
            checked += 1;
            let want = w.round() >= 1.0;
            assert_eq!(o.contains(p), want, "{name}: w = {w} at {p:?}");
            inside += usize::from(want);
        }
        assert!(
            checked > 4000 && inside > 500,
            "{name}: {checked}, {inside}"
        );
    }
}

/// Asserts `contains` is the summed winding number's answer at `p`.
#[track_caller]
fn contains_as_winding(o: &PolyhedralObject, p: [f64; 3], what: &str) {
    let w = o.winding_number(p);
    assert!(
        (w - w.round()).abs() < 1e-6,
        "{what}: off the surface, w = {w}"
    );
    assert_eq!(o.contains(p), w > 0.5, "{what}: w = {w} at {p:?}");
}

#[test]
fn containment_survives_slivers_grazing_faces_and_flat_holes() {
    // Where floating-point crossing tests go wrong: a face nearly along the
    // first ray direction, a sliver triangle in a fan (clean meshes), and a
    // hole too flat for a cap (repaired: the surface is no 2-cycle).
    let add = |a: [f64; 3], b: [f64; 3]| -> [f64; 3] { std::array::from_fn(|k| a[k] + b[k]) };
    let sc = |s: f64, a: [f64; 3]| a.map(|x| s * x);
    let unit = |v: [f64; 3]| {
        let l = dot(v, v).sqrt();
        v.map(|x| x / l)
    };
    let d = unit([0.9131, 0.3517, 0.2053]);
    // A tetrahedron-like cap (a triangle ring, an inner triangle, an apex)
    // whose top face is tipped by `alpha` from containing `d`, beside a
    // small cube; a point 0.8 back along `d` from the face's centre.
    for alpha in [1e-9f64, 2e-9, 5e-9, 1e-8, 2e-8] {
        for r in [1e-4, 1e-3] {
            let n0 = unit(cross(d, [0.0, 0.0, 1.0]));
            let u2 = unit(cross(d, n0));
            let n = add(sc(alpha.cos(), n0), sc(-alpha.sin(), d));
            let u1 = unit(cross(u2, n));
            let h = [0.5, 0.5, 0.5];
            let mut v = Vec::new();
            for rad in [0.3, r] {
                for k in 0..3 {
                    let th = 2.0 * std::f64::consts::PI * k as f64 / 3.0 + 0.1;
                    v.push(add(h, add(sc(rad * th.cos(), u1), sc(rad * th.sin(), u2))));
                }
            }
            v.push(add(h, sc(-0.3, n)));
            let mut faces = vec![vec![3, 4, 5]];
            for i in 0..3 {
                let j = (i + 1) % 3;
                faces.extend([vec![i, j, 3 + j], vec![i, 3 + j, 3 + i], vec![j, i, 6]]);
            }
            let m = merge(&[
                RawMesh { vertices: v, faces },
                box_tris([-1.0; 3], [-0.9; 3]),
            ]);
            let o = PolyhedralObject::new(&m).expect("clean").0;
            contains_as_winding(&o, add(h, sc(-0.8, d)), &format!("grazing {alpha} {r}"));
        }
    }
    // A cone over an n-gon fan, one fan triangle split around a vertex
    // `w` off a radial edge; a point below the sliver, back along `d`.
    for n in [100, 1000] {
        for w in [1e-12, 1e-11, 3e-11, 1e-10] {
            for frac in [0.3, 0.9] {
                let mut v: Vec<[f64; 3]> = vec![[0.0; 3]];
                for i in 0..n {
                    let th = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                    v.push([th.cos(), th.sin(), 0.0]);
                }
                let apex = v.len();
                v.push([0.0, 0.0, -1.0]);
                let k = 1 + n / 3;
                let perp = unit(cross([0.0, 0.0, 1.0], v[k]));
                let mid = v.len();
                v.push(add(sc(frac, v[k]), sc(w, perp)));
                let mut faces = Vec::new();
                for i in 1..=n {
                    let j = 1 + (i % n);
                    if i == k {
                        faces.extend([vec![0, mid, j], vec![mid, i, j], vec![0, i, mid]]);
                    } else {
                        faces.push(vec![0, i, j]);
                    }
                    faces.push(vec![j, i, apex]);
                }
                let x = add(sc(frac * 0.999, v[k]), sc(0.5 * w * 0.999, perp));
                let o = PolyhedralObject::new(&RawMesh { vertices: v, faces })
                    .expect("clean")
                    .0;
                contains_as_winding(&o, add(x, sc(-0.3, d)), &format!("fan {n} {w} {frac}"));
            }
        }
    }
    // A thin box whose top face is fanned from a vertex `delta` inside one
    // edge: the hole left there is too flat for a cap.
    let h = 0.01;
    for delta in [1e-10, 5e-10, 9e-10] {
        let mut v: Vec<[f64; 3]> = (0..8)
            .map(|i| {
                [
                    (i & 1) as f64,
                    if (i >> 1) & 1 == 1 { h } else { 0.0 },
                    if (i >> 2) & 1 == 1 { h } else { 0.0 },
                ]
            })
            .collect();
        v.push([0.37, h - delta, h]);
        let faces = vec![
            vec![0, 2, 3, 1],
            vec![0, 1, 5, 4],
            vec![2, 6, 7, 3],
            vec![0, 4, 6, 2],
            vec![1, 3, 7, 5],
            vec![8, 6, 4],
            vec![8, 4, 5],
            vec![8, 5, 7],
        ];
        let o = repaired(&RawMesh { vertices: v, faces });
        let x = [0.185, h - 0.25 * delta, h];
        contains_as_winding(
            &o,
            add(x, sc(-0.005 / d[2], d)),
            &format!("flat hole {delta}"),
        );
    }
}

#[test]
fn a_decomposition_over_its_budget_stops_with_the_portals_found_so_far() {
    // `within` gives up right after merging, before the gap bridging, which
    // only adds portals: the count it reports is the finished free space's
    // less its bridges, so an estimate over the limit then is over after.
    let mut bridged = 0;
    let soups = (0..3).map(|seed| map_mesh(&boxed_sandwich(), random_rigid(seed)));
    for (seed, soup) in soups.chain([torus()]).enumerate() {
        let o = repaired(&soup);
        let full = free_space(&o);
        let grown = o.grown(0.0, 0, cagecheck::object::Fit::Inscribed).unwrap();
        let b = grown.bounds();
        let bounds: Aabb<3> = b.expanded(0.5 * b.longest_side());
        let asked = std::cell::Cell::new(None);
        let refused = SpatialFreeSpace::within(&grown, bounds, &|cells, portals| {
            asked.set(Some((cells, portals)));
            false
        });
        let Err(SpatialDecomposeError::TooLarge { cells, portals }) = refused else {
            panic!("seed {seed}: refused");
        };
        let stats = full.stats();
        assert_eq!(asked.get(), Some((cells, portals)));
        assert_eq!(cells, full.cell_count(), "seed {seed}");
        assert_eq!(portals + stats.bridges, full.portals().len(), "seed {seed}");
        bridged += usize::from(stats.bridges > 0);
        // Let through, it is the decomposition `new` gives.
        let kept = SpatialFreeSpace::within(&grown, bounds, &|_, _| true).expect("decomposes");
        assert_eq!(kept.stats(), stats);
        assert_eq!(kept.portals(), full.portals());
    }
    assert!(bridged > 0, "the torus has gaps to bridge");
}
