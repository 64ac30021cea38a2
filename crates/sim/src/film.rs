//! Filming a trial for a replay: the model's visible geometry once ([`Scene`]: each geom's shape,
//! size, place on its body and colour, meshes with their vertices and faces), and the world pose of
//! every body that carries one, sampled at a frame rate while the trial runs ([`Film`]).
//!
//! The trial is the evaluator's own ([`crate::Evaluator::film`]): the same noise stream, the same
//! randomization draw and the same episode, so a filmed trial ends exactly where the unfilmed one
//! does. Frames are taken every ⌊1 / (fps · control period)⌋ control periods (at least one) from the
//! moment the robot is placed, and once more at the episode's end.

use crate::episode::{Plant, Sensed};
use crate::plant::MujocoPlant;
use gait::{JointTargets, NUM_GAIT_JOINTS};
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use rand_chacha::ChaCha8Rng;

/// MuJoCo's geom groups drawn by default (its viewer's `geomgroup` 0, 1 and 2 are on).
pub const VISIBLE_GROUPS: std::ops::RangeInclusive<i32> = 0..=2;

/// A geom's shape, with MuJoCo's size conventions (half-sizes, radius and half-length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Radius.
    Sphere(f64),
    /// Radius and half-length along the geom's z axis.
    Capsule(f64, f64),
    /// Radius and half-length along the geom's z axis.
    Cylinder(f64, f64),
    /// Semi-axes.
    Ellipsoid([f64; 3]),
    /// Half-sizes.
    Box([f64; 3]),
    /// Index into [`Scene::meshes`].
    Mesh(usize),
}

/// One visible geom, placed on its body.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneGeom {
    /// Index into [`Scene::bodies`] (the bodies that carry visible geoms).
    pub body: usize,
    /// Shape and size.
    pub shape: Shape,
    /// Position in the body's frame (m).
    pub pos: [f64; 3],
    /// Orientation in the body's frame (w, x, y, z).
    pub quat: [f64; 4],
    /// Colour: the material's when it has one, else the geom's (r, g, b, a in [0, 1]).
    pub rgba: [f32; 4],
}

/// A triangle mesh, in its geom's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneMesh {
    /// Vertex positions (m), x y z per vertex.
    pub vertices: Vec<f32>,
    /// Triangles, three vertex indices each.
    pub faces: Vec<u32>,
}

/// The visible geometry of a model: what a replay draws. Planes and height fields (the floor) are
/// left out; the replay draws its own floor at z = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The bodies that carry visible geoms, the torso first: (model body id, name).
    pub bodies: Vec<(usize, String)>,
    /// Their geoms.
    pub geoms: Vec<SceneGeom>,
    /// The meshes the geoms use.
    pub meshes: Vec<SceneMesh>,
}

impl Scene {
    /// The visible geometry of `model`: geoms of MuJoCo's default visible groups, not fully
    /// transparent, on bodies other than the world. Body `torso` comes first (index 0), even when
    /// it carries none.
    pub fn of(model: &MjModel, torso: usize) -> Scene {
        let ngeom = model.ffi().ngeom as usize;
        let (types, sizes, pos, quat) = (
            model.geom_type(),
            model.geom_size(),
            model.geom_pos(),
            model.geom_quat(),
        );
        let (groups, bodies, dataid, matid) = (
            model.geom_group(),
            model.geom_bodyid(),
            model.geom_dataid(),
            model.geom_matid(),
        );
        let (geom_rgba, mat_rgba) = (model.geom_rgba(), model.mat_rgba());
        let name = |body: usize| {
            model
                .id_to_name(MjtObjBase::mjOBJ_BODY, body)
                .map_or_else(|| format!("body{body}"), str::to_string)
        };
        let mut scene = Scene {
            bodies: vec![(torso, name(torso))],
            geoms: Vec::new(),
            meshes: Vec::new(),
        };
        let mut mesh_index: Vec<Option<usize>> = vec![None; model.ffi().nmesh as usize];
        for g in 0..ngeom {
            let body = bodies[g] as usize;
            let rgba = match usize::try_from(matid[g]) {
                Ok(m) => mat_rgba[m],
                Err(_) => geom_rgba[g],
            };
            if body == 0 || !VISIBLE_GROUPS.contains(&groups[g]) || rgba[3] <= 0.0 {
                continue;
            }
            let s = sizes[g];
            let shape = match types[g] {
                MjtGeomBase::mjGEOM_SPHERE => Shape::Sphere(s[0]),
                MjtGeomBase::mjGEOM_CAPSULE => Shape::Capsule(s[0], s[1]),
                MjtGeomBase::mjGEOM_CYLINDER => Shape::Cylinder(s[0], s[1]),
                MjtGeomBase::mjGEOM_ELLIPSOID => Shape::Ellipsoid(s),
                MjtGeomBase::mjGEOM_BOX => Shape::Box(s),
                MjtGeomBase::mjGEOM_MESH => {
                    let Ok(m) = usize::try_from(dataid[g]) else {
                        continue;
                    };
                    let index = *mesh_index[m].get_or_insert_with(|| {
                        scene.meshes.push(mesh(model, m));
                        scene.meshes.len() - 1
                    });
                    Shape::Mesh(index)
                }
                _ => continue,
            };
            let b = match scene.bodies.iter().position(|(id, _)| *id == body) {
                Some(b) => b,
                None => {
                    scene.bodies.push((body, name(body)));
                    scene.bodies.len() - 1
                }
            };
            scene.geoms.push(SceneGeom {
                body: b,
                shape,
                pos: pos[g],
                quat: quat[g],
                rgba,
            });
        }
        scene
    }

    /// The world poses of the scene's bodies in `data`: position and quaternion (w, x, y, z), seven
    /// numbers a body, appended to `out`.
    pub fn poses<M: ModelType>(&self, data: &MjData<M>, out: &mut Vec<f32>) {
        let (xpos, xquat) = (data.xpos(), data.xquat());
        for (id, _) in &self.bodies {
            out.extend(xpos[*id].iter().chain(&xquat[*id]).map(|v| *v as f32));
        }
    }
}

fn mesh(model: &MjModel, m: usize) -> SceneMesh {
    let (va, vn) = (
        model.mesh_vertadr()[m] as usize,
        model.mesh_vertnum()[m] as usize,
    );
    let (fa, fnum) = (
        model.mesh_faceadr()[m] as usize,
        model.mesh_facenum()[m] as usize,
    );
    SceneMesh {
        vertices: model.mesh_vert()[va..va + vn]
            .iter()
            .flatten()
            .copied()
            .collect(),
        faces: model.mesh_face()[fa..fa + fnum]
            .iter()
            .flatten()
            .map(|i| *i as u32)
            .collect(),
    }
}

/// A filmed trial: the frame times and the scene's body poses at each.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Film {
    /// Time of each frame since the robot was placed (s).
    pub times: Vec<f32>,
    /// Seven numbers a body a frame ([`Scene::poses`]), frames one after another.
    pub poses: Vec<f32>,
    /// The simulation's joint positions at each frame (`nq` numbers a frame), to render the frame
    /// again ([`crate::video`]).
    pub qpos: Vec<f64>,
}

impl Film {
    /// The number of frames.
    pub fn frames(&self) -> usize {
        self.times.len()
    }
}

/// A plant whose whole pose can be filmed: the in-process simulation reads it from its state, the
/// league session rebuilds it from its perception ([`crate::Robot::set_pose`]).
pub trait Filmable: Plant {
    /// Adds the pose now to `film`: the scene's body poses and the joint positions.
    fn shoot(&mut self, scene: &Scene, film: &mut Film);
}

impl<P: Filmable + ?Sized> Filmable for &mut P {
    fn shoot(&mut self, scene: &Scene, film: &mut Film) {
        (**self).shoot(scene, film)
    }
}

impl<M: ModelType> Filmable for MujocoPlant<'_, M> {
    fn shoot(&mut self, scene: &Scene, film: &mut Film) {
        scene.poses(self.data(), &mut film.poses);
        film.qpos.extend_from_slice(self.data().qpos());
    }
}

/// A plant, filmed: every `every` control periods its pose is added to the film.
pub struct Filmed<'a, P: Filmable> {
    /// The plant being filmed.
    pub plant: P,
    scene: &'a Scene,
    every: usize,
    tick: usize,
    film: Film,
}

impl<'a, P: Filmable> Filmed<'a, P> {
    /// Films `plant` every `every` (≥ 1) control periods.
    pub fn new(plant: P, scene: &'a Scene, every: usize) -> Filmed<'a, P> {
        Filmed {
            plant,
            scene,
            every: every.max(1),
            tick: 0,
            film: Film::default(),
        }
    }

    fn shoot(&mut self) {
        let t = self.tick as f64 * self.plant.period();
        self.film.times.push(t as f32);
        self.plant.shoot(self.scene, &mut self.film);
    }

    /// The film, with a last frame of the plant's state now unless the last tick was filmed.
    pub fn finish(mut self) -> Film {
        if !self.tick.is_multiple_of(self.every) {
            self.shoot();
        }
        self.film
    }
}

impl<P: Filmable> Plant for Filmed<'_, P> {
    type Error = P::Error;

    fn period(&self) -> f64 {
        self.plant.period()
    }

    fn posture_shift(&mut self, posture: &JointTargets) -> [f64; 2] {
        self.plant.posture_shift(posture)
    }

    fn place(&mut self, dx: f64, dy: f64, yaw_deg: f64) -> Result<[f64; 3], P::Error> {
        let start = self.plant.place(dx, dy, yaw_deg)?;
        self.tick = 0;
        self.film = Film::default();
        self.shoot();
        Ok(start)
    }

    fn torso(&self) -> Result<([f64; 3], [f64; 4]), P::Error> {
        self.plant.torso()
    }

    fn offsets(&self) -> Option<&[f64]> {
        self.plant.offsets()
    }

    fn actuate(
        &mut self,
        targets: &[f64],
        walking: bool,
        rng: &mut ChaCha8Rng,
        ctrl_log: Option<&mut Vec<Vec<f64>>>,
    ) -> Result<Sensed, P::Error> {
        let sensed = self.plant.actuate(targets, walking, rng, ctrl_log)?;
        self.tick += 1;
        if self.tick.is_multiple_of(self.every) {
            self.shoot();
        }
        Ok(sensed)
    }

    fn gait_angles(&self) -> [f64; NUM_GAIT_JOINTS] {
        self.plant.gait_angles()
    }
}

/// Control periods between frames for a frame rate of at least `fps` (at least one period): the
/// frames fall on control periods, so the rate is 1 / (every · period).
pub fn frame_every(period: f64, fps: f64) -> usize {
    ((1.0 / (fps * period) + 1e-9).floor() as usize).max(1)
}
