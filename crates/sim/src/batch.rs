//! Parallel batch evaluation: many walks → evaluations, spread over a rayon pool. One compiled
//! model is shared; each worker owns one simulation state. Every run's noise stream derives from
//! (seed, candidate index, run index), never from the worker, so results are bit-identical for any
//! thread count and order.

use crate::episode::run_episode;
use crate::experiment::{DrDraw, Evaluation, ExperimentConfig, RunResult, Trajectory, run_once};
use crate::film::{Film, Filmed, Scene};
use crate::noise::stream;
use crate::plant::MujocoPlant;
use crate::robot::Robot;
use gait::Gait;
use mujoco_rs::prelude::*;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::Arc;

/// Evaluates walks on one robot under one protocol.
pub struct Evaluator {
    /// The robot.
    pub robot: Arc<Robot>,
    /// The protocol.
    pub config: ExperimentConfig,
    pool: rayon::ThreadPool,
}

impl Evaluator {
    /// An evaluator using `threads` worker threads (0 = one per core).
    pub fn new(robot: Arc<Robot>, config: ExperimentConfig, threads: usize) -> Evaluator {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        Evaluator {
            robot,
            config,
            pool,
        }
    }

    /// Number of worker threads.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// One run of candidate `index`, run `run`, optionally logged.
    pub fn run(
        &self,
        data: &mut MjData<&MjModel>,
        gait: &Gait,
        seed: u64,
        index: u64,
        run: u64,
        log: Option<&mut Trajectory>,
    ) -> RunResult {
        self.with_plant(data, seed, index, run, |data, dr, rng| {
            run_once(&self.robot, data, gait, &self.config, rng, dr, log)
        })
    }

    /// Run `run` of candidate `index` (the very run [`Evaluator::run`] makes), filmed every
    /// `every` control periods ([`crate::film::frame_every`]): its outcome, its trajectory and
    /// the poses of `scene`'s bodies.
    pub fn film(
        &self,
        scene: &Scene,
        gait: &Gait,
        seed: u64,
        index: u64,
        run: u64,
        every: usize,
    ) -> (RunResult, Trajectory, Film) {
        let mut data = MjData::new(&self.robot.model);
        self.with_plant(&mut data, seed, index, run, |data, dr, rng| {
            let plant = MujocoPlant::new(&self.robot, data, &self.config, dr);
            let mut log = Trajectory::default();
            let mut filmed = Filmed::new(plant, scene, every);
            let Ok(res) = run_episode(
                &mut filmed,
                &self.robot,
                gait,
                &self.config,
                rng,
                Some(&mut log),
            );
            (res, log, filmed.finish())
        })
    }

    /// Calls `f` with the simulation state of candidate `index`, run `run` (`data`, or one of a
    /// randomized copy of the model when randomization is on), its randomization draw and the
    /// run's noise stream, past the draw.
    fn with_plant<T>(
        &self,
        data: &mut MjData<&MjModel>,
        seed: u64,
        index: u64,
        run: u64,
        f: impl FnOnce(&mut MjData<&MjModel>, Option<&DrDraw>, &mut ChaCha8Rng) -> T,
    ) -> T {
        let mut rng = stream(seed, index, run);
        match self.draw_from(&mut rng) {
            None => f(data, None, &mut rng),
            Some(draw) => {
                let model = draw.apply(&self.robot);
                f(&mut MjData::new(&model), Some(&draw), &mut rng)
            }
        }
    }

    /// The domain-randomization draw of candidate `index`, run `run` (None when randomization is
    /// off): the very draw [`Evaluator::run`] makes, so a trial table can list it beside the
    /// trial's outcome.
    pub fn draw(&self, seed: u64, index: u64, run: u64) -> Option<DrDraw> {
        self.draw_from(&mut stream(seed, index, run))
    }

    /// A run's randomization, drawn first from its noise stream.
    fn draw_from(&self, rng: &mut rand_chacha::ChaCha8Rng) -> Option<DrDraw> {
        let dr = self.config.randomization.as_ref()?;
        Some(DrDraw::draw(dr, &self.robot, rng))
    }

    /// Evaluates every walk (`runs` runs each); candidate i uses noise index `first_index + i`.
    pub fn evaluate_batch(&self, gaits: &[Gait], seed: u64, first_index: u64) -> Vec<Evaluation> {
        let runs = self.config.runs.max(1);
        let tasks: Vec<(usize, usize)> = (0..gaits.len())
            .flat_map(|c| (0..runs).map(move |r| (c, r)))
            .collect();
        let model = &self.robot.model;
        let results: Vec<RunResult> = self.pool.install(|| {
            tasks
                .par_iter()
                .map_init(
                    || MjData::new(model),
                    |data, &(c, r)| {
                        self.run(
                            data,
                            &gaits[c],
                            seed,
                            first_index + c as u64,
                            r as u64,
                            None,
                        )
                    },
                )
                .collect()
        });
        results
            .chunks(runs)
            .map(|c| Evaluation::from_runs(c.to_vec()))
            .collect()
    }

    /// `trials` independent runs of the course `steps` with the commanded walk `walk` (noise
    /// index 0, run r of `seed` for trial r, as [`Evaluator::trials`]), each with its trajectory.
    pub fn course(
        &self,
        walk: &gait::omni::OmniWalk,
        steps: &[crate::course::Step],
        goto: &crate::course::GoTo,
        trials: usize,
        seed: u64,
    ) -> Vec<(crate::course::CourseResult, Trajectory)> {
        let model = &self.robot.model;
        self.pool.install(|| {
            (0..trials)
                .into_par_iter()
                .map_init(
                    || MjData::new(model),
                    |data, r| {
                        self.with_plant(data, seed, 0, r as u64, |data, dr, rng| {
                            let mut plant = MujocoPlant::new(&self.robot, data, &self.config, dr);
                            let mut log = Trajectory::default();
                            let Ok(res) = crate::course::run_course(
                                &mut plant,
                                &self.robot,
                                walk,
                                steps,
                                &self.config,
                                goto,
                                rng,
                                Some(&mut log),
                            );
                            (res, log)
                        })
                    },
                )
                .collect()
        })
    }

    /// `trials` independent runs of one walk (noise index `index`), each with its trajectory.
    pub fn trials(
        &self,
        gait: &Gait,
        trials: usize,
        seed: u64,
        index: u64,
    ) -> Vec<(RunResult, Trajectory)> {
        self.trial_range(gait, 0..trials, seed, index)
    }

    /// Runs `runs` (run indices) of one walk (noise index `index`), each with its trajectory: the
    /// trials of [`Evaluator::trials`] from any run on, so a set of trials can be extended.
    pub fn trial_range(
        &self,
        gait: &Gait,
        runs: std::ops::Range<usize>,
        seed: u64,
        index: u64,
    ) -> Vec<(RunResult, Trajectory)> {
        let model = &self.robot.model;
        self.pool.install(|| {
            runs.into_par_iter()
                .map_init(
                    || MjData::new(model),
                    |data, r| {
                        let mut log = Trajectory::default();
                        let res = self.run(data, gait, seed, index, r as u64, Some(&mut log));
                        (res, log)
                    },
                )
                .collect()
        })
    }
}
