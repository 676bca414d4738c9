//! Every shipped scenario parses and solves, and its answers are consistent:
//! each cage set's tightest placement is caged in that set, and its escape
//! path (for finite sets) reaches the critical distance.

use std::path::Path;

use cagecheck::scenario::Scenario;
use cagecheck::solve::solve_planar;

#[test]
fn every_scenario_solves_consistently() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let s = Scenario::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let object = s.polygonal_object().unwrap();
        let sol = solve_planar(&object, s.fingers.radius, &s.solver).unwrap();
        for set in sol.map.cage_sets() {
            // The tightest placement lies in the closure of the set: its
            // critical distance is the set's, and the set is not empty.
            let x = set.tightest;
            let q = sol.map.query(&x).unwrap();
            assert!(
                q.critical_distance >= set.critical_distance - 1e-9,
                "{}: set {}",
                path.display(),
                set.id
            );
            assert!(
                x.separation() < set.critical_distance,
                "{}: set {} is empty",
                path.display(),
                set.id
            );
            if set.critical_distance.is_finite() {
                let p = sol.map.escape_path(&x).unwrap();
                assert!(
                    (p.max_separation - set.critical_distance).abs()
                        <= 1e-9 * set.critical_distance.max(1.0)
                );
            }
        }
        count += 1;
    }
    assert!(count >= 10, "expected at least 10 scenarios, found {count}");
}
