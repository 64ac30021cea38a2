//! Proves the physics is real: a box dropped from 0.5 m comes to rest on the floor at its half-height.
use mujoco_rs::prelude::*;

const BOX: &str = r#"
<mujoco>
  <option timestep="0.002"/>
  <!-- stiffer contacts than MuJoCo's default 0.02 s time constant (which lets a falling box sink ~2 cm) -->
  <default><geom solref="0.004 1"/></default>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="box" pos="0 0 0.5">
      <freejoint/>
      <geom type="box" size="0.05 0.05 0.05" mass="0.2"/>
    </body>
  </worldbody>
</mujoco>"#;

#[test]
fn dropped_box_comes_to_rest_at_half_height_without_penetrating() {
    let model = MjModel::from_xml_string(BOX).expect("box model compiles");
    let mut data = MjData::new(&model);
    let half = 0.05;
    let mut lowest: f64 = f64::INFINITY;
    let mut fell_below_start = false;
    for _ in 0..1500 {
        data.step();
        let z = data.qpos()[2];
        lowest = lowest.min(z);
        fell_below_start |= z < 0.4;
    }
    let z = data.qpos()[2];
    assert!(fell_below_start, "the box must fall under gravity");
    assert!(
        (z - half).abs() < 1e-3,
        "rest height {z}, want {half} ± 1 mm"
    );
    assert!(half - lowest < 2e-3, "penetrated {} m", half - lowest);
    let speed: f64 = data.qvel().iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(speed < 1e-3, "still moving at {speed}");
}
