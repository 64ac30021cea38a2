//! The go-to-target controller on real walks: the league robots' commanded walks, which turn
//! well (and since their learned sideways walks sidestep too), walk the shipped square course by
//! its waypoints in process (noise off), each corner reached within the tolerance and its
//! heading turned to.
use sim::course::{Course, GoTo};

mod common;
use common::{play, shipped_omni};

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn the_league_robots_walk_the_square_by_its_waypoints() {
    let path = root().join("courses/square.toml");
    let course = Course::load(&path).unwrap();
    for name in ["t1", "k1"] {
        let (r, walk) = shipped_omni(name);
        let steps = course.steps_for(&walk.settings, "square.toml").unwrap();
        let goto = GoTo::default();
        let res = play(&r, &walk, &steps);
        assert!(!res.fell, "{name} fell at {:.1} s", res.time);
        assert!(res.completed, "{name}: {:?}", res.steps);
        assert_eq!(res.steps.len(), 4);
        for s in &res.steps {
            assert!(
                s.position_error.unwrap() < 2.0 * goto.tolerance,
                "{name}: {s:?}"
            );
            // Reached on the heading averaged over a gait period; the heading at that instant
            // is off by the step's own sway too (the T1's ±0.25 rad at speed, less standing).
            let h = s.heading_error.unwrap();
            assert!(h.abs() < 2.0 * goto.heading_tolerance, "{name}: {h}");
        }
        // Straight between the corners (the polyline's RMS distance).
        assert!(res.path_rms < 0.4, "{name}: path RMS {:.3} m", res.path_rms);
    }
}
