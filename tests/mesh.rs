//! Polyhedral objects and their file formats: every rejection names the
//! right faces, vertices, edges, lines or bytes; a cube reads the same from
//! OBJ, OFF, ASCII STL and binary STL; orientation, cavities, components,
//! volume, containment and reflex edges match hand-derived values; polygon
//! faces (convex and not) triangulate correctly; rigid motions change
//! nothing; a 2,000-triangle sphere validates quickly.

use cagecheck::object::mesh_format::{
    parse_by_extension, parse_obj, parse_off, parse_stl, FormatError, RawMesh,
};
use cagecheck::object::space::{MeshError, PolyhedralObject};
use proptest::prelude::*;

mod common;
use common::solid::{
    box_quads, box_tris, merge, reversed, rotation, to_ascii_stl, to_binary_stl, to_obj, to_off,
    unit_cube,
};

type P = [f64; 3];

// ---------------------------------------------------------------------------
// Test meshes.

/// A counter-clockwise planar ring extruded from z = 0 to z = h. The caps
/// are single polygon faces (`polygon_caps`) or fans from vertex 0 (valid
/// for rings star-shaped from their first vertex); the sides are quads or
/// triangle pairs.
fn prism(ring: &[[f64; 2]], h: f64, polygon_caps: bool, quad_sides: bool) -> RawMesh {
    let n = ring.len();
    let mut vertices: Vec<P> = ring.iter().map(|p| [p[0], p[1], 0.0]).collect();
    vertices.extend(ring.iter().map(|p| [p[0], p[1], h]));
    let bottom: Vec<usize> = (0..n).rev().collect();
    let top: Vec<usize> = (n..2 * n).collect();
    let mut faces = Vec::new();
    for cap in [bottom, top] {
        if polygon_caps {
            faces.push(cap);
        } else {
            // Fan from vertex 0 (bottom) or n (top).
            let mut c = cap;
            let start = c.iter().position(|&v| v % n == 0).unwrap();
            c.rotate_left(start);
            for i in 1..n - 1 {
                faces.push(vec![c[0], c[i], c[i + 1]]);
            }
        }
    }
    for i in 0..n {
        let j = (i + 1) % n;
        if quad_sides {
            faces.push(vec![i, j, n + j, n + i]);
        } else {
            faces.push(vec![i, j, n + j]);
            faces.push(vec![i, n + j, n + i]);
        }
    }
    RawMesh { vertices, faces }
}

/// The L: [0,2]×[0,1] ∪ [0,1]×[0,2], area 3, reflex corner at (1, 1).
const L_RING: [[f64; 2]; 6] = [
    [0.0, 0.0],
    [2.0, 0.0],
    [2.0, 1.0],
    [1.0, 1.0],
    [1.0, 2.0],
    [0.0, 2.0],
];

/// A tetrahedron on four points, faces outward.
fn tetra(p: [P; 4]) -> RawMesh {
    let d = |a: P, b: P| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let (u, v, w) = (d(p[1], p[0]), d(p[2], p[0]), d(p[3], p[0]));
    let det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
        + u[2] * (v[0] * w[1] - v[1] * w[0]);
    let mut vertices = p.to_vec();
    if det < 0.0 {
        vertices.swap(1, 2);
    }
    RawMesh {
        vertices,
        faces: vec![vec![0, 2, 1], vec![0, 1, 3], vec![0, 3, 2], vec![1, 2, 3]],
    }
}

/// A UV sphere: `slices` around, `stacks` pole to pole, so
/// 2 × slices × (stacks − 1) triangles.
fn uv_sphere(slices: usize, stacks: usize, r: f64) -> RawMesh {
    use std::f64::consts::PI;
    let mut vertices = vec![[0.0, 0.0, r]];
    for i in 1..stacks {
        let phi = PI * i as f64 / stacks as f64;
        for j in 0..slices {
            let theta = 2.0 * PI * j as f64 / slices as f64;
            vertices.push([
                r * phi.sin() * theta.cos(),
                r * phi.sin() * theta.sin(),
                r * phi.cos(),
            ]);
        }
    }
    let south = vertices.len();
    vertices.push([0.0, 0.0, -r]);
    let ring = |i: usize, j: usize| 1 + (i - 1) * slices + j % slices;
    let mut faces = Vec::new();
    for j in 0..slices {
        faces.push(vec![0, ring(1, j), ring(1, j + 1)]);
        for i in 1..stacks - 1 {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i + 1, j),
                ring(i + 1, j + 1),
                ring(i, j + 1),
            );
            faces.push(vec![a, b, c]);
            faces.push(vec![a, c, d]);
        }
        faces.push(vec![south, ring(stacks - 1, j + 1), ring(stacks - 1, j)]);
    }
    RawMesh { vertices, faces }
}

// ---------------------------------------------------------------------------
// Helpers.

#[track_caller]
fn valid(m: &RawMesh) -> (PolyhedralObject, Vec<String>) {
    match PolyhedralObject::new(m) {
        Ok(x) => x,
        Err(e) => panic!("mesh rejected: {e}"),
    }
}

/// The strict refusal of `m` ([`PolyhedralObject::new`]). Repairing it
/// instead either keeps the refusal (nothing to repair: no vertices or
/// faces, a non-finite coordinate, an index out of range), or finds no
/// solid, or gives a solid whose repairs name the refusal.
#[track_caller]
fn rejected(m: &RawMesh) -> MeshError {
    match PolyhedralObject::new(m) {
        Ok(_) => panic!("mesh accepted"),
        Err(e) => {
            // Every message names something; none is empty.
            assert!(!e.to_string().is_empty());
            match PolyhedralObject::repaired(m) {
                Ok((o, notes)) => {
                    assert_eq!(o.repairs().strict_error, Some(e.to_string()));
                    assert!(notes.iter().any(|n| n.contains(&e.to_string())));
                    assert!(o.volume() > 0.0, "{e}: a solid of volume {}", o.volume());
                }
                Err(r) => assert!(
                    r.to_string() == e.to_string()
                        || matches!(r, MeshError::NoSolid { .. } | MeshError::NoTriangles { .. }),
                    "{e}: repaired gives {r}"
                ),
            }
            e
        }
    }
}

/// The object's triangles as coordinates, each rotated to start at its
/// least vertex (orientation kept), sorted: equal for equal objects however
/// their vertices are numbered.
fn canonical(o: &PolyhedralObject) -> Vec<[P; 3]> {
    let v = o.vertices();
    let mut out: Vec<[P; 3]> = o
        .triangles()
        .iter()
        .map(|t| {
            let mut c = t.map(|i| v[i]);
            let k = (0..3)
                .min_by(|&a, &b| c[a].partial_cmp(&c[b]).unwrap())
                .unwrap();
            c.rotate_left(k);
            c
        })
        .collect();
    out.sort_by(|a, b| a.partial_cmp(b).unwrap());
    out
}

fn normal(o: &PolyhedralObject, t: usize) -> P {
    let v = o.vertices();
    let [a, b, c] = o.triangles()[t].map(|i| v[i]);
    let (u, w) = (
        [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
        [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
    );
    [
        u[1] * w[2] - u[2] * w[1],
        u[2] * w[0] - u[0] * w[2],
        u[0] * w[1] - u[1] * w[0],
    ]
}

/// Every triangle's normal points away from `centre` (for convex shapes).
fn faces_away_from(o: &PolyhedralObject, centre: P, tris: std::ops::Range<usize>) -> bool {
    let v = o.vertices();
    tris.into_iter().all(|t| {
        let n = normal(o, t);
        let a = v[o.triangles()[t][0]];
        (0..3).map(|k| n[k] * (a[k] - centre[k])).sum::<f64>() > 0.0
    })
}

#[track_caller]
fn close(a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
}

// ---------------------------------------------------------------------------
// Formats.

#[test]
fn a_cube_reads_the_same_from_every_format() {
    let cube = unit_cube();
    let obj = parse_obj(&to_obj(&cube)).unwrap();
    assert_eq!(obj, cube);
    // OBJ with every kind of entry, relative indices and ignored lines.
    let mut fancy = String::from("# a cube\nmtllib cube.mtl\no cube\ng side\n");
    for v in &cube.vertices {
        fancy += &format!("v {} {} {} 1.0\nvt 0 0\nvn 0 0 1\n", v[0], v[1], v[2]);
    }
    fancy += "usemtl grey\ns off\n";
    for (k, f) in cube.faces.iter().enumerate() {
        let n = cube.vertices.len() as i64;
        let e: Vec<String> = f
            .iter()
            .map(|&i| match k % 4 {
                0 => format!("{}", i as i64 - n),
                1 => format!("{}/{}", i + 1, i + 1),
                2 => format!("{}/{}/{}", i + 1, i + 1, i + 1),
                _ => format!("{}//{}", i as i64 - n, i + 1),
            })
            .collect();
        fancy += &format!("f {}   # face {k}\n", e.join(" "));
    }
    assert_eq!(parse_obj(&fancy).unwrap(), cube);
    let off = parse_off(&to_off(&cube)).unwrap();
    assert_eq!(off, cube);
    let ascii = parse_stl(to_ascii_stl(&cube).as_bytes()).unwrap();
    let binary_bytes = to_binary_stl(&cube, "solid binary, despite the header");
    assert!(binary_bytes.starts_with(b"solid"));
    let binary = parse_stl(&binary_bytes).unwrap();
    // STL repeats every corner; welding shares them again.
    for m in [&ascii, &binary] {
        assert_eq!(m.vertices.len(), 8);
        assert_eq!(m.faces.len(), 12);
    }
    let reference = valid(&cube).0;
    close(reference.volume(), 1.0);
    for m in [&obj, &off, &ascii, &binary] {
        let o = valid(m).0;
        assert_eq!(canonical(&o), canonical(&reference));
        close(o.volume(), 1.0);
        assert_eq!(o.component_count(), 1);
        assert_eq!(o.reflex_edge_count(), 0);
        assert!(o.contains([0.5, 0.5, 0.5]));
        assert!(!o.contains([1.5, 0.5, 0.5]));
    }
    // The same through the extension dispatch, in any case.
    let by_name = [
        ("dir.v2/cube.OBJ", to_obj(&cube).into_bytes()),
        ("cube.Off", to_off(&cube).into_bytes()),
        ("C:\\meshes\\cube.stl", to_ascii_stl(&cube).into_bytes()),
        ("cube.STL", binary_bytes.clone()),
    ];
    for (name, bytes) in by_name {
        let m = parse_by_extension(name, &bytes).unwrap();
        assert_eq!(canonical(&valid(&m).0), canonical(&reference), "{name}");
    }
}

#[test]
fn unknown_extensions_are_named() {
    let e = parse_by_extension("part.ply", b"ply").unwrap_err();
    assert_eq!(
        e,
        FormatError::UnknownExtension {
            name: "part.ply".into(),
            extension: "ply".into()
        }
    );
    assert!(e.to_string().contains("\"ply\""), "{e}");
    // A dot in a folder name is not an extension.
    let e = parse_by_extension("meshes.v2/part", b"").unwrap_err();
    assert!(
        matches!(e, FormatError::UnknownExtension { ref extension, .. } if extension.is_empty())
    );
}

#[test]
fn obj_errors_name_the_line() {
    let cases: Vec<(&str, FormatError)> = vec![
        (
            "v 0 0 0\nv 1 x 0\n",
            FormatError::BadNumber {
                line: 2,
                token: "x".into(),
            },
        ),
        (
            "# c\nv 0 0\n",
            FormatError::TooFewCoordinates { line: 2, found: 2 },
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\n\n# c\nf 1 2/a 3\n",
            FormatError::BadFaceEntry {
                line: 6,
                token: "2/a".into(),
            },
        ),
        (
            "v 0 0 0\nf 1/1/1/1 1 1\n",
            FormatError::BadFaceEntry {
                line: 2,
                token: "1/1/1/1".into(),
            },
        ),
        ("v 0 0 0\nf 0 1 1\n", FormatError::ZeroIndex { line: 2 }),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n# c\nf 1 2 9\nv 0 0 1\n",
            FormatError::IndexPastEnd {
                line: 6,
                index: 9,
                vertices: 4,
            },
        ),
        (
            "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n",
            FormatError::RelativeIndexBeforeStart {
                line: 3,
                index: -3,
                defined: 2,
            },
        ),
        (
            "v 0 0 0\nvx 1 2 3\n",
            FormatError::UnknownKeyword {
                line: 2,
                keyword: "vx".into(),
            },
        ),
        (
            "cstype bspline\n",
            FormatError::FreeForm {
                line: 1,
                keyword: "cstype".into(),
            },
        ),
    ];
    for (text, want) in cases {
        let got = parse_obj(text).unwrap_err();
        assert_eq!(got, want, "{text:?}");
        assert!(got.to_string().starts_with("line "), "{got}");
    }
    // Positive indices past the file's last vertex, once it is read,
    // named as the file numbers them; a mesh built otherwise is checked by
    // the mesh check, from 0.
    assert_eq!(
        parse_obj("v 0 0 0\nv 1 0 0\nf 1 2 4\nv 0 1 0\n").unwrap_err(),
        FormatError::IndexPastEnd {
            line: 3,
            index: 4,
            vertices: 3
        }
    );
    let m = RawMesh {
        vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        faces: vec![vec![0, 1, 3]],
    };
    assert_eq!(
        rejected(&m),
        MeshError::IndexOutOfRange {
            face: 0,
            index: 3,
            vertices: 3
        }
    );
}

#[test]
fn off_variants_and_errors() {
    // Counts on the header line, colours after vertices and faces, comments.
    let text = "COFF 4 4 6 # a tetrahedron\n\
                0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n0 0 1 1 1 1 1\n\
                # faces\n3 0 2 1 0.5 0.5 0.5\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    let m = parse_off(text).unwrap();
    assert_eq!(m.vertices[3], [0.0, 0.0, 1.0]);
    assert_eq!(m.faces[0], vec![0, 2, 1]);
    close(valid(&m).0.volume(), 1.0 / 6.0);

    let head = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n";
    let cases: Vec<(String, FormatError)> = vec![
        (
            String::new(),
            FormatError::UnexpectedEnd {
                line: 0,
                expected: "the OFF header".into(),
            },
        ),
        (
            "# only comments\nPLY\n".into(),
            FormatError::MissingOffHeader {
                line: 2,
                found: "PLY".into(),
            },
        ),
        (
            "4OFF\n".into(),
            FormatError::UnsupportedOffHeader {
                line: 1,
                header: "4OFF".into(),
            },
        ),
        (
            "OFF BINARY\n".into(),
            FormatError::UnsupportedOffHeader {
                line: 1,
                header: "OFF BINARY".into(),
            },
        ),
        (
            "OFF\n3 x 0\n".into(),
            FormatError::BadOffCounts {
                line: 2,
                found: "3 x 0".into(),
            },
        ),
        (
            "OFF\n3\n".into(),
            FormatError::BadOffCounts {
                line: 2,
                found: "3".into(),
            },
        ),
        (
            "OFF\n# c\n3 1 0\n0 0 0\n1 0 0\n".into(),
            FormatError::UnexpectedEnd {
                line: 5,
                expected: "vertex 2 of 3".into(),
            },
        ),
        (
            "OFF\n3 1 0\n0 0 0\n1 0 zero\n".into(),
            FormatError::BadNumber {
                line: 4,
                token: "zero".into(),
            },
        ),
        (
            format!("{head}4 0 1 2\n"),
            FormatError::BadFaceSize {
                line: 6,
                declared: 4,
                found: 3,
            },
        ),
        (
            format!("{head}3 0 -1 2\n"),
            FormatError::BadFaceEntry {
                line: 6,
                token: "-1".into(),
            },
        ),
        (
            format!("{head}3 0 1 2\n\n3 0 1 2\n"),
            FormatError::TrailingData { line: 8 },
        ),
        (
            head.to_string(),
            FormatError::UnexpectedEnd {
                line: 5,
                expected: "face 0 of 1".into(),
            },
        ),
    ];
    for (text, want) in cases {
        assert_eq!(parse_off(&text).unwrap_err(), want, "{text:?}");
    }
    // A huge declared count fails on the missing data, not on allocation.
    let e = parse_off("OFF\n999999999999 1 0\n0 0 0\n").unwrap_err();
    assert!(
        matches!(e, FormatError::UnexpectedEnd { line: 3, .. }),
        "{e}"
    );
}

#[test]
fn stl_errors_name_the_line_or_triangle() {
    let facet =
        "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n";
    let cases: Vec<(String, FormatError)> = vec![
        (
            format!("{facet}vertex 1 1 1\n"),
            FormatError::Expected {
                line: 7,
                expected: "endloop",
                found: "vertex".into(),
            },
        ),
        (
            "solid x\nfacet normal 0 0 0\n".into(),
            FormatError::UnexpectedEnd {
                line: 2,
                expected: "outer".into(),
            },
        ),
        (
            format!("{facet}endloop\nendfacet\nfacet normal 0 0\nouter loop\n"),
            FormatError::BadNumber {
                line: 10,
                token: "outer".into(),
            },
        ),
        (
            "solid x\n  vertex 0 0 0\n".into(),
            FormatError::Expected {
                line: 2,
                expected: "facet or endsolid",
                found: "vertex".into(),
            },
        ),
        (
            "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 nan 0\n".into(),
            FormatError::AsciiStlNonFinite { line: 5 },
        ),
        ("abc".into(), FormatError::StlTooShort { len: 3 }),
    ];
    for (text, want) in cases {
        assert_eq!(parse_stl(text.as_bytes()).unwrap_err(), want, "{text:?}");
    }
    // Several solids, upper-case keywords, an empty solid.
    let two = format!(
        "{}{}SOLID empty\nENDSOLID empty\n",
        to_ascii_stl(&tetra([
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0]
        ])),
        to_ascii_stl(&tetra([
            [5.0; 3],
            [6.0, 5.0, 5.0],
            [5.0, 6.0, 5.0],
            [5.0, 5.0, 6.0]
        ]))
        .to_uppercase()
    );
    let m = parse_stl(two.as_bytes()).unwrap();
    assert_eq!((m.vertices.len(), m.faces.len()), (8, 8));
    assert_eq!(valid(&m).0.component_count(), 2);
    assert_eq!(
        rejected(&parse_stl(b"solid nothing\nendsolid nothing\n").unwrap()),
        MeshError::NoVertices
    );

    // Binary: a NaN at triangle 1, vertex 2, y.
    let cube = unit_cube();
    let mut bytes = to_binary_stl(&cube, "solid binary, despite the header");
    let offset = 84 + 50 + 12 + 2 * 12 + 4;
    bytes[offset..offset + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    assert_eq!(
        parse_stl(&bytes).unwrap_err(),
        FormatError::BinaryStlNonFinite {
            triangle: 1,
            offset
        }
    );
    // Truncated binary: the size no longer matches the count, so it is read
    // as ASCII; its header starts with "solid", but it holds NUL bytes, so
    // the error is about the size.
    let mut bytes = to_binary_stl(&cube, "solid binary, despite the header");
    bytes.pop();
    let e = parse_stl(&bytes).unwrap_err();
    assert_eq!(
        e,
        FormatError::StlSize {
            len: 84 + 12 * 50 - 1,
            count: 12,
            expected: 84 + 12 * 50
        }
    );
    bytes[..5].copy_from_slice(b"mesh ");
    assert!(matches!(
        parse_stl(&bytes).unwrap_err(),
        FormatError::StlSize { count: 12, .. }
    ));
}

#[test]
fn stl_welds_only_equal_coordinates() {
    // Two facets sharing an edge, written twice; plus −0 against +0.
    let text = "solid s\n\
        facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n\
        facet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex -0 1 0\nendloop\nendfacet\n\
        facet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 1e-300\nendloop\nendfacet\n\
        endsolid s\n";
    let m = parse_stl(text.as_bytes()).unwrap();
    assert_eq!(m.vertices.len(), 5);
    assert_eq!(m.faces, vec![vec![0, 1, 2], vec![1, 3, 2], vec![1, 3, 4]]);
}

// ---------------------------------------------------------------------------
// Rejections.

#[test]
fn empty_meshes_and_bad_vertices() {
    assert_eq!(rejected(&RawMesh::default()), MeshError::NoVertices);
    let mut m = unit_cube();
    m.faces.clear();
    assert_eq!(rejected(&m), MeshError::NoFaces);
    let mut m = unit_cube();
    m.vertices[5][1] = f64::NAN;
    assert!(matches!(
        rejected(&m),
        MeshError::NonFinite { vertex: 5, .. }
    ));
    // Even an unused vertex must be finite.
    let mut m = unit_cube();
    m.vertices.push([f64::INFINITY, 0.0, 0.0]);
    assert!(matches!(
        rejected(&m),
        MeshError::NonFinite { vertex: 8, .. }
    ));
    // Finite, but too far out for the geometry's products.
    let mut m = unit_cube();
    m.vertices[3][2] = -2e100;
    assert!(matches!(
        rejected(&m),
        MeshError::OutOfRange { vertex: 3, .. }
    ));
}

#[test]
fn bad_faces_are_named() {
    let text = format!(
        "{}3 0 1 8\n",
        to_off(&unit_cube()).replace("8 12 0", "8 13 0")
    );
    let m = parse_off(&text).unwrap();
    assert_eq!(
        rejected(&m),
        MeshError::IndexOutOfRange {
            face: 12,
            index: 8,
            vertices: 8
        }
    );
    let with = |face: Vec<usize>| {
        let mut m = unit_cube();
        m.faces.insert(3, face);
        m
    };
    assert_eq!(
        rejected(&with(vec![0, 1, 0])),
        MeshError::TooFewVertices {
            face: 3,
            distinct: 2
        }
    );
    assert_eq!(
        rejected(&with(vec![0, 1])),
        MeshError::TooFewVertices {
            face: 3,
            distinct: 2
        }
    );
    let cube = unit_cube();
    assert_eq!(
        rejected(&with(vec![0, 3, 2, 3, 1])),
        MeshError::RepeatedVertex {
            face: 3,
            vertex: 3,
            point: cube.vertices[3]
        }
    );
}

#[test]
fn coincident_vertices_are_named() {
    let mut m = unit_cube();
    m.vertices.push(m.vertices[6]);
    let f = m.faces.iter().position(|f| f.contains(&6)).unwrap();
    for v in &mut m.faces[f] {
        if *v == 6 {
            *v = 8;
        }
    }
    assert!(matches!(
        rejected(&m),
        MeshError::CoincidentVertices {
            first: 6,
            second: 8,
            point
        } if point == [1.0; 3]
    ));
}

#[test]
fn degenerate_non_planar_and_non_simple_faces() {
    // A zero-area triangle (exactly collinear) added as face 12.
    let mut m = unit_cube();
    m.vertices.push([0.5, 0.0, 0.0]);
    m.faces.push(vec![0, 1, 8]);
    assert_eq!(rejected(&m), MeshError::Degenerate { face: 12 });
    // Collinear with awkward coordinates: still exactly collinear.
    let mut m = unit_cube();
    m.vertices.push([0.1, 0.2, 0.3]);
    m.vertices.push([0.2, 0.4, 0.6]);
    m.faces.insert(0, vec![0, 8, 9]);
    assert_eq!(rejected(&m), MeshError::Degenerate { face: 0 });
    // A 4-gon whose vertices are all collinear.
    let mut m = box_quads([0.0; 3], [1.0; 3]);
    m.vertices.push([0.25, 0.0, 0.0]);
    m.vertices.push([0.5, 0.0, 0.0]);
    m.faces.push(vec![0, 8, 9, 1]);
    assert_eq!(rejected(&m), MeshError::Degenerate { face: 6 });
    // The top quad (face 1) bent: vertex 6 raised.
    let mut m = box_quads([0.0; 3], [1.0; 3]);
    m.vertices[6][2] = 1.1;
    assert!(matches!(rejected(&m), MeshError::NonPlanar { face: 1, distance } if distance > 0.01));
    // The top quad as a bow-tie.
    let mut m = box_quads([0.0; 3], [1.0; 3]);
    m.faces[1] = vec![4, 5, 7, 6];
    assert_eq!(rejected(&m), MeshError::NotSimple { face: 1 });
    // A face doubling back along itself (a spike): 0 → 1 → (0.5, 0, 0) ...
    let mut m = box_quads([0.0; 3], [1.0; 3]);
    m.vertices.push([0.5, 0.0, 0.0]);
    m.faces[2] = vec![0, 1, 8, 5, 4];
    assert_eq!(rejected(&m), MeshError::NotSimple { face: 2 });
}

#[test]
fn non_manifold_edges_and_vertices() {
    // Two tetrahedra sharing edge 0-1 (4 faces on it).
    let a = tetra([[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    let b = tetra([
        [0.0; 3],
        [1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, -1.0],
    ]);
    let mut m = merge(&[a.clone(), b]);
    // Let b use a's vertices 0 and 1.
    for f in &mut m.faces[4..] {
        for v in f {
            *v = match *v {
                4 => 0,
                5 => 1,
                x => x,
            };
        }
    }
    let faces_on_01: Vec<usize> = (0..8)
        .filter(|&f| m.faces[f].contains(&0) && m.faces[f].contains(&1))
        .collect();
    assert_eq!(faces_on_01.len(), 4);
    assert_eq!(
        rejected(&m),
        MeshError::NonManifoldEdge {
            edge: [0, 1],
            ends: [[0.0; 3], [1.0, 0.0, 0.0]],
            faces: faces_on_01
        }
    );
    // Two tetrahedra sharing only vertex 0: two fans there.
    let b = tetra([
        [0.0; 3],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, -1.0],
    ]);
    let mut m = merge(&[a, b]);
    for f in &mut m.faces[4..] {
        for v in f {
            if *v == 4 {
                *v = 0;
            }
        }
    }
    assert_eq!(
        rejected(&m),
        MeshError::NonManifoldVertex {
            vertex: 0,
            point: [0.0; 3],
            fans: 2
        }
    );
}

#[test]
fn open_meshes_list_their_boundary() {
    let mut m = box_quads([0.0; 3], [1.0; 3]);
    m.faces.remove(1); // the top, 4 5 6 7
    assert_eq!(
        rejected(&m),
        MeshError::NotClosed {
            count: 4,
            examples: vec![[4, 5], [4, 7], [5, 6], [6, 7]],
            first: [m.vertices[4], m.vertices[5]],
        }
    );
    // A 5×5 grid of squares: 20 boundary edges, 10 listed.
    let n = 5;
    let id = |i: usize, j: usize| i * (n + 1) + j;
    let grid = RawMesh {
        vertices: (0..=n)
            .flat_map(|i| (0..=n).map(move |j| [i as f64, j as f64, 0.0]))
            .collect(),
        faces: (0..n)
            .flat_map(|i| {
                (0..n).map(move |j| vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)])
            })
            .collect(),
    };
    match rejected(&grid) {
        MeshError::NotClosed {
            count,
            examples,
            first,
        } => {
            assert_eq!(first, examples[0].map(|v| grid.vertices[v]));
            assert_eq!(count, 4 * n);
            assert_eq!(examples.len(), 10);
            for [a, b] in examples {
                assert!(a < b);
                let on_rim = |v: usize| {
                    let (i, j) = (v / (n + 1), v % (n + 1));
                    i == 0 || i == n || j == 0 || j == n
                };
                assert!(on_rim(a) && on_rim(b), "{a}-{b}");
            }
        }
        e => panic!("{e}"),
    }
}

#[test]
fn inconsistent_orientation_names_both_faces() {
    let mut m = unit_cube();
    m.faces[3].reverse();
    match rejected(&m) {
        MeshError::InconsistentOrientation {
            face_a,
            face_b,
            edge,
        } => {
            assert!(face_a < face_b);
            assert!(face_a == 3 || face_b == 3, "{face_a} {face_b}");
            // Both traverse `edge` in the same direction.
            for f in [face_a, face_b] {
                let face = &m.faces[f];
                let k = face.len();
                assert!(
                    (0..k).any(|i| [face[i], face[(i + 1) % k]] == edge),
                    "face {f} {face:?} lacks {edge:?}"
                );
            }
        }
        e => panic!("{e}"),
    }
}

#[test]
fn intersecting_faces_are_named() {
    // A tetrahedron (faces 0-3, face 3 the slanted x+y+z=2) pierced by the
    // tip of another (faces 4-6 its sides, 7 its base) through face 3 only.
    let a = tetra([[0.0; 3], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]);
    let s2 = std::f64::consts::SQRT_2;
    let s6 = 6f64.sqrt();
    let base = |t: f64| {
        let (c, s) = (0.3 * t.cos(), 0.3 * t.sin());
        [
            1.5 + c / s2 + s / s6,
            1.5 - c / s2 + s / s6,
            1.5 - 2.0 * s / s6,
        ]
    };
    let b = tetra([[0.5; 3], base(0.0), base(2.1), base(4.2)]);
    assert_eq!(
        rejected(&merge(&[a, b])),
        MeshError::SelfIntersection {
            face_a: 3,
            face_b: 4
        }
    );
    // Two cubes touching (B on A's top, shifted half a side): no shared or
    // coincident vertex, but B's bottom lies on A's top (faces 2, 3).
    let m = merge(&[unit_cube(), box_tris([0.5, 0.0, 1.0], [1.5, 1.0, 2.0])]);
    match rejected(&m) {
        MeshError::SelfIntersection { face_a, face_b } => {
            assert!(face_a == 2 || face_a == 3, "{face_a}");
            assert!((12..24).contains(&face_b), "{face_b}");
        }
        e => panic!("{e}"),
    }
    // One surface through itself: a cube's corner pushed through its bottom.
    let mut m = unit_cube();
    m.vertices[6] = [0.3, 0.4, -0.5];
    match rejected(&m) {
        MeshError::SelfIntersection { face_a, face_b } => {
            assert_ne!(face_a, face_b);
            assert!(m.faces[face_a].contains(&6) || m.faces[face_b].contains(&6));
        }
        e => panic!("{e}"),
    }
    // Folded flat across a shared edge: vertex 7 moved into the top plane
    // on 5's side of edge 4-6, so face 3 (4 6 7) lies on face 2 (4 5 6).
    let mut m = unit_cube();
    m.vertices[7] = [0.8, 0.2, 1.0];
    assert_eq!(
        rejected(&m),
        MeshError::SelfIntersection {
            face_a: 2,
            face_b: 3
        }
    );
    // Meeting beyond a shared vertex only: with vertex 0 moved out to
    // (-0.5, 1.25, 0.5), face 1 (0 2 1) cuts faces 6 (2 3 7) and 11 (0 7 3),
    // each of which shares just one vertex with it.
    let mut m = unit_cube();
    m.vertices[0] = [-0.5, 1.25, 0.5];
    assert_eq!(
        rejected(&m),
        MeshError::SelfIntersection {
            face_a: 1,
            face_b: 6
        }
    );
    // A tetrahedron nested inside a cube but poking out through a face.
    let m = merge(&[
        unit_cube(),
        tetra([[0.5; 3], [0.6, 0.5, 0.5], [0.5, 0.6, 0.5], [0.5, 0.5, 1.2]]),
    ]);
    match rejected(&m) {
        MeshError::SelfIntersection { face_a, face_b } => {
            assert!(face_a == 2 || face_a == 3, "top of the cube: {face_a}");
            assert!((12..16).contains(&face_b));
        }
        e => panic!("{e}"),
    }
}

// ---------------------------------------------------------------------------
// Accepted meshes.

#[test]
fn an_inward_cube_is_flipped() {
    let (o, notes) = valid(&reversed(unit_cube()));
    assert!(notes.iter().any(|n| n.contains("flipped")), "{notes:?}");
    close(o.volume(), 1.0);
    assert!(faces_away_from(&o, [0.5; 3], 0..12));
    assert_eq!(canonical(&o), canonical(&valid(&unit_cube()).0));
    let (_, notes) = valid(&unit_cube());
    assert!(notes.iter().all(|n| !n.contains("flipped")), "{notes:?}");
}

#[test]
fn a_cube_with_a_cavity() {
    let outer = unit_cube();
    let inner = box_tris([0.25; 3], [0.75; 3]);
    for (inner, flips) in [(inner.clone(), true), (reversed(inner), false)] {
        let (o, notes) = valid(&merge(&[outer.clone(), inner]));
        close(o.volume(), 1.0 - 0.125);
        assert_eq!(o.component_count(), 2);
        assert_eq!(o.cavity_count(), 1);
        assert_eq!(
            notes
                .iter()
                .any(|n| n.contains("cavity") && n.contains("flipped")),
            flips,
            "{notes:?}"
        );
        // Outer faces point away from the centre, the cavity's toward it.
        assert!(faces_away_from(&o, [0.5; 3], 0..12));
        assert!(!(12..24).any(|t| faces_away_from(&o, [0.5; 3], t..t + 1)));
        assert!(!o.contains([0.5, 0.5, 0.5]), "cavity");
        assert!(!o.contains([0.3, 0.7, 0.6]), "cavity");
        assert!(o.contains([0.1, 0.1, 0.1]), "shell");
        assert!(o.contains([0.5, 0.5, 0.9]), "shell");
        assert!(!o.contains([1.5, 0.5, 0.5]), "outside");
        assert!((o.winding_number([0.5; 3])).abs() < 1e-9);
        // The cavity's 12 edges are concave seen from the solid.
        assert_eq!(o.reflex_edge_count(), 12);
    }
}

#[test]
fn nesting_alternates_solid_and_cavity() {
    // Cube 3, cavity 2, island 1: 27 − 8 + 1.
    let m = merge(&[
        reversed(box_tris([0.5; 3], [1.5; 3])),
        box_tris([0.0; 3], [2.0; 3]),
        box_tris([-0.5; 3], [2.5; 3]),
    ]);
    let (o, _) = valid(&m);
    close(o.volume(), 20.0);
    assert_eq!((o.component_count(), o.cavity_count()), (3, 1));
    assert!(o.contains([1.0; 3]), "island");
    assert!(!o.contains([0.2; 3]), "cavity");
    assert!(o.contains([-0.2; 3]), "shell");
    assert!(!o.contains([3.0; 3]), "outside");
}

#[test]
fn disjoint_cubes_are_two_components() {
    let (o, notes) = valid(&merge(&[unit_cube(), box_tris([2.0; 3], [3.0; 3])]));
    assert_eq!(o.component_count(), 2);
    assert_eq!(o.cavity_count(), 0);
    close(o.volume(), 2.0);
    assert!(o.contains([0.5; 3]) && o.contains([2.5; 3]));
    assert!(!o.contains([1.5; 3]));
    assert!(
        notes.iter().any(|n| n.contains("2 components")),
        "{notes:?}"
    );
}

#[test]
fn quad_faces_are_triangulated() {
    let (o, notes) = valid(&box_quads([0.0; 3], [1.0; 3]));
    assert_eq!(o.triangles().len(), 12);
    close(o.volume(), 1.0);
    assert_eq!(o.reflex_edge_count(), 0);
    assert!(faces_away_from(&o, [0.5; 3], 0..12));
    let mut sources = o.triangle_sources().to_vec();
    sources.dedup();
    assert_eq!(sources, (0..6).collect::<Vec<_>>());
    assert!(
        notes
            .iter()
            .any(|n| n.starts_with("6 polygon faces triangulated")),
        "{notes:?}"
    );
    // Through OBJ with 4-vertex faces.
    let m = parse_obj(&to_obj(&box_quads([0.0; 3], [1.0; 3]))).unwrap();
    assert_eq!(valid(&m).0.triangles().len(), 12);
}

#[test]
fn unused_vertices_are_dropped() {
    let mut m = unit_cube();
    m.vertices.insert(0, [9.0; 3]);
    m.vertices.push([-9.0; 3]);
    for f in &mut m.faces {
        for v in f {
            *v += 1;
        }
    }
    let (o, notes) = valid(&m);
    assert_eq!(o.vertices().len(), 8);
    assert_eq!(o.vertex_sources(), &[1, 2, 3, 4, 5, 6, 7, 8]);
    assert_eq!(o.bounds().min, [0.0; 3]);
    assert_eq!(o.bounds().max, [1.0; 3]);
    assert!(
        notes.iter().any(|n| n == "2 unused vertices dropped"),
        "{notes:?}"
    );
}

#[test]
fn l_prism_reflex_edges_and_polygon_caps() {
    // All triangles: caps as fans, sides as pairs. One concave edge.
    let (o, _) = valid(&prism(&L_RING, 1.0, false, false));
    assert_eq!(o.reflex_edge_count(), 1);
    close(o.volume(), 3.0);
    assert!(o.contains([0.5, 0.5, 0.5]) && o.contains([1.5, 0.5, 0.5]));
    assert!(!o.contains([1.5, 1.5, 0.5]), "in the notch");
    assert_eq!(valid(&unit_cube()).0.reflex_edge_count(), 0);

    // Caps as single non-convex 6-gons, sides as quads.
    for start in 0..6 {
        let mut ring = L_RING.to_vec();
        ring.rotate_left(start);
        let m = prism(&ring, 1.0, true, true);
        let (o, notes) = valid(&m);
        assert!(
            notes.iter().any(|n| n.starts_with("8 polygon faces")),
            "{notes:?}"
        );
        assert_eq!(o.triangles().len(), 20);
        close(o.volume(), 3.0);
        assert_eq!(o.reflex_edge_count(), 1, "start {start}");
        // Each cap becomes 4 triangles facing its way, covering area 3.
        for (cap, z) in [(0, -1.0), (1, 1.0)] {
            let tris: Vec<usize> = (0..o.triangles().len())
                .filter(|&t| o.triangle_sources()[t] == cap)
                .collect();
            assert_eq!(tris.len(), 4);
            let mut area = 0.0;
            for &t in &tris {
                let n = normal(&o, t);
                assert!(n[2] * z > 0.0, "cap {cap} triangle {t} faces {n:?}");
                area += n[2].abs() / 2.0;
            }
            close(area, 3.0);
        }
        assert!(!o.contains([1.5, 1.5, 0.5]));
    }
}

#[test]
fn tessellated_spheres_validate() {
    let r = 1.0;
    for (slices, stacks) in [(32, 32), (100, 100)] {
        let m = uv_sphere(slices, stacks, r);
        let (o, _) = valid(&m);
        let n = o.triangles().len();
        assert_eq!(n, 2 * slices * (stacks - 1));
        let exact = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        assert!(
            o.volume() < exact && o.volume() > 0.98 * exact,
            "{}",
            o.volume()
        );
        assert_eq!(o.reflex_edge_count(), 0);
        assert!(o.contains([0.0; 3]) && o.contains([0.5, 0.3, -0.6]));
        assert!(!o.contains([0.0, 0.0, 1.01]) && !o.contains([2.0, 0.0, 0.0]));
    }
}

// ---------------------------------------------------------------------------
// Rigid motions.

fn apply(r: &[[f64; 3]; 3], t: P, p: P) -> P {
    std::array::from_fn(|i| (0..3).map(|k| r[i][k] * p[k]).sum::<f64>() + t[i])
}

/// Found by the property test below: in the unrotated L the top cap's
/// vertices (0, 2), (1, 1), (2, 0) are collinear; rotated, rounding moves
/// the reflex one off that diagonal, and an ear along it left a sliver
/// whose slightly non-planar triangles pierced the side faces.
#[test]
fn a_rotated_l_cap_leaves_no_sliver() {
    let r = rotation([
        0.7715772181835243,
        -0.26179312219901135,
        -0.5663360388193013,
        -0.08535773445225787,
    ]);
    let mut m = prism(&L_RING, 1.0, true, true);
    for v in &mut m.vertices {
        *v = apply(&r, [-40.34391336183109, 0.0, 0.0], *v);
    }
    let (o, _) = valid(&m);
    close(o.volume(), 3.0);
    assert_eq!(o.reflex_edge_count(), 1);
}

/// A test shape: mesh, volume (0: whatever it validates to), component
/// count, reflex-edge count, and probe points with whether each is inside.
type Shape = (RawMesh, f64, usize, usize, Vec<(P, bool)>);

proptest! {
    #[test]
    fn rigid_motions_keep_validity_and_measures(
        q in prop::array::uniform4(-1.0f64..1.0).prop_filter("a rotation", |q| q.iter().map(|x| x * x).sum::<f64>() > 0.01),
        t in prop::array::uniform3(-50.0f64..50.0),
    ) {
        let r = rotation(q);
        let shapes: Vec<Shape> = vec![
            (
                prism(&L_RING, 1.0, true, true),
                3.0, 1, 1,
                vec![([0.5, 0.5, 0.5], true), ([1.5, 0.5, 0.5], true), ([1.5, 1.5, 0.5], false)],
            ),
            (
                merge(&[box_quads([0.0; 3], [1.0; 3]), box_tris([0.25; 3], [0.75; 3])]),
                0.875, 2, 12,
                vec![([0.5; 3], false), ([0.1; 3], true), ([1.2, 0.5, 0.5], false)],
            ),
            (uv_sphere(12, 8, 2.0), 0.0, 1, 0, vec![([0.0; 3], true), ([0.0, 0.0, 2.1], false)]),
        ];
        for (mesh, volume, components, reflex, probes) in shapes {
            let before = valid(&mesh).0;
            let mut moved = mesh.clone();
            for v in &mut moved.vertices {
                *v = apply(&r, t, *v);
            }
            let after = PolyhedralObject::new(&moved);
            prop_assert!(after.is_ok(), "{:?}", after.err());
            let (after, _) = after.unwrap();
            let v = if volume > 0.0 { volume } else { before.volume() };
            prop_assert!((after.volume() - v).abs() <= 1e-9 * v, "{} vs {}", after.volume(), v);
            prop_assert_eq!(after.component_count(), components);
            prop_assert_eq!(after.reflex_edge_count(), reflex);
            prop_assert_eq!(after.triangles().len(), before.triangles().len());
            for (p, inside) in probes {
                prop_assert_eq!(after.contains(apply(&r, t, p)), inside, "{:?}", p);
            }
        }
    }
}
