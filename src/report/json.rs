//! JSON renderings. Infinite distances are written as the string `"inf"`.

use serde_json::{json, Map, Value};

use super::Listing;
use crate::cage::{Answer, CageSet, EscapePath, Finger, PathError, Placement};
use crate::fixed::FixedPath;
use crate::free_space::FreeSpace;
use crate::graph::Graph;
use crate::object::repair::Repairs;
use crate::object::simplify::{Approximation, Simplification};
use crate::solve::{Bracket, MemoryEstimate, PlanarSolution, Solution, SpatialSolution, Timings};
use crate::stretch::{StretchAnswer, StretchPath, StretchPathError, StretchingSet};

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
        "simplify_ms": millis(t.simplify),
        "grow_ms": millis(t.grow),
        "decompose_ms": millis(t.decompose),
        "preprocess_ms": millis(t.preprocess),
        "search_ms": millis(t.search),
        "report_ms": millis(t.report),
        "stretch_ms": millis(t.stretch),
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

/// One cage set as a value: with its `depth`, `below_min_depth` (whether
/// the listing hides it: `shallow`) and, for round fingers, the
/// `depth_bracket` (the tightest grasp's depth with δ* at either end of its
/// bracket).
fn cage_set<const D: usize>(c: &CageSet<D>, brackets: Option<&[Bracket]>, shallow: bool) -> Value {
    let mut o = Map::new();
    o.insert("id".into(), c.id.into());
    o.insert("critical_distance".into(), distance(c.critical_distance));
    o.insert("depth".into(), distance(c.depth()));
    o.insert("below_min_depth".into(), shallow.into());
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
        let (lower, upper) = depth_bracket(c, b);
        o.insert(
            "depth_bracket".into(),
            Value::Array(vec![distance(lower), upper.map_or(Value::Null, distance)]),
        );
    }
    Value::Object(o)
}

/// The depth of a set's tightest grasp with δ* at the lower and the upper
/// end of its bracket (the lower end is the set's depth).
fn depth_bracket<const D: usize>(c: &CageSet<D>, b: Bracket) -> (f64, Option<f64>) {
    let s = c.tightest.separation();
    (c.depth(), b.upper.map(|u| u - s))
}

/// What both dimensions report (sizes, timings, the listing's `order` and
/// `min_depth`, the stretching sets in that order), with `cage_sets` null.
fn frame<const D: usize, O, F: FreeSpace<D>>(
    s: &Solution<D, O, F>,
    listing: &Listing,
    size: f64,
) -> Value {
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
    merge(&mut v, stretching(s, listing, size));
    listed(v, listing, size)
}

/// A frame with the listing's `order` and `min_depth` (null, or relative
/// and absolute for an object of `size`).
fn listed(mut v: Value, listing: &Listing, size: f64) -> Value {
    let min_depth = listing.min_depth.map_or(
        Value::Null,
        |f| json!({ "relative": f, "absolute": listing.threshold(size) }),
    );
    merge(
        &mut v,
        json!({ "order": listing.order.name(), "min_depth": min_depth }),
    );
    v
}

/// A stretching critical distance as JSON: a number, or `"-inf"` when a
/// finger is shut in a bounded free component.
pub fn stretch_distance(d: f64) -> Value {
    if d.is_finite() {
        json!(d)
    } else if d < 0.0 {
        json!("-inf")
    } else {
        json!("inf")
    }
}

/// One stretching set as a value: with its `depth` and `below_min_depth`
/// (whether the listing hides it: `shallow`).
fn stretching_set<const D: usize>(t: &StretchingSet<D>, shallow: bool) -> Value {
    json!({
        "id": t.id,
        "critical_distance": stretch_distance(t.critical_distance),
        "depth": distance(t.depth()),
        "below_min_depth": shallow,
        "widest": placement(&t.widest),
        "nodes": t.nodes.iter().map(|&(i, j)| [i, j]).collect::<Vec<_>>(),
    })
}

/// The stretching sets, every one in the listing's order, and the
/// stretching search's sizes.
fn stretching<const D: usize, O, F: FreeSpace<D>>(
    s: &Solution<D, O, F>,
    listing: &Listing,
    size: f64,
) -> Value {
    let stats = s.stretch.stats();
    json!({
        "refined_nodes": stats.refined_nodes,
        "leaving_nodes": stats.leaving_nodes,
        "stretch_edges": stats.edges,
        "stretching_sets": listing
            .all(s.stretch.stretching_sets())
            .into_iter()
            .map(|t| stretching_set(t, listing.is_shallow(t, size)))
            .collect::<Vec<_>>(),
    })
}

/// Fills in the cage sets of a [`frame`]. They are built as values
/// directly (not through `json!`, which serialises every field into a
/// value first): with hundreds of thousands of sets, their node lists
/// dominate the output.
fn with_sets<const D: usize, O, F: FreeSpace<D>>(
    mut v: Value,
    s: &Solution<D, O, F>,
    listing: &Listing,
    size: f64,
) -> Value {
    let brackets = s.brackets.as_deref();
    v["cage_sets"] = Value::Array(
        listing
            .all(s.map.cage_sets())
            .into_iter()
            .map(|c| cage_set(c, brackets, listing.is_shallow(c, size)))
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
/// solution: byte for byte what `with_sets(frame, s, listing, size)
/// .to_string()` gives (keys in the order the value's maps keep), without
/// building the sets' values.
fn text<const D: usize, O, F: FreeSpace<D>>(
    v: &Value,
    s: &Solution<D, O, F>,
    listing: &Listing,
    size: f64,
) -> String {
    use std::io::Write;
    let sets = listing.all(s.map.cage_sets());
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
            match cage_set(&bare, brackets, false) {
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
                    "depth" => write_distance(&mut out, c.depth()),
                    "below_min_depth" => {
                        let shallow = listing.is_shallow(*c, size);
                        out.extend_from_slice(if shallow { b"true" } else { b"false" });
                    }
                    "depth_bracket" => {
                        let (lower, upper) = depth_bracket(c, brackets.expect("brackets")[c.id]);
                        out.push(b'[');
                        write_distance(&mut out, lower);
                        out.push(b',');
                        match upper {
                            Some(u) => write_distance(&mut out, u),
                            None => out.extend_from_slice(b"null"),
                        }
                        out.push(b']');
                    }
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
                    "nodes" => {
                        out.push(b'[');
                        for (k, &(i, j)) in c.nodes.iter().enumerate() {
                            if k > 0 {
                                out.push(b',');
                            }
                            write!(out, "[{i},{j}]").expect("writing to memory");
                        }
                        out.push(b']');
                    }
                    other => unreachable!("a cage set has no key {other}"),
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

/// The whole planar solution: sizes, every cage set (strongest first),
/// timings.
pub fn planar_solution(s: &PlanarSolution) -> Value {
    planar_listed(s, &Listing::default())
}

/// [`planar_solution`] as text, byte for byte its `to_string()`, written
/// straight from the solution: several times faster and without the
/// value's memory (about 100 bytes a node) when there are many cage sets.
pub fn planar_solution_text(s: &PlanarSolution) -> String {
    planar_listed_text(s, &Listing::default())
}

/// The whole planar solution with every cage set in the listing's order,
/// each marked `below_min_depth` when the listing hides it.
pub fn planar_listed(s: &PlanarSolution, listing: &Listing) -> Value {
    let size = s.object.bounds().longest_side();
    with_sets(planar_frame(s, listing, size), s, listing, size)
}

/// [`planar_listed`] as text, byte for byte its `to_string()`.
pub fn planar_listed_text(s: &PlanarSolution, listing: &Listing) -> String {
    let size = s.object.bounds().longest_side();
    text(&planar_frame(s, listing, size), s, listing, size)
}

fn planar_frame(s: &PlanarSolution, listing: &Listing, size: f64) -> Value {
    let mut v = frame(s, listing, size);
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
/// every cage set (strongest first), timings.
pub fn spatial_solution(s: &SpatialSolution) -> Value {
    spatial_listed(s, &Listing::default())
}

/// [`spatial_solution`] as text, byte for byte its `to_string()`, written
/// straight from the solution.
pub fn spatial_solution_text(s: &SpatialSolution) -> String {
    spatial_listed_text(s, &Listing::default())
}

/// The whole spatial solution with every cage set in the listing's order,
/// each marked `below_min_depth` when the listing hides it.
pub fn spatial_listed(s: &SpatialSolution, listing: &Listing) -> Value {
    let size = s.object.bounds().longest_side();
    with_sets(spatial_frame(s, listing, size), s, listing, size)
}

/// [`spatial_listed`] as text, byte for byte its `to_string()`.
pub fn spatial_listed_text(s: &SpatialSolution, listing: &Listing) -> String {
    let size = s.object.bounds().longest_side();
    text(&spatial_frame(s, listing, size), s, listing, size)
}

fn spatial_frame(s: &SpatialSolution, listing: &Listing, size: f64) -> Value {
    let mut v = frame(s, listing, size);
    let stats = s.map.space().stats();
    merge(
        &mut v,
        json!({
            "object_vertices": s.object.vertices().len(),
            "object_triangles": s.object.triangles().len(),
            "facet_planes": stats.planes,
            "reflex_edges": s.object.reflex_edge_count(),
            "partition_leaves": stats.leaves,
            "components": stats.components,
            "repairs": repairs(s.object.repairs()),
            "simplification": s.simplification.as_ref().map_or(Value::Null, |x| simplification(x, s.object.volume())),
            "over_memory": s.over_memory.as_ref().map_or(Value::Null, over_memory),
        }),
    );
    v
}

/// The estimate that made a solve fall back to simplification: cells,
/// portals, estimated bytes and the limit in bytes.
pub fn over_memory(e: &MemoryEstimate) -> Value {
    json!({
        "cells": e.cells,
        "portals": e.portals,
        "estimated_bytes": e.bytes,
        "limit_bytes": e.limit,
    })
}

/// The budget and both approximations (level, cell side, boxes,
/// triangles, volume), beside the object's volume.
pub fn simplification(s: &Simplification, object_volume: f64) -> Value {
    let side = |a: &Approximation| {
        json!({
            "level": a.level,
            "cell_side": a.cell_side,
            "boxes": a.boxes,
            "triangles": a.triangles(),
            "volume": a.object.volume(),
        })
    };
    json!({
        "budget": s.budget,
        "object_volume": object_volume,
        "inner": side(&s.inner),
        "outer": side(&s.outer),
    })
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
        "cap_triangles": r.cap_triangles,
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

/// One query answer with the stretching answer beside it: its σ*, whether
/// it is stretch-caged (and in which set), and whether the fixed formation
/// is caged (squeezing or stretching cage).
pub fn answer_with_stretch(a: &Answer, t: &StretchAnswer) -> Value {
    let mut v = answer(a);
    merge(
        &mut v,
        json!({
            "stretch_critical_distance": stretch_distance(t.critical_distance),
            "stretch_caged": t.caged,
            "stretching_set": t.stretching_set,
            "fixed_caged": a.caged || t.caged,
        }),
    );
    v
}

/// A stretching escape path.
pub fn stretch_path<const D: usize>(p: &StretchPath<D>) -> Value {
    json!({
        "stretch_critical_distance": stretch_distance(p.min_separation),
        "min_separation": stretch_distance(p.min_separation),
        "waypoints": p.waypoints.iter().map(placement).collect::<Vec<_>>(),
    })
}

/// A fixed-separation escape path.
pub fn fixed_path<const D: usize>(p: &FixedPath<D>) -> Value {
    json!({
        "fixed_caged": false,
        "separation": p.separation,
        "samples": p.samples,
        "waypoints": p.waypoints.iter().map(placement).collect::<Vec<_>>(),
    })
}

/// A placement caged at its fixed separation (a squeezing or a stretching
/// cage): no escape path, which cage it is, and the placement's critical
/// distances as a query gives them.
pub fn fixed_caged(squeeze: &Answer, stretch: &StretchAnswer) -> Value {
    json!({
        "fixed_caged": true,
        "squeeze_caged": squeeze.caged,
        "stretch_caged": stretch.caged,
        "separation": squeeze.separation,
        "critical_distance": distance(squeeze.critical_distance),
        "stretch_critical_distance": stretch_distance(stretch.critical_distance),
        "escape_path": null,
    })
}

/// A placement with no stretching escape, its `fingers` shut in bounded
/// free regions ([`StretchPathError::ShutIn`]): σ* of −∞, `waypoints` null,
/// the fingers shut in and the reason in words.
pub fn stretch_shut_in(fingers: &[Finger]) -> Value {
    let reason = StretchPathError::ShutIn {
        fingers: fingers.to_vec(),
    };
    json!({
        "stretch_critical_distance": stretch_distance(f64::NEG_INFINITY),
        "waypoints": Value::Null,
        "shut_in": fingers.iter().map(|f| f.to_string()).collect::<Vec<_>>(),
        "reason": reason.to_string(),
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

/// A placement with no escape path, its `fingers` shut in bounded free
/// regions ([`PathError::ShutIn`]): an infinite critical distance,
/// `escape_path` null, the fingers shut in and the reason in words.
pub fn shut_in(fingers: &[Finger]) -> Value {
    let reason = PathError::ShutIn {
        fingers: fingers.to_vec(),
    };
    json!({
        "critical_distance": distance(f64::INFINITY),
        "escape_path": Value::Null,
        "shut_in": fingers.iter().map(|f| f.to_string()).collect::<Vec<_>>(),
        "reason": reason.to_string(),
    })
}
