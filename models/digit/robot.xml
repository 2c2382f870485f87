<!--
  Digit humanoid (Agility Robotics, v3), primitive-geom MJCF written from scratch for this project.

  Numbers come from the project's figures file (/work/shared/robots/figures.md, section 3 and
  Appendix B), which tabulates the OSU DRL / Agility Digit v3 model (osudrl roadrunner digit-v3):
  body frames (euler degrees, intrinsic xyz), masses, COMs, full inertias, joint ranges, springs,
  damping, friction loss, armature, gears and motor-side torque limits, collision primitives,
  connect anchors and the nominal standing pose. Right side = mirror of the left (section 3.1):
  pos y, COM y, Ixy, Iyz, 1st and 3rd euler angles negated; asymmetric ranges mirrored.

  DESIGN DECISION, foot drive: the foot's two DoF (toe_pitch, toe_roll hinges) are actuated
  DIRECTLY with the toe-A / toe-B motor data (gear 50, ctrlrange +-0.83952, armature 0.036089475,
  damping 1). The toe-A / toe-B cranks and rods are not modelled; their masses (0.139557, 0.090983,
  0.139557, 0.079507 kg) are lumped into the tarsus inertial: COM and full inertia combined with the
  parallel-axis theorem from the crank / rod frames of Appendix B, rods taken at their qpos0 pose
  in the tarsus frame. The achilles loop IS modelled (ball-jointed rod, heel spring, connect).

  Targets MuJoCo 2.2.2 (autolimits explicit, no newer flags). No floor here: the project inserts
  the terrain geom into <worldbody> at load time. Collision geoms (class "collision", group 3):
  contype 0 / conaffinity 1, i.e. they touch a terrain with contype 1 but not each other.
  All inertias are explicit (inertiafromgeom false): geoms carry no mass. Visual geom shapes are
  this file's own approximation.
-->
<mujoco model="digit">
  <compiler angle="degree" eulerseq="xyz" autolimits="true" inertiafromgeom="false"/>
  <!-- Elliptic friction cones with impratio 10: stiff friction, so standing feet do not creep. -->
  <option timestep="0.0005" iterations="50" solver="Newton" cone="elliptic" impratio="10"/>
  <size njmax="1000" nconmax="200"/>

  <visual>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6" specular="0.1 0.1 0.1"/>
    <map znear="0.01"/>
    <global offwidth="1280" offheight="720"/>
    <quality shadowsize="2048"/>
  </visual>

  <asset>
    <material name="body_dark" rgba="0.20 0.20 0.22 1"/>
    <material name="body_grey" rgba="0.55 0.56 0.58 1"/>
    <material name="body_light" rgba="0.80 0.80 0.78 1"/>
    <material name="rod" rgba="0.75 0.75 0.78 1"/>
    <material name="spring" rgba="0.80 0.45 0.10 1"/>
    <material name="foot" rgba="0.10 0.10 0.10 1"/>
    <material name="collision" rgba="0.30 0.60 0.30 0.4"/>
  </asset>

  <default>
    <default class="digit">
      <joint solreflimit="0.001 1"/>
      <geom contype="0" conaffinity="0" group="1" material="body_grey"/>
      <site group="4" size="0.01" rgba="1 0 0 1"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="1"/>
      </default>
      <default class="collision">
        <geom contype="0" conaffinity="1" condim="3" group="3" friction="0.7 0.01 0.005"
              solref="0.005 1" material="collision"/>
      </default>
      <!-- joint classes (table 3.2 / Appendix B) -->
      <default class="hip_roll">
        <joint damping="1" frictionloss="1" armature="0.173823936" range="-60 60"/>
      </default>
      <default class="hip_yaw">
        <joint damping="1" frictionloss="1" armature="0.067899975" range="-40 40"/>
      </default>
      <default class="hip_pitch">
        <joint axis="0 0 -1" damping="1" frictionloss="0.5" armature="0.1204731904"/>
      </default>
      <default class="knee">
        <joint damping="1" frictionloss="0.5" armature="0.1204731904"/>
      </default>
      <default class="shin">
        <joint stiffness="6000" damping="0" frictionloss="0"/>
      </default>
      <default class="tarsus">
        <joint damping="0.1" frictionloss="0"/>
      </default>
      <default class="heel_spring">
        <joint stiffness="4375" damping="0" frictionloss="0" range="-6 6"/>
      </default>
      <!-- direct foot drive: toe-A/B motor armature and damping on the foot joints -->
      <default class="toe">
        <joint damping="1" frictionloss="0" armature="0.036089475"/>
      </default>
      <default class="rod">
        <joint type="ball" damping="0.01"/>
      </default>
      <default class="shoulder_roll">
        <joint damping="2" frictionloss="2" armature="0.173823936" range="-75 75"/>
      </default>
      <default class="shoulder_pitch">
        <joint axis="0 0 -1" damping="2" frictionloss="2" armature="0.173823936" range="-145 145"/>
      </default>
      <default class="shoulder_yaw">
        <joint damping="2" frictionloss="2" armature="0.067899975" range="-100 100"/>
      </default>
      <default class="elbow">
        <joint damping="2" frictionloss="2" armature="0.173823936" range="-77.5 77.5"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="torso" pos="0 0 1.01" childclass="digit">
      <freejoint name="root"/>
      <inertial pos="0.001636612541 0.0002001180789 0.2593064529" mass="15.028392"
                fullinertia="0.3759052548 0.3441935 0.09873232746 -8.776732849e-05 0.008498611229 6.621611757e-05"/>
      <geom class="visual" type="box" size="0.0975 0.087 0.245" pos="0.008 0 0.21" material="body_dark"/>
      <geom class="visual" type="cylinder" size="0.05 0.0325" pos="0.02 0 0.49" material="body_light"/>
      <geom name="torso_box" class="collision" type="box" size="0.0975 0.087 0.245" pos="0.008 0 0.21"/>
      <geom name="torso_head" class="collision" type="cylinder" size="0.05 0.0325" pos="0.02 0 0.49"/>
      <site name="imu" pos="0 0 0"/>

      <!-- ===================== LEFT LEG ===================== -->
      <body name="left_hip_roll" pos="-0.001 0.091 0" euler="21.49994484 -90 0">
        <joint name="left_hip_roll" class="hip_roll"/>
        <inertial pos="-0.001967 0.000244 0.031435" mass="0.915088"
                  fullinertia="0.001017 0.001148 0.000766 -3e-06 1.3e-05 -4e-06"/>
        <geom class="visual" type="cylinder" size="0.045 0.03" pos="0 0 0.02"/>
        <body name="left_hip_yaw" pos="-0.0505 0 0.044" euler="0 -90 0">
          <joint name="left_hip_yaw" class="hip_yaw"/>
          <inertial pos="1e-05 -0.001945 0.042033" mass="0.818753"
                    fullinertia="0.001627 0.001929 0.00077 -1e-06 2e-06 5.3e-05"/>
          <geom class="visual" type="cylinder" size="0.04 0.035" pos="0 0 0.035"/>
          <body name="left_hip_pitch" pos="0 0.004 0.068" euler="90 -2.862499213e-14 134.9999776">
            <joint name="left_hip_pitch" class="hip_pitch" range="-60 90"/>
            <inertial pos="0.060537 0.000521 -0.038857" mass="6.244279"
                      fullinertia="0.011533 0.033345 0.033958 -0.000171 0.000148 0.000178"/>
            <geom class="visual" type="cylinder" size="0.05 0.072" pos="0 0 -0.04" material="body_dark"/>
            <geom class="visual" type="cylinder" size="0.05 0.072" pos="0.12 0 -0.04" material="body_dark"/>
            <geom class="visual" type="box" size="0.06 0.05 0.072" pos="0.06 0 -0.04" material="body_dark"/>
            <geom name="left_hip_pitch_cyl1" class="collision" type="cylinder" size="0.05 0.072" pos="0 0 -0.04"/>
            <geom name="left_hip_pitch_cyl2" class="collision" type="cylinder" size="0.05 0.072" pos="0.12 0 -0.04"/>
            <geom name="left_hip_pitch_box" class="collision" type="box" size="0.06 0.05 0.072" pos="0.06 0 -0.04"/>
            <body name="left_achilles_rod" pos="0 0 0.046" euler="4.089984946 0.05002908482 -82.27004088">
              <joint name="left_achilles_rod" class="rod"/>
              <inertial pos="0.2506 0 0" mass="0.178148" fullinertia="3e-06 0.004501 0.004501 0 0 0"/>
              <geom class="visual" type="capsule" size="0.007 0.25" pos="0.25 0 0" euler="0 90 0" material="rod"/>
            </body>
            <body name="left_knee" pos="0.12 0 0.0045" euler="0 0 -90">
              <joint name="left_knee" class="knee" range="-80 58.4"/>
              <inertial pos="0.045641 0.042154 0.001657" mass="1.227077"
                        fullinertia="0.002643 0.005098 0.007019 -0.001832 6.6e-05 4.5e-05"/>
              <geom class="visual" type="capsule" size="0.03" fromto="0 0 0 0.060677 0.047406 0"/>
              <body name="left_shin" pos="0.060677 0.047406 0">
                <joint name="left_shin" class="shin"/>
                <inertial pos="0.174265 0.010265 0.00107" mass="0.895793"
                          fullinertia="0.001128 0.022492 0.022793 0.001098 0.000196 -3e-06"/>
                <geom class="visual" type="cylinder" size="0.03 0.1715" pos="0.23 0 0" euler="0 90 0"/>
                <geom class="visual" type="cylinder" size="0.05 0.1" pos="0.125 0.009 0" euler="90 84 0" material="body_light"/>
                <geom name="left_shin_cyl1" class="collision" type="cylinder" size="0.03 0.1715" pos="0.23 0 0" euler="0 90 0"/>
                <geom name="left_shin_cyl2" class="collision" type="cylinder" size="0.05 0.1" pos="0.125 0.009 0" euler="90 84 0"/>
                <body name="left_tarsus" pos="0.434759 0.02 0" euler="0 0 102.9999562">
                  <joint name="left_tarsus" class="tarsus" range="-50.3 71.6"/>
                  <!-- tarsus 1.322865 kg + toe-a, toe-a-rod, toe-b, toe-b-rod lumped (parallel axis) -->
                  <inertial pos="0.111915369 -0.036846399 0.000425433" mass="1.772469"
                            fullinertia="0.00189791549 0.0221309519 0.0226806251 0.00196255137 -9.80626509e-05 -5.73789914e-06"/>
                  <geom class="visual" type="capsule" size="0.02 0.18" pos="0.21 -0.03 0" euler="0 90 0"/>
                  <geom class="visual" type="box" size="0.007 0.07 0.03" pos="-0.07 -0.012 0" euler="5 0 65"/>
                  <geom name="left_tarsus_capsule" class="collision" type="capsule" size="0.02 0.18" pos="0.21 -0.03 0" euler="0 90 0"/>
                  <geom name="left_heel_box" class="collision" type="box" size="0.007 0.07 0.03" pos="-0.07 -0.012 0" euler="5 0 65"/>
                  <body name="left_heel_spring" pos="-0.01766 -0.029456 0.00104" euler="4.470028555 0.3199786449 155.799968">
                    <joint name="left_heel_spring" class="heel_spring"/>
                    <inertial pos="0.049086 0.004739 -4.5e-05" mass="0.230018"
                              fullinertia="5.5e-05 0.00074 0.000701 1.5e-05 1e-06 0"/>
                    <geom class="visual" type="capsule" size="0.01" fromto="0 0 0 0.113789 -0.011056 0" material="spring"/>
                  </body>
                  <body name="left_toe_pitch" pos="0.408 -0.04 0" euler="0 0 71.75004157">
                    <joint name="left_toe_pitch" class="toe" range="-44 34"/>
                    <inertial pos="-0.000141 2e-06 3e-06" mass="0.043881" fullinertia="5e-06 8e-06 4e-06 0 0 0"/>
                    <geom class="visual" type="sphere" size="0.015"/>
                    <body name="left_toe_roll" pos="0 0 0" euler="0 90 0">
                      <joint name="left_toe_roll" class="toe" range="-37 33"/>
                      <inertial pos="9e-06 -0.028084 -0.023204" mass="0.531283"
                                fullinertia="0.00187 0.001616 0.000843 0 0 0.000566"/>
                      <geom class="visual" type="box" size="0.04 0.1175 0.0115" pos="0 -0.0437 -0.0255" euler="-60 0 0" material="foot"/>
                      <geom name="left_foot" class="collision" type="box" size="0.04 0.1175 0.0115" pos="0 -0.0437 -0.0255" euler="-60 0 0"/>
                      <site name="left_foot_mid" pos="0 -0.065 -0.02"/>
                      <site name="left_toe" pos="0 -0.112409 0.070508"/>
                      <site name="left_heel" pos="0 0.005091 -0.133008"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- ===================== LEFT ARM ===================== -->
      <body name="left_shoulder_roll" pos="-0.001 0.12 0.4" euler="-9.999933098 -90 0">
        <joint name="left_shoulder_roll" class="shoulder_roll"/>
        <inertial pos="-0.000819 -0.003158 0.023405" mass="0.535396"
                  fullinertia="0.000704 0.00075 0.000298 1.4e-05 1.2e-05 3.5e-05"/>
        <geom class="visual" type="cylinder" size="0.04 0.03" pos="0 0 0.03"/>
        <body name="left_shoulder_pitch" pos="-0.00317 -0.011055 0.0555" euler="89.99999034 -16.0000415 -44.99997193">
          <joint name="left_shoulder_pitch" class="shoulder_pitch"/>
          <inertial pos="-4.2e-05 -0.061882 -0.073788" mass="1.440357"
                    fullinertia="0.006761 0.002087 0.005778 -6e-06 -3e-06 -0.002046"/>
          <geom class="visual" type="cylinder" size="0.038 0.07" pos="0 -0.093 -0.1" euler="90 0 0"/>
          <geom name="left_shoulder_pitch_cyl" class="collision" type="cylinder" size="0.038 0.07" pos="0 -0.093 -0.1" euler="90 0 0"/>
          <body name="left_shoulder_yaw" pos="0 -0.165 -0.1" euler="90 0 0">
            <joint name="left_shoulder_yaw" class="shoulder_yaw"/>
            <inertial pos="-3e-05 0.001937 0.11407" mass="1.065387"
                      fullinertia="0.006967 0.007003 0.000673 -1e-06 -1e-06 -1.5e-05"/>
            <geom class="visual" type="cylinder" size="0.038 0.0675" pos="0 0 0.092558"/>
            <geom class="visual" type="cylinder" size="0.03 0.04" pos="0 0.0035 0.185" euler="90 0 0" material="body_dark"/>
            <geom name="left_upper_arm_cyl" class="collision" type="cylinder" size="0.038 0.0675" pos="0 0 0.092558"/>
            <geom name="left_elbow_cyl" class="collision" type="cylinder" size="0.03 0.04" pos="0 0.0035 0.185" euler="90 0 0"/>
            <body name="left_elbow" pos="0 -0.0385 0.185" euler="90 -3.180554681e-15 22.50004688">
              <joint name="left_elbow" class="elbow"/>
              <inertial pos="0.107996 0.000521 -0.017765" mass="0.550582"
                        fullinertia="0.000476 0.009564 0.009437 -2.9e-05 0.001403 9e-06"/>
              <geom class="visual" type="cylinder" size="0.013 0.1565" pos="0.184 0.01 -0.026" euler="0 90 0"/>
              <geom class="visual" type="sphere" size="0.015" pos="0.37937 0 -0.061912" material="body_dark"/>
              <geom name="left_forearm_cyl" class="collision" type="cylinder" size="0.013 0.1565" pos="0.184 0.01 -0.026" euler="0 90 0"/>
              <geom name="left_hand_sphere" class="collision" type="sphere" size="0.015" pos="0.37937 0 -0.061912"/>
              <site name="left_hand" pos="0.35 0 -0.05"/>
            </body>
          </body>
        </body>
      </body>

      <!-- ===================== RIGHT LEG (mirror) ===================== -->
      <body name="right_hip_roll" pos="-0.001 -0.091 0" euler="-21.49994484 -90 0">
        <joint name="right_hip_roll" class="hip_roll"/>
        <inertial pos="-0.001967 -0.000244 0.031435" mass="0.915088"
                  fullinertia="0.001017 0.001148 0.000766 3e-06 1.3e-05 4e-06"/>
        <geom class="visual" type="cylinder" size="0.045 0.03" pos="0 0 0.02"/>
        <body name="right_hip_yaw" pos="-0.0505 0 0.044" euler="0 -90 0">
          <joint name="right_hip_yaw" class="hip_yaw"/>
          <inertial pos="1e-05 0.001945 0.042033" mass="0.818753"
                    fullinertia="0.001627 0.001929 0.00077 1e-06 2e-06 -5.3e-05"/>
          <geom class="visual" type="cylinder" size="0.04 0.035" pos="0 0 0.035"/>
          <body name="right_hip_pitch" pos="0 -0.004 0.068" euler="-90 -2.862499213e-14 -134.9999776">
            <joint name="right_hip_pitch" class="hip_pitch" range="-90 60"/>
            <inertial pos="0.060537 -0.000521 -0.038857" mass="6.244279"
                      fullinertia="0.011533 0.033345 0.033958 0.000171 0.000148 -0.000178"/>
            <geom class="visual" type="cylinder" size="0.05 0.072" pos="0 0 -0.04" material="body_dark"/>
            <geom class="visual" type="cylinder" size="0.05 0.072" pos="0.12 0 -0.04" material="body_dark"/>
            <geom class="visual" type="box" size="0.06 0.05 0.072" pos="0.06 0 -0.04" material="body_dark"/>
            <geom name="right_hip_pitch_cyl1" class="collision" type="cylinder" size="0.05 0.072" pos="0 0 -0.04"/>
            <geom name="right_hip_pitch_cyl2" class="collision" type="cylinder" size="0.05 0.072" pos="0.12 0 -0.04"/>
            <geom name="right_hip_pitch_box" class="collision" type="box" size="0.06 0.05 0.072" pos="0.06 0 -0.04"/>
            <body name="right_achilles_rod" pos="0 0 0.046" euler="-4.089984946 0.05002908482 82.27004088">
              <joint name="right_achilles_rod" class="rod"/>
              <inertial pos="0.2506 0 0" mass="0.178148" fullinertia="3e-06 0.004501 0.004501 0 0 0"/>
              <geom class="visual" type="capsule" size="0.007 0.25" pos="0.25 0 0" euler="0 90 0" material="rod"/>
            </body>
            <body name="right_knee" pos="0.12 0 0.0045" euler="0 0 90">
              <joint name="right_knee" class="knee" range="-58.4 80"/>
              <inertial pos="0.045641 -0.042154 0.001657" mass="1.227077"
                        fullinertia="0.002643 0.005098 0.007019 0.001832 6.6e-05 -4.5e-05"/>
              <geom class="visual" type="capsule" size="0.03" fromto="0 0 0 0.060677 -0.047406 0"/>
              <body name="right_shin" pos="0.060677 -0.047406 0">
                <joint name="right_shin" class="shin"/>
                <inertial pos="0.174265 -0.010265 0.00107" mass="0.895793"
                          fullinertia="0.001128 0.022492 0.022793 -0.001098 0.000196 3e-06"/>
                <geom class="visual" type="cylinder" size="0.03 0.1715" pos="0.23 0 0" euler="0 90 0"/>
                <geom class="visual" type="cylinder" size="0.05 0.1" pos="0.125 -0.009 0" euler="-90 84 0" material="body_light"/>
                <geom name="right_shin_cyl1" class="collision" type="cylinder" size="0.03 0.1715" pos="0.23 0 0" euler="0 90 0"/>
                <geom name="right_shin_cyl2" class="collision" type="cylinder" size="0.05 0.1" pos="0.125 -0.009 0" euler="-90 84 0"/>
                <body name="right_tarsus" pos="0.434759 -0.02 0" euler="0 0 -102.9999562">
                  <joint name="right_tarsus" class="tarsus" range="-71.6 50.3"/>
                  <!-- tarsus 1.322865 kg + toe-a, toe-a-rod, toe-b, toe-b-rod lumped (parallel axis) -->
                  <inertial pos="0.111915369 0.036846399 0.000425433" mass="1.772469"
                            fullinertia="0.00189791549 0.0221309519 0.0226806251 -0.00196255137 -9.80626509e-05 5.73789914e-06"/>
                  <geom class="visual" type="capsule" size="0.02 0.18" pos="0.21 0.03 0" euler="0 90 0"/>
                  <geom class="visual" type="box" size="0.007 0.07 0.03" pos="-0.07 0.012 0" euler="-5 0 -65"/>
                  <geom name="right_tarsus_capsule" class="collision" type="capsule" size="0.02 0.18" pos="0.21 0.03 0" euler="0 90 0"/>
                  <geom name="right_heel_box" class="collision" type="box" size="0.007 0.07 0.03" pos="-0.07 0.012 0" euler="-5 0 -65"/>
                  <body name="right_heel_spring" pos="-0.01766 0.029456 0.00104" euler="-4.470028555 0.3199786449 -155.799968">
                    <joint name="right_heel_spring" class="heel_spring"/>
                    <inertial pos="0.049086 -0.004739 -4.5e-05" mass="0.230018"
                              fullinertia="5.5e-05 0.00074 0.000701 -1.5e-05 1e-06 0"/>
                    <geom class="visual" type="capsule" size="0.01" fromto="0 0 0 0.113789 0.011056 0" material="spring"/>
                  </body>
                  <body name="right_toe_pitch" pos="0.408 0.04 0" euler="0 0 -71.75004157">
                    <joint name="right_toe_pitch" class="toe" range="-34 44"/>
                    <inertial pos="-0.000141 -2e-06 3e-06" mass="0.043881" fullinertia="5e-06 8e-06 4e-06 0 0 0"/>
                    <geom class="visual" type="sphere" size="0.015"/>
                    <body name="right_toe_roll" pos="0 0 0" euler="0 90 0">
                      <joint name="right_toe_roll" class="toe" range="-33 37"/>
                      <inertial pos="9e-06 0.028084 -0.023204" mass="0.531283"
                                fullinertia="0.00187 0.001616 0.000843 0 0 -0.000566"/>
                      <geom class="visual" type="box" size="0.04 0.1175 0.0115" pos="0 0.0437 -0.0255" euler="60 0 0" material="foot"/>
                      <geom name="right_foot" class="collision" type="box" size="0.04 0.1175 0.0115" pos="0 0.0437 -0.0255" euler="60 0 0"/>
                      <site name="right_foot_mid" pos="0 0.065 -0.02"/>
                      <site name="right_toe" pos="0 0.112409 0.070508"/>
                      <site name="right_heel" pos="0 -0.005091 -0.133008"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- ===================== RIGHT ARM (mirror) ===================== -->
      <body name="right_shoulder_roll" pos="-0.001 -0.12 0.4" euler="9.999933098 -90 0">
        <joint name="right_shoulder_roll" class="shoulder_roll"/>
        <inertial pos="-0.000819 0.003158 0.023405" mass="0.535396"
                  fullinertia="0.000704 0.00075 0.000298 -1.4e-05 1.2e-05 -3.5e-05"/>
        <geom class="visual" type="cylinder" size="0.04 0.03" pos="0 0 0.03"/>
        <body name="right_shoulder_pitch" pos="-0.00317 0.011055 0.0555" euler="-89.99999034 -16.0000415 44.99997193">
          <joint name="right_shoulder_pitch" class="shoulder_pitch"/>
          <inertial pos="-4.2e-05 0.061882 -0.073788" mass="1.440357"
                    fullinertia="0.006761 0.002087 0.005778 6e-06 -3e-06 0.002046"/>
          <geom class="visual" type="cylinder" size="0.038 0.07" pos="0 0.093 -0.1" euler="-90 0 0"/>
          <geom name="right_shoulder_pitch_cyl" class="collision" type="cylinder" size="0.038 0.07" pos="0 0.093 -0.1" euler="-90 0 0"/>
          <body name="right_shoulder_yaw" pos="0 0.165 -0.1" euler="-90 0 0">
            <joint name="right_shoulder_yaw" class="shoulder_yaw"/>
            <inertial pos="-3e-05 -0.001937 0.11407" mass="1.065387"
                      fullinertia="0.006967 0.007003 0.000673 1e-06 -1e-06 1.5e-05"/>
            <geom class="visual" type="cylinder" size="0.038 0.0675" pos="0 0 0.092558"/>
            <geom class="visual" type="cylinder" size="0.03 0.04" pos="0 -0.0035 0.185" euler="-90 0 0" material="body_dark"/>
            <geom name="right_upper_arm_cyl" class="collision" type="cylinder" size="0.038 0.0675" pos="0 0 0.092558"/>
            <geom name="right_elbow_cyl" class="collision" type="cylinder" size="0.03 0.04" pos="0 -0.0035 0.185" euler="-90 0 0"/>
            <body name="right_elbow" pos="0 0.0385 0.185" euler="-90 -3.180554681e-15 -22.50004688">
              <joint name="right_elbow" class="elbow"/>
              <inertial pos="0.107996 -0.000521 -0.017765" mass="0.550582"
                        fullinertia="0.000476 0.009564 0.009437 2.9e-05 0.001403 -9e-06"/>
              <geom class="visual" type="cylinder" size="0.013 0.1565" pos="0.184 -0.01 -0.026" euler="0 90 0"/>
              <geom class="visual" type="sphere" size="0.015" pos="0.37937 0 -0.061912" material="body_dark"/>
              <geom name="right_forearm_cyl" class="collision" type="cylinder" size="0.013 0.1565" pos="0.184 -0.01 -0.026" euler="0 90 0"/>
              <geom name="right_hand_sphere" class="collision" type="sphere" size="0.015" pos="0.37937 0 -0.061912"/>
              <site name="right_hand" pos="0.35 0 -0.05"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <!-- body1 = distal heel spring, body2 = rod (matching point computed at qpos0, ~ (0.5012, 0, 0)) -->
    <connect name="left_achilles" body1="left_heel_spring" body2="left_achilles_rod"
             anchor="0.113789 -0.011056 0" solref="0.001 1.1" solimp="0.9 0.95 0.001 0.1 2"/>
    <connect name="right_achilles" body1="right_heel_spring" body2="right_achilles_rod"
             anchor="0.113789 0.011056 0" solref="0.001 1.1" solimp="0.9 0.95 0.001 0.1 2"/>
  </equality>

  <actuator>
    <!-- motor-side torque (ctrl) x gear = joint torque; ctrlrange from section 3.4 -->
    <motor name="left_hip_roll" joint="left_hip_roll" gear="80" ctrlrange="-1.4125 1.4125"/>
    <motor name="left_hip_yaw" joint="left_hip_yaw" gear="50" ctrlrange="-1.58353 1.58353"/>
    <motor name="left_hip_pitch" joint="left_hip_pitch" gear="16" ctrlrange="-13.55799 13.55799"/>
    <motor name="left_knee" joint="left_knee" gear="16" ctrlrange="-14.45731 14.45731"/>
    <motor name="left_toe_pitch" joint="left_toe_pitch" gear="50" ctrlrange="-0.83952 0.83952"/>
    <motor name="left_toe_roll" joint="left_toe_roll" gear="50" ctrlrange="-0.83952 0.83952"/>
    <motor name="left_shoulder_roll" joint="left_shoulder_roll" gear="80" ctrlrange="-1.4125 1.4125"/>
    <motor name="left_shoulder_pitch" joint="left_shoulder_pitch" gear="80" ctrlrange="-1.4125 1.4125"/>
    <motor name="left_shoulder_yaw" joint="left_shoulder_yaw" gear="50" ctrlrange="-1.58353 1.58353"/>
    <motor name="left_elbow" joint="left_elbow" gear="80" ctrlrange="-1.4125 1.4125"/>
    <motor name="right_hip_roll" joint="right_hip_roll" gear="80" ctrlrange="-1.4125 1.4125"/>
    <motor name="right_hip_yaw" joint="right_hip_yaw" gear="50" ctrlrange="-1.58353 1.58353"/>
    <motor name="right_hip_pitch" joint="right_hip_pitch" gear="16" ctrlrange="-13.55799 13.55799"/>
    <motor name="right_knee" joint="right_knee" gear="16" ctrlrange="-14.45731 14.45731"/>
    <motor name="right_toe_pitch" joint="right_toe_pitch" gear="50" ctrlrange="-0.83952 0.83952"/>
    <motor name="right_toe_roll" joint="right_toe_roll" gear="50" ctrlrange="-0.83952 0.83952"/>
    <motor name="right_shoulder_roll" joint="right_shoulder_roll" gear="80" ctrlrange="-1.4125 1.4125"/>
    <motor name="right_shoulder_pitch" joint="right_shoulder_pitch" gear="80" ctrlrange="-1.4125 1.4125"/>
    <motor name="right_shoulder_yaw" joint="right_shoulder_yaw" gear="50" ctrlrange="-1.58353 1.58353"/>
    <motor name="right_elbow" joint="right_elbow" gear="80" ctrlrange="-1.4125 1.4125"/>
  </actuator>

  <sensor>
    <!-- IMU at the torso origin (section 3.4) -->
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <gyro name="imu_gyro" site="imu" noise="0.00173" cutoff="34.9"/>
    <!-- No accelerometer: nothing reads it, and an acceleration-stage sensor makes every
         mj_step run mj_sensorAcc and mj_rnePostConstraint (3.6 % of a training profile). -->
  </sensor>

  <keyframe>
    <!-- nominal standing pose, section 3.6 (toe-a / toe-b / toe rods dropped: not modelled) -->
    <key name="stand" qpos="0 0 1.0  1 0 0 0
      0.333020 -0.026618 0.192370  0.993410 -0.001041 0.001825 0.114598  0.228971 0.001485 -0.231456 0.000456 -0.003528 -0.055499
      -0.105543 0.894853 -0.008638 0.344780
      -0.333020 0.026620 -0.192382  0.993410 0.001045 0.001825 -0.114599  -0.228971 -0.001486 0.231455 -0.000453 0.002369 0.055556
      0.105445 -0.894890 0.008860 -0.344723"/>
  </keyframe>
</mujoco>
