<!-- A simple 3D biped for docs/bring-your-own-biped.md: a ~50 kg pelvis on two 5-joint legs
     (hip yaw, roll and pitch, knee, ankle pitch), no closed chains, no springs. Written like
     a vendor's model: it has its own floor, no standing keyframe, and unnamed foot geoms;
     robot.toml says what cascade needs beyond it. -->
<mujoco model="simple_biped">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" integrator="Euler" solver="Newton" iterations="50" cone="elliptic"/>
  <visual><global offwidth="1280" offheight="720"/></visual>
  <default>
    <geom contype="0" conaffinity="0" rgba="0.55 0.6 0.7 1"/>
    <joint damping="1" armature="0.05" limited="true"/>
    <motor ctrllimited="true"/>
    <default class="visual"><geom contype="0" conaffinity="0" group="1" rgba="0.9 0.5 0.2 1"/></default>
    <default class="sole"><geom type="box" size="0.11 0.05 0.02" conaffinity="1" friction="1 0.005 0.0001" rgba="0.2 0.2 0.2 1"/></default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="10 10 0.1" contype="1" conaffinity="1" rgba="0.8 0.8 0.8 1"/>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <body name="pelvis" pos="0 0 1">
      <freejoint name="root"/>
      <inertial pos="0 0 0.12" mass="28" diaginertia="0.9 0.8 0.45"/>
      <geom type="box" size="0.12 0.17 0.2" pos="0 0 0.14"/>
      <site name="imu" pos="0 0 0"/>
      <body name="left_hip_yaw_link" pos="0 0.12 -0.08">
        <joint name="left_hip_yaw" axis="0 0 1" range="-0.6 0.6"/>
        <inertial pos="0 0 -0.03" mass="1" diaginertia="0.002 0.002 0.002"/>
        <body name="left_hip_roll_link" pos="0 0 -0.06">
          <joint name="left_hip_roll" axis="1 0 0" range="-0.5 0.6"/>
          <inertial pos="0 0 0" mass="1" diaginertia="0.002 0.002 0.002"/>
          <body name="left_thigh" pos="0 0 0">
            <joint name="left_hip_pitch" axis="0 -1 0" range="-0.8 1.6"/>
            <inertial pos="0 0 -0.18" mass="5" diaginertia="0.08 0.08 0.01"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.42" size="0.05"/>
            <body name="left_shin" pos="0 0 -0.42">
              <joint name="left_knee" axis="0 1 0" range="0 2.4"/>
              <inertial pos="0 0 -0.18" mass="3.5" diaginertia="0.05 0.05 0.005"/>
              <geom type="capsule" fromto="0 0 0 0 0 -0.42" size="0.04"/>
              <body name="left_foot" pos="0 0 -0.42">
                <joint name="left_ankle" axis="0 -1 0" range="-1 1"/>
                <inertial pos="0.02 0 -0.03" mass="1" diaginertia="0.003 0.004 0.004"/>
                <geom class="sole" pos="0.02 0 -0.04"/>
                <site name="left_sole" pos="0.02 0 -0.06"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_yaw_link" pos="0 -0.12 -0.08">
        <joint name="right_hip_yaw" axis="0 0 1" range="-0.6 0.6"/>
        <inertial pos="0 0 -0.03" mass="1" diaginertia="0.002 0.002 0.002"/>
        <body name="right_hip_roll_link" pos="0 0 -0.06">
          <joint name="right_hip_roll" axis="1 0 0" range="-0.6 0.5"/>
          <inertial pos="0 0 0" mass="1" diaginertia="0.002 0.002 0.002"/>
          <body name="right_thigh" pos="0 0 0">
            <joint name="right_hip_pitch" axis="0 -1 0" range="-0.8 1.6"/>
            <inertial pos="0 0 -0.18" mass="5" diaginertia="0.08 0.08 0.01"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.42" size="0.05"/>
            <body name="right_shin" pos="0 0 -0.42">
              <joint name="right_knee" axis="0 1 0" range="0 2.4"/>
              <inertial pos="0 0 -0.18" mass="3.5" diaginertia="0.05 0.05 0.005"/>
              <geom type="capsule" fromto="0 0 0 0 0 -0.42" size="0.04"/>
              <body name="right_foot" pos="0 0 -0.42">
                <joint name="right_ankle" axis="0 -1 0" range="-1 1"/>
                <inertial pos="0.02 0 -0.03" mass="1" diaginertia="0.003 0.004 0.004"/>
                <geom class="sole" pos="0.02 0 -0.04"/>
                <site name="right_sole" pos="0.02 0 -0.06"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="left_hip_yaw" joint="left_hip_yaw" ctrlrange="-80 80"/>
    <motor name="left_hip_roll" joint="left_hip_roll" ctrlrange="-150 150"/>
    <motor name="left_hip_pitch" joint="left_hip_pitch" ctrlrange="-200 200"/>
    <motor name="left_knee" joint="left_knee" ctrlrange="-200 200"/>
    <motor name="left_ankle" joint="left_ankle" ctrlrange="-80 80"/>
    <motor name="right_hip_yaw" joint="right_hip_yaw" ctrlrange="-80 80"/>
    <motor name="right_hip_roll" joint="right_hip_roll" ctrlrange="-150 150"/>
    <motor name="right_hip_pitch" joint="right_hip_pitch" ctrlrange="-200 200"/>
    <motor name="right_knee" joint="right_knee" ctrlrange="-200 200"/>
    <motor name="right_ankle" joint="right_ankle" ctrlrange="-80 80"/>
  </actuator>
</mujoco>
