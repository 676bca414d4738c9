//! The `cage` binary's stretching outputs: `stretching_sets` in
//! `solve --json`, the stretching fields of `query`, `path --stretch`, and
//! the widest grasps in the SVG; `path --fixed`.
//!
//! `scenarios/two-components.toml`: two U's facing each other, the lower
//! with cavity K1 = [-0.5, 0.5] × [0.3, 1.5] open at y = 1.5, the upper
//! with K2 = [-0.3, 0.7] × [1.7, 2.9] open at y = 1.7. Fingers one in each
//! cavity pulling apart: the first to leave crosses its mouth while the
//! other is still in its cavity, so σ* ≤ the widest such pair, and that is
//! reached (the other finger waits at the far corner; the leaving one goes
//! out sideways through the gap, away from it). Lower mouth (x, 1.5),
//! x ∈ [-0.5, 0.5], against K2: widest (-0.5, 1.5)–(0.7, 2.9),
//! √(1.2² + 1.4²) = √3.4; the upper mouth against K1 gives
//! (0.7, 1.7)–(-0.5, 0.3), the same. The widest grasp is the far corners
//! (-0.5, 0.3)–(0.7, 2.9): √(1.2² + 2.6²) = √8.2.

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::cage_cli::*;
use common::TempDir;

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

#[test]
fn solve_json_lists_stretching_sets() {
    let v = solve_json(&scenario("two-components.toml"));
    let sets = v["stretching_sets"].as_array().expect("stretching_sets");
    assert_eq!(sets.len(), 1, "{v}");
    let set = &sets[0];
    assert_eq!(
        keys(set),
        [
            "below_min_depth",
            "critical_distance",
            "depth",
            "id",
            "nodes",
            "widest"
        ],
        "{set}"
    );
    assert_close(num(&set["critical_distance"]), 3.4f64.sqrt());
    assert_close(num(&set["widest"]["separation"]), 8.2f64.sqrt());
    assert_close(num(&set["depth"]), 8.2f64.sqrt() - 3.4f64.sqrt());
    assert_eq!(set["below_min_depth"], false);
    let nodes = set["nodes"].as_array().expect("nodes");
    assert!(!nodes.is_empty());
    for n in nodes {
        let pair: Vec<u64> = n
            .as_array()
            .expect("a pair")
            .iter()
            .map(|c| c.as_u64().expect("a cell"))
            .collect();
        assert!(pair.len() == 2 && pair[0] <= pair[1], "{n}");
    }
    assert!(num(&v["refined_nodes"]) >= num(&v["nodes"]));
    assert!(v["timings"]["stretch_ms"].is_number());
    // A sealed hole: σ* is written "-inf".
    let v = solve_json(&scenario("square-hole.toml"));
    let sets = v["stretching_sets"].as_array().expect("stretching_sets");
    assert!(sets.iter().any(|s| s["critical_distance"] == "-inf"), "{v}");
}

#[test]
fn query_reports_stretching_and_fixed_cages() {
    let lines = query(
        &scenario("two-components.toml"),
        "-0.45 0.35 0.65 2.85\n0 0.4 0.1 2.0\n-3 0 3 0\n0 0.1 0 0.1\n",
    );
    assert_eq!(lines.len(), 4);
    for l in &lines[..3] {
        let caged = l["caged"].as_bool().expect("caged");
        let stretch = l["stretch_caged"].as_bool().expect("stretch_caged");
        assert_eq!(l["fixed_caged"].as_bool(), Some(caged || stretch), "{l}");
    }
    // Far corners of the two cavities: stretch-caged at √3.4.
    let wide = &lines[0];
    assert_eq!(wide["stretch_caged"], true, "{wide}");
    assert_close(num(&wide["stretch_critical_distance"]), 3.4f64.sqrt());
    assert!(wide["stretching_set"].is_u64(), "{wide}");
    // Narrower than √3.4: free by stretching, σ*(x) = [x].
    let narrow = &lines[1];
    assert_eq!(narrow["stretch_caged"], false, "{narrow}");
    assert_close(
        num(&narrow["stretch_critical_distance"]),
        num(&narrow["separation"]),
    );
    // Both outside (beyond the box): free.
    assert_eq!(lines[2]["stretch_caged"], false);
    assert_eq!(lines[2]["fixed_caged"], false);
    assert!(lines[3]["error"].is_string(), "{}", lines[3]);
}

fn stretch_path(scenario: &Path, a: &str, b: &str, json: bool) -> std::process::Output {
    let extra: &[&str] = if json {
        &["--stretch", "--json"]
    } else {
        &["--stretch"]
    };
    path(scenario, a, b, extra)
}

#[test]
fn path_stretch_never_narrows_below_sigma() {
    let file = scenario("two-components.toml");
    let out = stretch_path(&file, "-0.45,0.35", "0.65,2.85", true);
    let v: Value = serde_json::from_str(assert_ok(&out).trim()).expect("JSON");
    let sigma = num(&v["stretch_critical_distance"]);
    assert_close(sigma, 3.4f64.sqrt());
    let points = v["waypoints"].as_array().expect("waypoints");
    assert!(points.len() >= 2);
    assert_close(num(&points[0]["a"][0]), -0.45);
    for p in points {
        assert!(num(&p["separation"]) >= sigma - 1e-9, "{p}");
    }
    assert!(num(&v["min_separation"]) >= sigma - 1e-9);
    let text = assert_ok(&stretch_path(&file, "-0.45,0.35", "0.65,2.85", false));
    assert!(text.starts_with("stretching escape path:"), "{text}");
    // A finger shut in the hole: no escape, an answer (exit 0) naming it.
    let hole = scenario("square-hole.toml");
    let text = assert_ok(&stretch_path(&hole, "0,0", "3,0", false));
    assert!(
        text.contains("finger a is shut in") && text.contains("-inf"),
        "{text}"
    );
    let out = stretch_path(&hole, "3,0", "0,0", true);
    let v: Value = serde_json::from_str(assert_ok(&out).trim()).expect("JSON");
    assert_eq!(v["stretch_critical_distance"], "-inf", "{v}");
    assert_eq!(v["shut_in"], serde_json::json!(["b"]), "{v}");
    assert!(v["waypoints"].is_null(), "{v}");
}

#[test]
fn svg_draws_widest_grasps() {
    let dir = TempDir::new("stretch-svg");
    let file = dir.path("two.svg");
    let text = run_ok(&[
        "solve".as_ref(),
        scenario("two-components.toml").as_os_str(),
        "--svg".as_ref(),
        file.as_os_str(),
    ]);
    assert!(text.contains("stretching sets: 1"), "{text}");
    let svg = std::fs::read_to_string(&file).expect("svg written");
    assert_eq!(svg.matches(r#"class="stretching-set""#).count(), 1);
    assert!(svg.contains("σ*=1.8439"), "{svg}");
}

fn fixed_path(scenario: &Path, a: &str, b: &str, extra: &[&str]) -> std::process::Output {
    let flags: Vec<&str> = std::iter::once("--fixed")
        .chain(extra.iter().copied())
        .collect();
    path(scenario, a, b, &flags)
}

#[test]
fn path_fixed_keeps_the_separation_out_of_both_cavities() {
    // Both fingers in the lower cavity K1, 0.4 apart: neither cage (they
    // may close, and one may leave through the mouth while the other
    // stays). Held 0.4 apart they rise out of K1 and slide out sideways
    // through the 0.2 gap between the U's, lying level.
    let file = scenario("two-components.toml");
    let out = fixed_path(&file, "-0.2,0.5", "0.2,0.5", &["--json"]);
    let v: Value = serde_json::from_str(assert_ok(&out).trim()).expect("JSON");
    assert_eq!(v["fixed_caged"], false, "{v}");
    assert_close(num(&v["separation"]), 0.4);
    let points = v["waypoints"].as_array().expect("waypoints");
    assert_close(num(&points[0]["a"][0]), -0.2);
    for p in points {
        assert!((num(&p["separation"]) - 0.4).abs() <= 1e-9, "{p}");
    }
    // The object's bounds are [-1, 1.2] × [0, 3.2]: the path ends with
    // both fingers beyond them.
    let last = points.last().expect("a waypoint");
    for f in ["a", "b"] {
        let (x, y) = (num(&last[f][0]), num(&last[f][1]));
        assert!(
            !((-1.0..=1.2).contains(&x) && (0.0..=3.2).contains(&y)),
            "{last}"
        );
    }
    let text = assert_ok(&fixed_path(&file, "-0.2,0.5", "0.2,0.5", &[]));
    assert!(text.starts_with("fixed-separation escape path:"), "{text}");
}

#[test]
fn path_fixed_names_the_cage_that_holds() {
    let file = scenario("two-components.toml");
    // Pinching the upper U's top wall (thickness 0.3) 0.4 apart, below its
    // δ*: a squeezing cage, so caged when fixed. An answer: exit 0.
    let out = fixed_path(&file, "0.6,2.85", "0.6,3.25", &[]);
    let text = assert_ok(&out);
    assert!(text.contains("a squeezing cage"), "{text}");
    // The far corners of the two cavities, wider than σ* = √3.4.
    let out = fixed_path(&file, "-0.45,0.35", "0.65,2.85", &["--json"]);
    let v: Value = serde_json::from_str(assert_ok(&out).trim()).expect("JSON");
    assert_eq!(v["fixed_caged"], true, "{v}");
    assert_eq!(v["stretch_caged"], true, "{v}");
    assert_eq!(v["squeeze_caged"], false, "{v}");
    assert!(v["escape_path"].is_null());
    assert_close(num(&v["stretch_critical_distance"]), 3.4f64.sqrt());
    // The placement's critical distances, as a query gives them: δ*(x) is
    // at least the separation, σ*(x) at most it.
    let separation = num(&v["separation"]);
    assert_close(separation, (1.1f64 * 1.1 + 2.5 * 2.5).sqrt());
    assert!(num(&v["critical_distance"]) >= separation, "{v}");
    let out = fixed_path(&file, "0.6,2.85", "0.6,3.25", &["--json"]);
    let v: Value = serde_json::from_str(assert_ok(&out).trim()).expect("JSON");
    assert_eq!(v["squeeze_caged"], true, "{v}");
    assert_close(num(&v["stretch_critical_distance"]), 0.4);
    // A search that gives up is not bad input: exit 1, saying so.
    let out = fixed_path(&file, "-0.2,0.5", "0.2,0.5", &["--samples", "1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("no fixed-separation escape path found in 1 samples"));
    // --samples belongs to --fixed.
    let out = run(&[
        "path".as_ref(),
        file.as_os_str(),
        "--a=0,0".as_ref(),
        "--b=1,1".as_ref(),
        "--samples".as_ref(),
        "5".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
}
