<!--
  SimSpark-style Nao for tfswalk, built from ../shared/paper/ROBOTS.md (the RoboCup 3D simulator's
  Nao body table, the paper's second domain). Figures and their sources:
  * Bodies, offsets, masses and box sizes: ROBOTS.md's SimSpark table, total 4.6071 kg. SimSpark's
    frames have y forward and x to the right; this file uses MuJoCo's x forward, y left, z up, so a
    SimSpark offset (x, y, z) is written (y, -x, z) and a box a x b x c is written b x a x c.
  * Bodies sit at their joints: the hip yaw-pitch, hip roll and hip pitch axes meet at hip1
    (torso + (-0.01, +-0.055, -0.115)); the knee is 0.12 m below the hip, the ankle 0.10 m below the
    knee, the sole 0.05 m below the ankle (ROBOTS.md's "hip-pitch axis to knee 0.12 m, knee to ankle
    0.10 m, ankle to sole 0.05 m"); geoms are offset so their centres fall where the table puts the
    bodies. Standing on straight legs the torso centre is 0.385 m above the floor.
  * Joints and ranges: ROBOTS.md's joint table in degrees. Pitch axes point to the robot's left (+Y)
    where SimSpark's point right, so pitch ranges are negated and swapped (hip pitch -25..100 becomes
    -100..25, knee -130..1 becomes -1..130, ankle pitch -45..75 becomes -75..45); roll axes point
    forward in both, so roll ranges keep their signs. The hip yaw-pitch axes are SimSpark's,
    left (-0.7071, 0, -0.7071) and right (-0.7071, 0, +0.7071), i.e. (0, 0.7071, -+0.7071) here. At zero the arms point forward, as in
    SimSpark; the robot file rests the shoulders at +90 deg (arms down).
  * Actuation: SimSpark's hinges take velocity commands; every 20 ms the agent's position loop (the
    `velocity_loop` servo in nao.toml, gain 12 1/s, one cycle of command delay, as measured in
    SimSpark: data/simspark/) turns a target into a velocity clamped to 6.1395 rad/s, and each hinge
    is an ODE velocity motor of 10 N*m: torque `motor` actuators here, driven by tfswalk at every
    physics step with the torque that reaches the commanded velocity (sim::servo::VelocityMotors).
  * Contact: box soles of friction 2 with torsional friction 0.5 (condim 4) and a soft contact
    (solref 0.03 s), chosen so the paper's CM walk behaves as it does in SimSpark (docs/models.md:
    SimSpark's mu = infinity with force-dependent slip has no MuJoCo equivalent); self-collisions
    are off (SimSpark's Nao does not collide with itself), the robot collides with the floor only.
    Head: sphere r 0.065 (SimSpark's head geometry; not in ROBOTS.md's table, so marked here as an
    assumption).
-->

<mujoco model="nao">
  <compiler angle="radian"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <default>
    <geom solref="0.03 1" friction="0.8 0.005 0.0001" contype="1" conaffinity="0" rgba="0.85 0.85 0.9 1"/>
    <joint damping="0.05" armature="0.005" frictionloss="0.01"/>
    <motor ctrlrange="-10 10"/>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="40 40 0.1" contype="1" conaffinity="1" rgba="0.6 0.8 0.6 1"/>
    <body name="torso" pos="0 0 0.385">
    <freejoint name="root"/>
    <geom name="torso" type="box" size="0.05 0.05 0.09" mass="1.2171"/>
    <site name="imu"/>
    <body name="neck" pos="0 0 0.09">
      <joint name="neck_yaw" axis="0 0 1" range="-2.0944 2.0944"/>
      <geom name="neck" type="sphere" size="0.01" mass="0.05" contype="0"/>
      <body name="head" pos="0 0 0.065">
        <joint name="neck_pitch" axis="0 1 0" range="-0.7854 0.7854"/>
        <geom name="head" type="sphere" size="0.065" mass="0.35"/>
      </body>
    </body>

    <body name="l_shoulder" pos="0 0.098 0.075">
      <joint name="l_shoulder_pitch" axis="0 1 0" range="-2.0944 2.0944"/>
      <geom name="l_shoulder" type="sphere" size="0.01" mass="0.07" contype="0"/>
      <body name="l_upper_arm">
        <joint name="l_shoulder_yaw" axis="0 0 1" range="-0.0175 1.6581"/>
        <geom name="l_upper_arm" type="box" pos="0.02 0.01 0" size="0.04 0.035 0.03" mass="0.15"/>
        <body name="l_elbow" pos="0.09 0 0.009">
          <joint name="l_arm_roll" axis="1 0 0" range="-2.0944 2.0944"/>
          <geom name="l_elbow" type="sphere" size="0.01" mass="0.035" contype="0"/>
          <body name="l_lower_arm">
            <joint name="l_elbow_yaw" axis="0 0 1" range="-1.5708 0.0175"/>
            <geom name="l_lower_arm" type="box" pos="0.05 0 0" size="0.055 0.025 0.025" mass="0.2"/>
          </body>
        </body>
      </body>
    </body>

    <body name="r_shoulder" pos="0 -0.098 0.075">
      <joint name="r_shoulder_pitch" axis="0 1 0" range="-2.0944 2.0944"/>
      <geom name="r_shoulder" type="sphere" size="0.01" mass="0.07" contype="0"/>
      <body name="r_upper_arm">
        <joint name="r_shoulder_yaw" axis="0 0 1" range="-1.6581 0.0175"/>
        <geom name="r_upper_arm" type="box" pos="0.02 -0.01 0" size="0.04 0.035 0.03" mass="0.15"/>
        <body name="r_elbow" pos="0.09 0 0.009">
          <joint name="r_arm_roll" axis="1 0 0" range="-2.0944 2.0944"/>
          <geom name="r_elbow" type="sphere" size="0.01" mass="0.035" contype="0"/>
          <body name="r_lower_arm">
            <joint name="r_elbow_yaw" axis="0 0 1" range="-0.0175 1.5708"/>
            <geom name="r_lower_arm" type="box" pos="0.05 0 0" size="0.055 0.025 0.025" mass="0.2"/>
          </body>
        </body>
      </body>
    </body>

    <body name="l_hip1" pos="-0.01 0.055 -0.115">
      <joint name="l_hip_yaw_pitch" axis="0 0.7071 -0.7071" range="-1.5708 0.0175"/>
      <geom name="l_hip1" type="sphere" size="0.01" mass="0.09" contype="0"/>
      <body name="l_hip2">
        <joint name="l_hip_roll" axis="1 0 0" range="-0.4363 0.7854"/>
        <geom name="l_hip2" type="sphere" size="0.01" mass="0.125" contype="0"/>
        <body name="l_thigh">
          <joint name="l_hip_pitch" axis="0 1 0" range="-1.7453 0.4363"/>
          <geom name="l_thigh" type="box" pos="0.01 0 -0.04" size="0.035 0.035 0.07" mass="0.275"/>
          <body name="l_shank" pos="0.005 0 -0.12">
            <joint name="l_knee" axis="0 1 0" range="-0.0175 2.2689"/>
            <geom name="l_shank" type="box" pos="0.01 0 -0.045" size="0.035 0.04 0.055" mass="0.225"/>
            <body name="l_ankle" pos="0 0 -0.1">
              <joint name="l_ankle_pitch" axis="0 1 0" range="-1.3090 0.7854"/>
              <geom name="l_ankle" type="sphere" size="0.01" mass="0.125" contype="0"/>
              <body name="l_foot">
                <joint name="l_ankle_roll" axis="1 0 0" range="-0.7854 0.4363"/>
                <geom name="l_foot" type="box" pos="0.03 0 -0.04" size="0.08 0.04 0.01" mass="0.2" friction="2 0.5 0.0001" condim="4"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    <body name="r_hip1" pos="-0.01 -0.055 -0.115">
      <joint name="r_hip_yaw_pitch" axis="0 0.7071 0.7071" range="-1.5708 0.0175"/>
      <geom name="r_hip1" type="sphere" size="0.01" mass="0.09" contype="0"/>
      <body name="r_hip2">
        <joint name="r_hip_roll" axis="1 0 0" range="-0.7854 0.4363"/>
        <geom name="r_hip2" type="sphere" size="0.01" mass="0.125" contype="0"/>
        <body name="r_thigh">
          <joint name="r_hip_pitch" axis="0 1 0" range="-1.7453 0.4363"/>
          <geom name="r_thigh" type="box" pos="0.01 0 -0.04" size="0.035 0.035 0.07" mass="0.275"/>
          <body name="r_shank" pos="0.005 0 -0.12">
            <joint name="r_knee" axis="0 1 0" range="-0.0175 2.2689"/>
            <geom name="r_shank" type="box" pos="0.01 0 -0.045" size="0.035 0.04 0.055" mass="0.225"/>
            <body name="r_ankle" pos="0 0 -0.1">
              <joint name="r_ankle_pitch" axis="0 1 0" range="-1.3090 0.7854"/>
              <geom name="r_ankle" type="sphere" size="0.01" mass="0.125" contype="0"/>
              <body name="r_foot">
                <joint name="r_ankle_roll" axis="1 0 0" range="-0.4363 0.7854"/>
                <geom name="r_foot" type="box" pos="0.03 0 -0.04" size="0.08 0.04 0.01" mass="0.2" friction="2 0.5 0.0001" condim="4"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    </body>
  </worldbody>
  <actuator>
    <motor name="he1" joint="neck_yaw"/>
    <motor name="he2" joint="neck_pitch"/>
    <motor name="lae1" joint="l_shoulder_pitch"/>
    <motor name="lae2" joint="l_shoulder_yaw"/>
    <motor name="lae3" joint="l_arm_roll"/>
    <motor name="lae4" joint="l_elbow_yaw"/>
    <motor name="rae1" joint="r_shoulder_pitch"/>
    <motor name="rae2" joint="r_shoulder_yaw"/>
    <motor name="rae3" joint="r_arm_roll"/>
    <motor name="rae4" joint="r_elbow_yaw"/>
    <motor name="lle1" joint="l_hip_yaw_pitch"/>
    <motor name="lle2" joint="l_hip_roll"/>
    <motor name="lle3" joint="l_hip_pitch"/>
    <motor name="lle4" joint="l_knee"/>
    <motor name="lle5" joint="l_ankle_pitch"/>
    <motor name="lle6" joint="l_ankle_roll"/>
    <motor name="rle1" joint="r_hip_yaw_pitch"/>
    <motor name="rle2" joint="r_hip_roll"/>
    <motor name="rle3" joint="r_hip_pitch"/>
    <motor name="rle4" joint="r_knee"/>
    <motor name="rle5" joint="r_ankle_pitch"/>
    <motor name="rle6" joint="r_ankle_roll"/>
  </actuator>
</mujoco>
