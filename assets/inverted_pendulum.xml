<!-- Inverted pendulum on a cart (Gymnasium InvertedPendulum-v4 semantics, action scaled to [-1, 1]):
     a small task of ours for tests that must learn in seconds. -->
<mujoco model="inverted_pendulum">
  <compiler inertiafromgeom="true" autolimits="true"/>
  <option integrator="RK4" timestep="0.02" gravity="0 0 -9.81"/>
  <default>
    <joint armature="0" damping="1" limited="true"/>
    <geom contype="0" friction="1 0.1 0.1" rgba="0.7 0.7 0 1"/>
  </default>
  <worldbody>
    <geom name="rail" type="capsule" size="0.02 1" pos="0 0 0" quat="0.707 0 0.707 0" rgba="0.3 0.3 0.7 1"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" pos="0 0 0" range="-1 1"/>
      <geom name="cart_geom" type="capsule" size="0.1 0.1" pos="0 0 0" quat="0.707 0 0.707 0"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0" range="-90 90"/>
        <geom name="pole_geom" type="capsule" size="0.049" fromto="0 0 0 0.001 0 0.6" rgba="0 0.7 0.7 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="slide" joint="slider" gear="300" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
