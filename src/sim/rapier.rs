//! The rapier world and engine, written once for both dimensions.
//!
//! `rapier_engine!` expands inside [`super::plane`] (rapier2d) and
//! [`super::space`] (rapier3d). Each module supplies the few functions that
//! differ by dimension: `vector`, `array`, `angular`,
//! `angular_velocity`, `angular_to_world`, `down`, `pose_parts` and
//! `piece_shape`.

macro_rules! rapier_engine {
    ($rapier:ident, $dim:literal) => {
        use $rapier::math::{Pose, Vector};
        use $rapier::parry::utils::PoseOpt;
        use $rapier::prelude::*;

        use crate::cage::Placement;
        use crate::geometry::{distance, Point};
        use crate::sim::{lift3, Engine, Mode, PhysicsParams, World};

        /// Linear damping (1/s) of squeezing fingers: the hand holding them,
        /// so that the object moves against them rather than dragging them.
        const SQUEEZE_DAMPING: f64 = 10.0;

        /// One trial's rapier world.
        pub struct RapierWorld {
            pipeline: PhysicsPipeline,
            params: IntegrationParameters,
            gravity: Vector,
            islands: IslandManager,
            broad: BroadPhaseBvh,
            narrow: NarrowPhase,
            bodies: RigidBodySet,
            colliders: ColliderSet,
            impulse_joints: ImpulseJointSet,
            multibody_joints: MultibodyJointSet,
            soft: SoftBodySet,
            ccd: CCDSolver,
            object: RigidBodyHandle,
            fingers: [RigidBodyHandle; 2],
        }

        impl World<$dim> for RapierWorld {
            fn push(&mut self, force: Point<$dim>, torque: [f64; 3]) {
                let b = &mut self.bodies[self.object];
                b.reset_forces(false);
                b.reset_torques(false);
                b.add_force(vector(force), true);
                b.add_torque(angular(torque), true);
            }

            fn close(&mut self, force: f64) {
                let (pa, pb) = (
                    self.bodies[self.fingers[0]].translation(),
                    self.bodies[self.fingers[1]].translation(),
                );
                let d = pb - pa;
                let l = d.length();
                let dir = if l > 0.0 { d / l } else { d };
                for (k, s) in [(0usize, 1.0), (1, -1.0)] {
                    let f = &mut self.bodies[self.fingers[k]];
                    f.reset_forces(false);
                    f.add_force(dir * (s * force), true);
                }
            }

            fn step(&mut self) {
                self.pipeline.step(
                    self.gravity,
                    &self.params,
                    &mut self.islands,
                    &mut self.broad,
                    &mut self.narrow,
                    &mut self.bodies,
                    &mut self.colliders,
                    &mut self.impulse_joints,
                    &mut self.multibody_joints,
                    &mut self.soft,
                    &mut self.ccd,
                    &(),
                    &(),
                );
            }

            fn fingers_local(&self) -> [Point<$dim>; 2] {
                let pose = *self.bodies[self.object].position();
                self.fingers
                    .map(|f| array(pose.inverse_transform_point(self.bodies[f].translation())))
            }

            fn to_world(&self, v: Point<$dim>) -> Point<$dim> {
                let pose = *self.bodies[self.object].position();
                array(pose.rotation * vector(v))
            }

            fn to_world_angular(&self, w: [f64; 3]) -> [f64; 3] {
                angular_to_world(self.bodies[self.object].position(), w)
            }

            fn object_velocity(&self) -> (Point<$dim>, Point<$dim>, [f64; 3]) {
                let b = &self.bodies[self.object];
                (
                    array(b.center_of_mass()),
                    array(b.linvel()),
                    angular_velocity(b.angvel()),
                )
            }

            fn object_pose(&self) -> ([f64; 3], [f64; 4]) {
                pose_parts(self.bodies[self.object].position())
            }

            fn fingers_world(&self) -> [[f64; 3]; 2] {
                self.fingers
                    .map(|f| lift3(array(self.bodies[f].translation())))
            }

            fn contacts(&self) -> Vec<([f64; 3], f64)> {
                let mut out = Vec::new();
                for f in self.fingers {
                    for &c in self.bodies[f].colliders() {
                        for pair in self.narrow.contact_pairs_with(c) {
                            if !pair.has_any_active_contact() {
                                continue;
                            }
                            let co1 = &self.colliders[pair.collider1];
                            for m in pair.manifolds() {
                                let w1 = m.subshape_pos1().prepend_to(co1.position());
                                for pt in &m.points {
                                    out.push((lift3(array(w1 * pt.local_p1)), -pt.dist));
                                }
                            }
                        }
                    }
                }
                out
            }

            fn place_fingers(&mut self, a: Point<$dim>, b: Point<$dim>) {
                let pose = *self.bodies[self.object].position();
                for (f, p) in self.fingers.into_iter().zip([a, b]) {
                    self.bodies[f].set_next_kinematic_translation(pose * vector(p));
                }
            }
        }

        /// The object's convex pieces as rapier shapes, and what a trial needs
        /// to know about the object.
        pub struct RapierEngine {
            pieces: Vec<SharedShape>,
            compound: SharedShape,
            mass: f64,
            size: f64,
            radius: f64,
            sphere: (Point<$dim>, f64),
            params: PhysicsParams,
        }

        impl RapierEngine {
            /// Builds the engine from the object's convex pieces (vertex lists in
            /// the object's frame), its bounding box and the finger radius.
            ///
            /// Guarantees: the object's colliders are exactly these pieces; a
            /// piece rapier cannot hull is an error naming it.
            pub fn new(
                pieces: &[Vec<Point<$dim>>],
                bounds: crate::geometry::Aabb<$dim>,
                radius: f64,
                params: PhysicsParams,
            ) -> Result<Self, String> {
                let shapes = pieces
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        piece_shape(p)
                            .ok_or_else(|| format!("convex piece {i} of the object is degenerate"))
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                let compound = SharedShape::compound(
                    shapes.iter().map(|s| (Pose::IDENTITY, s.clone())).collect(),
                );
                let centre: Point<$dim> =
                    std::array::from_fn(|i| (bounds.min[i] + bounds.max[i]) / 2.0);
                let reach = pieces
                    .iter()
                    .flatten()
                    .map(|&p| distance(p, centre))
                    .fold(0.0, f64::max);
                let mut engine = RapierEngine {
                    pieces: shapes,
                    compound,
                    mass: 0.0,
                    size: bounds.longest_side(),
                    radius,
                    sphere: (centre, reach),
                    params,
                };
                let probe = engine.world(
                    &Placement {
                        a: centre,
                        b: centre,
                    },
                    Mode::Fixed,
                    false,
                );
                engine.mass = probe.bodies[probe.object].mass();
                Ok(engine)
            }
        }

        impl Engine<$dim> for RapierEngine {
            type World = RapierWorld;

            fn world(&self, x: &Placement<$dim>, mode: Mode, fixed_object: bool) -> RapierWorld {
                let p = &self.params;
                let mut params = IntegrationParameters::default();
                params.dt = p.timestep;
                params.num_solver_iterations = p.solver_iterations;
                params.length_unit = self.size;
                params.normalized_allowed_linear_error = p.allowed_error;
                params.normalized_prediction_distance = p.prediction;
                params.contact_recycling = false;
                let mut bodies = RigidBodySet::new();
                let mut colliders = ColliderSet::new();
                let mut impulse_joints = ImpulseJointSet::new();
                let body = if fixed_object {
                    RigidBodyBuilder::fixed()
                } else {
                    RigidBodyBuilder::dynamic()
                };
                let object = bodies.insert(
                    body.can_sleep(false)
                        .linear_damping(p.damping)
                        .angular_damping(p.damping),
                );
                for s in &self.pieces {
                    colliders.insert_with_parent(
                        ColliderBuilder::new(s.clone())
                            .density(p.density)
                            .friction(0.5),
                        object,
                        &mut bodies,
                    );
                }
                let mut fingers = [RigidBodyHandle::invalid(); 2];
                for (k, c) in [x.a, x.b].into_iter().enumerate() {
                    let builder = if mode.squeezes() && !fixed_object {
                        RigidBodyBuilder::dynamic()
                            .can_sleep(false)
                            .gravity_scale(0.0)
                            .ccd_enabled(true)
                            .linear_damping(SQUEEZE_DAMPING)
                    } else {
                        RigidBodyBuilder::kinematic_position_based()
                    };
                    fingers[k] = bodies.insert(builder.translation(vector(c)));
                    let ball = ColliderBuilder::ball(self.radius).friction(0.5);
                    // A squeezing finger weighs half the object (when known).
                    let ball = if self.mass > 0.0 {
                        ball.mass(0.5 * self.mass)
                    } else {
                        ball.density(p.density)
                    };
                    colliders.insert_with_parent(ball, fingers[k], &mut bodies);
                }
                if mode.squeezes() && !fixed_object {
                    let rope = RopeJointBuilder::new(distance(x.a, x.b))
                        .contacts_enabled(false)
                        .build();
                    impulse_joints.insert(fingers[0], fingers[1], rope, true);
                }
                RapierWorld {
                    pipeline: PhysicsPipeline::new(),
                    params,
                    gravity: down(p.gravity * self.size),
                    islands: IslandManager::new(),
                    broad: BroadPhaseBvh::new(),
                    narrow: NarrowPhase::new(),
                    bodies,
                    colliders,
                    impulse_joints,
                    multibody_joints: MultibodyJointSet::new(),
                    soft: SoftBodySet::new(),
                    ccd: CCDSolver::new(),
                    object,
                    fingers,
                }
            }

            fn mass(&self) -> f64 {
                self.mass
            }

            fn size(&self) -> f64 {
                self.size
            }

            fn radius(&self) -> f64 {
                self.radius
            }

            fn bounding_sphere(&self) -> (Point<$dim>, f64) {
                self.sphere
            }

            fn distance(&self, p: Point<$dim>) -> f64 {
                self.compound
                    .distance_to_point(&Pose::IDENTITY, vector(p), true)
            }
        }
    };
}

pub(crate) use rapier_engine;
