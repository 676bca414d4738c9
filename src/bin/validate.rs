//! `validate`: hold the solver's predictions against rapier.
//!
//! `validate SCENARIO|FOLDER ... [--out DIR] [--shard K/N] [--quick]` runs
//! each scenario's trials and writes `DIR/<scenario>/report.{json,md}` and
//! two SVG plots; `validate merge REPORT.json ... --out FILE` pools shard
//! reports. Exit code 0 when every `[expect]` holds, 1 when one does not,
//! 2 for bad input.

mod cli;

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use cagecheck::decompose::{plane, space};
use cagecheck::free_space::FreeSpace;
use cagecheck::record::{self, Scene, Selection};
use cagecheck::validation::report::{escape_rate_svg, markdown, placements_svg};
use cagecheck::scenario::{Object, Scenario};
use cagecheck::sim::plan::{plan, Shard};
use cagecheck::sim::Engine;
use cagecheck::sim::{plane as sim2, space as sim3};
use cagecheck::solve::{solve_planar, solve_spatial, Solution};
use cagecheck::validation::{merge, record_traces, validate, Validation};
use cli::{load_object, write_atomic, Failure};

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
    /// Fewer trials (one per placement and mode, 4 uniform, 4 per sweep).
    #[arg(long)]
    quick: bool,
    /// Record trials for rerun and Foxglove: `default` (every violation and a
    /// few held and escaped trials per cage set) or `all`.
    #[arg(long, value_name = "WHICH", num_args = 0..=1, default_missing_value = "default", value_parser = ["default", "all", "off"])]
    record: Option<String>,
    /// Where recordings go: DIR/<scenario>/<run>.rrd and .mcap.
    #[arg(long, value_name = "DIR", default_value = "recordings")]
    recordings: PathBuf,
    /// Stream the rerun recording to a running viewer (at URL, or the
    /// default local one) instead of writing the .rrd file.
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
    /// Pool shard reports of one scenario into one report.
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

fn progress_bar(total: usize, name: &str) -> ProgressBar {
    let bar = ProgressBar::new(total as u64);
    if let Ok(style) = ProgressStyle::with_template(
        "{prefix:>24} [{bar:40}] {pos}/{len} trials, {per_sec}, eta {eta}",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(name.to_string());
    bar
}

fn outline_2d(o: &cagecheck::object::plane::PolygonalObject) -> Vec<[[f64; 2]; 2]> {
    o.rings()
        .iter()
        .flat_map(|r| (0..r.len()).map(move |i| [r[i], r[(i + 1) % r.len()]]))
        .collect()
}

fn outline_3d(o: &cagecheck::object::space::PolyhedralObject) -> Vec<[[f64; 2]; 2]> {
    let v = o.vertices();
    o.triangles()
        .iter()
        .flat_map(|t| {
            (0..3).map(move |i| {
                [
                    [v[t[i]][0], v[t[i]][1]],
                    [v[t[(i + 1) % 3]][0], v[t[(i + 1) % 3]][1]],
                ]
            })
        })
        .collect()
}

fn run_scenario(
    path: &Path,
    out_dir: &Path,
    shard: Option<Shard>,
    quick: bool,
    rec: &RecordTo,
) -> Result<Validation, Failure> {
    let (mut scenario, object) = load_object(path)?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scenario".into());
    let bad = |e: String| Failure::input(format!("{}: {e}", path.display()));
    // Point fingers cannot be simulated: both sides then use small round ones.
    let size = match &object {
        Object::Planar(o) => o.bounds().longest_side(),
        Object::Spatial(o, _) => o.bounds().longest_side(),
    };
    let r = if scenario.fingers.radius > 0.0 {
        scenario.fingers.radius
    } else {
        scenario.physics.finger_radius.unwrap_or(0.01 * size)
    };
    if quick {
        quicken(&mut scenario);
    }
    let run = Run {
        name: &name,
        scenario: &scenario,
        shard,
        rec,
    };
    let (validation, outline) = match object {
        Object::Planar(o) => {
            let s = solve_planar(&o, r, &scenario.solver).map_err(|e| bad(e.to_string()))?;
            let pieces = plane::convex_pieces(&o).map_err(|e| bad(e.to_string()))?;
            let engine =
                sim2::RapierEngine::new(&pieces, o.bounds(), r, scenario.physics).map_err(bad)?;
            (
                run.trials(&s, &engine, &|| Scene::planar(&s, r))
                    .map_err(bad)?,
                outline_2d(&o),
            )
        }
        Object::Spatial(o, _) => {
            let s = solve_spatial(&o, r, &scenario.solver).map_err(|e| bad(e.to_string()))?;
            let pieces = space::convex_pieces(&o);
            let engine =
                sim3::RapierEngine::new(&pieces, o.bounds(), r, scenario.physics).map_err(bad)?;
            (
                run.trials(&s, &engine, &|| Scene::spatial(&s, r))
                    .map_err(bad)?,
                outline_3d(&o),
            )
        }
    };
    write_report(&validation, &out_dir.join(&name), Some(&outline))?;
    Ok(validation)
}

/// One scenario's validation, in either dimension.
struct Run<'a> {
    name: &'a str,
    scenario: &'a Scenario,
    shard: Option<Shard>,
    rec: &'a RecordTo,
}

impl Run<'_> {
    /// Plans and runs the trials with a progress bar, then records the
    /// chosen trials.
    fn trials<const D: usize, O: Sync, F: FreeSpace<D>, E: Engine<D>>(
        &self,
        s: &Solution<D, O, F>,
        engine: &E,
        scene: &dyn Fn() -> Scene,
    ) -> Result<Validation, String> {
        let sc = self.scenario;
        let (_, trials) = plan(&s.map, &sc.trials).map_err(|e| e.to_string())?;
        let bar = progress_bar(
            trials
                .iter()
                .filter(|x| self.shard.is_none_or(|s| s.holds(x.index)))
                .count(),
            self.name,
        );
        let mut v = validate(
            self.name,
            s,
            engine,
            &sc.physics,
            &sc.trials,
            &sc.expect,
            self.shard,
            &|| bar.inc(1),
        )
        .map_err(|e| e.to_string())?;
        bar.finish_and_clear();
        let selection = self.rec.selection.unwrap_or(sc.trials.record);
        if selection == Selection::Off {
            return Ok(v);
        }
        let traces = record_traces(s, engine, &v, selection);
        let scene = scene();
        let run = match self.shard {
            Some(sh) => format!("seed-{}-shard-{}-of-{}", sc.trials.seed, sh.index, sh.count),
            None => format!("seed-{}", sc.trials.seed),
        };
        let base = self.rec.dir.join(self.name).join(&run);
        let failure = |e: Failure| e.message;
        match &self.rec.connect {
            Some(url) => {
                let builder =
                    rerun::RecordingStreamBuilder::new("cagecheck").recording_name(self.name);
                let stream = if url.is_empty() {
                    builder.connect_grpc()
                } else {
                    builder.connect_grpc_opts(url.clone())
                }
                .map_err(|e| format!("--connect: {e}"))?;
                record::rerun::log(&stream, &scene, &traces).map_err(|e| e.to_string())?;
                stream
                    .flush_blocking()
                    .map_err(|e| format!("--connect: {e}"))?;
            }
            None => {
                let rrd =
                    record::rerun::rrd(self.name, &scene, &traces).map_err(|e| e.to_string())?;
                let file = base.with_extension("rrd");
                write_atomic(&file, &rrd).map_err(failure)?;
                v.recordings.push(file.display().to_string());
            }
        }
        if let Some(t) = traces
            .iter()
            .find(|t| matches!(t.outcome, cagecheck::sim::Outcome::Escaped { .. }))
            .or(traces.first())
        {
            let file = base.with_extension("svg");
            write_atomic(
                &file,
                cagecheck::validation::report::trace_svg(&scene, t).as_bytes(),
            )
            .map_err(failure)?;
        }
        let bytes = record::mcap::mcap(&scene, &traces).map_err(|e| e.to_string())?;
        let file = base.with_extension("mcap");
        write_atomic(&file, &bytes).map_err(failure)?;
        v.recordings.push(file.display().to_string());
        Ok(v)
    }
}

/// `--quick`: one trial per placement and mode, few placements, short trials.
fn quicken(s: &mut Scenario) {
    s.trials.per_placement = 1;
    s.trials.uniform = s.trials.uniform.min(4);
    s.trials.sweep = s.trials.sweep.min(4);
    s.physics.duration = s.physics.duration.min(1.5);
}

fn write_report(
    v: &Validation,
    dir: &Path,
    outline: Option<&[[[f64; 2]; 2]]>,
) -> Result<(), Failure> {
    let json = serde_json::to_string_pretty(v).map_err(|e| Failure {
        code: 1,
        message: format!("cannot encode the report: {e}"),
    })?;
    write_atomic(&dir.join("report.json"), json.as_bytes())?;
    let mut links = vec![("escape rate against d/δ*", "escape-rate.svg".to_string())];
    for r in &v.recordings {
        let abs = std::path::absolute(r).unwrap_or_else(|_| PathBuf::from(r));
        links.push(("recording", abs.display().to_string()));
    }
    write_atomic(&dir.join("escape-rate.svg"), escape_rate_svg(v).as_bytes())?;
    if let Some(o) = outline {
        write_atomic(&dir.join("placements.svg"), placements_svg(v, o).as_bytes())?;
        links.push(("tested placements", "placements.svg".to_string()));
    }
    let links: Vec<(&str, &str)> = links.iter().map(|(a, b)| (*a, b.as_str())).collect();
    write_atomic(&dir.join("report.md"), markdown(v, &links).as_bytes())
}

fn screen(v: &Validation, dir: &Path) -> String {
    let s = &v.summary;
    let mut line = format!(
        "{:<28} {:>6} trials  {:>3} violations  {:>5} confirmed  {:>5} unconfirmed  {:>4.1}% invalid  {:>7.1} trials/s  {}",
        v.scenario,
        s.trials,
        s.violations.len(),
        s.confirmed_by_escape + s.confirmed_by_replay,
        s.unconfirmed,
        100.0 * s.invalid_share,
        v.timings.trials_per_second,
        if v.failures.is_empty() { "ok".to_string() } else { format!("FAIL: {}", v.failures.join("; ")) }
    );
    for c in s
        .cage_sets
        .iter()
        .filter(|c| c.critical_distance.is_some())
        .take(4)
    {
        line += &format!(
            "\n    set {:<3} δ* {:>9}  smallest escape {:>6} δ*  largest hold {:>6} δ*",
            c.id,
            c.critical_distance
                .map_or("∞".into(), |d| format!("{d:.4}")),
            c.min_escaped_ratio
                .map_or("–".into(), |r| format!("{r:.3}")),
            c.max_held_ratio.map_or("–".into(), |r| format!("{r:.3}"))
        );
    }
    line += &format!("\n    report: {}", dir.join("report.md").display());
    line
}

fn main() {
    cli::run(|| {
        let args = Args::parse();
        if let Some(Command::Merge { reports, out }) = args.command {
            let parts = reports
                .iter()
                .map(|p| {
                    let text = std::fs::read_to_string(p).map_err(|e| {
                        Failure::input(format!("{}: cannot read: {e}", p.display()))
                    })?;
                    serde_json::from_str::<Validation>(&text).map_err(|e| {
                        Failure::input(format!("{}: not a validation report: {e}", p.display()))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            let merged = merge(parts).map_err(|e| Failure::input(e.to_string()))?;
            let dir = out.parent().map(Path::to_path_buf).unwrap_or_default();
            let json = serde_json::to_string_pretty(&merged).map_err(|e| Failure {
                code: 1,
                message: e.to_string(),
            })?;
            write_atomic(&out, json.as_bytes())?;
            write_atomic(&dir.join("report.md"), markdown(&merged, &[]).as_bytes())?;
            println!("{}", screen(&merged, &dir));
            if !merged.failures.is_empty() {
                std::process::exit(1);
            }
            return Ok(());
        }
        let shard = args
            .shard
            .as_deref()
            .map(Shard::parse)
            .transpose()
            .map_err(|e| Failure::input(format!("--shard: {e}")))?;
        let files = scenario_files(&args.scenarios)?;
        let rec = RecordTo {
            selection: args.record.as_deref().map(|w| match w {
                "all" => Selection::All,
                "off" => Selection::Off,
                _ => Selection::Default,
            }),
            dir: args.recordings.clone(),
            connect: args.connect.clone(),
        };
        let mut failed = false;
        for f in &files {
            let v = run_scenario(f, &args.out, shard, args.quick, &rec)?;
            println!("{}", screen(&v, &args.out.join(&v.scenario)));
            failed |= !v.failures.is_empty();
        }
        if failed {
            std::process::exit(1);
        }
        Ok(())
    });
}
