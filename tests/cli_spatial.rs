//! The `cage` binary on polyhedral scenarios, run end to end.
//!
//! Bad meshes (OBJ, OFF, STL files and inline `vertices`/`faces`) exit with
//! code 2 and a message naming the scenario file, the `[object]` key, what
//! is wrong and where (faces, vertices, edges, lines, bytes), without
//! panicking. A mesh oriented inside out throughout is flipped, with a note
//! under `-v`, and solves as the correct one.
//!
//! The output formats in 3-D are checked on the sandwiched I-beam of
//! `scenarios/sandwiched-i-beam.toml` (flange width W = 4, web w = 1,
//! flange thickness t = 0.5, height 3, length 2, end plates p = 0.3). Its
//! pockets open only sideways. A finger leaving its pocket must pass the
//! plane x = ∓W/2 outside the beam's outline, beyond a flange or beyond a
//! plate, while the other finger stays in the opposite pocket, at the web's
//! far corner: the cheaper way is round the thinner plate, so
//! δ* = sqrt(((W + w)/2)² + p²) = sqrt(2.5² + 0.3²). The tightest squeeze
//! is across the web, separation w = 1.

use std::path::{Path, PathBuf};

use cagecheck::object::mesh_format::{parse_obj, RawMesh};
use serde_json::Value;

mod common;
use common::cage_cli::*;
use common::solid::{
    box_tris, merge, reversed, to_ascii_stl, to_binary_stl, to_obj, to_off, unit_cube,
};
use common::TempDir;

type P = [f64; 3];

/// δ* of the sandwiched I-beam, derived by hand (see the file's comment).
fn sandwich_critical() -> f64 {
    (2.5f64 * 2.5 + 0.3 * 0.3).sqrt()
}

fn sandwich() -> RawMesh {
    common::solid::sandwiched_i_beam(4.0, 1.0, 0.5, 3.0, 2.0, 0.3)
}

fn repo_scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

// ---------------------------------------------------------------------------
// Running the binary.

// ---------------------------------------------------------------------------
// JSON helpers.

fn point(v: &Value) -> P {
    let a = v.as_array().unwrap_or_else(|| panic!("not an array: {v}"));
    assert_eq!(a.len(), 3, "a point of 3 coordinates: {v}");
    [num(&a[0]), num(&a[1]), num(&a[2])]
}

fn dist(a: P, b: P) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

fn critical_distances(v: &Value) -> Vec<f64> {
    v["cage_sets"]
        .as_array()
        .unwrap_or_else(|| panic!("no cage_sets: {v}"))
        .iter()
        .map(|s| num(&s["critical_distance"]))
        .collect()
}

// ---------------------------------------------------------------------------
// Meshes and their file formats.

/// Replaces vertex indices by the map's values (to glue meshes together).
fn remap(m: &mut RawMesh, map: &[(usize, usize)]) {
    for f in &mut m.faces {
        for v in f {
            if let Some(&(_, to)) = map.iter().find(|(from, _)| from == v) {
                *v = to;
            }
        }
    }
}

/// Writes `bytes` as `mesh_name` and a scenario `scenario.toml` with
/// `[object] mesh = "mesh_name"` in the folder; returns the scenario.
fn mesh_scenario(dir: &TempDir, mesh_name: &str, bytes: &[u8]) -> PathBuf {
    std::fs::write(dir.path(mesh_name), bytes).expect("write mesh");
    dir.write(
        "scenario.toml",
        &format!("name = \"test\"\n[object]\nmesh = \"{mesh_name}\"\n"),
    )
}

/// Asserts that `cage solve` rejects the mesh file, naming the scenario,
/// the `mesh` key with the file's name, and every needle. Returns stderr.
#[track_caller]
fn assert_mesh_rejected(tag: &str, mesh_name: &str, bytes: &[u8], needles: &[&str]) -> String {
    assert_mesh_rejected_with(tag, mesh_name, bytes, needles, &[])
}

/// [`assert_mesh_rejected`] under `--strict`, which refuses any mesh that
/// needs repair.
#[track_caller]
fn assert_mesh_refused_strict(
    tag: &str,
    mesh_name: &str,
    bytes: &[u8],
    needles: &[&str],
) -> String {
    assert_mesh_rejected_with(tag, mesh_name, bytes, needles, &["--strict"])
}

#[track_caller]
fn assert_mesh_rejected_with(
    tag: &str,
    mesh_name: &str,
    bytes: &[u8],
    needles: &[&str],
    flags: &[&str],
) -> String {
    let dir = TempDir::new(tag);
    let scenario = mesh_scenario(&dir, mesh_name, bytes);
    let mut args: Vec<&std::ffi::OsStr> =
        vec!["solve".as_ref(), scenario.as_os_str(), "--json".as_ref()];
    args.extend(flags.iter().map(std::ffi::OsStr::new));
    let out = run(&args);
    let err = assert_rejected(&out, needles);
    assert!(err.contains("scenario.toml"), "names the scenario:\n{err}");
    let key = format!("[object].mesh = \"{mesh_name}\"");
    assert!(err.contains(&key), "names {key}:\n{err}");
    err
}

/// Solves the mesh file without `--strict`: it is repaired. Returns the
/// JSON solution; its `repairs` name what strict mode refuses.
#[track_caller]
fn solve_repaired(tag: &str, mesh_name: &str, bytes: &[u8], strict_needle: &str) -> Value {
    let dir = TempDir::new(tag);
    let scenario = mesh_scenario(&dir, mesh_name, bytes);
    let v = solve_json(&scenario);
    let why = v["repairs"]["strict_error"]
        .as_str()
        .unwrap_or_else(|| panic!("no strict_error in the repairs: {}", v["repairs"]));
    assert!(
        why.contains(strict_needle),
        "{why:?} lacks {strict_needle:?}"
    );
    let summary = run_ok(&["solve".as_ref(), scenario.as_os_str()]);
    assert!(
        summary.contains("repaired: not a clean closed surface"),
        "the summary names the repair:\n{summary}"
    );
    v
}

/// The critical distances of a clean mesh, solved through the binary.
fn clean_critical_distances(tag: &str, m: &RawMesh) -> Vec<f64> {
    let dir = TempDir::new(tag);
    let scenario = mesh_scenario(&dir, "clean.obj", to_obj(m).as_bytes());
    let v = solve_json(&scenario);
    assert_eq!(v["repairs"]["strict_error"], Value::Null, "clean: {v}");
    critical_distances(&v)
}

#[track_caller]
fn assert_same_distances(got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(want) {
        assert_close(*g, *w);
    }
}

/// Asserts that `cage solve` rejects the scenario text. Returns stderr.
#[track_caller]
fn assert_scenario_rejected(tag: &str, text: &str, needles: &[&str]) -> String {
    let dir = TempDir::new(tag);
    let scenario = dir.write("scenario.toml", text);
    let out = run(&["solve".as_ref(), scenario.as_os_str(), "--json".as_ref()]);
    let err = assert_rejected(&out, needles);
    assert!(err.contains("scenario.toml"), "names the scenario:\n{err}");
    err
}

/// The integers in `text` after the first occurrence of `after`, up to
/// the end of its line.
fn numbers_after(text: &str, after: &str) -> Vec<usize> {
    let start = text
        .find(after)
        .unwrap_or_else(|| panic!("{after:?} not in {text}"))
        + after.len();
    let rest = text[start..].lines().next().unwrap_or("");
    rest.split(|c: char| !c.is_ascii_digit())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().unwrap())
        .collect()
}

// ---------------------------------------------------------------------------
// Bad meshes.

/// The unit cube without its top (faces 2 and 3): boundary 4-5-6-7.
fn open_cube() -> RawMesh {
    let mut m = unit_cube();
    m.faces.drain(2..4);
    m
}

#[test]
fn open_mesh_counts_and_lists_its_boundary_edges() {
    let boundary = ["[4, 5]", "[4, 7]", "[5, 6]", "[6, 7]"];
    let mut needles = vec!["not closed", "4 edges belong to only one face"];
    needles.extend(boundary);
    assert_mesh_refused_strict(
        "open-obj",
        "open.obj",
        to_obj(&open_cube()).as_bytes(),
        &needles,
    );
    assert_mesh_refused_strict(
        "open-off",
        "open.off",
        to_off(&open_cube()).as_bytes(),
        &needles,
    );
    // STL numbers vertices by first appearance: the edges are named
    // differently, but there are still 4.
    assert_mesh_refused_strict(
        "open-stl",
        "open.stl",
        to_ascii_stl(&open_cube()).as_bytes(),
        &needles[..2],
    );
    assert_mesh_refused_strict(
        "open-bstl",
        "open.stl",
        &to_binary_stl(&open_cube(), "binary STL from tests/cli_spatial.rs"),
        &needles[..2],
    );

    // Repaired: the winding number inside the topless cube is 1 less the
    // solid angle of the missing unit square over 4π (5/6 at the centre),
    // so the solid is the cube; the hole is the unit square at z = 1,
    // whose bounding box has diagonal √2.
    let v = solve_repaired(
        "open-fix",
        "open.obj",
        to_obj(&open_cube()).as_bytes(),
        "not closed",
    );
    assert_eq!(v["repairs"]["open_edges"], 4);
    assert_close(num(&v["repairs"]["largest_gap"]), 2f64.sqrt());
    assert_eq!(v["repairs"]["winding_solid"], true);
    assert_same_distances(
        &critical_distances(&v),
        &clean_critical_distances("open-clean", &unit_cube()),
    );

    // A 5 × 5 grid of squares: 20 boundary edges, some of them listed.
    let n = 5;
    let id = |i: usize, j: usize| i * (n + 1) + j;
    let grid = RawMesh {
        vertices: (0..=n)
            .flat_map(|i| (0..=n).map(move |j| [i as f64, j as f64, 0.0]))
            .collect(),
        faces: (0..n)
            .flat_map(|i| {
                (0..n).map(move |j| vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)])
            })
            .collect(),
    };
    let err = assert_mesh_refused_strict(
        "open-grid",
        "grid.obj",
        to_obj(&grid).as_bytes(),
        &[
            "not closed",
            "20 edges belong to only one face",
            "among them",
        ],
    );
    // A flat sheet bounds nothing: its winding number stays below 1/2 in
    // magnitude everywhere (the solid angle of a flat patch is under 2π).
    assert_mesh_rejected(
        "open-grid-fix",
        "grid.obj",
        to_obj(&grid).as_bytes(),
        &["winding number of the faces never exceeds 1/2"],
    );
    let listed = numbers_after(&err, "among them");
    assert!(
        !listed.is_empty() && listed.len() % 2 == 0 && listed.len() < 40,
        "some, not all, of the edges are listed:\n{err}"
    );
    let on_rim = |v: usize| {
        let (i, j) = (v / (n + 1), v % (n + 1));
        i == 0 || i == n || j == 0 || j == n
    };
    for e in listed.chunks(2) {
        assert!(on_rim(e[0]) && on_rim(e[1]), "{e:?} is not a boundary edge");
    }
}

#[test]
fn non_manifold_edge() {
    // Two cubes sharing the edge x = y = 1, z ∈ [0, 1]: the first cube's
    // vertices 2 and 6, standing in for the second's 8 and 12.
    let mut m = merge(&[unit_cube(), box_tris([1.0, 1.0, 0.0], [2.0, 2.0, 1.0])]);
    remap(&mut m, &[(8, 2), (12, 6)]);
    let on_edge: Vec<String> = (0..m.faces.len())
        .filter(|&f| m.faces[f].contains(&2) && m.faces[f].contains(&6))
        .map(|f| f.to_string())
        .collect();
    assert_eq!(on_edge.len(), 4);
    let faces = format!("[{}]", on_edge.join(", "));
    assert_mesh_refused_strict(
        "nm-edge",
        "edge.obj",
        to_obj(&m).as_bytes(),
        &["edge [2, 6]", "shared by 4 faces", &faces],
    );
    // Repaired: the union of the two cubes, the edge counted once.
    let v = solve_repaired(
        "nm-edge-fix",
        "edge.obj",
        to_obj(&m).as_bytes(),
        "shared by 4 faces",
    );
    assert_eq!(v["repairs"]["non_manifold_edges"], 1);
    assert_eq!(v["repairs"]["winding_solid"], true);
}

#[test]
fn non_manifold_vertex() {
    // Two cubes sharing only the corner (1, 1, 1): the first's vertex 6.
    let mut m = merge(&[unit_cube(), box_tris([1.0; 3], [2.0; 3])]);
    remap(&mut m, &[(8, 6)]);
    assert_mesh_refused_strict(
        "nm-vertex",
        "corner.obj",
        to_obj(&m).as_bytes(),
        &[
            "vertex 6 at [1.0, 1.0, 1.0] is non-manifold",
            "2 separate fans",
        ],
    );
    assert_mesh_refused_strict(
        "nm-vertex-off",
        "corner.off",
        to_off(&m).as_bytes(),
        &["vertex 6 at [1.0, 1.0, 1.0] is non-manifold"],
    );
    let v = solve_repaired(
        "nm-vertex-fix",
        "corner.obj",
        to_obj(&m).as_bytes(),
        "vertex 6 at [1.0, 1.0, 1.0] is non-manifold",
    );
    assert_eq!(v["repairs"]["winding_solid"], true);
    assert_eq!(v["repairs"]["intersecting_faces"], 0);
}

#[test]
fn inconsistent_orientation() {
    let mut m = unit_cube();
    m.faces[3].reverse();
    let err = assert_mesh_refused_strict(
        "flip-one",
        "flip.obj",
        to_obj(&m).as_bytes(),
        &["inconsistently oriented", "in the same direction"],
    );
    let v = solve_repaired(
        "flip-one-fix",
        "flip.obj",
        to_obj(&m).as_bytes(),
        "inconsistently",
    );
    assert_eq!(v["repairs"]["reoriented_faces"], 1);
    assert_same_distances(
        &critical_distances(&v),
        &clean_critical_distances("flip-one-clean", &unit_cube()),
    );
    let faces = numbers_after(&err, "faces ");
    let (fa, fb) = (faces[0], faces[1]);
    assert!(fa == 3 || fb == 3, "names the flipped face 3:\n{err}");
    let edge = numbers_after(&err, "edge ");
    let edge = [edge[0], edge[1]];
    for f in [fa, fb] {
        let face = &m.faces[f];
        let k = face.len();
        assert!(
            (0..k).any(|i| [face[i], face[(i + 1) % k]] == edge),
            "face {f} {face:?} does not traverse {edge:?}:\n{err}"
        );
    }
}

#[test]
fn self_intersecting_faces() {
    // Two overlapping cubes in one mesh, no vertex shared.
    let m = merge(&[unit_cube(), box_tris([0.5; 3], [1.5; 3])]);
    let v = solve_repaired(
        "overlap-fix",
        "overlap.obj",
        to_obj(&m).as_bytes(),
        "intersect",
    );
    assert_eq!(v["repairs"]["unioned_components"], 2);
    assert!(num(&v["repairs"]["intersecting_faces"]) > 0.0);
    let err = assert_mesh_refused_strict(
        "overlap",
        "overlap.obj",
        to_obj(&m).as_bytes(),
        &[
            "faces ",
            "intersect other than along a shared vertex or edge",
        ],
    );
    let faces = numbers_after(&err, "faces ");
    assert!(faces[0] < 12 && (12..24).contains(&faces[1]), "{err}");
    assert_mesh_refused_strict(
        "overlap-stl",
        "overlap.stl",
        to_ascii_stl(&m).as_bytes(),
        &["intersect other than along a shared vertex or edge"],
    );
}

#[test]
fn degenerate_face() {
    // The cube with the midpoint m = 8 of edge 0-1 added: the front's
    // triangle 0 1 5 (face 4) split into 0 m 5 and m 1 5 (face 12), and the
    // zero-area triangle 1 m 0 (face 13) closing the surface.
    let mut m = unit_cube();
    m.vertices.push([0.5, 0.0, 0.0]);
    assert_eq!(m.faces[4], vec![0, 1, 5]);
    m.faces[4] = vec![0, 8, 5];
    m.faces.push(vec![8, 1, 5]);
    m.faces.push(vec![1, 8, 0]);
    assert_mesh_refused_strict(
        "degenerate",
        "flat.obj",
        to_obj(&m).as_bytes(),
        &["face 13 has zero area", "collinear"],
    );
    // Repaired: face 13 dropped; the rest is the closed cube with a
    // T-junction at 8, which bounds the unit cube as a winding-number solid.
    let v = solve_repaired(
        "degenerate-fix",
        "flat.obj",
        to_obj(&m).as_bytes(),
        "face 13",
    );
    assert_eq!(v["repairs"]["degenerate_faces"], serde_json::json!([13]));
    assert_same_distances(
        &critical_distances(&v),
        &clean_critical_distances("degenerate-clean", &unit_cube()),
    );
}

#[test]
fn non_finite_coordinate() {
    let mut m = unit_cube();
    m.vertices[6][1] = f64::NAN;
    assert_mesh_rejected(
        "nan-obj",
        "nan.obj",
        to_obj(&m).as_bytes(),
        &["vertex 6 has a non-finite coordinate", "NaN"],
    );
    m.vertices[6][1] = f64::INFINITY;
    assert_mesh_rejected(
        "inf-off",
        "inf.off",
        to_off(&m).as_bytes(),
        &["vertex 6 has a non-finite coordinate", "inf"],
    );
    // STL rejects it while reading, naming the line.
    let stl = to_ascii_stl(&m);
    let line = stl.lines().position(|l| l.contains("inf")).unwrap() + 1;
    assert_mesh_rejected(
        "inf-stl",
        "inf.stl",
        stl.as_bytes(),
        &[&format!("line {line}:"), "non-finite coordinate"],
    );
}

#[test]
fn index_out_of_range() {
    let mut text = to_obj(&unit_cube());
    text += "f 1 2 99\n";
    assert_mesh_rejected(
        "range-obj",
        "range.obj",
        text.as_bytes(),
        &["line 21", "vertex index 99", "the file has 8"],
    );
    let mut m = unit_cube();
    m.faces[5][2] = 8;
    assert_mesh_rejected(
        "range-off",
        "range.off",
        to_off(&m).as_bytes(),
        &["face 5 refers to vertex 8", "only 8 vertices"],
    );
}

#[test]
fn unreadable_mesh_files() {
    // Missing.
    let dir = TempDir::new("missing");
    let scenario = dir.write("scenario.toml", "[object]\nmesh = \"meshes/none.obj\"\n");
    let out = run(&["solve".as_ref(), scenario.as_os_str()]);
    assert_rejected(
        &out,
        &[
            "scenario.toml",
            "[object].mesh = \"meshes/none.obj\"",
            "cannot read",
            "none.obj",
        ],
    );
    // Unknown extension.
    assert_mesh_rejected(
        "ply",
        "part.ply",
        b"ply\nformat ascii 1.0\nend_header\n",
        &["unknown mesh file extension \"ply\"", ".obj, .off or .stl"],
    );
}

#[test]
fn malformed_mesh_files_name_the_line() {
    let text = "# a comment\nv 0 0 0\nv 1 0 0\n\nv 0 1 zz\nf 1 2 3\n";
    assert_mesh_rejected(
        "bad-number",
        "bad.obj",
        text.as_bytes(),
        &["line 5", "\"zz\" is not a number"],
    );
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvx 1 2 3\nf 1 2 3\n";
    assert_mesh_rejected(
        "bad-keyword",
        "bad.obj",
        text.as_bytes(),
        &["line 4", "unknown OBJ statement \"vx\""],
    );
    let text = "v 0 0 0\nv 1 0 0\nv 0 1\nf 1 2 3\n";
    assert_mesh_rejected(
        "few-coords",
        "bad.obj",
        text.as_bytes(),
        &["line 3", "3 coordinates, found 2"],
    );
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 a\n";
    assert_mesh_rejected(
        "bad-entry",
        "bad.obj",
        text.as_bytes(),
        &["line 4", "\"a\" is not a vertex index"],
    );
    let text = "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n";
    assert_mesh_rejected(
        "bad-off",
        "bad.off",
        text.as_bytes(),
        &["line 6", "declares 4 vertices but lists 3"],
    );
}

#[test]
fn truncated_binary_stl() {
    let full = to_binary_stl(&unit_cube(), "binary STL from tests/cli_spatial.rs");
    assert_eq!(full.len(), 84 + 50 * 12);
    let cut = &full[..full.len() - 20];
    assert_mesh_rejected(
        "trunc-stl",
        "cube.stl",
        cut,
        &["not an STL file", "664 bytes", "12 triangles has 684 bytes"],
    );
    // Cut in the header.
    assert_mesh_rejected(
        "short-stl",
        "cube.stl",
        &full[..50],
        &["not an STL file", "50 bytes", "too short"],
    );
    // A binary STL whose header says `solid`, cut: still a size error.
    let mut solid = full.clone();
    solid[..5].copy_from_slice(b"solid");
    assert_mesh_rejected(
        "trunc-solid-stl",
        "cube.stl",
        &solid[..solid.len() - 7],
        &["not an STL file", "12 triangles has 684 bytes"],
    );
}

#[test]
fn inline_mesh_errors() {
    let vertices = "vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]";
    assert_scenario_rejected(
        "inline-range",
        &format!("[object]\n{vertices}\nfaces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 4]]\n"),
        &[
            "[object].vertices/faces",
            "face 3 refers to vertex 4",
            "only 4 vertices",
        ],
    );
    assert_scenario_rejected(
        "inline-nofaces",
        &format!("[object]\n{vertices}\n"),
        &["[object]", "`vertices` with `faces`", "found vertices"],
    );
    assert_scenario_rejected(
        "inline-novertices",
        "[object]\nfaces = [[0, 1, 2]]\n",
        &["[object]", "found faces"],
    );
    assert_scenario_rejected(
        "inline-2d",
        "[object]\nvertices = [[0, 0, 0], [1, 0], [0, 1, 0]]\nfaces = [[0, 1, 2]]\n",
        &["line 2", "expected a point of 3 numbers"],
    );
    // The same tetrahedron, correct, is accepted (and cages nothing).
    let dir = TempDir::new("inline-ok");
    let ok = dir.write(
        "scenario.toml",
        &format!("[object]\n{vertices}\nfaces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]\n"),
    );
    let v = solve_json(&ok);
    assert_eq!(v["dimension"].as_u64(), Some(3), "{v}");
    assert!(critical_distances(&v).is_empty(), "{v}");
}

#[test]
fn mesh_with_another_object_key() {
    let dir = TempDir::new("two-keys");
    std::fs::write(dir.path("x.obj"), to_obj(&unit_cube())).unwrap();
    let scenario = dir.write(
        "scenario.toml",
        "[object]\nmesh = \"x.obj\"\npolygon = [[0, 0], [1, 0], [0, 1]]\n",
    );
    let out = run(&["solve".as_ref(), scenario.as_os_str()]);
    assert_rejected(
        &out,
        &[
            "scenario.toml",
            "[object]",
            "exactly one of",
            "polygon, mesh",
        ],
    );
    let scenario = dir.write(
        "scenario.toml",
        "[object]\nmesh = \"x.obj\"\nvertices = [[0, 0, 0]]\nfaces = [[0, 0, 0]]\n",
    );
    let out = run(&["solve".as_ref(), scenario.as_os_str()]);
    assert_rejected(&out, &["[object]", "mesh, vertices, faces"]);
}

#[test]
fn inverted_mesh_is_flipped_with_a_note() {
    let dir = TempDir::new("inverted");
    std::fs::write(dir.path("right.obj"), to_obj(&sandwich())).unwrap();
    std::fs::write(dir.path("inverted.obj"), to_obj(&reversed(sandwich()))).unwrap();
    let right = dir.write("right.toml", "[object]\nmesh = \"right.obj\"\n");
    let inverted = dir.write("inverted.toml", "[object]\nmesh = \"inverted.obj\"\n");

    let a = solve_json(&right);
    let b = solve_json(&inverted);
    let (da, db) = (critical_distances(&a), critical_distances(&b));
    assert_eq!(da.len(), 1, "{a}");
    assert_eq!(da.len(), db.len(), "{a}\n{b}");
    for (x, y) in da.iter().zip(&db) {
        assert_close(*x, *y);
    }
    assert_close(db[0], sandwich_critical());
    assert_eq!(a["reflex_edges"], b["reflex_edges"]);

    // -v prints a note about the flip on stderr, only for the inverted one.
    let out = run(&["solve".as_ref(), "-v".as_ref(), inverted.as_os_str()]);
    assert_ok(&out);
    let err = stderr(&out);
    assert!(
        err.lines()
            .any(|l| l.starts_with("note:") && l.contains("flipped")),
        "no note on the flip:\n{err}"
    );
    let out = run(&["solve".as_ref(), "-v".as_ref(), right.as_os_str()]);
    assert_ok(&out);
    assert!(!stderr(&out).contains("flipped"), "{}", stderr(&out));
    // Without -v, no notes.
    let out = run(&["solve".as_ref(), inverted.as_os_str()]);
    assert_ok(&out);
    assert!(!stderr(&out).contains("note:"), "{}", stderr(&out));
}

// ---------------------------------------------------------------------------
// Formats in 3-D, on the sandwiched I-beam.

fn sandwich_scenario(dir: &TempDir) -> PathBuf {
    mesh_scenario(dir, "sandwich.obj", to_obj(&sandwich()).as_bytes())
}

#[test]
fn solve_json_sandwiched_i_beam() {
    let dir = TempDir::new("sp-solve");
    let v = solve_json(&sandwich_scenario(&dir));
    assert_eq!(v["dimension"].as_u64(), Some(3), "{v}");
    for key in [
        "cells",
        "portals",
        "nodes",
        "edges",
        "reflex_edges",
        "cage_sets",
        "timings",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    let cells = v["cells"].as_u64().expect("cells");
    assert!(cells >= 1);
    assert!(v["portals"].as_u64().is_some(), "{v}");
    assert!(v["edges"].as_u64().is_some(), "{v}");
    assert_eq!(
        v["nodes"].as_u64(),
        Some(cells * (cells + 1) / 2),
        "nodes are the unordered cell pairs"
    );
    // Each pocket is a box recess open on one side: concave edges where
    // the web meets the flanges (2) and the plates (2), and where the
    // flanges meet the plates (4); 8 per pocket.
    assert_eq!(v["reflex_edges"].as_u64(), Some(16), "{v}");
    assert_eq!(v["box"]["min"].as_array().map(Vec::len), Some(3), "{v}");

    let sets = v["cage_sets"].as_array().expect("cage_sets");
    assert_eq!(sets.len(), 1, "exactly one cage set: {v}");
    let set = &sets[0];
    assert_eq!(set["id"].as_u64(), Some(0));
    assert_close(num(&set["critical_distance"]), sandwich_critical());
    assert!(set.get("critical_distance_bracket").is_none(), "{set}");
    let t = &set["tightest"];
    let (a, b) = (point(&t["a"]), point(&t["b"]));
    assert_close(num(&t["separation"]), 1.0);
    assert_close(dist(a, b), 1.0);
    // Across the web, one finger on each face.
    assert_close(a[0].abs(), 0.5);
    assert_close(b[0].abs(), 0.5);
    assert!(a[0] * b[0] < 0.0, "{t}");
    let set_nodes = set["nodes"].as_array().expect("nodes");
    assert!(!set_nodes.is_empty());
    for n in set_nodes {
        let ij = n.as_array().unwrap_or_else(|| panic!("not [i, j]: {n}"));
        assert_eq!(ij.len(), 2, "{n}");
        let (i, j) = (ij[0].as_u64().unwrap(), ij[1].as_u64().unwrap());
        assert!(i <= j && j < cells, "{n}");
    }
}

#[test]
fn the_same_solid_from_every_format() {
    // ASCII STL and OFF keep the coordinates exactly (binary STL would
    // round 0.3 to f32).
    let dir = TempDir::new("sp-formats");
    for (name, bytes) in [
        ("s.off", to_off(&sandwich()).into_bytes()),
        ("s.stl", to_ascii_stl(&sandwich()).into_bytes()),
    ] {
        let v = solve_json(&mesh_scenario(&dir, name, &bytes));
        let d = critical_distances(&v);
        assert_eq!(d.len(), 1, "{name}: {v}");
        assert_close(d[0], sandwich_critical());
    }
}

#[test]
fn query_sandwiched_i_beam() {
    let dir = TempDir::new("sp-query-s");
    let s = sandwich_scenario(&dir);
    let text = "# ax ay az bx by bz\n\
                -1.25 0 0 1.25 0 0\n\
                \n\
                -1.25, 0, 0, 1.25, 0, 0   # the same, with commas\n\
                -10,0,0  10 0 0\n\
                \t# indented comment\n\
                0 0 0 3 0 0\n\
                1 0.5 -0.5 -1 -0.5 0.5\n";
    let answers = query(&s, text);
    assert_eq!(answers.len(), 5, "{answers:?}");
    let fields = [
        "cage_set",
        "caged",
        "critical_distance",
        "fixed_caged",
        "separation",
        "stretch_caged",
        "stretch_critical_distance",
        "stretching_set",
    ];
    for k in [0, 1, 4] {
        let a = &answers[k];
        assert_eq!(keys(a), fields, "{a}");
        assert_eq!(a["caged"], Value::Bool(true), "answer {k}: {a}");
        assert_eq!(a["cage_set"].as_u64(), Some(0), "answer {k}: {a}");
        assert_close(num(&a["critical_distance"]), sandwich_critical());
    }
    assert_close(num(&answers[0]["separation"]), 2.5);
    assert_close(num(&answers[1]["separation"]), 2.5);
    assert_close(num(&answers[4]["separation"]), 6f64.sqrt());

    // Both outside, far apart (and outside the box): free, critical
    // distance = separation.
    let free = &answers[2];
    assert_eq!(keys(free), fields, "{free}");
    assert_eq!(free["caged"], Value::Bool(false), "{free}");
    assert_eq!(free["cage_set"], Value::Null, "{free}");
    assert_close(num(&free["separation"]), 20.0);
    assert_close(num(&free["critical_distance"]), 20.0);

    // Finger a in the web.
    let inside = &answers[3];
    assert_eq!(keys(inside), ["error"], "{inside}");
    let e = inside["error"].as_str().expect("error message");
    assert!(
        e.contains("finger a") && e.contains("inside the object"),
        "{e}"
    );
}

#[test]
fn query_rejects_a_line_of_four_numbers() {
    let dir = TempDir::new("sp-query-bad");
    let s = sandwich_scenario(&dir);
    let placements = dir.write("placements.txt", "# ok\n-1.25 0 0 1.25 0 0\n-1 0 1 0\n");
    let out = run(&[
        "query".as_ref(),
        s.as_os_str(),
        "--placements".as_ref(),
        placements.as_os_str(),
    ]);
    let file_line = format!("{}:3", placements.display());
    assert_rejected(
        &out,
        &[
            &file_line,
            "expected 6 numbers, found 4",
            "ax ay az bx by bz",
        ],
    );
}

/// True when `p` is in the open interior of the sandwiched I-beam built by
/// `sandwich()`, by its own grid of cells (not the solver's test): every
/// point a tiny step away from `p` diagonally, in all 8 directions, lies in
/// a closed solid cell.
fn inside_sandwich(p: P) -> bool {
    let xs = [-2.0, -0.5, 0.5, 2.0];
    let ys = [-1.5, -1.0, 1.0, 1.5];
    let zs = [-1.3, -1.0, 1.0, 1.3];
    let solid = |i: usize, j: usize, k: usize| !((i == 0 || i == 2) && j == 1 && k == 1);
    let in_cell = |q: P| {
        (0..3).any(|i| {
            (0..3).any(|j| {
                (0..3).any(|k| {
                    solid(i, j, k)
                        && (xs[i]..=xs[i + 1]).contains(&q[0])
                        && (ys[j]..=ys[j + 1]).contains(&q[1])
                        && (zs[k]..=zs[k + 1]).contains(&q[2])
                })
            })
        })
    };
    let e = 1e-7;
    (0..8).all(|s: usize| {
        let d = |bit: usize| if s >> bit & 1 == 1 { e } else { -e };
        in_cell([p[0] + d(0), p[1] + d(1), p[2] + d(2)])
    })
}

/// Asserts that every straight move of the path keeps both fingers out of
/// the solid's interior (sampled finely: the thinnest part is 0.3).
#[track_caller]
fn assert_path_is_free(p: &Value) {
    let w: Vec<(P, P)> = p["waypoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| (point(&x["a"]), point(&x["b"])))
        .collect();
    for (m, pair) in w.windows(2).enumerate() {
        let ((a0, b0), (a1, b1)) = (pair[0], pair[1]);
        for (finger, from, to) in [("a", a0, a1), ("b", b0, b1)] {
            let steps = 2000;
            for k in 0..=steps {
                let t = k as f64 / steps as f64;
                let q: P = std::array::from_fn(|c| from[c] + t * (to[c] - from[c]));
                assert!(
                    !inside_sandwich(q),
                    "move {m}: finger {finger} at {q:?} is inside the solid\n{p}"
                );
            }
        }
    }
}

#[test]
fn path_sandwiched_i_beam() {
    let dir = TempDir::new("sp-path");
    let s = sandwich_scenario(&dir);
    // The interior test itself: the web, a face shared by two flange cells,
    // a pocket, a point on the surface, one on an edge.
    assert!(inside_sandwich([0.0; 3]));
    assert!(inside_sandwich([-0.5, -1.25, 0.0]));
    assert!(!inside_sandwich([-1.25, 0.0, 0.0]));
    assert!(!inside_sandwich([0.0, 0.0, -1.3]));
    assert!(!inside_sandwich([-2.0, 1.0, -1.3]));
    for (a, b, caged) in [
        ([-1.25, 0.0, 0.0], [1.25, 0.0, 0.0], true),
        ([1.0, 0.5, -0.5], [-1.0, -0.5, 0.5], true),
        ([1.0, 0.5, -0.5], [-1.5, -0.5, 0.5], false),
        ([-10.0, 0.0, 0.0], [10.0, 0.0, 0.0], false),
    ] {
        let arg = |p: P| format!("{},{},{}", p[0], p[1], p[2]);
        let q = &query(
            &s,
            &format!("{} {} {} {} {} {}\n", a[0], a[1], a[2], b[0], b[1], b[2]),
        )[0];
        assert_eq!(q["caged"], Value::Bool(caged), "{a:?} {b:?}: {q}");
        let critical = num(&q["critical_distance"]);
        if caged {
            assert_close(critical, sandwich_critical());
        } else {
            assert_close(critical, dist(a, b));
        }
        let p = path_json(&s, &arg(a), &arg(b));
        let w = p["waypoints"].as_array().expect("waypoints");
        assert!(w.len() >= 2, "{p}");
        assert_eq!(point(&w[0]["a"]), a, "first waypoint is the query: {p}");
        assert_eq!(point(&w[0]["b"]), b, "first waypoint is the query: {p}");
        let last = w.last().unwrap();
        assert_eq!(
            point(&last["a"]),
            point(&last["b"]),
            "a == b at the end: {p}"
        );
        let mut widest = 0.0f64;
        for x in w {
            let d = dist(point(&x["a"]), point(&x["b"]));
            assert_close(num(&x["separation"]), d);
            widest = widest.max(d);
        }
        assert_close(num(&p["max_separation"]), critical);
        assert_close(num(&p["critical_distance"]), critical);
        assert_close(widest, critical);
        assert_path_is_free(&p);
    }
}

#[test]
fn path_needs_three_coordinates() {
    let dir = TempDir::new("sp-path-bad");
    let s = sandwich_scenario(&dir);
    let out = run(&[
        "path".as_ref(),
        s.as_os_str(),
        "--a".as_ref(),
        "1,2".as_ref(),
        "--b".as_ref(),
        "1.25,0,0".as_ref(),
    ]);
    assert_rejected(&out, &["--a 1,2", "expected 3 numbers, found 2"]);
    let out = run(&[
        "path".as_ref(),
        s.as_os_str(),
        "--a".as_ref(),
        "-1.25,0,0".as_ref(),
        "--b".as_ref(),
        "1,2,3,4".as_ref(),
        "--json".as_ref(),
    ]);
    assert_rejected(&out, &["--b 1,2,3,4", "expected 3 numbers, found 4"]);
    // A finger inside the solid (the web).
    let out = run(&[
        "path".as_ref(),
        s.as_os_str(),
        "--a".as_ref(),
        "0,0,0".as_ref(),
        "--b".as_ref(),
        "1.25,0,0".as_ref(),
    ]);
    assert_rejected(&out, &["finger a", "inside the object"]);
}

#[test]
fn obj_picture() {
    let dir = TempDir::new("sp-obj");
    let s = sandwich_scenario(&dir);
    let v = solve_json(&s);
    let file = dir.path("pictures/sandwich.obj");
    let text = run_ok(&[
        "solve".as_ref(),
        s.as_os_str(),
        "--json".as_ref(),
        "--obj".as_ref(),
        file.as_os_str(),
    ]);
    let with_obj: Value = serde_json::from_str(text.trim()).expect("JSON with --obj");
    assert_eq!(critical_distances(&with_obj), critical_distances(&v));

    let picture = std::fs::read_to_string(&file).expect("OBJ written");
    let count = |kw: &str| {
        picture
            .lines()
            .filter(|l| l.split_whitespace().next() == Some(kw))
            .count()
    };
    let (nv, nf, nl) = (count("v"), count("f"), count("l"));
    let mesh = parse_obj(&picture).unwrap_or_else(|e| panic!("the picture does not parse: {e}"));
    assert_eq!(mesh.vertices.len(), nv);
    assert_eq!(mesh.faces.len(), nf);
    for f in &mesh.faces {
        assert!(f.len() >= 3, "{f:?}");
        assert!(f.iter().all(|&i| i < nv), "face {f:?} out of range");
    }
    let cells = v["cells"].as_u64().unwrap() as usize;
    assert!(nf >= num(&v["object_triangles"]) as usize + 4 * cells);
    assert!(nv >= num(&v["object_vertices"]) as usize + 2);
    assert_eq!(nl, 1, "one grasp line per cage set");

    let groups: Vec<&str> = picture
        .lines()
        .filter_map(|l| l.strip_prefix("o "))
        .collect();
    assert_eq!(groups.len(), 1 + cells + 1, "{groups:?}");
    assert_eq!(groups[0], "object");
    for (k, g) in groups[1..=cells].iter().enumerate() {
        assert_eq!(*g, format!("cells/{k}"));
    }
    let last = groups[cells + 1];
    assert!(last.starts_with("cage_set_0"), "{last}");
    assert!(
        last.contains(&format!("{:.6}", sandwich_critical())),
        "{last}"
    );

    // The object group: the solid's vertices and triangles.
    let object: Vec<&str> = picture
        .lines()
        .skip_while(|l| *l != "o object")
        .skip(1)
        .take_while(|l| !l.starts_with("o "))
        .collect();
    let in_object = |kw: &str| object.iter().filter(|l| l.starts_with(kw)).count();
    assert_eq!(in_object("v "), num(&v["object_vertices"]) as usize);
    assert_eq!(in_object("f "), num(&v["object_triangles"]) as usize);

    // The grasp line joins the tightest placement's fingers.
    let line = picture.lines().find(|l| l.starts_with("l ")).unwrap();
    let ends: Vec<usize> = line[2..]
        .split_whitespace()
        .map(|t| t.parse::<usize>().unwrap() - 1)
        .collect();
    assert_eq!(ends.len(), 2, "{line}");
    let t = &v["cage_sets"][0]["tightest"];
    assert_close(dist(mesh.vertices[ends[0]], point(&t["a"])), 0.0);
    assert_close(dist(mesh.vertices[ends[1]], point(&t["b"])), 0.0);
}

/// A finger in the hollow cube's sealed cavity ([-0.5, 0.5]³) can never
/// leave: `cage path` answers so with exit code 0 and no path.
#[test]
fn path_shut_in_a_cavity_has_no_escape() {
    let cube = repo_scenario("hollow-cube.toml");
    for (a, b, shut) in [
        ("0,0,0", "3,3,3", vec!["a"]),
        ("3,-3,3", "0.2,0.1,0", vec!["b"]),
        ("0,0,0", "0.3,0.3,-0.3", vec!["a", "b"]),
    ] {
        let out = run(&[
            "path".as_ref(),
            cube.as_os_str(),
            "--a".as_ref(),
            a.as_ref(),
            "--b".as_ref(),
            b.as_ref(),
            "--json".as_ref(),
        ]);
        let text = assert_ok(&out);
        assert!(out.stderr.is_empty(), "{}", stderr(&out));
        let v: Value = serde_json::from_str(text.trim()).expect("one JSON object");
        assert!(
            v["escape_path"].is_null() && v.get("waypoints").is_none(),
            "{v}"
        );
        assert_eq!(v["critical_distance"], "inf", "{v}");
        assert_eq!(v["shut_in"], serde_json::json!(shut), "{v}");
        let text = run_ok(&[
            "path".as_ref(),
            cube.as_os_str(),
            "--a".as_ref(),
            a.as_ref(),
            "--b".as_ref(),
            b.as_ref(),
        ]);
        assert!(
            text.starts_with("no escape path: ") && text.contains("infinite"),
            "{text}"
        );
    }
}

/// `--min-depth` and `--sort depth` on the egg carton (one deep cell, the
/// rest shallow): the OBJ has a grasp group for exactly the sets the JSON
/// does not mark below the threshold, deepest first, each named with its
/// depth.
#[test]
fn obj_picture_follows_the_listing() {
    let dir = TempDir::new("sp-obj-listing");
    let carton = repo_scenario("egg-carton.toml");
    let file = dir.path("carton.obj");
    let solve_listed = |extra: &[&str]| -> Value {
        let mut args = vec![
            std::ffi::OsStr::new("solve"),
            carton.as_os_str(),
            "--json".as_ref(),
        ];
        args.extend(extra.iter().map(std::ffi::OsStr::new));
        serde_json::from_str(run_ok(&args).trim()).expect("JSON")
    };
    // With --min-depth 1 the absolute threshold is the object's size.
    let v = solve_listed(&["--min-depth", "1"]);
    let side = num(&v["min_depth"]["absolute"]);
    let depths: Vec<f64> = v["cage_sets"]
        .as_array()
        .expect("cage sets")
        .iter()
        .map(|c| num(&c["depth"]))
        .collect();
    let (lo, hi) = depths
        .iter()
        .fold((f64::MAX, 0.0f64), |(lo, hi), &d| (lo.min(d), hi.max(d)));
    assert!(
        lo < hi,
        "the carton has sets of different depths: {depths:?}"
    );
    let cut = (lo + hi) / 2.0;
    let f = format!("{}", cut / side);
    let obj = file.to_string_lossy().into_owned();
    let v = solve_listed(&["--sort", "depth", "--min-depth", &f, "--obj", &obj]);
    let sets = v["cage_sets"].as_array().expect("cage sets");
    let kept: Vec<(u64, f64)> = sets
        .iter()
        .filter(|c| c["below_min_depth"] == false)
        .map(|c| (c["id"].as_u64().expect("id"), num(&c["depth"])))
        .collect();
    assert!(!kept.is_empty() && kept.len() < sets.len(), "{v}");
    assert!(kept.iter().all(|&(_, d)| d >= cut - 1e-9), "{kept:?}");
    let picture = std::fs::read_to_string(&file).expect("OBJ written");
    let groups: Vec<&str> = picture
        .lines()
        .filter_map(|l| l.strip_prefix("o cage_set_"))
        .collect();
    assert_eq!(groups.len(), kept.len(), "{groups:?}");
    for (g, (id, depth)) in groups.iter().zip(&kept) {
        assert!(g.starts_with(&format!("{id}_critical_")), "{g}");
        assert!(g.ends_with(&format!("_depth_{depth:.6}")), "{g} vs {depth}");
    }
}

#[test]
fn picture_flags_match_the_dimension() {
    let dir = TempDir::new("sp-flags");
    let s = sandwich_scenario(&dir);
    let svg = dir.path("x.svg");
    let out = run(&[
        "solve".as_ref(),
        s.as_os_str(),
        "--svg".as_ref(),
        svg.as_os_str(),
    ]);
    assert_rejected(&out, &["--svg", "planar"]);
    assert!(!svg.exists(), "no SVG written for a polyhedron");

    let planar = dir.write(
        "planar.toml",
        "[object]\npolygon = [[-2, -1.5], [2, -1.5], [2, -1], [0.5, -1], [0.5, 1], [2, 1], [2, 1.5], [-2, 1.5], [-2, 1], [-0.5, 1], [-0.5, -1], [-2, -1]]\n",
    );
    let obj = dir.path("x.obj");
    let out = run(&[
        "solve".as_ref(),
        planar.as_os_str(),
        "--json".as_ref(),
        "--obj".as_ref(),
        obj.as_os_str(),
    ]);
    assert_rejected(&out, &["--obj", "polyhedral"]);
    assert!(!obj.exists(), "no OBJ written for a polygon");
}

// ---------------------------------------------------------------------------
// The shipped scenarios.

#[test]
fn shipped_sandwiched_i_beam_from_elsewhere() {
    let scenario = repo_scenario("sandwiched-i-beam.toml");
    assert!(scenario.is_absolute());
    // Run from an unrelated working directory: the mesh path is relative
    // to the scenario file, not to the working directory.
    let dir = TempDir::new("sp-shipped");
    let cwd = dir.path("");
    let text = assert_ok(&run_in(
        &cwd,
        &["solve".as_ref(), scenario.as_os_str(), "--json".as_ref()],
    ));
    let v: Value = serde_json::from_str(text.trim()).expect("valid JSON");
    assert_eq!(v["dimension"].as_u64(), Some(3));
    let d = critical_distances(&v);
    assert_eq!(d.len(), 1, "{v}");
    assert_close(d[0], sandwich_critical());
    // The shipped mesh is the same solid as the test builder's.
    let mine = solve_json(&sandwich_scenario(&dir));
    assert_close(d[0], critical_distances(&mine)[0]);

    // A relative scenario path from the mesh folder.
    let meshes = repo_scenario("meshes");
    let text = assert_ok(&run_in(
        &meshes,
        &[
            "solve".as_ref(),
            "../sandwiched-i-beam.toml".as_ref(),
            "--json".as_ref(),
        ],
    ));
    let v: Value = serde_json::from_str(text.trim()).expect("valid JSON");
    assert_close(critical_distances(&v)[0], sandwich_critical());
}

#[test]
fn shipped_thick_plates_and_inline_tetrahedron() {
    // Plates 0.8 thick: rounding a flange (t = 0.5) is cheaper,
    // sqrt(2.5² + 0.5²) = sqrt(6.5).
    let v = solve_json(&repo_scenario("sandwiched-i-beam-thick.toml"));
    let d = critical_distances(&v);
    assert_eq!(d.len(), 1, "{v}");
    assert_close(d[0], 6.5f64.sqrt());
    // A convex solid cages nothing.
    let v = solve_json(&repo_scenario("tetrahedron-inline.toml"));
    assert_eq!(v["dimension"].as_u64(), Some(3));
    assert!(critical_distances(&v).is_empty(), "{v}");
}

/// Far-apart fingers at the largest coordinates accepted (±1e100, as for
/// objects): the separation, 2e100, is a number and the placement free,
/// never JSON `null` or `"inf"`. Beyond them a placement is refused, naming
/// the line or the flag.
#[test]
fn query_huge_finite_coordinates() {
    let dir = TempDir::new("sp-huge");
    let s = sandwich_scenario(&dir);
    let a = &query(&s, "-1e100 0 0 1e100 0 0\n")[0];
    assert_eq!(a["caged"], Value::Bool(false), "{a}");
    assert!(a["separation"].is_number(), "{a}");
    assert!(a["critical_distance"].is_number(), "{a}");
    assert!((num(&a["separation"]) / 2e100 - 1.0).abs() < 1e-12, "{a}");
    let p = path_json(&s, "-1e100,0,0", "1e100,0,0");
    assert!(p["max_separation"].is_number(), "{p}");
    let file = dir.write("far.txt", "-1e200 0 0 1e200 0 0\n");
    let out = run(&[
        "query".as_ref(),
        s.as_os_str(),
        "--placements".as_ref(),
        file.as_os_str(),
    ]);
    assert_rejected(&out, &["far.txt:1:", "`-1e200` lies beyond ±1e100"]);
    let out = path(&s, "-1e200,0,0", "1e200,0,0", &[]);
    assert_rejected(&out, &["--a ", "`-1e200` lies beyond ±1e100"]);
}

// ---------------------------------------------------------------------------
// Strictness and objects in several parts.

/// The unit cube of quads with corner (0, 0, 1) lifted by 1e-7, making the
/// top quad non-planar (the two side quads through it stay in their
/// planes), and its right face (x = 1) missing:
/// four open edges, a hole whose bounding box has diagonal √2.
fn lifted_open_cube() -> RawMesh {
    let mut m = common::solid::box_quads([0.0; 3], [1.0; 3]);
    for p in m.vertices.iter_mut().filter(|p| **p == [0.0, 0.0, 1.0]) {
        p[2] += 1e-7;
    }
    m.faces.remove(4);
    m
}

#[test]
fn strict_refusal_names_every_defect() {
    let m = lifted_open_cube();
    let err = assert_mesh_refused_strict(
        "strict-all",
        "mug.obj",
        to_obj(&m).as_bytes(),
        &[
            "is not planar",
            "strict; without it",
            "triangulated 1 non-planar faces: 1;",
            "4 open edges",
        ],
    );
    assert!(!err.contains("not a clean closed surface"), "{err}");
    // The scenario key does the same as the flag.
    let dir = TempDir::new("strict-key");
    std::fs::write(dir.path("mug.obj"), to_obj(&m)).unwrap();
    let scenario = dir.write(
        "scenario.toml",
        "[object]\nmesh = \"mug.obj\"\nstrict = true\n",
    );
    assert_rejected(
        &run(&["solve".as_ref(), scenario.as_os_str()]),
        &["is not planar", "4 open edges"],
    );
    // Without strictness it solves, as the unit cube.
    let v = solve_repaired("strict-off", "mug.obj", to_obj(&m).as_bytes(), "not planar");
    assert_eq!(v["repairs"]["non_planar_faces"], serde_json::json!([1]));
    assert_eq!(v["repairs"]["open_edges"], 4);
    assert_close(num(&v["repairs"]["largest_gap"]), 2f64.sqrt());
}

/// The sandwiched I-beam as five overlapping boxes (flanges and web through
/// the plates, plates over the outline): their union is the beam.
fn sandwich_parts() -> Vec<RawMesh> {
    vec![
        box_tris([-2.0, 1.0, -1.3], [2.0, 1.5, 1.3]),
        box_tris([-2.0, -1.5, -1.3], [2.0, -1.0, 1.3]),
        box_tris([-0.5, -1.5, -1.3], [0.5, 1.5, 1.3]),
        box_tris([-2.0, -1.5, -1.3], [2.0, 1.5, -1.0]),
        box_tris([-2.0, -1.5, 1.0], [2.0, 1.5, 1.3]),
    ]
}

#[test]
fn several_files_are_one_object() {
    let dir = TempDir::new("parts");
    let mut names = Vec::new();
    for (i, part) in sandwich_parts().iter().enumerate() {
        let name = if i % 2 == 0 {
            format!("part-{i}.obj")
        } else {
            format!("part-{i}.stl")
        };
        let bytes = if i % 2 == 0 {
            to_obj(part).into_bytes()
        } else {
            to_ascii_stl(part).into_bytes()
        };
        std::fs::write(dir.path(&name), bytes).unwrap();
        names.push(format!("{name:?}"));
    }
    let scenario = dir.write(
        "scenario.toml",
        &format!("[object]\nmesh = [{}]\n", names.join(", ")),
    );
    let v = solve_json(&scenario);
    assert_eq!(v["repairs"]["unioned_components"], 5);
    let d = critical_distances(&v);
    assert_close(d.iter().copied().fold(0.0, f64::max), sandwich_critical());
    // A missing part names its file.
    let broken = dir.write(
        "broken.toml",
        "[object]\nmesh = [\"part-0.obj\", \"gone.obj\"]\n",
    );
    assert_rejected(
        &run(&["solve".as_ref(), broken.as_os_str()]),
        &["broken.toml", "gone.obj", "cannot read"],
    );
}

#[test]
fn obj_groups_are_one_object() {
    // The parts as named groups of one OBJ file (indices count through the
    // whole file).
    let mut text = String::new();
    let mut base = 0;
    for (i, part) in sandwich_parts().iter().enumerate() {
        text.push_str(&format!("g part_{i}\n"));
        for p in &part.vertices {
            text.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
        }
        for f in &part.faces {
            let idx: Vec<String> = f.iter().map(|v| (v + base + 1).to_string()).collect();
            text.push_str(&format!("f {}\n", idx.join(" ")));
        }
        base += part.vertices.len();
    }
    let dir = TempDir::new("groups");
    let scenario = mesh_scenario(&dir, "groups.obj", text.as_bytes());
    let v = solve_json(&scenario);
    assert_eq!(v["repairs"]["unioned_components"], 5);
    let d = critical_distances(&v);
    assert_close(d.iter().copied().fold(0.0, f64::max), sandwich_critical());
}
