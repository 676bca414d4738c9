//! The `cage` binary's output formats, on the I-beam of
//! `scenarios/i-beam.toml` (answers derived by hand) and on a square with a
//! square hole.
//!
//! The I-beam: flanges of width W = 4 and thickness t = 0.5, a web of
//! thickness w = 1, height 3. Fingers either side of the web are caged: to
//! free the object one finger must round a flange corner while the other
//! stays in the opposite pocket, and the widest point of that motion is a
//! finger at the web's corner (±w/2, ±1) against the flange tip
//! (∓W/2, ±(1 + t)): δ* = sqrt(((W + w)/2)² + t²) = sqrt(6.5). The tightest
//! squeeze is across the web, separation w = 1.

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::cage_cli::*;
use common::render::render;
use common::TempDir;

const HOLE: &str =
    "[object]\npolygons = [[[0, 0], [4, 0], [4, 4], [0, 4]], [[1, 1], [3, 1], [3, 3], [1, 3]]]\n";

fn six() -> f64 {
    6.5f64.sqrt()
}

fn i_beam() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join("i-beam.toml")
}

fn point(v: &Value) -> [f64; 2] {
    let a = v.as_array().unwrap_or_else(|| panic!("not an array: {v}"));
    assert_eq!(a.len(), 2, "{v}");
    [num(&a[0]), num(&a[1])]
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

// --- solve ----------------------------------------------------------------

#[test]
fn solve_json_i_beam() {
    let v = solve_json(&i_beam());
    for key in ["cells", "portals", "nodes", "cage_sets", "timings"] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    let cells = v["cells"].as_u64().expect("cells");
    assert!(cells >= 1);
    assert!(v["portals"].as_u64().is_some(), "{v}");
    let nodes = v["nodes"].as_u64().expect("nodes");
    assert_eq!(
        nodes,
        cells * (cells + 1) / 2,
        "nodes are the unordered cell pairs"
    );
    assert!(v["timings"].is_object(), "{v}");
    for t in v["timings"].as_object().unwrap().values() {
        assert!(num(t) >= 0.0);
    }

    let sets = v["cage_sets"].as_array().expect("cage_sets");
    assert_eq!(sets.len(), 1, "exactly one cage set: {v}");
    let set = &sets[0];
    for key in ["id", "critical_distance", "tightest", "nodes"] {
        assert!(set.get(key).is_some(), "cage set lacks {key}: {set}");
    }
    assert_eq!(set["id"].as_u64(), Some(0));
    assert_close(num(&set["critical_distance"]), six());

    let t = &set["tightest"];
    let (a, b) = (point(&t["a"]), point(&t["b"]));
    assert_close(num(&t["separation"]), 1.0);
    assert_close(dist(a, b), 1.0);
    // Across the web: one finger on each face, level with each other.
    assert_close(a[0].abs(), 0.5);
    assert_close(b[0].abs(), 0.5);
    assert!(a[0] * b[0] < 0.0, "{t}");
    assert_close(a[1], b[1]);
    assert!((-1.0 - 1e-9..=1.0 + 1e-9).contains(&a[1]), "{t}");

    let set_nodes = set["nodes"].as_array().expect("nodes");
    assert!(!set_nodes.is_empty());
    for n in set_nodes {
        let ij = n
            .as_array()
            .unwrap_or_else(|| panic!("node not [i, j]: {n}"));
        assert_eq!(ij.len(), 2, "{n}");
        let (i, j) = (ij[0].as_u64().expect("i"), ij[1].as_u64().expect("j"));
        assert!(i <= j && j < cells, "{n}");
    }
}

#[test]
fn solve_is_deterministic() {
    let strip = |mut v: Value| {
        v.as_object_mut().unwrap().remove("timings");
        v
    };
    assert_eq!(strip(solve_json(&i_beam())), strip(solve_json(&i_beam())));
}

#[test]
fn solve_summary_i_beam() {
    let text = run_ok(&["solve".as_ref(), i_beam().as_os_str()]);
    assert!(text.contains("cage sets: 1"), "{text}");
    assert!(
        text.contains(&format!("critical distance {:.6}", six())),
        "{text}"
    );
    assert!(text.contains("separation 1.000000"), "{text}");
}

#[test]
fn solve_json_hole() {
    let dir = TempDir::new("solve-hole");
    let v = solve_json(&dir.write("hole.toml", HOLE));
    let sets = v["cage_sets"].as_array().expect("cage_sets");
    assert!(!sets.is_empty());
    for s in sets {
        assert_eq!(s["critical_distance"], Value::String("inf".into()), "{s}");
    }
}

#[test]
fn svg_file() {
    let dir = TempDir::new("svg");
    let file = dir.path("pictures/i-beam.svg");
    let text = run_ok(&[
        "solve".as_ref(),
        i_beam().as_os_str(),
        "--svg".as_ref(),
        file.as_os_str(),
    ]);
    assert!(
        text.contains("cage sets: 1"),
        "the summary is still printed:\n{text}"
    );
    let svg = std::fs::read_to_string(&file).expect("SVG written");
    assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(200)]);
    assert!(svg.trim_end().ends_with("</svg>"));

    let file = dir.path("hole.svg");
    let hole = dir.write("hole.toml", HOLE);
    let v: Value = serde_json::from_str(
        run_ok(&[
            "solve".as_ref(),
            hole.as_os_str(),
            "--json".as_ref(),
            "--svg".as_ref(),
            file.as_os_str(),
        ])
        .trim(),
    )
    .expect("JSON with --svg");
    assert!(v["cage_sets"].is_array());
    assert!(std::fs::read_to_string(&file)
        .expect("SVG written")
        .starts_with("<svg"));
}

/// The I-beam of `scenarios/i-beam.toml` scaled by `k`, as a scenario.
fn scaled_i_beam(k: f64) -> String {
    let pts: Vec<String> = common::i_beam(4.0 * k, 1.0 * k, 0.5 * k, 3.0 * k)[0]
        .iter()
        .map(|p| format!("[{:e}, {:e}]", p[0], p[1]))
        .collect();
    format!("[object]\npolygon = [{}]\n", pts.join(", "))
}

/// The summary and the picture of a micrometre-sized I-beam (and of one
/// 1e-30 across, the smallest size accepted) read as the metre-sized one's: the same figures to six significant digits (δ* =
/// √6.5 · 1e-6 printed as 0.000002549510, not 0.000003) and the same
/// picture, pixel for pixel within a few.
#[test]
fn figures_and_pictures_scale_with_the_object() {
    let dir = TempDir::new("svg-scale");
    let mut pictures = Vec::new();
    for (k, name) in [(1.0, "unit"), (1e-6, "micro"), (1e-30, "tiny")] {
        let scenario = dir.write(&format!("{name}.toml"), &scaled_i_beam(k));
        let file = dir.path(&format!("{name}.svg"));
        let text = run_ok(&[
            "solve".as_ref(),
            scenario.as_os_str(),
            "--svg".as_ref(),
            file.as_os_str(),
        ]);
        let line = text
            .lines()
            .find(|l| l.contains("#0 "))
            .unwrap_or_else(|| panic!("a cage set line:\n{text}"));
        let field = |key: &str| -> f64 {
            let rest =
                &line[line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len()..];
            rest.split_whitespace().next().unwrap().parse().unwrap()
        };
        let (d, sep) = (field("critical distance "), field("separation "));
        assert!(
            (d / (six() * k) - 1.0).abs() < 1e-6,
            "δ* {d} at scale {k}: {line}"
        );
        assert!(
            (sep / k - 1.0).abs() < 1e-6,
            "separation {sep} at scale {k}: {line}"
        );
        pictures.push(std::fs::read_to_string(&file).expect("SVG written"));
    }
    // The object's fill, the cells' outlines and the cage set's grasp.
    let colours = [[0x55, 0x55, 0x55], [0xbb, 0xbb, 0xbb], [0xd6, 0x27, 0x28]];
    let (unit, size) = render(&pictures[0], &colours);
    for picture in &pictures[1..] {
        let (scaled, scaled_size) = render(picture, &colours);
        assert_eq!(size, scaled_size);
        for (c, (a, b)) in colours.iter().zip(unit.iter().zip(&scaled)) {
            assert!(*a > 100, "colour {c:?} drawn: {unit:?}");
            assert!(
                a.abs_diff(*b) <= a / 50,
                "colour {c:?}: {unit:?} against {scaled:?}"
            );
        }
    }
}

/// Two U's far apart as one object (the two of tests/depth.rs): A (outer
/// half-width 2, cavity half-width 1, bottom 1) has δ* = √2 and depth
/// √2 − 1 ≈ 0.414; B (1.8, 1, 0.1) has δ* = √0.65 ≈ 0.806 and depth
/// √0.65 − 0.1 ≈ 0.706. A is stronger (#0), B deeper (#1). Size 13.8.
const TWO_US: &str = "[object]\npolygons = [[[-2, 0], [2, 0], [2, 3], [1, 3], [1, 1], [-1, 1], [-1, 3], [-2, 3]], [[8.2, 0], [11.8, 0], [11.8, 3], [11, 3], [11, 0.1], [9, 0.1], [9, 3], [8.2, 3]]]\n";

/// The ids of the cage-set lines of a summary, in order.
fn summary_ids(text: &str) -> Vec<u64> {
    text.lines()
        .filter_map(|l| l.trim_start().strip_prefix('#'))
        .map(|l| {
            l.split_whitespace()
                .next()
                .and_then(|n| n.parse().ok())
                .unwrap_or_else(|| panic!("a set id: {l}"))
        })
        .collect()
}

#[test]
fn solve_sort_by_depth() {
    let dir = TempDir::new("sort");
    let two = dir.write("two.toml", TWO_US);
    let text = run_ok(&["solve".as_ref(), two.as_os_str()]);
    assert_eq!(summary_ids(&text), [0, 1], "{text}");
    for (k, depth) in [(0, 2f64.sqrt() - 1.0), (1, 0.65f64.sqrt() - 0.1)] {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("#{k} ")))
            .expect("set line");
        assert!(line.contains(&format!("depth {depth:.6}")), "{line}");
    }
    let text = run_ok(&[
        "solve".as_ref(),
        two.as_os_str(),
        "--sort".as_ref(),
        "depth".as_ref(),
    ]);
    assert_eq!(summary_ids(&text), [1, 0], "{text}");
    let v: Value = serde_json::from_str(
        run_ok(&[
            "solve".as_ref(),
            two.as_os_str(),
            "--sort".as_ref(),
            "depth".as_ref(),
            "--json".as_ref(),
        ])
        .trim(),
    )
    .expect("JSON");
    assert_eq!(v["order"], "depth");
    let ids: Vec<u64> = v["cage_sets"]
        .as_array()
        .expect("cage sets")
        .iter()
        .map(|c| c["id"].as_u64().expect("id"))
        .collect();
    assert_eq!(ids, [1, 0]);
}

fn os(v: &[std::ffi::OsString]) -> Vec<&std::ffi::OsStr> {
    v.iter().map(|a| a.as_os_str()).collect()
}

/// `--min-depth` between the two depths (relative to the size 13.8) hides
/// A in the summary and the SVG; the JSON keeps both and marks A.
#[test]
fn solve_min_depth_hides_shallow_sets() {
    let dir = TempDir::new("min-depth");
    let two = dir.write("two.toml", TWO_US);
    let (deep_a, deep_b) = (2f64.sqrt() - 1.0, 0.65f64.sqrt() - 0.1);
    let f = format!("{}", (deep_a + deep_b) / 2.0 / 13.8);
    let svg = dir.path("two.svg");
    let args = |extra: &[&str]| {
        let mut v: Vec<std::ffi::OsString> = vec!["solve".into(), two.clone().into()];
        v.extend(["--min-depth", f.as_str()].iter().map(Into::into));
        v.extend(extra.iter().map(Into::into));
        v
    };
    let mut summary_args = args(&["--svg"]);
    summary_args.push(svg.clone().into());
    let text = run_ok(&os(&summary_args));
    assert_eq!(summary_ids(&text), [1], "{text}");
    assert!(text.contains("cage sets: 2 (1 shallower than"), "{text}");
    let picture = std::fs::read_to_string(&svg).expect("SVG written");
    assert!(picture.contains("#1 δ*=0.8062 depth=0.7062"), "{picture}");
    assert!(!picture.contains("#0 δ*"), "{picture}");
    let v: Value = serde_json::from_str(run_ok(&os(&args(&["--json"]))).trim()).expect("JSON");
    let flags: Vec<(u64, bool)> = v["cage_sets"]
        .as_array()
        .expect("cage sets")
        .iter()
        .map(|c| (c["id"].as_u64().expect("id"), c["below_min_depth"] == true))
        .collect();
    assert_eq!(flags, [(0, true), (1, false)]);
    let relative = v["min_depth"]["relative"].as_f64().expect("relative");
    assert!((relative - f.parse::<f64>().expect("f")).abs() < 1e-15);
    // Without the option every set shows.
    let text = run_ok(&["solve".as_ref(), two.as_os_str()]);
    assert_eq!(summary_ids(&text), [0, 1]);
}

/// The same for stretching sets: the one stretching set of the
/// two-components scenario (σ* = √3.4, widest grasp √8.2, derived in
/// tests/stretch_cli.rs: depth √8.2 − √3.4) leaves the summary and the SVG
/// when `--min-depth` is above its depth, and the JSON keeps it, marked.
#[test]
fn solve_min_depth_hides_shallow_stretching_sets() {
    let dir = TempDir::new("min-depth-stretch");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/two-components.toml");
    let solve_json = |extra: &[&str]| -> Value {
        let mut v: Vec<&std::ffi::OsStr> = vec!["solve".as_ref(), scenario.as_os_str()];
        v.extend(extra.iter().map(|a| std::ffi::OsStr::new(*a)));
        v.push("--json".as_ref());
        serde_json::from_str(run_ok(&v).trim()).expect("JSON")
    };
    let v = solve_json(&["--min-depth", "1"]);
    let size = v["min_depth"]["absolute"].as_f64().expect("size");
    let set = &v["stretching_sets"][0];
    let depth = set["depth"].as_f64().expect("depth");
    assert!(
        (depth - (8.2f64.sqrt() - 3.4f64.sqrt())).abs() < 1e-9,
        "{set}"
    );
    for (factor, hidden) in [(0.5, false), (1.5, true)] {
        let f = format!("{}", factor * depth / size);
        let svg = dir.path(&format!("two-{factor}.svg"));
        let text = run_ok(&[
            "solve".as_ref(),
            scenario.as_os_str(),
            "--min-depth".as_ref(),
            f.as_ref(),
            "--svg".as_ref(),
            svg.as_os_str(),
        ]);
        let listed = text.lines().any(|l| l.trim_start().starts_with("s0 "));
        assert_eq!(listed, !hidden, "{text}");
        let count = format!("{} shallower hidden", usize::from(hidden));
        assert!(text.contains(&count), "{text}");
        let picture = std::fs::read_to_string(&svg).expect("SVG written");
        assert_eq!(picture.contains("s0 σ*="), !hidden, "{picture}");
        let v = solve_json(&["--min-depth", &f]);
        assert_eq!(v["stretching_sets"][0]["below_min_depth"], hidden);
    }
}

#[test]
fn bad_min_depth_is_rejected() {
    for bad in ["-0.1", "nan", "NaN", "inf", "-inf", "abc", "", "1e400"] {
        let out = run(&[
            "solve".as_ref(),
            i_beam().as_os_str(),
            "--min-depth".as_ref(),
            bad.as_ref(),
        ]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{bad}: {err}");
        assert!(err.contains("--min-depth"), "{bad}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(out.stdout.is_empty(), "{bad}");
    }
    let out = run(&[
        "solve".as_ref(),
        i_beam().as_os_str(),
        "--sort".as_ref(),
        "size".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--sort"), "{}", stderr(&out));
}

/// A polygon whose solve would need more memory than `--memory-limit-gb`
/// allows is refused before its edge weights, with the estimate and the
/// decomposition's size; every subcommand that solves takes the flag.
#[test]
fn over_the_memory_limit_a_polygon_is_refused() {
    let cells = solve_json(&i_beam())["cells"].as_u64().expect("cells");
    let beam = i_beam();
    let tiny = ["--memory-limit-gb".as_ref(), "0.001".as_ref()];
    let solve = [&["solve".as_ref(), beam.as_os_str()][..], &tiny].concat();
    assert_rejected(
        &run(&solve),
        &[
            "i-beam.toml",
            &format!("{cells} cells"),
            "memory_limit_gb = 0.001",
        ],
    );
    let path = [
        &[
            "path".as_ref(),
            beam.as_os_str(),
            "--a".as_ref(),
            "-1,0".as_ref(),
            "--b".as_ref(),
            "1,0".as_ref(),
        ][..],
        &tiny,
    ]
    .concat();
    assert_rejected(&run(&path), &["memory_limit_gb = 0.001"]);
}

/// Progress is drawn only on a terminal: with stderr piped, a solve writes
/// nothing there.
#[test]
fn no_progress_when_piped() {
    let beam = i_beam();
    for extra in [None, Some("--json")] {
        let mut args = vec![std::ffi::OsStr::new("solve"), beam.as_os_str()];
        if let Some(e) = extra {
            args.push(e.as_ref());
        }
        let out = run(&args);
        assert_ok(&out);
        assert!(out.stderr.is_empty(), "stderr: {}", stderr(&out));
    }
}

// --- query ----------------------------------------------------------------

#[track_caller]
fn assert_answer_keys(v: &Value) {
    assert_eq!(
        keys(v),
        [
            "cage_set",
            "caged",
            "critical_distance",
            "fixed_caged",
            "separation",
            "stretch_caged",
            "stretch_critical_distance",
            "stretching_set"
        ],
        "{v}"
    );
}

#[test]
fn query_i_beam() {
    let answers = query(&i_beam(), "-1 0 1 0\n-3 0 3 0\n");
    assert_eq!(answers.len(), 2);
    for a in &answers {
        assert_answer_keys(a);
    }

    let caged = &answers[0];
    assert_close(num(&caged["separation"]), 2.0);
    assert_close(num(&caged["critical_distance"]), six());
    assert_eq!(caged["caged"], Value::Bool(true));
    assert_eq!(caged["cage_set"].as_u64(), Some(0));

    let free = &answers[1];
    assert_close(num(&free["separation"]), 6.0);
    assert_close(num(&free["critical_distance"]), 6.0);
    assert_eq!(free["caged"], Value::Bool(false));
    assert_eq!(free["cage_set"], Value::Null);
}

#[test]
fn query_order_comments_and_separators() {
    let text = "# placements: ax ay bx by\n\
                \n\
                -1 0 1 0\n\
                   # an indented comment\n\
                -3,0,3,0\n\
                \t\n\
                -1.2, 0.5   1,-0.5   # trailing comment\n\
                1 0 -1 0\n\
                -100 0 100 0\n\
                -1,\t0 ,1 , 0\n";
    let answers = query(&i_beam(), text);
    assert_eq!(answers.len(), 6, "{answers:?}");
    for a in &answers {
        assert_answer_keys(a);
    }
    let seps = [2.0, 6.0, 5.84f64.sqrt(), 2.0, 200.0, 2.0];
    let caged = [true, false, true, true, false, true];
    for (k, a) in answers.iter().enumerate() {
        assert_close(num(&a["separation"]), seps[k]);
        assert_eq!(a["caged"], Value::Bool(caged[k]), "answer {k}: {a}");
        if caged[k] {
            assert_close(num(&a["critical_distance"]), six());
            assert_eq!(a["cage_set"].as_u64(), Some(0), "answer {k}: {a}");
        } else {
            assert_close(num(&a["critical_distance"]), seps[k]);
            assert_eq!(a["cage_set"], Value::Null);
        }
    }
}

#[test]
fn query_empty_file() {
    assert!(query(&i_beam(), "# nothing\n\n").is_empty());
}

#[test]
fn query_agrees_with_tightest() {
    let v = solve_json(&i_beam());
    let t = &v["cage_sets"][0]["tightest"];
    let (a, b) = (point(&t["a"]), point(&t["b"]));
    // Just off the tightest squeeze, into the pockets.
    let dx = 0.01f64.copysign(a[0]);
    let line = format!("{} {} {} {}\n", a[0] + dx, a[1], b[0] - dx, b[1]);
    let answers = query(&i_beam(), &line);
    assert_eq!(
        answers[0]["caged"],
        Value::Bool(true),
        "{line}: {}",
        answers[0]
    );
    assert_close(
        num(&answers[0]["critical_distance"]),
        num(&v["cage_sets"][0]["critical_distance"]),
    );
}

#[test]
fn query_hole() {
    let dir = TempDir::new("query-hole");
    let hole = dir.write("hole.toml", HOLE);
    // a in the hole, b outside; then both outside, far apart.
    let answers = query(&hole, "2 2 5 5\n5 5 2 2\n-1 -1 5 5\n");
    assert_eq!(answers.len(), 3);
    for a in &answers[..2] {
        assert_answer_keys(a);
        assert_eq!(a["critical_distance"], Value::String("inf".into()), "{a}");
        assert_eq!(a["caged"], Value::Bool(true), "{a}");
        assert!(a["cage_set"].as_u64().is_some(), "{a}");
        assert_close(num(&a["separation"]), 18f64.sqrt());
    }
    assert_eq!(answers[2]["caged"], Value::Bool(false));
    assert_close(num(&answers[2]["critical_distance"]), 72f64.sqrt());
}

// --- path -----------------------------------------------------------------

#[track_caller]
fn check_path(p: &Value, a: [f64; 2], b: [f64; 2], critical: f64) {
    assert!(keys(p).contains(&"waypoints".to_string()), "{p}");
    let w = p["waypoints"].as_array().expect("waypoints");
    assert!(w.len() >= 2, "{p}");
    assert_eq!(point(&w[0]["a"]), a, "first waypoint is the query");
    assert_eq!(point(&w[0]["b"]), b, "first waypoint is the query");
    let last = w.last().unwrap();
    assert_eq!(
        point(&last["a"]),
        point(&last["b"]),
        "last waypoint has a == b: {last}"
    );
    let mut widest = 0.0f64;
    for x in w {
        let s = dist(point(&x["a"]), point(&x["b"]));
        assert_close(num(&x["separation"]), s);
        widest = widest.max(s);
    }
    assert_close(num(&p["max_separation"]), critical);
    assert_close(widest, critical);
}

/// Asserts that the straight moves between consecutive waypoints keep both
/// fingers out of the object, by querying points along each move.
fn check_path_is_free(scenario: &Path, p: &Value) {
    let w: Vec<([f64; 2], [f64; 2])> = p["waypoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| (point(&x["a"]), point(&x["b"])))
        .collect();
    let mut lines = String::new();
    for pair in w.windows(2) {
        let ((a0, b0), (a1, b1)) = (pair[0], pair[1]);
        for k in 0..=16 {
            let t = k as f64 / 16.0;
            let at = |p: [f64; 2], q: [f64; 2], i: usize| p[i] + t * (q[i] - p[i]);
            lines += &format!(
                "{} {} {} {}\n",
                at(a0, a1, 0),
                at(a0, a1, 1),
                at(b0, b1, 0),
                at(b0, b1, 1)
            );
        }
    }
    for (k, answer) in query(scenario, &lines).iter().enumerate() {
        assert!(
            answer.get("error").is_none(),
            "move {} of {p}: {answer}",
            k / 17
        );
    }
}

#[test]
fn path_json_i_beam() {
    let p = path_json(&i_beam(), "-1,0", "1,0");
    check_path(&p, [-1.0, 0.0], [1.0, 0.0], six());
    check_path_is_free(&i_beam(), &p);
    let q = &query(&i_beam(), "-1 0 1 0\n")[0];
    assert_close(num(&p["max_separation"]), num(&q["critical_distance"]));
}

#[test]
fn path_json_uncaged() {
    let p = path_json(&i_beam(), "-3,0", "3,0");
    check_path(&p, [-3.0, 0.0], [3.0, 0.0], 6.0);
    check_path_is_free(&i_beam(), &p);
}

#[test]
fn path_json_swapped_and_off_centre() {
    let q = &query(&i_beam(), "1 -0.5 -1.2 0.5\n")[0];
    assert_eq!(q["caged"], Value::Bool(true));
    let p = path_json(&i_beam(), "1,-0.5", "-1.2,0.5");
    check_path(&p, [1.0, -0.5], [-1.2, 0.5], num(&q["critical_distance"]));
    check_path_is_free(&i_beam(), &p);
    assert_close(num(&p["max_separation"]), six());
}

#[test]
fn path_text_i_beam() {
    let text = run_ok(&[
        "path".as_ref(),
        i_beam().as_os_str(),
        "--a".as_ref(),
        "-1,0".as_ref(),
        "--b".as_ref(),
        "1,0".as_ref(),
    ]);
    let first = text.lines().next().unwrap_or("");
    assert!(first.starts_with("escape path:"), "{text}");
    assert!(
        first.contains(&format!("largest separation {:.6}", six())),
        "{text}"
    );
    assert!(
        text.contains("a=(-1.000000, 0.000000)  b=(1.000000, 0.000000)"),
        "{text}"
    );
}

/// A finger in the hole can never leave: an answer (exit 0), not bad input,
/// with no path; JSON says so with `escape_path` null and the fingers shut in.
#[test]
fn path_shut_in_has_no_escape() {
    let dir = TempDir::new("path-hole");
    let hole = dir.write("hole.toml", HOLE);
    // Two holes, for fingers shut in different ones.
    let two = dir.write(
        "two-holes.toml",
        "[object]\npolygons = [[[0, 0], [7, 0], [7, 4], [0, 4]], [[1, 1], [3, 1], [3, 3], [1, 3]], [[4, 1], [6, 1], [6, 3], [4, 3]]]\n",
    );
    for (scenario, a, b, shut) in [
        (&hole, "2,2", "5,5", vec!["a"]),
        (&hole, "5,5", "2,2", vec!["b"]),
        (&hole, "1.5,2", "2.5,2", vec!["a", "b"]),
        (&two, "2,2", "5,2", vec!["a", "b"]),
    ] {
        let out = path(scenario, a, b, &["--json"]);
        let text = assert_ok(&out);
        assert!(out.stderr.is_empty(), "{}", stderr(&out));
        let v: Value = serde_json::from_str(text.trim()).expect("one JSON object");
        assert!(v["escape_path"].is_null(), "{v}");
        assert_eq!(v["critical_distance"], "inf", "{v}");
        assert_eq!(v["shut_in"], serde_json::json!(shut), "{v}");
        let reason = v["reason"].as_str().expect("reason");
        assert!(
            reason.contains("no escape") && reason.contains("infinite"),
            "{reason}"
        );
        let text = assert_ok(&path(scenario, a, b, &[]));
        assert!(text.starts_with("no escape path: "), "{text}");
        let who = if shut.len() == 2 {
            "both fingers are shut".to_string()
        } else {
            format!("finger {} is shut", shut[0])
        };
        assert!(
            text.contains(&who) && text.contains("critical distance is infinite"),
            "{text}"
        );
        assert!(!text.contains("waypoints"), "{text}");
    }
}

/// `cage query … | head -1`: the reader closes the pipe after one line; the
/// command ends quietly with exit code 0 instead of reporting an error.
#[test]
fn query_into_a_closed_pipe_ends_quietly() {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    let dir = TempDir::new("query-pipe");
    // Far more output than a pipe buffers, so the writer meets the closed end.
    let lines: String = (0..20_000)
        .map(|k| format!("-1 {} 1 0\n", k as f64 * 1e-5))
        .collect();
    let file = dir.write("placements.txt", &lines);
    let mut child = Command::new(CAGE)
        .args([
            "query".as_ref(),
            i_beam().as_os_str(),
            "--placements".as_ref(),
        ])
        .arg(&file)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run cage");
    let mut first = String::new();
    let stdout = child.stdout.take().expect("piped stdout");
    BufReader::new(stdout)
        .read_line(&mut first)
        .expect("one line");
    // The reader is dropped here: the pipe is closed.
    let out = child.wait_with_output().expect("cage ends");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(first.contains("critical_distance"), "{first}");
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.is_empty(), "stderr: {err}");
}
