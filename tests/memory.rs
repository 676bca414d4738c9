//! The memory estimate a solve is checked against (`memory_limit_gb`) errs
//! high: the peak resident memory of a process that only solves (Linux's
//! `VmHWM`) stays below the estimate, for a random star polygon of 3,000
//! vertices and for the 1,002-triangle torus of the mesh corpus (each a
//! whole solve: squeezing and stretching). Each solve runs in a child
//! process of its own (this test binary, rerun on one hidden test), so that
//! no other solve's or test's memory counts.

mod common;

use std::process::Command;

use cagecheck::object::mesh_format::parse_obj;
use cagecheck::object::plane::PolygonalObject;
use cagecheck::object::space::PolyhedralObject;
use cagecheck::solve::{solve_planar, solve_spatial, MemoryEstimate, SolverOptions};
use common::random_star;

/// Which solve a child runs.
const CHILD: &str = "CAGECHECK_MEMORY_CHILD";

/// The peak resident set size so far, in bytes (`VmHWM`).
fn peak_bytes() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("Linux /proc");
    let line = status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .expect("a VmHWM line");
    let kb: f64 = line
        .split_whitespace()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .expect("VmHWM in kB");
    kb * 1024.0
}

/// In a child: solves the named object and prints `peak P estimate E
/// edges N`.
#[test]
fn child() {
    let Ok(which) = std::env::var(CHILD) else {
        return;
    };
    let options = SolverOptions::default();
    let (e, edges) = match which.as_str() {
        "star" => {
            let star = PolygonalObject::new(&random_star(3000, 0.5, 4)).expect("a simple polygon");
            let s = solve_planar(&star, 0.0, &options).expect("solvable");
            (
                MemoryEstimate::of(s.map.space(), f64::INFINITY),
                s.map.graph().edge_count(),
            )
        }
        "torus" => {
            let path = concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/data/meshes/torus_textured.obj"
            );
            let text = std::fs::read_to_string(path).expect("the torus mesh");
            let torus = PolyhedralObject::repaired(&parse_obj(&text).expect("an OBJ file"))
                .expect("a solid")
                .0;
            let s = solve_spatial(&torus, 0.0, &options).expect("solvable");
            assert!(s.over_memory.is_none() && s.simplification.is_none());
            (
                MemoryEstimate::of(s.map.space(), f64::INFINITY),
                s.map.graph().edge_count(),
            )
        }
        other => panic!("no solve {other}"),
    };
    println!("peak {} estimate {} edges {edges}", peak_bytes(), e.bytes);
}

#[test]
#[cfg(target_os = "linux")]
fn the_estimate_is_above_the_peak() {
    for which in ["star", "torus"] {
        let out = Command::new(std::env::current_exe().expect("this test binary"))
            .args(["--exact", "child", "--nocapture", "--test-threads", "1"])
            .env(CHILD, which)
            .output()
            .expect("run the child");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{which}: {text}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        // libtest may print the test's name on the same line.
        let line = text
            .lines()
            .find_map(|l| l.find("peak ").map(|at| &l[at..]))
            .unwrap_or_else(|| panic!("{which}: no report in {text}"));
        let v: Vec<f64> = line
            .split_whitespace()
            .skip(1)
            .step_by(2)
            .take(3)
            .map(|x| x.parse().expect("a number"))
            .collect();
        let (peak, bound, edges) = (v[0], v[1], v[2]);
        // Large enough that the edges, not the process, decide the peak.
        assert!(edges > 3e6, "{which}: {edges} edges");
        assert!(
            peak <= bound,
            "{which}: peak {peak:.4e} bytes over the estimate {bound:.4e}"
        );
        println!("{which}: peak {peak:.4e}, estimate {bound:.4e}");
    }
}
