//! Trial throughput: the harness against a bare rapier stepping loop on the
//! same scene, in one run. Scene: the I-beam of scenarios/i-beam.toml (three
//! boxes) and two balls of radius 0.04 either side of the web, 3 s at
//! 240 Hz with random pushes; the harness runs the same placement through
//! `run_trial` (pushes, guidance, escape and penetration checks). Prints a
//! Markdown table.

use std::time::Instant;

use cagecheck::cage::Placement;
use cagecheck::decompose::plane;
use cagecheck::object::plane::PolygonalObject;
use cagecheck::sim::{run_trial, Mode, PhysicsParams, TrialSpec};
use rayon::prelude::*;

const TRIALS: usize = 400;

fn bare_2d(seed: u64) -> f64 {
    use rapier2d_f64::math::{Pose, Vector};
    use rapier2d_f64::prelude::*;
    let params = IntegrationParameters {
        dt: 1.0 / 240.0,
        num_solver_iterations: 6,
        length_unit: 4.0,
        contact_recycling: false,
        ..Default::default()
    };
    let (mut bodies, mut colliders) = (RigidBodySet::new(), ColliderSet::new());
    let object = bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false));
    for (pose, shape) in [
        (Pose::translation(0.0, 1.25), SharedShape::cuboid(2.0, 0.25)),
        (
            Pose::translation(0.0, -1.25),
            SharedShape::cuboid(2.0, 0.25),
        ),
        (Pose::IDENTITY, SharedShape::cuboid(0.5, 1.0)),
    ] {
        colliders.insert_with_parent(
            ColliderBuilder::new(shape).position(pose).density(1.0),
            object,
            &mut bodies,
        );
    }
    for x in [-0.6, 0.6] {
        let f = bodies
            .insert(RigidBodyBuilder::kinematic_position_based().translation(Vector::new(x, 0.0)));
        colliders.insert_with_parent(ColliderBuilder::ball(0.04), f, &mut bodies);
    }
    let (mut islands, mut broad, mut narrow) = (
        IslandManager::new(),
        BroadPhaseBvh::new(),
        NarrowPhase::new(),
    );
    let (mut ij, mut mj, mut soft, mut ccd) = (
        ImpulseJointSet::new(),
        MultibodyJointSet::new(),
        SoftBodySet::new(),
        CCDSolver::new(),
    );
    let pipeline = &mut PhysicsPipeline::new();
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut rnd = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for k in 0..720 {
        if k % 60 == 0 {
            let b = &mut bodies[object];
            b.reset_forces(false);
            b.reset_torques(false);
            b.add_force(Vector::new(rnd() * 72.0, rnd() * 72.0), true);
            b.add_torque(rnd() * 50.0, true);
        }
        pipeline.step(
            Vector::ZERO,
            &params,
            &mut islands,
            &mut broad,
            &mut narrow,
            &mut bodies,
            &mut colliders,
            &mut ij,
            &mut mj,
            &mut soft,
            &mut ccd,
            &(),
            &(),
        );
    }
    bodies[object].translation().x
}

fn bare_3d(seed: u64) -> f64 {
    use rapier3d_f64::math::{Pose, Vector};
    use rapier3d_f64::prelude::*;
    let params = IntegrationParameters {
        dt: 1.0 / 240.0,
        num_solver_iterations: 6,
        length_unit: 4.0,
        contact_recycling: false,
        ..Default::default()
    };
    let (mut bodies, mut colliders) = (RigidBodySet::new(), ColliderSet::new());
    let object = bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false));
    for (pose, shape) in [
        (
            Pose::translation(0.0, 1.25, 0.0),
            SharedShape::cuboid(2.0, 0.25, 1.0),
        ),
        (
            Pose::translation(0.0, -1.25, 0.0),
            SharedShape::cuboid(2.0, 0.25, 1.0),
        ),
        (Pose::IDENTITY, SharedShape::cuboid(0.5, 1.0, 1.0)),
    ] {
        colliders.insert_with_parent(
            ColliderBuilder::new(shape).position(pose).density(1.0),
            object,
            &mut bodies,
        );
    }
    for x in [-0.6, 0.6] {
        let f = bodies.insert(
            RigidBodyBuilder::kinematic_position_based().translation(Vector::new(x, 0.0, 0.0)),
        );
        colliders.insert_with_parent(ColliderBuilder::ball(0.04), f, &mut bodies);
    }
    let (mut islands, mut broad, mut narrow) = (
        IslandManager::new(),
        BroadPhaseBvh::new(),
        NarrowPhase::new(),
    );
    let (mut ij, mut mj, mut soft, mut ccd) = (
        ImpulseJointSet::new(),
        MultibodyJointSet::new(),
        SoftBodySet::new(),
        CCDSolver::new(),
    );
    let pipeline = &mut PhysicsPipeline::new();
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut rnd = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for k in 0..720 {
        if k % 60 == 0 {
            let b = &mut bodies[object];
            b.reset_forces(false);
            b.reset_torques(false);
            b.add_force(Vector::new(rnd() * 72.0, rnd() * 72.0, rnd() * 72.0), true);
            b.add_torque(Vector::new(rnd(), rnd(), rnd()) * 50.0, true);
        }
        pipeline.step(
            Vector::ZERO,
            &params,
            &mut islands,
            &mut broad,
            &mut narrow,
            &mut bodies,
            &mut colliders,
            &mut ij,
            &mut mj,
            &mut soft,
            &mut ccd,
            &(),
            &(),
        );
    }
    bodies[object].translation().x
}

/// Recording on against off on the planar scene: trials per second of the
/// bare harness, of the harness keeping a frame every 8 steps, and of that
/// plus encoding .rrd and .mcap; bytes per recorded trial.
fn recording(engine: &cagecheck::sim::plane::RapierEngine, p: &PhysicsParams) {
    use cagecheck::compare::{Class, TrialRecord};
    use cagecheck::record::{mcap::mcap, rerun::rrd, trace, Scene};
    let beam = vec![vec![
        [-2.0, -1.5],
        [2.0, -1.5],
        [2.0, -1.0],
        [0.5, -1.0],
        [0.5, 1.0],
        [2.0, 1.0],
        [2.0, 1.5],
        [-2.0, 1.5],
        [-2.0, 1.0],
        [-0.5, 1.0],
        [-0.5, -1.0],
        [-2.0, -1.0],
    ]];
    let o = PolygonalObject::new(&beam).expect("the I-beam is valid");
    let s = cagecheck::solve::solve_planar(&o, 0.04, &Default::default()).expect("solvable");
    let scene = Scene::planar(&s, 0.04);
    let n = 100;
    let record = |seed: u64| TrialRecord {
        trial: seed as usize,
        placement: 0,
        a: vec![-0.6, 0.0],
        b: vec![0.6, 0.0],
        mode: Mode::Fixed,
        seed,
        separation: 1.2,
        critical_distance: Some(2.6),
        cage_set: Some(0),
        swept_from: None,
        stretch_swept_from: None,
        stretch_critical_distance: None,
        class: Class::ClearlyCaged,
        result: cagecheck::sim::TrialResult {
            outcome: cagecheck::sim::Outcome::Held,
            max_penetration: 0.0,
            steps: 0,
        },
    };
    let none = |_: &Placement<2>, _| None;
    let clock = Instant::now();
    for seed in 0..n {
        std::hint::black_box(run_trial(
            engine,
            &TrialSpec {
                placement: Placement {
                    a: [-0.6, 0.0],
                    b: [0.6, 0.0],
                },
                mode: Mode::Fixed,
                seed,
            },
            p,
            &none,
        ));
    }
    let off = n as f64 / clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let traces: Vec<_> = (0..n)
        .map(|seed| trace(engine, &record(seed), p, &none, 8, None))
        .collect();
    let traced = n as f64 / clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let (r, m) = (
        rrd("bench", &scene, &traces).expect("rrd"),
        mcap(&scene, &traces).expect("mcap"),
    );
    let encode = clock.elapsed().as_secs_f64();
    let (r0, m0) = (
        rrd("bench", &scene, &[]).expect("rrd").len(),
        mcap(&scene, &[]).expect("mcap").len(),
    );
    println!("| planar I-beam, 1 thread | trials/s | bytes per recorded trial |");
    println!("|---|---:|---:|");
    println!("| recording off | {off:.0} | – |");
    println!("| frames kept every 8 steps | {traced:.0} | – |");
    println!(
        "| frames kept and encoded | {:.0} | .rrd {:.0}, .mcap {:.0} |",
        n as f64 / (n as f64 / traced + encode),
        (r.len() - r0) as f64 / n as f64,
        (m.len() - m0) as f64 / n as f64
    );
    println!();
}

/// Trials per second of `f` over `TRIALS` seeds, on `threads` threads.
fn rate(threads: usize, f: &(dyn Fn(u64) -> f64 + Sync)) -> f64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    let clock = Instant::now();
    let sum: f64 = pool.install(|| (0..TRIALS as u64).into_par_iter().map(f).sum());
    std::hint::black_box(sum);
    TRIALS as f64 / clock.elapsed().as_secs_f64()
}

fn main() {
    // The harness never stops early here: guidance off and a duration that
    // matches the bare loop; escapes and failures still end a trial.
    let p = PhysicsParams {
        bias: 0.0,
        ..Default::default()
    };
    let beam = vec![vec![
        [-2.0, -1.5],
        [2.0, -1.5],
        [2.0, -1.0],
        [0.5, -1.0],
        [0.5, 1.0],
        [2.0, 1.0],
        [2.0, 1.5],
        [-2.0, 1.5],
        [-2.0, 1.0],
        [-0.5, 1.0],
        [-0.5, -1.0],
        [-2.0, -1.0],
    ]];
    let o2 = PolygonalObject::new(&beam).expect("the I-beam is valid");
    let e2 = cagecheck::sim::plane::RapierEngine::new(
        &plane::convex_pieces(&o2).expect("pieces"),
        o2.bounds(),
        0.04,
        p,
    )
    .expect("engine");
    let x2 = Placement {
        a: [-0.6, 0.0],
        b: [0.6, 0.0],
    };
    let none2 = |_: &Placement<2>, _| None;
    let harness_2d = |seed: u64| {
        let r = run_trial(
            &e2,
            &TrialSpec {
                placement: x2,
                mode: Mode::Fixed,
                seed,
            },
            &p,
            &none2,
        );
        r.steps as f64
    };

    let slab = |x0: f64, x1: f64, y0: f64, y1: f64| -> Vec<[f64; 3]> {
        [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
            .iter()
            .flat_map(|q| [[q[0], q[1], -1.0], [q[0], q[1], 1.0]])
            .collect()
    };
    let pieces3 = vec![
        slab(-2.0, 2.0, 1.0, 1.5),
        slab(-2.0, 2.0, -1.5, -1.0),
        slab(-0.5, 0.5, -1.0, 1.0),
    ];
    let bounds3 = cagecheck::geometry::Aabb {
        min: [-2.0, -1.5, -1.0],
        max: [2.0, 1.5, 1.0],
    };
    let e3 = cagecheck::sim::space::RapierEngine::new(&pieces3, bounds3, 0.04, p).expect("engine");
    let x3 = Placement {
        a: [-0.6, 0.0, 0.0],
        b: [0.6, 0.0, 0.0],
    };
    let none3 = |_: &Placement<3>, _| None;
    let harness_3d = |seed: u64| {
        let r = run_trial(
            &e3,
            &TrialSpec {
                placement: x3,
                mode: Mode::Fixed,
                seed,
            },
            &p,
            &none3,
        );
        r.steps as f64
    };

    recording(&e2, &p);
    println!("| scene | threads | bare rapier trials/s | harness trials/s | harness / bare |");
    println!("|---|---:|---:|---:|---:|");
    for threads in [1, 2] {
        let (b, h) = (rate(threads, &bare_2d), rate(threads, &harness_2d));
        println!(
            "| planar I-beam + 2 balls | {threads} | {b:.0} | {h:.0} | {:.2} |",
            h / b
        );
    }
    for threads in [1, 2] {
        let (b, h) = (rate(threads, &bare_3d), rate(threads, &harness_3d));
        println!(
            "| polyhedral I-beam + 2 balls | {threads} | {b:.0} | {h:.0} | {:.2} |",
            h / b
        );
    }
}
