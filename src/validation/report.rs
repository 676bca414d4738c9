//! Validation reports: Markdown for people, SVG plots (escape rate against
//! d/δ* per cage set; the object with the tested placements coloured by
//! outcome). JSON is the serialised [`Validation`] itself.

use std::fmt::Write;

use super::Validation;
use crate::compare::Class;
use crate::object::Object;
use crate::report::svg::PALETTE;
use crate::sim::{Mode, Outcome};

fn opt(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{x:.4}"))
}

fn ratio(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{x:.3}"))
}

/// The report as Markdown.
pub fn markdown(v: &Validation, links: &[(&str, &str)]) -> String {
    let s = &v.summary;
    let mut out = format!("# Validation: {}\n\n", v.scenario);
    let verdict = if v.failures.is_empty() {
        "**passes** its `[expect]`".to_string()
    } else {
        format!("**fails** its `[expect]`: {}", v.failures.join("; "))
    };
    let _ = writeln!(out, "The scenario {verdict}.\n");
    let points = if v.scenario_finger_radius == Some(0.0) {
        " (the scenario's fingers are points, which cannot be simulated: every δ* here is \
         for this radius; `cage solve` gives the point-finger answer)"
    } else {
        ""
    };
    let _ = writeln!(
        out,
        "- dimension {}, finger radius {}{points}, band τ = {:.3e}",
        v.dimension, v.finger_radius, v.tau
    );
    let _ = writeln!(
        out,
        "- {} trials ({} valid, {} invalid: share {:.2}%), {} escaped, {} held, {} borderline",
        s.trials,
        s.valid,
        s.invalid,
        100.0 * s.invalid_share,
        s.escaped,
        s.held,
        s.borderline
    );
    let _ = writeln!(
        out,
        "- **violations** (clearly caged yet escaped): {}",
        s.violations.len()
    );
    let _ = writeln!(out, "- confirmed: {} clearly free trials escaped; {} escape paths replayed clear (deepest penetration {:.3} radii); {} clearly free trials held", s.confirmed_by_escape, s.confirmed_by_replay, s.replay_max_penetration, s.unconfirmed);
    let _ = writeln!(
        out,
        "- {:.1} trials/s on {} threads; solve {:.3} s, trials {:.2} s, replays {:.2} s",
        v.timings.trials_per_second,
        v.timings.threads,
        v.timings.solve_s,
        v.timings.trials_s,
        v.timings.replay_s
    );
    if let Some(sh) = v.shard {
        let _ = writeln!(out, "- shard {}/{}", sh.index, sh.count);
    }
    for (name, file) in links {
        let _ = writeln!(out, "- {name}: [{file}]({file})");
    }
    let _ = writeln!(out, "\n## Cage sets\n\n| set | δ* | swept trials | smallest escaped d | ratio | largest held d | ratio |\n|---:|---:|---:|---:|---:|---:|---:|");
    for c in &s.cage_sets {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} |",
            c.id,
            c.critical_distance
                .map_or("∞".into(), |d| format!("{d:.4}")),
            c.trials,
            opt(c.min_escaped_separation),
            ratio(c.min_escaped_ratio),
            opt(c.max_held_separation),
            ratio(c.max_held_ratio)
        );
    }
    if !s.violations.is_empty() {
        let _ = writeln!(out, "\n## Violations\n\n| trial | mode | seed | a | b | d | δ* |\n|---:|---|---:|---|---|---:|---:|");
        for r in &s.violations {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {:?} | {:?} | {:.4} | {} |",
                r.trial,
                r.mode,
                r.seed,
                r.a,
                r.b,
                r.separation,
                opt(r.critical_distance)
            );
        }
    }
    out
}

/// Escape rate against d/δ* per cage set and mode, with the prediction (a
/// step at d/δ* = 1) drawn in.
pub fn escape_rate_svg(v: &Validation) -> String {
    let (w, h, m) = (720.0, 420.0, 50.0);
    let sets: Vec<_> = v
        .summary
        .cage_sets
        .iter()
        .filter(|c| !c.escape_rate.is_empty())
        .take(PALETTE.len())
        .collect();
    let max_ratio = sets
        .iter()
        .flat_map(|c| c.escape_rate.iter().map(|p| p.ratio))
        .fold(1.4, f64::max);
    let x = |r: f64| m + (w - 2.0 * m) * r / max_ratio;
    let y = |e: f64| h - m - (h - 2.0 * m) * e;
    let mut out = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = write!(
        out,
        r##"<rect width="{w}" height="{h}" fill="white"/><line x1="{m}" y1="{}" x2="{}" y2="{}" stroke="#333"/><line x1="{m}" y1="{m}" x2="{m}" y2="{}" stroke="#333"/>"##,
        h - m,
        w - m,
        h - m,
        h - m
    );
    let _ = write!(
        out,
        r##"<polyline points="{},{} {},{} {},{} {},{}" fill="none" stroke="#999" stroke-dasharray="6 4"/>"##,
        x(0.0),
        y(0.0),
        x(1.0),
        y(0.0),
        x(1.0),
        y(1.0),
        x(max_ratio),
        y(1.0)
    );
    let _ = write!(
        out,
        r#"<text x="{}" y="{}" text-anchor="middle">d / δ*</text><text x="14" y="{}" transform="rotate(-90 14 {})" text-anchor="middle">escape rate</text>"#,
        w / 2.0,
        h - 12.0,
        h / 2.0,
        h / 2.0
    );
    for k in 0..=4 {
        let r = max_ratio * k as f64 / 4.0;
        let _ = write!(
            out,
            r#"<text x="{}" y="{}" text-anchor="middle">{r:.2}</text>"#,
            x(r),
            h - m + 16.0
        );
        let e = k as f64 / 4.0;
        let _ = write!(
            out,
            r#"<text x="{}" y="{}" text-anchor="end">{e:.2}</text>"#,
            m - 6.0,
            y(e) + 4.0
        );
    }
    for (i, c) in sets.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        for (mode, dash) in [(Mode::Fixed, ""), (Mode::Squeeze, "4 3")] {
            let pts: Vec<String> = c
                .escape_rate
                .iter()
                .filter(|p| p.mode == mode)
                .map(|p| {
                    format!(
                        "{:.1},{:.1}",
                        x(p.ratio),
                        y(p.escaped as f64 / p.trials as f64)
                    )
                })
                .collect();
            if !pts.is_empty() {
                let _ = write!(
                    out,
                    r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="2" stroke-dasharray="{dash}"/>"#,
                    pts.join(" ")
                );
            }
        }
        let _ = write!(
            out,
            r#"<text x="{}" y="{}" fill="{colour}">set {} (δ* = {})</text>"#,
            w - m - 150.0,
            m + 16.0 * i as f64,
            c.id,
            opt(c.critical_distance)
        );
    }
    let _ = write!(
        out,
        r##"<text x="{}" y="{}" fill="#333">solid: fixed, dashed: squeeze; grey: prediction</text>"##,
        m + 8.0,
        m - 10.0
    );
    out.push_str("</svg>\n");
    out
}

/// The object's outline as segments in the xy plane: the rings of a
/// polygon, or the triangle edges of a polyhedron projected along z.
pub fn outline(object: &Object) -> Vec<[[f64; 2]; 2]> {
    match object {
        Object::Planar(o) => o
            .rings()
            .iter()
            .flat_map(|r| (0..r.len()).map(move |i| [r[i], r[(i + 1) % r.len()]]))
            .collect(),
        Object::Spatial(o, _) => {
            let v = o.vertices();
            let xy = |i: usize| [v[i][0], v[i][1]];
            o.triangles()
                .iter()
                .flat_map(|t| (0..3).map(move |i| [xy(t[i]), xy(t[(i + 1) % 3])]))
                .collect()
        }
    }
}

/// The object (as outline segments in the plot's plane) with each tested
/// placement's fingers coloured by outcome: escaped red, held green,
/// invalid grey; clearly caged placements drawn larger.
pub fn placements_svg(v: &Validation, outline: &[[[f64; 2]; 2]]) -> String {
    let pts: Vec<[f64; 2]> = outline
        .iter()
        .flatten()
        .copied()
        .chain(
            v.records
                .iter()
                .flat_map(|r| [[r.a[0], r.a[1]], [r.b[0], r.b[1]]]),
        )
        .collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &pts {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9);
    let (w, m) = (720.0, 20.0);
    let s = (w - 2.0 * m) / span;
    let hgt = (hi[1] - lo[1]) * s + 2.0 * m;
    let tx = |p: [f64; 2]| (m + (p[0] - lo[0]) * s, hgt - m - (p[1] - lo[1]) * s);
    let mut out = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{hgt:.0}"><rect width="{w}" height="{hgt:.0}" fill="white"/>"#
    );
    for [a, b] in outline {
        let (p, q) = (tx(*a), tx(*b));
        let _ = write!(
            out,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#444" stroke-width="1"/>"##,
            p.0, p.1, q.0, q.1
        );
    }
    for r in &v.records {
        let colour = match r.result.outcome {
            Outcome::Escaped { .. } => "#d62728",
            Outcome::Held => "#2ca02c",
            Outcome::Invalid { .. } => "#999999",
        };
        let size = if r.class == Class::ClearlyCaged {
            3.0
        } else {
            1.8
        };
        for f in [&r.a, &r.b] {
            let p = tx([f[0], f[1]]);
            let _ = write!(
                out,
                r#"<circle cx="{:.1}" cy="{:.1}" r="{size}" fill="{colour}" fill-opacity="0.5"/>"#,
                p.0, p.1
            );
        }
    }
    out.push_str("</svg>\n");
    out
}

/// A rendered frame strip of a recorded trial, in the world frame (the
/// plane z = 0, or the xy projection in 3-D): the object outline at up to
/// eight instants, fading from light to dark, and the fingers.
pub fn trace_svg(scene: &crate::record::Scene, t: &crate::record::TrialTrace) -> String {
    let picks: Vec<&crate::record::Frame> = if t.frames.len() <= 8 {
        t.frames.iter().collect()
    } else {
        (0..8)
            .map(|k| &t.frames[k * (t.frames.len() - 1) / 7])
            .collect()
    };
    let place = |f: &crate::record::Frame, p: [f64; 3]| -> [f64; 2] {
        let (tr, q) = f.object;
        let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
        let r = [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
        ];
        [
            r[0][0] * p[0] + r[0][1] * p[1] + r[0][2] * p[2] + tr[0],
            r[1][0] * p[0] + r[1][1] * p[1] + r[1][2] * p[2] + tr[1],
        ]
    };
    let mut pts: Vec<[f64; 2]> = Vec::new();
    for f in &picks {
        for l in &scene.object_lines {
            pts.extend(l.iter().map(|&p| place(f, p)));
        }
        pts.extend(f.fingers.iter().map(|p| [p[0], p[1]]));
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &pts {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9);
    let (w, m) = (720.0, 24.0);
    let s = (w - 2.0 * m) / span;
    let h = (hi[1] - lo[1]) * s + 2.0 * m + 20.0;
    let tx = |p: [f64; 2]| (m + (p[0] - lo[0]) * s, h - m - (p[1] - lo[1]) * s);
    let mut out = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h:.0}" font-family="sans-serif" font-size="13"><rect width="{w}" height="{h:.0}" fill="white"/>"#
    );
    let n = picks.len().max(1);
    for (k, f) in picks.iter().enumerate() {
        let shade = 200 - (150 * k / n.max(2).saturating_sub(1).max(1)).min(150);
        for l in &scene.object_lines {
            let d: Vec<String> = l
                .iter()
                .map(|&p| {
                    let q = tx(place(f, p));
                    format!("{:.1},{:.1}", q.0, q.1)
                })
                .collect();
            let _ = write!(
                out,
                r#"<polyline points="{}" fill="none" stroke="rgb({shade},{shade},{shade})" stroke-width="1.5"/>"#,
                d.join(" ")
            );
        }
    }
    for f in picks.iter().take(1).chain(picks.last()) {
        for p in &f.fingers {
            let q = tx([p[0], p[1]]);
            let _ = write!(
                out,
                r##"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="#1f3fdc"/>"##,
                q.0,
                q.1,
                (scene.finger_radius * s).max(3.0)
            );
        }
    }
    let outcome = match &t.outcome {
        Outcome::Escaped { time } => format!("escaped at {time:.2} s"),
        Outcome::Held => "held".to_string(),
        Outcome::Invalid { reason, .. } => format!("invalid: {reason}"),
    };
    let ratio = t
        .critical_distance
        .map_or(String::new(), |d| format!(" = {:.3} δ*", t.separation / d));
    let _ = write!(
        out,
        r##"<text x="{m}" y="16" fill="#333">trial {}, {} fingers {:.4} apart{ratio}: {outcome} (outline at 8 instants, light to dark)</text>"##,
        t.trial, t.mode, t.separation
    );
    out.push_str("</svg>\n");
    out
}
