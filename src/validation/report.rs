//! Validation reports: Markdown for people, SVG plots (escape rate against
//! d/δ* per cage set; the object with the tested placements coloured by
//! outcome). JSON is the serialised [`Validation`] itself.

use std::fmt::Write;

use super::Validation;
use crate::compare::Class;
use crate::object::Object;
use crate::sim::{Mode, Outcome};

/// A length or critical distance as reports print it: four decimals, or
/// four significant digits below 0.001 (a micrometre-sized object's).
pub fn length(x: f64) -> String {
    let a = x.abs();
    let decimals = if a > 0.0 && a < 1e-3 {
        (3.0 - a.log10().floor()) as usize
    } else {
        4
    };
    format!("{x:.decimals$}")
}

fn opt(v: Option<f64>) -> String {
    v.map_or("–".into(), length)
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
    match v.shard {
        Some(sh) => {
            let _ = writeln!(
                out,
                "Shard {}/{} of the run {verdict} on its own trials; the run's verdict is \
                 that of the shards' merged report (`validate merge`).\n",
                sh.index, sh.count
            );
        }
        None => {
            let _ = writeln!(out, "The scenario {verdict}.\n");
        }
    }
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
    if let Some(x) = &v.simplified {
        let why = match x.over_memory_bytes {
            Some(b) => format!(
                ", because the exact solve would need about {:.1} GB (over `memory_limit_gb`)",
                b / 1e9
            ),
            None => String::new(),
        };
        let _ = writeln!(
            out,
            "- predictions from the inner approximation of at most {} triangles{why}: a clearly caged \
             prediction is still safe, a clearly free one may hold",
            x.budget
        );
    }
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
    let by_mode = |m: &std::collections::BTreeMap<crate::sim::Mode, usize>| {
        if m.is_empty() {
            "none".to_string()
        } else {
            m.iter()
                .map(|(m, n)| format!("{n} {m}"))
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    let _ = writeln!(out, "- confirmed: {} clearly free trials escaped; {} escape paths replayed clear (deepest penetration {:.3} radii); {} clearly free trials held ({}), of which {} unconfirmed, their escape not replayed clear either ({})", s.confirmed_by_escape, s.confirmed_by_replay, s.replay_max_penetration, s.held_free, by_mode(&s.held_free_by_mode), s.unconfirmed, by_mode(&s.unconfirmed_by_mode));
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
    let _ = writeln!(out, "\n## Cage sets\n\nThe smallest escaping separation per mode, in δ*: random pushes (`fixed`, `squeeze`) and the escape search (`guided`, squeezing; `guided_fixed`, along a fixed-separation path).\n\n| set | δ* | swept trials | smallest escaped d | ratio | fixed | squeeze | guided | guided_fixed | largest held d | ratio |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for c in &s.cage_sets {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.id,
            c.critical_distance.map_or("∞".into(), length),
            c.trials,
            opt(c.min_escaped_separation),
            ratio(c.min_escaped_ratio),
            ratio(c.min_escaped_ratio_by_mode.get(&Mode::Fixed).copied()),
            ratio(c.min_escaped_ratio_by_mode.get(&Mode::Squeeze).copied()),
            ratio(c.min_escaped_ratio_by_mode.get(&Mode::Guided).copied()),
            ratio(c.min_escaped_ratio_by_mode.get(&Mode::GuidedFixed).copied()),
            opt(c.max_held_separation),
            ratio(c.max_held_ratio)
        );
    }
    if s.stretching_sets.iter().any(|t| t.trials > 0) {
        let _ = writeln!(out, "\n## Stretching sets\n\nFixed fingers swept from each set's widest grasp inwards to 0.7 σ*: caged above σ* (a stretching cage), so escapes should stay below σ* and holds above it (a hold below σ* may be a squeezing cage).\n\n| set | σ* | swept trials | widest escaped, in σ* | narrowest held, in σ* |\n|---:|---:|---:|---:|---:|");
        for t in s.stretching_sets.iter().filter(|t| t.trials > 0) {
            let _ = writeln!(
                out,
                "| s{} | {} | {} | {} | {} |",
                t.id,
                t.critical_distance.map_or("−∞".into(), length),
                t.trials,
                ratio(t.max_escaped_ratio),
                ratio(t.min_held_ratio)
            );
        }
    }
    if !s.violations.is_empty() {
        let _ = writeln!(out, "\n## Violations\n\n| trial | mode | seed | a | b | d | δ* |\n|---:|---|---:|---|---|---:|---:|");
        for r in &s.violations {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {:?} | {:?} | {} | {} |",
                r.trial,
                r.mode,
                r.seed,
                r.a,
                r.b,
                length(r.separation),
                opt(r.critical_distance)
            );
        }
    }
    out
}

/// Colours of the finger modes in the plots.
const MODE_COLOURS: [(Mode, &str, &str); 4] = [
    (Mode::Fixed, "#1f77b4", "fixed fingers"),
    (Mode::Squeeze, "#ff7f0e", "squeeze fingers"),
    (Mode::Guided, "#9467bd", "guided (escape search)"),
    (Mode::GuidedFixed, "#17becf", "guided, fixed fingers"),
];

/// An SVG marker of shape `k` (circle, square, triangle, diamond, …)
/// centred at (x, y).
fn marker(k: usize, x: f64, y: f64, fill: &str) -> String {
    let r = 4.5;
    match k % 4 {
        0 => format!(r#"<circle cx="{x:.1}" cy="{y:.1}" r="{r}" fill="{fill}"/>"#),
        1 => format!(
            r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{fill}"/>"#,
            x - r * 0.9,
            y - r * 0.9,
            1.8 * r,
            1.8 * r
        ),
        2 => format!(
            r#"<polygon points="{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}" fill="{fill}"/>"#,
            x,
            y - 1.2 * r,
            x - 1.1 * r,
            y + 0.8 * r,
            x + 1.1 * r,
            y + 0.8 * r
        ),
        _ => format!(
            r#"<polygon points="{:.1},{:.1} {:.1},{:.1} {:.1},{:.1} {:.1},{:.1}" fill="{fill}"/>"#,
            x,
            y - 1.3 * r,
            x + 1.1 * r,
            y,
            x,
            y + 1.3 * r,
            x - 1.1 * r,
            y
        ),
    }
}

/// The Wilson score interval (95%, z = 1.96) of `k` successes in `n` trials.
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (z, n, p) = (1.96_f64, n as f64, k as f64 / n as f64);
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / denom;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// Tick positions: multiples of a round step (1, 2 or 5 × 10^k) within
/// [lo, hi], about `n` of them.
fn ticks(lo: f64, hi: f64, n: usize) -> (f64, Vec<f64>) {
    let raw = (hi - lo) / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (step, (first..=last).map(|k| k as f64 * step).collect())
}

/// The swept separations of a cage set, d/δ* ascending, one per column
/// (modes at one placement share their separations; values within 1e-9 of
/// the previous column join it), and each point's column.
fn sweep_columns(points: &[crate::compare::RatePoint]) -> (Vec<f64>, Vec<usize>) {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&x, &y| points[x].ratio.total_cmp(&points[y].ratio));
    let (mut ratios, mut column) = (Vec::<f64>::new(), vec![0; points.len()]);
    for i in order {
        let r = points[i].ratio;
        match ratios.last() {
            Some(&last) if r - last <= 1e-9 * last.abs().max(1.0) => {}
            _ => ratios.push(r),
        }
        column[i] = ratios.len() - 1;
    }
    (ratios, column)
}

/// Decimals (3 to 6) for the column labels of every panel: enough that
/// neighbouring columns differ, and that no column reads as 1 unless it is
/// δ* itself.
fn label_digits<'a>(panels: impl Iterator<Item = &'a [f64]> + Clone) -> usize {
    let at_one = |r: f64| (r - 1.0).abs() <= 1e-12;
    (3..=6)
        .find(|&n| {
            let label = |r: f64| format!("{r:.n$}");
            panels.clone().all(|ratios| {
                ratios.windows(2).all(|w| label(w[0]) != label(w[1]))
                    && ratios.iter().all(|&r| at_one(r) || label(r) != label(1.0))
            })
        })
        .unwrap_or(6)
}

/// Where d = δ* falls among `columns` columns of width `cw` from `left`,
/// each drawing its points within `half_group` of its centre: through a
/// column's centre when its separation is δ* itself; else in the gap
/// between the last column below 1 and the first above (placed in
/// proportion and kept clear of both when the gap is wide enough, on the
/// boundary between them when not), so every point left of the line is
/// below δ* and every point right of it above. Always within the columns'
/// span.
fn threshold_x(ratios: &[f64], left: f64, cw: f64, half_group: f64) -> f64 {
    let centre = |i: f64| left + cw * (i + 0.5);
    let right = left + cw * ratios.len() as f64;
    if let Some(i) = ratios.iter().position(|r| (r - 1.0).abs() <= 1e-12) {
        return centre(i as f64);
    }
    let above = ratios.partition_point(|&r| r < 1.0);
    let t = match (above.checked_sub(1), ratios.get(above)) {
        (Some(i), Some(&r)) => ((1.0 - ratios[i]) / (r - ratios[i])).clamp(0.15, 0.85),
        (None, _) => 0.85,
        (_, None) => 0.15,
    };
    let (lo, hi) = (
        centre(above as f64 - 1.0) + half_group,
        centre(above as f64) - half_group,
    );
    let x = if hi > lo {
        lo + (hi - lo) * t
    } else {
        centre(above as f64 - 0.5)
    };
    x.clamp(left, right)
}

/// Every `k`-th column gets a label of `chars` characters at `px` pixels a
/// character, so that labels of columns `cw` apart do not touch.
fn label_step(cw: f64, chars: usize, px: f64) -> usize {
    ((chars as f64 * px + 6.0) / cw).ceil().max(1.0) as usize
}

/// Escape rate of the swept placements against d/δ*: one panel per swept
/// cage set (the four strongest), one column per swept separation (evenly
/// spaced and labelled with its d/δ*, so points a fraction of a percent
/// apart stay apart), one colour and marker per finger mode with its 95%
/// Wilson interval, and under the axis a row of trial counts k/n per mode
/// (labels and counts of every k-th column only when columns are too
/// narrow for them).
/// A dashed line marks d = δ*, between the columns below and above it;
/// the columns within the band τ of it are shaded. The prediction is a
/// threshold (caged below δ*, free above), not a rate, so no predicted
/// rate is drawn. The legend sits beside the panels.
pub fn escape_rate_svg(v: &Validation) -> String {
    let sets: Vec<_> = v
        .summary
        .cage_sets
        .iter()
        .filter(|c| !c.escape_rate.is_empty() && c.critical_distance.is_some())
        .take(4)
        .collect();
    let modes: Vec<usize> = (0..MODE_COLOURS.len())
        .filter(|&mi| {
            sets.iter()
                .any(|c| c.escape_rate.iter().any(|p| p.mode == MODE_COLOURS[mi].0))
        })
        .collect();
    let row = 12.0;
    let (plot_h, below) = (210.0, 40.0 + row * modes.len() as f64);
    let panel_h = 40.0 + plot_h + below;
    let (w, head, foot) = (900.0, 48.0, 30.0);
    let h = head + panel_h * sets.len().max(1) as f64 + foot;
    let (left, right) = (64.0, w - 270.0);
    let mut out = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = write!(out, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = write!(
        out,
        r#"<text x="{}" y="22" font-size="15" font-weight="bold" text-anchor="middle">{}: escape rate of the swept placements</text>"#,
        (left + right) / 2.0,
        xml(&v.scenario)
    );
    let _ = write!(
        out,
        r##"<text x="{}" y="38" font-size="11" fill="#555" text-anchor="middle">fingers of radius {}, {} s per trial; δ* is the solver's critical distance for that radius</text>"##,
        (left + right) / 2.0,
        fmt_num(v.finger_radius),
        fmt_num(v.physics.duration)
    );
    let columns: Vec<(Vec<f64>, Vec<usize>)> =
        sets.iter().map(|c| sweep_columns(&c.escape_rate)).collect();
    let digits = label_digits(columns.iter().map(|(r, _)| r.as_slice()));
    for (si, c) in sets.iter().enumerate() {
        let top = head + panel_h * si as f64 + 40.0;
        let bottom = top + plot_h;
        let y = |e: f64| bottom - (bottom - top) * e;
        let d = c.critical_distance.unwrap_or(1.0);
        let (ratios, column) = &columns[si];
        let cw = (right - left) / ratios.len().max(1) as f64;
        let centre = |i: f64| left + cw * (i + 0.5);
        let step = (cw / (modes.len() as f64 + 1.5)).min(12.0);
        let offset = |k: usize| (k as f64 - (modes.len() as f64 - 1.0) / 2.0) * step;
        let half_group = offset(modes.len().saturating_sub(1)) + 5.0;
        let _ = write!(
            out,
            r#"<text x="{left}" y="{:.1}" font-weight="bold">cage set {} (δ* = {}), {} swept trials</text>"#,
            top - 24.0,
            c.id,
            opt(c.critical_distance),
            c.escape_rate.iter().map(|p| p.trials).sum::<usize>()
        );
        // The band τ around d = δ*: the columns within it, and a strip at
        // the line.
        let half = v.tau / d;
        let xd = threshold_x(ratios, left, cw, half_group);
        for (i, r) in ratios.iter().enumerate() {
            if (r - 1.0).abs() <= half {
                let _ = write!(
                    out,
                    r##"<rect x="{:.1}" y="{top}" width="{cw:.1}" height="{plot_h}" fill="#bbbbbb" fill-opacity="0.35"/>"##,
                    centre(i as f64) - cw / 2.0
                );
            }
        }
        let _ = write!(
            out,
            r##"<rect x="{:.1}" y="{top}" width="6" height="{plot_h}" fill="#bbbbbb" fill-opacity="0.45"/>"##,
            xd - 3.0
        );
        for k in 0..=4 {
            let e = k as f64 / 4.0;
            let _ = write!(
                out,
                r##"<line x1="{left}" y1="{0:.1}" x2="{right}" y2="{0:.1}" stroke="#e4e4e4"/><text x="{1}" y="{2:.1}" text-anchor="end">{3}</text>"##,
                y(e),
                left - 6.0,
                y(e) + 4.0,
                fmt_tick(e)
            );
        }
        // One tick per column, labelled with its d/δ* (every k-th when they
        // are narrow).
        let every = label_step(cw, digits + 2, 7.0);
        for (i, r) in ratios.iter().enumerate() {
            let _ = write!(
                out,
                r##"<line x1="{0:.1}" y1="{bottom}" x2="{0:.1}" y2="{1}" stroke="#333"/>"##,
                centre(i as f64),
                bottom + 5.0,
            );
            if i % every == 0 {
                let _ = write!(
                    out,
                    r#"<text x="{:.1}" y="{}" text-anchor="middle">{r:.digits$}</text>"#,
                    centre(i as f64),
                    bottom + 18.0,
                );
            }
        }
        let _ = write!(
            out,
            r##"<line x1="{left}" y1="{bottom}" x2="{right}" y2="{bottom}" stroke="#333"/><line x1="{left}" y1="{top}" x2="{left}" y2="{bottom}" stroke="#333"/><line x1="{0:.1}" y1="{1}" x2="{0:.1}" y2="{bottom}" stroke="#222" stroke-width="1.5" stroke-dasharray="6 4"/><text x="{0:.1}" y="{2}" font-size="11" fill="#222" text-anchor="middle">d = δ*</text>"##,
            xd,
            top - 6.0,
            top - 9.0
        );
        let _ = write!(
            out,
            r#"<text x="16" y="{0}" transform="rotate(-90 16 {0})" text-anchor="middle">escape rate</text>"#,
            (top + bottom) / 2.0
        );
        // Measured points: marker and Wilson interval in the plot, the
        // count k/n in the mode's row under the axis.
        let counts_top = bottom + 34.0;
        let widest_count = c
            .escape_rate
            .iter()
            .map(|p| format!("{}/{}", p.escaped, p.trials).len())
            .max()
            .unwrap_or(3);
        let count_every = label_step(cw, widest_count, 5.5);
        let _ = write!(
            out,
            r##"<text x="{:.1}" y="{:.1}" font-size="9" fill="#555" text-anchor="end">k/n</text>"##,
            left - 6.0,
            counts_top - 2.0
        );
        for (k, &mi) in modes.iter().enumerate() {
            let (mode, colour, _) = MODE_COLOURS[mi];
            let ry = counts_top + row * (k as f64 + 1.0);
            out += &marker(mi, left - 12.0, ry - 3.5, colour);
            for (p, &col) in c
                .escape_rate
                .iter()
                .zip(column)
                .filter(|(p, _)| p.mode == mode && p.trials > 0)
            {
                let cx = centre(col as f64);
                let px = cx + offset(k);
                let (l, u) = wilson(p.escaped, p.trials);
                let _ = write!(
                    out,
                    r#"<line x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{:.1}" stroke="{colour}" stroke-width="1.2"/><line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}"/><line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}"/>"#,
                    y(l),
                    y(u),
                    px - 3.0,
                    y(l),
                    px + 3.0,
                    y(l),
                    px - 3.0,
                    y(u),
                    px + 3.0,
                    y(u)
                );
                let rate = p.escaped as f64 / p.trials as f64;
                out += &marker(mi, px, y(rate), colour);
                if col % count_every == 0 {
                    let _ = write!(
                        out,
                        r#"<text x="{cx:.1}" y="{ry:.1}" font-size="9" fill="{colour}" text-anchor="middle">{}/{}</text>"#,
                        p.escaped, p.trials
                    );
                }
            }
        }
    }
    let _ = write!(
        out,
        r#"<text x="{}" y="{}" text-anchor="middle">finger separation d / critical distance δ* (one column per swept separation)</text>"#,
        (left + right) / 2.0,
        h - 12.0
    );
    if sets.is_empty() {
        let _ = write!(
            out,
            r##"<text x="{}" y="{}" text-anchor="middle" fill="#555">no swept placements with a finite δ*</text>"##,
            (left + right) / 2.0,
            head + panel_h / 2.0
        );
        out.push_str("</svg>\n");
        return out;
    }
    // The legend, beside the panels.
    let lx = right + 24.0;
    let mut ly = head + 24.0;
    let mut line = |out: &mut String, text: &str| {
        let _ = write!(out, r#"<text x="{}" y="{ly:.1}">{text}</text>"#, lx + 18.0);
        ly += 18.0;
        ly - 18.0
    };
    for &mi in &modes {
        let (_, colour, name) = MODE_COLOURS[mi];
        let at = line(&mut out, name);
        out += &marker(mi, lx + 6.0, at - 4.0, colour);
    }
    let at = line(&mut out, "95% Wilson interval");
    let _ = write!(
        out,
        r##"<line x1="{0}" y1="{1:.1}" x2="{0}" y2="{2:.1}" stroke="#444"/>"##,
        lx + 6.0,
        at - 12.0,
        at + 2.0
    );
    line(&mut out, "k/n under the axis: k escaped");
    line(&mut out, "of n valid trials, per mode");
    let widest = sets
        .iter()
        .filter_map(|c| c.critical_distance)
        .map(|d| v.tau / d)
        .fold(0.0, f64::max);
    let at = line(
        &mut out,
        &format!(
            "band τ = {}: ±{}% of δ*",
            fmt_num(v.tau),
            fmt_num(100.0 * widest)
        ),
    );
    let _ = write!(
        out,
        r##"<rect x="{lx}" y="{:.1}" width="12" height="12" fill="#bbbbbb" fill-opacity="0.6"/>"##,
        at - 10.0
    );
    line(&mut out, "(columns within it shaded)");
    let at = line(&mut out, "d = δ*: predicted caged below,");
    line(&mut out, "free above (no rate predicted)");
    let _ = write!(
        out,
        r##"<line x1="{0}" y1="{1:.1}" x2="{0}" y2="{2:.1}" stroke="#222" stroke-width="1.5" stroke-dasharray="3 2"/>"##,
        lx + 6.0,
        at - 12.0,
        at + 2.0
    );
    out.push_str("</svg>\n");
    out
}

/// A number in at most four significant figures, without trailing zeros.
fn fmt_num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn fmt_tick(t: f64) -> String {
    let s = format!("{t:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

fn xml(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// One orthographic view of the object: its edges projected onto two
/// coordinate axes.
#[derive(Clone, Debug)]
pub struct View {
    /// What the view is, for its caption ("x–y plane", "top view …").
    pub label: String,
    /// The two coordinates shown, horizontal then vertical.
    pub axes: [usize; 2],
    /// The object's edges in those coordinates.
    pub segments: Vec<[[f64; 2]; 2]>,
}

/// The object's views for the placement plot: the plane of a polygon; for
/// a polyhedron two orthographic projections of its triangle edges, the
/// top view (onto x–y, along z) and the front view (onto x–z, along y).
pub fn views(object: &Object) -> Vec<View> {
    match object {
        Object::Planar(o) => vec![View {
            label: "the plane of the object".into(),
            axes: [0, 1],
            segments: o
                .rings()
                .iter()
                .flat_map(|r| (0..r.len()).map(move |i| [r[i], r[(i + 1) % r.len()]]))
                .collect(),
        }],
        Object::Spatial(o, _) => {
            let v = o.vertices();
            let view = |label: &str, axes: [usize; 2]| View {
                label: label.into(),
                axes,
                segments: o
                    .triangles()
                    .iter()
                    .flat_map(|t| {
                        (0..3).map(move |i| {
                            let (p, q) = (v[t[i]], v[t[(i + 1) % 3]]);
                            [[p[axes[0]], p[axes[1]]], [q[axes[0]], q[axes[1]]]]
                        })
                    })
                    .collect(),
            };
            vec![
                view(
                    "top view: orthographic projection onto x–y (along z)",
                    [0, 1],
                ),
                view(
                    "front view: orthographic projection onto x–z (along y)",
                    [0, 2],
                ),
            ]
        }
    }
}

/// The object with every tested placement: for each view (one for a
/// polygon, two orthographic projections for a polyhedron) the object's
/// edges, each placement's two fingers joined by a thin line and coloured
/// by outcome (escaped red, held green, invalid grey; clearly caged
/// placements drawn larger), axes with coordinates, a scale bar, a title
/// and a legend below the views.
pub fn placements_svg(v: &Validation, views: &[View]) -> String {
    let panel = 520.0;
    let (m, title_h, axis_h, legend_h) = (56.0, 56.0, 40.0, 64.0);
    // Each view's extent, over the object and all fingers.
    let frames: Vec<([f64; 2], [f64; 2])> = views
        .iter()
        .map(|view| {
            let pts = view.segments.iter().flatten().copied().chain(
                v.records
                    .iter()
                    .flat_map(|r| [r.a.as_slice(), r.b.as_slice()])
                    .filter(|f| f.len() > view.axes[0].max(view.axes[1]))
                    .map(|f| [f[view.axes[0]], f[view.axes[1]]]),
            );
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for p in pts {
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            if !lo[0].is_finite() {
                (lo, hi) = ([-1.0; 2], [1.0; 2]);
            }
            (lo, hi)
        })
        .collect();
    let span = frames
        .iter()
        .map(|(lo, hi)| (hi[0] - lo[0]).max(hi[1] - lo[1]))
        .fold(1e-9, f64::max);
    let s = panel / span;
    let heights: Vec<f64> = frames.iter().map(|(lo, hi)| (hi[1] - lo[1]) * s).collect();
    let plot_h = heights.iter().fold(0.0, |a: f64, b| a.max(*b));
    let w = views.len() as f64 * (panel + m) + m;
    let h = title_h + plot_h + axis_h + legend_h + 24.0;
    let mut out = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif" font-size="12"><rect width="{w:.0}" height="{h:.0}" fill="white"/>"#
    );
    let _ = write!(
        out,
        r#"<text x="{:.1}" y="22" font-size="15" font-weight="bold" text-anchor="middle">{}: the {} tested placements ({} trials) by outcome</text>"#,
        w / 2.0,
        xml(&v.scenario),
        v.records
            .iter()
            .map(|r| r.placement)
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        v.records.len()
    );
    let names = ["x", "y", "z"];
    for (k, (view, (lo, hi))) in views.iter().zip(&frames).enumerate() {
        let ox = m + k as f64 * (panel + m);
        let oy = title_h + plot_h; // the view's bottom edge
        let tx = |p: [f64; 2]| (ox + (p[0] - lo[0]) * s, oy - (p[1] - lo[1]) * s);
        let _ = write!(
            out,
            r##"<text x="{:.1}" y="{:.1}" font-size="12" fill="#333" text-anchor="middle">{}</text>"##,
            ox + panel / 2.0,
            title_h - 12.0,
            xml(&view.label)
        );
        // Axes with coordinate ticks.
        let (x0, y0) = tx(*lo);
        let (x1, y1) = tx(*hi);
        let _ = write!(
            out,
            r##"<line x1="{x0:.1}" y1="{0:.1}" x2="{x1:.1}" y2="{0:.1}" stroke="#333"/><line x1="{1:.1}" y1="{y0:.1}" x2="{1:.1}" y2="{y1:.1}" stroke="#333"/>"##,
            y0 + 8.0,
            x0 - 8.0
        );
        for t in ticks(lo[0], hi[0], 6).1 {
            let (px, _) = tx([t, lo[1]]);
            let _ = write!(
                out,
                r##"<line x1="{px:.1}" y1="{0:.1}" x2="{px:.1}" y2="{1:.1}" stroke="#333"/><text x="{px:.1}" y="{2:.1}" text-anchor="middle" font-size="10">{3}</text>"##,
                y0 + 8.0,
                y0 + 12.0,
                y0 + 24.0,
                fmt_tick(t)
            );
        }
        for t in ticks(lo[1], hi[1], 6).1 {
            let (_, py) = tx([lo[0], t]);
            let _ = write!(
                out,
                r##"<line x1="{0:.1}" y1="{py:.1}" x2="{1:.1}" y2="{py:.1}" stroke="#333"/><text x="{2:.1}" y="{3:.1}" text-anchor="end" font-size="10">{4}</text>"##,
                x0 - 12.0,
                x0 - 8.0,
                x0 - 14.0,
                py + 3.0,
                fmt_tick(t)
            );
        }
        let _ = write!(
            out,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-style="italic">{}</text><text x="{:.1}" y="{:.1}" text-anchor="middle" font-style="italic">{}</text>"#,
            (x0 + x1) / 2.0,
            y0 + 38.0,
            names[view.axes[0]],
            x0 - 40.0,
            (y0 + y1) / 2.0,
            names[view.axes[1]]
        );
        for [a, b] in &view.segments {
            let (p, q) = (tx(*a), tx(*b));
            let _ = write!(
                out,
                r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#444" stroke-width="1"/>"##,
                p.0, p.1, q.0, q.1
            );
        }
        for r in &v.records {
            if r.a.len() <= view.axes[0].max(view.axes[1]) || r.b.len() != r.a.len() {
                continue;
            }
            let colour = outcome_colour(&r.result.outcome);
            let size = if r.class == Class::ClearlyCaged {
                3.2
            } else {
                2.2
            };
            let pa = tx([r.a[view.axes[0]], r.a[view.axes[1]]]);
            let pb = tx([r.b[view.axes[0]], r.b[view.axes[1]]]);
            let _ = write!(
                out,
                r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}" stroke-opacity="0.35" stroke-width="0.8"/>"#,
                pa.0, pa.1, pb.0, pb.1
            );
            for p in [pa, pb] {
                let _ = write!(
                    out,
                    r#"<circle cx="{:.1}" cy="{:.1}" r="{size}" fill="{colour}" fill-opacity="0.6"/>"#,
                    p.0, p.1
                );
            }
        }
    }
    // Scale bar and legend, below the views.
    let ly = title_h + plot_h + axis_h + 20.0;
    let (step, _) = ticks(0.0, span, 4);
    let bar = step * s;
    let _ = write!(
        out,
        r##"<line x1="{m}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="#000" stroke-width="3"/><text x="{m}" y="{:.1}" font-size="11">{} (object units)</text>"##,
        m + bar,
        ly + 16.0,
        fmt_tick(step)
    );
    let mut lx = m + bar.max(120.0) + 40.0;
    for (label, colour) in [
        ("escaped", outcome_colour(&Outcome::Escaped { time: 0.0 })),
        ("held", outcome_colour(&Outcome::Held)),
        (
            "invalid (physics failure)",
            outcome_colour(&Outcome::Invalid {
                time: 0.0,
                reason: String::new(),
            }),
        ),
    ] {
        let _ = write!(
            out,
            r#"<circle cx="{lx:.1}" cy="{:.1}" r="4" fill="{colour}"/><text x="{:.1}" y="{:.1}">{label}</text>"#,
            ly - 4.0,
            lx + 8.0,
            ly
        );
        lx += 24.0 + 7.0 * label.chars().count() as f64;
    }
    let _ = write!(
        out,
        r##"<text x="{m}" y="{:.1}" font-size="11" fill="#333">A thin line joins the two fingers of a trial; larger dots: clearly caged (d &lt; δ* − τ). Fingers of radius {}.</text>"##,
        ly + 34.0,
        fmt_num(v.finger_radius)
    );
    out.push_str("</svg>\n");
    out
}

fn outcome_colour(o: &Outcome) -> &'static str {
    match o {
        Outcome::Escaped { .. } => "#d62728",
        Outcome::Held => "#2ca02c",
        Outcome::Invalid { .. } => "#999999",
    }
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
    // Any positive span scales to the picture; a lone point gets a unit one.
    let span = match (hi[0] - lo[0]).max(hi[1] - lo[1]) {
        d if d > 0.0 => d,
        _ => 1.0,
    };
    let (w, m) = (720.0, 24.0);
    let s = (w - 2.0 * m) / span;
    // Two lines of caption above the drawing.
    let h = (hi[1] - lo[1]) * s + 2.0 * m + 36.0;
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
        r##"<text x="{m}" y="16" fill="#333">trial {}, {} fingers {} apart{ratio}: {outcome}</text><text x="{m}" y="32" fill="#777">the object's outline at 8 instants, light to dark</text>"##,
        t.trial,
        t.mode,
        length(t.separation)
    );
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_keep_four_significant_digits_below_a_thousandth() {
        assert_eq!(length(0.80341), "0.8034");
        assert_eq!(length(2.5), "2.5000");
        assert_eq!(length(0.0), "0.0000");
        assert_eq!(length(0.0012), "0.0012");
        assert_eq!(length(2.6363e-6), "0.000002636");
        assert_eq!(length(4e-8), "0.00000004000");
        assert_eq!(length(-3.25e-4), "-0.0003250");
    }

    #[test]
    fn wilson_matches_its_closed_form() {
        // No successes: [0, z²/(n + z²)]; all successes: the mirror image.
        let z2 = 1.96f64 * 1.96;
        let (l, u) = wilson(0, 4);
        assert_eq!(l, 0.0);
        assert!((u - z2 / (4.0 + z2)).abs() < 1e-12);
        let (l, u) = wilson(4, 4);
        assert!((l - 4.0 / (4.0 + z2)).abs() < 1e-12 && (u - 1.0).abs() < 1e-12);
        // Half: symmetric about 1/2, narrowing with n.
        let (l, u) = wilson(5, 10);
        assert!((l + u - 1.0).abs() < 1e-12);
        let (l2, u2) = wilson(50, 100);
        assert!(u2 - l2 < u - l);
    }

    #[test]
    fn the_threshold_line_parts_the_columns_below_and_above_one() {
        let (left, half) = (64.0, 23.0);
        // Points of column i lie within `half` of its centre; the line
        // lies between those below 1 and those above, inside the span.
        let check = |ratios: &[f64], cw: f64| {
            let x = threshold_x(ratios, left, cw, half);
            let right = left + cw * ratios.len() as f64;
            assert!((left..=right).contains(&x), "{x} outside [{left}, {right}]");
            for (i, &r) in ratios.iter().enumerate() {
                let c = left + cw * (i as f64 + 0.5);
                if (r - 1.0).abs() <= 1e-12 {
                    assert_eq!(x, c);
                } else if cw > 2.0 * half + 2.0 {
                    // Wide columns: clear of every point.
                    let (lo, hi) = (c - half, c + half);
                    assert!(
                        if r < 1.0 { x > hi } else { x < lo },
                        "{r}: {x} in [{lo}, {hi}]"
                    );
                } else {
                    // Narrow ones: at least on the right side of the centre.
                    assert!(if r < 1.0 { x > c } else { x < c }, "{r}: {x} vs {c}");
                }
            }
        };
        let sweep = [0.41, 0.7, 1.002, 1.019, 1.052, 1.1];
        for cw in [70.0, 40.0, 10.0] {
            check(&sweep, cw);
            check(&sweep[2..], cw); // all above 1
            check(&sweep[..2], cw); // all below 1
            check(&[0.5, 1.0, 1.5], cw); // one at δ* itself
        }
        check(&[1.002], 566.0);
        check(&[0.9], 566.0);
        // Thirty narrow columns all below 1 stay inside the plot.
        let many: Vec<f64> = (0..30).map(|i| 0.5 + 0.01 * i as f64).collect();
        check(&many, 566.0 / 30.0);
    }

    #[test]
    fn columns_merge_equal_separations_and_labels_tell_them_apart() {
        let point = |ratio: f64| crate::compare::RatePoint {
            mode: Mode::Fixed,
            ratio,
            escaped: 0,
            trials: 1,
        };
        let points: Vec<_> = [1.1, 0.7, 1.1 + 1e-12, 1.002051, 1.002083]
            .into_iter()
            .map(point)
            .collect();
        let (ratios, column) = sweep_columns(&points);
        assert_eq!(ratios, [0.7, 1.002051, 1.002083, 1.1]);
        assert_eq!(column, [3, 0, 3, 1, 2]);
        // 1.002051 and 1.002083 need five decimals to differ.
        assert_eq!(label_digits([ratios.as_slice()].into_iter()), 5);
        // A column just above δ* never reads as 1; δ* itself may.
        assert_eq!(label_digits([[0.9, 1.0001875].as_slice()].into_iter()), 4);
        assert_eq!(label_digits([[0.9, 1.0, 1.5].as_slice()].into_iter()), 3);
        // Labels thin out on narrow columns.
        assert_eq!(label_step(70.0, 5, 7.0), 1);
        assert_eq!(label_step(20.0, 5, 7.0), 3);
    }

    #[test]
    fn ticks_are_round_and_inside() {
        let (step, t) = ticks(0.37, 1.33, 8);
        assert_eq!(step, 0.2);
        assert_eq!(t.len(), 5);
        assert!((t[0] - 0.4).abs() < 1e-12 && (t[4] - 1.2).abs() < 1e-12);
        assert_eq!(fmt_tick(t[3]), "1");
    }
}
