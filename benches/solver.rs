//! Solver benchmark: stage timings, sizes, query throughput and output cost
//! for random star-shaped polygons, and a memory-bandwidth floor. Prints
//! Markdown tables.
//!
//! `cargo bench --bench solver [-- N ...]` (default N = 100 1000 4000 10000).

use std::time::{Duration, Instant};

use cagecheck::cage::Placement;
use cagecheck::free_space::FreeSpace;
use cagecheck::object::plane::PolygonalObject;
use cagecheck::report::json;
use cagecheck::solve::solve_planar;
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
    let mut rows = Vec::new();
    let mut extra_rows = Vec::new();
    for n in sizes {
        let object = PolygonalObject::new(&[star(n, n as u64)]).expect("star polygons are simple");
        reset_peak_rss();
        let s = solve_planar(&object, 0.0, &Default::default()).expect("solvable");
        let peak = peak_rss_mb();
        let t = &s.timings;
        let space = s.map.space();
        let graph = s.map.graph();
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
        let rounds = 5;
        let clock = Instant::now();
        let mut caged = 0usize;
        for _ in 0..rounds {
            for x in &xs {
                if s.map.query(x).is_ok_and(|a| a.caged) {
                    caged += 1;
                }
            }
        }
        let qps = (rounds * xs.len()) as f64 / clock.elapsed().as_secs_f64();
        // Point location alone (two cells per query).
        let clock = Instant::now();
        let mut found = 0usize;
        for _ in 0..rounds {
            for x in &xs {
                found +=
                    space.locate(x.a).is_some() as usize + space.locate(x.b).is_some() as usize;
            }
        }
        let locate_share = clock.elapsed().as_secs_f64() * qps / (rounds * xs.len()) as f64;
        std::hint::black_box((caged, found));
        let clock = Instant::now();
        let text = json::planar_solution(&s).to_string();
        let json_value = clock.elapsed();
        drop(text);
        let clock = Instant::now();
        let text = json::planar_solution_text(&s);
        let json_text = clock.elapsed();
        let floor = bandwidth_floor(graph.edge_count(), graph.node_count());
        let sweep = t.search + t.report;
        rows.push(format!(
            "| {n} | {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} | {:.2e} |",
            space.cell_count(),
            space.portals().len(),
            graph.node_count(),
            graph.edge_count(),
            s.map.cage_sets().len(),
            ms(t.decompose),
            ms(t.preprocess),
            ms(t.search),
            ms(t.report),
            ms(t.total()),
            peak,
            qps
        ));
        extra_rows.push(format!(
            "| {n} | {:.0}% | {:.1} | {:.1} | {:.2} | {:.1} | {:.1} | {:.1} |",
            100.0 * locate_share,
            ms(json_value),
            ms(json_text),
            text.len() as f64 / 1e6,
            floor,
            ms(sweep) / floor,
            ms(t.preprocess + sweep) / floor,
        ));
    }
    println!("| n | cells m | portals | nodes | edges | cage sets | decompose ms | preprocess ms | search ms | cage sets ms | total ms | peak RSS MB | queries/s |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &rows {
        println!("{r}");
    }
    println!("\nQueries, output and the bandwidth floor:\n");
    println!("| n | point location share of a query | JSON value + to_string ms | JSON text (direct) ms | JSON MB | floor ms | (search + cage sets) / floor | (preprocess + search + cage sets) / floor |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &extra_rows {
        println!("{r}");
    }
}
