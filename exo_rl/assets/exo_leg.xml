<!--
  Wearer + hip-knee exoskeleton, sagittal plane (exo_rl). See README.md beside this file.

  A TEMPLATE: exo_rl.sim.builder.build_spec writes every physical parameter (segment lengths, masses,
  centres of mass, inertias, joint ranges, ankle spring-damper, actuator gains and limits) from
  the configuration before compiling. The numbers below are placeholders for a 1.70 m wearer,
  kept only so that the file loads and shows the structure; geometry radii are for looks.

  Frames: x anterior (walking direction), y to the wearer's left, z up. Every hinge turns about
  the y axis and its angle is the clinical one: hip flexion (axis 0 -1 0) swings the thigh
  forward, knee flexion (axis 0 1 0) swings the shank back, ankle dorsiflexion (axis 0 -1 0)
  lifts the toes.
-->
<mujoco model="exo_leg">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>

  <default>
    <default class="exo_leg">
      <joint type="hinge" axis="0 -1 0" limited="true" damping="0" armature="0" frictionloss="0"/>
      <site group="4" size="0.01" rgba="0.9 0.2 0.2 1"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2"/>
        <default class="human">
          <geom rgba="0.85 0.68 0.55 1"/>
        </default>
        <default class="exo">
          <geom rgba="0.55 0.6 0.68 1"/>
        </default>
      </default>
      <default class="collision">
        <geom type="sphere" group="3" contype="1" conaffinity="0" condim="3" rgba="0.2 0.6 0.2 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="pelvis" childclass="exo_leg" pos="0 0 0.89">
      <joint name="pelvis_tx" type="slide" axis="1 0 0" limited="false"/>
      <joint name="pelvis_tz" type="slide" axis="0 0 1" limited="false"/>
      <inertial pos="0 0 0.3" mass="48" diaginertia="1 1 1"/>
      <geom name="pelvis_visual" class="human" type="box" pos="0 0 0.08" size="0.09 0.16 0.1"/>
      <geom name="exo_waist_frame" class="exo" type="box" pos="-0.1 0 0.05" size="0.02 0.2 0.05"/>
      <geom name="exo_right_hip_motor" class="exo" type="cylinder" pos="0 -0.2 0" size="0.05 0.03"
          zaxis="0 1 0"/>
      <geom name="exo_left_hip_motor" class="exo" type="cylinder" pos="0 0.2 0" size="0.05 0.03"
          zaxis="0 1 0"/>

      <body name="right_thigh" pos="0 -0.09 0">
        <joint name="right_hip_flexion" range="-0.5236 2.0944"/>
        <inertial pos="0 0 -0.17" mass="12" diaginertia="0.2 0.2 0.2"/>
        <site name="right_hip"/>
        <geom name="right_thigh_visual" class="human" type="capsule" size="0.06"
            fromto="0 0 0 0 0 -0.41"/>
        <geom name="exo_right_thigh_link" class="exo" type="capsule" size="0.015"
            fromto="0 -0.08 0 0 -0.08 -0.41"/>
        <geom name="exo_right_knee_motor" class="exo" type="cylinder" size="0.04 0.025"
            pos="0 -0.11 -0.41" zaxis="0 1 0"/>

        <body name="right_shank" pos="0 0 -0.41">
          <joint name="right_knee_flexion" axis="0 1 0" range="0 2.0944"/>
          <inertial pos="0 0 -0.19" mass="4.5" diaginertia="0.08 0.08 0.08"/>
          <site name="right_knee"/>
          <geom name="right_shank_visual" class="human" type="capsule" size="0.045"
              fromto="0 0 0 0 0 -0.42"/>
          <geom name="exo_right_shank_link" class="exo" type="capsule" size="0.015"
              fromto="0 -0.065 0 0 -0.065 -0.42"/>

          <body name="right_foot" pos="0 0 -0.42">
            <joint name="right_ankle_dorsiflexion" range="-0.349 0.785"/>
            <inertial pos="0.05 0 -0.04" mass="1.5" diaginertia="0.006 0.006 0.006"/>
            <site name="right_ankle"/>
            <site name="right_sole" pos="0 0 -0.066"/>
            <site name="right_heel" pos="-0.046 0 -0.066"/>
            <site name="right_toe" pos="0.21 0 -0.066"/>
            <geom name="right_foot_visual" class="human" type="box" size="0.12 0.045 0.025"
                pos="0.08 0 -0.035"/>
            <geom name="exo_right_foot_plate" class="exo" type="box" size="0.125 0.055 0.006"
                pos="0.08 0 -0.06"/>
            <geom name="right_heel_contact" class="collision" size="0.02" pos="-0.026 0 -0.046"/>
            <geom name="right_toe_contact" class="collision" size="0.02" pos="0.19 0 -0.046"/>
          </body>
        </body>
      </body>

      <body name="left_thigh" pos="0 0.09 0">
        <joint name="left_hip_flexion" range="-0.5236 2.0944"/>
        <inertial pos="0 0 -0.17" mass="12" diaginertia="0.2 0.2 0.2"/>
        <site name="left_hip"/>
        <geom name="left_thigh_visual" class="human" type="capsule" size="0.06"
            fromto="0 0 0 0 0 -0.41"/>
        <geom name="exo_left_thigh_link" class="exo" type="capsule" size="0.015"
            fromto="0 0.08 0 0 0.08 -0.41"/>
        <geom name="exo_left_knee_motor" class="exo" type="cylinder" size="0.04 0.025"
            pos="0 0.11 -0.41" zaxis="0 1 0"/>

        <body name="left_shank" pos="0 0 -0.41">
          <joint name="left_knee_flexion" axis="0 1 0" range="0 2.0944"/>
          <inertial pos="0 0 -0.19" mass="4.5" diaginertia="0.08 0.08 0.08"/>
          <site name="left_knee"/>
          <geom name="left_shank_visual" class="human" type="capsule" size="0.045"
              fromto="0 0 0 0 0 -0.42"/>
          <geom name="exo_left_shank_link" class="exo" type="capsule" size="0.015"
              fromto="0 0.065 0 0 0.065 -0.42"/>

          <body name="left_foot" pos="0 0 -0.42">
            <joint name="left_ankle_dorsiflexion" range="-0.349 0.785"/>
            <inertial pos="0.05 0 -0.04" mass="1.5" diaginertia="0.006 0.006 0.006"/>
            <site name="left_ankle"/>
            <site name="left_sole" pos="0 0 -0.066"/>
            <site name="left_heel" pos="-0.046 0 -0.066"/>
            <site name="left_toe" pos="0.21 0 -0.066"/>
            <geom name="left_foot_visual" class="human" type="box" size="0.12 0.045 0.025"
                pos="0.08 0 -0.035"/>
            <geom name="exo_left_foot_plate" class="exo" type="box" size="0.125 0.055 0.006"
                pos="0.08 0 -0.06"/>
            <geom name="left_heel_contact" class="collision" size="0.02" pos="-0.026 0 -0.046"/>
            <geom name="left_toe_contact" class="collision" size="0.02" pos="0.19 0 -0.046"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Gains, gears and ranges are written by the builder (see README.md). -->
  <actuator>
    <motor name="exo_right_hip_flexion" class="exo" joint="right_hip_flexion"/>
    <motor name="exo_right_knee_flexion" class="exo" joint="right_knee_flexion"/>
    <motor name="exo_left_hip_flexion" class="exo" joint="left_hip_flexion"/>
    <motor name="exo_left_knee_flexion" class="exo" joint="left_knee_flexion"/>

    <position name="human_right_hip_flexion" class="human" joint="right_hip_flexion" kp="1"/>
    <position name="human_right_knee_flexion" class="human" joint="right_knee_flexion" kp="1"/>
    <position name="human_right_ankle_dorsiflexion" class="human"
        joint="right_ankle_dorsiflexion" kp="1"/>
    <position name="human_left_hip_flexion" class="human" joint="left_hip_flexion" kp="1"/>
    <position name="human_left_knee_flexion" class="human" joint="left_knee_flexion" kp="1"/>
    <position name="human_left_ankle_dorsiflexion" class="human"
        joint="left_ankle_dorsiflexion" kp="1"/>

    <motor name="reflex_right_hip_flexion" class="human" joint="right_hip_flexion"/>
    <motor name="reflex_right_knee_flexion" class="human" joint="right_knee_flexion"/>
    <motor name="reflex_right_ankle_dorsiflexion" class="human" joint="right_ankle_dorsiflexion"/>
    <motor name="reflex_left_hip_flexion" class="human" joint="left_hip_flexion"/>
    <motor name="reflex_left_knee_flexion" class="human" joint="left_knee_flexion"/>
    <motor name="reflex_left_ankle_dorsiflexion" class="human" joint="left_ankle_dorsiflexion"/>
  </actuator>
</mujoco>
