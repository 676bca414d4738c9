//! Polyhedral test solids and a voxel brute-force oracle for 3-D.
//!
//! Solids are unions of cells of an axis-aligned grid; their boundary is
//! emitted as triangles. The oracle shares no code with the solver: its own
//! point-in-mesh test (ray parity), segment–triangle clearance, and
//! bottleneck search over pairs of free grid points with one finger moving
//! at a time along 26-neighbourhood grid edges.
#![allow(dead_code)]

use cagecheck::object::mesh_format::RawMesh;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The boundary of the union of grid cells `[xs[i], xs[i+1]] × …` for
/// which `solid(i, j, k)` holds.
pub fn grid_solid(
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
    let mut faces = Vec::new();
    let id = |p: [f64; 3], vertices: &mut Vec<[f64; 3]>| match vertices.iter().position(|&q| q == p)
    {
        Some(i) => i,
        None => {
            vertices.push(p);
            vertices.len() - 1
        }
    };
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
                    let v: Vec<usize> = q.iter().map(|&p| id(p, &mut vertices)).collect();
                    faces.push(vec![v[0], v[1], v[2]]);
                    faces.push(vec![v[0], v[2], v[3]]);
                }
            }
        }
    }
    RawMesh { vertices, faces }
}

/// The paper's Fig. 1(b): an I-beam (flange width `wf`, web `w`, flange
/// thickness `t`, height `h`, length `l`) between end plates of thickness
/// `p` covering its outline; the pockets open only sideways.
pub fn sandwiched_i_beam(wf: f64, w: f64, t: f64, h: f64, l: f64, p: f64) -> RawMesh {
    let xs = [-wf / 2.0, -w / 2.0, w / 2.0, wf / 2.0];
    let ys = [-h / 2.0, -h / 2.0 + t, h / 2.0 - t, h / 2.0];
    let zs = [-l / 2.0 - p, -l / 2.0, l / 2.0, l / 2.0 + p];
    grid_solid(&xs, &ys, &zs, |i, j, k| {
        !((i == 0 || i == 2) && j == 1 && k == 1)
    })
}

/// A square cup open at the top: outer [-l, l]² × [0, h], cavity
/// [-c, c]² × [b, h].
pub fn cup(l: f64, c: f64, b: f64, h: f64) -> RawMesh {
    let xs = [-l, -c, c, l];
    grid_solid(&xs, &xs, &[0.0, b, h], |i, j, k| {
        !(i == 1 && j == 1 && k == 1)
    })
}

/// An orthogonal polygon, given as filled cells of a planar grid, extruded
/// to length `len` between end plates of thickness `p` that overhang the
/// grid by `over` on every side.
pub fn plated_prism(
    xs: &[f64],
    ys: &[f64],
    filled: impl Fn(usize, usize) -> bool,
    len: f64,
    p: f64,
    over: f64,
) -> RawMesh {
    let mut gx = vec![xs[0] - over];
    gx.extend_from_slice(xs);
    gx.push(xs[xs.len() - 1] + over);
    let mut gy = vec![ys[0] - over];
    gy.extend_from_slice(ys);
    gy.push(ys[ys.len() - 1] + over);
    let zs = [-len / 2.0 - p, -len / 2.0, len / 2.0, len / 2.0 + p];
    let (nx, ny) = (xs.len() - 1, ys.len() - 1);
    grid_solid(&gx, &gy, &zs, |i, j, k| {
        if k != 1 {
            return true;
        }
        i >= 1 && j >= 1 && i <= nx && j <= ny && filled(i - 1, j - 1)
    })
}

/// Applies `f` to every vertex.
pub fn map_mesh(m: &RawMesh, f: impl Fn([f64; 3]) -> [f64; 3]) -> RawMesh {
    RawMesh {
        vertices: m.vertices.iter().map(|&p| f(p)).collect(),
        faces: m.faces.clone(),
    }
}

/// The rotation matrix of a quaternion `[w, x, y, z]` (normalised first).
pub fn rotation(q: [f64; 4]) -> [[f64; 3]; 3] {
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    let [w, x, y, z] = q.map(|c| c / n);
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// A random rotation (from a random unit quaternion) then translation.
pub fn random_rigid(seed: u64) -> impl Fn([f64; 3]) -> [f64; 3] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let q: [f64; 4] = std::array::from_fn(|_| rng.random::<f64>() * 2.0 - 1.0);
    let t: [f64; 3] = std::array::from_fn(|_| rng.random::<f64>() * 20.0 - 10.0);
    let r = rotation(q);
    move |p: [f64; 3]| {
        std::array::from_fn(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2] + t[i])
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Triangles of a mesh (faces must already be triangles).
pub fn triangles(m: &RawMesh) -> Vec<[[f64; 3]; 3]> {
    m.faces
        .iter()
        .map(|f| [m.vertices[f[0]], m.vertices[f[1]], m.vertices[f[2]]])
        .collect()
}

/// Parameter t in [0, 1] where segment p→q crosses the triangle, if it does
/// (Möller–Trumbore), with the triangle grown by `eps` in its barycentric
/// coordinates so that grazing hits count.
fn segment_hits(p: [f64; 3], q: [f64; 3], tri: &[[f64; 3]; 3], eps: f64) -> Option<f64> {
    let d = sub(q, p);
    let e1 = sub(tri[1], tri[0]);
    let e2 = sub(tri[2], tri[0]);
    let h = cross(d, e2);
    let a = dot(e1, h);
    if a.abs() < 1e-14 {
        return None;
    }
    let f = 1.0 / a;
    let s = sub(p, tri[0]);
    let u = f * dot(s, h);
    let qv = cross(s, e1);
    let v = f * dot(d, qv);
    let t = f * dot(e2, qv);
    (u >= -eps && v >= -eps && u + v <= 1.0 + eps && (-eps..=1.0 + eps).contains(&t)).then_some(t)
}

/// True when segment pq crosses or touches a triangle.
pub fn segment_crosses(tris: &[[[f64; 3]; 3]], p: [f64; 3], q: [f64; 3]) -> bool {
    tris.iter().any(|t| segment_hits(p, q, t, 0.0).is_some())
}

/// Ray parity along a fixed skew direction.
pub fn inside(tris: &[[[f64; 3]; 3]], p: [f64; 3]) -> bool {
    let far = [
        p[0] + 1e3 * 0.5773,
        p[1] + 1e3 * 0.5811,
        p[2] + 1e3 * 0.5735,
    ];
    tris.iter()
        .filter(|t| segment_hits(p, far, t, 0.0).is_some())
        .count()
        % 2
        == 1
}

/// The 3-D oracle: free grid points and the bottleneck value of each
/// ordered pair (∞ where no escapable pair is reachable).
pub struct Oracle3 {
    pub points: Vec<[f64; 3]>,
    pub value: Vec<f64>,
    pub spacing: f64,
}

impl Oracle3 {
    pub fn new(m: &RawMesh, h: f64, margin: f64, seed: u64) -> Self {
        let tris = triangles(m);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &m.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let n: [usize; 3] =
            std::array::from_fn(|k| ((hi[k] - lo[k] + 2.0 * margin) / h).ceil() as usize + 1);
        let mut id = vec![usize::MAX; n[0] * n[1] * n[2]];
        let mut points = Vec::new();
        let mut border = Vec::new();
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let idx = [i, j, k];
                    let p: [f64; 3] = std::array::from_fn(|c| {
                        lo[c] - margin + idx[c] as f64 * h + (rng.random::<f64>() - 0.5) * 0.3 * h
                    });
                    if !inside(&tris, p) {
                        id[(k * n[1] + j) * n[0] + i] = points.len();
                        if (0..3).any(|c| idx[c] == 0 || idx[c] + 1 == n[c]) {
                            border.push(points.len());
                        }
                        points.push(p);
                    }
                }
            }
        }
        let g = points.len();
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); g];
        for k in 0..n[2] as i64 {
            for j in 0..n[1] as i64 {
                for i in 0..n[0] as i64 {
                    let u = id[((k as usize) * n[1] + j as usize) * n[0] + i as usize];
                    if u == usize::MAX {
                        continue;
                    }
                    for dk in -1..=1i64 {
                        for dj in -1..=1i64 {
                            for di in -1..=1i64 {
                                if (dk, dj, di) <= (0, 0, 0) {
                                    continue;
                                }
                                let (a, b, c) = (i + di, j + dj, k + dk);
                                if a < 0
                                    || b < 0
                                    || c < 0
                                    || a >= n[0] as i64
                                    || b >= n[1] as i64
                                    || c >= n[2] as i64
                                {
                                    continue;
                                }
                                let v = id[((c as usize) * n[1] + b as usize) * n[0] + a as usize];
                                if v != usize::MAX
                                    && tris.iter().all(|t| {
                                        segment_hits(points[u], points[v], t, 1e-9).is_none()
                                    })
                                {
                                    adj[u].push(v as u32);
                                    adj[v].push(u as u32);
                                }
                            }
                        }
                    }
                }
            }
        }
        let sep =
            |u: usize, v: usize| dot(sub(points[u], points[v]), sub(points[u], points[v])).sqrt();
        let value = super::pair_bottleneck(&adj, &border, sep);
        Oracle3 {
            points,
            value,
            spacing: h,
        }
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn at(&self, u: usize, v: usize) -> f64 {
        self.value[u * self.points.len() + v]
    }
}

// Boxes and mesh surgery.

/// The unit square's box with no top, its rim a skew quadrilateral: the
/// corners at heights 1, 1.6, 1, 1.6 going round. With `roof`, closed by
/// the cone from the rim's centroid (0.5, 0.5, 1.3) to its four edges: the
/// solid the open box's caps must give.
pub fn saddle_rimmed_box(roof: bool) -> RawMesh {
    let rim = [1.0, 1.6, 1.0, 1.6];
    let corner = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let mut vertices: Vec<[f64; 3]> = corner.iter().map(|c| [c[0], c[1], 0.0]).collect();
    vertices.extend(corner.iter().zip(rim).map(|(c, z)| [c[0], c[1], z]));
    let mut faces = vec![vec![0, 3, 2, 1]];
    for i in 0..4 {
        let j = (i + 1) % 4;
        faces.push(vec![i, j, 4 + j, 4 + i]);
    }
    if roof {
        vertices.push([0.5, 0.5, 1.3]);
        for i in 0..4 {
            faces.push(vec![4 + i, 4 + (i + 1) % 4, 8]);
        }
    }
    RawMesh { vertices, faces }
}

/// An axis-aligned box as 6 outward quads: bottom, top, front (y = min),
/// back, right (x = max), left.
pub fn box_quads(min: [f64; 3], max: [f64; 3]) -> RawMesh {
    let [x0, y0, z0] = min;
    let [x1, y1, z1] = max;
    RawMesh {
        vertices: vec![
            [x0, y0, z0],
            [x1, y0, z0],
            [x1, y1, z0],
            [x0, y1, z0],
            [x0, y0, z1],
            [x1, y0, z1],
            [x1, y1, z1],
            [x0, y1, z1],
        ],
        faces: vec![
            vec![0, 3, 2, 1],
            vec![4, 5, 6, 7],
            vec![0, 1, 5, 4],
            vec![2, 3, 7, 6],
            vec![1, 2, 6, 5],
            vec![0, 4, 7, 3],
        ],
    }
}

/// Every polygon face split as a fan from its first vertex.
pub fn fan(mut m: RawMesh) -> RawMesh {
    m.faces = m
        .faces
        .iter()
        .flat_map(|f| (1..f.len() - 1).map(move |i| vec![f[0], f[i], f[i + 1]]))
        .collect();
    m
}

pub fn box_tris(min: [f64; 3], max: [f64; 3]) -> RawMesh {
    fan(box_quads(min, max))
}

pub fn unit_cube() -> RawMesh {
    box_tris([0.0; 3], [1.0; 3])
}

pub fn reversed(mut m: RawMesh) -> RawMesh {
    for f in &mut m.faces {
        f.reverse();
    }
    m
}

/// Several meshes as one, indices shifted.
pub fn merge(parts: &[RawMesh]) -> RawMesh {
    let mut out = RawMesh::default();
    for p in parts {
        let base = out.vertices.len();
        out.vertices.extend_from_slice(&p.vertices);
        out.faces
            .extend(p.faces.iter().map(|f| f.iter().map(|i| i + base).collect()));
    }
    out
}

// Writers for the three mesh formats the solver reads.

pub fn to_obj(m: &RawMesh) -> String {
    let mut s = String::new();
    for v in &m.vertices {
        s += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    for f in &m.faces {
        let e: Vec<String> = f.iter().map(|i| (i + 1).to_string()).collect();
        s += &format!("f {}\n", e.join(" "));
    }
    s
}

pub fn to_off(m: &RawMesh) -> String {
    let mut s = format!("OFF\n{} {} 0\n", m.vertices.len(), m.faces.len());
    for v in &m.vertices {
        s += &format!("{} {} {}\n", v[0], v[1], v[2]);
    }
    for f in &m.faces {
        let e: Vec<String> = f.iter().map(|i| i.to_string()).collect();
        s += &format!("{} {}\n", f.len(), e.join(" "));
    }
    s
}

pub fn to_ascii_stl(m: &RawMesh) -> String {
    let mut s = String::from("solid test mesh\n");
    for f in &m.faces {
        s += "  facet normal 0 0 0\n    outer loop\n";
        for &i in f {
            let v = m.vertices[i];
            s += &format!("      vertex {} {} {}\n", v[0], v[1], v[2]);
        }
        s += "    endloop\n  endfacet\n";
    }
    s + "endsolid test mesh\n"
}

/// Binary STL with this 80-byte header (padded with spaces). Some exporters
/// start it with "solid", which a reader must not take for ASCII STL.
pub fn to_binary_stl(m: &RawMesh, header: &str) -> Vec<u8> {
    let mut b = header.as_bytes().to_vec();
    b.resize(80, b' ');
    b.extend_from_slice(&(m.faces.len() as u32).to_le_bytes());
    for f in &m.faces {
        b.extend_from_slice(&[0u8; 12]);
        for &i in f {
            for c in m.vertices[i] {
                b.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}
