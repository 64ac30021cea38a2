//! Video frames of a filmed trial through MuJoCo's own offscreen renderer (EGL; headless on a CPU
//! with Mesa's llvmpipe).
//!
//! A [`Film`] holds the joint positions of every frame; [`Painter::draw`] sets them on a render
//! copy of the robot's model, runs the forward kinematics and draws the frame, one at a time, so a
//! long video needs one frame of memory.
//! The copy turns off what costs most on a CPU and shows least in a small video: shadows and
//! reflections (about 0.3 s a frame become about 0.1 s at 640×480). The floor gets a metre grid of
//! thin bars, so a walk is seen to move under the tracking camera.

use crate::film::Film;
use crate::robot::Robot;
use mujoco_rs::prelude::*;
use mujoco_rs::renderer::MjRenderer;

/// How far behind the robot the sky is drawn (m).
const SKY_DISTANCE: f64 = 40.0;

/// The largest frame side (pixels).
pub const MAX_SIDE: usize = 4096;

/// Why frames could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// A frame size out of range.
    #[error("a frame of {0}×{1} pixels: width and height must be even numbers in [16, {MAX_SIDE}]")]
    Size(usize, usize),
    /// The renderer could not start (no EGL, no GL).
    #[error(
        "MuJoCo's offscreen renderer could not start ({0}); it needs EGL and an OpenGL driver \
         (Debian: libegl1 libegl-mesa0 libgl1-mesa-dri, which run on the CPU)"
    )]
    Start(String),
    /// Drawing a frame failed.
    #[error("drawing frame {0} failed: {1}")]
    Frame(usize, String),
    /// The film has no joint positions for this model.
    #[error("the film holds {0} joint positions, not a whole number of frames of {1}")]
    Film(usize, usize),
}

/// A camera that follows the robot's torso.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Frame width (pixels, even).
    pub width: usize,
    /// Frame height (pixels, even).
    pub height: usize,
    /// Distance from the torso (m); 2.6 × the robot's height when `None`.
    pub distance: Option<f64>,
    /// Heading of the view (degrees; 90 looks along +y, from the robot's right side).
    pub azimuth: f64,
    /// Elevation (degrees; negative looks down).
    pub elevation: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            width: 640,
            height: 480,
            distance: None,
            azimuth: 120.0,
            elevation: -18.0,
        }
    }
}

impl Camera {
    /// Checks the frame size.
    pub fn check(&self) -> Result<(), VideoError> {
        let ok = |v: usize| (16..=MAX_SIDE).contains(&v) && v.is_multiple_of(2);
        if ok(self.width) && ok(self.height) {
            Ok(())
        } else {
            Err(VideoError::Size(self.width, self.height))
        }
    }
}

/// MuJoCo's offscreen renderer set up to draw a robot's frames from their joint positions.
pub struct Painter {
    renderer: MjRenderer,
    data: MjData<Box<MjModel>>,
    nq: usize,
    bars: Bars,
    torso: usize,
    azimuth: f64,
}

impl Painter {
    /// A painter for `robot` seen by `camera`, with a floor grid around the torso paths of
    /// `films` (the trials it will draw).
    pub fn new(robot: &Robot, camera: &Camera, films: &[&Film]) -> Result<Painter, VideoError> {
        camera.check()?;
        let mut model = robot.model.clone();
        let extent = model.stat().extent;
        {
            let vis = model.vis_mut();
            // The far clipping plane beyond the sky (MuJoCo's is 50 model extents).
            vis.map.zfar = vis.map.zfar.max((4.0 * SKY_DISTANCE / extent) as f32);
            vis.quality.shadowsize = 0;
            // A bright headlight: most models light their scene for MuJoCo's viewer, not for a
            // small video.
            vis.headlight.active = 1;
            vis.headlight.ambient = [0.45; 3];
            vis.headlight.diffuse = [0.65; 3];
            vis.headlight.specular = [0.1; 3];
            vis.global.offwidth = vis.global.offwidth.max(camera.width as i32);
            vis.global.offheight = vis.global.offheight.max(camera.height as i32);
        }
        for r in model.mat_reflectance_mut() {
            *r = 0.0;
        }
        let nq = model.ffi().nq as usize;
        for film in films {
            if nq == 0 || film.qpos.len() != film.frames() * nq {
                return Err(VideoError::Film(film.qpos.len(), nq));
            }
        }
        let bars = floor_grid(films, nq, robot.root_qpos);
        let renderer = MjRenderer::builder()
            .width(camera.width as u32)
            .height(camera.height as u32)
            .num_visual_user_geom(bars.len() as u32 + 1)
            .camera(MjvCamera {
                distance: camera.distance.unwrap_or(2.6 * robot.standing_height()),
                azimuth: camera.azimuth,
                elevation: camera.elevation,
                ..MjvCamera::new_tracking(robot.torso)
            })
            .build(&model)
            .map_err(|e| VideoError::Start(format!("{e:?}")))?;
        Ok(Painter {
            renderer,
            data: MjData::new(Box::new(model)),
            nq,
            bars,
            torso: robot.torso,
            azimuth: camera.azimuth.to_radians(),
        })
    }

    /// The floor grid, and a sky: a wall far behind the torso, facing the camera (MuJoCo draws a
    /// plain black background where a model has no skybox).
    fn decorate(&mut self) {
        let t = self.data.xpos()[self.torso];
        let (s, c) = self.azimuth.sin_cos();
        let wall = [t[0] + SKY_DISTANCE * c, t[1] + SKY_DISTANCE * s, 0.0];
        let scene = self.renderer.user_scene_mut();
        scene.clear_geom();
        let grey = [0.35, 0.37, 0.4, 1.0];
        let sky = [0.82, 0.87, 0.93, 1.0];
        let turn = [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0];
        for (pos, size, mat, rgba) in self.bars.iter().map(|(p, h)| (*p, *h, None, grey)).chain([(
            wall,
            [0.5, 4.0 * SKY_DISTANCE, SKY_DISTANCE],
            Some(turn),
            sky,
        )]) {
            // SAFETY: a box is no mesh, flex or skin: it indexes no model array.
            unsafe {
                scene.create_geom(MjtGeom::mjGEOM_BOX, Some(size), Some(pos), mat, Some(rgba));
            }
        }
    }

    /// Draws frame `frame` of `film`: its RGB pixels, rows top to bottom (`width × height × 3`
    /// bytes).
    pub fn draw(&mut self, film: &Film, frame: usize) -> Result<&[u8], VideoError> {
        let q = film
            .qpos
            .get(frame * self.nq..(frame + 1) * self.nq)
            .ok_or(VideoError::Film(film.qpos.len(), self.nq))?;
        self.data.qpos_mut().copy_from_slice(q);
        self.data.forward_kinematics();
        self.decorate();
        let fail =
            |e: mujoco_rs::renderer::RendererError| VideoError::Frame(frame, format!("{e:?}"));
        self.renderer.sync_data(&mut self.data).map_err(fail)?;
        self.renderer.render().map_err(fail)?;
        self.renderer
            .rgb_flat()
            .ok_or_else(|| VideoError::Frame(frame, "no RGB buffer".into()))
    }
}

/// Boxes to draw: centre and half-sizes of each (m).
type Bars = Vec<([f64; 3], [f64; 3])>;

/// Thin bars on the floor every metre around the torso's paths (3 m beyond them), at most 400.
fn floor_grid(films: &[&Film], nq: usize, root: Option<usize>) -> Bars {
    let Some(root) = root else {
        return Vec::new();
    };
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in films.iter().flat_map(|f| f.qpos.chunks_exact(nq)) {
        for k in 0..2 {
            lo[k] = lo[k].min(q[root + k]);
            hi[k] = hi[k].max(q[root + k]);
        }
    }
    if !(lo[0].is_finite() && lo[1].is_finite() && hi[0].is_finite() && hi[1].is_finite()) {
        return Vec::new();
    }
    let lo = lo.map(|v| v.floor() - 3.0);
    let hi = hi.map(|v| v.ceil() + 3.0);
    let (half, z) = (0.006, 0.0005);
    let mid = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let mut bars = Vec::new();
    let mut x = lo[0];
    while x <= hi[0] && bars.len() < 200 {
        bars.push(([x, mid[1], z], [half, (hi[1] - lo[1]) / 2.0, z]));
        x += 1.0;
    }
    let mut y = lo[1];
    while y <= hi[1] && bars.len() < 400 {
        bars.push(([mid[0], y, z], [(hi[0] - lo[0]) / 2.0, half, z]));
        y += 1.0;
    }
    bars
}
