//! Solver against the brute-force grid oracle (tests/common): the solver's
//! critical distance never exceeds the oracle's at any grid placement, and on
//! shapes whose passages are wide against the grid spacing h it is within a
//! few h of it.

mod common;

use common::*;
use proptest::prelude::*;

fn close_to_oracle(rings: &Rings, cells_across: f64, seed: u64) {
    let s = solve(rings, 0.0);
    let size = s.object.bounds().longest_side();
    let h = size / cells_across;
    let oracle = Oracle::new(rings, h, 0.3 * size, seed);
    let gap = check_against_oracle(rings, &s, &oracle);
    assert!(
        gap <= 3.0 * h,
        "oracle exceeds the solver by {gap} > 3h = {} on {rings:?}",
        3.0 * h
    );
}

#[test]
fn i_beam_matches_oracle() {
    close_to_oracle(&i_beam(4.0, 1.0, 0.5, 3.0), 24.0, 1);
}

#[test]
fn u_shape_matches_oracle() {
    close_to_oracle(&u_shape(2.0, 1.0, 0.5, 3.0), 24.0, 2);
}

#[test]
fn comb_matches_oracle() {
    close_to_oracle(&comb(3, 0.6, 0.9, 1.6, 0.5), 26.0, 3);
}

#[test]
fn square_with_hole_matches_oracle() {
    // Pairs with a finger in the hole are infinite on both sides.
    let rings = square_ring(1.0, 0.6);
    let s = solve(&rings, 0.0);
    let oracle = Oracle::new(&rings, 0.1, 0.6, 4);
    check_against_oracle(&rings, &s, &oracle);
    let inf = (0..oracle.len())
        .filter(|&u| oracle.at(u, u).is_infinite())
        .count();
    assert!(inf > 0, "the grid has points in the hole");
}

#[test]
fn two_components_match_oracle() {
    // Two U's facing each other, not touching: a finger between them can
    // be squeezed against either.
    let mut rings = u_shape(1.0, 0.5, 0.3, 1.5);
    let other = map_rings(&rings, |p| [p[0] + 0.2, 3.2 - p[1]]);
    rings.extend(other);
    close_to_oracle(&rings, 24.0, 5);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Every grid path is a real escape motion, so the exact answer is never
    /// above the oracle, whatever the shape.
    #[test]
    fn solver_never_exceeds_oracle_on_random_polygons(n in 5usize..11, r_min in 0.2f64..0.7, seed in 0u64..1_000_000) {
        let rings = random_star(n, r_min, seed);
        prop_assume!(cagecheck::object::plane::PolygonalObject::new(&rings).is_ok());
        let s = solve(&rings, 0.0);
        let oracle = Oracle::new(&rings, 0.11, 0.4, seed);
        check_against_oracle(&rings, &s, &oracle);
    }
}
