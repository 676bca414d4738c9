//! The `validate` binary: report contents, determinism, shards and merge,
//! and exit codes (0 pass, 1 regression, 2 bad input).

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::render::{render, render_in};
use common::TempDir;
use serde_json::Value;

const BEAM: &str = r#"
[object]
polygon = [[-2, -1.5], [2, -1.5], [2, -1], [0.5, -1], [0.5, 1], [2, 1], [2, 1.5], [-2, 1.5], [-2, 1], [-0.5, 1], [-0.5, -1], [-2, -1]]

[fingers]
radius = 0.04

[physics]
duration = 1.0

[trials]
per_placement = 1
uniform = 3
sweep = 4
sweep_sets = 1
explicit = [[-1.0, 0.0, 1.0, 0.0], [-3.0, 0.0, 3.0, 0.0]]
"#;

fn validate(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_validate"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("validate runs")
}

fn report(dir: &Path, name: &str) -> Value {
    let text =
        std::fs::read_to_string(dir.join(name).join("report.json")).expect("report.json written");
    serde_json::from_str(&text).expect("report.json parses")
}

/// A report's links to its recordings.
fn recordings(v: &Value) -> Vec<&str> {
    v["recordings"]
        .as_array()
        .expect("recordings listed")
        .iter()
        .map(|x| x.as_str().expect("a path"))
        .collect()
}

fn outcomes(v: &Value) -> Vec<(u64, String, u64)> {
    let mut o: Vec<(u64, String, u64)> = v["records"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["trial"].as_u64().unwrap(),
                r["outcome"].as_str().unwrap().to_string(),
                // Seeds are decimal strings: a JavaScript reader would round
                // a u64 number.
                r["seed"].as_str().unwrap().parse::<u64>().unwrap(),
            )
        })
        .collect();
    o.sort();
    o
}

#[test]
fn a_run_writes_a_full_report_and_passes() {
    const LONG: &str = "a-sandwiched-i-beam-with-a-long-name";
    let dir = TempDir::new("validate-run");
    // A long scenario name, as the shipped ones have: the summary still fits.
    let file = format!("{LONG}.toml");
    dir.write(&file, BEAM);
    let out = validate(&[file.as_str(), "--out", "out"], &dir.path(""));
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The summary fits 100 columns, names the simulated finger radius, and
    // rounds its rates (no digit grouping, no decimals on trials/s).
    let text = String::from_utf8_lossy(&out.stdout);
    for line in text.lines() {
        assert!(line.chars().count() <= 100, "too wide: {line:?}");
    }
    assert!(text.contains("δ* for round fingers of radius"), "{text}");
    let rate = text
        .split(" trials/s")
        .next()
        .and_then(|t| t.rsplit(' ').next())
        .unwrap();
    assert!(
        rate.chars().all(|c| c.is_ascii_digit()),
        "{rate:?} in {text}"
    );
    let v = report(&dir.path("out"), LONG);
    for key in [
        "scenario",
        "trials",
        "violations",
        "confirmed",
        "unconfirmed",
        "cage_sets",
        "timings",
        "tau",
        "invalid_share",
    ] {
        assert!(v.get(key).is_some(), "report lacks {key}");
    }
    assert_eq!(v["scenario"], LONG);
    assert_eq!(v["violations"].as_array().unwrap().len(), 0);
    let trials = v["trials"].as_u64().unwrap();
    // 2 explicit + 3 uniform + 4 swept placements (some sweeps may be
    // skipped) × 4 modes (fixed, squeeze, guided, guided_fixed) × 1 trial.
    assert!((4 * 5..=4 * 9).contains(&trials), "{trials}");
    let set = &v["cage_sets"][0];
    for key in [
        "id",
        "critical_distance",
        "min_escaped_separation",
        "max_held_separation",
        "min_escaped_ratio_by_mode",
        "escape_rate",
    ] {
        assert!(set.get(key).is_some(), "cage set lacks {key}");
    }
    // Both plots render: the escape-rate plot draws every mode's markers
    // and intervals (blue fixed, orange squeeze, purple guided, cyan
    // guided_fixed) inside its panel (x 64 to 630, y 88 to 298; the legend
    // and the count rows are outside it) and its dashed d = δ* line; the
    // placement plot both an escape (red) and a hold (green), as the
    // records say.
    let read = |f: &str| std::fs::read_to_string(dir.path("out").join(LONG).join(f)).unwrap();
    let rate = read("escape-rate.svg");
    let (counts, (w, h)) = render_in(
        &rate,
        &[
            [0x1f, 0x77, 0xb4],
            [0xff, 0x7f, 0x0e],
            [0x94, 0x67, 0xbd],
            [0x17, 0xbe, 0xcf],
        ],
        [64, 88, 630, 298],
    );
    assert!(w >= 600 && h >= 300, "{w}×{h}");
    assert!(counts.iter().all(|&n| n > 50), "mode markers: {counts:?}");
    assert!(rate.contains(r#"stroke-dasharray="6 4"/><text"#) && rate.contains(">d = δ*</text>"));
    assert!(rate.contains("Wilson"));
    let placements = read("placements.svg");
    let (counts, _) = render(&placements, &[[0xd6, 0x27, 0x28], [0x2c, 0xa0, 0x2c]]);
    assert!(counts.iter().all(|&n| n > 20), "outcome dots: {counts:?}");
    assert!(placements.contains("escaped") && placements.contains("(object units)"));
    // The explicit caged placement (fingers either side of the web) held in
    // both modes; the far-apart one escaped.
    let records = v["records"].as_array().unwrap();
    for r in records.iter().filter(|r| r["placement"] == 0) {
        assert_eq!(r["class"], "clearly_caged");
        assert_ne!(r["outcome"], "escaped");
    }
    assert!(v["timings"]["trials_per_second"].as_f64().unwrap() > 0.0);
    for f in ["report.md", "escape-rate.svg", "placements.svg"] {
        let text = std::fs::read_to_string(dir.path("out").join(LONG).join(f)).unwrap();
        assert!(!text.is_empty());
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("0 violations") && stdout.contains("ok"),
        "{stdout}"
    );
}

#[test]
fn runs_are_deterministic_and_shards_merge_to_the_whole() {
    let dir = TempDir::new("validate-shards");
    dir.write("beam.toml", BEAM);
    let cwd = dir.path("");
    assert_eq!(
        validate(&["beam.toml", "--out", "a"], &cwd).status.code(),
        Some(0)
    );
    assert_eq!(
        validate(&["beam.toml", "--out", "b"], &cwd).status.code(),
        Some(0)
    );
    let (a, b) = (
        report(&dir.path("a"), "beam"),
        report(&dir.path("b"), "beam"),
    );
    assert_eq!(outcomes(&a), outcomes(&b), "same seeds, same outcomes");
    for k in ["1/3", "2/3", "3/3"] {
        let out = format!("s{}", &k[..1]);
        let o = validate(&["beam.toml", "--shard", k, "--out", &out], &cwd);
        assert!(
            o.status.code() == Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let parts: Vec<String> = ["s1", "s2", "s3"]
        .iter()
        .map(|s| format!("{s}/beam/report.json"))
        .collect();
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(String::as_str));
    args.extend(["--out", "merged/report.json"]);
    let o = validate(&args, &cwd);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let m: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path("merged/report.json")).unwrap())
            .unwrap();
    assert_eq!(
        outcomes(&m),
        outcomes(&a),
        "merged shards hold every trial once, with the same outcomes"
    );
    for key in [
        "trials",
        "confirmed",
        "unconfirmed",
        "escaped",
        "held",
        "invalid",
    ] {
        assert_eq!(m[key], a[key], "{key}");
    }
    // A partial run cannot pass for the whole: a shard given twice, a shard
    // missing, or a whole run among shards is refused, naming the report.
    for (reports, says) in [
        (
            ["s1", "s2", "s1"],
            "s1/beam/report.json: shard 1/3 again (report #1 is also that shard)",
        ),
        (["s1", "s3", "s3"], "s3/beam/report.json: shard 3/3 again"),
        (
            ["s2", "s1", "a"],
            "a/beam/report.json: a whole run, not a shard",
        ),
    ] {
        let mut args = vec!["merge".to_string()];
        args.extend(reports.iter().map(|s| format!("{s}/beam/report.json")));
        args.extend(["--out".into(), "bad/report.json".into()]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = validate(&args, &cwd);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{reports:?}: {err}");
        assert!(err.contains(says), "{reports:?}: {err}");
    }
    let o = validate(
        &["merge", "s2/beam/report.json", "--out", "bad/report.json"],
        &cwd,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("missing shards (of 3): 1, 3"), "{err}");
    // A hand-edited shard count is named, not allocated.
    let mut huge = report(&dir.path("s1"), "beam");
    huge["shard"]["count"] = Value::from(1_000_000_000_000u64);
    dir.write("huge.json", &huge.to_string());
    let o = validate(&["merge", "huge.json", "--out", "bad/report.json"], &cwd);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("(of 1000000000000): 2, 3, 4,") && err.contains("(999999999999 in all)"),
        "{err}"
    );
    assert!(!dir.path("bad").exists(), "nothing written on a refusal");
}

#[test]
fn an_unmet_expectation_exits_1() {
    let dir = TempDir::new("validate-expect");
    dir.write(
        "beam.toml",
        &format!("{BEAM}\n[expect]\nmin_confirmed = 100000\n"),
    );
    let out = validate(&["beam.toml", "--out", "out"], &dir.path(""));
    assert_eq!(out.status.code(), Some(1));
    let v = report(&dir.path("out"), "beam");
    assert!(v["failures"][0].as_str().unwrap().contains("confirmations"));
    // The failure is named on the summary, wrapped to 100 columns.
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("FAILED") && text.contains("FAIL: "), "{text}");
    for line in text.lines() {
        assert!(line.chars().count() <= 100, "too wide: {line:?}");
    }
}

/// `validate … | head`: a reader that closes the pipe before the summary
/// cannot hide a failed expectation; every scenario still runs and writes
/// its report.
#[test]
fn a_closed_output_keeps_the_verdict() {
    use std::process::{Command, Stdio};
    let dir = TempDir::new("validate-closed");
    dir.write(
        "beam.toml",
        &format!("{BEAM}\n[expect]\nmin_confirmed = 100000\n"),
    );
    dir.write("other.toml", &format!("{BEAM}\n"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_validate"))
        .args(["beam.toml", "other.toml", "--quick", "--out", "out"])
        .current_dir(dir.path(""))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run validate");
    // Closed before anything is written.
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("validate ends");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.is_empty(), "stderr: {err}");
    assert!(report(&dir.path("out"), "beam")["failures"][0].is_string());
    assert!(report(&dir.path("out"), "other")["failures"]
        .as_array()
        .is_some_and(|f| f.is_empty()));
}

#[test]
fn bad_input_exits_2_naming_the_problem() {
    let dir = TempDir::new("validate-bad");
    let cwd = dir.path("");
    let cases = [
        (
            BEAM.replace("duration = 1.0", "duration = 1.0\nstrenght = 2"),
            "strenght",
        ),
        (
            BEAM.replace("duration = 1.0", "duration = -1.0"),
            "duration",
        ),
        (
            BEAM.replace("per_placement = 1", "per_placement = 0"),
            "per_placement",
        ),
        (
            BEAM.replace("[-3.0, 0.0, 3.0, 0.0]", "[-3.0, 0.0, 3.0]"),
            "explicit[1]",
        ),
        (
            BEAM.replace("[-3.0, 0.0, 3.0, 0.0]", "[0.0, 0.0, 3.0, 0.0]"),
            "explicit[1]",
        ),
        (
            BEAM.replace("sweep = 4", "sweep = 4\nmodes = [\"wobble\"]"),
            "wobble",
        ),
        // A polygon whose solve would need more memory than allowed.
        (
            format!("{BEAM}\n[solver]\nmemory_limit_gb = 0.001\n"),
            "memory_limit_gb = 0.001",
        ),
        // Trials that would never end: 2.4e11 timesteps each.
        (BEAM.replace("duration = 1.0", "duration = 1e9"), "duration"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let name = format!("bad{i}.toml");
        dir.write(&name, text);
        let out = validate(&[&name, "--out", "out"], &cwd);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "case {i}: {err}");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "case {i}: {err}"
        );
    }
    dir.write("beam.toml", BEAM);
    let out = validate(&["beam.toml", "--shard", "3/2"], &cwd);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--shard"));
    let out = validate(&["missing.toml"], &cwd);
    assert_eq!(out.status.code(), Some(2));
    // A folder with no scenario in it is named.
    std::fs::create_dir_all(dir.path("empty")).unwrap();
    let out = validate(&["empty"], &cwd);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("empty: no scenario files"));
    // A viewer address that is not one is refused before any trial runs.
    let out = validate(
        &[
            "beam.toml",
            "--out",
            "c",
            "--record",
            "--connect",
            "not-a-url",
        ],
        &cwd,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--connect") && err.contains("not-a-url"),
        "{err}"
    );
    assert!(!dir.path("c").exists(), "nothing ran");
    dir.write("junk.json", "{\"not\": \"a report\"}");
    let out = validate(&["merge", "junk.json", "--out", "m.json"], &cwd);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("junk.json"));
}

#[test]
fn record_writes_rrd_and_mcap_beside_the_report() {
    let dir = TempDir::new("validate-record");
    dir.write("beam.toml", BEAM);
    let cwd = dir.path("");
    // Recording is off unless asked for.
    assert_eq!(
        validate(&["beam.toml", "--out", "out"], &cwd).status.code(),
        Some(0)
    );
    assert!(!dir.path("recordings").exists());
    let o = validate(&["beam.toml", "--out", "out", "--record"], &cwd);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (rrd, mcap) = (
        dir.path("recordings/beam/seed-1.rrd"),
        dir.path("recordings/beam/seed-1.mcap"),
    );
    assert!(
        std::fs::metadata(&rrd).unwrap().len() > 0 && std::fs::metadata(&mcap).unwrap().len() > 0
    );
    let v = report(&dir.path("out"), "beam");
    let files = recordings(&v);
    // Links are relative to the report's folder and lead to the files.
    assert_eq!(
        files,
        [
            "../../recordings/beam/seed-1.rrd",
            "../../recordings/beam/seed-1.mcap",
            "../../recordings/beam/seed-1.svg"
        ],
        "{files:?}"
    );
    for f in &files {
        assert!(dir.path("out/beam").join(f).is_file(), "{f}");
    }
    assert_eq!(v["options"]["record"], "default", "the selection used");
    let md = std::fs::read_to_string(dir.path("out/beam/report.md")).unwrap();
    assert!(md.contains("(../../recordings/beam/seed-1.rrd)") && md.contains("seed-1.mcap"));
    assert!(md.contains("(../../recordings/beam/seed-1.svg)"), "{md}");
    // The frame strip beside them renders: the fingers (blue) and the
    // object's darkest outline, its last instant.
    let strip = std::fs::read_to_string(dir.path("recordings/beam/seed-1.svg")).unwrap();
    let (counts, _) = render(&strip, &[[0x1f, 0x3f, 0xdc], [50, 50, 50]]);
    assert!(
        counts.iter().all(|&n| n > 20),
        "fingers, outline: {counts:?}"
    );
    // A scenario key turns it on too.
    dir.write(
        "rec.toml",
        &BEAM.replace("per_placement = 1", "per_placement = 1\nrecord = \"all\""),
    );
    assert_eq!(
        validate(&["rec.toml", "--out", "out"], &cwd).status.code(),
        Some(0)
    );
    assert!(dir.path("recordings/rec/seed-1.mcap").exists());
}

/// A polyhedron solved on nested approximations (here asked for with
/// `simplify`; the same holds over the memory limit) says so in report.json,
/// report.md and the summary: its predictions are the inner object's.
#[test]
fn a_simplified_answer_is_named_in_the_report() {
    let dir = TempDir::new("validate-simplified");
    let cup = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/meshes/cup.obj"
    ))
    .expect("the cup mesh");
    dir.write("cup.obj", &cup);
    dir.write(
        "cup.toml",
        "[object]\nmesh = \"cup.obj\"\n[solver]\nsimplify = 200\n\
         [trials]\nper_placement = 1\nuniform = 2\nsweep = 2\nsweep_sets = 1\n",
    );
    let out = validate(&["cup.toml", "--out", "out", "--quick"], &dir.path(""));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("predictions from an inner approximation of ≤ 200 triangles"),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = report(&dir.path("out"), "cup");
    assert_eq!(v["simplified"]["budget"], 200, "{}", v["simplified"]);
    assert!(v["simplified"]["over_memory_bytes"].is_null());
    let md =
        std::fs::read_to_string(dir.path("out").join("cup").join("report.md")).expect("report.md");
    assert!(
        md.contains("predictions from the inner approximation of at most 200 triangles"),
        "{md}"
    );
    // The placements of a polyhedron: two labelled orthographic views that
    // render, with the fingers of escapes (red) and holds (green).
    let placements = std::fs::read_to_string(dir.path("out/cup/placements.svg")).unwrap();
    assert!(
        placements.contains("orthographic projection onto x–y")
            && placements.contains("orthographic projection onto x–z"),
        "{placements}"
    );
    let (counts, (w, h)) = render(&placements, &[[0xd6, 0x27, 0x28], [0x2c, 0xa0, 0x2c]]);
    assert!(w >= 600 && h >= 300, "{w}×{h}");
    assert!(counts.iter().all(|&n| n > 20), "outcome dots: {counts:?}");
}

/// Where no viewer takes a streamed recording, the run warns and writes the
/// .rrd after all, and the report links it: nothing is lost.
#[test]
fn a_stream_no_viewer_takes_is_written_to_a_file() {
    let dir = TempDir::new("validate-connect");
    dir.write("beam.toml", BEAM);
    let cwd = dir.path("");
    // A port nothing listens on: bound, then let go.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let o = validate(
        &["beam.toml", "--out", "out", "--record", "--connect", &url],
        &cwd,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("warning") && err.contains("seed-1.rrd"),
        "{err}"
    );
    let v = report(&dir.path("out"), "beam");
    let files = recordings(&v);
    assert!(
        files.contains(&"../../recordings/beam/seed-1.rrd"),
        "{files:?}"
    );
    for f in &files {
        assert!(dir.path("out/beam").join(f).is_file(), "{f}");
    }
}

/// A merged report links every shard's recordings, from its own folder,
/// and a shard's report says it is one.
#[test]
fn merged_shards_link_every_shards_recordings() {
    let dir = TempDir::new("validate-merge-recordings");
    dir.write("beam.toml", BEAM);
    let cwd = dir.path("");
    for k in ["1/2", "2/2"] {
        let n = &k[..1];
        let o = validate(
            &[
                "beam.toml",
                "--shard",
                k,
                "--record",
                "--out",
                &format!("s{n}"),
                "--recordings",
                &format!("rec{n}"),
            ],
            &cwd,
        );
        let out = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{out}");
        assert!(out.contains(&format!("(shard {k})")), "{out}");
    }
    let md = std::fs::read_to_string(dir.path("s1/beam/report.md")).unwrap();
    assert!(md.contains("Shard 1/2 of the run"), "{md}");
    let o = validate(
        &[
            "merge",
            "s1/beam/report.json",
            "s2/beam/report.json",
            "--out",
            "all/beam/report.json",
        ],
        &cwd,
    );
    assert_eq!(o.status.code(), Some(0));
    let m = report(&dir.path("all"), "beam");
    let files = recordings(&m);
    for shard in [
        "rec1/beam/seed-1-shard-1-of-2",
        "rec2/beam/seed-1-shard-2-of-2",
    ] {
        for ext in ["rrd", "mcap", "svg"] {
            let link = format!("../../{shard}.{ext}");
            assert!(files.contains(&link.as_str()), "{link} in {files:?}");
        }
    }
    for f in &files {
        assert!(dir.path("all/beam").join(f).is_file(), "{f}");
    }
    let md = std::fs::read_to_string(dir.path("all/beam/report.md")).unwrap();
    assert!(md.contains("The scenario **passes**"), "{md}");
    assert!(
        md.contains("(../../rec2/beam/seed-1-shard-2-of-2.mcap)"),
        "{md}"
    );
    assert!(dir.path("all/beam/escape-rate.svg").is_file());
}

/// An output folder that cannot be made stops the run before its trials,
/// naming the folder: a run never ends without its report.
#[test]
fn unwritable_output_folders_stop_the_run_before_its_trials() {
    let dir = TempDir::new("validate-folders");
    dir.write("beam.toml", BEAM);
    dir.write("file", "not a folder");
    let cwd = dir.path("");
    for args in [
        vec!["beam.toml", "--out", "file/out"],
        vec![
            "beam.toml",
            "--out",
            "out",
            "--record",
            "--recordings",
            "file/rec",
        ],
    ] {
        let o = validate(&args, &cwd);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains("file/") && err.contains("cannot make the folder"),
            "{err}"
        );
        assert!(o.stdout.is_empty(), "no trials ran: {args:?}");
    }
}
