//! An SVG picture of a planar solution: the object, the cells and portals,
//! each shown cage set's tightest grasp labelled with its critical
//! distance and depth, and each shown stretching set's widest grasp
//! (dashed) labelled with its σ* and depth.

use std::fmt::Write;

use super::{decimals, Listing};
use crate::free_space::FreeSpace;
use crate::geometry::Point;
use crate::solve::PlanarSolution;

/// Colours cycled through for cage sets.
pub const PALETTE: [&str; 8] = [
    "#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#e377c2", "#8c564b",
];

/// At most this many cage sets are drawn and labelled (the first in the
/// listing's order).
const MAX_SETS: usize = 60;

/// A distance for a label: two decimals fewer than the coordinates, or
/// `inf`.
fn label(d: f64, prec: usize) -> String {
    if d.is_finite() {
        format!("{d:.0$}", prec - 2)
    } else {
        "inf".into()
    }
}

fn path_of(rings: &[Vec<Point<2>>], prec: usize) -> String {
    let mut d = String::new();
    for ring in rings {
        for (i, p) in ring.iter().enumerate() {
            let _ = write!(
                d,
                "{}{:.prec$},{:.prec$} ",
                if i == 0 { "M" } else { "L" },
                p[0],
                -p[1]
            );
        }
        d.push_str("Z ");
    }
    d
}

/// The picture as an SVG document (y up, as in the input), with the cage
/// sets the listing shows, in its order.
pub fn planar(s: &PlanarSolution, listing: &Listing) -> String {
    let space = s.map.space();
    let b = space.bounds();
    let size = b.longest_side();
    let prec = decimals(size);
    let stroke = size / 800.0;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="{:.prec$} {:.prec$} {:.prec$} {:.prec$}" width="900" height="{:.0}">"#,
        b.min[0],
        -b.max[1],
        b.max[0] - b.min[0],
        b.max[1] - b.min[1],
        900.0 * (b.max[1] - b.min[1]) / (b.max[0] - b.min[0])
    );
    let _ = writeln!(
        out,
        r##"<rect x="{:.prec$}" y="{:.prec$}" width="{:.prec$}" height="{:.prec$}" fill="#fafafa" stroke="#888" stroke-width="{stroke:.prec$}"/>"##,
        b.min[0],
        -b.max[1],
        b.max[0] - b.min[0],
        b.max[1] - b.min[1]
    );
    let _ = writeln!(
        out,
        r##"<g fill="none" stroke="#bbb" stroke-width="{:.prec$}">"##,
        stroke * 0.6
    );
    for cell in space.cells() {
        let _ = writeln!(
            out,
            r#"<path d="{}"/>"#,
            path_of(std::slice::from_ref(cell), prec)
        );
    }
    let _ = writeln!(out, "</g>");
    let _ = writeln!(
        out,
        r##"<g stroke="#6a9fd4" stroke-width="{:.prec$}" stroke-dasharray="{:.prec$}">"##,
        stroke,
        stroke * 4.0
    );
    for [p, q] in space.portal_segments() {
        let _ = writeln!(
            out,
            r#"<line x1="{:.prec$}" y1="{:.prec$}" x2="{:.prec$}" y2="{:.prec$}"/>"#,
            p[0], -p[1], q[0], -q[1]
        );
    }
    let _ = writeln!(out, "</g>");
    if s.radius > 0.0 {
        let _ = writeln!(
            out,
            r##"<path d="{}" fill="#ccc" fill-rule="evenodd" stroke="#999" stroke-width="{stroke:.prec$}"/>"##,
            path_of(s.grown.rings(), prec)
        );
    }
    let _ = writeln!(
        out,
        r##"<path d="{}" fill="#555" fill-rule="evenodd" stroke="#222" stroke-width="{stroke:.prec$}"/>"##,
        path_of(s.object.rings(), prec)
    );
    let dot = (size / 150.0).max(s.radius);
    let font = size / 70.0;
    let shown = listing.shown(s.map.cage_sets(), s.object.bounds().longest_side());
    for set in shown.into_iter().take(MAX_SETS) {
        let colour = PALETTE[set.id % PALETTE.len()];
        let (a, bb) = (set.tightest.a, set.tightest.b);
        let _ = writeln!(out, r#"<g stroke="{colour}" fill="{colour}">"#);
        let _ = writeln!(
            out,
            r#"<line x1="{:.prec$}" y1="{:.prec$}" x2="{:.prec$}" y2="{:.prec$}" stroke-width="{:.prec$}"/>"#,
            a[0],
            -a[1],
            bb[0],
            -bb[1],
            stroke * 2.0
        );
        for p in [a, bb] {
            let _ = writeln!(
                out,
                r#"<circle cx="{:.prec$}" cy="{:.prec$}" r="{:.prec$}" stroke="none" fill-opacity="0.8"/>"#,
                p[0], -p[1], dot
            );
        }

        let _ = writeln!(
            out,
            r#"<text x="{:.prec$}" y="{:.prec$}" font-size="{font:.prec$}" stroke="none" font-family="sans-serif">#{} δ*={} depth={}</text>"#,
            (a[0] + bb[0]) / 2.0 + dot * 1.5,
            -(a[1] + bb[1]) / 2.0 - dot * 1.5,
            set.id,
            label(set.critical_distance, prec),
            label(set.depth(), prec)
        );
        let _ = writeln!(out, "</g>");
    }
    widest_grasps(&mut out, s, listing, [stroke, dot, font], prec);
    let _ = writeln!(out, "</svg>");
    out
}

/// The widest grasp of each stretching set the listing shows: a dashed
/// line between hollow finger marks, labelled with its stretching critical
/// distance and depth.
fn widest_grasps(
    out: &mut String,
    s: &PlanarSolution,
    listing: &Listing,
    [stroke, dot, font]: [f64; 3],
    prec: usize,
) {
    let size = s.object.bounds().longest_side();
    let sets = s.stretch.stretching_sets();
    for set in listing.shown(sets, size).into_iter().take(MAX_SETS) {
        let colour = PALETTE[(set.id + 4) % PALETTE.len()];
        let (a, b) = (set.widest.a, set.widest.b);
        let _ = writeln!(
            out,
            r#"<g class="stretching-set" stroke="{colour}" fill="none">"#
        );
        let _ = writeln!(
            out,
            r#"<line x1="{:.prec$}" y1="{:.prec$}" x2="{:.prec$}" y2="{:.prec$}" stroke-width="{:.prec$}" stroke-dasharray="{:.prec$}"/>"#,
            a[0],
            -a[1],
            b[0],
            -b[1],
            stroke * 2.0,
            stroke * 8.0
        );
        for p in [a, b] {
            let _ = writeln!(
                out,
                r#"<circle cx="{:.prec$}" cy="{:.prec$}" r="{:.prec$}" stroke-width="{:.prec$}"/>"#,
                p[0],
                -p[1],
                dot,
                stroke * 1.5
            );
        }
        let sigma = if set.critical_distance.is_finite() {
            format!("{:.1$}", set.critical_distance, prec - 2)
        } else {
            "-inf".into()
        };
        let _ = writeln!(
            out,
            r#"<text x="{:.prec$}" y="{:.prec$}" font-size="{font:.prec$}" stroke="none" fill="{colour}" font-family="sans-serif">s{} σ*={sigma} depth={}</text>"#,
            (a[0] + b[0]) / 2.0 + dot * 1.5,
            -(a[1] + b[1]) / 2.0 + dot * 3.0,
            set.id,
            label(set.depth(), prec)
        );
        let _ = writeln!(out, "</g>");
    }
}
