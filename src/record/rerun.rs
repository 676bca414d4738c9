//! Recordings for the rerun viewer, with a blueprint so that they open
//! laid out.
//!
//! Entity paths:
//! - `object_frame/object`, `object_frame/cells` (every cell's boundary, one
//!   batch), `object_frame/portals`, `object_frame/cage_sets/<id>` (static:
//!   the solver's answer; each cage set's cells and tightest grasp coloured,
//!   labelled with δ*);
//! - `world/trials/<id>/object` (the object's pose, with its geometry under
//!   it), `world/trials/<id>/fingers`, `…/contacts` and `…/push` (the push
//!   on the object, an arrow from its origin: a third of the object's size
//!   for the strongest push the trial can draw);
//! - `object_frame/trials/<id>/fingers` (the fingers seen from the object,
//!   beside the solver's answer) and `…/escape_path` (the solver's path,
//!   when replayed);
//! - `outcomes/<id>` (a text log entry: info for a hold, warning for an
//!   escape or an invalid trial, error for a violation);
//! - `plots/<id>/separation`, `plots/<id>/critical_distance` (δ* of the
//!   placement, a line over the trial), `plots/<id>/band_low` and
//!   `…/band_high` (δ* ∓ τ, the classification band's edges),
//!   `plots/<id>/contacts` (count) and `plots/<id>/penetration` (the
//!   deepest contact's depth, 0 without contact).
//!
//! Trials follow one another on the `recording_time` timeline (each starts
//! half a second after the previous one ended; `trial` counts them), and
//! each trial's entities are cleared when it ends, so no two trials are on
//! screen at once. Fingers are coloured by the trial's outcome: red
//! escaped, green held, grey invalid. The blueprint: the world and the
//! object frame side by side, the plots and the outcome log below. A planar
//! scene is drawn with 2-D archetypes (`LineStrips2D`, `Points2D`) in
//! `Spatial2DView`s; rerun's 2-D views put y down, so `world` and
//! `object_frame` each carry a static `Transform3D` that scales y by −1 and
//! the 2-D views look from the root at one of them: the scene shows y up,
//! as in the SVGs. A polyhedral scene is drawn with 3-D archetypes in
//! `Spatial3DView`s, z up (`ViewCoordinates` at the root).

use ::rerun as rr;

use ::rerun::blueprint as bp;

use super::{RecordError, Scene, TrialTrace, P3};
use crate::compare::Class;
use crate::sim::Outcome;

const PALETTE: [[u8; 3]; 6] = [
    [214, 39, 40],
    [31, 119, 180],
    [44, 160, 44],
    [148, 103, 189],
    [255, 127, 14],
    [23, 190, 207],
];

fn f32s(p: P3) -> [f32; 3] {
    [p[0] as f32, p[1] as f32, p[2] as f32]
}

fn f32s2(p: P3) -> [f32; 2] {
    [p[0] as f32, p[1] as f32]
}

/// Coloured (and optionally labelled) line strips in the scene's
/// dimension: `LineStrips2D` for a planar scene (its points lie in z = 0),
/// `LineStrips3D` for a polyhedral one.
fn coloured_strips(
    dimension: usize,
    lines: &[Vec<P3>],
    colour: rr::Color,
    label: Option<String>,
) -> Box<dyn rr::AsComponents> {
    if dimension == 2 {
        let s = rr::LineStrips2D::new(
            lines
                .iter()
                .map(|l| l.iter().map(|&p| f32s2(p)).collect::<Vec<_>>()),
        )
        .with_colors([colour]);
        Box::new(match label {
            Some(l) => s.with_labels([l]),
            None => s,
        })
    } else {
        let s = rr::LineStrips3D::new(
            lines
                .iter()
                .map(|l| l.iter().map(|&p| f32s(p)).collect::<Vec<_>>()),
        )
        .with_colors([colour]);
        Box::new(match label {
            Some(l) => s.with_labels([l]),
            None => s,
        })
    }
}

/// Points of one radius and colour in the scene's dimension.
fn points(
    dimension: usize,
    at: &[P3],
    radius: f32,
    colour: rr::Color,
) -> Box<dyn rr::AsComponents> {
    if dimension == 2 {
        Box::new(
            rr::Points2D::new(at.iter().map(|&p| f32s2(p)))
                .with_radii([radius])
                .with_colors([colour]),
        )
    } else {
        Box::new(
            rr::Points3D::new(at.iter().map(|&p| f32s(p)))
                .with_radii([radius])
                .with_colors([colour]),
        )
    }
}

fn err(e: impl std::fmt::Display) -> RecordError {
    RecordError::Rerun(e.to_string())
}

/// The object's outline (and surface) at `path`: static for the solver's
/// answer, at the current time for a trial (so that clearing the trial
/// removes it).
fn object(
    rec: &rr::RecordingStream,
    path: &str,
    scene: &Scene,
    is_static: bool,
) -> Result<(), RecordError> {
    let put = |p: String, a: &dyn rr::AsComponents| {
        if is_static {
            rec.log_static(p, a)
        } else {
            rec.log(p, a)
        }
    };
    put(
        format!("{path}/outline"),
        &*coloured_strips(
            scene.dimension,
            &scene.object_lines,
            rr::Color::from_rgb(60, 60, 60),
            None,
        ),
    )
    .map_err(err)?;
    if let Some((v, t)) = &scene.object_mesh {
        let mesh = rr::Mesh3D::new(v.iter().map(|&p| f32s(p)))
            .with_triangle_indices(t.iter().map(|t| rr::components::TriangleIndices::from(*t)))
            .with_albedo_factor(rr::datatypes::Rgba32::from_unmultiplied_rgba(
                150, 150, 150, 200,
            ));
        put(format!("{path}/surface"), &mesh).map_err(err)?;
    }
    Ok(())
}

/// A trial's outcome as a sentence, and its log level: error for a
/// violation (a clearly caged placement escaped), warning for any other
/// escape or an invalid trial, info for a hold.
pub fn outcome_text(t: &TrialTrace) -> (String, &'static str) {
    let predicted = match t.critical_distance {
        Some(d) => format!(
            "d = {:.4} = {:.3} δ* (δ* = {d:.4})",
            t.separation,
            t.separation / d
        ),
        None => format!("d = {:.4}, δ* = ∞", t.separation),
    };
    let head = format!("trial {} ({}, seed {})", t.trial, t.mode, t.seed);
    match &t.outcome {
        Outcome::Escaped { time } if t.class == Class::ClearlyCaged => (
            format!(
                "{head}: VIOLATION, escaped at {time:.2} s though predicted caged; {predicted}"
            ),
            rr::components::TextLogLevel::ERROR,
        ),
        Outcome::Escaped { time } => (
            format!("{head}: escaped at {time:.2} s; {predicted}"),
            rr::components::TextLogLevel::WARN,
        ),
        Outcome::Held => (
            format!("{head}: held to the end; {predicted}"),
            rr::components::TextLogLevel::INFO,
        ),
        Outcome::Invalid { time, reason } => (
            format!("{head}: invalid at {time:.2} s ({reason}); {predicted}"),
            rr::components::TextLogLevel::WARN,
        ),
    }
}

/// An arrow from `origin` along `vector` in the scene's dimension.
fn arrow(dimension: usize, origin: P3, vector: P3, colour: rr::Color) -> Box<dyn rr::AsComponents> {
    if dimension == 2 {
        Box::new(
            rr::Arrows2D::from_vectors([f32s2(vector)])
                .with_origins([f32s2(origin)])
                .with_colors([colour]),
        )
    } else {
        Box::new(
            rr::Arrows3D::from_vectors([f32s(vector)])
                .with_origins([f32s(origin)])
                .with_colors([colour]),
        )
    }
}

/// Logs a whole recording into `rec` (a file, memory or a live viewer),
/// with its scene's blueprint ([`blueprint_for`]), made active and default.
pub fn log(
    rec: &rr::RecordingStream,
    scene: &Scene,
    traces: &[TrialTrace],
) -> Result<(), RecordError> {
    let d = scene.dimension;
    blueprint_for(scene)
        .send(
            rec,
            bp::BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        )
        .map_err(err)?;
    if d == 2 {
        for root in ["world", "object_frame"] {
            rec.log_static(root, &rr::Transform3D::from_scale([1.0, -1.0, 1.0]))
                .map_err(err)?;
        }
    } else {
        rec.log_static("/", &rr::ViewCoordinates::RIGHT_HAND_Z_UP())
            .map_err(err)?;
    }
    object(rec, "object_frame/object", scene, true)?;
    let cells: Vec<Vec<P3>> = scene.cells.iter().flatten().cloned().collect();
    rec.log_static(
        "object_frame/cells",
        &*coloured_strips(d, &cells, rr::Color::from_rgb(180, 180, 180), None),
    )
    .map_err(err)?;
    rec.log_static(
        "object_frame/portals",
        &*coloured_strips(d, &scene.portals, rr::Color::from_rgb(106, 159, 212), None),
    )
    .map_err(err)?;
    for s in &scene.cage_sets {
        let [r, g, b] = PALETTE[s.id % PALETTE.len()];
        let colour = rr::Color::from_rgb(r, g, b);
        let label = if s.critical_distance.is_finite() {
            format!("set {} δ*={:.4}", s.id, s.critical_distance)
        } else {
            format!("set {} δ*=inf", s.id)
        };
        rec.log_static(
            format!("object_frame/cage_sets/{}/grasp", s.id),
            &*coloured_strips(d, &[vec![s.tightest.0, s.tightest.1]], colour, Some(label)),
        )
        .map_err(err)?;
        let strips: Vec<Vec<P3>> = s
            .cells
            .iter()
            .flat_map(|&c| scene.cells[c].iter().cloned())
            .collect();
        rec.log_static(
            format!("object_frame/cage_sets/{}/cells", s.id),
            &*coloured_strips(d, &strips, colour, None),
        )
        .map_err(err)?;
    }
    let radius = scene.finger_radius as f32;
    let arrow_length = scene.size() / 3.0;
    let mut start = 0.0;
    for (k, t) in traces.iter().enumerate() {
        let (world, local) = (
            format!("world/trials/{}", t.trial),
            format!("object_frame/trials/{}", t.trial),
        );
        let plots = format!("plots/{}", t.trial);
        let finger_colour = match t.outcome {
            Outcome::Escaped { .. } => rr::Color::from_rgb(214, 39, 40),
            Outcome::Held => rr::Color::from_rgb(44, 160, 44),
            Outcome::Invalid { .. } => rr::Color::from_rgb(150, 150, 150),
        };
        rec.set_duration_secs("recording_time", start);
        rec.set_time_sequence("trial", k as i64);
        for (series, name, [r, g, b]) in [
            ("separation", "separation", [31, 119, 180]),
            ("critical_distance", "δ*", [20, 20, 20]),
            ("band_low", "δ* − τ", [150, 150, 150]),
            ("band_high", "δ* + τ", [150, 150, 150]),
            ("contacts", "contacts", [255, 127, 14]),
            ("penetration", "penetration", [214, 39, 40]),
        ] {
            rec.log(
                format!("{plots}/{series}"),
                &rr::SeriesLines::new()
                    .with_names([name])
                    .with_colors([rr::Color::from_rgb(r, g, b)]),
            )
            .map_err(err)?;
        }
        object(rec, &format!("{world}/object"), scene, false)?;
        if let Some(path) = &t.escape_path {
            let strips = vec![
                path.iter().map(|w| w.0).collect::<Vec<_>>(),
                path.iter().map(|w| w.1).collect::<Vec<_>>(),
            ];
            rec.log(
                format!("{local}/escape_path"),
                &*coloured_strips(d, &strips, rr::Color::from_rgb(230, 120, 20), None),
            )
            .map_err(err)?;
        }
        for f in &t.frames {
            rec.set_duration_secs("recording_time", start + f.time);
            let (tr, q) = f.object;
            let pose = rr::Transform3D::from_translation_rotation(
                f32s(tr),
                rr::Quaternion::from_xyzw([q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32]),
            );
            rec.log(format!("{world}/object"), &pose).map_err(err)?;
            rec.log(
                format!("{world}/fingers"),
                &*points(d, &f.fingers, radius, finger_colour),
            )
            .map_err(err)?;
            rec.log(
                format!("{local}/fingers"),
                &*points(d, &f.fingers_local, radius, finger_colour),
            )
            .map_err(err)?;
            let contacts: Vec<P3> = f.contacts.iter().map(|c| c.0).collect();
            rec.log(
                format!("{world}/contacts"),
                &*points(d, &contacts, 0.3 * radius, rr::Color::from_rgb(255, 150, 0)),
            )
            .map_err(err)?;
            rec.log(
                format!("{world}/push"),
                &*arrow(
                    d,
                    tr,
                    f.push.map(|c| c * arrow_length),
                    rr::Color::from_rgb(148, 103, 189),
                ),
            )
            .map_err(err)?;
            let [a, b] = f.fingers;
            let separation =
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            rec.log(
                format!("{plots}/separation"),
                &rr::Scalars::single(separation),
            )
            .map_err(err)?;
            rec.log(
                format!("{plots}/contacts"),
                &rr::Scalars::single(f.contacts.len() as f64),
            )
            .map_err(err)?;
            rec.log(
                format!("{plots}/penetration"),
                &rr::Scalars::single(f.penetration()),
            )
            .map_err(err)?;
            if let Some(d) = t.critical_distance {
                rec.log(
                    format!("{plots}/critical_distance"),
                    &rr::Scalars::single(d),
                )
                .map_err(err)?;
                if scene.band > 0.0 {
                    for (name, value) in
                        [("band_low", d - scene.band), ("band_high", d + scene.band)]
                    {
                        rec.log(format!("{plots}/{name}"), &rr::Scalars::single(value))
                            .map_err(err)?;
                    }
                }
            }
        }
        let end = start + t.frames.last().map_or(0.0, |f| f.time);
        rec.set_duration_secs("recording_time", end);
        let (text, level) = outcome_text(t);
        rec.log(
            format!("outcomes/{}", t.trial),
            &rr::TextLog::new(text).with_level(level),
        )
        .map_err(err)?;
        // The trial leaves the stage before the next one enters.
        rec.set_duration_secs("recording_time", end + 0.25);
        for path in [&world, &local, &plots] {
            rec.log(path.as_str(), &rr::Clear::recursive())
                .map_err(err)?;
        }
        start = end + 0.5;
    }
    Ok(())
}

/// The names of the blueprint's views, in order: world, object frame,
/// plots, outcome log.
pub const VIEW_NAMES: [&str; 4] = [
    "World: the trials",
    "Object frame: the solver's answer and the fingers",
    "Separation, δ* ± τ, contacts and penetration over recording_time",
    "Outcomes",
];

/// The layout the recording of `scene` opens with: the world and the object
/// frame side by side (`Spatial2DView`s for a planar scene,
/// `Spatial3DView`s for a polyhedral one), the plots and the outcome log
/// below; the time panel on `recording_time`, playing the trials in a loop.
pub fn blueprint_for(scene: &Scene) -> bp::Blueprint {
    layout(scene.dimension)
}

fn layout(dimension: usize) -> bp::Blueprint {
    let spatial = |name: &str, origin: &str| -> bp::ContainerLike {
        if dimension == 2 {
            // From the root, so that the y flip at `origin` applies.
            bp::Spatial2DView::new(name)
                .with_origin("/")
                .with_contents([format!("+ {origin}/**")])
                .into()
        } else {
            bp::Spatial3DView::new(name).with_origin(origin).into()
        }
    };
    bp::Blueprint::new(bp::Vertical::new([
        bp::Horizontal::new([
            spatial(VIEW_NAMES[0], "/world"),
            spatial(VIEW_NAMES[1], "/object_frame"),
        ])
        .into(),
        bp::Horizontal::new([
            bp::TimeSeriesView::new(VIEW_NAMES[2])
                .with_origin("/plots")
                .into(),
            bp::TextLogView::new(VIEW_NAMES[3])
                .with_origin("/outcomes")
                .into(),
        ])
        .into(),
    ]))
    .with_auto_views(false)
    .with_time_panel(
        bp::TimePanel::new()
            .with_timeline("recording_time")
            .with_play_state(bp::components::PlayState::Playing)
            .with_loop_mode(bp::components::LoopMode::All),
    )
}

/// Sends `properties` (the scenario file, the crate version, the command
/// line, the seed, …) as the recording property `provenance`, one text
/// field per key.
pub fn send_provenance(
    rec: &rr::RecordingStream,
    properties: &std::collections::BTreeMap<String, String>,
) -> Result<(), RecordError> {
    if properties.is_empty() {
        return Ok(());
    }
    let mut values = rr::AnyValues::default();
    for (key, value) in properties {
        let field = rr::ComponentIdentifier::try_new(key)
            .map_err(|e| RecordError::Rerun(format!("property {key:?}: {e}")))?;
        values = values.with_component::<rr::components::Text>(field, [value.as_str()]);
    }
    rec.send_property("provenance", &values).map_err(err)
}

/// The recording as `.rrd` bytes, without provenance.
pub fn rrd(name: &str, scene: &Scene, traces: &[TrialTrace]) -> Result<Vec<u8>, RecordError> {
    rrd_with(name, scene, traces, &Default::default())
}

/// The recording as `.rrd` bytes, with its blueprint and its provenance
/// as recording properties.
pub fn rrd_with(
    name: &str,
    scene: &Scene,
    traces: &[TrialTrace],
    properties: &std::collections::BTreeMap<String, String>,
) -> Result<Vec<u8>, RecordError> {
    let (rec, storage) = rr::RecordingStreamBuilder::new("cagecheck")
        .recording_name(name)
        .memory()
        .map_err(err)?;
    send_provenance(&rec, properties)?;
    log(&rec, scene, traces)?;
    rec.flush_blocking().map_err(err)?;
    rr::sink::MemorySinkStorage::concat_memory_sinks_as_bytes(&[&storage]).map_err(err)
}
