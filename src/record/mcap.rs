//! MCAP recordings with Foxglove's well-known schemas (JSON encoding), so
//! that Foxglove's 3-D panel shows them with no set-up.
//!
//! Channels:
//! - `/scene` (`foxglove.SceneUpdate`): the object, the cells and portals
//!   and each cage set's tightest grasp (labelled with δ*), in frame
//!   `object`, once at the start;
//! - `/tf` (`foxglove.FrameTransform`): `world` → `object` (the object at
//!   rest, where the solver's answer is drawn) and `world` → `trial/object`
//!   (the simulated object) once at the start, then `world` →
//!   `trial/object` per frame of each trial: one transform tree rooted at
//!   `world`;
//! - `/trials` (`foxglove.SceneUpdate`): the simulated object's geometry,
//!   once for the whole file (entity `trial/object`, frame-locked to
//!   `trial/object`, so it moves with whichever trial is playing), then per
//!   frame the trial's entity `trial_<id>` in `world`: the fingers
//!   (coloured by the trial's outcome: red escaped, green held, grey
//!   invalid), the contacts and the push on the object (an arrow from its
//!   origin, a third of the object's size for the strongest push the trial
//!   can draw); at the trial's end a deletion of that entity;
//! - `/outcomes` (`cagecheck.TrialOutcome`): one message per trial, its seed
//!   as a decimal string.
//!
//! Trials follow one another on the log clock, each starting half a second
//! after the previous one ended, so every channel is in time order and no
//! two trials are on screen at once. [`Provenance`] adds MCAP metadata
//! (`provenance`) and attachments (the scenario file, the report).

use std::collections::BTreeMap;
use std::io::Cursor;

use serde_json::{json, Value};

use super::{Frame, RecordError, Scene, TrialTrace, P3};

/// Foxglove's published schemas, vendored unchanged (`schemas/foxglove`).
const SCENE_UPDATE: &str = include_str!("schemas/foxglove/SceneUpdate.json");
const FRAME_TRANSFORM: &str = include_str!("schemas/foxglove/FrameTransform.json");
/// The moving frame of the simulated object, shared by the trials (they
/// never overlap in time).
const TRIAL_OBJECT: &str = "trial/object";
const OUTCOME: &str = include_str!("schemas/TrialOutcome.json");

fn time(t: f64) -> Value {
    let ns = (t * 1e9).round().max(0.0) as u64;
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

fn point(p: P3) -> Value {
    json!({ "x": p[0], "y": p[1], "z": p[2] })
}

fn identity() -> Value {
    json!({ "position": point([0.0; 3]), "orientation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 } })
}

fn colour(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({ "r": r, "g": g, "b": b, "a": a })
}

fn line(points: &[P3], kind: u8, thickness: f64, c: Value) -> Value {
    json!({ "type": kind, "pose": identity(), "thickness": thickness, "scale_invariant": true, "points": points.iter().map(|&p| point(p)).collect::<Vec<_>>(), "color": c, "colors": [], "indices": [] })
}

fn entity(
    t: f64,
    frame: &str,
    id: &str,
    lines: Vec<Value>,
    triangles: Vec<Value>,
    spheres: Vec<Value>,
    texts: Vec<Value>,
) -> Value {
    json!({
        "timestamp": time(t), "frame_id": frame, "id": id, "lifetime": time(0.0), "frame_locked": true, "metadata": [],
        "arrows": [], "cubes": [], "spheres": spheres, "cylinders": [], "lines": lines, "triangles": triangles, "texts": texts, "models": [],
    })
}

/// An arrow from `origin` along `v` (Foxglove's arrows point along their
/// pose's +x axis); `None` for a zero vector.
fn arrow(origin: P3, v: P3, thickness: f64, c: Value) -> Option<Value> {
    let length = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if length == 0.0 || !length.is_finite() {
        return None;
    }
    let u = v.map(|x| x / length);
    // The rotation taking +x to u: the half-way quaternion (1 + x·u, x × u),
    // or a half turn about z when u is -x.
    let (w, x, y, z) = if 1.0 + u[0] > 1e-9 {
        (1.0 + u[0], 0.0, -u[2], u[1])
    } else {
        (0.0, 0.0, 0.0, 1.0)
    };
    let n = (w * w + x * x + y * y + z * z).sqrt();
    Some(json!({
        "pose": { "position": point(origin), "orientation": { "x": x / n, "y": y / n, "z": z / n, "w": w / n } },
        "shaft_length": 0.75 * length, "shaft_diameter": thickness,
        "head_length": 0.25 * length, "head_diameter": 2.5 * thickness,
        "color": c,
    }))
}

const PALETTE: [(f64, f64, f64); 6] = [
    (0.84, 0.15, 0.16),
    (0.12, 0.47, 0.71),
    (0.17, 0.63, 0.17),
    (0.58, 0.40, 0.74),
    (1.0, 0.50, 0.05),
    (0.09, 0.75, 0.81),
];

fn object_geometry(scene: &Scene) -> (Vec<Value>, Vec<Value>) {
    let grey = || colour(0.35, 0.35, 0.35, 1.0);
    let lines = scene
        .object_lines
        .iter()
        .map(|l| line(l, 0, 2.0, grey()))
        .collect();
    let triangles = match &scene.object_mesh {
        Some((v, t)) => vec![json!({
            "pose": identity(),
            "points": t.iter().flat_map(|tri| tri.iter().map(|&i| point(v[i as usize]))).collect::<Vec<_>>(),
            "color": colour(0.6, 0.6, 0.6, 0.8), "colors": [], "indices": [],
        })],
        None => Vec::new(),
    };
    (lines, triangles)
}

fn scene_update(scene: &Scene) -> Value {
    let (lines, triangles) = object_geometry(scene);
    let mut entities = vec![entity(
        0.0,
        "object",
        "object",
        lines,
        triangles,
        vec![],
        vec![],
    )];
    let cells: Vec<Value> = scene
        .cells
        .iter()
        .flatten()
        .map(|l| line(l, 0, 1.0, colour(0.7, 0.7, 0.7, 0.6)))
        .collect();
    entities.push(entity(
        0.0,
        "object",
        "cells",
        cells,
        vec![],
        vec![],
        vec![],
    ));
    let portals: Vec<Value> = scene
        .portals
        .iter()
        .map(|l| line(l, 0, 1.0, colour(0.42, 0.62, 0.83, 0.8)))
        .collect();
    entities.push(entity(
        0.0,
        "object",
        "portals",
        portals,
        vec![],
        vec![],
        vec![],
    ));
    for s in &scene.cage_sets {
        let (r, g, b) = PALETTE[s.id % PALETTE.len()];
        let label = if s.critical_distance.is_finite() {
            format!("set {} δ*={:.4}", s.id, s.critical_distance)
        } else {
            format!("set {} δ*=inf", s.id)
        };
        let grasp = line(&[s.tightest.0, s.tightest.1], 0, 3.0, colour(r, g, b, 1.0));
        let text = json!({ "pose": { "position": point(s.tightest.0), "orientation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 } }, "billboard": true, "font_size": 14.0, "scale_invariant": true, "color": colour(r, g, b, 1.0), "text": label });
        entities.push(entity(
            0.0,
            "object",
            &format!("cage_set_{}", s.id),
            vec![grasp],
            vec![],
            vec![],
            vec![text],
        ));
    }
    json!({ "deletions": [], "entities": entities })
}

fn sphere(p: P3, radius: f64, c: Value) -> Value {
    json!({ "pose": { "position": point(p), "orientation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 } }, "size": point([2.0 * radius; 3]), "color": c })
}

/// The fingers' colour for a trial's outcome.
fn outcome_colour(o: &crate::sim::Outcome) -> Value {
    match o {
        crate::sim::Outcome::Escaped { .. } => colour(0.84, 0.15, 0.16, 1.0),
        crate::sim::Outcome::Held => colour(0.17, 0.63, 0.17, 1.0),
        crate::sim::Outcome::Invalid { .. } => colour(0.6, 0.6, 0.6, 1.0),
    }
}

/// The simulated object, once for the file, frame-locked to its moving
/// frame.
fn trial_object(scene: &Scene) -> Value {
    let (lines, triangles) = object_geometry(scene);
    json!({ "deletions": [], "entities": [
        entity(0.0, TRIAL_OBJECT, TRIAL_OBJECT, lines, triangles, vec![], vec![]),
    ]})
}

/// A trial's entity: its fingers, contacts and push.
pub fn trial_entity_id(t: &TrialTrace) -> String {
    format!("trial_{}", t.trial)
}

/// The deletion of a trial's entity at its end.
fn trial_deletion(t: &TrialTrace, at: f64) -> Value {
    json!({ "deletions": [
        { "timestamp": time(at), "type": 0, "id": trial_entity_id(t) },
    ], "entities": [] })
}

fn transform(at: f64, child: &str, (tr, q): (P3, [f64; 4])) -> Value {
    json!({ "timestamp": time(at), "parent_frame_id": "world", "child_frame_id": child, "translation": point(tr), "rotation": { "x": q[0], "y": q[1], "z": q[2], "w": q[3] } })
}

fn frame_messages(scene: &Scene, t: &TrialTrace, f: &Frame, at: f64) -> (Value, Value) {
    let tf = transform(at, TRIAL_OBJECT, f.object);
    let fingers: Vec<Value> = f
        .fingers
        .iter()
        .map(|&p| sphere(p, scene.finger_radius, outcome_colour(&t.outcome)))
        .collect();
    let contacts: Vec<Value> = f
        .contacts
        .iter()
        .map(|&(p, _)| sphere(p, 0.3 * scene.finger_radius, colour(1.0, 0.6, 0.0, 1.0)))
        .collect();
    let mut e = entity(
        at,
        "world",
        &trial_entity_id(t),
        vec![],
        vec![],
        fingers.into_iter().chain(contacts).collect(),
        vec![],
    );
    let push = arrow(
        f.object.0,
        f.push.map(|c| c * scene.size() / 3.0),
        0.15 * scene.finger_radius.max(0.01 * scene.size()),
        colour(0.58, 0.40, 0.74, 1.0),
    );
    e["arrows"] = Value::Array(push.into_iter().collect());
    let update = json!({ "deletions": [], "entities": [e] });
    (tf, update)
}

/// Where a recording came from: key–value pairs written as the MCAP
/// metadata record `provenance` (the scenario file, the crate version, the
/// command line, the seed), and files attached to it (name, media type,
/// bytes).
#[derive(Clone, Debug, Default)]
pub struct Provenance {
    pub entries: BTreeMap<String, String>,
    pub attachments: Vec<(String, String, Vec<u8>)>,
}

/// The recording as MCAP bytes, without provenance.
pub fn mcap(scene: &Scene, traces: &[TrialTrace]) -> Result<Vec<u8>, RecordError> {
    mcap_with(scene, traces, &Provenance::default())
}

/// The recording as MCAP bytes, with its provenance as metadata and
/// attachments.
pub fn mcap_with(
    scene: &Scene,
    traces: &[TrialTrace],
    provenance: &Provenance,
) -> Result<Vec<u8>, RecordError> {
    let err = |e: mcap::McapError| RecordError::Mcap(e.to_string());
    let mut w = mcap::Writer::new(Cursor::new(Vec::new())).map_err(err)?;
    let su = w
        .add_schema(
            "foxglove.SceneUpdate",
            "jsonschema",
            SCENE_UPDATE.as_bytes(),
        )
        .map_err(err)?;
    let ft = w
        .add_schema(
            "foxglove.FrameTransform",
            "jsonschema",
            FRAME_TRANSFORM.as_bytes(),
        )
        .map_err(err)?;
    let oc = w
        .add_schema("cagecheck.TrialOutcome", "jsonschema", OUTCOME.as_bytes())
        .map_err(err)?;
    let none = BTreeMap::new();
    let scene_ch = w.add_channel(su, "/scene", "json", &none).map_err(err)?;
    let tf_ch = w.add_channel(ft, "/tf", "json", &none).map_err(err)?;
    let trials_ch = w.add_channel(su, "/trials", "json", &none).map_err(err)?;
    let outcome_ch = w.add_channel(oc, "/outcomes", "json", &none).map_err(err)?;
    let mut seq = 0u32;
    let mut put = |w: &mut mcap::Writer<Cursor<Vec<u8>>>,
                   channel: u16,
                   at: f64,
                   v: &Value|
     -> Result<(), RecordError> {
        seq += 1;
        let ns = (at * 1e9).round().max(0.0) as u64;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: seq,
            log_time: ns,
            publish_time: ns,
        };
        w.write_to_known_channel(&header, v.to_string().as_bytes())
            .map_err(err)
    };
    let rest = ([0.0; 3], [0.0, 0.0, 0.0, 1.0]);
    put(&mut w, tf_ch, 0.0, &transform(0.0, "object", rest))?;
    put(&mut w, tf_ch, 0.0, &transform(0.0, TRIAL_OBJECT, rest))?;
    put(&mut w, scene_ch, 0.0, &scene_update(scene))?;
    put(&mut w, trials_ch, 0.0, &trial_object(scene))?;
    let mut start = 0.5;
    for t in traces {
        for f in &t.frames {
            let at = start + f.time;
            let (tf, update) = frame_messages(scene, t, f, at);
            put(&mut w, tf_ch, at, &tf)?;
            put(&mut w, trials_ch, at, &update)?;
        }
        let end = start + t.frames.last().map_or(0.0, |f| f.time);
        let outcome = serde_json::to_value(&t.outcome).unwrap_or(Value::Null);
        let msg = json!({
            "timestamp": time(end), "trial": t.trial, "mode": t.mode.to_string(), "seed": t.seed.to_string(),
            "outcome": outcome, "separation": t.separation,
            "critical_distance": t.critical_distance.map_or(json!("inf"), |d| json!(d)),
            "cage_set": t.cage_set, "start": time(start),
        });
        put(&mut w, outcome_ch, end, &msg)?;
        put(&mut w, trials_ch, end, &trial_deletion(t, end))?;
        start = end + 0.5;
    }
    if !provenance.entries.is_empty() {
        w.write_metadata(&mcap::records::Metadata {
            name: "provenance".into(),
            metadata: provenance.entries.clone(),
        })
        .map_err(err)?;
    }
    for (name, media_type, data) in &provenance.attachments {
        w.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: name.clone(),
            media_type: media_type.clone(),
            data: std::borrow::Cow::Borrowed(data),
        })
        .map_err(err)?;
    }
    w.finish().map_err(err)?;
    Ok(w.into_inner().into_inner())
}
