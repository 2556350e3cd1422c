<!-- Gymnasium InvertedPendulum-v5 (its inverted_pendulum.xml, written out again): RK4 with
     a 0.02 s step, joint damping 1, hinge limited to +-90 degrees, control clamped to +-3. -->
<mujoco model="invpend-v5">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option gravity="0 0 -9.81" timestep="0.02" integrator="RK4"/>
  <!-- MuJoCo 2.2 sizes mjData for 500 constraint rows and a stack of 1e6 numbers (3 MB
       here), which mj_makeData allocates and clears for every new environment. This model
       has no contacts (contype 0) and two joint limits: at most 2 constraint rows. -->
  <size njmax="20" nconmax="10" nstack="4000"/>
  <default>
    <joint armature="0" damping="1" limited="true"/>
    <geom contype="0" conaffinity="0" density="1000" friction="1 0.1 0.1"/>
  </default>
  <worldbody>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" pos="0 0 0" range="-1 1"/>
      <geom name="cart" type="capsule" fromto="-0.1 0 0 0.1 0 0" size="0.1"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0" range="-90 90"/>
        <geom name="cpole" type="capsule" fromto="0 0 0 0.001 0 0.6" size="0.049"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="slide" joint="slider" gear="100" ctrllimited="true" ctrlrange="-3 3"/>
  </actuator>
</mujoco>
