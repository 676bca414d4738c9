//! Stretching benchmark: the stretching search beside the squeezing
//! pipeline on the same free space, for random star-shaped polygons (as in
//! the solver bench) and for the polyhedral scenarios. Prints Markdown.
//!
//! `cargo bench --no-default-features --bench stretch [-- N ...]` (default
//! N = 100 1000 4000).

use std::time::{Duration, Instant};

use cagecheck::cage::{CageMap, Placement};
use cagecheck::critical::CriticalDistances;
use cagecheck::decompose::plane::PlanarFreeSpace;
use cagecheck::free_space::FreeSpace;
use cagecheck::graph::Graph;
use cagecheck::object::plane::PolygonalObject;
use cagecheck::object::Object;
use cagecheck::scenario::Scenario;
use cagecheck::solve::solve_spatial;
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

fn status_mb(key: &str) -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(key))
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

fn planar(n: usize) -> (String, String) {
    let object = PolygonalObject::new(&[star(n, n as u64)]).expect("star polygons are simple");
    let reach = object.bounds();
    let bounds = reach.expanded(0.5 * reach.longest_side());
    reset_peak_rss();
    let clock = Instant::now();
    let space = PlanarFreeSpace::new(&object, bounds).expect("decomposable");
    let graph = Graph::build(&space);
    let critical = CriticalDistances::search(&space, &graph);
    let map = CageMap::new(space, graph, critical);
    let squeeze = clock.elapsed();
    let squeeze_peak = status_mb("VmHWM:");
    let before = status_mb("VmRSS:");
    reset_peak_rss();
    let clock = Instant::now();
    let stretch = StretchMap::new(map.space());
    let stretch_time = clock.elapsed();
    let stretch_peak = status_mb("VmHWM:");
    let after = status_mb("VmRSS:");
    let b = map.space().bounds();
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
    let caged = xs
        .iter()
        .filter(|x| map.query(x).is_ok_and(|a| a.caged))
        .count();
    let squeeze_qps = xs.len() as f64 / clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let stretched = xs
        .iter()
        .filter(|x| stretch.query(map.space(), x).is_ok_and(|a| a.caged))
        .count();
    let stretch_qps = xs.len() as f64 / clock.elapsed().as_secs_f64();
    std::hint::black_box((caged, stretched));
    let st = stretch.stats();
    let m = map.space().cell_count();
    (
        format!(
            "| {n} | {m} | {} | {} | {} | {:.1} | {:.0} | {:.2e} |",
            m * (m + 1) / 2,
            map.graph().edge_count(),
            map.cage_sets().len(),
            ms(squeeze),
            squeeze_peak,
            squeeze_qps
        ),
        format!(
            "| {n} | {} | {} | {} | {} | {:.1} | {:.0} | {:.0} | {:.2e} |",
            st.refined_nodes,
            st.split_nodes,
            st.edges,
            stretch.stretching_sets().len(),
            ms(stretch_time),
            stretch_peak - before,
            after - before,
            stretch_qps
        ),
    )
}

fn spatial(name: &str) -> Option<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let text = std::fs::read_to_string(dir.join(format!("{name}.toml"))).ok()?;
    let scenario = Scenario::parse(&text).ok()?;
    let Ok(Object::Spatial(object, _)) =
        scenario.object(|f| std::fs::read(dir.join(f)).map_err(|e| e.to_string()))
    else {
        return None;
    };
    let s = solve_spatial(&object, scenario.fingers.radius, &scenario.solver).ok()?;
    let t = &s.timings;
    let st = s.stretch.stats();
    let m = s.map.space().cell_count();
    Some(format!(
        "| {name} | {m} | {} | {} | {} | {} | {} | {:.1} | {:.1} |",
        m * (m + 1) / 2,
        s.map.graph().edge_count(),
        st.refined_nodes,
        st.edges,
        s.stretch.stretching_sets().len(),
        ms(t.total() - t.stretch),
        ms(t.stretch)
    ))
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes = if sizes.is_empty() {
        vec![100, 1000, 4000]
    } else {
        sizes
    };
    let rows: Vec<(String, String)> = sizes.into_iter().map(planar).collect();
    println!("Squeezing (decompose, graph, sweep, cage sets), random stars:\n");
    println!(
        "| n | cells m | nodes | edges | cage sets | squeezing ms | peak RSS MB | queries/s |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (r, _) in &rows {
        println!("{r}");
    }
    println!("\nStretching on the same free space:\n");
    println!("| n | refined nodes | split nodes | edges | stretching sets | stretching ms | peak RSS above the squeezing answer MB | kept MB | queries/s |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (_, r) in &rows {
        println!("{r}");
    }
    println!("\nPolyhedral scenarios (full pipeline):\n");
    println!("| scenario | cells m | nodes | edges | refined nodes | stretching edges | stretching sets | squeezing ms | stretching ms |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for name in [
        "sandwiched-i-beam",
        "sandwiched-i-beam-thick",
        "cup",
        "hollow-cube",
        "egg-carton",
        "plated-cross",
    ] {
        if let Some(r) = spatial(name) {
            println!("{r}");
        }
    }
}
