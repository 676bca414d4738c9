//! Solver benchmark: the squeezing pipeline's stage timings, sizes, query
//! throughput and output cost for random star-shaped polygons, checked in
//! the same run against a reference pipeline (the exact closest pairs with
//! their points for every edge weight, the edge table sorted whole before
//! the sweep, wall distances computed in full, point location through the
//! R-tree), and a memory-bandwidth floor. Prints
//! Markdown tables.
//!
//! `cargo bench --no-default-features --bench solver [-- N ...]` (default
//! N = 100 1000 4000 10000).

use std::time::{Duration, Instant};

use cagecheck::cage::{CageMap, Placement};
use cagecheck::critical::CriticalDistances;
use cagecheck::decompose::plane::PlanarFreeSpace;
use cagecheck::free_space::FreeSpace;
use cagecheck::geometry::Aabb;
use cagecheck::graph::Bucketed;
use cagecheck::object::plane::PolygonalObject;
use cagecheck::report::json;
use cagecheck::solve::{Solution, Timings};
use cagecheck::stretch::StretchMap;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn star(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut angles: Vec<f64> = (0..n)
        .map(|_| rng.random::<f64>() * std::f64::consts::TAU)
        .collect();
    angles.sort_by(f64::total_cmp);
    angles
        .into_iter()
        .map(|t| {
            let r = 0.5 + 0.5 * rng.random::<f64>();
            [r * t.cos(), r * t.sin()]
        })
        .collect()
}

#[path = "../tests/common/plain.rs"]
mod plain;
use plain::Plain;

/// Stage times of one squeezing pipeline.
#[derive(Default)]
struct Stages {
    preprocess: Duration,
    search: Duration,
    cage_sets: Duration,
}

/// The pipeline after decomposition; `overlapped`: the edge buckets sorted
/// while the sweep takes them ([`CriticalDistances::sort_and_search`], as
/// the solver does), else the table sorted whole, then the sweep (the
/// reference's way).
fn squeeze<F: FreeSpace<2>>(space: F, overlapped: bool) -> (CageMap<2, F>, Stages) {
    let clock = Instant::now();
    let bucketed = Bucketed::build(&space);
    let (graph, critical, preprocess, search) = if overlapped {
        let preprocess = clock.elapsed();
        let clock = Instant::now();
        let (graph, critical) = CriticalDistances::sort_and_search(&space, bucketed);
        (graph, critical, preprocess, clock.elapsed())
    } else {
        let graph = bucketed.sorted();
        let preprocess = clock.elapsed();
        let clock = Instant::now();
        let critical = CriticalDistances::search(&space, &graph);
        (graph, critical, preprocess, clock.elapsed())
    };
    let clock = Instant::now();
    let map = CageMap::new(space, graph, critical);
    let cage_sets = clock.elapsed();
    (
        map,
        Stages {
            preprocess,
            search,
            cage_sets,
        },
    )
}

/// Every node's δ* bit for bit, every edge's weight and order, and every
/// cage set (δ*, nodes, tightest placement) the same in both maps.
fn same<A: FreeSpace<2>, B: FreeSpace<2>>(a: &CageMap<2, A>, b: &CageMap<2, B>) -> bool {
    let (ga, gb) = (a.graph(), b.graph());
    ga.edges() == gb.edges()
        && (0..ga.node_count())
            .all(|v| a.critical().delta(v).to_bits() == b.critical().delta(v).to_bits())
        && a.cage_sets().len() == b.cage_sets().len()
        && a.cage_sets().iter().zip(b.cage_sets()).all(|(x, y)| {
            x.critical_distance.to_bits() == y.critical_distance.to_bits()
                && x.nodes == y.nodes
                && x.tightest == y.tightest
        })
}

/// Queries per second over `xs`, one thread, and the caged count.
fn query_rate<F: FreeSpace<2>>(map: &CageMap<2, F>, xs: &[Placement<2>]) -> (f64, usize) {
    let rounds = 5;
    let clock = Instant::now();
    let mut caged = 0usize;
    for _ in 0..rounds {
        for x in xs {
            if map.query(x).is_ok_and(|a| a.caged) {
                caged += 1;
            }
        }
    }
    (
        (rounds * xs.len()) as f64 / clock.elapsed().as_secs_f64(),
        caged,
    )
}

fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// Restarts the peak-RSS count at the current RSS (Linux ≥ 4.0).
fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// One pass over tables the size of the edge table (read) and the node
/// table (written), 12 and 16 bytes an entry, both already in memory: the
/// least time any sweep over them can take on this machine.
fn bandwidth_floor(edges: usize, nodes: usize) -> f64 {
    let e: Vec<[u32; 3]> = (0..edges as u32).map(|i| [i, i ^ 7, i]).collect();
    let mut v: Vec<[u64; 2]> = vec![[1, 1]; nodes];
    let mut best = f64::INFINITY;
    for round in 0..3u64 {
        let clock = Instant::now();
        let s: u64 = e.iter().map(|x| (x[0] ^ x[1] ^ x[2]) as u64).sum();
        for (i, x) in v.iter_mut().enumerate() {
            *x = [i as u64 ^ round, s];
        }
        std::hint::black_box(&v);
        best = best.min(ms(clock.elapsed()));
    }
    best
}

/// Extra back-to-back runs of the squeezing pipeline per size.
const REPEATS: usize = 9;
/// Fewer from this size on.
const LARGE: usize = 10_000;
const REPEATS_LARGE: usize = 3;

/// The squeezing pipeline (decompose and its three stages) run again
/// back to back: a table row with the first run's total, then the least,
/// median and largest totals and the median of each stage.
fn repeated(object: &PolygonalObject, bounds: Aabb<2>, first: Duration) -> String {
    let n = object.vertex_count();
    let runs = if n >= LARGE { REPEATS_LARGE } else { REPEATS };
    let mut stages: Vec<[f64; 5]> = (0..runs)
        .map(|_| {
            let clock = Instant::now();
            let space = PlanarFreeSpace::new(object, bounds).expect("decomposable");
            let decompose = clock.elapsed();
            let (map, t) = squeeze(space, true);
            drop(map);
            let d = [decompose, t.preprocess, t.search, t.cage_sets].map(ms);
            [d[0], d[1], d[2], d[3], d.iter().sum()]
        })
        .collect();
    let median = |stages: &mut Vec<[f64; 5]>, i: usize| {
        stages.sort_by(|x, y| x[i].total_cmp(&y[i]));
        stages[stages.len() / 2][i]
    };
    let m: Vec<f64> = (0..5).map(|i| median(&mut stages, i)).collect();
    // Sorted by the total last.
    format!(
        "| {n} | {:.1} | {runs} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
        ms(first),
        stages[0][4],
        m[4],
        stages[runs - 1][4],
        m[0],
        m[1],
        m[2],
        m[3]
    )
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes = if sizes.is_empty() {
        vec![100, 1000, 4000, 10000]
    } else {
        sizes
    };
    let (mut rows, mut reference_rows, mut extra_rows) = (Vec::new(), Vec::new(), Vec::new());
    let mut repeat_rows = Vec::new();
    for n in sizes {
        let object = PolygonalObject::new(&[star(n, n as u64)]).expect("star polygons are simple");
        // The box `solve_planar` uses for point fingers by default.
        let reach = object.bounds();
        let bounds = reach.expanded(0.5 * reach.longest_side());
        reset_peak_rss();
        let clock = Instant::now();
        let space = PlanarFreeSpace::new(&object, bounds).expect("decomposable");
        let decompose = clock.elapsed();
        let (map, t) = squeeze(space, true);
        let peak = peak_rss_mb();
        let squeezing = decompose + t.preprocess + t.search + t.cage_sets;
        repeat_rows.push(repeated(&object, bounds, squeezing));
        let space = map.space();
        let graph = map.graph();
        let b = space.bounds();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let xs: Vec<Placement<2>> = (0..200_000)
            .map(|_| {
                let mut p = || {
                    [
                        b.min[0] + rng.random::<f64>() * (b.max[0] - b.min[0]),
                        b.min[1] + rng.random::<f64>() * (b.max[1] - b.min[1]),
                    ]
                };
                Placement { a: p(), b: p() }
            })
            .collect();
        let (qps, caged) = query_rate(&map, &xs);
        // Point location alone (two cells per query).
        let clock = Instant::now();
        let mut found = 0usize;
        for x in &xs {
            found += space.locate(x.a).is_some() as usize + space.locate(x.b).is_some() as usize;
        }
        let locate_share = clock.elapsed().as_secs_f64() * qps / xs.len() as f64;
        std::hint::black_box(found);
        // The reference pipeline on the same free space.
        let (reference, r) = squeeze(Plain(space), false);
        let (reference_qps, reference_caged) = query_rate(&reference, &xs);
        let agree = same(&map, &reference)
            && caged == reference_caged
            && xs
                .iter()
                .all(|x| map.query(x).ok() == reference.query(x).ok());
        drop(reference);
        let clock = Instant::now();
        let stretch = StretchMap::new(map.space());
        let stretch_time = clock.elapsed();
        let cage_sets = map.cage_sets().len();
        let (cells, portals, nodes, edges) = (
            space.cell_count(),
            space.portals().len(),
            graph.node_count(),
            graph.edge_count(),
        );
        let floor = bandwidth_floor(edges, nodes);
        let s = Solution {
            object: object.clone(),
            grown: object,
            radius: 0.0,
            map,
            stretch,
            brackets: None,
            over_memory: None,
            simplification: None,
            timings: Timings {
                decompose,
                preprocess: t.preprocess,
                search: t.search,
                report: t.cage_sets,
                stretch: stretch_time,
                ..Timings::default()
            },
        };
        let clock = Instant::now();
        let text = json::planar_solution(&s).to_string();
        let json_value = clock.elapsed();
        drop(text);
        let clock = Instant::now();
        let text = json::planar_solution_text(&s);
        let json_text = clock.elapsed();
        let sweep = t.search + t.cage_sets;
        rows.push(format!(
            "| {n} | {cells} | {portals} | {nodes} | {edges} | {cage_sets} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} | {:.2e} |",
            ms(decompose),
            ms(t.preprocess),
            ms(t.search),
            ms(t.cage_sets),
            ms(squeezing),
            peak,
            qps
        ));
        reference_rows.push(format!(
            "| {n} | {:.1} | {:.1} | {:.1} | {:.1} | {:.2e} | {} |",
            ms(r.preprocess),
            ms(r.search),
            ms(r.cage_sets),
            ms(decompose + r.preprocess + r.search + r.cage_sets),
            reference_qps,
            if agree { "yes" } else { "**no**" }
        ));
        extra_rows.push(format!(
            "| {n} | {:.0}% | {:.1} | {:.1} | {:.2} | {:.1} | {:.1} | {:.1} | {:.1} |",
            100.0 * locate_share,
            ms(json_value),
            ms(json_text),
            text.len() as f64 / 1e6,
            ms(stretch_time),
            floor,
            ms(sweep) / floor,
            ms(t.preprocess + sweep) / floor,
        ));
    }
    println!("| n | cells m | portals | nodes | edges | cage sets | decompose ms | preprocess ms | search ms | cage sets ms | squeezing total ms | peak RSS MB | queries/s |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &rows {
        println!("{r}");
    }
    println!("\nThe reference pipeline, same run, same free spaces:\n");
    println!("| n | preprocess ms | search ms | cage sets ms | squeezing total ms | queries/s | same edges, δ*, cage sets and answers |");
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    for r in &reference_rows {
        println!("{r}");
    }
    println!("\nThe squeezing pipeline alone, run again back to back in the same process (the first run above, then {REPEATS} more, or {REPEATS_LARGE} from n = {LARGE}): the spread a single run falls in, and the figure a caller solving many shapes sees:\n");
    println!("| n | first run ms | runs | min ms | median ms | max ms | median decompose ms | median preprocess ms | median search ms | median cage sets ms |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &repeat_rows {
        println!("{r}");
    }
    println!("\nQueries, output, stretching and the bandwidth floor:\n");
    println!("| n | point location share of a query | JSON value + to_string ms | JSON text (direct) ms | JSON MB | stretching ms | floor ms | (search + cage sets) / floor | (preprocess + search + cage sets) / floor |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &extra_rows {
        println!("{r}");
    }
}
