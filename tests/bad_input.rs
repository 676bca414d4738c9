//! Every rejection the `cage` binary promises, run end to end: bad scenario
//! files, bad placement files and bad `--a`/`--b` arguments exit with code 2
//! and a message that names what is wrong and where, without panicking.
//! Inputs the loader accepts and cleans (repeated and collinear vertices)
//! solve to the same cage sets as the cleaned polygon.

use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;

mod common;
use common::cage_cli::*;
use common::TempDir;

/// The I-beam of `scenarios/i-beam.toml`.
const I_BEAM: &str = "[[-2, -1.5], [2, -1.5], [2, -1], [0.5, -1], [0.5, 1], [2, 1], [2, 1.5], [-2, 1.5], [-2, 1], [-0.5, 1], [-0.5, -1], [-2, -1]]";

/// A valid ring far from the origin, so that a bad ring placed after it has
/// index 1 and the message must name ring 1.
const FAR_RING: &str = "[[10, 10], [11, 10], [11, 11]]";

/// `cage solve --json` on a scenario with this text.
fn solve_text(tag: &str, text: &str) -> Output {
    let dir = TempDir::new(tag);
    let file = dir.write("scenario.toml", text);
    run(&["solve".as_ref(), file.as_os_str(), "--json".as_ref()])
}

/// Asserts that `cage solve` rejects the scenario text, naming the file and
/// every needle.
#[track_caller]
fn assert_scenario_rejected(tag: &str, text: &str, needles: &[&str]) -> String {
    let out = solve_text(tag, text);
    let err = assert_rejected(&out, needles);
    assert!(
        err.contains("scenario.toml"),
        "stderr does not name the file:\n{err}"
    );
    err
}

fn polygon(ring: &str) -> String {
    format!("[object]\npolygon = {ring}\n")
}

/// The bad ring as ring 1, after a valid one.
fn second_ring(ring: &str) -> String {
    format!("[object]\npolygons = [{FAR_RING}, {ring}]\n")
}

/// True when `err` names one of the given edges (`edge E (vertices E-N)`
/// for a ring meeting itself, `edge E of ring R (vertices E-N)` otherwise).
fn names_one_of(err: &str, candidates: &[String]) -> bool {
    candidates.iter().any(|c| err.contains(c.as_str()))
}

// --- scenario files -----------------------------------------------------

#[test]
fn too_few_distinct_vertices() {
    assert_scenario_rejected(
        "few",
        &polygon("[[0, 0], [1, 0], [0, 0], [1, 0]]"),
        &[
            "[object].polygon",
            "ring 0",
            "2 distinct vertices",
            "at least 3",
        ],
    );
    assert_scenario_rejected(
        "few1",
        &second_ring("[[0, 0], [1, 0], [1, 0], [0, 0]]"),
        &["[object].polygons", "ring 1", "2 distinct vertices"],
    );
    assert_scenario_rejected(
        "few0",
        &second_ring("[]"),
        &["[object].polygons", "ring 1", "0 distinct vertices"],
    );
}

#[test]
fn empty_object() {
    assert_scenario_rejected(
        "norings",
        "[object]\npolygons = []\n",
        &["[object].polygons", "no rings"],
    );
}

#[test]
fn non_finite_coordinates() {
    assert_scenario_rejected(
        "inf",
        &polygon("[[0, 0], [1, 0], [inf, 1]]"),
        &["[object].polygon", "ring 0 vertex 2", "non-finite", "inf"],
    );
    assert_scenario_rejected(
        "neginf",
        &second_ring("[[0, 0], [1, -inf], [1, 1]]"),
        &["[object].polygons", "ring 1 vertex 1", "non-finite"],
    );
    assert_scenario_rejected(
        "nan",
        &polygon("[[0, 0], [1, 0], [1, nan]]"),
        &["[object].polygon", "ring 0 vertex 2", "non-finite", "NaN"],
    );
    assert_scenario_rejected(
        "nan1",
        &second_ring("[[nan, 0], [1, 0], [1, 1]]"),
        &["ring 1 vertex 0", "non-finite"],
    );
    // Finite, but too far out for the triangulation and the products.
    assert_scenario_rejected(
        "huge",
        &polygon("[[0, 0], [1e308, 0], [1e308, 1e308], [0, 1e308]]"),
        &["[object].polygon", "ring 0 vertex 1", "beyond ±1e100"],
    );
    // Within ±1e100, but outside the range the triangulation takes.
    assert_scenario_rejected(
        "large",
        &polygon("[[0, 0], [1e90, 0], [1e90, 1e90], [0, 1e90]]"),
        &["beyond ±3.2138760885179806e60", "triangulation's range"],
    );
    assert_scenario_rejected(
        "tiny",
        &polygon("[[0, 0], [1e-60, 0], [1e-60, 1e-60], [0, 1e-60]]"),
        &["below 1.793662034335766e-43", "triangulation's range"],
    );
}

#[test]
fn zero_area_ring() {
    assert_scenario_rejected(
        "collinear",
        &polygon("[[0, 0], [1, 1], [2, 2], [3, 3]]"),
        &["[object].polygon", "ring 0", "zero area"],
    );
    assert_scenario_rejected(
        "collinear1",
        &second_ring("[[0, 0], [2, 0], [1, 0], [3, 0]]"),
        &["[object].polygons", "ring 1", "zero area"],
    );
}

#[test]
fn self_intersecting_bow_tie() {
    // Edge 0 (0,0)-(3,3) crosses edge 2 (3,0)-(0,2); no other pair meets.
    assert_scenario_rejected(
        "bowtie",
        &polygon("[[0, 0], [3, 3], [3, 0], [0, 2]]"),
        &[
            "[object].polygon",
            "ring 0 intersects itself",
            "edge 0 (vertices 0-1)",
            "edge 2 (vertices 2-3)",
        ],
    );
    assert_scenario_rejected(
        "bowtie1",
        &second_ring("[[0, 0], [3, 3], [3, 0], [0, 2]]"),
        &[
            "[object].polygons",
            "ring 1 intersects itself",
            "edge 0 (vertices 0-1)",
            "edge 2 (vertices 2-3)",
        ],
    );
    // Indices are those of the input, not of the cleaned ring.
    assert_scenario_rejected(
        "bowtie-dup",
        &polygon("[[0, 0], [0, 0], [3, 3], [3, 0], [0, 2]]"),
        &[
            "ring 0 intersects itself",
            "(vertices 0-2)",
            "edge 3 (vertices 3-4)",
        ],
    );
}

#[test]
fn self_intersecting_symmetric_bow_tie() {
    // The two lobes have opposite orientation and equal area, so the signed
    // area is 0; the ring is still a bow-tie, not a collinear ring.
    let err = assert_scenario_rejected(
        "bowtie-sym",
        &polygon("[[0, 0], [2, 2], [2, 0], [0, 2]]"),
        &[
            "[object].polygon",
            "ring 0 intersects itself",
            "edge 0 (vertices 0-1)",
            "edge 2 (vertices 2-3)",
        ],
    );
    assert!(!err.contains("collinear"), "{err}");
}

#[test]
fn ring_touching_itself_at_a_vertex() {
    // A figure eight through (1,1), visited twice.
    let err = assert_scenario_rejected(
        "figure-eight",
        &polygon("[[0, 0], [1, 1], [2, 0], [2, 2], [1, 1], [0, 2]]"),
        &["ring 0 intersects itself"],
    );
    let ok: Vec<String> = [(0, 1), (1, 2), (3, 4), (4, 5)]
        .iter()
        .flat_map(|&(e, n)| {
            [
                format!("edge {e} (vertices {e}-{n}) meets"),
                format!("meets edge {e} (vertices {e}-{n})"),
            ]
        })
        .collect();
    assert!(names_one_of(&err, &ok), "{err}");
}

#[test]
fn two_rings_crossing() {
    let err = assert_scenario_rejected(
        "cross",
        "[object]\npolygons = [[[0, 0], [2, 0], [2, 2], [0, 2]], [[1, 1], [3, 1], [3, 3], [1, 3]]]\n",
        &["[object].polygons", "rings 0 and 1 touch or cross"],
    );
    // Edge 1 of ring 0 crosses edge 0 of ring 1 at (2, 1); edge 2 of ring 0
    // crosses edge 3 of ring 1 at (1, 2).
    let ok = [
        "edge 1 of ring 0 (vertices 1-2) meets edge 0 of ring 1 (vertices 0-1)".to_string(),
        "edge 2 of ring 0 (vertices 2-3) meets edge 3 of ring 1 (vertices 3-0)".to_string(),
    ];
    assert!(names_one_of(&err, &ok), "{err}");
}

#[test]
fn two_rings_touching_at_a_vertex() {
    // Two squares sharing the corner (2, 2): vertex 2 of ring 0, vertex 0 of ring 1.
    let err = assert_scenario_rejected(
        "touch",
        "[object]\npolygons = [[[0, 0], [2, 0], [2, 2], [0, 2]], [[2, 2], [3, 2], [3, 3], [2, 3]]]\n",
        &["[object].polygons", "rings 0 and 1 touch or cross"],
    );
    let mut ok = Vec::new();
    for (e1, n1) in [(1, 2), (2, 3)] {
        for (e2, n2) in [(3, 0), (0, 1)] {
            ok.push(format!("edge {e1} of ring 0 (vertices {e1}-{n1}) meets edge {e2} of ring 1 (vertices {e2}-{n2})"));
        }
    }
    assert!(names_one_of(&err, &ok), "{err}");

    // A hole whose corner (0, 0) is a corner of the outer ring.
    let err = assert_scenario_rejected(
        "touch-hole",
        "[object]\npolygons = [[[0, 0], [4, 0], [4, 4], [0, 4]], [[0, 0], [2, 1], [1, 2]]]\n",
        &["rings 0 and 1 touch or cross"],
    );
    let mut ok = Vec::new();
    for (e1, n1) in [(3, 0), (0, 1)] {
        for (e2, n2) in [(2, 0), (0, 1)] {
            ok.push(format!("edge {e1} of ring 0 (vertices {e1}-{n1}) meets edge {e2} of ring 1 (vertices {e2}-{n2})"));
        }
    }
    assert!(names_one_of(&err, &ok), "{err}");

    // A hole whose corner lies on an edge of the outer ring.
    let err = assert_scenario_rejected(
        "touch-edge",
        "[object]\npolygons = [[[0, 0], [4, 0], [4, 4], [0, 4]], [[0, 2], [2, 1], [2, 3]]]\n",
        &[
            "rings 0 and 1 touch or cross",
            "edge 3 of ring 0 (vertices 3-0)",
        ],
    );
    let ok = [
        "edge 0 of ring 1 (vertices 0-1)".to_string(),
        "edge 2 of ring 1 (vertices 2-0)".to_string(),
    ];
    assert!(names_one_of(&err, &ok), "{err}");
}

#[test]
fn spike() {
    // (2,0) -> (3,0) -> (2,0): a zero-width spike at vertex 2.
    assert_scenario_rejected(
        "spike",
        &polygon("[[0, 0], [2, 0], [3, 0], [2, 0], [2, 2], [0, 2]]"),
        &[
            "[object].polygon",
            "ring 0 doubles back",
            "vertex 2",
            "[3.0, 0.0]",
        ],
    );
    assert_scenario_rejected(
        "spike1",
        &second_ring("[[0, 0], [4, 0], [4, 2], [5, 2], [4, 2], [4, 4], [0, 4]]"),
        &[
            "[object].polygons",
            "ring 1 doubles back",
            "vertex 3",
            "[5.0, 2.0]",
        ],
    );
    // At the first vertex, across the wrap-around.
    assert_scenario_rejected(
        "spike0",
        &polygon("[[3, 0], [2, 0], [2, 2], [0, 2], [0, 0], [2, 0]]"),
        &["ring 0 doubles back", "vertex 0"],
    );
}

#[test]
fn negative_or_non_finite_radius() {
    let base = polygon("[[0, 0], [1, 0], [1, 1]]");
    for (tag, value, shown) in [
        ("neg", "-1", "-1"),
        ("neg-small", "-0.25", "-0.25"),
        ("nan", "nan", "NaN"),
        ("inf", "inf", "inf"),
    ] {
        let text = format!("{base}[fingers]\nradius = {value}\n");
        assert_scenario_rejected(
            &format!("radius-{tag}"),
            &text,
            &["[fingers].radius", shown, "at least 0"],
        );
    }
}

#[test]
fn unknown_keys() {
    let ring = "[[0, 0], [1, 0], [1, 1]]";
    let cases = [
        (
            "top",
            format!("name = \"t\"\nfoo = 1\n[object]\npolygon = {ring}\n"),
            "foo",
            2,
        ),
        (
            "object",
            format!("[object]\npolygon = {ring}\ncolour = \"red\"\n"),
            "colour",
            3,
        ),
        (
            "fingers",
            format!("[object]\npolygon = {ring}\n\n[fingers]\nradius = 0\nsize = 1\n"),
            "size",
            6,
        ),
        (
            "solver",
            format!("[object]\npolygon = {ring}\n[solver]\nbox_margin = 0.5\nmargin = 1\n"),
            "margin",
            5,
        ),
        // The validation tables are checked by `cage` too, in either build.
        (
            "trials",
            format!("[object]\npolygon = {ring}\n[trials]\nper_placment = 2\n"),
            "per_placment",
            4,
        ),
        (
            "physics",
            format!("[object]\npolygon = {ring}\n\n[physics]\ntimestep = 0.01\nstep = 1\n"),
            "step",
            6,
        ),
        (
            "expect",
            format!("[object]\npolygon = {ring}\n[expect]\nmax_invalid = 0.1\n"),
            "max_invalid",
            4,
        ),
    ];
    for (tag, text, key, line) in cases {
        let err = assert_scenario_rejected(
            &format!("unknown-{tag}"),
            &text,
            &[&format!("`{key}`"), &format!("line {line}")],
        );
        assert!(err.contains("unknown field"), "{err}");
    }
}

#[test]
fn wrong_types() {
    let ring = "[[0, 0], [1, 0], [1, 1]]";
    let text = format!("[object]\npolygon = {ring}\n[fingers]\nradius = \"big\"\n");
    assert_scenario_rejected(
        "radius-string",
        &text,
        &["line 4", "radius", "invalid type"],
    );

    let text = format!("[object]\npolygon = {ring}\n[solver]\nbox_margin = true\n");
    assert_scenario_rejected(
        "margin-bool",
        &text,
        &["line 4", "box_margin", "invalid type"],
    );

    assert_scenario_rejected(
        "coord-string",
        "name = \"x\"\n[object]\npolygon = [[0, 0], [1, 0], [\"a\", 1]]\n",
        &["line 3", "invalid type"],
    );
    assert_scenario_rejected(
        "one-coordinate",
        "[object]\npolygon = [[0, 0], [1], [1, 1]]\n",
        &["line 2", "invalid length 1"],
    );
    assert_scenario_rejected(
        "polygon-number",
        "[object]\npolygon = 5\n",
        &["line 2", "invalid type"],
    );
}

#[test]
fn point_with_three_coordinates() {
    assert_scenario_rejected(
        "three-coordinates",
        "[object]\npolygon = [[0, 0], [1, 0, 5], [1, 1]]\n",
        &["line 2"],
    );
    assert_scenario_rejected(
        "three-coordinates-rings",
        &format!("[object]\npolygons = [{FAR_RING}, [[0, 0], [1, 0], [1, 1, 1]]]\n"),
        &["line 2"],
    );
}

#[test]
fn neither_or_both_polygon_keys() {
    let err = assert_scenario_rejected(
        "neither",
        "name = \"empty\"\n[object]\n",
        &["[object]", "neither"],
    );
    assert!(
        err.contains("`polygon`") && err.contains("`polygons`"),
        "{err}"
    );
    let ring = "[[0, 0], [1, 0], [1, 1]]";
    let err = assert_scenario_rejected(
        "both",
        &format!("[object]\npolygon = {ring}\npolygons = [{ring}]\n"),
        &["[object]", "both"],
    );
    assert!(
        err.contains("`polygon`") && err.contains("`polygons`"),
        "{err}"
    );
    assert_scenario_rejected("no-object", "name = \"x\"\n", &["line 1", "`object`"]);
}

#[test]
fn box_margin_not_positive() {
    let base = polygon("[[0, 0], [1, 0], [1, 1]]");
    for (tag, value, shown) in [
        ("zero", "0", "0"),
        ("negative", "-0.5", "-0.5"),
        ("nan", "nan", "NaN"),
        ("inf", "inf", "inf"),
    ] {
        let text = format!("{base}[solver]\nbox_margin = {value}\n");
        assert_scenario_rejected(
            &format!("margin-{tag}"),
            &text,
            &["[solver].box_margin", shown, "greater than 0"],
        );
    }
    let text = format!("{base}[solver]\nchord_tolerance = 0.5\n");
    assert_scenario_rejected("tolerance", &text, &["[solver].chord_tolerance", "0.5"]);
}

/// The validation tables' placements are checked by `cage` too.
#[test]
fn trial_placements_are_checked_by_the_solver() {
    let ring = "[[0, 0], [1, 0], [1, 1]]";
    for (tag, explicit, needles) in [
        (
            "short",
            "[[1, 2, 3]]",
            ["[trials].explicit[0]", "expected 4 numbers, found 3"],
        ),
        (
            "far",
            "[[0, 0, 1, 0], [1e200, 0, 1, 0]]",
            [
                "[trials].explicit[1]",
                "1e200 is not finite or lies beyond ±1e100",
            ],
        ),
    ] {
        assert_scenario_rejected(
            &format!("explicit-{tag}"),
            &format!("[object]\npolygon = {ring}\n[trials]\nexplicit = {explicit}\n"),
            &needles,
        );
    }
}

#[test]
fn a_mesh_given_as_the_scenario_is_named() {
    let mesh = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/meshes/torus_textured.obj");
    let out = run(&["solve".as_ref(), mesh.as_os_str()]);
    assert_rejected(
        &out,
        &[
            "torus_textured.obj: a mesh, not a scenario",
            "mesh = \"torus_textured.obj\"",
        ],
    );
}

#[test]
fn missing_scenario_file() {
    let dir = TempDir::new("missing");
    let file = dir.path("does-not-exist.toml");
    let placements = dir.write("p.txt", "-1 0 1 0\n");
    for sub in ["solve", "query", "path"] {
        let os = std::ffi::OsStr::new;
        let mut args = vec![os(sub), file.as_os_str()];
        if sub == "query" {
            args.extend([os("--placements"), placements.as_os_str()]);
        }
        if sub == "path" {
            args.extend([os("--a"), os("-1,0"), os("--b"), os("1,0")]);
        }
        let out = run(&args);
        assert_rejected(&out, &["does-not-exist.toml", "cannot read"]);
    }
}

#[test]
fn unparsable_toml() {
    assert_scenario_rejected(
        "unclosed-table",
        "[object\npolygon = [[0, 0], [1, 0], [1, 1]]\n",
        &["line 1", "TOML parse error"],
    );
    assert_scenario_rejected(
        "unclosed-array",
        "name = \"x\"\n[object]\npolygon = [[0, 0], [1, 0], [1, 1]\n",
        &["line 3", "TOML parse error"],
    );
    assert_scenario_rejected(
        "duplicate-key",
        "[object]\npolygon = [[0, 0], [1, 0], [1, 1]]\npolygon = [[0, 0], [1, 0], [1, 1]]\n",
        &["line 3", "duplicate key"],
    );
    assert_scenario_rejected("empty-file", "", &["`object`"]);
}

// --- query and path -------------------------------------------------------

fn i_beam_file(dir: &TempDir) -> PathBuf {
    dir.write(
        "i-beam.toml",
        &format!("name = \"I-beam\"\n[object]\npolygon = {I_BEAM}\n"),
    )
}

fn query(scenario: &Path, placements: &Path) -> Output {
    run(&[
        "query".as_ref(),
        scenario.as_os_str(),
        "--placements".as_ref(),
        placements.as_os_str(),
    ])
}

#[test]
fn query_malformed_lines() {
    let dir = TempDir::new("query-malformed");
    let scenario = i_beam_file(&dir);
    let cases = [
        (
            "count.txt",
            "-1 0 1 0\n-1 0 1\n",
            2,
            "expected 4 numbers, found 3",
        ),
        (
            "many.txt",
            "# header\n\n-1 0 1 0 5\n",
            3,
            "expected 4 numbers, found 5",
        ),
        (
            "word.txt",
            "-1 0 1 0\n\n# ok\n-1, 0, x, 0\n",
            4,
            "`x` is not a number",
        ),
        (
            "trailing.txt",
            "-1 0 1 0 # fine\n-1 0 1 0z\n",
            2,
            "`0z` is not a number",
        ),
        (
            "nan.txt",
            "-1 0 1 0\nnan 0 1 0\n",
            2,
            "`nan` is not a finite number",
        ),
        (
            "inf.txt",
            "\n\n-1 0 inf 0\n",
            3,
            "`inf` is not a finite number",
        ),
        // Finite, but its square and the separation would overflow.
        (
            "huge.txt",
            "-1 0 1 0\n1.7e308 0 -1.7e308 0\n",
            2,
            "`1.7e308` lies beyond ±1e100",
        ),
    ];
    for (name, text, line, why) in cases {
        let file = dir.write(name, text);
        let out = query(&scenario, &file);
        assert_rejected(&out, &[&format!("{name}:{line}:"), why]);
        assert!(
            stdout(&out).is_empty(),
            "no answers before the whole file is read:\n{}",
            stdout(&out)
        );
    }
    let out = query(&scenario, &dir.path("absent.txt"));
    assert_rejected(&out, &["absent.txt", "cannot read"]);
}

#[test]
fn query_finger_inside_object() {
    let dir = TempDir::new("query-inside");
    let scenario = i_beam_file(&dir);
    // Line 2: finger b in the web; line 4: finger a in the top flange.
    let file = dir.write("p.txt", "-1 0 1 0\n-1 0 0 0\n-3 0 3 0\n0 1.25 3 0\n");
    let out = query(&scenario, &file);
    assert_eq!(out.status.code(), Some(0), "stderr:\n{}", stderr(&out));
    assert!(!stderr(&out).contains("panicked"));
    let lines: Vec<Value> = stdout(&out)
        .lines()
        .map(|l| serde_json::from_str(l).expect("JSON line"))
        .collect();
    assert_eq!(lines.len(), 4, "{}", stdout(&out));
    for k in [1, 3] {
        let e = lines[k]["error"]
            .as_str()
            .unwrap_or_else(|| panic!("line {} has no error: {}", k + 1, lines[k]));
        assert!(e.contains("inside the object"), "{e}");
        assert!(lines[k].get("caged").is_none(), "{}", lines[k]);
    }
    assert!(
        lines[1]["error"].as_str().unwrap().contains("finger b"),
        "{}",
        lines[1]
    );
    assert!(
        lines[3]["error"].as_str().unwrap().contains("finger a"),
        "{}",
        lines[3]
    );
    let six = 6.5f64.sqrt();
    assert_eq!(lines[0]["caged"], Value::Bool(true));
    assert!((lines[0]["critical_distance"].as_f64().unwrap() - six).abs() < 1e-9);
    assert!(lines[0].get("error").is_none());
    assert_eq!(lines[2]["caged"], Value::Bool(false));
    assert!((lines[2]["critical_distance"].as_f64().unwrap() - 6.0).abs() < 1e-9);
}

#[test]
fn query_non_finite_placement() {
    // Not a placement: bad input naming the line, and no answers at all.
    let dir = TempDir::new("query-nonfinite");
    let scenario = i_beam_file(&dir);
    let file = dir.write("p.txt", "-1 0 1 0\n-1 0 inf 0\nnan 0 1 0\n");
    let out = query(&scenario, &file);
    assert_rejected(&out, &["p.txt:2:", "`inf` is not a finite number"]);
    assert!(stdout(&out).is_empty(), "{}", stdout(&out));
}

#[test]
fn query_with_bad_scenario() {
    let dir = TempDir::new("query-bad-scenario");
    let scenario = dir.write("s.toml", &polygon("[[0, 0], [3, 3], [3, 0], [0, 2]]"));
    let file = dir.write("p.txt", "-1 0 1 0\n");
    let out = query(&scenario, &file);
    assert_rejected(&out, &["s.toml", "ring 0 intersects itself"]);
}

#[test]
fn path_malformed_point() {
    let dir = TempDir::new("path-malformed");
    let scenario = i_beam_file(&dir);
    for (a, b, flag, why) in [
        ("-1", "1,0", "--a", "expected 2 numbers, found 1"),
        ("x,0", "1,0", "--a", "`x` is not a number"),
        ("-1,0,2", "1,0", "--a", "expected 2 numbers, found 3"),
        ("", "1,0", "--a", "expected 2 numbers, found 0"),
        ("-1,0", "1;0,0", "--b", "`1;0` is not a number"),
        ("NaN,0", "1,0", "--a", "`NaN` is not a finite number"),
        ("-1,0", "1,-inf", "--b", "`-inf` is not a finite number"),
        ("-1,0", "1e300,0", "--b", "`1e300` lies beyond ±1e100"),
    ] {
        let out = path(&scenario, a, b, &[]);
        assert_rejected(&out, &[&format!("{flag} "), why]);
    }
    // A finger inside the object.
    let out = path(&scenario, "0,0", "1,0", &[]);
    assert_rejected(&out, &["finger a", "inside the object"]);
}

// --- accepted and cleaned -------------------------------------------------

/// The cage sets' critical distances and tightest separations, by `cage solve --json`.
fn cage_sets(tag: &str, text: &str) -> Vec<(f64, f64)> {
    let out = solve_text(tag, text);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "stderr:\n{err}");
    assert!(!err.contains("panicked"));
    let v: Value = serde_json::from_str(stdout(&out).trim()).expect("one JSON object");
    v["cage_sets"]
        .as_array()
        .expect("cage_sets")
        .iter()
        .map(|s| {
            let d = match &s["critical_distance"] {
                Value::String(t) if t == "inf" => f64::INFINITY,
                d => d.as_f64().expect("number"),
            };
            (d, s["tightest"]["separation"].as_f64().expect("separation"))
        })
        .collect()
}

fn solve_json(tag: &str, text: &str) -> Vec<(f64, f64)> {
    cage_sets(tag, &format!("{text}\n"))
}

#[track_caller]
fn assert_same_sets(got: &[(f64, f64)], want: &[(f64, f64)]) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(want) {
        let close = |x: f64, y: f64| x == y || (x - y).abs() < 1e-9;
        assert!(close(g.0, w.0) && close(g.1, w.1), "{got:?} vs {want:?}");
    }
}

#[test]
fn repeated_and_collinear_vertices_are_cleaned() {
    let clean = solve_json("clean", &polygon(I_BEAM));
    assert_eq!(clean.len(), 1);
    assert!((clean[0].0 - 6.5f64.sqrt()).abs() < 1e-9, "{clean:?}");

    // Repeated consecutive vertices, including a closing copy of the first.
    let repeated = "[[-2, -1.5], [-2, -1.5], [2, -1.5], [2, -1], [2, -1], [2, -1], [0.5, -1], [0.5, 1], [2, 1], [2, 1.5], [-2, 1.5], [-2, 1], [-0.5, 1], [-0.5, 1], [-0.5, -1], [-2, -1], [-2, -1.5]]";
    assert_same_sets(&solve_json("repeated", &polygon(repeated)), &clean);

    // Collinear vertices on the flanges and the web, one at the start.
    let collinear = "[[0, -1.5], [2, -1.5], [2, -1.25], [2, -1], [1, -1], [0.5, -1], [0.5, 0], [0.5, 0.5], [0.5, 1], [2, 1], [2, 1.5], [1, 1.5], [-2, 1.5], [-2, 1], [-0.5, 1], [-0.5, -1], [-2, -1], [-2, -1.5]]";
    assert_same_sets(&solve_json("collinear", &polygon(collinear)), &clean);

    // Both, in the other orientation.
    let both = "[[-2, -1], [-2, -1], [-0.5, -1], [-0.5, 0], [-0.5, 1], [-2, 1], [-2, 1.5], [0, 1.5], [0, 1.5], [2, 1.5], [2, 1], [0.5, 1], [0.5, -1], [2, -1], [2, -1.5], [-2, -1.5], [-2, -1.25]]";
    assert_same_sets(&solve_json("both", &polygon(both)), &clean);

    // As ring 1 of several rings, next to a far triangle.
    let with_far = solve_json("far-clean", &second_ring(I_BEAM));
    assert_same_sets(
        &solve_json("far-collinear", &second_ring(collinear)),
        &with_far,
    );
}

#[test]
fn cleaned_hole_keeps_its_infinite_cage() {
    let clean = solve_json(
        "hole-clean",
        "[object]\npolygons = [[[0, 0], [4, 0], [4, 4], [0, 4]], [[1, 1], [3, 1], [3, 3], [1, 3]]]",
    );
    assert!(clean.iter().any(|s| s.0.is_infinite()), "{clean:?}");
    let messy = solve_json(
        "hole-messy",
        "[object]\npolygons = [[[0, 0], [2, 0], [4, 0], [4, 4], [4, 4], [0, 4], [0, 0]], [[1, 1], [1, 2], [1, 3], [3, 3], [3, 1], [3, 1]]]",
    );
    assert_same_sets(&messy, &clean);
}
