//! Recordings read back: the `.mcap` with the mcap crate's reader (channels,
//! schemas, message counts, time order, poses), the `.rrd` with rerun's own
//! decoder (entity paths), and a recorded trial holding the poses the
//! physics gave.

mod common;

use std::collections::BTreeMap;

use cagecheck::decompose::plane;
use cagecheck::record::{self, Scene};
use cagecheck::sim::plan::{Selection, TrialOptions};
use cagecheck::sim::{plane as sim2, Mode, Outcome, PhysicsParams};
use cagecheck::validation::{record_traces, validate, Settings};
use serde_json::Value;

/// A short validation of the I-beam and its default recording.
fn recorded() -> (
    Scene,
    Vec<record::TrialTrace>,
    cagecheck::validation::Validation,
) {
    let rings = common::i_beam(4.0, 1.0, 0.5, 3.0);
    let r = 0.04;
    let s = common::solve(&rings, r);
    let p = PhysicsParams {
        duration: 1.0,
        ..Default::default()
    };
    let o = &s.object;
    let engine =
        sim2::RapierEngine::new(&plane::convex_pieces(o).unwrap(), o.bounds(), r, p).unwrap();
    let t = TrialOptions {
        per_placement: 2,
        uniform: 4,
        sweep: 6,
        sweep_sets: 1,
        explicit: vec![vec![-1.0, 0.0, 1.0, 0.0]],
        ..Default::default()
    };
    let settings = Settings {
        radius: r,
        solver: Default::default(),
        physics: p,
        trials: t,
        expect: Default::default(),
        shard: None,
    };
    let v = validate("i-beam", &s, &engine, &settings, &|_| {}).unwrap();
    let traces = record_traces(&s, &engine, &v, Selection::Default, &|_| {});
    (Scene::planar(&s, r), traces, v)
}

#[test]
fn the_default_selection_is_small_and_replays_exactly() {
    let (_, traces, v) = recorded();
    assert!(!traces.is_empty());
    // Up to two held and two escaped per cage set (here one set), plus violations (none).
    let held = traces.iter().filter(|t| t.outcome == Outcome::Held).count();
    let escaped = traces
        .iter()
        .filter(|t| matches!(t.outcome, Outcome::Escaped { .. }))
        .count();
    assert!(held <= 2 && escaped <= 2, "{held} held, {escaped} escaped");
    for t in &traces {
        let r = v.records.iter().find(|r| r.trial == t.trial).unwrap();
        // Run again from its seed, step for step: the same outcome.
        assert_eq!(t.outcome, r.result.outcome, "trial {}", t.trial);
        assert!(!t.frames.is_empty());
        for f in &t.frames {
            // The object's pose carries the world fingers onto the local ones.
            let (tr, q) = f.object;
            let angle = 2.0 * q[2].atan2(q[3]);
            let (s, c) = angle.sin_cos();
            for k in 0..2 {
                let d = [f.fingers[k][0] - tr[0], f.fingers[k][1] - tr[1]];
                let local = [c * d[0] + s * d[1], -s * d[0] + c * d[1]];
                assert!(
                    (local[0] - f.fingers_local[k][0]).abs() < 1e-9
                        && (local[1] - f.fingers_local[k][1]).abs() < 1e-9
                );
            }
            // Fixed fingers never move in the world.
            if t.mode == Mode::Fixed {
                for k in 0..2 {
                    let start = if k == 0 { &r.a } else { &r.b };
                    assert!(
                        (f.fingers[k][0] - start[0]).abs() < 1e-12
                            && (f.fingers[k][1] - start[1]).abs() < 1e-12
                    );
                }
            }
        }
        let times: Vec<f64> = t.frames.iter().map(|f| f.time).collect();
        assert!(times.windows(2).all(|w| w[0] < w[1]));
    }
}

#[test]
fn mcap_reads_back_with_foxglove_schemas_in_time_order() {
    let (scene, traces, _) = recorded();
    let bytes = record::mcap::mcap(&scene, &traces).unwrap();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut schemas: BTreeMap<String, (String, String)> = BTreeMap::new();
    let mut last = 0u64;
    let mut first_tf: Vec<Value> = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert!(m.log_time >= last, "messages out of time order");
        last = m.log_time;
        let topic = m.channel.topic.clone();
        *counts.entry(topic.clone()).or_default() += 1;
        let schema = m.channel.schema.as_ref().unwrap();
        schemas.insert(
            topic.clone(),
            (schema.name.clone(), schema.encoding.clone()),
        );
        assert_eq!(m.channel.message_encoding, "json");
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        if topic == "/tf" && first_tf.len() < traces[0].frames.len() {
            first_tf.push(v.clone());
        }
        if topic == "/outcomes" {
            // Seeds are decimal strings (a JavaScript viewer rounds a u64
            // number) and reproduce a recorded trial's seed exactly.
            let seed: u64 = v["seed"].as_str().unwrap().parse().unwrap();
            assert!(
                traces
                    .iter()
                    .any(|t| t.trial as u64 == v["trial"].as_u64().unwrap() && t.seed == seed),
                "{v}"
            );
        }
    }
    let frames: usize = traces.iter().map(|t| t.frames.len()).sum();
    assert_eq!(counts["/scene"], 1);
    assert_eq!(counts["/tf"], frames);
    assert_eq!(counts["/trials"], frames);
    assert_eq!(counts["/outcomes"], traces.len());
    assert_eq!(
        schemas["/scene"],
        ("foxglove.SceneUpdate".to_string(), "jsonschema".to_string())
    );
    assert_eq!(
        schemas["/tf"],
        (
            "foxglove.FrameTransform".to_string(),
            "jsonschema".to_string()
        )
    );
    assert_eq!(schemas["/outcomes"].0, "cagecheck.TrialOutcome");
    // The first trial's transforms are its recorded poses.
    for (v, f) in first_tf.iter().zip(&traces[0].frames) {
        assert_eq!(
            v["child_frame_id"],
            format!("trial_{}/object", traces[0].trial)
        );
        assert!((v["translation"]["x"].as_f64().unwrap() - f.object.0[0]).abs() < 1e-12);
        assert!((v["rotation"]["w"].as_f64().unwrap() - f.object.1[3]).abs() < 1e-12);
    }
}

#[test]
fn rrd_decodes_with_the_expected_entities() {
    let (scene, traces, _) = recorded();
    let bytes = record::rerun::rrd("i-beam", &scene, &traces).unwrap();
    let mut paths = std::collections::BTreeSet::new();
    let mut messages = 0;
    for msg in re_log_encoding::DecoderApp::decode_eager(std::io::Cursor::new(&bytes)).unwrap() {
        let msg = msg.unwrap();
        messages += 1;
        if let rerun::log::LogMsg::ArrowMsg(_, arrow) = &msg {
            let chunk = rerun::log::Chunk::from_arrow_msg(arrow).unwrap();
            paths.insert(chunk.entity_path().to_string());
        }
    }
    assert!(messages > 1);
    let t = traces[0].trial;
    for want in [
        "/object/outline".to_string(),
        "/cells/0".into(),
        "/portals".into(),
        "/cage_sets/0/grasp".into(),
        format!("/trials/{t}/world/object"),
        format!("/trials/{t}/world/fingers"),
        format!("/trials/{t}/object_frame/fingers"),
        format!("/trials/{t}/outcome"),
    ] {
        assert!(paths.contains(&want), "missing {want} in {paths:?}");
    }
}
