<!--
  Hitec Robonova-I, built by tfswalk from ../shared/paper/ROBOTS.md (no public model exists).
  Frame: X forward, Y left, Z up. Pitch joints turn about +Y, roll joints about +X, so the gait crate's
  sign conventions map onto every joint with sign +1.

  Figures and their sources:
  - 16 DOF (per leg: hip roll, hip pitch, knee, ankle pitch, ankle roll; per arm: shoulder pitch,
    shoulder roll, elbow) ............................................... ROBOTS.md
  - height about 0.31 m, mass about 1.3 kg (unconfirmed in ROBOTS.md) ..... ROBOTS.md; this model:
    0.31 m head top above the soles standing straight, 1.30 kg total
  - link lengths: hip-pitch axis to knee 0.065 m, knee to ankle 0.065 m, ankle axis 0.03 m above the
    sole, hip width 0.054 m, shoulder width 0.15 m ......................... chosen here to fit the
    0.31 m height with the servo stack of one HSR-8498HB (about 40 x 20 x 38 mm) per joint
  - masses: torso with controller and battery 0.38 kg, head 0.04 kg, each leg 0.30 kg, each arm 0.14 kg
    (16 servos of about 55 g are most of it) ................................ chosen here to total 1.3 kg
  - HSR-8498HB servo: about 7.4 kg·cm (0.73 N·m) at 4.8 V, 9-10 kg·cm at 6 V, about 0.20 s per 60°
    (5.2 rad/s) ................................................................ ROBOTS.md (unconfirmed)
    modelled as a position actuator with torque limit 0.9 N·m (between the 4.8 V and 6 V figures),
    kp 8 N·m/rad (full torque at about 6° error), kv 0.06 N·m·s/rad, joint armature 5e-4 kg·m²
    (reflected rotor inertia, an estimate), joint damping 0.01 N·m·s/rad, frictionloss 0.005 N·m. The
    5.2 rad/s speed limit and the optional deadband are applied by the servo model in the `sim` crate
    (robots/robonova/robonova.toml), which slews each setpoint at most 5.2 rad/s.
  - joint ranges: within the servo's travel, units 10..190 = 100 ± 90° around the model's zero (the
    export table robots/robonova/servos.toml maps unit 100 to the model's zero: straight legs, arms
    hanging), intersected with the mechanical limits; so the knee bends at most 90° (1.5708 rad), as
    the real robot's does. (Before 2026-12-13's servo-travel ranges the knee allowed 2.3 rad and the hip pitch 1.9 rad, and
    the learned walks used knee angles the real servo cannot reach.) ........ ROBOTS.md
  - soles: rubber on a hard floor, sliding friction 0.9, torsional 0.005, rolling 0.0001 (typical
    rubber-on-wood/linoleum values).
  - contacts: solref 0.004 s (stiffer than MuJoCo's default 0.02 s, which lets a 1.3 kg robot sink
    visibly); self-collisions are off (contype/conaffinity), the robot collides with the floor only.
-->
<mujoco model="robonova">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <default>
    <geom solref="0.004 1" friction="0.9 0.005 0.0001" contype="1" conaffinity="0" rgba="0.25 0.3 0.35 1"/>
    <joint damping="0.01" armature="0.0005" frictionloss="0.005"/>
    <position kp="8" kv="0.06" forcerange="-0.9 0.9"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="20 20 0.1" contype="1" conaffinity="1" rgba="0.8 0.8 0.8 1"/>
    <body name="torso" pos="0 0 0.225">
      <freejoint name="root"/>
      <geom name="torso" type="box" size="0.03 0.055 0.045" mass="0.38" rgba="0.1 0.1 0.12 1"/>
      <geom name="head" type="box" pos="0 0 0.065" size="0.02 0.02 0.02" mass="0.04"/>
      <site name="imu" pos="0 0 0"/>
      <!-- left leg -->
      <body name="l_hip" pos="0 0.027 -0.05">
        <joint name="l_hip_roll" axis="1 0 0" range="-0.8 0.8"/>
        <geom type="box" pos="0 0 -0.0075" size="0.02 0.012 0.0075" mass="0.05"/>
        <body name="l_thigh" pos="0 0 -0.015">
          <joint name="l_hip_pitch" axis="0 1 0" range="-1.5708 0.8"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.065" size="0.017" mass="0.09"/>
          <body name="l_shank" pos="0 0 -0.065">
            <joint name="l_knee" axis="0 1 0" range="-0.1 1.5708"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.065" size="0.016" mass="0.07"/>
            <body name="l_ankle" pos="0 0 -0.065">
              <joint name="l_ankle_pitch" axis="0 1 0" range="-1.5708 1.5708"/>
              <geom type="box" size="0.012 0.012 0.008" mass="0.05"/>
              <body name="l_foot" pos="0 0 0">
                <joint name="l_ankle_roll" axis="1 0 0" range="-0.8 0.8"/>
                <geom name="l_sole" type="box" pos="0.01 0.004 -0.025" size="0.05 0.03 0.005" mass="0.04" rgba="0.6 0.1 0.1 1"/>
                <site name="l_sole" pos="0.01 0.004 -0.03"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <!-- right leg -->
      <body name="r_hip" pos="0 -0.027 -0.05">
        <joint name="r_hip_roll" axis="1 0 0" range="-0.8 0.8"/>
        <geom type="box" pos="0 0 -0.0075" size="0.02 0.012 0.0075" mass="0.05"/>
        <body name="r_thigh" pos="0 0 -0.015">
          <joint name="r_hip_pitch" axis="0 1 0" range="-1.5708 0.8"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.065" size="0.017" mass="0.09"/>
          <body name="r_shank" pos="0 0 -0.065">
            <joint name="r_knee" axis="0 1 0" range="-0.1 1.5708"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.065" size="0.016" mass="0.07"/>
            <body name="r_ankle" pos="0 0 -0.065">
              <joint name="r_ankle_pitch" axis="0 1 0" range="-1.5708 1.5708"/>
              <geom type="box" size="0.012 0.012 0.008" mass="0.05"/>
              <body name="r_foot" pos="0 0 0">
                <joint name="r_ankle_roll" axis="1 0 0" range="-0.8 0.8"/>
                <geom name="r_sole" type="box" pos="0.01 -0.004 -0.025" size="0.05 0.03 0.005" mass="0.04" rgba="0.6 0.1 0.1 1"/>
                <site name="r_sole" pos="0.01 -0.004 -0.03"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <!-- left arm -->
      <body name="l_shoulder" pos="0 0.075 0.03">
        <joint name="l_shoulder_pitch" axis="0 1 0" range="-1.5708 1.5708"/>
        <geom type="box" size="0.012 0.01 0.012" mass="0.05"/>
        <body name="l_upper_arm" pos="0 0.012 0">
          <joint name="l_shoulder_roll" axis="1 0 0" range="-0.2 1.5708"/>
          <geom type="capsule" fromto="0 0 -0.005 0 0 -0.06" size="0.013" mass="0.05"/>
          <body name="l_forearm" pos="0 0 -0.065">
            <joint name="l_elbow" axis="0 1 0" range="-1.5708 0.2"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.055" size="0.012" mass="0.04"/>
          </body>
        </body>
      </body>
      <!-- right arm -->
      <body name="r_shoulder" pos="0 -0.075 0.03">
        <joint name="r_shoulder_pitch" axis="0 1 0" range="-1.5708 1.5708"/>
        <geom type="box" size="0.012 0.01 0.012" mass="0.05"/>
        <body name="r_upper_arm" pos="0 -0.012 0">
          <joint name="r_shoulder_roll" axis="1 0 0" range="-1.5708 0.2"/>
          <geom type="capsule" fromto="0 0 -0.005 0 0 -0.06" size="0.013" mass="0.05"/>
          <body name="r_forearm" pos="0 0 -0.065">
            <joint name="r_elbow" axis="0 1 0" range="-1.5708 0.2"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.055" size="0.012" mass="0.04"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="l_hip_roll" joint="l_hip_roll" ctrlrange="-0.8 0.8"/>
    <position name="l_hip_pitch" joint="l_hip_pitch" ctrlrange="-1.5708 0.8"/>
    <position name="l_knee" joint="l_knee" ctrlrange="-0.1 1.5708"/>
    <position name="l_ankle_pitch" joint="l_ankle_pitch" ctrlrange="-1.5708 1.5708"/>
    <position name="l_ankle_roll" joint="l_ankle_roll" ctrlrange="-0.8 0.8"/>
    <position name="r_hip_roll" joint="r_hip_roll" ctrlrange="-0.8 0.8"/>
    <position name="r_hip_pitch" joint="r_hip_pitch" ctrlrange="-1.5708 0.8"/>
    <position name="r_knee" joint="r_knee" ctrlrange="-0.1 1.5708"/>
    <position name="r_ankle_pitch" joint="r_ankle_pitch" ctrlrange="-1.5708 1.5708"/>
    <position name="r_ankle_roll" joint="r_ankle_roll" ctrlrange="-0.8 0.8"/>
    <position name="l_shoulder_pitch" joint="l_shoulder_pitch" ctrlrange="-1.5708 1.5708"/>
    <position name="l_shoulder_roll" joint="l_shoulder_roll" ctrlrange="-0.2 1.5708"/>
    <position name="l_elbow" joint="l_elbow" ctrlrange="-1.5708 0.2"/>
    <position name="r_shoulder_pitch" joint="r_shoulder_pitch" ctrlrange="-1.5708 1.5708"/>
    <position name="r_shoulder_roll" joint="r_shoulder_roll" ctrlrange="-1.5708 0.2"/>
    <position name="r_elbow" joint="r_elbow" ctrlrange="-1.5708 0.2"/>
  </actuator>
</mujoco>
