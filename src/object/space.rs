//! Polyhedral objects: closed surface meshes checked, triangulated and
//! oriented for the 3-D solver; grown by a finger radius. Meshes that fail
//! the checks are repaired into winding-number solids by
//! [`super::repair`].
//!
//! The surface may have several connected components. They follow the
//! even-odd rule, like the rings of a polygonal object: a component inside
//! an odd number of other components bounds a cavity; separate outer
//! components are separate solids moving as one rigid body. Components may
//! not touch each other or themselves, so the object's interior is an open
//! set whose closure's complement is the free space.
//!
//! Every accept/reject decision about intersections and degeneracy is exact
//! for the input coordinates (Shewchuk's predicates via `robust`). Two
//! measures use a tolerance instead, so that the rounding of a rigid motion
//! does not change the answer: polygon planarity ([`PLANARITY_TOLERANCE`])
//! and the reflex-edge count ([`FLAT_ANGLE_TOLERANCE`]). For the same
//! reason polygon faces are triangulated avoiding slivers where possible: a
//! face that was planar before rounding then yields triangles that clear
//! their neighbours.

use std::collections::HashMap;
use std::sync::OnceLock;

use rayon::prelude::*;

use super::crossings::Crossings;
use super::mesh_format::RawMesh;
pub use super::repair::Repairs;
use super::Fit;
use crate::geometry::MAX_COORDINATE;
use crate::geometry::{
    closest_on_segment, collinear, cross, distance, dot, drop_axis, is_finite, normalized, orient,
    orient3d, projection_axis, segment_meets_triangle, segments_meet, sub, triangles_meet, Aabb,
    Point,
};
use crate::polytope::partition::convex_decomposition;
use crate::polytope::{area, planar_hull, Face, Plane, Polytope, P3};
use crate::union_find::DisjointSets;

/// A polygon face (more than 3 vertices) is non-planar when a vertex lies
/// farther than this fraction of the face's longest bounding-box side from
/// the face's plane (Newell's normal through the vertex centroid).
pub const PLANARITY_TOLERANCE: f64 = 1e-9;

/// Two faces meeting at an edge count as coplanar, so the edge is not
/// reflex, when the dihedral angle exceeds π by at most this many radians.
pub const FLAT_ANGLE_TOLERANCE: f64 = 1e-9;

/// Ear clipping prefers ears whose altitudes, and whose distances to every
/// other vertex of the face, exceed this fraction of the face's longest
/// bounding-box side (falling back to any valid ear when none does).
const EAR_CLEARANCE: f64 = 1e-9;

/// The sizes of object (the longest side of its bounding box) the 3-D
/// solver takes: its answers on the shipped meshes agree with their own
/// at every scale from 1e-40 to 1e75 across, and beyond about 1e80 the
/// products of coordinates leave the range of `f64`. The range keeps a
/// factor of 1e10 and 1e15 inside the scales checked.
pub const SIZE_RANGE: (f64, f64) = (1e-30, 1e60);

/// How many boundary edges [`MeshError::NotClosed`] lists.
pub const LISTED_BOUNDARY_EDGES: usize = 10;

/// What is wrong with a mesh. Vertex and face indices count from 0 in the
/// order of the input [`RawMesh`]; edges are named by their two vertices.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeshError {
    #[error("the mesh has no vertices")]
    NoVertices,
    #[error("the mesh has no faces")]
    NoFaces,
    #[error("vertex {vertex} has a non-finite coordinate {point:?}")]
    NonFinite { vertex: usize, point: [f64; 3] },
    #[error(
        "vertex {vertex} {point:?} lies beyond ±1e100, too far out for the geometry's products"
    )]
    OutOfRange { vertex: usize, point: [f64; 3] },
    #[error(
        "the object is {size:e} across (the longest side of its bounding box), outside the {:e} to {:e} the 3-D solver is checked over: give the mesh in another unit",
        SIZE_RANGE.0, SIZE_RANGE.1
    )]
    Size { size: f64 },
    #[error("face {face} refers to vertex {index}, but the mesh has only {vertices} vertices (indices count from 0)")]
    IndexOutOfRange {
        face: usize,
        index: usize,
        vertices: usize,
    },
    #[error("face {face} has {distinct} distinct vertices; a face needs at least 3")]
    TooFewVertices { face: usize, distinct: usize },
    #[error("face {face} visits vertex {vertex} (at {point:?}) more than once")]
    RepeatedVertex {
        face: usize,
        vertex: usize,
        point: [f64; 3],
    },
    #[error(
        "vertices {first} and {second} are both at {point:?}: the surface would touch itself there (share the vertex instead)"
    )]
    CoincidentVertices {
        first: usize,
        second: usize,
        point: [f64; 3],
    },
    #[error("face {face} has zero area: its vertices are collinear")]
    Degenerate { face: usize },
    #[error("face {face} is not planar: a vertex lies {distance:e} off the face's plane")]
    NonPlanar { face: usize, distance: f64 },
    #[error("face {face} is not a simple polygon: its edges cross, touch or double back")]
    NotSimple { face: usize },
    #[error(
        "edge {edge:?} (from {:?} to {:?}) is shared by {} faces {faces:?}; on a closed surface every edge has exactly 2",
        ends[0], ends[1], faces.len()
    )]
    NonManifoldEdge {
        edge: [usize; 2],
        ends: [[f64; 3]; 2],
        faces: Vec<usize>,
    },
    #[error(
        "the mesh is not closed: {count} edges belong to only one face, among them {examples:?} (the first from {:?} to {:?})",
        first[0], first[1]
    )]
    NotClosed {
        count: usize,
        examples: Vec<[usize; 2]>,
        /// The ends of the first example.
        first: [[f64; 3]; 2],
    },
    #[error(
        "vertex {vertex} at {point:?} is non-manifold: its faces form {fans} separate fans instead of one cycle"
    )]
    NonManifoldVertex {
        vertex: usize,
        point: [f64; 3],
        fans: usize,
    },
    #[error(
        "faces {face_a} and {face_b} are inconsistently oriented: both traverse edge {edge:?} in the same direction"
    )]
    InconsistentOrientation {
        face_a: usize,
        face_b: usize,
        edge: [usize; 2],
    },
    #[error("faces {face_a} and {face_b} intersect other than along a shared vertex or edge")]
    SelfIntersection { face_a: usize, face_b: usize },
    #[error("finger radius {0} must be finite and at least 0")]
    BadRadius(f64),
    #[error("no face is left after dropping {dropped} faces of zero area or repeated: the mesh bounds no solid")]
    NoTriangles { dropped: usize },
    #[error("the winding number of the faces never exceeds 1/2 ({triangles} triangles): they enclose no solid (a flat open sheet, whose cap cancels it, or faces that cancel)")]
    NoSolid { triangles: usize },
}

/// A validated polyhedral object: a closed, manifold, consistently oriented,
/// non-self-intersecting triangle mesh ([`PolyhedralObject::new`]), or the
/// solid a repaired mesh bounds: the points where the generalized winding
/// number of its triangles and caps exceeds 1/2
/// ([`PolyhedralObject::repaired`]).
#[derive(Clone, Debug)]
pub struct PolyhedralObject {
    /// The input vertices some face uses, in input order.
    pub(super) vertices: Vec<Point<3>>,
    /// Input index of each kept vertex.
    pub(super) vertex_sources: Vec<usize>,
    /// Counter-clockwise seen from outside the solid (so cavity boundaries
    /// face into their cavity).
    pub(super) triangles: Vec<[usize; 3]>,
    /// Input face of each triangle.
    pub(super) triangle_sources: Vec<usize>,
    pub(super) components: usize,
    pub(super) cavities: usize,
    pub(super) volume: f64,
    pub(super) bounds: Aabb<3>,
    pub(super) repairs: Box<Repairs>,
    /// Triangles closing the surface's boundary (cones over its holes, see
    /// [`boundary_caps`]): not part of the surface, but counted in
    /// the winding number, and their planes split space, so that the
    /// winding number is constant on every partition leaf.
    pub(super) caps: Vec<[Point<3>; 3]>,
    /// The triangles and caps indexed for [`Self::contains`], built on
    /// first use.
    pub(super) crossings: OnceLock<Box<Crossings>>,
}

impl PolyhedralObject {
    /// Validates a mesh given with faces in any consistent orientation.
    ///
    /// Checks, in this order, each failure naming the input faces, vertices
    /// or edges at fault: some vertices and some faces; finite coordinates;
    /// face indices in range; at least 3 distinct and no repeated vertices
    /// per face; no two used vertices at the same point; no face of zero
    /// area (exactly collinear), polygon faces planar (up to
    /// [`PLANARITY_TOLERANCE`]) and simple; every edge in exactly two faces;
    /// the faces around every vertex forming one cycle; neighbouring faces
    /// traversing their shared edge in opposite directions; no two faces
    /// meeting except along shared vertices and edges (exact, after
    /// triangulation).
    ///
    /// Unused vertices are dropped. Polygon faces are triangulated by ear
    /// clipping in their plane (non-convex faces work). Each connected
    /// component is then oriented by the even-odd rule: outward when inside
    /// an even number of other components, into its cavity when inside an
    /// odd number. The returned notes describe what was changed (dropped
    /// vertices, triangulated faces, flipped components), for verbose output.
    pub fn new(mesh: &RawMesh) -> Result<(Self, Vec<String>), MeshError> {
        let points = &mesh.vertices;
        let faces = &mesh.faces;
        if points.is_empty() {
            return Err(MeshError::NoVertices);
        }
        if faces.is_empty() {
            return Err(MeshError::NoFaces);
        }
        if let Some((vertex, &point)) = points.iter().enumerate().find(|(_, p)| !is_finite(**p)) {
            return Err(MeshError::NonFinite { vertex, point });
        }
        let far = |p: &[f64; 3]| p.iter().any(|c| c.abs() > MAX_COORDINATE);
        if let Some((vertex, &point)) = points.iter().enumerate().find(|(_, p)| far(p)) {
            return Err(MeshError::OutOfRange { vertex, point });
        }
        check_face_indices(faces, points)?;
        let size = Aabb::of_points(faces.iter().flatten().map(|&v| points[v]))
            .map_or(0.0, |b| b.longest_side());
        if !(SIZE_RANGE.0..=SIZE_RANGE.1).contains(&size) {
            return Err(MeshError::Size { size });
        }
        check_coincident(points, faces)?;

        let mut triangles: Vec<[usize; 3]> = Vec::with_capacity(faces.len());
        let mut triangle_sources: Vec<usize> = Vec::with_capacity(faces.len());
        let mut polygons = 0;
        for (f, face) in faces.iter().enumerate() {
            if let [a, b, c] = face[..] {
                if collinear(points[a], points[b], points[c]) {
                    return Err(MeshError::Degenerate { face: f });
                }
                triangles.push([a, b, c]);
                triangle_sources.push(f);
            } else {
                polygons += 1;
                for t in triangulate_polygon(f, face, points, true)? {
                    triangles.push(t);
                    triangle_sources.push(f);
                }
            }
        }

        let (face_component, components) = check_topology(faces, points)?;
        if let Some((face_a, face_b)) =
            find_self_intersection(points, &triangles, &triangle_sources)
        {
            return Err(MeshError::SelfIntersection { face_a, face_b });
        }

        let mut notes = Vec::new();
        let used = compact_vertices(points.len(), &mut triangles);
        let dropped = points.len() - used.len();
        if dropped > 0 {
            notes.push(format!("{dropped} unused vertices dropped"));
        }
        if polygons > 0 {
            notes.push(format!(
                "{polygons} polygon faces triangulated ({} triangles in all)",
                triangles.len()
            ));
        }
        let vertices: Vec<Point<3>> = used.iter().map(|&i| points[i]).collect();
        let triangle_component: Vec<usize> = triangle_sources
            .iter()
            .map(|&f| face_component[f])
            .collect();
        let oriented = orient_components(
            &vertices,
            &mut triangles,
            &triangle_component,
            components,
            &face_component,
            &(0..components).collect::<Vec<usize>>(),
        );
        notes.extend(oriented.notes);
        let bounds = Aabb::of_points(vertices.iter().copied()).unwrap_or(Aabb {
            min: [0.0; 3],
            max: [0.0; 3],
        });
        Ok((
            PolyhedralObject {
                vertices,
                vertex_sources: used,
                triangles,
                triangle_sources,
                components,
                cavities: oriented.cavities,
                volume: oriented.volume,
                bounds,
                repairs: Box::new(Repairs {
                    flipped_components: oriented.flipped,
                    ..Repairs::default()
                }),
                caps: Vec::new(),
                crossings: OnceLock::new(),
            },
            notes,
        ))
    }

    /// The vertices some face uses, in input order (unused ones dropped).
    pub fn vertices(&self) -> &[Point<3>] {
        &self.vertices
    }

    /// The input index of each of [`Self::vertices`].
    pub fn vertex_sources(&self) -> &[usize] {
        &self.vertex_sources
    }

    /// Triangles indexing [`Self::vertices`], counter-clockwise seen from
    /// outside the solid: normals point out of the solid everywhere, so
    /// into the cavity on a cavity's boundary.
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.triangles
    }

    /// The input face each of [`Self::triangles`] comes from.
    pub fn triangle_sources(&self) -> &[usize] {
        &self.triangle_sources
    }

    /// Bounding box of the vertices.
    pub fn bounds(&self) -> Aabb<3> {
        self.bounds
    }

    /// Connected components of the surface (faces joined by shared edges),
    /// cavity boundaries included.
    pub fn component_count(&self) -> usize {
        self.components
    }

    /// Components bounding a cavity (inside an odd number of others).
    pub fn cavity_count(&self) -> usize {
        self.cavities
    }

    /// Volume of the solid, cavities subtracted.
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// What was repaired to make the input a solid (nothing for a mesh
    /// [`Self::new`] accepts as it is).
    pub fn repairs(&self) -> &Repairs {
        &self.repairs
    }

    /// The generalized winding number around `p` of the surface closed by
    /// its caps: the sum of the triangles' and the caps' signed solid
    /// angles over 4π. An integer up to rounding off the surface and the
    /// caps (the two together bound): at least 1 in the solid (more where
    /// parts of a union overlap), 0 outside it and in cavities; anything on
    /// them.
    pub fn winding_number(&self, p: Point<3>) -> f64 {
        let v = &self.vertices;
        let surface: f64 = self
            .triangles
            .iter()
            .map(|t| solid_angle(p, v[t[0]], v[t[1]], v[t[2]]))
            .sum();
        let caps: f64 = self
            .caps
            .iter()
            .map(|c| solid_angle(p, c[0], c[1], c[2]))
            .sum();
        (surface + caps) / (4.0 * std::f64::consts::PI)
    }

    /// The triangles, then the caps closing their boundary (cones over the
    /// holes of an open surface; none for a clean closed one). Together a
    /// 2-cycle up to the boundary parts within the weld tolerance of a line,
    /// which get no cap (their cones would be slivers): every edge used as
    /// often in each direction, so the winding number is an integer,
    /// constant on every connected set that meets none of them, except
    /// within rounding of such a part.
    pub fn closed_surface(&self) -> impl Iterator<Item = [Point<3>; 3]> + '_ {
        let v = &self.vertices;
        self.triangles
            .iter()
            .map(|t| [v[t[0]], v[t[1]], v[t[2]]])
            .chain(self.caps.iter().copied())
    }

    /// True when `p` lies in the open solid (cavities excluded), by the
    /// winding number: counted exactly as a segment's signed crossings of
    /// the triangles and caps where they form a 2-cycle and a segment from
    /// `p` misses their edges, else summed ([`Self::winding_number`]). On
    /// the surface, or within rounding of it, the answer is unspecified;
    /// non-finite points are outside.
    pub fn contains(&self, p: Point<3>) -> bool {
        if !is_finite(p) || !self.bounds.contains(p) {
            return false;
        }
        let crossings = self
            .crossings
            .get_or_init(|| Box::new(Crossings::new(self.closed_surface().collect())));
        match crossings.winding_number(p) {
            Some(w) => w >= 1,
            None => self.winding_number(p) > 0.5,
        }
    }

    /// The number of reflex (concave) edges: edges whose dihedral angle,
    /// measured inside the solid, exceeds π by more than
    /// [`FLAT_ANGLE_TOLERANCE`]. Diagonals added when triangulating a
    /// polygon face, and edges between coplanar faces, are not reflex. For
    /// a winding-number solid only edges of two triangles count, so the
    /// curves where overlapping parts meet are not counted.
    pub fn reflex_edge_count(&self) -> usize {
        let mut across: HashMap<(usize, usize), (usize, usize)> =
            HashMap::with_capacity(3 * self.triangles.len());
        for (t, tri) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                across.insert((tri[k], tri[(k + 1) % 3]), (t, tri[(k + 2) % 3]));
            }
        }
        let v = &self.vertices;
        let mut count = 0;
        for (t, tri) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b, c) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
                if a > b {
                    continue;
                }
                let Some(&(s, d)) = across.get(&(b, a)) else {
                    continue;
                };
                if self.triangle_sources[s] != self.triangle_sources[t]
                    && is_reflex(v[a], v[b], v[c], v[d])
                {
                    count += 1;
                }
            }
        }
        count
    }
}

// ---------------------------------------------------------------------------
// Growing by the finger's ball.

/// A polyhedral object grown by the finger's ball: the solid the fingers'
/// centres avoid.
#[derive(Clone, Debug)]
pub struct GrownPolyhedron {
    shape: GrownShape,
    bounds: Aabb<3>,
    reflex_edges: usize,
}

#[derive(Clone, Debug)]
enum GrownShape {
    /// Point fingers: the object itself.
    Object(PolyhedralObject),
    /// The union of convex pieces, each over its own plane table; a point is
    /// inside when inside one piece by more than `eps`.
    Pieces {
        pieces: Vec<(Polytope, Vec<Plane>)>,
        eps: f64,
    },
}

impl GrownPolyhedron {
    /// Planar convex polygons covering the boundary, whose planes partition
    /// space into regions wholly inside or outside: the object's triangles,
    /// or every face of every piece.
    pub fn facets(&self) -> Vec<Vec<Point<3>>> {
        match &self.shape {
            GrownShape::Object(o) => o.triangle_polygons(),
            GrownShape::Pieces { pieces, .. } => pieces
                .iter()
                .flat_map(|(k, _)| k.faces.iter().map(|f| f.points.clone()))
                .collect(),
        }
    }

    /// True when `p` lies in the open solid. Within rounding of the surface
    /// (for the pieces, 1e-10 of their size) the answer is unspecified.
    pub fn contains(&self, p: Point<3>) -> bool {
        match &self.shape {
            GrownShape::Object(o) => o.contains(p),
            GrownShape::Pieces { pieces, eps } => pieces
                .iter()
                .any(|(k, planes)| k.outside_by(p, planes) < -eps),
        }
    }

    /// A box holding the solid: the object's, grown by the ball's reach.
    pub fn bounds(&self) -> Aabb<3> {
        self.bounds
    }

    /// The reflex edges of the object that was grown (N in the paper).
    pub fn reflex_edge_count(&self) -> usize {
        self.reflex_edges
    }

    /// The convex pieces whose union is the solid, with their plane tables;
    /// empty for point fingers (the solid is the object).
    pub fn pieces(&self) -> &[(Polytope, Vec<Plane>)] {
        match &self.shape {
            GrownShape::Object(_) => &[],
            GrownShape::Pieces { pieces, .. } => pieces,
        }
    }
}

impl PolyhedralObject {
    /// The object grown by a ball of `radius` (its Minkowski sum), with the
    /// ball replaced by an icosahedron subdivided `subdivisions` times,
    /// inscribed in the ball (`Fit::Inscribed`, a subset of the exact sum)
    /// or circumscribed about it (`Fit::Circumscribed`, a superset). Radius
    /// 0 gives the object itself.
    ///
    /// The sum is the union of the object's convex pieces
    /// ([`Self::convex_pieces`]) each summed with the stand-in, every face of
    /// each sum built directly from the summands' support sets.
    pub fn grown(
        &self,
        radius: f64,
        subdivisions: u32,
        fit: Fit,
    ) -> Result<GrownPolyhedron, MeshError> {
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(MeshError::BadRadius(radius));
        }
        let reflex_edges = self.reflex_edge_count();
        if radius == 0.0 {
            return Ok(GrownPolyhedron {
                shape: GrownShape::Object(self.clone()),
                bounds: self.bounds,
                reflex_edges,
            });
        }
        let ball = Ball::icosphere(radius, subdivisions, fit);
        let (pieces, planes, eps) = self.convex_pieces();
        let pieces = pieces
            .iter()
            .map(|c| minkowski(c, &planes, &ball, eps))
            .collect();
        Ok(GrownPolyhedron {
            shape: GrownShape::Pieces { pieces, eps },
            bounds: self.bounds.expanded(ball.reach()),
            reflex_edges,
        })
    }

    /// A convex decomposition of the solid (its autopartition's solid
    /// leaves, merged while convex) over one plane table, with the
    /// tolerance it was computed to (1e-10 of the partitioned box).
    pub fn convex_pieces(&self) -> (Vec<Polytope>, Vec<Plane>, f64) {
        let b = self.bounds;
        let bounds = b.expanded(b.longest_side().max(1.0));
        let eps = 1e-10 * bounds.longest_side();
        let (pieces, planes) = convex_decomposition(
            self.triangle_polygons(),
            &|p| self.contains(p),
            &bounds,
            eps,
        );
        (pieces, planes, eps)
    }

    /// The triangles as polygons, then the caps closing their boundary: the facets
    /// whose planes partition space into leaves of constant winding number.
    fn triangle_polygons(&self) -> Vec<Vec<Point<3>>> {
        self.closed_surface().map(|t| t.to_vec()).collect()
    }
}

/// The subdivisions of the icosahedron whose inscribed stand-in for a ball
/// of `radius` stays within `tolerance` of the sphere: the least of 0 and 1
/// that does, else 1.
pub fn subdivisions_for_tolerance(radius: f64, tolerance: f64) -> u32 {
    (0..=1)
        .find(|&l| Ball::icosphere(1.0, l, Fit::Inscribed).error(1.0) * radius <= tolerance)
        .unwrap_or(1)
}

/// A convex polytope about the origin standing in for a ball.
#[derive(Clone, Debug)]
pub struct Ball {
    /// Its vertices, about the origin.
    pub vertices: Vec<P3>,
    /// Outward unit normals of its faces.
    pub normals: Vec<P3>,
    /// Unit directions of its edges.
    pub edge_directions: Vec<P3>,
}

impl Ball {
    /// An icosahedron subdivided `level` times, projected onto the sphere of
    /// `radius` (`Fit::Inscribed`), or scaled so that every face is tangent
    /// to the sphere (`Fit::Circumscribed`, containing it).
    pub fn icosphere(radius: f64, level: u32, fit: Fit) -> Self {
        let t = (1.0 + 5f64.sqrt()) / 2.0;
        let mut v: Vec<P3> = [
            [-1.0, t, 0.0],
            [1.0, t, 0.0],
            [-1.0, -t, 0.0],
            [1.0, -t, 0.0],
            [0.0, -1.0, t],
            [0.0, 1.0, t],
            [0.0, -1.0, -t],
            [0.0, 1.0, -t],
            [t, 0.0, -1.0],
            [t, 0.0, 1.0],
            [-t, 0.0, -1.0],
            [-t, 0.0, 1.0],
        ]
        .iter()
        .map(|p| normalized(*p).expect("nonzero"))
        .collect();
        let mut f: Vec<[usize; 3]> = vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        for _ in 0..level {
            let mut mid = std::collections::HashMap::new();
            let mut half = |a: usize, b: usize, v: &mut Vec<P3>| {
                *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    let m = normalized([
                        (v[a][0] + v[b][0]) / 2.0,
                        (v[a][1] + v[b][1]) / 2.0,
                        (v[a][2] + v[b][2]) / 2.0,
                    ])
                    .expect("nonzero");
                    v.push(m);
                    v.len() - 1
                })
            };
            let mut next = Vec::with_capacity(f.len() * 4);
            for [a, b, c] in f {
                let (ab, bc, ca) = (half(a, b, &mut v), half(b, c, &mut v), half(c, a, &mut v));
                next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
            }
            f = next;
        }
        let normals: Vec<P3> = f
            .iter()
            .map(|&[a, b, c]| normalized(cross(sub(v[b], v[a]), sub(v[c], v[a]))).expect("nonzero"))
            .collect();
        let inradius = f
            .iter()
            .zip(&normals)
            .map(|(t, n)| dot(*n, v[t[0]]))
            .fold(f64::INFINITY, f64::min);
        let scale = match fit {
            Fit::Inscribed => radius,
            Fit::Circumscribed => radius / inradius,
        };
        let mut edge_directions: Vec<P3> = Vec::new();
        for &[a, b, c] in &f {
            for (p, q) in [(a, b), (b, c), (c, a)] {
                let d = normalized(sub(v[q], v[p])).expect("nonzero");
                if !edge_directions
                    .iter()
                    .any(|e| dot(*e, d).abs() > 1.0 - 1e-12)
                {
                    edge_directions.push(d);
                }
            }
        }
        Ball {
            vertices: v
                .iter()
                .map(|p| [p[0] * scale, p[1] * scale, p[2] * scale])
                .collect(),
            normals,
            edge_directions,
        }
    }

    /// The largest distance from the origin to a vertex.
    pub fn reach(&self) -> f64 {
        self.vertices
            .iter()
            .map(|v| dot(*v, *v).sqrt())
            .fold(0.0, f64::max)
    }

    /// The largest distance from the sphere of `radius` to the polytope's
    /// surface, relative to `radius`: how far the stand-in can be off.
    pub fn error(&self, radius: f64) -> f64 {
        let far = self.reach();
        let near = self
            .normals
            .iter()
            .map(|n| {
                self.vertices
                    .iter()
                    .map(|v| dot(*n, *v))
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .fold(f64::INFINITY, f64::min);
        ((far - radius).abs()).max((radius - near).abs()) / radius
    }
}

/// The Minkowski sum of a convex polytope and a ball stand-in. Every facet
/// normal of the sum is a facet normal of a summand or the cross product of
/// an edge direction of each, and the sum's face for normal n is the sum of
/// the summands' faces for n; so each face is built directly, as the hull
/// of the sums of the two supporting point sets.
fn minkowski(c: &Polytope, planes: &[Plane], ball: &Ball, eps: f64) -> (Polytope, Vec<Plane>) {
    let verts = c.vertices(eps);
    let mut normals: Vec<P3> = c.faces.iter().map(|f| f.normal(planes)).collect();
    normals.extend(&ball.normals);
    let mut dirs: Vec<P3> = Vec::new();
    for [p, q] in c.edges(eps) {
        if let Some(d) = normalized(sub(q, p)) {
            if !dirs.iter().any(|e| dot(*e, d).abs() > 1.0 - 1e-12) {
                dirs.push(d);
            }
        }
    }
    for d in &dirs {
        for e in &ball.edge_directions {
            if let Some(n) = normalized(cross(*d, *e)) {
                normals.extend([n, [-n[0], -n[1], -n[2]]]);
            }
        }
    }
    let mut unique: Vec<P3> = Vec::new();
    for n in normals {
        if !unique.iter().any(|u| dot(*u, n) > 1.0 - 1e-12) {
            unique.push(n);
        }
    }
    // Supporting points: within a tolerance scaled to each set's size.
    let reach = ball.reach();
    let support = |n: P3, pts: &[P3], tol: f64| {
        let h = pts
            .iter()
            .map(|p| dot(n, *p))
            .fold(f64::NEG_INFINITY, f64::max);
        (
            h,
            pts.iter()
                .copied()
                .filter(|p| dot(n, *p) >= h - tol)
                .collect::<Vec<P3>>(),
        )
    };
    let mut faces = Vec::new();
    let mut local = Vec::new();
    for n in unique {
        let (hc, fc) = support(n, &verts, eps);
        let (hb, fb) = support(n, &ball.vertices, 1e-9 * reach);
        let sums: Vec<P3> = fc
            .iter()
            .flat_map(|a| {
                fb.iter()
                    .map(move |b| [a[0] + b[0], a[1] + b[1], a[2] + b[2]])
            })
            .collect();
        let poly = planar_hull(&sums, n, eps);
        if poly.len() >= 3 && area(&poly) > 1e-12 * reach * reach {
            local.push(Plane {
                normal: n,
                offset: hc + hb,
            });
            faces.push(Face {
                plane: local.len() - 1,
                outward: true,
                points: poly,
            });
        }
    }
    (Polytope { faces }, local)
}

// ---------------------------------------------------------------------------
// Measures and mesh predicates.

fn norm(a: Point<3>) -> f64 {
    dot(a, a).sqrt()
}

/// Exact: do triangles `t` and `u` of one mesh (non-degenerate, no two
/// distinct vertices at one point) meet anywhere other than in the vertices
/// and edge they share by index?
pub(super) fn triangles_conflict(points: &[Point<3>], t: [usize; 3], u: [usize; 3]) -> bool {
    let p = |i: usize| points[i];
    let shared: Vec<usize> = t.iter().copied().filter(|i| u.contains(i)).collect();
    match shared[..] {
        [] => triangles_meet(t.map(p), u.map(p)),
        [v] => {
            // T = (v, a, b), U = (v, c, d). Beyond v they meet iff an edge
            // opposite v meets the other triangle: the part of the common
            // line in each triangle runs from v to its opposite edge.
            let rest = |x: [usize; 3]| {
                let k = x.iter().position(|&i| i == v).unwrap_or(0);
                (x[(k + 1) % 3], x[(k + 2) % 3])
            };
            let (a, b) = rest(t);
            let (c, d) = rest(u);
            segment_meets_triangle(p(a), p(b), u.map(p))
                || segment_meets_triangle(p(c), p(d), t.map(p))
        }
        [a, b] => {
            // They meet beyond edge a b iff coplanar and on the same side.
            let other = |x: [usize; 3]| x.iter().copied().find(|&i| i != a && i != b).unwrap_or(a);
            let (c, d) = (other(t), other(u));
            if orient3d(p(a), p(b), p(c), p(d)) != 0.0 {
                return false;
            }
            let k = projection_axis(p(a), p(b), p(c));
            let (a2, b2) = (drop_axis(p(a), k), drop_axis(p(b), k));
            let sc = orient(a2, b2, drop_axis(p(c), k));
            let sd = orient(a2, b2, drop_axis(p(d), k));
            (sc > 0.0 && sd > 0.0) || (sc < 0.0 && sd < 0.0)
        }
        _ => true,
    }
}

/// The signed solid angle of triangle `a, b, c` seen from `p` (Van
/// Oosterom–Strackee): positive when the triangle is counter-clockwise seen
/// from `p`.
pub(super) fn solid_angle(p: Point<3>, a: Point<3>, b: Point<3>, c: Point<3>) -> f64 {
    let (a, b, c) = (sub(a, p), sub(b, p), sub(c, p));
    let (la, lb, lc) = (norm(a), norm(b), norm(c));
    let num = dot(a, cross(b, c));
    let den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    2.0 * num.atan2(den)
}

/// Six times the signed volume of the tetrahedron `o, a, b, c`.
pub(super) fn tet6(o: Point<3>, a: Point<3>, b: Point<3>, c: Point<3>) -> f64 {
    dot(sub(a, o), cross(sub(b, o), sub(c, o)))
}

/// Is the edge `a b` of the outward triangle `a, b, c` reflex, with `d` the
/// far vertex of the triangle across it? Reflex when `d` is strictly on the
/// outer side of `a, b, c`'s plane (exact) by more than
/// [`FLAT_ANGLE_TOLERANCE`] radians.
fn is_reflex(a: Point<3>, b: Point<3>, c: Point<3>, d: Point<3>) -> bool {
    if orient3d(a, b, c, d) >= 0.0 {
        return false;
    }
    let n = cross(sub(b, a), sub(c, a));
    let e = sub(b, a);
    let height = dot(n, sub(d, a)) / norm(n);
    let reach = norm(cross(e, sub(d, a))) / norm(e);
    height > FLAT_ANGLE_TOLERANCE * reach
}

// ---------------------------------------------------------------------------
// The checks.

fn check_face_indices(faces: &[Vec<usize>], points: &[Point<3>]) -> Result<(), MeshError> {
    let vertices = points.len();
    for (f, face) in faces.iter().enumerate() {
        if let Some(&index) = face.iter().find(|&&i| i >= vertices) {
            return Err(MeshError::IndexOutOfRange {
                face: f,
                index,
                vertices,
            });
        }
        let mut distinct = face.clone();
        distinct.sort_unstable();
        distinct.dedup();
        if distinct.len() < 3 {
            return Err(MeshError::TooFewVertices {
                face: f,
                distinct: distinct.len(),
            });
        }
        if distinct.len() < face.len() {
            let mut seen = std::collections::HashSet::new();
            let vertex = face
                .iter()
                .copied()
                .find(|&v| !seen.insert(v))
                .unwrap_or(face[0]);
            return Err(MeshError::RepeatedVertex {
                face: f,
                vertex,
                point: points[vertex],
            });
        }
    }
    Ok(())
}

/// Rejects two used vertices at one point.
fn check_coincident(points: &[Point<3>], faces: &[Vec<usize>]) -> Result<(), MeshError> {
    let mut used: Vec<usize> = faces.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    // +0 merges −0 into +0, so total_cmp orders equal points together.
    let key = |i: usize| points[i].map(|c| c + 0.0);
    used.sort_by(|&i, &j| {
        let (a, b) = (key(i), key(j));
        a[0].total_cmp(&b[0])
            .then(a[1].total_cmp(&b[1]))
            .then(a[2].total_cmp(&b[2]))
            .then(i.cmp(&j))
    });
    match used.windows(2).find(|w| key(w[0]) == key(w[1])) {
        Some(w) => Err(MeshError::CoincidentVertices {
            first: w[0],
            second: w[1],
            point: points[w[0]],
        }),
        None => Ok(()),
    }
}

/// Checks a polygon face (distinct vertices, more than 3) for degeneracy,
/// planarity (when `planar`) and simplicity, and triangulates it by ear
/// clipping in its plane (for a non-planar face, the plane of Newell's
/// normal), keeping its orientation.
pub(super) fn triangulate_polygon(
    f: usize,
    face: &[usize],
    points: &[Point<3>],
    planar: bool,
) -> Result<Vec<[usize; 3]>, MeshError> {
    let k = face.len();
    let pts: Vec<Point<3>> = face.iter().map(|&i| points[i]).collect();
    let Some(apex) = (2..k).find(|&j| !collinear(pts[0], pts[1], pts[j])) else {
        return Err(MeshError::Degenerate { face: f });
    };
    // Newell's normal about the centroid; the apex triangle's if it vanishes
    // (a self-overlapping face, rejected below anyway).
    let centroid: Point<3> =
        std::array::from_fn(|c| pts.iter().map(|p| p[c]).sum::<f64>() / k as f64);
    let mut normal = [0.0; 3];
    for i in 0..k {
        let p = sub(pts[i], centroid);
        let q = sub(pts[(i + 1) % k], centroid);
        normal[0] += (p[1] - q[1]) * (p[2] + q[2]);
        normal[1] += (p[2] - q[2]) * (p[0] + q[0]);
        normal[2] += (p[0] - q[0]) * (p[1] + q[1]);
    }
    let size = Aabb::of_points(pts.iter().copied()).map_or(0.0, |b| b.longest_side());
    if norm(normal) <= 1e-12 * size * size {
        normal = cross(sub(pts[1], pts[0]), sub(pts[apex], pts[0]));
    }
    let unit = normal.map(|c| c / norm(normal));
    let off_plane = pts
        .iter()
        .map(|&p| dot(unit, sub(p, centroid)).abs())
        .fold(0.0, f64::max);
    if planar && off_plane > PLANARITY_TOLERANCE * size {
        return Err(MeshError::NonPlanar {
            face: f,
            distance: off_plane,
        });
    }
    let axis = (0..3)
        .max_by(|&i, &j| normal[i].abs().total_cmp(&normal[j].abs()))
        .unwrap_or(2);
    let q: Vec<Point<2>> = pts.iter().map(|&p| drop_axis(p, axis)).collect();
    let not_simple = MeshError::NotSimple { face: f };
    // Simple: non-adjacent edges disjoint, adjacent ones not doubling back.
    for i in 0..k {
        let (a, b, c) = (q[i], q[(i + 1) % k], q[(i + 2) % k]);
        if a == b || (orient(a, b, c) == 0.0 && dot(sub(b, a), sub(c, b)) <= 0.0) {
            return Err(not_simple);
        }
        for j in i + 2..k {
            if i == 0 && j == k - 1 {
                continue;
            }
            if segments_meet(a, b, q[j], q[(j + 1) % k]) {
                return Err(not_simple);
            }
        }
    }
    // The lowest vertex (lexicographically) of a simple polygon is strictly
    // convex, so its turn gives the orientation exactly.
    let low = (0..k)
        .min_by(|&i, &j| {
            q[i][0]
                .total_cmp(&q[j][0])
                .then(q[i][1].total_cmp(&q[j][1]))
        })
        .unwrap_or(0);
    let sign = orient(q[(low + k - 1) % k], q[low], q[(low + 1) % k]);
    if sign == 0.0 {
        return Err(not_simple);
    }
    let turn = |a: usize, b: usize, c: usize| sign * orient(q[a], q[b], q[c]);
    let clearance = EAR_CLEARANCE * size;
    let near = |r: usize, a: usize, b: usize| {
        distance(q[r], closest_on_segment(q[r], q[a], q[b])) <= clearance
    };

    // Ear clipping. An ear's tip turns strictly convex and no other vertex
    // lies in its closed triangle (exact). First choice: ears whose three
    // altitudes exceed `clearance` and whose triangle every other vertex
    // clears by as much, so no sliver hugs a vertex (in a face made slightly
    // non-planar by rounding, such a sliver can poke through a neighbouring
    // face); only when none is left is any exact ear taken, so every simple
    // polygon triangulates.
    let mut next: Vec<usize> = (0..k).map(|i| (i + 1) % k).collect();
    let mut prev: Vec<usize> = (0..k).map(|i| (i + k - 1) % k).collect();
    let mut out = Vec::with_capacity(k - 2);
    let mut remaining = k;
    let mut cur = 0;
    let mut misses = 0;
    let mut strict = true;
    while remaining > 3 {
        let (p, n) = (prev[cur], next[cur]);
        let thin = || near(cur, p, n) || near(p, cur, n) || near(n, p, cur);
        let mut ear = turn(p, cur, n) > 0.0 && !(strict && thin());
        let mut r = next[n];
        while ear && r != p {
            let inside = turn(p, cur, r) >= 0.0 && turn(cur, n, r) >= 0.0 && turn(n, p, r) >= 0.0;
            if inside || (strict && (near(r, p, cur) || near(r, cur, n) || near(r, n, p))) {
                ear = false;
            }
            r = next[r];
        }
        if ear {
            out.push([face[p], face[cur], face[n]]);
            next[p] = n;
            prev[n] = p;
            remaining -= 1;
            misses = 0;
            strict = true;
        } else {
            misses += 1;
            if misses > remaining {
                if !strict {
                    return Err(not_simple);
                }
                strict = false;
                misses = 0;
            }
        }
        cur = n;
    }
    out.push([face[prev[cur]], face[cur], face[next[cur]]]);
    Ok(out)
}

/// One face's traversal of one edge.
#[derive(Clone, Copy)]
struct EdgeUse {
    /// The edge's vertices, smaller first.
    key: (usize, usize),
    face: usize,
    from: usize,
    to: usize,
    /// Corner (face, position) ids of `from` and `to` in this face.
    corner_from: usize,
    corner_to: usize,
}

impl EdgeUse {
    /// This face's corner at vertex `v` (one of the edge's ends).
    fn corner_at(&self, v: usize) -> usize {
        if self.from == v {
            self.corner_from
        } else {
            self.corner_to
        }
    }
}

/// Checks that the faces form closed, manifold, consistently oriented
/// surfaces. Returns each face's component (numbered in order of first
/// face) and the component count.
fn check_topology(
    faces: &[Vec<usize>],
    points: &[Point<3>],
) -> Result<(Vec<usize>, usize), MeshError> {
    let mut uses: Vec<EdgeUse> = Vec::new();
    let mut corner_vertex: Vec<usize> = Vec::new();
    for (f, face) in faces.iter().enumerate() {
        let base = corner_vertex.len();
        let k = face.len();
        corner_vertex.extend_from_slice(face);
        for i in 0..k {
            let (from, to) = (face[i], face[(i + 1) % k]);
            uses.push(EdgeUse {
                key: (from.min(to), from.max(to)),
                face: f,
                from,
                to,
                corner_from: base + i,
                corner_to: base + (i + 1) % k,
            });
        }
    }
    uses.sort_by_key(|u| (u.key, u.face));
    let groups: Vec<&[EdgeUse]> = uses.chunk_by(|a, b| a.key == b.key).collect();

    if let Some(g) = groups.iter().find(|g| g.len() > 2) {
        let edge = [g[0].key.0, g[0].key.1];
        return Err(MeshError::NonManifoldEdge {
            edge,
            ends: edge.map(|v| points[v]),
            faces: g.iter().map(|u| u.face).collect(),
        });
    }
    let open: Vec<[usize; 2]> = groups
        .iter()
        .filter(|g| g.len() == 1)
        .map(|g| [g[0].key.0, g[0].key.1])
        .collect();
    if !open.is_empty() {
        return Err(MeshError::NotClosed {
            count: open.len(),
            first: open[0].map(|v| points[v]),
            examples: open.into_iter().take(LISTED_BOUNDARY_EDGES).collect(),
        });
    }

    // Around each vertex, join the corners of faces sharing an edge there;
    // a manifold vertex ends with one fan.
    let mut corners = DisjointSets::new(corner_vertex.len());
    for g in &groups {
        let (x, y) = (g[0], g[1]);
        for v in [x.key.0, x.key.1] {
            corners.union(x.corner_at(v), y.corner_at(v));
        }
    }
    let mut fans: Vec<(usize, usize)> = (0..corner_vertex.len())
        .map(|c| (corner_vertex[c], corners.find(c)))
        .collect();
    fans.sort_unstable();
    fans.dedup();
    if let Some(w) = fans.windows(2).find(|w| w[0].0 == w[1].0) {
        let vertex = w[0].0;
        let count = fans.iter().filter(|f| f.0 == vertex).count();
        return Err(MeshError::NonManifoldVertex {
            vertex,
            point: points[vertex],
            fans: count,
        });
    }

    if let Some(g) = groups.iter().find(|g| g[0].from == g[1].from) {
        return Err(MeshError::InconsistentOrientation {
            face_a: g[0].face,
            face_b: g[1].face,
            edge: [g[0].from, g[0].to],
        });
    }

    let mut sets = DisjointSets::new(faces.len());
    for g in &groups {
        sets.union(g[0].face, g[1].face);
    }
    let mut id = vec![usize::MAX; faces.len()];
    let mut count = 0;
    let mut component = Vec::with_capacity(faces.len());
    for f in 0..faces.len() {
        let root = sets.find(f);
        if id[root] == usize::MAX {
            id[root] = count;
            count += 1;
        }
        component.push(id[root]);
    }
    Ok((component, count))
}

/// The lexicographically least pair of input faces (different faces) whose
/// triangles conflict, if any: an AABB sort-and-sweep along x, pairs tested
/// exactly in parallel.
fn find_self_intersection(
    points: &[Point<3>],
    triangles: &[[usize; 3]],
    sources: &[usize],
) -> Option<(usize, usize)> {
    let boxes: Vec<Aabb<3>> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| points[i]);
            Aabb {
                min: std::array::from_fn(|k| a[k].min(b[k]).min(c[k])),
                max: std::array::from_fn(|k| a[k].max(b[k]).max(c[k])),
            }
        })
        .collect();
    let mut order: Vec<usize> = (0..triangles.len()).collect();
    order.sort_by(|&i, &j| boxes[i].min[0].total_cmp(&boxes[j].min[0]));
    (0..order.len())
        .into_par_iter()
        .with_min_len(64)
        .filter_map(|oi| {
            let i = order[oi];
            let bi = &boxes[i];
            let mut best: Option<(usize, usize)> = None;
            for &j in &order[oi + 1..] {
                let bj = &boxes[j];
                if bj.min[0] > bi.max[0] {
                    break;
                }
                let overlap = (1..3).all(|k| bj.min[k] <= bi.max[k] && bi.min[k] <= bj.max[k]);
                if !overlap || sources[i] == sources[j] {
                    continue;
                }
                let pair = (sources[i].min(sources[j]), sources[i].max(sources[j]));
                if best.is_some_and(|b| b <= pair) {
                    continue;
                }
                if triangles_conflict(points, triangles[i], triangles[j]) {
                    best = Some(pair);
                }
            }
            best
        })
        .min()
}

/// Renumbers the used vertices in input order; returns the input index of
/// each kept vertex.
pub(super) fn compact_vertices(count: usize, triangles: &mut [[usize; 3]]) -> Vec<usize> {
    let mut map = vec![usize::MAX; count];
    for t in triangles.iter() {
        for &v in t {
            map[v] = 0;
        }
    }
    let mut used = Vec::new();
    for (v, slot) in map.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = used.len();
            used.push(v);
        }
    }
    for t in triangles.iter_mut() {
        *t = t.map(|v| map[v]);
    }
    used
}

pub(super) struct Oriented {
    pub(super) volume: f64,
    pub(super) cavities: usize,
    pub(super) flipped: usize,
    pub(super) notes: Vec<String>,
    /// The caps closing each component's boundary, oriented with it (none
    /// for closed components).
    pub(super) caps: Vec<[Point<3>; 3]>,
}

/// Orients each component by the even-odd rule (flipping those that face
/// the wrong way) and sums the solid's volume. Components of one `group`
/// (parts of a union) never count as nesting in each other. An open
/// component counts with its caps ([`boundary_caps`]): its signed volume
/// and winding number are those of the closed surface they make.
pub(super) fn orient_components(
    vertices: &[Point<3>],
    triangles: &mut [[usize; 3]],
    triangle_component: &[usize],
    components: usize,
    face_component: &[usize],
    group: &[usize],
) -> Oriented {
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); components];
    for (t, &c) in triangle_component.iter().enumerate() {
        members[c].push(t);
    }
    let all = Aabb::of_points(vertices.iter().copied()).unwrap_or(Aabb {
        min: [0.0; 3],
        max: [0.0; 3],
    });
    let origin: Point<3> = std::array::from_fn(|k| 0.5 * (all.min[k] + all.max[k]));
    let corners = |t: usize| triangles[t].map(|v| vertices[v]);
    let flat = super::repair::WELD_TOLERANCE * all.longest_side();
    let mut caps: Vec<Vec<[Point<3>; 3]>> = members
        .iter()
        .map(|m| {
            let own: Vec<[usize; 3]> = m.iter().map(|&t| triangles[t]).collect();
            boundary_caps(vertices, &own, flat)
        })
        .collect();
    let signed: Vec<f64> = members
        .iter()
        .zip(&caps)
        .map(|(m, own)| {
            let surface: f64 = m
                .iter()
                .map(|&t| {
                    let [a, b, c] = corners(t);
                    tet6(origin, a, b, c)
                })
                .sum();
            let closing: f64 = own.iter().map(|&[a, b, c]| tet6(origin, a, b, c)).sum();
            (surface + closing) / 6.0
        })
        .collect();
    let boxes: Vec<Option<Aabb<3>>> = members
        .iter()
        .map(|m| Aabb::of_points(m.iter().flat_map(|&t| corners(t))))
        .collect();
    // Components do not touch, so any vertex of one is strictly inside or
    // outside each other; the winding number tells which.
    let depth: Vec<usize> = (0..components)
        .map(|inner| {
            let sample = vertices[triangles[members[inner][0]][0]];
            (0..components)
                .filter(|&outer| {
                    group[outer] != group[inner]
                        && boxes[outer].is_some_and(|b| b.contains(sample))
                        && {
                            let surface: f64 = members[outer]
                                .iter()
                                .map(|&t| {
                                    let [a, b, c] = corners(t);
                                    solid_angle(sample, a, b, c)
                                })
                                .sum();
                            let closing: f64 = caps[outer]
                                .iter()
                                .map(|&[a, b, c]| solid_angle(sample, a, b, c))
                                .sum();
                            (surface + closing).abs() > 2.0 * std::f64::consts::PI
                        }
                })
                .count()
        })
        .collect();

    let mut notes = Vec::new();
    let mut volume = 0.0;
    let mut cavities = 0;
    let mut flipped = 0;
    for c in 0..components {
        let cavity = depth[c] % 2 == 1;
        cavities += usize::from(cavity);
        let outward = signed[c] > 0.0;
        let flip = outward == cavity;
        if flip {
            flipped += 1;
            for &t in &members[c] {
                triangles[t].swap(1, 2);
            }
            for cap in &mut caps[c] {
                cap.swap(1, 2);
            }
        }
        volume += if flip { -signed[c] } else { signed[c] };
        if flip {
            let first = face_component.iter().position(|&x| x == c).unwrap_or(0);
            let faces = face_component.iter().filter(|&&x| x == c).count();
            notes.push(if components == 1 {
                "faces were oriented inward; all flipped".to_string()
            } else if cavity {
                format!(
                    "component {c} ({faces} faces from face {first}) bounds a cavity but faced into the solid; flipped"
                )
            } else {
                format!(
                    "component {c} ({faces} faces from face {first}) was oriented inward; flipped"
                )
            });
        }
    }
    if components > 1 {
        notes.push(format!(
            "{components} components: {} solid, {cavities} cavity boundaries",
            components - cavities
        ));
    }
    Oriented {
        volume,
        cavities,
        flipped,
        notes,
        caps: caps.concat(),
    }
}

/// Cones closing the oriented triangles' boundary, so that triangles and
/// cones together bound: their winding number is an integer off them.
///
/// The boundary is every edge used more often in one direction than in the
/// other, that many times: the open edges, and edges where orientations
/// still disagree or an odd number of faces meet. It is a cycle (each
/// vertex has as many boundary edges in as out), so a cone over each
/// connected part of it, from the part's centroid to each of its edges
/// taken backwards, closes it; degenerate cone triangles, and parts on one
/// line, bound nothing and are left out, and so are parts within `flat` of
/// a line.
fn boundary_caps(points: &[Point<3>], triangles: &[[usize; 3]], flat: f64) -> Vec<[Point<3>; 3]> {
    let mut net: HashMap<(usize, usize), i64> = HashMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let (key, s) = if a < b { ((a, b), 1) } else { ((b, a), -1) };
            *net.entry(key).or_default() += s;
        }
    }
    let mut boundary: Vec<(usize, usize, i64)> = net
        .into_iter()
        .filter(|&(_, n)| n != 0)
        .map(|((a, b), n)| if n > 0 { (a, b, n) } else { (b, a, -n) })
        .collect();
    if boundary.is_empty() {
        return Vec::new();
    }
    boundary.sort_unstable();
    // The boundary's vertices, numbered in order of first use.
    let mut local: HashMap<usize, usize> = HashMap::new();
    for &(a, b, _) in &boundary {
        for v in [a, b] {
            let next = local.len();
            local.entry(v).or_insert(next);
        }
    }
    let mut parts = DisjointSets::new(local.len());
    for &(a, b, _) in &boundary {
        parts.union(local[&a], local[&b]);
    }
    let mut by_part: HashMap<usize, Vec<(usize, usize, i64)>> = HashMap::new();
    for &e in &boundary {
        by_part.entry(parts.find(local[&e.0])).or_default().push(e);
    }
    let mut roots: Vec<usize> = by_part.keys().copied().collect();
    roots.sort_unstable();
    let mut caps = Vec::new();
    for r in roots {
        let part = &by_part[&r];
        // A part on one line (a T-junction's edges) bounds nothing: its
        // cone is the zero chain. Within `flat` of a line (rounding moved a
        // T-junction's vertex off it) its cone is a sliver, and its cutting
        // planes would be set by rounding: left out too.
        let ends: Vec<Point<3>> = part
            .iter()
            .flat_map(|&(a, b, _)| [points[a], points[b]])
            .collect();
        let p = ends[0];
        let q = ends
            .iter()
            .copied()
            .max_by(|x, y| distance(p, *x).total_cmp(&distance(p, *y)))
            .unwrap_or(p);
        let line = sub(q, p);
        let off_line = |x: Point<3>| norm(cross(line, sub(x, p))) / norm(line);
        if norm(line) == 0.0 || ends.iter().all(|&x| off_line(x) <= flat) {
            continue;
        }
        let k = 2.0 * part.len() as f64;
        let centre: Point<3> = std::array::from_fn(|i| {
            part.iter()
                .map(|&(a, b, _)| points[a][i] + points[b][i])
                .sum::<f64>()
                / k
        });
        for &(a, b, n) in part {
            if !collinear(centre, points[a], points[b]) {
                for _ in 0..n {
                    caps.push([centre, points[b], points[a]]);
                }
            }
        }
    }
    caps
}

#[cfg(test)]
mod tests {
    use super::*;

    const PTS: [Point<3>; 8] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.2, 0.2, 0.0],
        [0.2, 0.2, 1.0],
        [0.5, 0.0, 0.0],
        [0.2, 0.2, -1.0],
    ];

    #[test]
    fn shared_edge_conflicts_only_when_folded_flat() {
        // 0 1 2 and 1 0 3 are coplanar with 2 and 3 on the same side of
        // edge 0-1: they overlap.
        assert!(triangles_conflict(&PTS, [0, 1, 2], [1, 0, 3]));
        // 0 1 5: not coplanar, meets 0 1 2 only along the edge.
        assert!(!triangles_conflict(&PTS, [0, 1, 2], [1, 0, 5]));
        let mut p = PTS.to_vec();
        p.push([0.5, -1.0, 0.0]);
        // Coplanar, across the edge: fine.
        assert!(!triangles_conflict(&p, [0, 1, 2], [1, 0, 8]));
    }

    #[test]
    fn shared_vertex_conflicts() {
        // Coplanar, 0 2 4 inside-ish 0 1 2's corner: overlapping wedges.
        assert!(triangles_conflict(&PTS, [0, 1, 2], [0, 4, 6]));
        // A triangle through 0 standing upright, meeting the first only at 0.
        let mut p = PTS.to_vec();
        p.push([-1.0, 0.0, 1.0]);
        p.push([0.0, -1.0, 1.0]);
        assert!(!triangles_conflict(&p, [0, 1, 2], [0, 8, 9]));
        // Upright through 0 and piercing the first triangle's interior.
        assert!(triangles_conflict(&PTS, [0, 1, 2], [0, 5, 7]));
    }

    #[test]
    fn disjoint_triangles_and_touching() {
        let mut p = PTS.to_vec();
        p.extend([[0.5, 0.5, 0.0], [2.0, 2.0, 1.0], [2.0, 2.0, -1.0]]);
        // Touches edge 1-2 of the first at its midpoint (8): a T-junction.
        assert!(triangles_meet([p[0], p[1], p[2]], [p[8], p[9], p[10]]));
        p[8] = [0.6, 0.6, 0.0];
        assert!(!triangles_meet([p[0], p[1], p[2]], [p[8], p[9], p[10]]));
    }

    #[test]
    fn ear_clipping_keeps_orientation_of_a_non_convex_face() {
        let l: Vec<Point<3>> = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ]
        .iter()
        .map(|p| [p[0], p[1], 0.0])
        .collect();
        let face: Vec<usize> = (0..6).collect();
        // Start the clipping at every vertex: the reflex one must never be
        // taken as an ear.
        for s in 0..6 {
            let mut f = face.clone();
            f.rotate_left(s);
            let tris = triangulate_polygon(0, &f, &l, true).unwrap();
            assert_eq!(tris.len(), 4);
            let mut area = 0.0;
            for t in tris {
                let n = cross(sub(l[t[1]], l[t[0]]), sub(l[t[2]], l[t[0]]));
                assert!(n[2] > 0.0, "{t:?}");
                area += n[2] / 2.0;
            }
            assert_eq!(area, 3.0);
        }
    }

    #[test]
    fn ear_clipping_falls_back_when_every_ear_is_thin() {
        // A 1 × 1e-12 rectangle with a vertex mid-edge: no ear clears 1e-9
        // of the size, yet it triangulates.
        let pts: Vec<Point<3>> = vec![
            [0.0, 0.0, 0.0],
            [0.5, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1e-12, 0.0],
            [0.0, 1e-12, 0.0],
        ];
        let tris = triangulate_polygon(0, &[0, 1, 2, 3, 4], &pts, true).unwrap();
        assert_eq!(tris.len(), 3);
        for t in tris {
            let n = cross(sub(pts[t[1]], pts[t[0]]), sub(pts[t[2]], pts[t[0]]));
            assert!(n[2] > 0.0, "{t:?}");
        }
    }

    #[test]
    fn minkowski_of_a_cube_contains_its_inflated_corners() {
        let (cube, planes) = Polytope::cuboid(
            &Aabb {
                min: [0.0; 3],
                max: [1.0; 3],
            },
            0,
        );
        for level in 0..=1 {
            let ball = Ball::icosphere(0.1, level, Fit::Inscribed);
            let (k, local) = minkowski(&cube, &planes, &ball, 1e-10);
            // Steiner: V + S r + (π) r² × (edge length sum)/4... compare with the
            // polytope sum exactly: every cube vertex plus every ball vertex is inside.
            for c in cube.vertices(1e-10) {
                for b in &ball.vertices {
                    let p = [c[0] + b[0], c[1] + b[1], c[2] + b[2]];
                    assert!(
                        k.outside_by(p, &local) <= 1e-9,
                        "level {level}: {p:?} outside by {}",
                        k.outside_by(p, &local)
                    );
                }
            }
            assert!(k.outside_by([0.5, 0.5, 0.5], &local) < -0.5);
            assert!(k.outside_by([1.05, 0.5, 0.5], &local) < 0.0);
            let v = k.volume();
            assert!(
                v > 1.0 && v < 1.0 + 6.0 * 0.1 + 3.0 * std::f64::consts::PI * 0.01 + 4.2 * 0.001,
                "level {level}: volume {v}"
            );
        }
    }
}
