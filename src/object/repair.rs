//! Repairing meshes that do not bound a solid as they are: triangle soups,
//! unions of overlapping parts, open, non-manifold or self-intersecting
//! surfaces, near-duplicate vertices, non-planar polygons.
//!
//! [`PolyhedralObject::repaired`] takes what [`PolyhedralObject::new`]
//! accepts unchanged. Otherwise it welds vertices closer than
//! [`WELD_TOLERANCE`] of the object's size, drops faces of zero area and
//! repeated faces, triangulates polygon faces even when they are not planar
//! or not simple, and checks the triangles again: if they now form a closed
//! manifold surface, that is the object. Failing that the object is the
//! *winding-number solid*: the points where the generalized winding number
//! of the triangles (the sum of their signed solid angles over 4π) exceeds
//! 1/2, as in robust inside–outside segmentation of triangle soups. For a
//! closed manifold surface that is exactly its solid; for overlapping parts
//! it is their union.
//!
//! Before that, faces are oriented to agree with their neighbours across
//! edges shared by two faces, and each connected component is oriented by
//! the even-odd rule of [`PolyhedralObject::new`], with one change:
//! components that intersect each other are parts of one solid (their
//! union), so they never count as nesting in each other. Where a
//! component's triangles still have a boundary (holes, and edges where
//! orientations disagree or an odd number of faces meet), cones over it
//! close them (the *caps*); the component is oriented by the signed volume
//! of both, and the winding number counts the caps too: it is then an
//! integer off the triangles and caps, and a small hole is closed by a cap
//! spanning it.
//!
//! The partition of space by the planes of the triangles and caps
//! ([`crate::polytope::partition`]) then has a constant winding number on
//! each leaf, so classifying a leaf at one interior point is exact; the
//! solid leaves are the object's convex pieces, for round fingers and the
//! physics colliders.

use std::collections::HashMap;

use super::mesh_format::RawMesh;
use super::space::{
    compact_vertices, orient_components, triangles_conflict, triangulate_polygon, MeshError,
    PolyhedralObject,
};
use crate::geometry::{collinear, distance, Aabb, Point};
use crate::union_find::DisjointSets;

/// Vertices closer than this fraction of the object's size (the longest
/// side of the used vertices' bounding box) are welded into one.
pub const WELD_TOLERANCE: f64 = 1e-9;

/// How many face indices a line of [`Repairs::lines`] lists.
const LISTED: usize = 10;

/// What [`PolyhedralObject::repaired`] changed or found. Face and vertex
/// indices are those of the input mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Repairs {
    /// Why [`PolyhedralObject::new`] (and so strict mode) refuses the mesh
    /// as it is: the first defect it meets.
    pub strict_error: Option<String>,
    /// Vertices welded onto another vertex within [`WELD_TOLERANCE`].
    pub welded_vertices: usize,
    /// Faces dropped for zero area: fewer than 3 distinct vertices after
    /// welding, or all on one line.
    pub degenerate_faces: Vec<usize>,
    /// Faces dropped as repeats: a triangle listed again (either
    /// orientation) is kept once, with the orientation most of its copies
    /// have; a triangle and its reverse in equal numbers cancel and all go.
    pub repeated_faces: Vec<usize>,
    /// Polygon faces triangulated although not planar.
    pub non_planar_faces: Vec<usize>,
    /// Polygon faces that were not simple, triangulated as a fan.
    pub non_simple_faces: Vec<usize>,
    /// Edges of one triangle only (after welding).
    pub open_edges: usize,
    /// The widest hole: the longest bounding-box diagonal of a connected set
    /// of open edges (0 when there are none).
    pub largest_gap: f64,
    /// Edges of more than two triangles.
    pub non_manifold_edges: usize,
    /// Faces turned over to agree with their neighbours.
    pub reoriented_faces: usize,
    /// Pairs of faces that intersect other than along shared vertices and
    /// edges.
    pub intersecting_faces: usize,
    /// Connected components that intersect another: parts of a union.
    pub unioned_components: usize,
    /// Connected components turned over as a whole (to face out of the
    /// solid, or into their cavity).
    pub flipped_components: usize,
    /// True when the object is the winding-number solid of the triangles;
    /// false when they form a closed manifold surface.
    pub winding_solid: bool,
    /// Triangles of the cones closing the oriented triangles' boundary
    /// (counted in the winding number; 0 when there is none).
    pub cap_triangles: usize,
}

impl Repairs {
    /// True when nothing was repaired.
    pub fn is_empty(&self) -> bool {
        *self == Repairs::default()
    }

    /// One sentence per repair, for people: why strict mode refuses the
    /// mesh, then [`Self::changes`].
    pub fn lines(&self) -> Vec<String> {
        self.strict_error
            .iter()
            .map(|e| format!("not a clean closed surface ({e})"))
            .chain(self.changes())
            .collect()
    }

    /// One sentence per change made or defect found.
    pub fn changes(&self) -> Vec<String> {
        let list = |faces: &[usize]| {
            let shown: Vec<String> = faces.iter().take(LISTED).map(|f| f.to_string()).collect();
            let more = if faces.len() > LISTED { ", …" } else { "" };
            format!("{}{more}", shown.join(", "))
        };
        let mut out = Vec::new();
        if self.welded_vertices > 0 {
            out.push(format!(
                "welded {} vertices onto others within {WELD_TOLERANCE:e} of the object's size",
                self.welded_vertices
            ));
        }
        let faces = [
            (&self.degenerate_faces, "dropped", "faces of zero area"),
            (&self.repeated_faces, "dropped", "repeated faces"),
            (&self.non_planar_faces, "triangulated", "non-planar faces"),
            (
                &self.non_simple_faces,
                "fan-triangulated",
                "non-simple faces",
            ),
        ];
        for (f, verb, what) in faces {
            if !f.is_empty() {
                out.push(format!("{verb} {} {what}: {}", f.len(), list(f)));
            }
        }
        if self.open_edges > 0 {
            out.push(format!(
                "{} open edges (in one face only); the widest hole spans {:.6e}",
                self.open_edges, self.largest_gap
            ));
        }
        if self.non_manifold_edges > 0 {
            out.push(format!(
                "{} edges shared by more than two faces",
                self.non_manifold_edges
            ));
        }
        if self.reoriented_faces > 0 {
            out.push(format!(
                "turned over {} faces to agree with their neighbours",
                self.reoriented_faces
            ));
        }
        if self.intersecting_faces > 0 {
            out.push(format!(
                "{} pairs of faces intersect",
                self.intersecting_faces
            ));
        }
        if self.unioned_components > 0 {
            out.push(format!(
                "{} overlapping components unioned",
                self.unioned_components
            ));
        }
        if self.flipped_components > 0 {
            out.push(format!(
                "turned over {} components (to face out of the solid or into a cavity)",
                self.flipped_components
            ));
        }
        if self.winding_solid && self.cap_triangles > 0 {
            out.push(format!(
                "the solid is where the winding number of the faces and of {} cap triangles closing their boundary exceeds 1/2",
                self.cap_triangles
            ));
        } else if self.winding_solid {
            out.push("the solid is where the faces' winding number exceeds 1/2".to_string());
        }
        out
    }
}

/// Errors no repair can get round: there is no mesh to speak of.
fn repairable(e: &MeshError) -> bool {
    !matches!(
        e,
        MeshError::NoVertices
            | MeshError::NoFaces
            | MeshError::NonFinite { .. }
            | MeshError::OutOfRange { .. }
            | MeshError::IndexOutOfRange { .. }
            | MeshError::Size { .. }
            | MeshError::BadRadius(_)
    )
}

impl PolyhedralObject {
    /// The solid a mesh bounds, repairing what [`Self::new`] refuses (see
    /// the [module docs](self)); a mesh `new` accepts gives exactly its
    /// answer, with no repairs.
    ///
    /// Errors, naming the input at fault: no vertices or faces, a
    /// non-finite coordinate, an index out of range (as `new`); no face
    /// left after dropping degenerate and repeated ones
    /// ([`MeshError::NoTriangles`]); a winding number that never exceeds
    /// 1/2, so no solid ([`MeshError::NoSolid`]). The notes are `new`'s
    /// followed by [`Repairs::lines`]; the repairs are also kept in the
    /// object ([`Self::repairs`]).
    pub fn repaired(mesh: &RawMesh) -> Result<(Self, Vec<String>), MeshError> {
        let refused = match PolyhedralObject::new(mesh) {
            Ok(done) => return Ok(done),
            Err(e) if !repairable(&e) => return Err(e),
            Err(e) => e,
        };
        let points = &mesh.vertices;
        let mut repairs = Repairs {
            strict_error: Some(refused.to_string()),
            ..Repairs::default()
        };
        let rep = weld(points, &mesh.faces, &mut repairs);
        let (triangles, sources) = triangulate(points, &mesh.faces, &rep, &mut repairs);
        let (triangles, sources) = drop_repeats(triangles, sources, &mut repairs);
        if triangles.is_empty() {
            return Err(MeshError::NoTriangles {
                dropped: repairs.degenerate_faces.len() + repairs.repeated_faces.len(),
            });
        }
        let cleaned = RawMesh {
            vertices: points.clone(),
            faces: triangles.iter().map(|t| t.to_vec()).collect(),
        };
        if let Ok((mut object, mut notes)) = PolyhedralObject::new(&cleaned) {
            for s in &mut object.triangle_sources {
                *s = sources[*s];
            }
            notes.extend(repairs.lines());
            object.repairs = Box::new(repairs);
            return Ok((object, notes));
        }
        soup(points, triangles, sources, repairs)
    }
}

/// Welds used vertices within [`WELD_TOLERANCE`] of the size (chains
/// included): each vertex's representative, the least of its set.
fn weld(points: &[Point<3>], faces: &[Vec<usize>], repairs: &mut Repairs) -> Vec<usize> {
    let mut used: Vec<usize> = faces.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    let size = Aabb::of_points(used.iter().map(|&v| points[v])).map_or(0.0, |b| b.longest_side());
    let tolerance = WELD_TOLERANCE * size;
    let mut sets = DisjointSets::new(points.len());
    let mut by_x = used.clone();
    by_x.sort_by(|&i, &j| points[i][0].total_cmp(&points[j][0]));
    for (k, &i) in by_x.iter().enumerate() {
        for &j in &by_x[k + 1..] {
            if points[j][0] - points[i][0] > tolerance {
                break;
            }
            if distance(points[i], points[j]) <= tolerance {
                sets.union(i, j);
            }
        }
    }
    let rep: Vec<usize> = (0..points.len()).map(|v| sets.find(v)).collect();
    repairs.welded_vertices = used.iter().filter(|&&v| rep[v] != v).count();
    rep
}

/// Triangles of every face after welding, with each one's input face;
/// degenerate faces dropped, polygons triangulated even when not planar
/// (by ear clipping in the plane of Newell's normal) or not simple (as a
/// fan).
fn triangulate(
    points: &[Point<3>],
    faces: &[Vec<usize>],
    rep: &[usize],
    repairs: &mut Repairs,
) -> (Vec<[usize; 3]>, Vec<usize>) {
    let mut triangles = Vec::with_capacity(faces.len());
    let mut sources = Vec::with_capacity(faces.len());
    for (f, face) in faces.iter().enumerate() {
        let mut ring: Vec<usize> = Vec::with_capacity(face.len());
        for &v in face {
            if ring.last() != Some(&rep[v]) {
                ring.push(rep[v]);
            }
        }
        while ring.len() > 1 && ring[0] == ring[ring.len() - 1] {
            ring.pop();
        }
        let mut distinct = ring.clone();
        distinct.sort_unstable();
        distinct.dedup();
        if distinct.len() < 3 {
            repairs.degenerate_faces.push(f);
            continue;
        }
        let pieces: Vec<[usize; 3]> = if let [a, b, c] = ring[..] {
            if collinear(points[a], points[b], points[c]) {
                Vec::new()
            } else {
                vec![[a, b, c]]
            }
        } else {
            let attempt = match triangulate_polygon(f, &ring, points, true) {
                Err(MeshError::NonPlanar { .. }) => {
                    repairs.non_planar_faces.push(f);
                    triangulate_polygon(f, &ring, points, false)
                }
                other => other,
            };
            match attempt {
                Ok(t) => t,
                Err(MeshError::NotSimple { .. }) => {
                    repairs.non_simple_faces.push(f);
                    (1..ring.len() - 1)
                        .map(|i| [ring[0], ring[i], ring[i + 1]])
                        .filter(|t| {
                            t[0] != t[1]
                                && t[1] != t[2]
                                && t[0] != t[2]
                                && !collinear(points[t[0]], points[t[1]], points[t[2]])
                        })
                        .collect()
                }
                Err(_) => Vec::new(),
            }
        };
        if pieces.is_empty() {
            repairs.degenerate_faces.push(f);
        }
        for t in pieces {
            triangles.push(t);
            sources.push(f);
        }
    }
    (triangles, sources)
}

/// Keeps one triangle of each set with the same three vertices, with the
/// orientation most of them have; none when the orientations cancel.
fn drop_repeats(
    triangles: Vec<[usize; 3]>,
    sources: Vec<usize>,
    repairs: &mut Repairs,
) -> (Vec<[usize; 3]>, Vec<usize>) {
    let key = |t: &[usize; 3]| {
        let mut k = *t;
        k.sort_unstable();
        k
    };
    // +1 when the triangle is a rotation of its sorted vertices.
    let sign = |t: &[usize; 3]| {
        let k = key(t);
        let rotations = [[k[0], k[1], k[2]], [k[1], k[2], k[0]], [k[2], k[0], k[1]]];
        if rotations.contains(t) {
            1i64
        } else {
            -1
        }
    };
    let mut net: HashMap<[usize; 3], i64> = HashMap::with_capacity(triangles.len());
    for t in &triangles {
        *net.entry(key(t)).or_default() += sign(t);
    }
    let mut kept: HashMap<[usize; 3], bool> = HashMap::new();
    let mut out = (Vec::with_capacity(triangles.len()), Vec::new());
    let mut dropped = Vec::new();
    for (t, s) in triangles.into_iter().zip(sources) {
        let k = key(&t);
        let n = net[&k];
        let keep = n != 0 && n.signum() == sign(&t) && !kept.contains_key(&k);
        if keep {
            kept.insert(k, true);
            out.0.push(t);
            out.1.push(s);
        } else {
            dropped.push(s);
        }
    }
    // A face whose triangles are all dropped as repeats; faces of which
    // some triangles stay are repaired, not dropped.
    dropped.sort_unstable();
    dropped.dedup();
    let mut remaining = out.1.clone();
    remaining.sort_unstable();
    dropped.retain(|f| remaining.binary_search(f).is_err());
    repairs.repeated_faces = dropped;
    out
}

/// The winding-number solid of the triangles: faces oriented to agree with
/// their neighbours, components by the even-odd rule with overlapping ones
/// unioned; its volume from its convex pieces.
fn soup(
    points: &[Point<3>],
    mut triangles: Vec<[usize; 3]>,
    sources: Vec<usize>,
    mut repairs: Repairs,
) -> Result<(PolyhedralObject, Vec<String>), MeshError> {
    repairs.winding_solid = true;
    let n = triangles.len();
    let mut edges: HashMap<(usize, usize), Vec<usize>> = HashMap::with_capacity(3 * n);
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            edges.entry((a.min(b), a.max(b))).or_default().push(t);
        }
    }
    let mut holes = DisjointSets::new(points.len());
    let mut open: Vec<(usize, usize)> = Vec::new();
    for (&(a, b), uses) in &edges {
        match uses.len() {
            1 => {
                holes.union(a, b);
                open.push((a, b));
            }
            2 => {}
            _ => repairs.non_manifold_edges += 1,
        }
    }
    open.sort_unstable();
    repairs.open_edges = open.len();
    repairs.largest_gap = widest_hole(points, &open, &mut holes);

    let component = orient_faces(&mut triangles, &edges, &mut repairs);
    let components = component.iter().copied().max().map_or(0, |c| c + 1);

    // Components that intersect are parts of one union.
    let pairs = intersecting_pairs(points, &triangles, &sources);
    let mut source_pairs: Vec<(usize, usize)> = pairs
        .iter()
        .map(|&(t, u)| (sources[t].min(sources[u]), sources[t].max(sources[u])))
        .collect();
    source_pairs.sort_unstable();
    source_pairs.dedup();
    repairs.intersecting_faces = source_pairs.len();
    let mut groups = DisjointSets::new(components);
    for &(t, u) in &pairs {
        groups.union(component[t], component[u]);
    }
    let group: Vec<usize> = (0..components).map(|c| groups.find(c)).collect();
    repairs.unioned_components = (0..components)
        .filter(|&c| (0..components).any(|d| d != c && group[d] == group[c]))
        .count();

    let oriented = orient_components(
        points,
        &mut triangles,
        &component,
        components,
        &component,
        &group,
    );
    repairs.flipped_components = oriented.flipped;

    let caps = oriented.caps;
    repairs.cap_triangles = caps.len();
    let mut triangles = triangles;
    let used = compact_vertices(points.len(), &mut triangles);
    let vertices: Vec<Point<3>> = used.iter().map(|&i| points[i]).collect();
    let bounds = Aabb::of_points(vertices.iter().copied()).unwrap_or(Aabb {
        min: [0.0; 3],
        max: [0.0; 3],
    });
    let mut object = PolyhedralObject {
        vertices,
        vertex_sources: used,
        triangles,
        triangle_sources: sources,
        components,
        cavities: oriented.cavities,
        volume: 0.0,
        bounds,
        repairs: Box::new(repairs),
        caps,
        crossings: std::sync::OnceLock::new(),
    };
    let (pieces, _, _) = object.convex_pieces();
    if pieces.is_empty() {
        return Err(MeshError::NoSolid {
            triangles: object.triangles.len(),
        });
    }
    object.volume = pieces.iter().map(|p| p.volume()).sum();
    let notes = object.repairs.lines();
    Ok((object, notes))
}

/// The widest hole: the longest bounding-box diagonal of a connected set
/// of open edges (0 when there are none).
fn widest_hole(points: &[Point<3>], open: &[(usize, usize)], holes: &mut DisjointSets) -> f64 {
    let mut ends: HashMap<usize, Vec<Point<3>>> = HashMap::new();
    for &(a, b) in open {
        ends.entry(holes.find(a))
            .or_default()
            .extend([points[a], points[b]]);
    }
    ends.values()
        .filter_map(|e| Aabb::of_points(e.iter().copied()))
        .map(|b| distance(b.min, b.max))
        .fold(0.0, f64::max)
}

/// Orients triangles to agree across edges of exactly two triangles, by a
/// search from each component's first triangle (turning over the smaller
/// share of each component); returns each triangle's component, numbered
/// in order of first triangle.
fn orient_faces(
    triangles: &mut [[usize; 3]],
    edges: &HashMap<(usize, usize), Vec<usize>>,
    repairs: &mut Repairs,
) -> Vec<usize> {
    let n = triangles.len();
    let forward =
        |t: &[usize; 3], a: usize, b: usize| (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b);
    // Neighbours across two-triangle edges, and whether the two traverse
    // the edge the same way (so disagree).
    let mut next: Vec<Vec<(usize, bool)>> = vec![Vec::new(); n];
    for (&(a, b), uses) in edges {
        if let [t, u] = uses[..] {
            let same = forward(&triangles[t], a, b) == forward(&triangles[u], a, b);
            next[t].push((u, same));
            next[u].push((t, same));
        }
    }
    let mut component = vec![usize::MAX; n];
    let mut flip = vec![false; n];
    let mut count = 0;
    for start in 0..n {
        if component[start] != usize::MAX {
            continue;
        }
        let mut members = vec![start];
        component[start] = count;
        let mut k = 0;
        while k < members.len() {
            let t = members[k];
            k += 1;
            for &(u, same) in &next[t] {
                if component[u] == usize::MAX {
                    component[u] = count;
                    flip[u] = flip[t] ^ same;
                    members.push(u);
                }
            }
        }
        let flipped = members.iter().filter(|&&t| flip[t]).count();
        let invert = 2 * flipped > members.len();
        for &t in &members {
            if flip[t] != invert {
                triangles[t].swap(1, 2);
                repairs.reoriented_faces += 1;
            }
        }
        count += 1;
    }
    component
}

/// Every pair of triangles from different input faces that meet other than
/// along the vertices and edges they share: an AABB sweep along x, each
/// pair tested exactly.
fn intersecting_pairs(
    points: &[Point<3>],
    triangles: &[[usize; 3]],
    sources: &[usize],
) -> Vec<(usize, usize)> {
    use rayon::prelude::*;
    let boxes: Vec<Aabb<3>> = triangles
        .iter()
        .map(|t| Aabb::of_points(t.iter().map(|&v| points[v])).expect("three points"))
        .collect();
    let mut order: Vec<usize> = (0..triangles.len()).collect();
    order.sort_by(|&i, &j| boxes[i].min[0].total_cmp(&boxes[j].min[0]));
    let mut pairs: Vec<(usize, usize)> = (0..order.len())
        .into_par_iter()
        .with_min_len(64)
        .flat_map_iter(|oi| {
            let i = order[oi];
            let bi = boxes[i];
            let (boxes, order) = (&boxes, &order);
            order[oi + 1..]
                .iter()
                .copied()
                .take_while(move |&j| boxes[j].min[0] <= bi.max[0])
                .filter(move |&j| {
                    let bj = &boxes[j];
                    sources[i] != sources[j]
                        && (1..3).all(|k| bj.min[k] <= bi.max[k] && bi.min[k] <= bj.max[k])
                        && triangles_conflict(points, triangles[i], triangles[j])
                })
                .map(move |j| (i.min(j), i.max(j)))
                .collect::<Vec<_>>()
        })
        .collect();
    pairs.sort_unstable();
    pairs
}
