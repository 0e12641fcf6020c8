<!-- Adroit pen (D4RL pen-v0/v1), rebuilt from primitives for boms.
     Facts from (vikashplus/Adroit and D4RL DAPG_pen.xml / DAPG_Adroit.xml,
     Gymnasium-Robotics adroit_hand). What differs from the original:
     - visual meshes, touch sites, sensors and cameras are left out (no physics role:
       every mesh geom has contype = conaffinity = 0 and every body an explicit inertial);
     - of the 44 limited fixed tendons only the four distal couplings T_*J1c are kept
       (the others never bind; the spec's check found the state bit-identical);
     - the target is a mocap body, so that each Env sets its orientation in mjData
       (D4RL writes model.body_quat of a static body; kinematics and contacts are the same);
     - the unused vive_tracker mocap body is left out.
     qpos order = actuator order = action order: WRJ1, WRJ0, FF J3..J0, MF J3..J0,
     RF J3..J0, LF J4..J0, TH J4..J0, then the pen's 3 slides and 3 hinges. -->
<mujoco model="boms-adroit-pen">
  <compiler angle="radian"/>
  <option timestep="0.002" iterations="20" noslip_iterations="20"/>

  <default>
    <joint limited="true" margin="0.01" armature="0.001" damping="0.05" frictionloss="0.001"/>
    <geom friction="1 0.5 0.01" margin="0.0005" rgba="0.4 0.5 0.6 1"/>
    <site size="0.005 0 0" rgba="0.4 0.9 0.4 1"/>
    <tendon limited="true"/>
    <general ctrllimited="true" ctrlrange="-1 1" biastype="affine" gainprm="1 0 0" biasprm="0 -1 0"/>
    <default class="hand">
      <geom contype="1" conaffinity="0" group="4"/>
    </default>
    <default class="decor">
      <geom contype="0" conaffinity="0"/>
    </default>
  </default>

  <worldbody>
    <light directional="false" diffuse=".7 .7 .7" specular="0.03 0.03 0.03" pos="-1 -1 4" dir="1 1 -4"/>
    <geom name="ground" type="plane" size="1.5 1.5 0.25" pos="0 0 -1" contype="1" conaffinity="0" rgba="0.2 0.3 0.4 1"/>
    <body name="table">
      <geom name="table" type="box" size="0.45 0.45 0.025" pos="0 0 -0.025" rgba="0.8 0.8 0.8 1"/>
    </body>

    <body name="forearm" pos="0 -0.7 0.2" euler="-1.57 0 0">
      <inertial pos="0.001 -0.002 0.29" quat="0.982037 -0.0160006 0 -0.188007" mass="4" diaginertia="0.01 0.01 0.0075"/>
      <geom name="C_forearm1" class="hand" type="capsule" size="0.05 0.033" pos="0 0 0.29"/>
      <body name="wrist" pos="0 0 0.396">
        <inertial pos="0.003 0 0.016" quat="0.504234 0.49623 0.49523 0.504234" mass="0.3" diaginertia="0.001 0.001 0.001"/>
        <joint name="WRJ1" axis="0 1 0" range="-0.524 0.175" armature="0.005" damping="0.5"/>
        <geom name="C_wrist" class="hand" type="capsule" size="0.015 0.01" quat="0.707107 0.707107 0 0"/>
        <body name="palm" pos="0 0 0.034">
          <inertial pos="0.006 0 0.036" quat="0.715833 0.0439898 0.0749825 0.692839" mass="0.3" diaginertia="0.001 0.001 0.001"/>
          <joint name="WRJ0" axis="1 0 0" range="-0.785 0.611" armature="0.005" damping="0.5"/>
          <geom name="C_palm0" class="hand" type="box" size="0.032 0.0111 0.049" pos="0.011 0 0.038"/>
          <geom name="C_palm1" class="hand" type="box" size="0.011 0.0111 0.025" pos="-0.032 0 0.014"/>
          <site name="S_grasp" type="sphere" size="0.01" pos="0.007 -0.05 0.07" quat="0.0087 -0.6 -0.0034 -0.81" rgba="0 0 0 0"/>

          <body name="ffknuckle" pos="0.033 0 0.095">
            <inertial pos="0 0 0" quat="0.520062 0.854102 0.00600072 -0.00300036" mass="0.008" diaginertia="1e-05 1e-05 1e-05"/>
            <joint name="FFJ3" axis="0 1 0" range="-0.436 0.436"/>
            <body name="ffproximal">
              <inertial pos="0 0 0.023" quat="0.707095 -0.00400054 0.00400054 0.707095" mass="0.014" diaginertia="1e-05 1e-05 1e-05"/>
              <joint name="FFJ2" axis="1 0 0" range="0 1.571"/>
              <geom name="C_ffproximal" class="hand" type="capsule" size="0.01 0.0225" pos="0 0 0.0225"/>
              <body name="ffmiddle" pos="0 0 0.045">
                <inertial pos="0 0 0.011" quat="0.707107 0 0 0.707107" mass="0.012" diaginertia="1e-05 1e-05 1e-05"/>
                <joint name="FFJ1" axis="1 0 0" range="0 1.571"/>
                <geom name="C_ffmiddle" class="hand" type="capsule" size="0.00805 0.0125" pos="0 0 0.0125"/>
                <body name="ffdistal" pos="0 0 0.025">
                  <inertial pos="0 0 0.015" quat="0.7071 -0.00300043 0.00300043 0.7071" mass="0.01" diaginertia="1e-05 1e-05 1e-05"/>
                  <joint name="FFJ0" axis="1 0 0" range="0 1.571"/>
                  <geom name="C_ffdistal" class="hand" type="capsule" size="0.00705 0.012" pos="0 0 0.012" condim="4"/>
                  <site name="S_fftip" pos="0 0 0.026" group="3"/>
                </body>
              </body>
            </body>
          </body>

          <body name="mfknuckle" pos="0.011 0 0.099">
            <inertial pos="0 0 0" quat="0.520062 0.854102 0.00600072 -0.00300036" mass="0.008" diaginertia="1e-05 1e-05 1e-05"/>
            <joint name="MFJ3" axis="0 1 0" range="-0.436 0.436"/>
            <body name="mfproximal">
              <inertial pos="0 0 0.023" quat="0.707095 -0.00400054 0.00400054 0.707095" mass="0.014" diaginertia="1e-05 1e-05 1e-05"/>
              <joint name="MFJ2" axis="1 0 0" range="0 1.571"/>
              <geom name="C_mfproximal" class="hand" type="capsule" size="0.01 0.0225" pos="0 0 0.0225"/>
              <body name="mfmiddle" pos="0 0 0.045">
                <inertial pos="0 0 0.012" quat="0.707107 0 0 0.707107" mass="0.012" diaginertia="1e-05 1e-05 1e-05"/>
                <joint name="MFJ1" axis="1 0 0" range="0 1.571"/>
                <geom name="C_mfmiddle" class="hand" type="capsule" size="0.00805 0.0125" pos="0 0 0.0125"/>
                <body name="mfdistal" pos="0 0 0.025">
                  <inertial pos="0 0 0.015" quat="0.7071 -0.00300043 0.00300043 0.7071" mass="0.01" diaginertia="1e-05 1e-05 1e-05"/>
                  <joint name="MFJ0" axis="1 0 0" range="0 1.571"/>
                  <geom name="C_mfdistal" class="hand" type="capsule" size="0.00705 0.012" pos="0 0 0.012" condim="4"/>
                  <site name="S_mftip" pos="0 0 0.026" group="3"/>
                </body>
              </body>
            </body>
          </body>

          <body name="rfknuckle" pos="-0.011 0 0.095">
            <inertial pos="0 0 0" quat="0.520062 0.854102 0.00600072 -0.00300036" mass="0.008" diaginertia="1e-05 1e-05 1e-05"/>
            <joint name="RFJ3" axis="0 1 0" range="-0.436 0.436"/>
            <body name="rfproximal">
              <inertial pos="0 0 0.023" quat="0.707095 -0.00400054 0.00400054 0.707095" mass="0.014" diaginertia="1e-05 1e-05 1e-05"/>
              <joint name="RFJ2" axis="1 0 0" range="0 1.571"/>
              <geom name="C_rfproximal" class="hand" type="capsule" size="0.01 0.0225" pos="0 0 0.0225"/>
              <body name="rfmiddle" pos="0 0 0.045">
                <inertial pos="0 0 0.012" quat="0.707107 0 0 0.707107" mass="0.012" diaginertia="1e-05 1e-05 1e-05"/>
                <joint name="RFJ1" axis="1 0 0" range="0 1.571"/>
                <geom name="C_rfmiddle" class="hand" type="capsule" size="0.00805 0.0125" pos="0 0 0.0125"/>
                <body name="rfdistal" pos="0 0 0.025">
                  <inertial pos="0 0 0.015" quat="0.7071 -0.00300043 0.00300043 0.7071" mass="0.01" diaginertia="1e-05 1e-05 1e-05"/>
                  <joint name="RFJ0" axis="1 0 0" range="0 1.571"/>
                  <geom name="C_rfdistal" class="hand" type="capsule" size="0.00705 0.012" pos="0 0 0.012" condim="4"/>
                  <site name="S_rftip" pos="0 0 0.026" group="3"/>
                </body>
              </body>
            </body>
          </body>

          <body name="lfmetacarpal" pos="-0.017 0 0.044">
            <inertial pos="-0.014 0.001 0.014" quat="0.709167 -0.0920216 -0.0630148 0.696164" mass="0.075" diaginertia="1e-05 1e-05 1e-05"/>
            <joint name="LFJ4" axis="0.570977 0 0.820966" range="0 0.698"/>
            <geom name="C_lfmetacarpal" class="hand" type="box" size="0.0095 0.0111 0.025" pos="-0.0165 0 0.01"/>
            <body name="lfknuckle" pos="-0.017 0 0.044">
              <inertial pos="0 0 0" quat="0.520062 0.854102 0.00600072 -0.00300036" mass="0.008" diaginertia="1e-05 1e-05 1e-05"/>
              <joint name="LFJ3" axis="0 1 0" range="-0.436 0.436"/>
              <body name="lfproximal">
                <inertial pos="0 0 0.023" quat="0.707095 -0.00400054 0.00400054 0.707095" mass="0.014" diaginertia="1e-05 1e-05 1e-05"/>
                <joint name="LFJ2" axis="1 0 0" range="0 1.571"/>
                <geom name="C_lfproximal" class="hand" type="capsule" size="0.01 0.0225" pos="0 0 0.0225"/>
                <body name="lfmiddle" pos="0 0 0.045">
                  <inertial pos="0 0 0.012" quat="0.707107 0 0 0.707107" mass="0.012" diaginertia="1e-05 1e-05 1e-05"/>
                  <joint name="LFJ1" axis="1 0 0" range="0 1.571"/>
                  <geom name="C_lfmiddle" class="hand" type="capsule" size="0.00805 0.0125" pos="0 0 0.0125"/>
                  <body name="lfdistal" pos="0 0 0.025">
                    <inertial pos="0 0 0.015" quat="0.7071 -0.00300043 0.00300043 0.7071" mass="0.01" diaginertia="1e-05 1e-05 1e-05"/>
                    <joint name="LFJ0" axis="1 0 0" range="0 1.571"/>
                    <geom name="C_lfdistal" class="hand" type="capsule" size="0.00705 0.012" pos="0 0 0.012" condim="4"/>
                    <site name="S_lftip" pos="0 0 0.026" group="3"/>
                  </body>
                </body>
              </body>
            </body>
          </body>

          <body name="thbase" pos="0.034 -0.009 0.029" quat="0.923956 0 0.382499 0">
            <inertial pos="0 0 0" mass="0.01" diaginertia="1e-05 1e-05 1e-05"/>
            <joint name="THJ4" axis="0 0 -1" range="-1.047 1.047"/>
            <geom name="V_thbase" type="box" size="0.001 0.001 0.001" group="1"/>
            <body name="thproximal">
              <inertial pos="0 0 0.017" quat="0.981604 0 0.000999597 0.190923" mass="0.016" diaginertia="1e-05 1e-05 1e-05"/>
              <joint name="THJ3" axis="1 0 0" range="0 1.309"/>
              <geom name="C_thproximal" class="hand" type="capsule" size="0.013 0.019" pos="0 0 0.019"/>
              <body name="thhub" pos="0 0 0.038">
                <inertial pos="0 0 0" mass="0.002" diaginertia="1e-05 1e-05 1e-05"/>
                <joint name="THJ2" axis="1 0 0" range="-0.262 0.262"/>
                <geom name="V_thhub" type="box" size="0.001 0.001 0.001" group="1"/>
                <body name="thmiddle">
                  <inertial pos="0 0 0.016" quat="0.999971 -0.000999971 -0.00699979 0.00299991" mass="0.016" diaginertia="1e-05 1e-05 1e-05"/>
                  <joint name="THJ1" axis="0 1 0" range="-0.524 0.524"/>
                  <geom name="C_thmiddle" class="hand" type="capsule" size="0.011 0.016" pos="0 0 0.016"/>
                  <body name="thdistal" pos="0 0 0.032">
                    <inertial pos="0 0 0.016" quat="0.99887 -0.00499935 -0.0469939 0.00499935" mass="0.016" diaginertia="1e-05 1e-05 1e-05"/>
                    <joint name="THJ0" axis="0 1 0" range="-1.571 0"/>
                    <geom name="C_thdistal" class="hand" type="capsule" size="0.00918 0.013" pos="0 0 0.013" condim="4"/>
                    <site name="S_thtip" pos="0 0 0.0275" group="3"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    <site name="eps_ball" type="sphere" pos="0 -0.2 0.25" size="0.075" rgba="0 0 0 0"/>
    <body name="Object" pos="0 -0.2 0.25" euler="0 1.57 0">
      <joint name="OBJTx" type="slide" axis="1 0 0" limited="false" damping="0"/>
      <joint name="OBJTy" type="slide" axis="0 1 0" limited="false" damping="0"/>
      <joint name="OBJTz" type="slide" axis="0 0 1" limited="false" damping="0"/>
      <joint name="OBJRx" axis="1 0 0" limited="false" damping="0"/>
      <joint name="OBJRy" axis="0 1 0" limited="false" damping="0"/>
      <joint name="OBJRz" axis="0 0 1" limited="false" damping="0"/>
      <geom name="pen" type="cylinder" size="0.015 0.065" condim="4" density="1500" rgba=".6 .6 .6 .6"/>
      <geom name="top" class="decor" type="cylinder" size="0.017 0.020" pos="0 0 -0.0455" condim="4" rgba="0 .5 1 1"/>
      <geom name="bot" class="decor" type="cylinder" size="0.013 0.002" pos="0 0 0.067" rgba="0 .5 1 1"/>
      <geom name="cli" class="decor" type="box" size="0.004 0.006 0.03" pos="-0.015 0 -0.0255" rgba="0 .5 1 1"/>
      <site name="object_top" type="sphere" size="0.005" pos="0 0 0.065" rgba="0.8 0.2 0.2 0"/>
      <site name="object_bottom" type="sphere" size="0.005" pos="0 0 -0.065" rgba="0.2 0.8 0.2 0"/>
    </body>

    <body name="target" pos="0.2 -0.2 0.25" mocap="true">
      <geom name="target" type="cylinder" size="0.015 0.065" condim="4" rgba=".6 .6 .6 .3"/>
      <geom name="t_top" class="decor" type="cylinder" size="0.017 0.020" pos="0 0 -0.0455" condim="4" rgba="0 1 .5 1"/>
      <geom name="t_bot" class="decor" type="cylinder" size="0.013 0.002" pos="0 0 0.067" rgba="0 1 .5 1"/>
      <geom name="t_cli" class="decor" type="box" size="0.004 0.006 0.03" pos="-0.015 0 -0.0255" rgba="0 1 .5 1"/>
      <site name="target_top" type="sphere" size="0.005" pos="0 0 0.065" rgba="0.8 0.2 0.2 0"/>
      <site name="target_bottom" type="sphere" size="0.005" pos="0 0 -0.065" rgba="0.2 0.8 0.2 0"/>
    </body>
  </worldbody>

  <contact>
    <pair geom1="C_palm0" geom2="C_thdistal" condim="1"/>
    <pair geom1="C_ffproximal" geom2="C_mfproximal" condim="1"/>
    <pair geom1="C_ffproximal" geom2="C_thdistal" condim="1"/>
    <pair geom1="C_ffmiddle" geom2="C_thdistal" condim="1"/>
    <pair geom1="C_ffdistal" geom2="C_mfdistal" condim="1"/>
    <pair geom1="C_ffdistal" geom2="C_thdistal" condim="1"/>
    <pair geom1="C_mfproximal" geom2="C_rfproximal" condim="1"/>
    <pair geom1="C_mfproximal" geom2="C_thdistal" condim="1"/>
    <pair geom1="C_mfdistal" geom2="C_rfdistal" condim="1"/>
    <pair geom1="C_mfdistal" geom2="C_lfdistal" condim="1"/>
    <pair geom1="C_mfdistal" geom2="C_thdistal" condim="1"/>
    <pair geom1="C_rfproximal" geom2="C_lfproximal" condim="1"/>
    <pair geom1="C_rfmiddle" geom2="C_lfmiddle" condim="1"/>
    <pair geom1="C_rfmiddle" geom2="C_lfdistal" condim="1"/>
    <pair geom1="C_rfdistal" geom2="C_lfmiddle" condim="1"/>
    <pair geom1="C_rfdistal" geom2="C_lfdistal" condim="1"/>
    <pair geom1="C_rfdistal" geom2="C_lfdistal" condim="1"/>
    <pair geom1="C_rfdistal" geom2="C_thdistal" condim="1"/>
    <pair geom1="C_lfdistal" geom2="C_thdistal" condim="1"/>
  </contact>

  <tendon>
    <fixed name="T_FFJ1c" range="-0.001 0.001">
      <joint joint="FFJ0" coef="0.00705"/>
      <joint joint="FFJ1" coef="-0.00805"/>
    </fixed>
    <fixed name="T_MFJ1c" range="-0.001 0.001">
      <joint joint="MFJ0" coef="0.00705"/>
      <joint joint="MFJ1" coef="-0.00805"/>
    </fixed>
    <fixed name="T_RFJ1c" range="-0.001 0.001">
      <joint joint="RFJ0" coef="0.00705"/>
      <joint joint="RFJ1" coef="-0.00805"/>
    </fixed>
    <fixed name="T_LFJ1c" range="-0.001 0.001">
      <joint joint="LFJ0" coef="0.00705"/>
      <joint joint="LFJ1" coef="-0.00805"/>
    </fixed>
  </tendon>

  <actuator>
    <general name="A_WRJ1" joint="WRJ1" ctrlrange="-0.524 0.175" gainprm="10 0 0" biasprm="0 -10 0"/>
    <general name="A_WRJ0" joint="WRJ0" ctrlrange="-0.79 0.61" gainprm="10 0 0" biasprm="0 -10 0"/>
    <general name="A_FFJ3" joint="FFJ3" ctrlrange="-0.44 0.44"/>
    <general name="A_FFJ2" joint="FFJ2" ctrlrange="0 1.6"/>
    <general name="A_FFJ1" joint="FFJ1" ctrlrange="0 1.6"/>
    <general name="A_FFJ0" joint="FFJ0" ctrlrange="0 1.6"/>
    <general name="A_MFJ3" joint="MFJ3" ctrlrange="-0.44 0.44"/>
    <general name="A_MFJ2" joint="MFJ2" ctrlrange="0 1.6"/>
    <general name="A_MFJ1" joint="MFJ1" ctrlrange="0 1.6"/>
    <general name="A_MFJ0" joint="MFJ0" ctrlrange="0 1.6"/>
    <general name="A_RFJ3" joint="RFJ3" ctrlrange="-0.44 0.44"/>
    <general name="A_RFJ2" joint="RFJ2" ctrlrange="0 1.6"/>
    <general name="A_RFJ1" joint="RFJ1" ctrlrange="0 1.6"/>
    <general name="A_RFJ0" joint="RFJ0" ctrlrange="0 1.6"/>
    <general name="A_LFJ4" joint="LFJ4" ctrlrange="0 0.7"/>
    <general name="A_LFJ3" joint="LFJ3" ctrlrange="-0.44 0.44"/>
    <general name="A_LFJ2" joint="LFJ2" ctrlrange="0 1.6"/>
    <general name="A_LFJ1" joint="LFJ1" ctrlrange="0 1.6"/>
    <general name="A_LFJ0" joint="LFJ0" ctrlrange="0 1.6"/>
    <general name="A_THJ4" joint="THJ4" ctrlrange="-1 1"/>
    <general name="A_THJ3" joint="THJ3" ctrlrange="0 1.3"/>
    <general name="A_THJ2" joint="THJ2" ctrlrange="-0.26 0.26"/>
    <general name="A_THJ1" joint="THJ1" ctrlrange="-0.52 0.52"/>
    <general name="A_THJ0" joint="THJ0" ctrlrange="-1.571 0"/>
  </actuator>
</mujoco>
