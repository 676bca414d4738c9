//! JSON renderings. Infinite distances are written as the string `"inf"`.

use serde_json::{json, Map, Value};

use crate::cage::{Answer, CageSet, EscapePath, Placement};
use crate::free_space::FreeSpace;
use crate::graph::Graph;
use crate::object::repair::Repairs;
use crate::solve::{Bracket, PlanarSolution, Solution, SpatialSolution, Timings};

/// A distance as JSON: a number, or `"inf"`.
pub fn distance(d: f64) -> Value {
    if d.is_finite() {
        json!(d)
    } else {
        json!("inf")
    }
}

fn placement<const D: usize>(x: &Placement<D>) -> Value {
    let point = |p: [f64; D]| Value::Array(p.iter().map(|&c| c.into()).collect());
    let mut o = Map::new();
    o.insert("a".into(), point(x.a));
    o.insert("b".into(), point(x.b));
    o.insert("separation".into(), distance(x.separation()));
    Value::Object(o)
}

fn millis(d: std::time::Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Stage timings in milliseconds.
pub fn timings(t: &Timings) -> Value {
    json!({
        "grow_ms": millis(t.grow),
        "decompose_ms": millis(t.decompose),
        "preprocess_ms": millis(t.preprocess),
        "search_ms": millis(t.search),
        "report_ms": millis(t.report),
        "total_ms": millis(t.total()),
    })
}

/// Graph sizes.
fn sizes<const D: usize, F: FreeSpace<D>>(space: &F, graph: &Graph) -> Value {
    json!({
        "cells": space.cell_count(),
        "portals": space.portals().len(),
        "nodes": graph.node_count(),
        "edges": graph.edge_count(),
    })
}

/// One cage set as a value.
fn cage_set<const D: usize>(c: &CageSet<D>, brackets: Option<&[Bracket]>) -> Value {
    let mut o = Map::new();
    o.insert("id".into(), c.id.into());
    o.insert("critical_distance".into(), distance(c.critical_distance));
    o.insert("tightest".into(), placement(&c.tightest));
    o.insert(
        "nodes".into(),
        Value::Array(
            c.nodes
                .iter()
                .map(|&(i, j)| Value::Array(vec![i.into(), j.into()]))
                .collect(),
        ),
    );
    if let Some(b) = brackets.map(|b| b[c.id]) {
        o.insert(
            "critical_distance_bracket".into(),
            Value::Array(vec![
                distance(b.lower),
                b.upper.map_or(Value::Null, distance),
            ]),
        );
    }
    Value::Object(o)
}

/// What both dimensions report (sizes, timings), with `cage_sets` null.
fn frame<const D: usize, O, F: FreeSpace<D>>(s: &Solution<D, O, F>) -> Value {
    let map = &s.map;
    let mut v = sizes(map.space(), map.graph());
    let bounds = map.space().bounds();
    merge(
        &mut v,
        json!({
            "dimension": D,
            "finger_radius": s.radius,
            "box": { "min": bounds.min.to_vec(), "max": bounds.max.to_vec() },
            "cage_sets": Value::Null,
            "timings": timings(&s.timings),
        }),
    );
    v
}

/// Fills in the cage sets of a [`frame`]. They are built as values
/// directly (not through `json!`, which serialises every field into a
/// value first): with hundreds of thousands of sets, their node lists
/// dominate the output.
fn with_sets<const D: usize, O, F: FreeSpace<D>>(mut v: Value, s: &Solution<D, O, F>) -> Value {
    let brackets = s.brackets.as_deref();
    v["cage_sets"] = Value::Array(
        s.map
            .cage_sets()
            .iter()
            .map(|c| cage_set(c, brackets))
            .collect(),
    );
    v
}

/// Writes a JSON value compactly, as `Display` does.
fn write_value(out: &mut Vec<u8>, v: &Value) {
    serde_json::to_writer(&mut *out, v).expect("writing to memory");
}

/// Writes a number (or `"inf"`) as [`distance`] renders it.
fn write_distance(out: &mut Vec<u8>, d: f64) {
    if d.is_finite() {
        serde_json::to_writer(&mut *out, &d).expect("writing to memory");
    } else {
        out.extend_from_slice(b"\"inf\"");
    }
}

fn write_point(out: &mut Vec<u8>, p: &[f64]) {
    out.push(b'[');
    for (k, &c) in p.iter().enumerate() {
        if k > 0 {
            out.push(b',');
        }
        write_value(out, &Value::from(c));
    }
    out.push(b']');
}

/// The text of a [`frame`] with its cage sets written straight from the
/// solution: byte for byte what `with_sets(frame, s).to_string()` gives
/// (keys in the order the value's maps keep), without building the sets'
/// values.
fn text<const D: usize, O, F: FreeSpace<D>>(v: &Value, s: &Solution<D, O, F>) -> String {
    use std::io::Write;
    let sets = s.map.cage_sets();
    let brackets = s.brackets.as_deref();
    let nodes: usize = sets.iter().map(|c| c.nodes.len()).sum();
    let mut out = Vec::with_capacity(1024 + 200 * sets.len() + 12 * nodes);
    // The order of a set's keys, as its map keeps them.
    let keys: Vec<String> = sets
        .first()
        .map(|c| {
            let bare = CageSet {
                id: c.id,
                critical_distance: c.critical_distance,
                nodes: Vec::new(),
                tightest: c.tightest,
            };
            match cage_set(&bare, brackets) {
                Value::Object(o) => o.keys().cloned().collect(),
                _ => Vec::new(),
            }
        })
        .unwrap_or_default();
    let placement_keys: Vec<String> = sets
        .first()
        .map(|c| match placement(&c.tightest) {
            Value::Object(o) => o.keys().cloned().collect(),
            _ => Vec::new(),
        })
        .unwrap_or_default();
    let Value::Object(top) = v else {
        return v.to_string();
    };
    out.push(b'{');
    for (n, (key, value)) in top.iter().enumerate() {
        if n > 0 {
            out.push(b',');
        }
        write_value(&mut out, &Value::from(key.as_str()));
        out.push(b':');
        if key != "cage_sets" {
            write_value(&mut out, value);
            continue;
        }
        out.push(b'[');
        for (i, c) in sets.iter().enumerate() {
            if i > 0 {
                out.push(b',');
            }
            out.push(b'{');
            for (n, key) in keys.iter().enumerate() {
                if n > 0 {
                    out.push(b',');
                }
                write_value(&mut out, &Value::from(key.as_str()));
                out.push(b':');
                match key.as_str() {
                    "id" => write!(out, "{}", c.id).expect("writing to memory"),
                    "critical_distance" => write_distance(&mut out, c.critical_distance),
                    "critical_distance_bracket" => {
                        let b = brackets.expect("brackets")[c.id];
                        out.push(b'[');
                        write_distance(&mut out, b.lower);
                        out.push(b',');
                        match b.upper {
                            Some(u) => write_distance(&mut out, u),
                            None => out.extend_from_slice(b"null"),
                        }
                        out.push(b']');
                    }
                    "tightest" => {
                        let x = &c.tightest;
                        out.push(b'{');
                        for (n, key) in placement_keys.iter().enumerate() {
                            if n > 0 {
                                out.push(b',');
                            }
                            write_value(&mut out, &Value::from(key.as_str()));
                            out.push(b':');
                            match key.as_str() {
                                "a" => write_point(&mut out, &x.a),
                                "b" => write_point(&mut out, &x.b),
                                _ => write_distance(&mut out, x.separation()),
                            }
                        }
                        out.push(b'}');
                    }
                    _ => {
                        out.push(b'[');
                        for (k, &(i, j)) in c.nodes.iter().enumerate() {
                            if k > 0 {
                                out.push(b',');
                            }
                            write!(out, "[{i},{j}]").expect("writing to memory");
                        }
                        out.push(b']');
                    }
                }
            }
            out.push(b'}');
        }
        out.push(b']');
    }
    out.push(b'}');
    String::from_utf8(out).expect("JSON is UTF-8")
}

fn merge(into: &mut Value, extra: Value) {
    if let (Value::Object(a), Value::Object(b)) = (into, extra) {
        a.extend(b);
    }
}

/// The whole planar solution: sizes, every cage set, timings.
pub fn planar_solution(s: &PlanarSolution) -> Value {
    with_sets(planar_frame(s), s)
}

/// [`planar_solution`] as text, byte for byte its `to_string()`, written
/// straight from the solution: several times faster and without the
/// value's memory (about 100 bytes a node) when there are many cage sets.
pub fn planar_solution_text(s: &PlanarSolution) -> String {
    text(&planar_frame(s), s)
}

fn planar_frame(s: &PlanarSolution) -> Value {
    let mut v = frame(s);
    let stats = s.map.space().stats();
    merge(
        &mut v,
        json!({
            "object_vertices": s.object.vertex_count(),
            "grown_vertices": s.grown.vertex_count(),
            "triangles": stats.triangles,
            "components": stats.components,
        }),
    );
    v
}

/// The whole spatial solution: sizes (with m and the reflex edge count N),
/// every cage set, timings.
pub fn spatial_solution(s: &SpatialSolution) -> Value {
    with_sets(spatial_frame(s), s)
}

/// [`spatial_solution`] as text, byte for byte its `to_string()`, written
/// straight from the solution.
pub fn spatial_solution_text(s: &SpatialSolution) -> String {
    text(&spatial_frame(s), s)
}

fn spatial_frame(s: &SpatialSolution) -> Value {
    let mut v = frame(s);
    let stats = s.map.space().stats();
    merge(
        &mut v,
        json!({
            "object_vertices": s.object.vertices().len(),
            "object_triangles": s.object.triangles().len(),
            "facet_planes": stats.planes,
            "reflex_edges": stats.reflex_edges,
            "partition_leaves": stats.leaves,
            "components": stats.components,
            "repairs": repairs(s.object.repairs()),
        }),
    );
    v
}

/// What was repaired in the input mesh (input face indices).
fn repairs(r: &Repairs) -> Value {
    json!({
        "strict_error": r.strict_error,
        "welded_vertices": r.welded_vertices,
        "degenerate_faces": r.degenerate_faces,
        "repeated_faces": r.repeated_faces,
        "non_planar_faces": r.non_planar_faces,
        "non_simple_faces": r.non_simple_faces,
        "open_edges": r.open_edges,
        "largest_gap": r.largest_gap,
        "non_manifold_edges": r.non_manifold_edges,
        "reoriented_faces": r.reoriented_faces,
        "intersecting_faces": r.intersecting_faces,
        "unioned_components": r.unioned_components,
        "flipped_components": r.flipped_components,
        "winding_solid": r.winding_solid,
    })
}

/// One query answer.
pub fn answer(a: &Answer) -> Value {
    json!({
        "separation": distance(a.separation),
        "critical_distance": distance(a.critical_distance),
        "caged": a.caged,
        "cage_set": a.cage_set,
    })
}

/// An escape path.
pub fn escape_path<const D: usize>(p: &EscapePath<D>) -> Value {
    json!({
        "critical_distance": distance(p.max_separation),
        "max_separation": distance(p.max_separation),
        "waypoints": p.waypoints.iter().map(placement).collect::<Vec<_>>(),
    })
}
