//! JSON renderings. Infinite distances are written as the string `"inf"`.

use serde_json::{json, Value};

use crate::cage::{Answer, EscapePath, Placement};
use crate::free_space::FreeSpace;
use crate::graph::Graph;
use crate::solve::{PlanarSolution, Solution, SpatialSolution, Timings};

/// A distance as JSON: a number, or `"inf"`.
pub fn distance(d: f64) -> Value {
    if d.is_finite() {
        json!(d)
    } else {
        json!("inf")
    }
}

fn placement<const D: usize>(x: &Placement<D>) -> Value {
    json!({ "a": x.a.to_vec(), "b": x.b.to_vec(), "separation": distance(x.separation()) })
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

/// What both dimensions report: sizes, cage sets, timings.
fn common<const D: usize, O, F: FreeSpace<D>>(s: &Solution<D, O, F>) -> Value {
    let map = &s.map;
    let mut v = sizes(map.space(), map.graph());
    let bounds = map.space().bounds();
    let sets: Vec<Value> = map
        .cage_sets()
        .iter()
        .map(|c| {
            let mut o = json!({
                "id": c.id,
                "critical_distance": distance(c.critical_distance),
                "tightest": placement(&c.tightest),
                "nodes": c.nodes.iter().map(|&(i, j)| [i, j]).collect::<Vec<_>>(),
            });
            if let Some(b) = s.brackets.as_ref().map(|b| b[c.id]) {
                o["critical_distance_bracket"] =
                    json!([distance(b.lower), b.upper.map_or(Value::Null, distance)]);
            }
            o
        })
        .collect();
    merge(
        &mut v,
        json!({
            "dimension": D,
            "finger_radius": s.radius,
            "box": { "min": bounds.min.to_vec(), "max": bounds.max.to_vec() },
            "cage_sets": sets,
            "timings": timings(&s.timings),
        }),
    );
    v
}

fn merge(into: &mut Value, extra: Value) {
    if let (Value::Object(a), Value::Object(b)) = (into, extra) {
        a.extend(b);
    }
}

/// The whole planar solution: sizes, every cage set, timings.
pub fn planar_solution(s: &PlanarSolution) -> Value {
    let mut v = common(s);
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
    let mut v = common(s);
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
        }),
    );
    v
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
