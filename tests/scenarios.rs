//! Every shipped scenario parses and solves, and its answers are consistent:
//! each cage set is non-empty, its tightest placement has the set's
//! critical distance, and (for finite sets) its escape path reaches it.

use std::path::Path;

use cagecheck::free_space::FreeSpace;
use cagecheck::object::Object;
use cagecheck::scenario::Scenario;
use cagecheck::solve::{solve_planar, solve_spatial, Solution};

fn check<const D: usize, O, F: FreeSpace<D>>(name: &str, s: &Solution<D, O, F>) {
    for set in s.map.cage_sets() {
        let x = set.tightest;
        let q = s.map.query(&x).unwrap();
        assert!(
            q.critical_distance >= set.critical_distance - 1e-9,
            "{name}: set {}",
            set.id
        );
        assert!(
            x.separation() < set.critical_distance,
            "{name}: set {} is empty",
            set.id
        );
        if set.critical_distance.is_finite() {
            let p = s.map.escape_path(&x).unwrap();
            assert!(
                (p.max_separation - set.critical_distance).abs()
                    <= 1e-9 * set.critical_distance.max(1.0)
            );
        }
    }
}

#[test]
fn every_scenario_solves_consistently() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let (mut planar, mut spatial) = (0, 0);
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let name = path.display().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        let s = Scenario::parse(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        match s
            .object(|p| std::fs::read(dir.join(p)).map_err(|e| e.to_string()))
            .unwrap()
        {
            Object::Planar(o) => {
                check(
                    &name,
                    &solve_planar(&o, s.fingers.radius, &s.solver).unwrap(),
                );
                planar += 1;
            }
            Object::Spatial(o, _) => {
                check(
                    &name,
                    &solve_spatial(&o, s.fingers.radius, &s.solver).unwrap(),
                );
                spatial += 1;
            }
        }
    }
    assert!(
        planar >= 10 && spatial >= 5,
        "expected at least 10 planar and 5 polyhedral scenarios, found {planar} and {spatial}"
    );
}
