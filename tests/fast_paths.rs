//! The free spaces' fast paths answer exactly as the plain ones: point
//! location through the bucket grid as through the R-tree, and the whole
//! squeezing pipeline (edge weights from the batched distance kernel,
//! early-exit wall tests, pruned tightest placements) as the pipeline on the
//! trait's plain answers, bit for bit; and in both dimensions every edge
//! weight is its portal's distance to its cell, whatever blocks the weights
//! were computed in.

mod common;

use cagecheck::cage::{CageMap, Placement};
use cagecheck::critical::CriticalDistances;
use cagecheck::decompose::plane::PlanarFreeSpace;
use cagecheck::decompose::space::SpatialFreeSpace;
use cagecheck::free_space::FreeSpace;
use cagecheck::geometry::{lerp, Point};
use cagecheck::graph::Graph;
use cagecheck::object::plane::PolygonalObject;
use cagecheck::object::space::PolyhedralObject;
use cagecheck::object::Fit;
use common::plain::Plain;
use common::{comb, i_beam, map_rings, random_star, rigid, square_ring, Rings};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn shapes() -> Vec<(&'static str, Rings)> {
    vec![
        ("star 40", random_star(40, 0.3, 7)),
        ("star 300", random_star(300, 0.5, 11)),
        ("star 1500", random_star(1500, 0.5, 3)),
        ("i-beam", i_beam(2.0, 0.4, 0.3, 2.0)),
        ("square ring", square_ring(2.0, 0.6)),
        ("comb", comb(5, 1.0, 0.3, 0.5, 0.4)),
        (
            "far star",
            map_rings(&random_star(200, 0.5, 5), rigid(0.7, [3e4, -2e4])),
        ),
    ]
}

fn space(rings: &Rings) -> PlanarFreeSpace {
    let object = PolygonalObject::new(rings).expect("valid test polygon");
    let reach = object.bounds();
    PlanarFreeSpace::new(&object, reach.expanded(0.5 * reach.longest_side())).expect("decomposable")
}

/// Points where point location is delicate, then uniform ones: portal ends
/// and points along portals, cell vertices, the box's walls and corners,
/// and points just outside the box (within and beyond the tolerance).
fn probes(space: &PlanarFreeSpace, rng: &mut ChaCha8Rng) -> Vec<Point<2>> {
    let b = space.bounds();
    let tol = space.tolerance();
    let mut ps = Vec::new();
    for s in space.portal_segments() {
        ps.extend([s[0], s[1], lerp(s[0], s[1], 0.5)]);
        ps.push(lerp(s[0], s[1], rng.random::<f64>()));
    }
    for c in space.cells() {
        ps.extend(c.iter().copied());
    }
    let uniform = |rng: &mut ChaCha8Rng| -> Point<2> {
        std::array::from_fn(|k| b.min[k] + rng.random::<f64>() * (b.max[k] - b.min[k]))
    };
    for _ in 0..2000 {
        let p = uniform(rng);
        for off in [0.0, 0.5 * tol, 3.0 * tol] {
            ps.push([b.min[0] - off, p[1]]);
            ps.push([b.max[0] + off, p[1]]);
            ps.push([p[0], b.min[1] - off]);
            ps.push([p[0], b.max[1] + off]);
        }
    }
    ps.extend([b.min, b.max, [b.min[0], b.max[1]], [b.max[0], b.min[1]]]);
    for _ in 0..20_000 {
        ps.push(uniform(rng));
    }
    ps
}

#[test]
fn grid_point_location_answers_as_the_r_tree() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for (name, rings) in shapes() {
        let s = space(&rings);
        let (mut inside, mut shared) = (0, 0);
        for p in probes(&s, &mut rng) {
            let want = s.cell_table().locate(p, |c| s.outside_by(c, p));
            assert_eq!(s.locate(p), want, "{name}: {p:?}");
            // Every cell within the tolerance, by both, as a scan finds them.
            let tol = s.tolerance();
            let all: Vec<usize> = (0..s.cell_count())
                .filter(|&c| s.outside_by(c, p) <= tol)
                .collect();
            assert_eq!(s.cells_at(p).as_slice(), all, "{name}: {p:?}");
            let table = s.cell_table().cells_at(p, |c| s.outside_by(c, p));
            assert_eq!(table.as_slice(), all, "{name}: {p:?}");
            assert_eq!(want.is_some(), !all.is_empty(), "{name}: {p:?}");
            assert!(want.is_none_or(|c| all.contains(&c)), "{name}: {p:?}");
            if want.is_some() {
                inside += 1;
            }
            let holders = (0..s.cell_count())
                .filter(|&c| s.outside_by(c, p) <= 0.0)
                .count();
            if holders > 1 {
                shared += 1;
            }
        }
        // The probes did reach cells, and points on shared boundaries.
        assert!(inside > 10_000, "{name}: {inside}");
        assert!(shared > 10, "{name}: {shared}");
    }
}

#[test]
fn fast_pipeline_is_the_plain_pipeline_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    for (name, rings) in shapes() {
        // The decomposition is deterministic: two builds, one space.
        let s = space(&rings);
        let fast_space = space(&rings);
        let graph = Graph::build(&fast_space);
        let critical = CriticalDistances::search(&fast_space, &graph);
        let fast = CageMap::new(fast_space, graph, critical);
        let plain_space = Plain(&s);
        let graph = Graph::build(&plain_space);
        let critical = CriticalDistances::search(&plain_space, &graph);
        let plain = CageMap::new(plain_space, graph, critical);
        assert_eq!(fast.graph().edges(), plain.graph().edges(), "{name}");
        for v in 0..fast.graph().node_count() {
            assert_eq!(
                fast.critical().delta(v).to_bits(),
                plain.critical().delta(v).to_bits(),
                "{name}: node {v}"
            );
        }
        assert!(!fast.cage_sets().is_empty(), "{name}");
        assert_eq!(fast.cage_sets().len(), plain.cage_sets().len(), "{name}");
        for (x, y) in fast.cage_sets().iter().zip(plain.cage_sets()) {
            assert_eq!(x.critical_distance.to_bits(), y.critical_distance.to_bits());
            assert_eq!(x.nodes, y.nodes, "{name}");
            assert_eq!(x.tightest, y.tightest, "{name}");
        }
        let b = s.bounds();
        for _ in 0..5000 {
            let mut p = || -> Point<2> {
                std::array::from_fn(|k| b.min[k] + rng.random::<f64>() * (b.max[k] - b.min[k]))
            };
            let x = Placement { a: p(), b: p() };
            assert_eq!(fast.query(&x), plain.query(&x), "{name}: {x:?}");
        }
    }
}

/// Every (portal, cell) pair has one edge, weighing the portal's distance
/// to the cell bit for bit (0 for the portal's own two cells): the rows,
/// computed in blocks of portals, land where they belong. The star has
/// enough portals for several blocks in each of the 16 chunks the rows are
/// split into.
#[test]
fn every_edge_weighs_its_portals_distance_to_its_cell() {
    let space = space(&random_star(2500, 0.5, 5));
    let graph = Graph::build(&space);
    let (m, p) = (space.cell_count(), space.portals().len());
    assert!(p > 16 * 64, "only {p} portals");
    assert_eq!(graph.edge_count(), m * p);
    let mut seen = vec![false; m * p];
    for e in graph.edges() {
        let (portal, cell) = graph.portal_and_cell(e);
        assert!(!std::mem::replace(&mut seen[portal * m + cell], true));
        let want = if space.portals()[portal].cells.contains(&cell) {
            0.0
        } else {
            space.portal_to_cell(portal, cell).distance
        };
        assert_eq!(
            e.weight().to_bits(),
            want.to_bits(),
            "portal {portal}, cell {cell}"
        );
    }
}

/// The spatial free space's fast routines answer as the defaults: the rows
/// of a block of portals, computed cell by cell across the block, are the
/// portals' distances to every cell, bit for bit, for blocks of any length
/// and start; the early-exit wall test agrees with the wall distance for
/// every pair of cells, at reaches just below, at and above it.
#[test]
fn spatial_fast_routines_answer_as_the_defaults() {
    // An egg carton: a slab with 25 separate bumps, rotated off the axes.
    let xs: Vec<f64> = (0..=9).map(f64::from).collect();
    let carton = common::solid::grid_solid(&xs, &xs, &[0.0, 0.5, 1.0], |i, j, k| {
        k == 0 || (i % 2 == 0 && j % 2 == 0)
    });
    let carton = common::solid::map_mesh(&carton, common::solid::random_rigid(3));
    let (object, _) = PolyhedralObject::new(&carton).expect("a valid solid");
    let grown = object.grown(0.0, 0, Fit::Inscribed).expect("point fingers");
    let b = grown.bounds();
    let space =
        SpatialFreeSpace::new(&grown, b.expanded(0.5 * b.longest_side())).expect("decomposes");
    let (m, p) = (space.cell_count(), space.portals().len());
    assert!(p > 100, "only {p} portals");
    for block in [0..p, 0..1, 5..70, p - 3..p] {
        let mut rows = vec![f64::NAN; block.len() * m];
        space.portal_rows(block.clone(), &mut rows);
        for (i, portal) in block.clone().enumerate() {
            for cell in 0..m {
                assert_eq!(
                    rows[i * m + cell].to_bits(),
                    space.portal_to_cell(portal, cell).distance.to_bits(),
                    "block {block:?}: portal {portal}, cell {cell}"
                );
            }
        }
    }
    let mut near = 0;
    for a in 0..m {
        for b in a..m {
            let d = space.wall_to_wall(a, b);
            for reach in [
                d,
                d * (1.0 - 1e-12),
                d * (1.0 + 1e-12),
                d + 0.5,
                d - 0.5,
                0.0,
            ] {
                if reach.is_finite() && reach >= 0.0 {
                    assert_eq!(
                        space.walls_within(a, b, reach),
                        d <= reach,
                        "cells {a}, {b}: wall distance {d}, reach {reach}"
                    );
                }
            }
            near += (d < 1.0) as usize;
        }
    }
    assert!(near > 100, "only {near} pairs of cells with walls within 1");
}
