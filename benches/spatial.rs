//! Polyhedral solver benchmark: stage timings and sizes for the sandwiched
//! I-beam, egg cartons (many coplanar triangles) and tori (every triangle
//! on its own plane). Prints a Markdown table.
//!
//! `cargo bench --bench spatial [-- NAME ...]` runs the named rows only.

use std::time::Instant;

use cagecheck::free_space::FreeSpace;
use cagecheck::object::mesh_format::RawMesh;
use cagecheck::object::space::PolyhedralObject;
use cagecheck::solve::solve_spatial;

fn box_grid(
    xs: &[f64],
    ys: &[f64],
    zs: &[f64],
    solid: impl Fn(usize, usize, usize) -> bool,
) -> RawMesh {
    let (nx, ny, nz) = (xs.len() - 1, ys.len() - 1, zs.len() - 1);
    let s = |i: i64, j: i64, k: i64| {
        i >= 0
            && j >= 0
            && k >= 0
            && (i as usize) < nx
            && (j as usize) < ny
            && (k as usize) < nz
            && solid(i as usize, j as usize, k as usize)
    };
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut index = std::collections::HashMap::new();
    let mut faces = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                if !solid(i, j, k) {
                    continue;
                }
                let (x0, x1, y0, y1, z0, z1) =
                    (xs[i], xs[i + 1], ys[j], ys[j + 1], zs[k], zs[k + 1]);
                let (ii, jj, kk) = (i as i64, j as i64, k as i64);
                let mut quads = Vec::new();
                if !s(ii - 1, jj, kk) {
                    quads.push([[x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]]);
                }
                if !s(ii + 1, jj, kk) {
                    quads.push([[x1, y0, z0], [x1, y1, z0], [x1, y1, z1], [x1, y0, z1]]);
                }
                if !s(ii, jj - 1, kk) {
                    quads.push([[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]]);
                }
                if !s(ii, jj + 1, kk) {
                    quads.push([[x0, y1, z0], [x0, y1, z1], [x1, y1, z1], [x1, y1, z0]]);
                }
                if !s(ii, jj, kk - 1) {
                    quads.push([[x0, y0, z0], [x0, y1, z0], [x1, y1, z0], [x1, y0, z0]]);
                }
                if !s(ii, jj, kk + 1) {
                    quads.push([[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]]);
                }
                for q in quads {
                    let v: Vec<usize> = q
                        .iter()
                        .map(|p| {
                            *index.entry(p.map(f64::to_bits)).or_insert_with(|| {
                                vertices.push(*p);
                                vertices.len() - 1
                            })
                        })
                        .collect();
                    faces.push(vec![v[0], v[1], v[2]]);
                    faces.push(vec![v[0], v[2], v[3]]);
                }
            }
        }
    }
    RawMesh { vertices, faces }
}

fn sandwiched_i_beam() -> RawMesh {
    box_grid(
        &[-2.0, -0.5, 0.5, 2.0],
        &[-1.5, -1.0, 1.0, 1.5],
        &[-1.3, -1.0, 1.0, 1.3],
        |i, j, k| !((i == 0 || i == 2) && j == 1 && k == 1),
    )
}

/// A slab with a k × k array of pockets on top.
fn egg_carton(k: usize) -> RawMesh {
    let mut xs = vec![0.0];
    for i in 0..k {
        let x0 = i as f64;
        xs.extend([x0 + 0.3, x0 + 1.0]);
    }
    let last = *xs.last().unwrap_or(&0.0);
    xs.push(last + 0.3);
    box_grid(&xs, &xs, &[0.0, 0.3, 1.0], |i, j, z| {
        !(z == 1 && i % 2 == 1 && j % 2 == 1 && i < 2 * k && j < 2 * k)
    })
}

/// A torus (radii 1 and 0.35) with u × v quads, each split in two.
fn torus(u: usize, v: usize) -> RawMesh {
    let (r0, r1) = (1.0, 0.35);
    let mut vertices = Vec::new();
    for i in 0..u {
        let a = i as f64 * std::f64::consts::TAU / u as f64;
        for j in 0..v {
            let b = j as f64 * std::f64::consts::TAU / v as f64;
            let r = r0 + r1 * b.cos();
            vertices.push([r * a.cos(), r * a.sin(), r1 * b.sin()]);
        }
    }
    let id = |i: usize, j: usize| (i % u) * v + (j % v);
    let mut faces = Vec::new();
    for i in 0..u {
        for j in 0..v {
            faces.push(vec![id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            faces.push(vec![id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    RawMesh { vertices, faces }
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
    let only: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    type Make = Box<dyn Fn() -> RawMesh>;
    let rows: Vec<(&str, Make)> = vec![
        ("sandwiched-i-beam", Box::new(sandwiched_i_beam)),
        ("egg-carton-2", Box::new(|| egg_carton(2))),
        ("egg-carton-5", Box::new(|| egg_carton(5))),
        ("egg-carton-7", Box::new(|| egg_carton(7))),
        ("torus-10x10", Box::new(|| torus(10, 10))),
        ("torus-16x16", Box::new(|| torus(16, 16))),
        ("torus-22x23", Box::new(|| torus(22, 23))),
        ("torus-32x32", Box::new(|| torus(32, 32))),
    ];
    println!("| mesh | triangles | reflex edges N | planes | leaves | cells m | portals | nodes | edges | cage sets | validate ms | decompose ms | preprocess ms | search ms | cage sets ms | total ms | peak RSS MB |");
    println!(
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for (name, make) in rows {
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let mesh = make();
        let clock = Instant::now();
        let (object, _) = PolyhedralObject::new(&mesh).expect("benchmark meshes are valid");
        let validate = clock.elapsed();
        let s = solve_spatial(&object, 0.0, &Default::default()).expect("solvable");
        let t = &s.timings;
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        let space = s.map.space();
        let st = space.stats();
        println!(
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} |",
            object.triangles().len(),
            st.reflex_edges,
            st.planes,
            st.leaves,
            space.cell_count(),
            space.portals().len(),
            s.map.graph().node_count(),
            s.map.graph().edge_count(),
            s.map.cage_sets().len(),
            ms(validate),
            ms(t.decompose),
            ms(t.preprocess),
            ms(t.search),
            ms(t.report),
            ms(t.total()) + ms(validate),
            peak_rss_mb()
        );
    }
}
