//! `cage`: solve a scenario, query placements, print escape paths.

mod cli;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use cagecheck::cage::Placement;
use cagecheck::free_space::FreeSpace;
use cagecheck::object::Object;
use cagecheck::report::{json, obj, svg};
use cagecheck::solve::{solve_planar, solve_spatial, PlanarSolution, Solution, SpatialSolution};
use cli::{load_object, Failure};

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
    },
    /// Answer placements read from a file (`ax ay bx by`, or `ax ay az bx by bz`
    /// for polyhedra, per line) as JSON Lines.
    Query {
        scenario: PathBuf,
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
        #[arg(long)]
        json: bool,
    },
}

enum Solved {
    Planar(Box<PlanarSolution>),
    Spatial(Box<SpatialSolution>),
}

fn solve(path: &Path, strict: bool) -> Result<(Solved, Vec<String>), Failure> {
    let (scenario, object) = load_object(path, strict)?;
    let bad = |e: cagecheck::solve::SolveError| Failure::input(format!("{}: {e}", path.display()));
    match object {
        Object::Planar(o) => Ok((
            Solved::Planar(
                solve_planar(&o, scenario.fingers.radius, &scenario.solver)
                    .map_err(bad)?
                    .into(),
            ),
            Vec::new(),
        )),
        Object::Spatial(o, notes) => Ok((
            Solved::Spatial(
                solve_spatial(&o, scenario.fingers.radius, &scenario.solver)
                    .map_err(bad)?
                    .into(),
            ),
            notes,
        )),
    }
}

fn fmt_distance(d: f64) -> String {
    if d.is_finite() {
        format!("{d:.6}")
    } else {
        "inf".into()
    }
}

fn fmt_point<const D: usize>(p: [f64; D]) -> String {
    let parts: Vec<String> = p.iter().map(|c| format!("{c:.6}")).collect();
    format!("({})", parts.join(", "))
}

fn summary<const D: usize, O, F: FreeSpace<D>>(
    path: &Path,
    object: &str,
    space: &str,
    s: &Solution<D, O, F>,
) -> String {
    let graph = s.map.graph();
    let mut out = format!(
        "{}\nobject: {object}, finger radius {}\nfree space: {} cells, {} portals ({space})\ngraph: {} nodes, {} edges\ncage sets: {}\n",
        path.display(),
        s.radius,
        s.map.space().cell_count(),
        s.map.space().portals().len(),
        graph.node_count(),
        graph.edge_count(),
        s.map.cage_sets().len()
    );
    for set in s.map.cage_sets() {
        let t = &set.tightest;
        let bracket = s.brackets.as_ref().map_or(String::new(), |b| {
            let b = b[set.id];
            format!(
                "  bracket [{}, {}]",
                fmt_distance(b.lower),
                b.upper.map_or("?".into(), fmt_distance)
            )
        });
        out += &format!(
            "  #{:<3} critical distance {}{bracket}  tightest a={} b={} separation {:.6}  {} nodes\n",
            set.id,
            fmt_distance(set.critical_distance),
            fmt_point(t.a),
            fmt_point(t.b),
            t.separation(),
            set.nodes.len()
        );
    }
    let t = &s.timings;
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    out += &format!(
        "timings: grow {:.2} ms, decompose {:.2} ms, preprocess {:.2} ms, search {:.2} ms, cage sets {:.2} ms, total {:.2} ms\n",
        ms(t.grow),
        ms(t.decompose),
        ms(t.preprocess),
        ms(t.search),
        ms(t.report),
        ms(t.total())
    );
    out
}

/// Parses `count` numbers separated by commas and/or white space.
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
        .map(|p| {
            p.parse::<f64>()
                .map_err(|_| format!("`{p}` is not a number"))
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
        let line = match s.map.query(x) {
            Ok(a) => json::answer(&a),
            Err(e) => serde_json::json!({ "error": e.to_string() }),
        };
        writeln!(out, "{line}").map_err(Failure::stdout)?;
    }
    Ok(())
}

fn path<const D: usize, O, F: FreeSpace<D>>(
    s: &Solution<D, O, F>,
    a: &str,
    b: &str,
    as_json: bool,
    out: &mut impl Write,
) -> Result<(), Failure> {
    let x = Placement {
        a: point::<D>(a, "a")?,
        b: point::<D>(b, "b")?,
    };
    let p = s
        .map
        .escape_path(&x)
        .map_err(|e| Failure::input(format!("placement a=({a}) b=({b}): {e}")))?;
    if as_json {
        writeln!(out, "{}", json::escape_path(&p)).map_err(Failure::stdout)?;
        return Ok(());
    }
    writeln!(
        out,
        "escape path: {} waypoints, largest separation {:.6}",
        p.waypoints.len(),
        p.max_separation
    )
    .map_err(Failure::stdout)?;
    for (k, w) in p.waypoints.iter().enumerate() {
        writeln!(
            out,
            "  {k:>3}  a={}  b={}  separation {:.6}",
            fmt_point(w.a),
            fmt_point(w.b),
            w.separation()
        )
        .map_err(Failure::stdout)?;
    }
    Ok(())
}

fn main() -> ExitCode {
    cli::exit(run(Args::parse()))
}

fn run(args: Args) -> Result<ExitCode, Failure> {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    match args.command {
        Command::Solve {
            scenario,
            json: as_json,
            svg: picture,
            obj: mesh,
            verbose,
        } => {
            let (s, notes) = solve(&scenario, args.strict)?;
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
                        writeln!(out, "{}", json::planar_solution_text(s))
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
                        write!(out, "{}", summary(&scenario, &object, &space, s))
                            .map_err(Failure::stdout)?;
                    }
                    if let Some(file) = picture {
                        cli::write_atomic(&file, svg::planar(s).as_bytes())?;
                    }
                }
                Solved::Spatial(s) => {
                    if picture.is_some() {
                        return Err(Failure::input("--svg is for planar scenarios; use --obj"));
                    }
                    if as_json {
                        writeln!(out, "{}", json::spatial_solution_text(s))
                            .map_err(Failure::stdout)?;
                    } else {
                        let st = s.map.space().stats();
                        let object = format!(
                            "{} vertices, {} triangles, {} reflex edges",
                            s.object.vertices().len(),
                            s.object.triangles().len(),
                            st.reflex_edges
                        );
                        let space = format!(
                            "{} facet planes, {} partition leaves, {} components",
                            st.planes, st.leaves, st.components
                        );
                        write!(out, "{}", summary(&scenario, &object, &space, s))
                            .map_err(Failure::stdout)?;
                        for line in s.object.repairs().lines() {
                            writeln!(out, "repaired: {line}").map_err(Failure::stdout)?;
                        }
                    }
                    if let Some(file) = mesh {
                        cli::write_atomic(&file, obj::spatial(s).as_bytes())?;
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
            match solve(&scenario, args.strict)?.0 {
                Solved::Planar(s) => query(&s, &placements, &mut out)?,
                Solved::Spatial(s) => query(&s, &placements, &mut out)?,
            }
        }
        Command::Path {
            scenario,
            a,
            b,
            json: as_json,
        } => match solve(&scenario, args.strict)?.0 {
            Solved::Planar(s) => path(&s, &a, &b, as_json, &mut out)?,
            Solved::Spatial(s) => path(&s, &a, &b, as_json, &mut out)?,
        },
    }
    Ok(ExitCode::SUCCESS)
}
