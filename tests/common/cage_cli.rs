//! Running the `cage` binary from the tests, and reading its JSON.

use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

use super::TempDir;

pub const CAGE: &str = env!("CARGO_BIN_EXE_cage");

/// Runs `cage` with `args`.
pub fn run(args: &[&OsStr]) -> Output {
    Command::new(CAGE).args(args).output().expect("run cage")
}

/// Runs `cage` in `dir`.
pub fn run_in(dir: &Path, args: &[&OsStr]) -> Output {
    Command::new(CAGE)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run cage")
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

pub fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Asserts success and no panic; returns stdout (which must be UTF-8).
#[track_caller]
pub fn assert_ok(out: &Output) -> String {
    let err = stderr(out);
    assert_eq!(
        out.status.code(),
        Some(0),
        "exit code\nstdout:\n{}\nstderr:\n{err}",
        stdout(out)
    );
    assert!(!err.contains("panicked"), "panic in stderr:\n{err}");
    String::from_utf8(out.stdout.clone()).expect("UTF-8 stdout")
}

/// Runs `cage` and asserts success; returns stdout.
#[track_caller]
pub fn run_ok(args: &[&OsStr]) -> String {
    assert_ok(&run(args))
}

/// `cage solve SCENARIO --json`: one JSON object on one line.
pub fn solve_json(scenario: &Path) -> Value {
    let text = run_ok(&["solve".as_ref(), scenario.as_os_str(), "--json".as_ref()]);
    assert_eq!(
        text.trim().lines().count(),
        1,
        "one JSON object on one line:\n{text}"
    );
    serde_json::from_str(text.trim()).expect("valid JSON")
}

/// `cage query SCENARIO --placements FILE` on these lines: one JSON value each.
pub fn query(scenario: &Path, placements: &str) -> Vec<Value> {
    let dir = TempDir::new("query");
    let file = dir.write("placements.txt", placements);
    let text = run_ok(&[
        "query".as_ref(),
        scenario.as_os_str(),
        "--placements".as_ref(),
        file.as_os_str(),
    ]);
    text.lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("bad JSON line {l:?}: {e}")))
        .collect()
}

/// `cage path SCENARIO --a A --b B --json`.
/// Runs `cage path SCENARIO --a A --b B` with `extra` flags.
pub fn path(scenario: &Path, a: &str, b: &str, extra: &[&str]) -> Output {
    let mut args: Vec<&OsStr> = vec![
        "path".as_ref(),
        scenario.as_os_str(),
        "--a".as_ref(),
        a.as_ref(),
        "--b".as_ref(),
        b.as_ref(),
    ];
    args.extend(extra.iter().map(OsStr::new));
    run(&args)
}

pub fn path_json(scenario: &Path, a: &str, b: &str) -> Value {
    let text = assert_ok(&path(scenario, a, b, &["--json"]));
    assert_eq!(text.trim().lines().count(), 1, "{text}");
    serde_json::from_str(text.trim()).expect("valid JSON")
}

pub fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[track_caller]
pub fn assert_close(got: f64, want: f64) {
    assert!((got - want).abs() < 1e-9, "{got} != {want}");
}

/// The sorted keys of a JSON object.
pub fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v
        .as_object()
        .unwrap_or_else(|| panic!("not an object: {v}"))
        .keys()
        .cloned()
        .collect();
    k.sort();
    k
}

/// Asserts a bad-input failure: exit code 2, no panic, nothing on stdout,
/// every needle in stderr. Returns stderr.
#[track_caller]
pub fn assert_rejected(out: &Output, needles: &[&str]) -> String {
    let err = stderr(out);
    assert_eq!(
        out.status.code(),
        Some(2),
        "exit code\nstdout:\n{}\nstderr:\n{err}",
        stdout(out)
    );
    assert!(!err.contains("panicked"), "panic in stderr:\n{err}");
    assert!(out.stdout.is_empty(), "stdout:\n{}", stdout(out));
    for needle in needles {
        assert!(err.contains(needle), "stderr lacks {needle:?}:\n{err}");
    }
    err
}
