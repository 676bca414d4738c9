//! The search starts from every placement with both fingers at one point:
//! the diagonal nodes, and the nodes of two cells that touch, even where no
//! portal and no chain of cells around the contact joins them (as when a
//! decomposition's rounding leaves a gap beside the contact).
//!
//! A hand-made planar free space of four axis-aligned rectangles, with its
//! own closest pairs (per-axis clamping), so nothing here depends on a
//! decomposition:
//!
//! ```text
//!   y=3  +----+---------+
//!        | C  |    D    |
//!   y=2  |    +----+----+
//!        |    |////| B  |
//!   y=1  |    +----+----+
//!        |    | A  |////
//!   y=0  +----+----+
//!       x=-1  0    1    2
//! ```
//!
//! Portals: A–C on x = 0 (y ∈ [0, 1]), C–D on x = 0 (y ∈ [2, 3]), D–B on
//! y = 2 (x ∈ [1, 2]). A and B touch only at the corner (1, 1), with no cell
//! around it to chain them: the hatched squares are obstacle.

use cagecheck::cage::{CageMap, Placement};
use cagecheck::critical::CriticalDistances;
use cagecheck::free_space::{CellTable, FreeSpace, Portal};
use cagecheck::geometry::{distance, Aabb, Closest, Point};
use cagecheck::graph::{node_index, Graph};

const A: usize = 0;
const B: usize = 1;
const C: usize = 2;
const D: usize = 3;

fn rect(min: Point<2>, max: Point<2>) -> Aabb<2> {
    Aabb { min, max }
}

/// The closest pair of two boxes: on each axis, a common coordinate where
/// the intervals overlap, else their facing ends.
fn closest(p: &Aabb<2>, q: &Aabb<2>) -> Closest<2> {
    let mut a = [0.0; 2];
    let mut b = [0.0; 2];
    for i in 0..2 {
        if p.max[i] < q.min[i] {
            (a[i], b[i]) = (p.max[i], q.min[i]);
        } else if q.max[i] < p.min[i] {
            (a[i], b[i]) = (p.min[i], q.max[i]);
        } else {
            let c = p.min[i].max(q.min[i]);
            (a[i], b[i]) = (c, c);
        }
    }
    Closest {
        distance: distance(a, b),
        on_first: a,
        on_second: b,
    }
}

struct Rectangles {
    cells: Vec<Aabb<2>>,
    vertices: Vec<Vec<Point<2>>>,
    portals: Vec<Aabb<2>>,
    portal_vertices: Vec<Vec<Point<2>>>,
    table: CellTable<2>,
}

const SIDES: [[u32; 2]; 4] = [[0, 1], [1, 2], [2, 3], [3, 0]];

impl Rectangles {
    fn new() -> Self {
        let cells = vec![
            rect([0.0, 0.0], [1.0, 1.0]),
            rect([1.0, 1.0], [2.0, 2.0]),
            rect([-1.0, 0.0], [0.0, 3.0]),
            rect([0.0, 2.0], [2.0, 3.0]),
        ];
        let portals = vec![
            (A, C, rect([0.0, 0.0], [0.0, 1.0])),
            (C, D, rect([0.0, 2.0], [0.0, 3.0])),
            (D, B, rect([1.0, 2.0], [2.0, 2.0])),
        ];
        let vertices = cells
            .iter()
            .map(|c| vec![c.min, [c.max[0], c.min[1]], c.max, [c.min[0], c.max[1]]])
            .collect();
        let bounds = rect([-1.0, 0.0], [2.0, 3.0]);
        // C lies on the box's wall: everything is one escapable component.
        let table = CellTable::new(
            cells.clone(),
            portals
                .iter()
                .map(|&(i, j, _)| Portal { cells: [i, j] })
                .collect(),
            &[false, false, true, false],
            bounds,
            1e-9 * bounds.longest_side(),
        );
        Rectangles {
            cells,
            vertices,
            portal_vertices: portals.iter().map(|p| vec![p.2.min, p.2.max]).collect(),
            portals: portals.into_iter().map(|p| p.2).collect(),
            table,
        }
    }
}

impl FreeSpace<2> for Rectangles {
    type Obstacle = ();

    fn cell_table(&self) -> &CellTable<2> {
        &self.table
    }

    fn portal_to_cell(&self, portal: usize, cell: usize) -> Closest<2> {
        closest(&self.portals[portal], &self.cells[cell])
    }

    fn cell_to_cell(&self, a: usize, b: usize) -> Closest<2> {
        closest(&self.cells[a], &self.cells[b])
    }

    // A lower bound on the walls' distance (they lie on the cells), which
    // only makes more nodes candidates for a set's tightest placement.
    fn wall_to_wall(&self, a: usize, b: usize) -> f64 {
        self.cell_to_cell(a, b).distance
    }

    fn outside_by(&self, cell: usize, p: Point<2>) -> f64 {
        let c = &self.cells[cell];
        (0..2)
            .map(|i| (c.min[i] - p[i]).max(p[i] - c.max[i]))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    fn cell_vertices(&self, cell: usize) -> &[Point<2>] {
        &self.vertices[cell]
    }

    fn cell_edges(&self, _: usize) -> &[[u32; 2]] {
        &SIDES
    }

    fn portal_vertices(&self, portal: usize) -> &[Point<2>] {
        &self.portal_vertices[portal]
    }
}

fn solved() -> CageMap<2, Rectangles> {
    let space = Rectangles::new();
    let graph = Graph::build(&space);
    let critical = CriticalDistances::search(&space, &graph);
    CageMap::new(space, graph, critical)
}

#[test]
fn cells_touching_at_a_corner_are_a_source() {
    let map = solved();
    // Both fingers at the corner (1, 1) are in A and in B: a point, which
    // cages nothing. Through the portals instead the fingers part by at
    // least 1 (B's finger to D, or A's to C, leaves the other a unit
    // away), which was once reported as a cage set closing on (1, 1).
    assert_eq!(map.critical().delta(node_index(A, B)), 0.0);
    assert!(map.cage_sets().is_empty(), "{:?}", map.cage_sets());
    // Fingers either side of the corner, on the segment through it (free:
    // it lies in A, then B), slide together along it: the critical
    // distance is their separation.
    let x = Placement {
        a: [0.9, 0.9],
        b: [1.2, 1.2],
    };
    let answer = map.query(&x).unwrap();
    assert!(!answer.caged, "{answer:?}");
    assert_eq!(answer.critical_distance, x.separation());
    // The escape path closes on the corner inside the node, never wider
    // than the start.
    let path = map.escape_path(&x).unwrap();
    let last = path.waypoints.last().unwrap();
    assert_eq!(last.a, last.b);
    assert!(path.max_separation <= x.separation() + 1e-12, "{path:?}");
    assert!(distance(last.a, [1.0, 1.0]) <= 1e-12, "{path:?}");
}

#[test]
fn cells_apart_are_not_a_source() {
    // A and D are a unit apart (the obstacle square between them): their
    // node reaches a diagonal node only with a finger crossing a portal a
    // unit from the other cell (A's to C: the portal x = 0, y ∈ [0, 1] is
    // 1 below D; D's to C or B likewise 1 above A), so δ* = 1, and the
    // closest placement of A × D, a unit apart, is not caged.
    let map = solved();
    assert_eq!(map.critical().delta(node_index(A, D)), 1.0);
    assert_eq!(map.critical().delta(node_index(A, A)), 0.0);
}
