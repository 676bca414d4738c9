//! `cage`: solve a scenario, query placements, print escape paths.

mod cli;

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use cagecheck::cage::{Finger, Placement};
use cagecheck::report::{json, svg};
use cagecheck::solve::{solve_planar, PlanarSolution};
use cli::{load_scenario, Failure};

#[derive(Parser)]
#[command(
    name = "cage",
    version,
    about = "Every two-finger squeezing cage of a polygon, exactly"
)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Report every squeezing cage set with its critical distance.
    Solve {
        scenario: PathBuf,
        /// Print one JSON object instead of a summary.
        #[arg(long)]
        json: bool,
        /// Draw the object, cells, portals and cage sets to this SVG file.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
    },
    /// Answer placements read from a file (`ax ay bx by` per line) as JSON Lines.
    Query {
        scenario: PathBuf,
        #[arg(long, value_name = "FILE")]
        placements: PathBuf,
    },
    /// Print the escape path of one placement.
    Path {
        scenario: PathBuf,
        /// Finger a, as X,Y.
        #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
        a: String,
        /// Finger b, as X,Y.
        #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
        b: String,
        #[arg(long)]
        json: bool,
    },
}

fn solve(path: &Path) -> Result<PlanarSolution, Failure> {
    let scenario = load_scenario(path)?;
    let object = scenario
        .polygonal_object()
        .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
    solve_planar(&object, scenario.fingers.radius, &scenario.solver)
        .map_err(|e| Failure::input(format!("{}: {e}", path.display())))
}

fn fmt_distance(d: f64) -> String {
    if d.is_finite() {
        format!("{d:.6}")
    } else {
        "inf".into()
    }
}

fn summary(path: &Path, s: &PlanarSolution) -> String {
    use cagecheck::free_space::FreeSpace;
    let space = s.map.space();
    let graph = s.map.graph();
    let stats = space.stats();
    let mut out = format!(
        "{}\nobject: {} vertices in {} rings, finger radius {}\nfree space: {} cells, {} portals ({} triangles, {} components)\ngraph: {} nodes, {} edges\ncage sets: {}\n",
        path.display(),
        s.object.vertex_count(),
        s.object.rings().len(),
        s.radius,
        space.cell_count(),
        space.portals().len(),
        stats.triangles,
        stats.components,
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
            "  #{:<3} critical distance {}{bracket}  tightest a=({:.6}, {:.6}) b=({:.6}, {:.6}) separation {:.6}  {} nodes\n",
            set.id,
            fmt_distance(set.critical_distance),
            t.a[0],
            t.a[1],
            t.b[0],
            t.b[1],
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

fn point(text: &str, flag: &str) -> Result<[f64; 2], Failure> {
    let v = numbers(text, 2).map_err(|e| Failure::input(format!("--{flag} {text}: {e} (X,Y)")))?;
    Ok([v[0], v[1]])
}

fn main() {
    cli::run(|| {
        let args = Args::parse();
        let stdout = std::io::stdout();
        let mut out = stdout.lock();
        let io = |e: std::io::Error| Failure {
            code: 1,
            message: format!("cannot write output: {e}"),
        };
        match args.command {
            Command::Solve {
                scenario,
                json: as_json,
                svg: picture,
            } => {
                let s = solve(&scenario)?;
                if as_json {
                    writeln!(out, "{}", json::solution(&s)).map_err(io)?;
                } else {
                    write!(out, "{}", summary(&scenario, &s)).map_err(io)?;
                }
                if let Some(file) = picture {
                    cli::write_atomic(&file, svg::planar(&s).as_bytes())?;
                }
            }
            Command::Query {
                scenario,
                placements,
            } => {
                let text = std::fs::read_to_string(&placements).map_err(|e| {
                    Failure::input(format!("{}: cannot read: {e}", placements.display()))
                })?;
                let mut xs = Vec::new();
                for (n, line) in text.lines().enumerate() {
                    let body = line.split('#').next().unwrap_or("").trim();
                    if body.is_empty() {
                        continue;
                    }
                    let v = numbers(body, 4).map_err(|e| {
                        Failure::input(format!(
                            "{}:{}: {e} (ax ay bx by)",
                            placements.display(),
                            n + 1
                        ))
                    })?;
                    xs.push(Placement {
                        a: [v[0], v[1]],
                        b: [v[2], v[3]],
                    });
                }
                let s = solve(&scenario)?;
                for x in &xs {
                    let line = match s.map.query(x) {
                        Ok(a) => json::answer(&a),
                        Err(e) => serde_json::json!({ "error": e.to_string() }),
                    };
                    writeln!(out, "{line}").map_err(io)?;
                }
            }
            Command::Path {
                scenario,
                a,
                b,
                json: as_json,
            } => {
                let x = Placement {
                    a: point(&a, "a")?,
                    b: point(&b, "b")?,
                };
                let s = solve(&scenario)?;
                let path = s
                    .map
                    .escape_path(&x)
                    .map_err(|e| Failure::input(format!("placement a=({a}) b=({b}): {e}")))?;
                if as_json {
                    writeln!(out, "{}", json::escape_path(&path)).map_err(io)?;
                } else {
                    writeln!(
                        out,
                        "escape path: {} waypoints, largest separation {:.6}",
                        path.waypoints.len(),
                        path.max_separation
                    )
                    .map_err(io)?;
                    for (k, w) in path.waypoints.iter().enumerate() {
                        writeln!(
                            out,
                            "  {k:>3}  {}=({:.6}, {:.6})  {}=({:.6}, {:.6})  separation {:.6}",
                            Finger::A,
                            w.a[0],
                            w.a[1],
                            Finger::B,
                            w.b[0],
                            w.b[1],
                            w.separation()
                        )
                        .map_err(io)?;
                    }
                }
            }
        }
        Ok(())
    });
}
