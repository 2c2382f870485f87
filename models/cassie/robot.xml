<!--
  Cassie biped (Agility Robotics), primitive-geom MJCF written from scratch for this project.

  Numbers come from the project's figures file (/work/shared/robots/figures.md, section 2 and
  Appendix A), which tabulates the Agility / OSU Cassie model lineage (osudrl cassie-mujoco-sim,
  mujoco_menagerie agility_cassie, osudrl roadrunner): body frames, masses, COMs, full inertias,
  joint ranges / refs / springs / damping / armature, gearing and torque limits, foot contact
  capsule and the standing keyframe. The right leg is the mirror of the left per section 2.1.
  Geometry of visual geoms (shapes, radii) is this file's own approximation; no meshes.

  Targets MuJoCo 2.2.2 (autolimits is explicit, no newer flags). No floor here: the project
  adds the terrain geom to <worldbody> at load time. Collision geoms (group 3) have
  contype 0 / conaffinity 1, so they only touch a terrain with contype 1 (no self-collision).
  All inertias are explicit (inertiafromgeom false): geoms carry no mass.
-->
<mujoco model="cassie">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <!-- Elliptic friction cones with impratio 10: stiff friction, so standing feet do not creep. -->
  <option timestep="0.0005" iterations="50" solver="Newton" cone="elliptic" impratio="10"/>

  <visual>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6" specular="0.1 0.1 0.1"/>
    <map znear="0.01"/>
    <global offwidth="1280" offheight="720"/>
    <quality shadowsize="2048"/>
  </visual>

  <asset>
    <material name="body_dark" rgba="0.20 0.20 0.22 1"/>
    <material name="body_grey" rgba="0.55 0.56 0.58 1"/>
    <material name="body_blue" rgba="0.15 0.30 0.55 1"/>
    <material name="rod" rgba="0.75 0.75 0.78 1"/>
    <material name="spring" rgba="0.80 0.45 0.10 1"/>
    <material name="foot" rgba="0.10 0.10 0.10 1"/>
    <material name="collision" rgba="0.30 0.60 0.30 0.4"/>
  </asset>

  <default>
    <default class="cassie">
      <joint damping="1"/>
      <geom contype="0" conaffinity="0" group="1" material="body_grey"/>
      <site group="4" size="0.01" rgba="1 0 0 1"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="1"/>
      </default>
      <default class="collision">
        <geom contype="0" conaffinity="1" condim="3" group="3" material="collision"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="pelvis" pos="0 0 1.01" childclass="cassie">
      <freejoint name="root"/>
      <inertial pos="0.05066 0.000346 0.02841" mass="10.33"
                fullinertia="0.085821 0.049222 0.08626 1.276e-05 -0.00016022 -0.000414"/>
      <geom name="pelvis_vis" class="visual" type="ellipsoid" size="0.15 0.12 0.13" pos="0.03 0 0.03" material="body_dark"/>
      <geom class="visual" type="capsule" size="0.07" fromto="-0.04 0.14 0.01 0.02 0.14 0.01" material="body_dark"/>
      <geom class="visual" type="capsule" size="0.07" fromto="-0.04 -0.14 0.01 0.02 -0.14 0.01" material="body_dark"/>
      <geom name="pelvis_col" class="collision" type="ellipsoid" size="0.15 0.12 0.13" pos="0.03 0 0.03"/>
      <geom name="pelvis_left_col" class="collision" type="capsule" size="0.095" fromto="-0.04 0.14 0.01 0.02 0.14 0.01"/>
      <geom name="pelvis_right_col" class="collision" type="capsule" size="0.095" fromto="-0.04 -0.14 0.01 0.02 -0.14 0.01"/>
      <site name="imu" pos="0.03155 0 -0.07996"/>

      <!-- ============================== LEFT LEG ============================== -->
      <body name="left_hip_roll" pos="0.021 0.135 0" xyaxes="0 0 -1 0 1 0">
        <inertial pos="-0.01793 0.0001 -0.04428" mass="1.82"
                  fullinertia="0.003431 0.003793 0.002135 -6.65e-07 -0.00084 3.99e-06"/>
        <joint name="left_hip_roll" type="hinge" axis="0 0 1" range="-0.2618 0.3927" armature="0.038125"/>
        <geom class="visual" type="cylinder" size="0.045 0.035" pos="0 0 0" material="body_blue"/>
        <geom class="visual" type="capsule" size="0.035" fromto="0 0 0 0 0 -0.07"/>
        <body name="left_hip_yaw" pos="0 0 -0.07" xyaxes="0 0 1 0 1 0">
          <inertial pos="0 -1e-05 -0.034277" mass="1.171"
                    fullinertia="0.002443 0.002803 0.000842 -4e-08 2.462e-07 -2.71e-08"/>
          <joint name="left_hip_yaw" type="hinge" axis="0 0 1" range="-0.3927 0.3927" armature="0.038125"/>
          <geom class="visual" type="capsule" size="0.04" fromto="0 0 0 0 0 -0.09" material="body_blue"/>
          <body name="left_hip_pitch" pos="0 0 -0.09" xyaxes="0 0 -1 1 0 0">
            <inertial pos="0.05946 5e-05 -0.03581" mass="5.52"
                      fullinertia="0.010898 0.029714 0.030257 -0.0002669 -5.721e-05 9.17e-06"/>
            <joint name="left_hip_pitch" type="hinge" axis="0 0 1" range="-0.8727 1.3963" armature="0.09344"/>
            <geom class="visual" type="capsule" size="0.07" fromto="0 0 -0.05 0.12 0 -0.05" material="body_dark"/>
            <geom class="visual" type="cylinder" size="0.05 0.03" pos="0 0 0" material="body_blue"/>
            <geom name="left_hip_pitch_col" class="collision" type="capsule" size="0.08" fromto="0 0 -0.05 0.12 0 -0.05"/>
            <!-- Achilles rod: ball-jointed at the hip-pitch link; its tip is pinned to the heel spring
                 by the equality "left_achilles" below (rod length 0.5012 m). -->
            <body name="left_achilles_rod" pos="0 0 0.045"
                  xyaxes="0.7922 -0.60599 -0.072096 0.60349 0.79547 -0.054922">
              <inertial pos="0.24719 0 0" mass="0.1567"
                        fullinertia="3.754e-06 0.004487 0.004488 -3.74e-08 -1.61e-08 0"/>
              <joint name="left_achilles_rod" type="ball" damping="0.01"/>
              <geom class="visual" type="capsule" size="0.008" fromto="0 0 0 0.5012 0 0" material="rod"/>
            </body>
            <body name="left_knee" pos="0.12 0 0.0045" xyaxes="0.70711 -0.70711 0 0.70711 0.70711 0">
              <inertial pos="0.023 0.03207 -0.002181" mass="0.7578"
                        fullinertia="0.001376 0.0010335 0.0021637 -0.00039744 -4.085e-05 -5.374e-05"/>
              <joint name="left_knee" type="hinge" axis="0 0 1" range="-2.8623 -0.6458" ref="-0.785398163" armature="0.09344"/>
              <geom class="visual" type="capsule" size="0.03" fromto="0 0 0 0.06068 0.04741 0" material="body_blue"/>
              <body name="left_knee_spring" pos="0.06068 0.08241 0">
                <inertial pos="0.0836 0.0034 0" mass="0.186"
                          fullinertia="5.215e-05 0.00041205 0.0003669 6.87e-06 0 0"/>
                <geom class="visual" type="box" size="0.08 0.004 0.015" pos="0.08 0.004 0" material="spring"/>
              </body>
              <body name="left_shin" pos="0.06068 0.04741 0">
                <inertial pos="0.18338 0.001169 0.0002123" mass="0.577"
                          fullinertia="0.00035939 0.014728 0.014707 -0.00020981 2.266e-05 -1.2e-07"/>
                <joint name="left_shin" type="hinge" axis="0 0 1" range="-0.3491 0.3491" stiffness="1500" damping="0.1"/>
                <geom class="visual" type="capsule" size="0.03" fromto="0 0 0 0.43476 0.02 0" material="body_dark"/>
                <geom name="left_shin_col0" class="collision" type="capsule" size="0.04" fromto="-0.06 0 0 0.17 -0.01 0"/>
                <geom name="left_shin_col1" class="collision" type="capsule" size="0.027" fromto="0.17 -0.023 0 0.38 0 0"/>
                <geom name="left_shin_col2" class="collision" type="capsule" size="0.025" fromto="-0.045 0.045 0 0.43476 0 0"/>
                <body name="left_tarsus" pos="0.43476 0.02 0" xyaxes="0.52992 0.84805 0 -0.84805 0.52992 0">
                  <inertial pos="0.11046 -0.03058 -0.00131" mass="0.782"
                            fullinertia="0.00039238 0.013595 0.013674 0.00023651 -4.987e-05 -4.82e-06"/>
                  <joint name="left_tarsus" type="hinge" axis="0 0 1" range="0.8727 2.9671" ref="1.01229097" damping="0.1"/>
                  <geom class="visual" type="capsule" size="0.025" fromto="0.01 -0.03059 0.00092 0.23 -0.04 0" material="body_dark"/>
                  <geom class="visual" type="capsule" size="0.018" fromto="0.208 -0.04 0 0.408 -0.04 0" material="body_dark"/>
                  <geom name="left_tarsus_col0" class="collision" type="capsule" size="0.028" fromto="0.01 -0.03059 0.00092 0.23 -0.04 0"/>
                  <geom name="left_tarsus_col1" class="collision" type="capsule" size="0.033" fromto="0.04 -0.07 0.00092 0.208 -0.04 0"/>
                  <geom name="left_tarsus_col2" class="collision" type="capsule" size="0.02" fromto="0.208 -0.04 0 0.43 -0.04 0"/>
                  <body name="left_heel_spring" pos="-0.01269 -0.03059 0.00092"
                        xyaxes="-0.91211 0.40829 0.036948 -0.40992 -0.90952 -0.068841">
                    <inertial pos="0.081 0.0022 0" mass="0.126"
                              fullinertia="2.959e-05 0.00022231 0.0002007 7.15e-06 -6e-07 1e-07"/>
                    <joint name="left_heel_spring" type="hinge" axis="0 0 1" stiffness="1250" damping="0"/>
                    <geom class="visual" type="box" size="0.065 0.005 0.012" pos="0.06 0 0" material="spring"/>
                  </body>
                  <!-- Toe four-bar: tarsus - foot crank - plantar rod - foot. The plantar rod tip is pinned
                       to the foot by the equality "left_plantar" below (rod length 0.35012 m). -->
                  <body name="left_foot_crank" pos="0.058 -0.034 0.02275">
                    <inertial pos="0.00493 2e-05 -0.00215" mass="0.1261"
                              fullinertia="2.6941e-05 4.9621e-05 6.3362e-05 -2.1e-09 -3.9623e-06 -1.09e-08"/>
                    <joint name="left_foot_crank" type="hinge" axis="0 0 1" range="-2.4435 -0.5236"/>
                    <geom class="visual" type="capsule" size="0.01" fromto="0 0 0 0.055 0 -0.00791" material="body_blue"/>
                    <body name="left_plantar_rod" pos="0.055 0 -0.00791">
                      <inertial pos="0.17792 0 0" mass="0.1186"
                                fullinertia="2.779e-06 0.001774 0.001775 -2.34e-08 -8.1e-09 0"/>
                      <joint name="left_plantar_rod" type="hinge" axis="0 0 1" damping="0"/>
                      <geom class="visual" type="capsule" size="0.008" fromto="0 0 0 0.35012 0 0" material="rod"/>
                    </body>
                  </body>
                  <body name="left_foot" pos="0.408 -0.04 0">
                    <inertial pos="0.00474 0.02748 -0.00014" mass="0.1498"
                              fullinertia="0.00017388 0.00016793 0.00033261 0.00011814 1.36e-06 -4e-07"/>
                    <joint name="left_toe" type="hinge" axis="0 0 1" range="-2.4435 -0.5236" armature="0.01225"/>
                    <geom class="visual" type="capsule" size="0.02" fromto="-0.052821 0.092622 0 0.069746 -0.010224 0" material="foot"/>
                    <geom class="visual" type="capsule" size="0.01" fromto="0 0 0 0.01762 0.05219 0" material="foot"/>
                    <geom name="left_foot" class="collision" type="capsule" size="0.02" fromto="-0.052821 0.092622 0 0.069746 -0.010224 0"/>
                    <site name="left_foot_mid" pos="0.01762 0.05219 0"/>
                    <site name="left_toe" pos="-0.052821 0.092622 0"/>
                    <site name="left_heel" pos="0.069746 -0.010224 0"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- ============================== RIGHT LEG (mirror of left) ============================== -->
      <body name="right_hip_roll" pos="0.021 -0.135 0" xyaxes="0 0 -1 0 1 0">
        <inertial pos="-0.01793 -0.0001 -0.04428" mass="1.82"
                  fullinertia="0.003431 0.003793 0.002135 6.65e-07 -0.00084 -3.99e-06"/>
        <joint name="right_hip_roll" type="hinge" axis="0 0 1" range="-0.3927 0.2618" armature="0.038125"/>
        <geom class="visual" type="cylinder" size="0.045 0.035" pos="0 0 0" material="body_blue"/>
        <geom class="visual" type="capsule" size="0.035" fromto="0 0 0 0 0 -0.07"/>
        <body name="right_hip_yaw" pos="0 0 -0.07" xyaxes="0 0 1 0 1 0">
          <inertial pos="0 1e-05 -0.034277" mass="1.171"
                    fullinertia="0.002443 0.002803 0.000842 4e-08 2.462e-07 2.71e-08"/>
          <joint name="right_hip_yaw" type="hinge" axis="0 0 1" range="-0.3927 0.3927" armature="0.038125"/>
          <geom class="visual" type="capsule" size="0.04" fromto="0 0 0 0 0 -0.09" material="body_blue"/>
          <body name="right_hip_pitch" pos="0 0 -0.09" xyaxes="0 0 -1 1 0 0">
            <inertial pos="0.05946 5e-05 0.03581" mass="5.52"
                      fullinertia="0.010898 0.029714 0.030257 -0.0002669 5.721e-05 -9.17e-06"/>
            <joint name="right_hip_pitch" type="hinge" axis="0 0 1" range="-0.8727 1.3963" armature="0.09344"/>
            <geom class="visual" type="capsule" size="0.07" fromto="0 0 0.05 0.12 0 0.05" material="body_dark"/>
            <geom class="visual" type="cylinder" size="0.05 0.03" pos="0 0 0" material="body_blue"/>
            <geom name="right_hip_pitch_col" class="collision" type="capsule" size="0.08" fromto="0 0 0.05 0.12 0 0.05"/>
            <!-- Achilles rod, pinned to the right heel spring by "right_achilles". -->
            <body name="right_achilles_rod" pos="0 0 -0.045"
                  xyaxes="0.7922 -0.60599 0.072096 0.60349 0.79547 0.054922">
              <inertial pos="0.24719 0 0" mass="0.1567"
                        fullinertia="3.754e-06 0.004487 0.004488 -3.74e-08 1.61e-08 0"/>
              <joint name="right_achilles_rod" type="ball" damping="0.01"/>
              <geom class="visual" type="capsule" size="0.008" fromto="0 0 0 0.5012 0 0" material="rod"/>
            </body>
            <body name="right_knee" pos="0.12 0 -0.0045" xyaxes="0.70711 -0.70711 0 0.70711 0.70711 0">
              <inertial pos="0.023 0.03207 0.002181" mass="0.7578"
                        fullinertia="0.001376 0.0010335 0.0021637 -0.00039744 4.085e-05 5.374e-05"/>
              <joint name="right_knee" type="hinge" axis="0 0 1" range="-2.8623 -0.6458" ref="-0.785398163" armature="0.09344"/>
              <geom class="visual" type="capsule" size="0.03" fromto="0 0 0 0.06068 0.04741 0" material="body_blue"/>
              <body name="right_knee_spring" pos="0.06068 0.08241 0">
                <inertial pos="0.0836 0.0034 0" mass="0.186"
                          fullinertia="5.215e-05 0.00041205 0.0003669 6.87e-06 0 0"/>
                <geom class="visual" type="box" size="0.08 0.004 0.015" pos="0.08 0.004 0" material="spring"/>
              </body>
              <body name="right_shin" pos="0.06068 0.04741 0">
                <inertial pos="0.18338 0.001169 -0.0002123" mass="0.577"
                          fullinertia="0.00035939 0.014728 0.014707 -0.00020981 -2.266e-05 1.2e-07"/>
                <joint name="right_shin" type="hinge" axis="0 0 1" range="-0.3491 0.3491" stiffness="1500" damping="0.1"/>
                <geom class="visual" type="capsule" size="0.03" fromto="0 0 0 0.43476 0.02 0" material="body_dark"/>
                <geom name="right_shin_col0" class="collision" type="capsule" size="0.04" fromto="-0.06 0 0 0.17 -0.01 0"/>
                <geom name="right_shin_col1" class="collision" type="capsule" size="0.027" fromto="0.17 -0.023 0 0.38 0 0"/>
                <geom name="right_shin_col2" class="collision" type="capsule" size="0.025" fromto="-0.045 0.045 0 0.43476 0 0"/>
                <body name="right_tarsus" pos="0.43476 0.02 0" xyaxes="0.52992 0.84805 0 -0.84805 0.52992 0">
                  <inertial pos="0.11046 -0.03058 0.00131" mass="0.782"
                            fullinertia="0.00039238 0.013595 0.013674 0.00023651 4.987e-05 4.82e-06"/>
                  <joint name="right_tarsus" type="hinge" axis="0 0 1" range="0.8727 2.9671" ref="1.01229097" damping="0.1"/>
                  <geom class="visual" type="capsule" size="0.025" fromto="0.01 -0.03059 -0.00092 0.23 -0.04 0" material="body_dark"/>
                  <geom class="visual" type="capsule" size="0.018" fromto="0.208 -0.04 0 0.408 -0.04 0" material="body_dark"/>
                  <geom name="right_tarsus_col0" class="collision" type="capsule" size="0.028" fromto="0.01 -0.03059 -0.00092 0.23 -0.04 0"/>
                  <geom name="right_tarsus_col1" class="collision" type="capsule" size="0.033" fromto="0.04 -0.07 -0.00092 0.208 -0.04 0"/>
                  <geom name="right_tarsus_col2" class="collision" type="capsule" size="0.02" fromto="0.208 -0.04 0 0.43 -0.04 0"/>
                  <body name="right_heel_spring" pos="-0.01269 -0.03059 -0.00092"
                        xyaxes="-0.91211 0.40829 -0.036948 -0.40992 -0.90952 0.068841">
                    <inertial pos="0.081 0.0022 0" mass="0.126"
                              fullinertia="2.959e-05 0.00022231 0.0002007 7.15e-06 6e-07 -1e-07"/>
                    <joint name="right_heel_spring" type="hinge" axis="0 0 1" stiffness="1250" damping="0"/>
                    <geom class="visual" type="box" size="0.065 0.005 0.012" pos="0.06 0 0" material="spring"/>
                  </body>
                  <!-- Right toe four-bar, closed by "right_plantar". -->
                  <body name="right_foot_crank" pos="0.058 -0.034 -0.02275">
                    <inertial pos="0.00493 2e-05 0.00215" mass="0.1261"
                              fullinertia="2.6941e-05 4.9621e-05 6.3362e-05 -2.1e-09 3.9623e-06 1.09e-08"/>
                    <joint name="right_foot_crank" type="hinge" axis="0 0 1" range="-2.4435 -0.5236"/>
                    <geom class="visual" type="capsule" size="0.01" fromto="0 0 0 0.055 0 0.00791" material="body_blue"/>
                    <body name="right_plantar_rod" pos="0.055 0 0.00791">
                      <inertial pos="0.17792 0 0" mass="0.1186"
                                fullinertia="2.779e-06 0.001774 0.001775 -2.34e-08 8.1e-09 0"/>
                      <joint name="right_plantar_rod" type="hinge" axis="0 0 1" damping="0"/>
                      <geom class="visual" type="capsule" size="0.008" fromto="0 0 0 0.35012 0 0" material="rod"/>
                    </body>
                  </body>
                  <body name="right_foot" pos="0.408 -0.04 0">
                    <inertial pos="0.00474 0.02748 0.00014" mass="0.1498"
                              fullinertia="0.00017388 0.00016793 0.00033261 0.00011814 -1.36e-06 4e-07"/>
                    <joint name="right_toe" type="hinge" axis="0 0 1" range="-2.4435 -0.5236" armature="0.01225"/>
                    <geom class="visual" type="capsule" size="0.02" fromto="-0.052821 0.092622 0 0.069746 -0.010224 0" material="foot"/>
                    <geom class="visual" type="capsule" size="0.01" fromto="0 0 0 0.01762 0.05219 0" material="foot"/>
                    <geom name="right_foot" class="collision" type="capsule" size="0.02" fromto="-0.052821 0.092622 0 0.069746 -0.010224 0"/>
                    <site name="right_foot_mid" pos="0.01762 0.05219 0"/>
                    <site name="right_toe" pos="-0.052821 0.092622 0"/>
                    <site name="right_heel" pos="0.069746 -0.010224 0"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Closed chains. In MuJoCo 2.2.2 a connect takes only the anchor in body1; the compiler
       computes the matching point in body2 at qpos0 (knee -45 deg, tarsus 58 deg, rest 0),
       where both loops are closed by construction of the frames above.
       achilles: tip of the achilles rod (0.5012 m along its x) pinned to the heel spring.
       plantar:  tip of the plantar rod (0.35012 m along its x) pinned to the foot (toe four-bar). -->
  <equality>
    <connect name="left_achilles" body1="left_achilles_rod" body2="left_heel_spring" anchor="0.5012 0 0" solref="0.005 1"/>
    <connect name="left_plantar" body1="left_plantar_rod" body2="left_foot" anchor="0.35012 0 0" solref="0.005 1"/>
    <connect name="right_achilles" body1="right_achilles_rod" body2="right_heel_spring" anchor="0.5012 0 0" solref="0.005 1"/>
    <connect name="right_plantar" body1="right_plantar_rod" body2="right_foot" anchor="0.35012 0 0" solref="0.005 1"/>
  </equality>

  <!-- Motors: ctrl is motor-side torque (N m); joint torque = gear * ctrl.
       Joint-side peaks 112.5 / 112.5 / 195.2 / 195.2 / 45 N m. -->
  <actuator>
    <motor name="left_hip_roll" joint="left_hip_roll" gear="25" ctrlrange="-4.5 4.5"/>
    <motor name="left_hip_yaw" joint="left_hip_yaw" gear="25" ctrlrange="-4.5 4.5"/>
    <motor name="left_hip_pitch" joint="left_hip_pitch" gear="16" ctrlrange="-12.2 12.2"/>
    <motor name="left_knee" joint="left_knee" gear="16" ctrlrange="-12.2 12.2"/>
    <motor name="left_toe" joint="left_toe" gear="50" ctrlrange="-0.9 0.9"/>
    <motor name="right_hip_roll" joint="right_hip_roll" gear="25" ctrlrange="-4.5 4.5"/>
    <motor name="right_hip_yaw" joint="right_hip_yaw" gear="25" ctrlrange="-4.5 4.5"/>
    <motor name="right_hip_pitch" joint="right_hip_pitch" gear="16" ctrlrange="-12.2 12.2"/>
    <motor name="right_knee" joint="right_knee" gear="16" ctrlrange="-12.2 12.2"/>
    <motor name="right_toe" joint="right_toe" gear="50" ctrlrange="-0.9 0.9"/>
  </actuator>

  <keyframe>
    <!-- Standing pose (figures section 2.6, "home" column): feet just touching the ground. -->
    <key name="stand" qpos="0 0 1.0059301 1 0 0 0
      0.00449956 0 0.497301 0.97861 -0.0164104 0.0177766 -0.204298 -1.1997 0 1.42671 -2.26e-06 -1.52439 1.50645 -1.59681
      -0.00449956 0 0.497301 0.97874 0.0038687 -0.0151572 -0.204509 -1.1997 0 1.42671 0 -1.52439 1.50645 -1.59681"/>
  </keyframe>
</mujoco>
