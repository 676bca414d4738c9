//! A Wavefront OBJ picture of a spatial solution, for any mesh viewer: the
//! object, the convex pieces of the grown object (round fingers), every
//! cell's faces, and each shown cage set's tightest grasp as a line between
//! the two finger points.

use std::fmt::Write;

use super::Listing;
use crate::solve::SpatialSolution;

/// The picture as OBJ text: groups `object`, `grown/<k>` (one per convex
/// piece of the grown object, for round fingers), `cells/<k>` and
/// `cage_set_<id>_critical_<δ*>_depth_<depth>` (the sets the listing shows,
/// in its order).
pub fn spatial(s: &SpatialSolution, listing: &Listing) -> String {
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
    let pieces = s.grown.pieces().iter().map(|(piece, _)| ("grown", piece));
    let cells = s.map.space().cells().iter().map(|cell| ("cells", cell));
    for (k, (group, polytope)) in pieces.enumerate().chain(cells.enumerate()) {
        let _ = writeln!(out, "o {group}/{k}");
        for face in &polytope.faces {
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
    let prec = super::decimals(s.object.bounds().longest_side());
    let label = |d: f64| {
        if d.is_finite() {
            format!("{d:.prec$}")
        } else {
            "inf".into()
        }
    };
    for set in listing.shown(s.map.cage_sets(), s.object.bounds().longest_side()) {
        let _ = writeln!(
            out,
            "o cage_set_{}_critical_{}_depth_{}",
            set.id,
            label(set.critical_distance),
            label(set.depth())
        );
        for p in [set.tightest.a, set.tightest.b] {
            let _ = writeln!(out, "v {} {} {}", p[0], p[1], p[2]);
        }
        let _ = writeln!(out, "l {} {}", next, next + 1);
        next += 2;
    }
    out
}
