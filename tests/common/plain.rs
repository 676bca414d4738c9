//! A planar free space with only the trait's required methods forwarded,
//! so that every other answer is the trait's default: the reference the
//! fast paths are checked against, in the tests and in the solver bench
//! (which includes this file by path).

use cagecheck::decompose::plane::PlanarFreeSpace;
use cagecheck::free_space::{CellTable, FreeSpace};
use cagecheck::geometry::{Closest, Point};
use cagecheck::object::plane::PolygonalObject;

/// The planar free space with only the required methods forwarded: every
/// other answer is the trait's default (full closest pairs for the edge
/// weights and cell distances, the wall distance for wall tests, the R-tree
/// for point location).
pub struct Plain<'a>(pub &'a PlanarFreeSpace);

impl FreeSpace<2> for Plain<'_> {
    type Obstacle = PolygonalObject;
    fn cell_table(&self) -> &CellTable<2> {
        self.0.cell_table()
    }
    fn portal_to_cell(&self, portal: usize, cell: usize) -> Closest<2> {
        self.0.portal_to_cell(portal, cell)
    }
    fn cell_to_cell(&self, a: usize, b: usize) -> Closest<2> {
        self.0.cell_to_cell(a, b)
    }
    fn wall_to_wall(&self, a: usize, b: usize) -> f64 {
        self.0.wall_to_wall(a, b)
    }
    fn outside_by(&self, cell: usize, p: Point<2>) -> f64 {
        self.0.outside_by(cell, p)
    }
    fn cell_vertices(&self, cell: usize) -> &[Point<2>] {
        self.0.cell_vertices(cell)
    }
    fn cell_edges(&self, cell: usize) -> &[[u32; 2]] {
        self.0.cell_edges(cell)
    }
    fn portal_vertices(&self, portal: usize) -> &[Point<2>] {
        self.0.portal_vertices(portal)
    }
}
