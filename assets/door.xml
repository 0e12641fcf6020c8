<!-- Meta-World door-open (v2/v3 sawyer_door_pull.xml), rebuilt from primitives for boms.
     Facts from (Farama-Foundation/Metaworld, v2.0.0 xyz_base.xml, doorlockB.xml,
     basic_scene.xml, xyz_motor.xml). What differs from the original (docs/TASKS.md):
     - visual meshes, cameras, lights and the massless or near-massless helper bodies
       (screen, cameras, itb frames, right_l*_2) are left out: none collides or weighs;
     - the one colliding mesh, eGripperBase, is a box at its compiled frame and size;
     - the observed handle frame (a visual mesh geom's compiled frame in the original)
       is a site at that pose;
     - the door is a mocap body, so each Env places it in mjData (Meta-World writes
       model.body_pos of a static body);
     - the mocap weld's offset is zeroed when the model is loaded (reset_mocap_welds).
     Action: a[0:3] moves the mocap end effector by 0.01 m per unit, a[3] grips (src/envs/tasks/door.cpp). -->
<mujoco model="boms-door-open">
  <compiler angle="radian" inertiafromgeom="auto" inertiagrouprange="4 5"/>
  <option timestep="0.0025" iterations="50" tolerance="1e-10" solver="Newton" jacobian="dense" cone="elliptic"/>
  <!-- userdata: the previous step's 18 observed values (obs [18:36]), kept in mjData per Env. -->
  <size nuserdata="18"/>

  <default>
    <geom friction="1 0.005 0.0001"/>
    <default class="arm">
      <joint armature="0.001" damping="10" limited="true"/>
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
    <default class="claw">
      <geom contype="1" conaffinity="1" condim="4" group="4" margin="0.001" solimp="0.8 0.9 0.01" solref="0.02 1"/>
    </default>
    <default class="pad">
      <geom contype="1" conaffinity="1" condim="4" group="1" margin="0.001" solimp="0.95 0.99 0.01" solref="0.01 1" friction="2 0.1 0.002"/>
    </default>
    <default class="door">
      <joint armature="0.001" damping="2" limited="true"/>
      <geom contype="1" conaffinity="1" condim="3" group="4" solimp="0.99 0.99 0.01" solref="0.01 1" rgba="0.3 0.3 1 0.5"/>
    </default>
  </default>

  <worldbody>
    <light directional="true" diffuse=".3 .3 .3" specular="0.3 0.3 0.3" pos="1 -1 1" dir="-1 1 -1"/>
    <body name="tablelink" pos="0 0.6 0">
      <geom name="table" type="box" size="0.7 0.4 0.46" pos="0 0 -0.46" contype="0" conaffinity="1" group="4" rgba="0.6 0.5 0.4 1"/>
    </body>
    <body name="RetainingWall" pos="0 0.6 0.06">
      <geom type="box" size="0.7 0.01 0.06" pos="0 -0.39 0" contype="0" conaffinity="1" condim="3"/>
      <geom type="box" size="0.7 0.01 0.06" pos="0 0.39 0" contype="0" conaffinity="1" condim="3"/>
      <geom type="box" size="0.01 0.38 0.06" pos="-0.69 0 0" contype="0" conaffinity="1" condim="3"/>
      <geom type="box" size="0.01 0.38 0.06" pos="0.69 0 0" contype="0" conaffinity="1" condim="3"/>
    </body>
    <geom name="floor" type="plane" size="4 4 0.1" pos="0 0 -0.913" contype="1" conaffinity="1" condim="3"/>

    <!-- Sawyer: base, pedestal and controller box are static; 7 unactuated hinges. -->
    <body name="base" childclass="arm">
      <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
      <body name="right_arm_base_link">
        <inertial pos="-0.0006241 -2.8025e-05 0.065404" quat="-0.209285 0.674441 0.227335 0.670558" mass="2.0687" diaginertia="0.00740351 0.00681776 0.00672942"/>
        <body name="right_l0" pos="0 0 0.08">
          <inertial pos="0.024366 0.010969 0.14363" quat="0.894823 0.00899958 -0.170275 0.412573" mass="5.3213" diaginertia="0.0651588 0.0510944 0.0186218"/>
          <joint name="right_j0" axis="0 0 1" range="-3.0503 3.0503"/>
          <body name="head" pos="0 0 0.2965">
            <inertial pos="0.0053207 -2.6549e-05 0.1021" quat="0.999993 7.08405e-05 -0.00359857 -0.000626247" mass="1.5795" diaginertia="0.0118334 0.00827089 0.00496574"/>
          </body>
          <body name="right_l1" pos="0.081 0.05 0.237" quat="0.5 -0.5 0.5 0.5">
            <inertial pos="-0.0030849 -0.026811 0.092521" quat="0.424888 0.891987 0.132364 -0.0794296" mass="4.505" diaginertia="0.0224339 0.0221624 0.0097097"/>
            <joint name="right_j1" axis="0 0 1" range="-3.8 -0.5"/>
            <body name="right_l2" pos="0 -0.14 0.1425" quat="0.707107 0.707107 0 0">
              <inertial pos="-0.00016044 -0.014967 0.13582" quat="0.707831 -0.0524761 0.0516007 0.702537" mass="1.745" diaginertia="0.0257928 0.025506 0.00292515"/>
              <joint name="right_j2" axis="0 0 1" range="-3.0426 3.0426"/>
              <body name="right_l3" pos="0 -0.042 0.26" quat="0.707107 -0.707107 0 0">
                <inertial pos="-0.0048135 -0.0281 -0.084154" quat="0.902999 0.385391 -0.0880901 0.168247" mass="2.5097" diaginertia="0.0102404 0.0096997 0.00369622"/>
                <joint name="right_j3" axis="0 0 1" range="-3.0439 3.0439"/>
                <body name="right_l4" pos="0 -0.125 -0.1265" quat="0.707107 0.707107 0 0">
                  <inertial pos="-0.0018844 0.0069001 0.1341" quat="0.803612 0.031257 -0.0298334 0.593582" mass="1.1136" diaginertia="0.0136549 0.0135493 0.00127353"/>
                  <joint name="right_j4" axis="0 0 1" range="-2.9761 2.9761"/>
                  <body name="right_l5" pos="0 0.031 0.275" quat="0.707107 -0.707107 0 0">
                    <inertial pos="0.0061133 -0.023697 0.076416" quat="0.404076 0.9135 0.0473125 0.00158335" mass="1.5625" diaginertia="0.00474131 0.00422857 0.00190672"/>
                    <joint name="right_j5" axis="0 0 1" range="-2.9761 2.9761"/>
                    <body name="right_l6" pos="0 -0.11 0.1053" quat="0.0616248 0.06163 -0.704416 0.704416">
                      <inertial pos="-8.0726e-06 0.0085838 -0.0049566" quat="0.479044 0.515636 -0.513069 0.491322" mass="0.3292" diaginertia="0.000360258 0.000311068 0.000214974"/>
                      <joint name="right_j6" axis="0 0 1" range="-4.7124 4.7124"/>
                      <body name="right_hand" pos="0 0 0.0245" quat="0.707107 0 0 0.707107">
                        <inertial pos="1e-08 1e-08 1e-08" quat="0.820473 0.339851 -0.17592 0.424708" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                        <!-- eGripperBase: the original's one colliding mesh, as a box at its compiled frame and size. -->
                        <geom name="eGripperBase" type="box" pos="0.00508 0.00044 0.05438" quat="0.53671 0.55063 -0.44630 0.45778"
                              size="0.0290 0.0398 0.0533" contype="1" conaffinity="1" group="1" rgba="0.5 0.1 0.1 1"/>
                        <body name="hand" pos="0 0 0.12" quat="-1 0 1 0">
                          <site name="endEffector" pos="0.04 0 0" size="0.01" rgba="1 1 1 0"/>
                          <body name="rightclaw" pos="0 -0.05 0">
                            <joint name="r_close" type="slide" axis="0 1 0" range="0 0.04" armature="100" damping="1000"/>
                            <geom name="rightclaw_it" class="claw" type="box" size="0.045 0.003 0.015" rgba="1 1 1 1"/>
                            <site name="rightEndEffector" pos="0.045 0 0" size="0.01" rgba="1 0 0 1"/>
                            <body name="rightpad" pos="0 0.003 0">
                              <geom name="rightpad_geom" class="pad" type="box" size="0.045 0.003 0.015" rgba="1 1 1 1"/>
                            </body>
                          </body>
                          <body name="leftclaw" pos="0 0.05 0">
                            <joint name="l_close" type="slide" axis="0 1 0" range="-0.03 0" armature="100" damping="1000"/>
                            <geom name="leftclaw_it" class="claw" type="box" size="0.045 0.003 0.015" rgba="0 1 1 1"/>
                            <site name="leftEndEffector" pos="0.045 0 0" size="0.01" rgba="1 0 0 1"/>
                            <body name="leftpad" pos="0 -0.003 0">
                              <geom name="leftpad_geom" class="pad" type="box" size="0.045 0.003 0.015" rgba="0 1 1 1"/>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    <body name="mocap" mocap="true" pos="0 0 0">
      <site name="mocap" size="0.01" rgba="0 0.5 0.5 0"/>
    </body>

    <!-- The door: frame (static in the door body) and panel on its hinge. -->
    <body name="door" pos="0 0.9 0.15" mocap="true">
      <body name="doorlockB" childclass="door">
        <geom type="box" size="0.016 0.106 0.15" pos="-0.204 0 0"/>
        <geom type="box" size="0.016 0.106 0.15" pos="0.204 0 0"/>
        <geom type="box" size="0.188 0.106 0.012" pos="0 0 0.138"/>
        <geom type="box" size="0.189 0.106 0.012" pos="0 0 -0.138"/>
        <geom type="box" size="0.188 0.012 0.126" pos="0 0.094 0"/>
        <body name="door_link" pos="-0.185 -0.1 0">
          <joint name="doorjoint" type="hinge" axis="0 0 1" range="-2 0"/>
          <geom name="panel" type="box" size="0.18 0.01 0.123" pos="0.185 0 0"/>
          <geom type="cylinder" size="0.028 0.012" pos="0.325 -0.006 0" euler="1.57 0 0"/>
          <geom type="cylinder" size="0.013 0.047" pos="0.325 -0.065 0" euler="1.57 0 0"/>
          <geom type="cylinder" size="0.019 0.075" pos="0.381 -0.12 0" euler="0 1.57 0"/>
          <geom type="cylinder" size="0.023 0.054" pos="0.395 -0.12 0" euler="0 1.57 0"/>
          <!-- The original observes the frame of its handle mesh geom; here that frame as a site. -->
          <site name="handle" pos="0.37572 -0.10714 0.00004" quat="0.15117 0.69076 -0.15062 0.69088" size="0.01" rgba="1 1 0 1"/>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <weld body1="mocap" body2="hand" solref="0.02 1"/>
  </equality>

  <actuator>
    <position name="r_close" joint="r_close" ctrllimited="true" ctrlrange="-1 1" kp="400"/>
    <position name="l_close" joint="l_close" ctrllimited="true" ctrlrange="-1 1" kp="400"/>
  </actuator>
</mujoco>
