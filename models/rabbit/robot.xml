<!-- RABBIT, the planar five-link biped (torso, two femurs, two tibias, point feet).
     Inertial parameters: set A of the project's figures file (Westervelt-Grizzle book /
     identified RABBIT: torso 12 kg, femur 6.8 kg, tibia 3.2 kg; 32 kg in all). Only the
     pitch-axis inertias are published; the other two axes are chosen as for a slender rod.
     Armature 0.83 kg m^2 = gear 50^2 x rotor 3.32e-4. The torque bound (100 N m) is the
     published optimisation bound; no motor limit is published.
     Conventions: hips and knees turn about -y, so a positive hip angle swings the leg
     forward and a bent knee is negative (as on Cassie); torso pitch is about +y
     (positive leans forward). The root's slide and hinge joints keep it in the x-z plane,
     as the boom does on the real robot. -->
<mujoco model="rabbit">
  <compiler angle="radian" autolimits="true"/>
  <!-- Elliptic friction cones with impratio 10: stiff friction, so standing feet do not creep. -->
  <option timestep="0.0005" iterations="50" solver="Newton" cone="elliptic" impratio="10"/>
  <size nuser_geom="0"/>
  <visual>
    <global offwidth="1280" offheight="720"/>
    <quality shadowsize="2048"/>
  </visual>
  <asset>
    <material name="torso" rgba="0.55 0.6 0.7 1"/>
    <material name="left" rgba="0.85 0.45 0.2 1"/>
    <material name="right" rgba="0.25 0.5 0.8 1"/>
  </asset>
  <default>
    <joint damping="0.5" armature="0.83" limited="true" solreflimit="0.005 1"/>
    <geom contype="0" conaffinity="1" condim="3" group="0" friction="1 0.005 0.0001"/>
    <!-- Gear 50 as on the robot: ctrl is motor-side torque (like Cassie and Digit), so the
         torque penalty r_u weighs motor torques. 2 N m x 50 = the 100 N m joint bound. -->
    <motor ctrlrange="-2 2"/>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1" mass="0"/>
    </default>
  </default>
  <worldbody>
    
    <body name="torso" pos="0 0 0.76">
      <joint name="root_x" type="slide" axis="1 0 0" limited="false" armature="0" damping="0"/>
      <joint name="root_z" type="slide" axis="0 0 1" limited="false" armature="0" damping="0"/>
      <joint name="root_pitch" type="hinge" axis="0 1 0" limited="false" armature="0" damping="0"/>
      <inertial pos="0 0 0.24" mass="12" diaginertia="1.33 1.33 0.05"/>
      <geom name="torso" type="capsule" fromto="0 0 0.04 0 0 0.63" size="0.05" material="torso"/>
      <geom class="visual" type="box" pos="0 0 0.0" size="0.03 0.09 0.03" material="torso"/>
      <site name="imu" pos="0 0 0"/>
      <body name="left_femur" pos="0 0.06 0">
        <joint name="left_hip" axis="0 -1 0" range="-1.2 1.6"/>
        <inertial pos="0 0 -0.11" mass="6.8" diaginertia="0.47 0.47 0.01"/>
        <geom name="left_femur" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.035" material="left"/>
        <body name="left_tibia" pos="0 0 -0.4">
          <joint name="left_knee" axis="0 -1 0" range="-2.2 0"/>
          <inertial pos="0 0 -0.24" mass="3.2" diaginertia="0.2 0.2 0.005"/>
          <geom name="left_tibia" type="capsule" fromto="0 0 0 0 0 -0.37" size="0.025" material="left"/>
          <geom name="left_foot" type="sphere" pos="0 0 -0.39" size="0.01" material="left"/>
          <site name="left_foot_mid" pos="0 0 -0.4"/>
        </body>
      </body>
      <body name="right_femur" pos="0 -0.06 0">
        <joint name="right_hip" axis="0 -1 0" range="-1.2 1.6"/>
        <inertial pos="0 0 -0.11" mass="6.8" diaginertia="0.47 0.47 0.01"/>
        <geom name="right_femur" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.035" material="right"/>
        <body name="right_tibia" pos="0 0 -0.4">
          <joint name="right_knee" axis="0 -1 0" range="-2.2 0"/>
          <inertial pos="0 0 -0.24" mass="3.2" diaginertia="0.2 0.2 0.005"/>
          <geom name="right_tibia" type="capsule" fromto="0 0 0 0 0 -0.37" size="0.025" material="right"/>
          <geom name="right_foot" type="sphere" pos="0 0 -0.39" size="0.01" material="right"/>
          <site name="right_foot_mid" pos="0 0 -0.4"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="left_hip" joint="left_hip" gear="50"/>
    <motor name="left_knee" joint="left_knee" gear="50"/>
    <motor name="right_hip" joint="right_hip" gear="50"/>
    <motor name="right_knee" joint="right_knee" gear="50"/>
  </actuator>
  <keyframe>
    <!-- Double support, feet 0.3 m apart, hips 0.76 m high, knees bent 0.5 rad. -->
    <key name="stand" qpos="0 0 0  0.44722 -0.50471  0.05749 -0.50471"/>
  </keyframe>
</mujoco>
