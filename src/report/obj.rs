//! A Wavefront OBJ picture of a spatial solution, for any mesh viewer: the
//! object, every cell's faces, and each cage set's tightest grasp as a line
//! between the two finger points.

use std::fmt::Write;

use crate::solve::SpatialSolution;

/// The picture as OBJ text: groups `object`, `cells/<k>` and
/// `cage_set_<id>` (named with the critical distance).
pub fn spatial(s: &SpatialSolution) -> String {
    let mut out = String::from("# cagecheck: object, free-space cells, cage-set grasps\n");
    let mut next = 1usize;
    let _ = writeln!(out, "o object");
    for p in s.object.vertices() {
        let _ = writeln!(out, "v {} {} {}", p[0], p[1], p[2]);
    }
    for t in s.object.triangles() {
        let _ = writeln!(out, "f {} {} {}", t[0] + next, t[1] + next, t[2] + next);
    }
    next += s.object.vertices().len();
    for (k, cell) in s.map.space().cells().iter().enumerate() {
        let _ = writeln!(out, "o cells/{k}");
        for face in &cell.faces {
            for p in &face.points {
                let _ = writeln!(out, "v {} {} {}", p[0], p[1], p[2]);
            }
            let ids: Vec<String> = (0..face.points.len())
                .map(|i| (next + i).to_string())
                .collect();
            let _ = writeln!(out, "f {}", ids.join(" "));
            next += face.points.len();
        }
    }
    for set in s.map.cage_sets() {
        let d = if set.critical_distance.is_finite() {
            format!("{:.6}", set.critical_distance)
        } else {
            "inf".into()
        };
        let _ = writeln!(out, "o cage_set_{}_critical_{d}", set.id);
        for p in [set.tightest.a, set.tightest.b] {
            let _ = writeln!(out, "v {} {} {}", p[0], p[1], p[2]);
        }
        let _ = writeln!(out, "l {} {}", next, next + 1);
        next += 2;
    }
    out
}
