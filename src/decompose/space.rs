//! The spatial free space: the free leaves of an autopartition of the box
//! by the grown object's facet planes, merged greedily into convex cells
//! ([`crate::decompose::partition`]).
//!
//! Cells are the merged shapes, numbered in Z order; portals between cells
//! are the hulls of the leaf portals between them; walls are the cells'
//! faces not covered by portals. Merging cuts m, and with it the m² nodes of
//! the graph.

use std::collections::BTreeMap;

use crate::decompose::partition::{autopartition, merge_leaves, LeafPortal};
use crate::decompose::polytope::{
    area, closest_features, planar_hull, polygon_normal, Features, Plane, Polytope, P3,
};
use crate::free_space::{CellTable, FreeSpace, Portal, ZOrder};
use crate::geometry::{dot, Aabb, Closest, Point};
use crate::object::space::{GrownPolyhedron, PolyhedralObject};
use crate::union_find::DisjointSets;

/// Why the space could not be decomposed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpatialDecomposeError {
    #[error("the box {bounds:?} does not strictly contain the object")]
    BoxTooSmall { bounds: Aabb<3> },
}

/// Sizes of the decomposition, for reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SpatialStats {
    /// Distinct facet planes of the (grown) object.
    pub planes: usize,
    /// Free leaves of the partition, before merging.
    pub leaves: usize,
    /// Reflex (concave) edges of the object, N.
    pub reflex_edges: usize,
    /// Free-space components (1 + number of sealed cavities).
    pub components: usize,
}

/// The decomposed spatial free space.
pub struct SpatialFreeSpace {
    planes: Vec<Plane>,
    cells: Vec<Polytope>,
    cell_features: Vec<Features>,
    /// The faces of each cell not wholly covered by portals: on the object
    /// or the box.
    walls: Vec<Vec<Features>>,
    portal_polygons: Vec<Vec<P3>>,
    portal_features: Vec<Features>,
    /// The edges of each cell as index pairs into its feature vertices.
    cell_edges: Vec<Vec<[u32; 2]>>,
    table: CellTable<3>,
    stats: SpatialStats,
}

impl SpatialFreeSpace {
    /// Decomposes `bounds` minus the grown object into convex cells.
    ///
    /// Guarantees: cells are closed convex polytopes with disjoint interiors
    /// covering the box minus the object's interior; each portal is a convex
    /// polygon of positive area on the boundary of both its cells; cells of
    /// the component touching the box are escapable.
    pub fn new(obstacle: &GrownPolyhedron, bounds: Aabb<3>) -> Result<Self, SpatialDecomposeError> {
        let ob = obstacle.bounds();
        if !(0..3).all(|i| bounds.min[i] < ob.min[i] && bounds.max[i] > ob.max[i]) {
            return Err(SpatialDecomposeError::BoxTooSmall { bounds });
        }
        let eps = 1e-10 * bounds.longest_side();
        let partition = autopartition(obstacle.facets(), &|p| obstacle.contains(p), &bounds, eps);
        let planes = partition.planes;
        let free: Vec<Polytope> = partition
            .leaves
            .into_iter()
            .filter(|l| l.1)
            .map(|l| l.0)
            .collect();
        let leaves = free.len();
        let mut merged = merge_leaves(free, &planes, eps);
        let (cells, cell_of_leaf) = number_cells(merged.shapes, &mut merged.sets, &bounds, eps);
        let (portals, portal_polygons) = cell_portals(&merged.portals, &cell_of_leaf, &planes, eps);
        let on_box: Vec<bool> = cells
            .iter()
            .map(|c| c.faces.iter().any(|f| f.plane >= partition.facet_planes))
            .collect();
        let walls = walls(&cells, &portals, &portal_polygons, &planes, eps);
        let cell_features: Vec<Features> = cells
            .iter()
            .map(|c| Features::of_polytope(c, &planes, eps))
            .collect();
        let cell_edges = cell_features.iter().map(edge_indices).collect();
        let portal_features = portal_polygons
            .iter()
            .map(|p| Features::of_polygon(p, polygon_normal(p)))
            .collect();
        let table = CellTable::new(
            cells.iter().map(Polytope::bounds).collect(),
            portals,
            &on_box,
            bounds,
            1e-9 * ob.longest_side(),
        );
        let stats = SpatialStats {
            planes: partition.facet_planes,
            leaves,
            reflex_edges: obstacle.reflex_edge_count(),
            components: table.components(),
        };
        Ok(SpatialFreeSpace {
            planes,
            cells,
            cell_features,
            walls,
            portal_polygons,
            portal_features,
            cell_edges,
            table,
            stats,
        })
    }

    /// The cells.
    pub fn cells(&self) -> &[Polytope] {
        &self.cells
    }

    /// The polygon of each portal.
    pub fn portal_polygons(&self) -> &[Vec<P3>] {
        &self.portal_polygons
    }

    /// Sizes of the decomposition.
    pub fn stats(&self) -> SpatialStats {
        self.stats
    }

    /// The plane table the cells' faces refer to.
    pub fn planes(&self) -> &[Plane] {
        &self.planes
    }
}

/// The merged shapes as cells numbered in Z order, and the cell of each
/// leaf.
fn number_cells(
    shapes: Vec<Option<Polytope>>,
    sets: &mut DisjointSets,
    bounds: &Aabb<3>,
    eps: f64,
) -> (Vec<Polytope>, Vec<usize>) {
    let mut cell_of_root = vec![usize::MAX; shapes.len()];
    let (roots, cells): (Vec<usize>, Vec<Polytope>) = shapes
        .into_iter()
        .enumerate()
        .filter_map(|(leaf, s)| s.map(|s| (leaf, s)))
        .unzip();
    let centres: Vec<P3> = cells.iter().map(|c| c.centre(eps)).collect();
    let order = ZOrder::new(&centres, bounds);
    for (k, &root) in roots.iter().enumerate() {
        cell_of_root[root] = order.rank(k);
    }
    let cell_of_leaf = sets.roots().into_iter().map(|r| cell_of_root[r]).collect();
    (order.apply(cells), cell_of_leaf)
}

/// The portals between cells, one per cell pair (ordered by the pair), each
/// the hull of the leaf portals between them.
fn cell_portals(
    leaf_portals: &[LeafPortal],
    cell_of_leaf: &[usize],
    planes: &[Plane],
    eps: f64,
) -> (Vec<Portal>, Vec<Vec<P3>>) {
    let mut pairs: BTreeMap<(usize, usize), (usize, Vec<P3>)> = BTreeMap::new();
    for p in leaf_portals {
        let [a, b] = p.leaves.map(|l| cell_of_leaf[l]);
        if a != b {
            let e = pairs
                .entry((a.min(b), a.max(b)))
                .or_insert((p.plane, Vec::new()));
            e.1.extend(p.polygon.iter().copied());
        }
    }
    let mut portals = Vec::with_capacity(pairs.len());
    let mut polygons = Vec::with_capacity(pairs.len());
    for ((a, b), (plane, pts)) in pairs {
        let polygon = planar_hull(&pts, planes[plane].normal, eps);
        if polygon.len() >= 3 {
            portals.push(Portal { cells: [a, b] });
            polygons.push(polygon);
        }
    }
    (portals, polygons)
}

/// The walls of each cell: its faces not wholly covered by portals.
fn walls(
    cells: &[Polytope],
    portals: &[Portal],
    portal_polygons: &[Vec<P3>],
    planes: &[Plane],
    eps: f64,
) -> Vec<Vec<Features>> {
    let mut covered: Vec<Vec<f64>> = cells.iter().map(|c| vec![0.0; c.faces.len()]).collect();
    for (p, poly) in portals.iter().zip(portal_polygons) {
        let a = area(poly);
        let n = polygon_normal(poly);
        for &c in &p.cells {
            if let Some(f) = cells[c].faces.iter().position(|f| {
                dot(f.normal(planes), n).abs() > 1.0 - 1e-9
                    && planes[f.plane].signed(poly[0]).abs() <= eps
            }) {
                covered[c][f] += a;
            }
        }
    }
    cells
        .iter()
        .zip(&covered)
        .map(|(c, cov)| {
            c.faces
                .iter()
                .zip(cov)
                .filter(|(f, &k)| area(&f.points) - k > 1e-9 * area(&f.points))
                .map(|(f, _)| Features::of_polygon(&f.points, f.normal(planes)))
                .collect()
        })
        .collect()
}

/// A polytope's edges as index pairs into its vertices: each end is the
/// nearest vertex (the features' edges join their vertices).
fn edge_indices(f: &Features) -> Vec<[u32; 2]> {
    let nearest = |p: P3| {
        (0..f.vertices.len())
            .min_by(|&i, &j| {
                crate::geometry::distance(p, f.vertices[i])
                    .total_cmp(&crate::geometry::distance(p, f.vertices[j]))
            })
            .map_or(0, |i| i as u32)
    };
    f.edges
        .iter()
        .map(|e| [nearest(e[0]), nearest(e[1])])
        .filter(|[a, b]| a != b)
        .collect()
}

/// The object's interior as convex polytopes, each given by its vertices.
/// For the physics engine's colliders.
pub fn convex_pieces(object: &PolyhedralObject) -> Vec<Vec<P3>> {
    let (pieces, _, eps) = object.convex_pieces();
    pieces.iter().map(|p| p.vertices(eps)).collect()
}

impl FreeSpace<3> for SpatialFreeSpace {
    type Obstacle = GrownPolyhedron;

    fn cell_table(&self) -> &CellTable<3> {
        &self.table
    }

    fn portal_to_cell(&self, portal: usize, cell: usize) -> Closest<3> {
        closest_features(&self.portal_features[portal], &self.cell_features[cell])
    }

    fn cell_to_cell(&self, a: usize, b: usize) -> Closest<3> {
        closest_features(&self.cell_features[a], &self.cell_features[b])
    }

    fn wall_to_wall(&self, a: usize, b: usize) -> f64 {
        let mut best = f64::INFINITY;
        for p in &self.walls[a] {
            for q in &self.walls[b] {
                best = best.min(closest_features(p, q).distance);
            }
        }
        best
    }

    fn outside_by(&self, cell: usize, p: Point<3>) -> f64 {
        self.cells[cell].outside_by(p, &self.planes)
    }

    fn cell_vertices(&self, cell: usize) -> &[Point<3>] {
        &self.cell_features[cell].vertices
    }

    fn cell_edges(&self, cell: usize) -> &[[u32; 2]] {
        &self.cell_edges[cell]
    }

    fn portal_vertices(&self, portal: usize) -> &[Point<3>] {
        &self.portal_polygons[portal]
    }
}
