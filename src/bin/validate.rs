//! `validate`: hold the solver's predictions against rapier.
//!
//! `validate SCENARIO|FOLDER ... [--out DIR] [--shard K/N] [--quick]` runs
//! each scenario's trials and writes `DIR/<scenario>/report.{json,md}` and
//! two SVG plots; `validate merge REPORT.json ... --out FILE` pools shard
//! reports. Exit code 0 when every `[expect]` holds, 1 when one does not,
//! 2 for bad input.

mod cli;

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use cagecheck::record::{self, Scene, TrialTrace};
use cagecheck::scenario::Scenario;
use cagecheck::sim::plan::{Selection, Shard};
use cagecheck::sim::{Mode, Outcome};
use cagecheck::solve::Progress as SolveProgress;
use cagecheck::validation::report::{
    escape_rate_svg, length, markdown, placements_svg, trace_svg, views, View,
};
use cagecheck::validation::{self, merge, Settings, Validation};
use cli::{load_object, stage_running, stage_started, write_atomic, Failure};

#[derive(Parser)]
#[command(
    name = "validate",
    version,
    about = "Hold the squeezing-cage solver's predictions against rigid-body physics",
    args_conflicts_with_subcommands = true
)]
struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    /// Scenario files, or folders of them.
    scenarios: Vec<PathBuf>,
    /// Where reports go: DIR/<scenario>/report.json and friends.
    #[arg(long, default_value = "reports")]
    out: PathBuf,
    /// Run only share K of N of each scenario's trials.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// A smoke test: at most 2 trials per placement and mode, at most 4
    /// uniform placements, the sweep over at most the 2 strongest cage sets.
    #[arg(long)]
    quick: bool,
    /// Record trials for rerun and Foxglove: `default` (every violation and a
    /// few held and escaped trials per cage set) or `all`.
    #[arg(long, value_name = "WHICH", num_args = 0..=1, default_missing_value = "default", value_parser = ["default", "all", "off"])]
    record: Option<String>,
    /// Where recordings go: DIR/<scenario>/<run>.rrd and .mcap, and a
    /// frame strip .svg.
    #[arg(long, value_name = "DIR", default_value = "recordings")]
    recordings: PathBuf,
    /// Stream the rerun recording to a running viewer (at URL, or the
    /// default local one) instead of writing the .rrd file; where no viewer
    /// takes it within 20 s, the .rrd is written after all.
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = "")]
    connect: Option<String>,
}

/// Where and how to record.
struct RecordTo {
    selection: Option<Selection>,
    dir: PathBuf,
    connect: Option<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Pool the shard reports of one run (each shard K/N once) into one report.
    Merge {
        reports: Vec<PathBuf>,
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
    },
}

fn scenario_files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, Failure> {
    let mut out = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| Failure::input(format!("{}: cannot read folder: {e}", p.display())))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.extension().is_some_and(|x| x == "toml"))
                .collect();
            if found.is_empty() {
                return Err(Failure::input(format!(
                    "{}: no scenario files (*.toml) in this folder",
                    p.display()
                )));
            }
            found.sort();
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    if out.is_empty() {
        return Err(Failure::input("no scenario files given"));
    }
    Ok(out)
}

/// The scenario's validation settings as the command line adjusts them.
fn settings(scenario: &Scenario, shard: Option<Shard>, quick: bool, rec: &RecordTo) -> Settings {
    let mut settings = Settings {
        shard,
        ..scenario.validation_settings()
    };
    if quick {
        settings.quick();
    }
    if let Some(selection) = rec.selection {
        settings.trials.record = selection;
    }
    settings
}

fn run_scenario(
    path: &Path,
    out_dir: &Path,
    shard: Option<Shard>,
    quick: bool,
    rec: &RecordTo,
) -> Result<Validation, Failure> {
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scenario".into());
    let bar = Progress::new(&name);
    bar.spin("reading and checking the object");
    let loaded = load_object(path, false);
    if loaded.is_err() {
        bar.finish();
    }
    let (scenario, object) = loaded?;
    let settings = settings(&scenario, shard, quick, rec);
    // The output folders are made before the trials run, so that a run
    // never ends without its report.
    let mut folders = vec![out_dir.join(&name)];
    if settings.trials.record != Selection::Off {
        folders.push(rec.dir.join(&name));
    }
    for dir in &folders {
        std::fs::create_dir_all(dir).map_err(|e| {
            Failure::output(format!("{}: cannot make the folder: {e}", dir.display()))
        })?;
    }
    let run = validation::run(&name, &object, &settings, &|p| bar.show(p))
        .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
    bar.finish();
    let mut v = run.validation;
    if let Some((scene, traces)) = &run.recorded {
        let tag = match shard {
            Some(sh) => format!(
                "seed-{}-shard-{}-of-{}",
                settings.trials.seed, sh.index, sh.count
            ),
            None => format!("seed-{}", settings.trials.seed),
        };
        let base = rec.dir.join(&name).join(tag);
        let entries = provenance_entries(path, &name, settings.trials.seed, v.finger_radius);
        // Streamed first: where no viewer takes it, the .rrd is written
        // instead, so the recording is never lost.
        let streamed = match rec.connect.as_deref() {
            Some(url) => stream(&name, url, scene, traces, &entries)
                .map_err(|e| {
                    eprintln!(
                        "warning: {name}: --connect: {e}; writing {} instead",
                        base.with_extension("rrd").display()
                    )
                })
                .is_ok(),
            None => false,
        };
        let mut files = Vec::new();
        if !streamed {
            files.push(base.with_extension("rrd"));
        }
        files.push(base.with_extension("mcap"));
        if !traces.is_empty() {
            // The frame strip of one recorded trial.
            files.push(base.with_extension("svg"));
        }
        let report_dir = out_dir.join(&name);
        v.recordings = files.iter().map(|f| relative(f, &report_dir)).collect();
        // The recording carries where it came from, and the report that
        // will be written beside it (which links the recording).
        let report = serde_json::to_vec_pretty(&v)
            .map_err(|e| Failure::output(format!("cannot encode the report: {e}")))?;
        let scenario_text = std::fs::read(path)
            .map_err(|e| Failure::input(format!("{}: cannot read: {e}", path.display())))?;
        let provenance = record::mcap::Provenance {
            entries,
            attachments: vec![
                (
                    path.file_name()
                        .map_or("scenario.toml".into(), |f| f.to_string_lossy().into_owned()),
                    "application/toml".into(),
                    scenario_text,
                ),
                ("report.json".into(), "application/json".into(), report),
            ],
        };
        write_recordings(&name, &base, scene, traces, !streamed, &provenance)?;
    }
    write_report(&v, &out_dir.join(&name), Some(&views(&object)))?;
    Ok(v)
}

/// `file` as a path relative to the folder `from` (both taken from the
/// current directory), with `/` separators: links in a report that still
/// work when the folders are moved together.
fn relative(file: &Path, from: &Path) -> String {
    // Absolute, with `.` and `..` folded away (as a link reads them).
    let abs = |p: &Path| {
        let p = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        let mut out = PathBuf::new();
        for c in p.components() {
            match c {
                std::path::Component::ParentDir => {
                    out.pop();
                }
                std::path::Component::CurDir => {}
                c => out.push(c),
            }
        }
        out
    };
    let (file, from) = (abs(file), abs(from));
    let (f, d): (Vec<_>, Vec<_>) = (file.components().collect(), from.components().collect());
    let common = f.iter().zip(&d).take_while(|(a, b)| a == b).count();
    let mut parts: Vec<String> = vec!["..".to_string(); d.len() - common];
    parts.extend(
        f[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    parts.join("/")
}

/// The progress of one scenario's run on the terminal: a spinner while it
/// solves, then a bar over its trials.
struct Progress {
    bar: ProgressBar,
}

impl Progress {
    fn new(name: &str) -> Self {
        let bar = ProgressBar::new_spinner();
        bar.set_prefix(name.to_string());
        Progress { bar }
    }

    /// A spinner with `message` and the time it has run.
    fn spin(&self, message: &'static str) {
        if let Ok(style) =
            ProgressStyle::with_template("{prefix:>20} {spinner} {elapsed:>4} {wide_msg}")
        {
            self.bar.set_style(style);
        }
        self.bar.set_message(message);
        self.bar
            .enable_steady_tick(std::time::Duration::from_millis(200));
    }

    fn show(&self, p: validation::Progress) {
        use validation::Progress as P;
        match p {
            P::Solving => self.spin("solving"),
            P::Solve(SolveProgress::Started { pass, stage, work }) => {
                self.bar
                    .set_message(format!("solving: {}", stage_started(pass, stage, work)));
            }
            P::Solve(SolveProgress::Running { pass, stage, count }) => {
                self.bar
                    .set_message(format!("solving: {}", stage_running(pass, stage, count)));
            }
            P::Solve(SolveProgress::Finished { .. }) => {}
            P::Planned { trials } | P::Recording { trials } => {
                self.bar.disable_steady_tick();
                self.bar.set_length(trials as u64);
                self.bar.set_position(0);
                if let Ok(style) = ProgressStyle::with_template(
                    "{prefix:>20} [{bar:30}] {pos}/{len} {msg}, {elapsed} (eta {eta})",
                ) {
                    self.bar.set_style(style.progress_chars("=> "));
                }
                self.bar.set_message(if matches!(p, P::Planned { .. }) {
                    "trials"
                } else {
                    "recorded"
                });
            }
            P::TrialDone => self.bar.inc(1),
        }
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// What a recording says of where it came from.
fn provenance_entries(path: &Path, name: &str, seed: u64, radius: f64) -> BTreeMap<String, String> {
    [
        ("scenario", path.display().to_string()),
        ("scenario_name", name.to_string()),
        ("crate", format!("cagecheck {}", env!("CARGO_PKG_VERSION"))),
        (
            "command_line",
            std::env::args().collect::<Vec<_>>().join(" "),
        ),
        ("seed", seed.to_string()),
        ("finger_radius", radius.to_string()),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

/// How long a viewer has to take a streamed recording.
const STREAM_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(20);

/// The default local viewer's address when `url` is empty.
fn viewer_url(url: &str) -> &str {
    if url.is_empty() {
        rerun::DEFAULT_CONNECT_URL
    } else {
        url
    }
}

/// Checks a `--connect` address before any trial runs.
fn check_viewer_url(url: &str) -> Result<(), Failure> {
    use rerun::external::re_uri::RedapUri;
    let url = viewer_url(url);
    let why = match url.parse::<RedapUri>() {
        Ok(RedapUri::Proxy(_)) => return Ok(()),
        Ok(_) => String::new(),
        Err(e) => format!(": {e}"),
    };
    Err(Failure::input(format!(
        "--connect: `{url}` is not a viewer's address (rerun+http://HOST:PORT/proxy){why}"
    )))
}

/// Streams one run's recording to the viewer at `url`, waiting at most
/// [`STREAM_TIMEOUT`] for it to take everything.
fn stream(
    name: &str,
    url: &str,
    scene: &Scene,
    traces: &[TrialTrace],
    entries: &BTreeMap<String, String>,
) -> Result<(), String> {
    let url = viewer_url(url);
    let stream = rerun::RecordingStreamBuilder::new("cagecheck")
        .recording_name(name)
        .connect_grpc_opts(url)
        .map_err(|e| e.to_string())?;
    let sent = record::rerun::send_provenance(&stream, entries)
        .and_then(|()| record::rerun::log(&stream, scene, traces))
        .map_err(|e| e.to_string())
        .and_then(|()| {
            stream
                .flush_with_timeout(STREAM_TIMEOUT)
                .map_err(|e| format!("no viewer took the recording at {url} ({e})"))
        });
    if sent.is_err() {
        // Dropping a stream whose viewer never answered waits for it
        // without end; the process lets it go instead.
        std::mem::forget(stream);
    }
    sent
}

/// Writes the recordings of one run: `base`.rrd (when `rrd`), `base`.mcap
/// with its provenance, and a frame strip `base`.svg.
fn write_recordings(
    name: &str,
    base: &Path,
    scene: &Scene,
    traces: &[TrialTrace],
    rrd: bool,
    provenance: &record::mcap::Provenance,
) -> Result<(), Failure> {
    let failed = |e: record::RecordError| Failure::output(format!("recording {name}: {e}"));
    if rrd {
        let bytes =
            record::rerun::rrd_with(name, scene, traces, &provenance.entries).map_err(failed)?;
        write_atomic(&base.with_extension("rrd"), &bytes)?;
    }
    if let Some(t) = traces
        .iter()
        .find(|t| matches!(t.outcome, Outcome::Escaped { .. }))
        .or(traces.first())
    {
        write_atomic(&base.with_extension("svg"), trace_svg(scene, t).as_bytes())?;
    }
    let bytes = record::mcap::mcap_with(scene, traces, provenance).map_err(failed)?;
    write_atomic(&base.with_extension("mcap"), &bytes)?;
    Ok(())
}

fn write_report(v: &Validation, dir: &Path, views: Option<&[View]>) -> Result<(), Failure> {
    let json = serde_json::to_string_pretty(v)
        .map_err(|e| Failure::output(format!("cannot encode the report: {e}")))?;
    write_atomic(&dir.join("report.json"), json.as_bytes())?;
    write_plots_and_markdown(v, dir, views)
}

/// Writes the escape-rate plot, the placements plot (given the object's
/// views) and `report.md`, which links them and the recordings.
fn write_plots_and_markdown(
    v: &Validation,
    dir: &Path,
    views: Option<&[View]>,
) -> Result<(), Failure> {
    let mut links = vec![("escape rate against d/δ*", "escape-rate.svg".to_string())];
    for r in &v.recordings {
        let what = if r.ends_with(".svg") {
            "frame strip of a recorded trial"
        } else {
            "recording"
        };
        links.push((what, r.clone()));
    }
    write_atomic(&dir.join("escape-rate.svg"), escape_rate_svg(v).as_bytes())?;
    if let Some(o) = views {
        write_atomic(&dir.join("placements.svg"), placements_svg(v, o).as_bytes())?;
        links.push(("tested placements", "placements.svg".to_string()));
    }
    let links: Vec<(&str, &str)> = links.iter().map(|(a, b)| (*a, b.as_str())).collect();
    write_atomic(&dir.join("report.md"), markdown(v, &links).as_bytes())
}

/// The one-screen summary of a run: at most 100 columns, figures rounded.
fn screen(v: &Validation, dir: &Path) -> String {
    let s = &v.summary;
    let mut out = format!(
        "{}{}: {}\n  {} trials: {} violations, {}+{} confirmed, {} unconfirmed, {:.1}% invalid, {:.0} trials/s",
        v.scenario,
        v.shard
            .map_or(String::new(), |sh| format!(" (shard {}/{})", sh.index, sh.count)),
        if v.failures.is_empty() { "ok" } else { "FAILED" },
        s.trials,
        s.violations.len(),
        s.confirmed_by_escape,
        s.confirmed_by_replay,
        s.unconfirmed,
        100.0 * s.invalid_share,
        v.timings.trials_per_second,
    );
    out += &format!("\n  {}", radius_note(v));
    let sets: Vec<_> = s
        .cage_sets
        .iter()
        .filter(|c| c.critical_distance.is_some())
        .collect();
    let r = |x: Option<f64>| x.map_or("–".into(), |r| format!("{r:.3}"));
    for c in sets.iter().take(4) {
        let pushes = [Mode::Fixed, Mode::Squeeze]
            .iter()
            .filter_map(|m| c.min_escaped_ratio_by_mode.get(m).copied())
            .reduce(f64::min);
        out += &format!(
            "\n  set {:<3} δ* {:>8}  escapes from {:>5} δ* (pushes {}, guided {}), holds to {} δ*",
            c.id,
            c.critical_distance.map_or("∞".into(), length),
            r(c.min_escaped_ratio),
            r(pushes),
            r([Mode::Guided, Mode::GuidedFixed]
                .iter()
                .filter_map(|m| c.min_escaped_ratio_by_mode.get(m).copied())
                .reduce(f64::min)),
            r(c.max_held_ratio)
        );
    }
    if sets.len() > 4 {
        out += &format!("\n  … and {} more cage sets in the report", sets.len() - 4);
    }
    for t in s.stretching_sets.iter().filter(|t| t.trials > 0).take(2) {
        out += &format!(
            "\n  stretch s{:<3} σ* {:>8}  fixed fingers escape up to {} σ*, hold down to {} σ*",
            t.id,
            t.critical_distance.map_or("-∞".into(), length),
            r(t.max_escaped_ratio),
            r(t.min_held_ratio)
        );
    }
    for f in &v.failures {
        out += &wrapped(&format!("FAIL: {f}"), 100);
    }
    out += &format!("\n  report: {}", dir.join("report.md").display());
    out
}

/// `text` as lines of at most `width` columns (words longer than a line
/// stand alone), each on a new line indented by two spaces, continuations
/// by four.
fn wrapped(text: &str, width: usize) -> String {
    let mut out = String::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let indent = if out.is_empty() { 2 } else { 4 };
        if !line.is_empty() && indent + line.chars().count() + 1 + word.chars().count() > width {
            out += &format!("\n{:indent$}{line}", "");
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    let indent = if out.is_empty() { 2 } else { 4 };
    out + &format!("\n{:indent$}{line}", "")
}

/// Which fingers the predictions are for: point fingers cannot be simulated,
/// so a point-finger scenario is solved and run with small round ones.
fn radius_note(v: &Validation) -> String {
    let r = v.finger_radius;
    let note = if v.scenario_finger_radius == Some(0.0) {
        format!(
            "δ* for round fingers of radius {} (simulated; for the scenario's point fingers: cage solve)",
            length(r)
        )
    } else {
        format!("δ* for round fingers of radius {}", length(r))
    };
    match &v.simplified {
        Some(x) => format!(
            "{note}\n  predictions from an inner approximation of ≤ {} triangles",
            x.budget
        ),
        None => note,
    }
}

fn main() -> ExitCode {
    cli::exit(run(Args::parse()))
}

fn run(args: Args) -> Result<ExitCode, Failure> {
    let mut out = std::io::stdout().lock();
    if let Some(Command::Merge { reports, out: file }) = args.command {
        let parts = reports
            .iter()
            .map(|p| {
                let text = std::fs::read_to_string(p)
                    .map_err(|e| Failure::input(format!("{}: cannot read: {e}", p.display())))?;
                let mut v = serde_json::from_str::<Validation>(&text).map_err(|e| {
                    Failure::input(format!("{}: not a validation report: {e}", p.display()))
                })?;
                // Each shard's links, from the merged report's folder.
                let from = p.parent().map(Path::to_path_buf).unwrap_or_default();
                let to = file.parent().map(Path::to_path_buf).unwrap_or_default();
                for r in &mut v.recordings {
                    *r = relative(&from.join(&*r), &to);
                }
                Ok(v)
            })
            .collect::<Result<Vec<_>, Failure>>()?;
        let merged = merge(parts).map_err(|e| match e.index().and_then(|i| reports.get(i)) {
            Some(p) => Failure::input(format!("merge: {}: {e}", p.display())),
            None => Failure::input(format!("merge: {e}")),
        })?;
        let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
        let json = serde_json::to_string_pretty(&merged)
            .map_err(|e| Failure::output(format!("cannot encode the report: {e}")))?;
        write_atomic(&file, json.as_bytes())?;
        write_plots_and_markdown(&merged, &dir, None)?;
        say(&mut out, &mut false, &screen(&merged, &dir))?;
        return Ok(verdict(merged.failures.is_empty()));
    }
    let shard = args
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()
        .map_err(|e| Failure::input(format!("--shard: {e}")))?;
    let files = scenario_files(&args.scenarios)?;
    if let Some(url) = &args.connect {
        check_viewer_url(url)?;
    }
    let rec = RecordTo {
        selection: args.record.as_deref().map(|w| match w {
            "all" => Selection::All,
            "off" => Selection::Off,
            _ => Selection::Default,
        }),
        dir: args.recordings.clone(),
        connect: args.connect.clone(),
    };
    let (mut passed, mut closed) = (true, false);
    for f in &files {
        let v = run_scenario(f, &args.out, shard, args.quick, &rec)?;
        say(
            &mut out,
            &mut closed,
            &screen(&v, &args.out.join(&v.scenario)),
        )?;
        passed &= v.failures.is_empty();
    }
    Ok(verdict(passed))
}

/// Writes `text` to standard output unless its reader has closed it
/// (`closed` then says so, and the run goes on: its reports are files and
/// its verdict the exit code).
fn say(out: &mut impl Write, closed: &mut bool, text: &str) -> Result<(), Failure> {
    if *closed {
        return Ok(());
    }
    match writeln!(out, "{text}").map_err(Failure::stdout) {
        Err(Failure::ClosedOutput) => {
            *closed = true;
            Ok(())
        }
        other => other,
    }
}

/// Exit code 0 when every expectation held, 1 when one did not.
fn verdict(passed: bool) -> ExitCode {
    if passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

#[cfg(test)]
mod tests {
    use super::wrapped;

    #[test]
    fn wrapping_keeps_lines_within_the_width_and_indents_continuations() {
        let text = "FAIL: 3 invalid trials of 96 (3.1%, at most 2% allowed) in \
                    scenarios/sandwiched-i-beam-thick.toml, and 17 unconfirmed";
        let out = wrapped(text, 40);
        let lines: Vec<&str> = out.split('\n').collect();
        assert_eq!(lines[0], "", "starts a new line");
        assert!(lines[1].starts_with("  FAIL:") && !lines[1].starts_with("   "));
        for l in &lines[2..] {
            assert!(l.starts_with("    ") && !l.starts_with("     "), "{l:?}");
        }
        for l in &lines[1..] {
            // Only a word longer than a line may overflow it.
            assert!(l.chars().count() <= 40 || !l.trim().contains(' '), "{l:?}");
        }
        let words = |t: &str| t.split_whitespace().map(str::to_owned).collect::<Vec<_>>();
        assert_eq!(words(&out), words(text), "no word lost or split");
        assert_eq!(wrapped("short", 100), "\n  short");
    }
}
