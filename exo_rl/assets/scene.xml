<!--
  Scene of the exo_rl model: the wearer + exoskeleton (exo_leg.xml), a floor, a light and a
  camera. exo_rl.sim.builder.build_spec writes the physics options, the contact parameters and, in
  treadmill mode, the floor's surface velocity (the belt) from the configuration.
-->
<mujoco model="exo_rl_scene">
  <include file="exo_leg.xml"/>

  <option timestep="0.002" integrator="implicitfast" solver="Newton" cone="elliptic">
    <flag autoreset="disable"/>
  </option>

  <visual>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.5 0.5 0.5"/>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <asset>
    <texture name="floor_texture" type="2d" builtin="checker" rgb1="0.3 0.35 0.4"
        rgb2="0.2 0.25 0.3" width="300" height="300"/>
    <material name="floor_material" texture="floor_texture" texrepeat="10 10" reflectance="0.1"/>
  </asset>

  <worldbody>
    <light name="key_light" pos="0 -2 4" dir="0 0.4 -1" directional="true"/>
    <camera name="side_view" mode="trackcom" pos="0.3 -3.2 1.0" xyaxes="1 0 0 0 0 1"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor_material" contype="0"
        conaffinity="1" condim="3"/>
  </worldbody>

  <sensor>
    <!-- How many contacts a foot's geoms have with the floor (the observation's foot contact:
         > 0 is on the floor), computed in mj_forward with the contact list. -->
    <contact name="left_foot_floor_contact" body1="left_foot" geom2="floor" data="found" num="1"/>
    <contact name="right_foot_floor_contact" body1="right_foot" geom2="floor" data="found" num="1"/>
  </sensor>
</mujoco>
