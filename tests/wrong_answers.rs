//! The harness sees a wrong answer: the same plan and seeds judged by the
//! solver's answer give no violation, and by a deliberately wrong one (every
//! stretching critical distance σ* × 0.8, so that free fixed-finger
//! placements are called stretch-caged) give violations, each with its seed.

mod common;

use cagecheck::compare::Class;
use cagecheck::decompose::plane;
use cagecheck::sim::plan::TrialOptions;
use cagecheck::sim::{plane as sim2, Mode, Outcome, PhysicsParams};
use cagecheck::validation::{validate, Settings, Validation};

/// A square C: outer [-2, 2]², cavity [-1.5, 1.5]², a mouth 0.6 wide
/// through the right wall: fingers in the cavity pressing outward on its
/// walls cannot pull it off (a stretching cage).
fn c_with_lips() -> common::Rings {
    vec![vec![
        [-2.0, -2.0],
        [2.0, -2.0],
        [2.0, -0.3],
        [1.5, -0.3],
        [1.5, -1.5],
        [-1.5, -1.5],
        [-1.5, 1.5],
        [1.5, 1.5],
        [1.5, 0.3],
        [2.0, 0.3],
        [2.0, 2.0],
        [-2.0, 2.0],
    ]]
}

/// A short fixed-finger validation of a C whose lips narrow its mouth (it
/// has stretching cages: fingers pressing outward on the inner walls),
/// with σ* scaled by `factor`.
fn run(factor: f64) -> Validation {
    let rings = c_with_lips();
    let r = 0.02;
    let mut s = common::solve(&rings, r);
    s.stretch.scale_critical_distances(factor);
    let o = &s.object;
    let p = PhysicsParams::default();
    let engine =
        sim2::RapierEngine::new(&plane::convex_pieces(o).unwrap(), o.bounds(), r, p).unwrap();
    let settings = Settings {
        radius: r,
        solver: Default::default(),
        physics: p,
        trials: TrialOptions {
            modes: vec![Mode::Fixed],
            per_placement: 2,
            uniform: 64,
            // Fingers in the cavity's far corners, pressing outward.
            explicit: vec![
                vec![-1.45, -1.45, 1.45, 1.45],
                vec![-1.45, 1.45, 1.45, -1.45],
                vec![0.0, -1.45, 0.0, 1.45],
            ],
            replay: false,
            ..Default::default()
        },
        expect: Default::default(),
        shard: None,
    };
    validate("c with lips", &s, &engine, &settings, &|_| {}).unwrap()
}

#[test]
fn a_wrong_stretching_answer_shows_as_violations() {
    let right = run(1.0);
    assert!(right.summary.valid > 100, "{}", right.summary.valid);
    assert!(
        right.summary.violations.is_empty(),
        "{:?}",
        right.summary.violations
    );
    // The plan holds real stretching cages: fixed placements caged by σ*
    // alone (squeezing calls them free), and they held.
    let stretch_only = right
        .records
        .iter()
        .filter(|r| {
            r.class == Class::ClearlyCaged
                && r.critical_distance
                    .is_some_and(|d| r.separation > d + right.tau)
        })
        .collect::<Vec<_>>();
    assert!(!stretch_only.is_empty());
    assert!(stretch_only
        .iter()
        .all(|r| !matches!(r.result.outcome, Outcome::Escaped { .. })));
    let wrong = run(0.8);
    assert_eq!(wrong.summary.trials, right.summary.trials, "same plan");
    assert!(
        !wrong.summary.violations.is_empty(),
        "σ* × 0.8 went unnoticed"
    );
    eprintln!(
        "{} stretch-caged placements held; σ* × 0.8: {} violations in {} trials",
        stretch_only.len(),
        wrong.summary.violations.len(),
        wrong.summary.trials
    );
    for v in &wrong.summary.violations {
        assert_eq!(v.mode, Mode::Fixed);
        let sigma = v.stretch_critical_distance.unwrap();
        // Judged caged only by the wrong σ*, from a placement the right
        // answer leaves free by stretching.
        assert!(v.separation > sigma + wrong.tau, "{v:?}");
    }
}
