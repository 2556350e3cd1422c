<!-- RoboschoolInvertedPendulum-v1 rebuilt for MuJoCo (spec/tasks.md section 1).
     Roboschool ran a Bullet multibody; this model reproduces it closely enough that the
     published trained circuit balances for the full 1000 steps. -->
<mujoco model="invpend-roboschool">
  <compiler angle="radian" inertiafromgeom="true"/>
  <!-- One Euler step of 0.0165 s per environment step. -->
  <option gravity="0 0 -9.8" timestep="0.0165" integrator="Euler"/>
  <!-- MuJoCo 2.2 sizes mjData for 500 constraint rows and a stack of 1e6 numbers (3 MB
       here), which mj_makeData allocates and clears for every new environment. This model
       has no contacts (contype 0) and two joint limits: at most 2 constraint rows. -->
  <size njmax="20" nconmax="10" nstack="4000"/>
  <default>
    <joint damping="0" armature="0"/>
    <!-- No contacts at all: the pendulum never touches anything. -->
    <geom contype="0" conaffinity="0" density="1000"/>
  </default>
  <worldbody>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" limited="true" range="-1 1"/>
      <!-- radius 0.1, half-length 0.1, lying along x: 10.472 kg -->
      <geom name="cart" type="capsule" fromto="-0.1 0 0 0.1 0 0" size="0.1"/>
      <body name="pole" pos="0 0 0">
        <!-- Positive angles about +y tip the pole towards +x. -->
        <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0" limited="false"/>
        <!-- 5.0186 kg -->
        <geom name="pole" type="capsule" fromto="0 0 0 0.001 0 0.6" size="0.049"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <!-- MuJoCo 2.2.2 ignores ctrlrange unless ctrllimited is set. Force = 100 * clip(a, -1, 1). -->
    <motor name="slide" joint="slider" gear="100" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
