//! Solver benchmark: stage timings, sizes and query throughput for random
//! star-shaped polygons. Prints a Markdown table.
//!
//! `cargo bench --bench solver [-- N ...]` (default N = 100 1000 4000 10000).

use std::time::Instant;

use cagecheck::cage::Placement;
use cagecheck::free_space::FreeSpace;
use cagecheck::object::plane::PolygonalObject;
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
    println!("| n | cells m | portals | nodes | edges | cage sets | decompose ms | preprocess ms | search ms | cage sets ms | total ms | peak RSS MB | queries/s |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for n in sizes {
        let object = PolygonalObject::new(&[star(n, n as u64)]).expect("star polygons are simple");
        let s = solve_planar(&object, 0.0, &Default::default()).expect("solvable");
        let t = &s.timings;
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        let space = s.map.space();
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
        let clock = Instant::now();
        let mut caged = 0usize;
        let rounds = 5;
        for _ in 0..rounds {
            for x in &xs {
                if s.map.query(x).is_ok_and(|a| a.caged) {
                    caged += 1;
                }
            }
        }
        let qps = (rounds * xs.len()) as f64 / clock.elapsed().as_secs_f64();
        std::hint::black_box(caged);
        println!(
            "| {n} | {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} | {:.2e} |",
            space.cell_count(),
            space.portals().len(),
            s.map.graph().node_count(),
            s.map.graph().edge_count(),
            s.map.cage_sets().len(),
            ms(t.decompose),
            ms(t.preprocess),
            ms(t.search),
            ms(t.report),
            ms(t.total()),
            peak_rss_mb(),
            qps
        );
    }
}
