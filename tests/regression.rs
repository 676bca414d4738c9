//! Physics regression over every shipped scenario, quick settings and fixed
//! seeds: no violations (clearly caged placements never escape), every
//! expectation of the scenario's `[expect]` holding (as `validate --quick`
//! judges it), and outcome counts within tolerance of the baselines in
//! `reports/<scenario>/baseline.json`.
//!
//! `CAGECHECK_BLESS=1 cargo test --release --test regression` rewrites the
//! baselines after a deliberate change.

use std::path::Path;

use cagecheck::compare::Summary;
use cagecheck::scenario::Scenario;
use cagecheck::sim::plan::Selection;
use cagecheck::validation::{self, Validation};
use serde_json::{json, Value};

/// The scenario at `path` validated with the quick plan, as `validate --quick` runs it.
fn quick(path: &Path) -> Validation {
    let dir = path.parent().unwrap();
    let s = Scenario::parse(&std::fs::read_to_string(path).unwrap()).unwrap();
    let name = path.file_stem().unwrap().to_string_lossy().into_owned();
    let object = s
        .object(|p| std::fs::read(dir.join(p)).map_err(|e| e.to_string()))
        .unwrap();
    let mut settings = s.validation_settings();
    settings.quick();
    settings.trials.record = Selection::Off;
    validation::run(&name, &object, &settings, &|_| {})
        .unwrap()
        .validation
}

fn figures(s: &Summary) -> Value {
    json!({ "trials": s.trials, "escaped": s.escaped, "held": s.held, "invalid": s.invalid, "confirmed_by_escape": s.confirmed_by_escape, "confirmed_by_replay": s.confirmed_by_replay })
}

#[test]
fn every_scenario_holds_against_physics() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bless = std::env::var_os("CAGECHECK_BLESS").is_some();
    let mut files: Vec<_> = std::fs::read_dir(root.join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let mut problems = Vec::new();
    for path in files {
        let v = quick(&path);
        let name = v.scenario.clone();
        let s = &v.summary;
        if !s.violations.is_empty() {
            problems.push(format!(
                "{name}: {} violations, first seed {}",
                s.violations.len(),
                s.violations[0].seed
            ));
        }
        // The scenario's own [expect], judged as `validate --quick` does.
        for f in &v.failures {
            problems.push(format!("{name}: {f}"));
        }
        let baseline = root.join("reports").join(&name).join("baseline.json");
        let now = figures(s);
        if bless {
            std::fs::create_dir_all(baseline.parent().unwrap()).unwrap();
            std::fs::write(
                &baseline,
                serde_json::to_string_pretty(&now).unwrap() + "\n",
            )
            .unwrap();
            continue;
        }
        let Ok(text) = std::fs::read_to_string(&baseline) else {
            problems.push(format!(
                "{name}: no baseline at {} (run with CAGECHECK_BLESS=1)",
                baseline.display()
            ));
            continue;
        };
        let base: Value = serde_json::from_str(&text).unwrap();
        for key in [
            "trials",
            "escaped",
            "held",
            "invalid",
            "confirmed_by_escape",
            "confirmed_by_replay",
        ] {
            let (a, b) = (
                now[key].as_u64().unwrap() as f64,
                base[key].as_u64().unwrap_or(0) as f64,
            );
            // Counts may drift with the platform's floating point: allow 10%
            // of the trials, and at least 2.
            let slack = (0.1 * base["trials"].as_u64().unwrap_or(0) as f64).max(2.0);
            if key == "trials" && a != b || (a - b).abs() > slack {
                problems.push(format!("{name}: {key} {a} against baseline {b}"));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
