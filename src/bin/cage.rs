//! `cage`: solve a scenario, query placements, print escape paths.

mod cli;

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use clap::{Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

use cagecheck::cage::{CageOrder, PathError, Placement};
use cagecheck::fixed::{self, FixedPathError, FixedPathOptions};
use cagecheck::free_space::FreeSpace;
use cagecheck::geometry::MAX_COORDINATE;
use cagecheck::object::Object;
use cagecheck::report::{decimals, json, obj, svg, Listing};
use cagecheck::solve::{
    solve_planar_with_progress, solve_spatial_with_progress, PlanarSolution, Progress, Solution,
    SpatialSolution,
};
use cagecheck::stretch::StretchPathError;
use cli::{count, load_object, pass_prefix, stage_running, stage_started, Failure};

#[derive(Parser)]
#[command(
    name = "cage",
    version,
    about = "Every two-finger squeezing cage of a polygon or polyhedron, exactly"
)]
struct Args {
    #[command(subcommand)]
    command: Command,
    /// Refuse a mesh that needs repair (open, non-manifold, self-intersecting,
    /// degenerate faces...) instead of repairing it.
    #[arg(long, global = true)]
    strict: bool,
    /// The most memory a solve may take, in GB (overrides `[solver]
    /// memory_limit_gb`, 4 by default): a polyhedron that would need more
    /// is solved on nested approximations, a polygon is refused.
    #[arg(long, global = true, value_name = "GB", allow_hyphen_values = true)]
    memory_limit_gb: Option<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Report every squeezing cage set with its critical distance.
    Solve {
        scenario: PathBuf,
        /// Print one JSON object instead of a summary.
        #[arg(long)]
        json: bool,
        /// Planar scenarios: draw the object, cells, portals and cage sets to this SVG file.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// Polyhedral scenarios: write the object, cells and cage-set grasps to this OBJ file.
        #[arg(long, value_name = "FILE")]
        obj: Option<PathBuf>,
        /// Also print notes on repairs made to the input (such as a flipped mesh).
        #[arg(long, short)]
        verbose: bool,
        /// Order of the cage sets and stretching sets: `critical` (strongest
        /// first, the ids' order) or `depth` (deepest first: δ* minus the
        /// tightest separation, the widest separation minus σ*).
        #[arg(long, value_enum, default_value_t = Sort::Critical)]
        sort: Sort,
        /// Hide cage sets and stretching sets shallower than F × the object's
        /// size in the summary and the picture; the JSON keeps every set and
        /// marks them.
        #[arg(long, value_name = "F", allow_hyphen_values = true)]
        min_depth: Option<String>,
        /// Polyhedral scenarios: solve on nested inner and outer
        /// approximations of at most K triangles each (the answer from the
        /// inner one, a bracket per cage set from the outer one); overrides
        /// `[solver] simplify`.
        #[arg(long, value_name = "K", allow_hyphen_values = true)]
        simplify: Option<String>,
    },
    /// Answer placements read from a file (`ax ay bx by`, or `ax ay az bx by bz`
    /// for polyhedra, per line) as JSON Lines.
    Query {
        scenario: PathBuf,
        /// The placements, one per line (`#` starts a comment); each answer
        /// is a JSON object on its own line, in order.
        #[arg(long, value_name = "FILE")]
        placements: PathBuf,
    },
    /// Print the escape path of one placement.
    Path {
        scenario: PathBuf,
        /// Finger a, as X,Y (or X,Y,Z).
        #[arg(long, value_name = "X,Y[,Z]", allow_hyphen_values = true)]
        a: String,
        /// Finger b, as X,Y (or X,Y,Z).
        #[arg(long, value_name = "X,Y[,Z]", allow_hyphen_values = true)]
        b: String,
        /// Print the path (or why there is none) as one JSON object.
        #[arg(long)]
        json: bool,
        /// A stretching escape path instead: separation never below the
        /// placement's stretching critical distance.
        #[arg(long, conflicts_with = "fixed")]
        stretch: bool,
        /// A fixed-separation escape path instead (fingers held at their
        /// separation), searched for by a sampling planner when the
        /// placement is neither a squeezing nor a stretching cage.
        #[arg(long)]
        fixed: bool,
        /// With --fixed: the most samples the planner draws.
        #[arg(long, value_name = "N", default_value_t = FixedPathOptions::default().max_samples, requires = "fixed")]
        samples: usize,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum Sort {
    Critical,
    Depth,
}

/// `--sort` and `--min-depth` as a [`Listing`]; a bad value is bad input.
fn listing(sort: Sort, min_depth: Option<&str>) -> Result<Listing, Failure> {
    let min_depth = min_depth
        .map(|text| {
            text.trim()
                .parse::<f64>()
                .map_err(|_| Failure::input(format!("--min-depth {text}: not a number")))
        })
        .transpose()?;
    let listing = Listing {
        order: match sort {
            Sort::Critical => CageOrder::CriticalDistance,
            Sort::Depth => CageOrder::Depth,
        },
        min_depth,
    };
    listing
        .check()
        .map_err(|e| Failure::input(format!("--min-depth {}: {e}", min_depth.unwrap_or(e.0))))?;
    Ok(listing)
}

/// The solver's progress on a terminal (stderr only, and only when it is a
/// terminal): the running stage with its work and time, and the rate of the
/// last stage finished.
struct SolveProgress {
    bar: Option<ProgressBar>,
    last: Mutex<String>,
}

impl SolveProgress {
    fn new() -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new_spinner();
            if let Ok(style) = ProgressStyle::with_template("{spinner} {elapsed:>4} {wide_msg}") {
                bar.set_style(style);
            }
            bar.enable_steady_tick(std::time::Duration::from_millis(120));
            bar
        });
        SolveProgress {
            bar,
            last: Mutex::new(String::new()),
        }
    }

    /// Shows the object being read, and a mesh checked and repaired, before
    /// the solve's stages start.
    fn loading(&self) {
        if let Some(bar) = &self.bar {
            bar.set_message("reading and checking the object");
        }
    }

    fn show(&self, p: Progress) {
        let Some(bar) = &self.bar else {
            return;
        };
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        match p {
            Progress::Started { pass, stage, work } => {
                let done = if last.is_empty() {
                    String::new()
                } else {
                    format!(" · {last}")
                };
                bar.set_message(format!("{}{done}", stage_started(pass, stage, work)));
            }
            Progress::Running { pass, stage, count } => {
                let done = if last.is_empty() {
                    String::new()
                } else {
                    format!(" · {last}")
                };
                bar.set_message(format!("{}{done}", stage_running(pass, stage, count)));
            }
            Progress::Finished {
                pass,
                stage,
                elapsed,
                count: n,
            } => {
                let secs = elapsed.as_secs_f64();
                *last = match (n, stage.unit()) {
                    (Some(n), Some(unit)) if secs > 0.0 => format!(
                        "{}{}: {} {unit} in {secs:.2} s, {} {unit}/s",
                        pass_prefix(pass),
                        stage.name(),
                        count(n as f64),
                        count(n as f64 / secs)
                    ),
                    _ => format!("{}{}: {secs:.2} s", pass_prefix(pass), stage.name()),
                };
            }
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

enum Solved {
    Planar(Box<PlanarSolution>),
    Spatial(Box<SpatialSolution>),
}

/// `--memory-limit-gb GB`: a positive number; a bad value is bad input.
fn memory_limit(text: &str) -> Result<f64, Failure> {
    let gb = text
        .trim()
        .parse::<f64>()
        .map_err(|_| Failure::input(format!("--memory-limit-gb {text}: not a number")))?;
    let options = cagecheck::solve::SolverOptions {
        memory_limit_gb: gb,
        ..Default::default()
    };
    options
        .check()
        .map_err(|e| Failure::input(format!("--memory-limit-gb {text}: {}", e.why)))?;
    Ok(gb)
}

/// `--simplify K`: a whole number of at least 12; a bad value is bad input.
fn simplify_budget(text: &str) -> Result<usize, Failure> {
    let k = text.trim().parse::<usize>().map_err(|_| {
        Failure::input(format!(
            "--simplify {text}: not a whole number of triangles"
        ))
    })?;
    let options = cagecheck::solve::SolverOptions {
        simplify: Some(k),
        ..Default::default()
    };
    options
        .check()
        .map_err(|e| Failure::input(format!("--simplify {text}: {}", e.why)))?;
    Ok(k)
}

/// Solves a scenario (with `simplify` and `memory_limit_gb` overriding its
/// `[solver]` keys), showing progress on a terminal.
fn solve(
    path: &Path,
    strict: bool,
    simplify: Option<usize>,
    memory_limit_gb: Option<f64>,
) -> Result<(Solved, Vec<String>), Failure> {
    let progress = SolveProgress::new();
    progress.loading();
    let loaded = load_object(path, strict);
    if loaded.is_err() {
        progress.finish();
    }
    let (scenario, object) = loaded?;
    let bad = |e: cagecheck::solve::SolveError| Failure::input(format!("{}: {e}", path.display()));
    let hook = |p| progress.show(p);
    let mut options = scenario.solver;
    if simplify.is_some() {
        options.simplify = simplify;
    }
    if let Some(gb) = memory_limit_gb {
        options.memory_limit_gb = gb;
    }
    let (r, options) = (scenario.fingers.radius, &options);
    let solved = match object {
        Object::Planar(o) => solve_planar_with_progress(&o, r, options, &hook)
            .map(|s| (Solved::Planar(s.into()), Vec::new())),
        Object::Spatial(o, notes) => solve_spatial_with_progress(&o, r, options, &hook)
            .map(|s| (Solved::Spatial(s.into()), notes)),
    };
    progress.finish();
    solved.map_err(bad)
}

/// Lengths as printed, with [`decimals`] for the problem's size.
#[derive(Clone, Copy)]
struct Figures(usize);

impl Figures {
    fn for_size(size: f64) -> Self {
        Figures(decimals(size))
    }

    /// For a solution's box.
    fn of<const D: usize, O, F: FreeSpace<D>>(s: &Solution<D, O, F>) -> Self {
        Self::for_size(s.map.space().bounds().longest_side())
    }

    fn length(self, d: f64) -> String {
        format!("{d:.0$}", self.0)
    }

    /// A length, or `inf`.
    fn distance(self, d: f64) -> String {
        if d.is_finite() {
            self.length(d)
        } else {
            "inf".into()
        }
    }

    /// σ* as printed: a number, or `-inf` for a finger shut in.
    fn stretch(self, sigma: f64) -> String {
        if sigma.is_finite() {
            self.length(sigma)
        } else {
            "-inf".into()
        }
    }

    fn point<const D: usize>(self, p: [f64; D]) -> String {
        let parts: Vec<String> = p.iter().map(|&c| self.length(c)).collect();
        format!("({})", parts.join(", "))
    }
}

/// The human summary: sizes, the cage sets the listing shows (in its
/// order; `size` is the object's, for `min_depth`), timings.
fn summary<const D: usize, O, F: FreeSpace<D>>(
    path: &Path,
    object: &str,
    space: &str,
    s: &Solution<D, O, F>,
    listing: &Listing,
    size: f64,
) -> String {
    let graph = s.map.graph();
    let fig = Figures::for_size(size);
    let sets = s.map.cage_sets();
    let shown = listing.shown(sets, size);
    let hidden = match listing.min_depth {
        Some(f) => format!(
            " ({} shallower than {f} × size = {} hidden)",
            sets.len() - shown.len(),
            fig.length(listing.threshold(size))
        ),
        None => String::new(),
    };
    let mut out = format!(
        "{}\nobject: {object}, finger radius {}\nfree space: {} cells, {} portals ({space})\ngraph: {} nodes, {} edges\ncage sets: {}{hidden}\n",
        path.display(),
        s.radius,
        s.map.space().cell_count(),
        s.map.space().portals().len(),
        graph.node_count(),
        graph.edge_count(),
        sets.len()
    );
    for set in shown {
        let t = &set.tightest;
        let bracket = s.brackets.as_ref().map_or(String::new(), |b| {
            let b = b[set.id];
            format!(
                "  bracket [{}, {}]",
                fig.distance(b.lower),
                b.upper.map_or("?".into(), |u| fig.distance(u))
            )
        });
        out += &format!(
            "  #{:<3} critical distance {}{bracket}  depth {}  tightest a={} b={} separation {}  {} nodes\n",
            set.id,
            fig.distance(set.critical_distance),
            fig.distance(set.depth()),
            fig.point(t.a),
            fig.point(t.b),
            fig.length(t.separation()),
            set.nodes.len()
        );
    }
    out += &stretch_summary(s, listing, size);
    let t = &s.timings;
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    out += &format!(
        "timings: {}grow {:.2} ms, decompose {:.2} ms, preprocess {:.2} ms, search {:.2} ms, cage sets {:.2} ms, total {:.2} ms\n",
        if t.simplify.is_zero() {
            String::new()
        } else {
            format!("simplify {:.2} ms, ", ms(t.simplify))
        },
        ms(t.grow),
        ms(t.decompose),
        ms(t.preprocess),
        ms(t.search),
        ms(t.report),
        ms(t.total())
    );
    out
}

/// The simplification's lines: the budget, then each approximation's level,
/// boxes, triangles and volume against the object's.
fn simplification(x: &cagecheck::object::simplify::Simplification, object_volume: f64) -> String {
    let side = |name: &str, a: &cagecheck::object::simplify::Approximation| {
        format!(
            "  {name}: level {} (cell side {:.6}), {} boxes, {} triangles, volume {:.6}\n",
            a.level,
            a.cell_side,
            a.boxes,
            a.triangles(),
            a.object.volume()
        )
    };
    format!(
        "simplified to at most {} triangles (object volume {object_volume:.6}; the answer is the inner one's, brackets from the outer):\n{}{}",
        x.budget,
        side("inner", &x.inner),
        side("outer", &x.outer)
    )
}

/// The stretching sets the listing shows, one line each, after their
/// count (and how many are hidden) and the search time.
fn stretch_summary<const D: usize, O, F: FreeSpace<D>>(
    s: &Solution<D, O, F>,
    listing: &Listing,
    size: f64,
) -> String {
    let fig = Figures::for_size(size);
    let sets = s.stretch.stretching_sets();
    let shown = listing.shown(sets, size);
    let hidden = match listing.min_depth {
        Some(_) => format!(", {} shallower hidden", sets.len() - shown.len()),
        None => String::new(),
    };
    let mut out = format!(
        "stretching sets: {} ({:.2} ms, {} refined nodes, {} leaving at their peaks{hidden})\n",
        sets.len(),
        s.timings.stretch.as_secs_f64() * 1e3,
        s.stretch.stats().refined_nodes,
        s.stretch.stats().leaving_nodes
    );
    for set in shown {
        let w = &set.widest;
        let sigma = fig.stretch(set.critical_distance);
        out += &format!(
            "  s{:<3} stretching critical distance {sigma}  depth {}  widest a={} b={} separation {}  {} nodes\n",
            set.id,
            fig.distance(set.depth()),
            fig.point(w.a),
            fig.point(w.b),
            fig.length(w.separation()),
            set.nodes.len()
        );
    }
    out
}

/// Parses `count` numbers within ±[`MAX_COORDINATE`] separated by commas and/or white space.
fn numbers(text: &str, count: usize) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = text
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|p| !p.is_empty())
        .collect();
    if parts.len() != count {
        return Err(format!("expected {count} numbers, found {}", parts.len()));
    }
    parts
        .iter()
        .map(|p| match p.parse::<f64>() {
            Ok(x) if x.abs() <= MAX_COORDINATE => Ok(x),
            Ok(x) if x.is_finite() => Err(format!(
                "`{p}` lies beyond ±1e100, too far out for the geometry's products"
            )),
            Ok(_) => Err(format!("`{p}` is not a finite number")),
            Err(_) => Err(format!("`{p}` is not a number")),
        })
        .collect()
}

fn point<const D: usize>(text: &str, flag: &str) -> Result<[f64; D], Failure> {
    let names = ["X", "Y", "Z"];
    let v = numbers(text, D)
        .map_err(|e| Failure::input(format!("--{flag} {text}: {e} ({})", names[..D].join(","))))?;
    Ok(std::array::from_fn(|i| v[i]))
}

fn query<const D: usize, O, F: FreeSpace<D>>(
    s: &Solution<D, O, F>,
    placements: &Path,
    out: &mut impl Write,
) -> Result<(), Failure> {
    let text = std::fs::read_to_string(placements)
        .map_err(|e| Failure::input(format!("{}: cannot read: {e}", placements.display())))?;
    let fields = if D == 2 {
        "ax ay bx by"
    } else {
        "ax ay az bx by bz"
    };
    let mut xs: Vec<Placement<D>> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let body = line.split('#').next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        let v = numbers(body, 2 * D).map_err(|e| {
            Failure::input(format!(
                "{}:{}: {e} ({fields})",
                placements.display(),
                n + 1
            ))
        })?;
        xs.push(Placement {
            a: std::array::from_fn(|i| v[i]),
            b: std::array::from_fn(|i| v[D + i]),
        });
    }
    for x in &xs {
        let answers = s
            .map
            .query(x)
            .and_then(|a| Ok((a, s.stretch.query(s.map.space(), x)?)));
        let line = match answers {
            Ok((a, t)) => json::answer_with_stretch(&a, &t),
            Err(e) => serde_json::json!({ "error": e.to_string() }),
        };
        writeln!(out, "{line}").map_err(Failure::stdout)?;
    }
    Ok(())
}

/// The placement of `--a` and `--b`.
fn placement<const D: usize>(a: &str, b: &str) -> Result<Placement<D>, Failure> {
    Ok(Placement {
        a: point::<D>(a, "a")?,
        b: point::<D>(b, "b")?,
    })
}

fn path<const D: usize, O, F: FreeSpace<D>>(
    s: &Solution<D, O, F>,
    a: &str,
    b: &str,
    as_json: bool,
    out: &mut impl Write,
) -> Result<(), Failure> {
    let x = placement::<D>(a, b)?;
    let p = match s.map.escape_path(&x) {
        Ok(p) => p,
        Err(PathError::ShutIn { fingers }) => {
            // An answer, not bad input: caged at every separation.
            let text = if as_json {
                json::shut_in(&fingers).to_string()
            } else {
                format!(
                    "{}; the placement is caged at every separation",
                    PathError::ShutIn { fingers }
                )
            };
            writeln!(out, "{text}").map_err(Failure::stdout)?;
            return Ok(());
        }
        Err(e) => {
            return Err(Failure::input(format!("placement a=({a}) b=({b}): {e}")));
        }
    };
    let fig = Figures::of(s);
    let header = format!(
        "escape path: {} waypoints, largest separation {}",
        p.waypoints.len(),
        fig.length(p.max_separation)
    );
    print_path(
        as_json.then(|| json::escape_path(&p)),
        &header,
        &p.waypoints,
        fig,
        out,
    )
}

/// Prints a path: its JSON when given, else its header line and waypoints.
fn print_path<const D: usize>(
    as_json: Option<serde_json::Value>,
    header: &str,
    w: &[Placement<D>],
    fig: Figures,
    out: &mut impl Write,
) -> Result<(), Failure> {
    match as_json {
        Some(v) => writeln!(out, "{v}").map_err(Failure::stdout),
        None => {
            writeln!(out, "{header}").map_err(Failure::stdout)?;
            waypoints(w, fig, out)
        }
    }
}

/// Prints an escape path's waypoints, one per line.
fn waypoints<const D: usize>(
    w: &[Placement<D>],
    fig: Figures,
    out: &mut impl Write,
) -> Result<(), Failure> {
    for (k, w) in w.iter().enumerate() {
        writeln!(
            out,
            "  {k:>3}  a={}  b={}  separation {}",
            fig.point(w.a),
            fig.point(w.b),
            fig.length(w.separation())
        )
        .map_err(Failure::stdout)?;
    }
    Ok(())
}

/// Prints the stretching escape path of one placement.
fn stretch_path<const D: usize, O, F: FreeSpace<D>>(
    s: &Solution<D, O, F>,
    a: &str,
    b: &str,
    as_json: bool,
    out: &mut impl Write,
) -> Result<(), Failure> {
    let x = placement::<D>(a, b)?;
    let p = match s.stretch.escape_path(s.map.space(), &x) {
        Ok(p) => p,
        Err(StretchPathError::ShutIn { fingers }) => {
            // An answer, not bad input: stretch-caged at every separation.
            let text = if as_json {
                json::stretch_shut_in(&fingers).to_string()
            } else {
                format!(
                    "{}; the placement is stretch-caged at every separation",
                    StretchPathError::ShutIn { fingers }
                )
            };
            writeln!(out, "{text}").map_err(Failure::stdout)?;
            return Ok(());
        }
        Err(e) => return Err(Failure::input(format!("placement a=({a}) b=({b}): {e}"))),
    };
    let fig = Figures::of(s);
    let header = format!(
        "stretching escape path: {} waypoints, least separation {}",
        p.waypoints.len(),
        fig.length(p.min_separation)
    );
    print_path(
        as_json.then(|| json::stretch_path(&p)),
        &header,
        &p.waypoints,
        fig,
        out,
    )
}

/// Prints a fixed-separation escape path of one placement, or why there is
/// none: a squeezing or stretching cage (an answer, exit 0), or a search
/// that found nothing in its samples (exit 1).
fn fixed_path<const D: usize, O, F: FreeSpace<D>>(
    s: &Solution<D, O, F>,
    a: &str,
    b: &str,
    samples: usize,
    as_json: bool,
    out: &mut impl Write,
) -> Result<(), Failure> {
    let x = placement::<D>(a, b)?;
    let bad = |e: &dyn std::fmt::Display| Failure::input(format!("placement a=({a}) b=({b}): {e}"));
    let fig = Figures::of(s);
    let squeeze = s.map.query(&x).map_err(|e| bad(&e))?;
    let stretch = s.stretch.query(s.map.space(), &x).map_err(|e| bad(&e))?;
    if squeeze.caged || stretch.caged {
        let text = if as_json {
            json::fixed_caged(&squeeze, &stretch).to_string()
        } else if squeeze.caged {
            format!(
                "no fixed-separation escape: a squeezing cage (separation {} < δ* {}), so caged at the fixed separation",
                fig.length(squeeze.separation),
                fig.distance(squeeze.node_critical_distance)
            )
        } else {
            format!(
                "no fixed-separation escape: a stretching cage (separation {} > σ* {}), so caged at the fixed separation",
                fig.length(stretch.separation),
                fig.stretch(stretch.node_critical_distance)
            )
        };
        writeln!(out, "{text}").map_err(Failure::stdout)?;
        return Ok(());
    }
    let options = FixedPathOptions {
        max_samples: samples,
        ..FixedPathOptions::default()
    };
    let p = match fixed::guided_escape_path(&s.map, &s.stretch, &x, &options) {
        Ok(p) => p,
        Err(e @ FixedPathError::NotFound { .. }) => {
            return Err(Failure::output(format!(
                "placement a=({a}) b=({b}) is neither a squeezing nor a stretching cage, so a fixed-separation escape exists, but {e}; try more --samples"
            )));
        }
        Err(e) => return Err(bad(&e)),
    };
    let header = format!(
        "fixed-separation escape path: {} waypoints, separation {} ({} samples)",
        p.waypoints.len(),
        fig.length(p.separation),
        p.samples
    );
    print_path(
        as_json.then(|| json::fixed_path(&p)),
        &header,
        &p.waypoints,
        fig,
        out,
    )
}

fn main() -> ExitCode {
    cli::exit(run(Args::parse()))
}

fn run(args: Args) -> Result<ExitCode, Failure> {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let limit = args
        .memory_limit_gb
        .as_deref()
        .map(memory_limit)
        .transpose()?;
    match args.command {
        Command::Solve {
            scenario,
            json: as_json,
            svg: picture,
            obj: mesh,
            verbose,
            sort,
            min_depth,
            simplify,
        } => {
            let listing = listing(sort, min_depth.as_deref())?;
            let budget = simplify.as_deref().map(simplify_budget).transpose()?;
            let (s, notes) = solve(&scenario, args.strict, budget, limit)?;
            if verbose {
                for n in &notes {
                    eprintln!("note: {n}");
                }
            }
            match &s {
                Solved::Planar(s) => {
                    if mesh.is_some() {
                        return Err(Failure::input(
                            "--obj is for polyhedral scenarios; use --svg",
                        ));
                    }
                    if as_json {
                        writeln!(out, "{}", json::planar_listed_text(s, &listing))
                            .map_err(Failure::stdout)?;
                    } else {
                        let st = s.map.space().stats();
                        let object = format!(
                            "{} vertices in {} rings",
                            s.object.vertex_count(),
                            s.object.rings().len()
                        );
                        let space =
                            format!("{} triangles, {} components", st.triangles, st.components);
                        let size = s.object.bounds().longest_side();
                        write!(
                            out,
                            "{}",
                            summary(&scenario, &object, &space, s, &listing, size)
                        )
                        .map_err(Failure::stdout)?;
                    }
                    if let Some(file) = picture {
                        cli::write_atomic(&file, svg::planar(s, &listing).as_bytes())?;
                    }
                }
                Solved::Spatial(s) => {
                    if picture.is_some() {
                        return Err(Failure::input("--svg is for planar scenarios; use --obj"));
                    }
                    if as_json {
                        writeln!(out, "{}", json::spatial_listed_text(s, &listing))
                            .map_err(Failure::stdout)?;
                    } else {
                        let st = s.map.space().stats();
                        let object = format!(
                            "{} vertices, {} triangles, {} reflex edges",
                            s.object.vertices().len(),
                            s.object.triangles().len(),
                            s.object.reflex_edge_count()
                        );
                        let space = format!(
                            "{} facet planes, {} partition leaves, {} components",
                            st.planes, st.leaves, st.components
                        );
                        let size = s.object.bounds().longest_side();
                        write!(
                            out,
                            "{}",
                            summary(&scenario, &object, &space, s, &listing, size)
                        )
                        .map_err(Failure::stdout)?;
                        for line in s.object.repairs().lines() {
                            writeln!(out, "repaired: {line}").map_err(Failure::stdout)?;
                        }
                        if let Some(e) = &s.over_memory {
                            writeln!(
                                out,
                                "the exact solve would need {e}: solved on nested approximations instead (raise memory_limit_gb to solve exactly)"
                            )
                            .map_err(Failure::stdout)?;
                        }
                        if let Some(x) = &s.simplification {
                            write!(out, "{}", simplification(x, s.object.volume()))
                                .map_err(Failure::stdout)?;
                        }
                    }
                    if let Some(file) = mesh {
                        cli::write_atomic(&file, obj::spatial(s, &listing).as_bytes())?;
                    }
                }
            }
        }
        Command::Query {
            scenario,
            placements,
        } => {
            // Read the placements before the (possibly long) solve.
            std::fs::metadata(&placements).map_err(|e| {
                Failure::input(format!("{}: cannot read: {e}", placements.display()))
            })?;
            match solve(&scenario, args.strict, None, limit)?.0 {
                Solved::Planar(s) => query(&s, &placements, &mut out)?,
                Solved::Spatial(s) => query(&s, &placements, &mut out)?,
            }
        }
        Command::Path {
            scenario,
            a,
            b,
            json: as_json,
            stretch,
            fixed,
            samples,
        } => match (
            solve(&scenario, args.strict, None, limit)?.0,
            stretch,
            fixed,
        ) {
            (Solved::Planar(s), false, false) => path(&s, &a, &b, as_json, &mut out)?,
            (Solved::Spatial(s), false, false) => path(&s, &a, &b, as_json, &mut out)?,
            (Solved::Planar(s), true, _) => stretch_path(&s, &a, &b, as_json, &mut out)?,
            (Solved::Spatial(s), true, _) => stretch_path(&s, &a, &b, as_json, &mut out)?,
            (Solved::Planar(s), false, true) => fixed_path(&s, &a, &b, samples, as_json, &mut out)?,
            (Solved::Spatial(s), false, true) => {
                fixed_path(&s, &a, &b, samples, as_json, &mut out)?
            }
        },
    }
    Ok(ExitCode::SUCCESS)
}
