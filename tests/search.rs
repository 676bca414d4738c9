//! The Kruskal sweep against a plain reference written here over the
//! graph's public API: a bottleneck Dijkstra from the escapable nodes with
//! both fingers at one point (diagonal nodes, and touching cells) for every
//! δ*, cage sets by flood fill over edges lighter than the
//! common δ* (all edges for unreached nodes), least separations by the
//! exact cell-to-cell distance of every node. Shapes with symmetries (so
//! many equal weights) and with holes (unreached nodes).

mod common;

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use cagecheck::free_space::FreeSpace;
use cagecheck::graph::{node_cells, node_index};
use cagecheck::solve::PlanarSolution;
use common::*;

/// Total order on non-negative f64 for the heap.
#[derive(Clone, Copy, PartialEq)]
struct D(f64);
impl Eq for D {}
impl Ord for D {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}
impl PartialOrd for D {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

struct Reference {
    delta: Vec<f64>,
    /// (δ*, nodes ascending, least separation), strongest first, then by
    /// first node.
    sets: Vec<(f64, Vec<usize>, f64)>,
}

/// The nodes holding a placement with both fingers at one point (up to the
/// tolerance): escapable cells that touch, or one escapable cell twice.
fn is_source(s: &PlanarSolution, v: usize) -> bool {
    let space = s.map.space();
    let (i, j) = node_cells(v);
    space.is_escapable(i)
        && space.is_escapable(j)
        && (i == j || space.cell_to_cell(i, j).distance <= space.tolerance())
}

fn reference(s: &PlanarSolution) -> Reference {
    let space = s.map.space();
    let graph = s.map.graph();
    let n = graph.node_count();
    let mut adjacent: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for e in graph.edges() {
        let [u, v] = graph.endpoints(e);
        adjacent[u].push((v, e.weight()));
        adjacent[v].push((u, e.weight()));
    }
    let mut delta = vec![f64::INFINITY; n];
    let mut heap = BinaryHeap::new();
    for (v, d) in delta.iter_mut().enumerate() {
        if is_source(s, v) {
            *d = 0.0;
            heap.push(Reverse((D(0.0), v)));
        }
    }
    while let Some(Reverse((D(d), u))) = heap.pop() {
        if d > delta[u] {
            continue;
        }
        for &(v, w) in &adjacent[u] {
            let nd = d.max(w);
            if nd < delta[v] {
                delta[v] = nd;
                heap.push(Reverse((D(nd), v)));
            }
        }
    }
    // Groups: flood fill over edges lighter than the common δ* (any edge
    // between unreached nodes).
    let mut group = vec![usize::MAX; n];
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for start in 0..n {
        if group[start] != usize::MAX || delta[start] <= 0.0 {
            continue;
        }
        let d = delta[start];
        let g = groups.len();
        let mut members = vec![start];
        group[start] = g;
        let mut stack = vec![start];
        while let Some(u) = stack.pop() {
            for &(v, w) in &adjacent[u] {
                if group[v] == usize::MAX && delta[v] == d && (w < d || d.is_infinite()) {
                    group[v] = g;
                    members.push(v);
                    stack.push(v);
                }
            }
        }
        members.sort_unstable();
        groups.push(members);
    }
    let tie = space.tolerance();
    let mut sets: Vec<(f64, Vec<usize>, f64)> = groups
        .into_iter()
        .filter_map(|members| {
            let least = members
                .iter()
                .map(|&v| {
                    let (i, j) = node_cells(v);
                    space.cell_to_cell(i, j).distance
                })
                .fold(f64::INFINITY, f64::min);
            let d = delta[members[0]];
            (least < d - tie).then_some((d, members, least))
        })
        .collect();
    sets.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1[0].cmp(&y.1[0])));
    Reference { delta, sets }
}

fn check(name: &str, s: &PlanarSolution) {
    let r = reference(s);
    let graph = s.map.graph();
    let n = graph.node_count();
    let critical = s.map.critical();
    for v in 0..n {
        assert_eq!(
            critical.delta(v).to_bits(),
            r.delta[v].to_bits(),
            "{name}: δ* of node {v} {:?}",
            node_cells(v)
        );
    }
    let sets = s.map.cage_sets();
    assert_eq!(sets.len(), r.sets.len(), "{name}: number of cage sets");
    let size = s.map.space().bounds().longest_side();
    for (set, (d, members, least)) in sets.iter().zip(&r.sets) {
        assert_eq!(
            set.critical_distance.to_bits(),
            d.to_bits(),
            "{name}: set {}",
            set.id
        );
        let nodes: Vec<usize> = set.nodes.iter().map(|&(i, j)| node_index(i, j)).collect();
        assert_eq!(&nodes, members, "{name}: nodes of set {}", set.id);
        assert!(
            (set.tightest.separation() - least).abs() <= 1e-12 * size,
            "{name}: set {} tightest {} against {least}",
            set.id,
            set.tightest.separation()
        );
    }
    // The critical-path tree: every finite node's steps reach an escapable
    // node, crossing edges no heavier than its δ*, the heaviest equal to it.
    let mut weight: HashMap<(usize, usize), f64> = HashMap::new();
    for e in graph.edges() {
        let [u, v] = graph.endpoints(e);
        weight.insert((u.min(v), u.max(v)), e.weight());
    }
    for v in 0..n {
        let d = critical.delta(v);
        if !d.is_finite() {
            assert!(
                critical.step(v).is_none(),
                "{name}: unreached node {v} has a step"
            );
            continue;
        }
        let (mut at, mut heaviest, mut hops) = (v, 0.0f64, 0);
        while let Some(step) = critical.step(at) {
            let from = step.from as usize;
            let w = weight[&(at.min(from), at.max(from))];
            assert!(w <= d, "{name}: node {v} steps over {w} > δ* {d}");
            heaviest = heaviest.max(w);
            at = from;
            hops += 1;
            assert!(hops <= n, "{name}: steps from node {v} loop");
        }
        assert!(
            is_source(s, at),
            "{name}: node {v}'s steps end at {:?}",
            node_cells(at)
        );
        assert_eq!(heaviest.to_bits(), d.to_bits(), "{name}: node {v}");
    }
}

#[test]
fn sweep_matches_the_reference_on_symmetric_shapes() {
    check("I-beam", &solve(&i_beam(4.0, 1.0, 0.5, 3.0), 0.0));
    check("U", &solve(&u_shape(3.0, 1.0, 0.5, 2.0), 0.0));
    check("comb", &solve(&comb(5, 0.3, 0.4, 1.0, 0.3), 0.0));
    check("square ring", &solve(&square_ring(1.0, 0.5), 0.0));
}

#[test]
fn sweep_matches_the_reference_with_round_fingers() {
    check("I-beam r", &solve(&i_beam(4.0, 1.0, 0.5, 3.0), 0.1));
    check("comb r", &solve(&comb(4, 0.3, 0.5, 1.0, 0.3), 0.05));
}

#[test]
fn sweep_matches_the_reference_on_random_stars() {
    for seed in 0..4 {
        check(
            &format!("star {seed}"),
            &solve(&random_star(60 + 20 * seed as usize, 0.4, seed), 0.0),
        );
    }
}

/// The direct JSON writer gives exactly the text of the JSON value.
#[test]
fn solution_text_is_the_value_text() {
    use cagecheck::report::json;
    for (rings, radius) in [
        (i_beam(4.0, 1.0, 0.5, 3.0), 0.0),
        (i_beam(4.0, 1.0, 0.5, 3.0), 0.1),
        (square_ring(1.0, 0.5), 0.0),
        (random_star(80, 0.4, 3), 0.0),
    ] {
        let s = solve(&rings, radius);
        assert_eq!(
            json::planar_solution_text(&s),
            json::planar_solution(&s).to_string()
        );
    }
    let s = solve3(&common::solid::cup(2.0, 1.0, 0.5, 2.0));
    assert!(!s.map.cage_sets().is_empty());
    assert_eq!(
        json::spatial_solution_text(&s),
        json::spatial_solution(&s).to_string()
    );
}
