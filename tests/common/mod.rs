//! Shapes, transforms and the brute-force oracle shared by the tests.
//!
//! The oracle is independent of the solver's decomposition and geometry: it
//! samples the box on a jittered grid, lets one finger at a time move along
//! grid edges that meet no object edge, and runs its own bottleneck search
//! over finger pairs. Every grid path is a real motion whose largest
//! separation is the largest at its grid placements (separation along a
//! straight move of one finger is convex), so its value bounds the true
//! critical distance from above.
#![allow(dead_code)]

pub mod cage_cli;
pub mod plain;
pub mod render;
pub mod solid;

/// Asserts that two stretching answers agree: σ*, cage and set exactly,
/// the σ* of the refined node within `tolerance`.
#[track_caller]
pub fn assert_same_stretch(
    got: &cagecheck::stretch::StretchAnswer,
    want: &cagecheck::stretch::StretchAnswer,
    tolerance: f64,
    at: &str,
) {
    assert_eq!(got.critical_distance, want.critical_distance, "{at}");
    assert_eq!(
        (got.caged, got.stretching_set),
        (want.caged, want.stretching_set),
        "{at}"
    );
    let (g, w) = (got.node_critical_distance, want.node_critical_distance);
    assert!(
        g == w || (g - w).abs() <= tolerance,
        "{at}: {got:?} {want:?}"
    );
}

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub type Rings = Vec<Vec<[f64; 2]>>;

/// A fresh folder under the system temp dir, removed when dropped.
pub struct TempDir(PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("cagecheck-test-{}-{n}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create temp dir");
        TempDir(dir)
    }

    /// Writes a file in the folder and returns its path.
    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.0.join(name);
        std::fs::write(&path, text).expect("write temp file");
        path
    }

    /// The path of a file in the folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// An I-beam on its side: flanges of width `w_f` and thickness `t` at top
/// and bottom, a web of thickness `w` between them, total height `h`.
pub fn i_beam(w_f: f64, w: f64, t: f64, h: f64) -> Rings {
    let (x, y, u) = (w_f / 2.0, h / 2.0, w / 2.0);
    vec![vec![
        [-x, -y],
        [x, -y],
        [x, -y + t],
        [u, -y + t],
        [u, y - t],
        [x, y - t],
        [x, y],
        [-x, y],
        [-x, y - t],
        [-u, y - t],
        [-u, -y + t],
        [-x, -y + t],
    ]]
}

/// A square C: outer [-2, 2]², cavity [-1.5, 1.5]², a mouth through the
/// right wall (x from 1.5 to 2) for y in [y0, y1].
pub fn c_shape(y0: f64, y1: f64) -> Rings {
    vec![vec![
        [-2.0, -2.0],
        [2.0, -2.0],
        [2.0, y0],
        [1.5, y0],
        [1.5, -1.5],
        [-1.5, -1.5],
        [-1.5, 1.5],
        [1.5, 1.5],
        [1.5, y1],
        [2.0, y1],
        [2.0, 2.0],
        [-2.0, 2.0],
    ]]
}

/// A U open upwards: outer [-l, l] × [0, h], cavity [-c, c] × [b, h].
pub fn u_shape(l: f64, c: f64, b: f64, h: f64) -> Rings {
    vec![vec![
        [-l, 0.0],
        [l, 0.0],
        [l, h],
        [c, h],
        [c, b],
        [-c, b],
        [-c, h],
        [-l, h],
    ]]
}

/// A bottle: cavity [-w, w] × [0, h] inside walls of thickness t, with a
/// neck [-n, n] through the top wall.
pub fn bottle(w: f64, h: f64, n: f64, t: f64) -> Rings {
    let x = w + t;
    vec![vec![
        [-x, -t],
        [x, -t],
        [x, h + t],
        [n, h + t],
        [n, h],
        [w, h],
        [w, 0.0],
        [-w, 0.0],
        [-w, h],
        [-n, h],
        [-n, h + t],
        [-x, h + t],
    ]]
}

/// A square [-s, s]² with a square hole [-k, k]².
pub fn square_ring(s: f64, k: f64) -> Rings {
    vec![
        vec![[-s, -s], [s, -s], [s, s], [-s, s]],
        vec![[-k, -k], [-k, k], [k, k], [k, -k]],
    ]
}

/// A comb: a spine [0, width] × [0, spine] with `teeth` teeth of width
/// `tooth` and `height`, `gap` apart, pointing up.
pub fn comb(teeth: usize, tooth: f64, gap: f64, height: f64, spine: f64) -> Rings {
    let width = teeth as f64 * tooth + (teeth - 1) as f64 * gap;
    let top = spine + height;
    let mut ring = vec![[0.0, 0.0], [width, 0.0]];
    let mut x = width;
    for k in 0..teeth {
        ring.push([x, top]);
        x -= tooth;
        ring.push([x, top]);
        if k + 1 < teeth {
            ring.push([x, spine]);
            x -= gap;
            ring.push([x, spine]);
        }
    }
    vec![ring]
}

/// A random star-shaped simple polygon of `n` vertices: sorted random angles,
/// radii in [`r_min`, 1].
pub fn random_star(n: usize, r_min: f64, seed: u64) -> Rings {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut angles: Vec<f64> = (0..n)
        .map(|_| rng.random::<f64>() * std::f64::consts::TAU)
        .collect();
    angles.sort_by(f64::total_cmp);
    angles.dedup();
    vec![angles
        .into_iter()
        .map(|t| {
            let r = r_min + (1.0 - r_min) * rng.random::<f64>();
            [r * t.cos(), r * t.sin()]
        })
        .collect()]
}

/// Applies `f` to every vertex.
pub fn map_rings(rings: &Rings, f: impl Fn([f64; 2]) -> [f64; 2]) -> Rings {
    rings
        .iter()
        .map(|r| r.iter().map(|&p| f(p)).collect())
        .collect()
}

/// Rotation by `theta` then translation by `t`.
pub fn rigid(theta: f64, t: [f64; 2]) -> impl Fn([f64; 2]) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    move |p| [c * p[0] - s * p[1] + t[0], s * p[0] + c * p[1] + t[1]]
}

/// Solves point fingers (or `radius`) with default options.
pub fn solve(rings: &Rings, radius: f64) -> cagecheck::solve::PlanarSolution {
    let object = cagecheck::object::plane::PolygonalObject::new(rings).expect("valid test polygon");
    cagecheck::solve::solve_planar(&object, radius, &Default::default()).expect("solvable")
}

/// Validates and solves a mesh for point fingers.
pub fn solve3(m: &cagecheck::object::mesh_format::RawMesh) -> cagecheck::solve::SpatialSolution {
    let (object, _) = cagecheck::object::space::PolyhedralObject::new(m).expect("valid test mesh");
    cagecheck::solve::solve_spatial(&object, 0.0, &Default::default()).expect("solvable")
}

/// Sorted critical distances of all cage sets.
pub fn critical_distances<const D: usize, O, F: cagecheck::free_space::FreeSpace<D>>(
    s: &cagecheck::solve::Solution<D, O, F>,
) -> Vec<f64> {
    let mut v: Vec<f64> = s
        .map
        .cage_sets()
        .iter()
        .map(|c| c.critical_distance)
        .collect();
    v.sort_by(f64::total_cmp);
    v
}

// ---- the oracle -------------------------------------------------------------

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Plain even-odd point-in-object test.
pub fn inside(rings: &Rings, p: [f64; 2]) -> bool {
    let mut inside = false;
    for ring in rings {
        let n = ring.len();
        for i in 0..n {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                if p[0] < x {
                    inside = !inside;
                }
            }
        }
    }
    inside
}

/// True when segment pq comes within `eps` of no object edge, so it is a
/// collision-free move (given both ends are outside the object).
pub fn segment_clear(rings: &Rings, p: [f64; 2], q: [f64; 2], eps: f64) -> bool {
    let seg_dist = |a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]| -> f64 {
        let d1 = cross(a, b, c);
        let d2 = cross(a, b, d);
        let d3 = cross(c, d, a);
        let d4 = cross(c, d, b);
        if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
            return 0.0;
        }
        let pt_seg = |p: [f64; 2], a: [f64; 2], b: [f64; 2]| {
            let ab = [b[0] - a[0], b[1] - a[1]];
            let t = (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1])
                / (ab[0] * ab[0] + ab[1] * ab[1]))
                .clamp(0.0, 1.0);
            let x = [a[0] + t * ab[0] - p[0], a[1] + t * ab[1] - p[1]];
            (x[0] * x[0] + x[1] * x[1]).sqrt()
        };
        pt_seg(a, c, d)
            .min(pt_seg(b, c, d))
            .min(pt_seg(c, a, b))
            .min(pt_seg(d, a, b))
    };
    rings.iter().all(|ring| {
        let n = ring.len();
        (0..n).all(|i| seg_dist(p, q, ring[i], ring[(i + 1) % n]) > eps)
    })
}

/// The oracle's answer: grid points and, for ordered pairs of free grid
/// points, the bottleneck value (∞ when no escapable pair is reachable).
pub struct Oracle {
    pub points: Vec<[f64; 2]>,
    pub value: Vec<f64>,
    pub spacing: f64,
}

/// Free grid points over the object's bounds grown by `margin`, jittered
/// by up to `0.2 h` (seeded), joined to their 8 neighbours by the edges
/// that clear the object, and the points on the grid's border: the graph
/// both brute-force oracles (squeezing and stretching) search.
pub struct FreeGrid {
    pub points: Vec<[f64; 2]>,
    pub adj: Vec<Vec<u32>>,
    pub border: Vec<usize>,
}

impl FreeGrid {
    /// Grid of spacing `h` over the object's bounds grown by `margin`.
    pub fn new(rings: &Rings, h: f64, margin: f64, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in rings.iter().flatten() {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let nx = ((hi[0] - lo[0] + 2.0 * margin) / h).ceil() as usize + 1;
        let ny = ((hi[1] - lo[1] + 2.0 * margin) / h).ceil() as usize + 1;
        let mut id = vec![usize::MAX; nx * ny];
        let mut points = Vec::new();
        let mut border = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let jit = |r: &mut ChaCha8Rng| (r.random::<f64>() - 0.5) * 0.4 * h;
                let p = [
                    lo[0] - margin + i as f64 * h + jit(&mut rng),
                    lo[1] - margin + j as f64 * h + jit(&mut rng),
                ];
                if !inside(rings, p) {
                    id[j * nx + i] = points.len();
                    if i == 0 || j == 0 || i + 1 == nx || j + 1 == ny {
                        border.push(points.len());
                    }
                    points.push(p);
                }
            }
        }
        let g = points.len();
        let eps = 1e-9 * h;
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); g];
        for j in 0..ny {
            for i in 0..nx {
                let u = id[j * nx + i];
                if u == usize::MAX {
                    continue;
                }
                for (di, dj) in [(1i64, 0i64), (0, 1), (1, 1), (1, -1)] {
                    let (ii, jj) = (i as i64 + di, j as i64 + dj);
                    if ii < 0 || jj < 0 || ii >= nx as i64 || jj >= ny as i64 {
                        continue;
                    }
                    let v = id[jj as usize * nx + ii as usize];
                    if v != usize::MAX && segment_clear(rings, points[u], points[v], eps) {
                        adj[u].push(v as u32);
                        adj[v].push(u as u32);
                    }
                }
            }
        }
        FreeGrid {
            points,
            adj,
            border,
        }
    }
}

impl Oracle {
    /// Grid of spacing `h` over the object's bounds grown by `margin`,
    /// jittered by up to `0.2 h` (seeded).
    pub fn new(rings: &Rings, h: f64, margin: f64, seed: u64) -> Self {
        let FreeGrid {
            points,
            adj,
            border,
        } = FreeGrid::new(rings, h, margin, seed);
        let sep = |u: usize, v: usize| {
            let (p, q) = (points[u], points[v]);
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
        };
        let value = pair_bottleneck(&adj, &border, sep);
        Oracle {
            points,
            value,
            spacing: h,
        }
    }

    /// Number of free grid points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// The oracle's value for the ordered grid pair (u, v).
    pub fn at(&self, u: usize, v: usize) -> f64 {
        self.value[u * self.points.len() + v]
    }
}

/// The oracle's search over ordered pairs of grid points (u, v): one finger
/// moves along a grid edge at a time; a path's value is its largest
/// separation `sep`. Starts at the pairs (u, u) of points connected to the
/// border (the unbounded region); unreached pairs stay ∞.
pub fn pair_bottleneck(
    adj: &[Vec<u32>],
    border: &[usize],
    sep: impl Fn(usize, usize) -> f64,
) -> Vec<f64> {
    let g = adj.len();
    let outer = reached_from(adj, border);
    let mut value = vec![f64::INFINITY; g * g];
    let mut heap = BinaryHeap::new();
    for u in (0..g).filter(|&u| outer[u]) {
        value[u * g + u] = 0.0;
        heap.push(Reverse((0u64, (u * g + u) as u64)));
    }
    while let Some(Reverse((bits, node))) = heap.pop() {
        let d = f64::from_bits(bits);
        let node = node as usize;
        if d > value[node] {
            continue;
        }
        let (u, v) = (node / g, node % g);
        let moves = adj[u]
            .iter()
            .map(|&u2| (u2 as usize, v))
            .chain(adj[v].iter().map(|&v2| (u, v2 as usize)));
        for (a, b) in moves {
            let next = a * g + b;
            let nd = d.max(sep(a, b));
            if nd < value[next] {
                value[next] = nd;
                heap.push(Reverse((nd.to_bits(), next as u64)));
            }
        }
    }
    value
}

/// The grid points connected to the border (the unbounded region).
fn reached_from(adj: &[Vec<u32>], border: &[usize]) -> Vec<bool> {
    let mut outer = vec![false; adj.len()];
    let mut stack = border.to_vec();
    for &b in border {
        outer[b] = true;
    }
    while let Some(u) = stack.pop() {
        for &v in &adj[u] {
            if !outer[v as usize] {
                outer[v as usize] = true;
                stack.push(v as usize);
            }
        }
    }
    outer
}

/// Distance from `p` to segment `[a, b]`, in any dimension.
pub fn point_segment<const D: usize>(p: [f64; D], a: [f64; D], b: [f64; D]) -> f64 {
    let ab: [f64; D] = std::array::from_fn(|i| b[i] - a[i]);
    let len2: f64 = ab.iter().map(|x| x * x).sum();
    let t = if len2 == 0.0 {
        0.0
    } else {
        ((0..D).map(|i| (p[i] - a[i]) * ab[i]).sum::<f64>() / len2).clamp(0.0, 1.0)
    };
    (0..D)
        .map(|i| (p[i] - a[i] - t * ab[i]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The stretching oracles' search, the mirror of [`pair_bottleneck`], over
/// ordered pairs of grid points (u, v): one finger moves along a grid edge
/// at a time, the move's value the least distance from the other finger to
/// that edge, a path's value its least move. Starts at the targets, pairs
/// with one finger on a border point and the other connected to the
/// border, valued at their separation; unreached pairs stay −∞ (a finger
/// shut in).
pub fn pair_widest<const D: usize>(
    points: &[[f64; D]],
    adj: &[Vec<u32>],
    border: &[usize],
) -> Vec<f64> {
    let g = points.len();
    let outer = reached_from(adj, border);
    let mut on_border = vec![false; g];
    for &b in border {
        on_border[b] = true;
    }
    let sep = |u: usize, v: usize| {
        (0..D)
            .map(|i| (points[u][i] - points[v][i]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    // A max-heap on separation bits (separations are non-negative).
    let mut value = vec![f64::NEG_INFINITY; g * g];
    let mut heap = BinaryHeap::new();
    for u in 0..g {
        for v in 0..g {
            if (on_border[u] && outer[v]) || (on_border[v] && outer[u]) {
                let f = sep(u, v);
                value[u * g + v] = f;
                heap.push((f.to_bits(), u * g + v));
            }
        }
    }
    while let Some((bits, x)) = heap.pop() {
        let d = f64::from_bits(bits);
        if d < value[x] {
            continue;
        }
        let (u, v) = (x / g, x % g);
        let moves = adj[u]
            .iter()
            .map(|&u2| {
                (
                    u2 as usize * g + v,
                    point_segment(points[v], points[u], points[u2 as usize]),
                )
            })
            .chain(adj[v].iter().map(|&v2| {
                (
                    u * g + v2 as usize,
                    point_segment(points[u], points[v], points[v2 as usize]),
                )
            }));
        for (next, m) in moves {
            let nd = d.min(m);
            if nd > value[next] {
                value[next] = nd;
                heap.push((nd.to_bits(), next));
            }
        }
    }
    value
}

/// Compares the solver with the oracle at every grid placement. Returns the
/// largest `oracle − solver` over placements where the oracle is finite.
/// Panics if the solver ever exceeds the oracle (beyond rounding).
pub fn check_against_oracle(
    rings: &Rings,
    s: &cagecheck::solve::PlanarSolution,
    oracle: &Oracle,
) -> f64 {
    use cagecheck::cage::Placement;
    let g = oracle.len();
    let mut worst_gap: f64 = 0.0;
    for u in 0..g {
        for v in 0..g {
            let x = Placement {
                a: oracle.points[u],
                b: oracle.points[v],
            };
            let answer = s.map.query(&x).unwrap_or_else(|e| {
                panic!("grid placement {x:?} outside the object was rejected: {e}")
            });
            let o = oracle.at(u, v);
            let d = answer.critical_distance;
            assert!(
                d <= o * (1.0 + 1e-9) + 1e-12,
                "solver {d} exceeds oracle {o} at placement {x:?} of {rings:?}"
            );
            if o.is_finite() {
                worst_gap = worst_gap.max(o - d);
            }
        }
    }
    worst_gap
}
