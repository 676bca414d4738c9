//! The escape search (`guided` mode) against the solver's answer on the
//! I-beam: from a placement squeezed just wider than δ* it finds the way
//! out the solver predicts, and from one narrower than δ* (a squeezing
//! cage) it never gets the object out, whatever it tries.

mod common;

use cagecheck::cage::Placement;
use cagecheck::decompose::plane;
use cagecheck::sim::{plane as sim2, run_trial, Mode, Outcome, PhysicsParams, TrialSpec};

/// The I-beam's strongest cage set, its tightest grasp widened (or
/// narrowed) along its own axis to `ratio` × δ*, run in guided mode with
/// four seeds.
fn guided_outcomes(ratio: f64) -> Vec<Outcome> {
    let rings = common::i_beam(4.0, 1.0, 0.5, 3.0);
    let r = 0.04;
    let s = common::solve(&rings, r);
    let o = &s.object;
    let p = PhysicsParams::default();
    let engine =
        sim2::RapierEngine::new(&plane::convex_pieces(o).unwrap(), o.bounds(), r, p).unwrap();
    let set = &s.map.cage_sets()[0];
    let t = set.tightest;
    let s0 = t.separation();
    let u = [(t.a[0] - t.b[0]) / s0, (t.a[1] - t.b[1]) / s0];
    let h = (ratio * set.critical_distance - s0) / 2.0;
    let x = Placement {
        a: [t.a[0] + h * u[0], t.a[1] + h * u[1]],
        b: [t.b[0] - h * u[0], t.b[1] - h * u[1]],
    };
    let guide = |y: &Placement<2>, _| s.map.escape_path(y).ok();
    (0..4)
        .map(|seed| {
            let spec = TrialSpec {
                placement: x,
                mode: Mode::Guided,
                seed,
            };
            run_trial(&engine, &spec, &p, &guide).outcome
        })
        .collect()
}

#[test]
fn the_search_gets_the_i_beam_out_just_above_its_critical_distance() {
    let outcomes = guided_outcomes(1.1);
    assert!(
        outcomes
            .iter()
            .any(|o| matches!(o, Outcome::Escaped { .. })),
        "{outcomes:?}"
    );
}

#[test]
fn the_search_never_breaks_a_squeezing_cage() {
    for ratio in [0.8, 0.95] {
        let outcomes = guided_outcomes(ratio);
        assert!(
            outcomes
                .iter()
                .all(|o| !matches!(o, Outcome::Escaped { .. })),
            "{ratio}: {outcomes:?}"
        );
    }
}
