<!-- HalfCheetah (Gym v2 / Gymnasium v5): Gymnasium's half_cheetah.xml written out again with
     the same physics: bodies, positions, capsule sizes and axis angles, joint ranges,
     damping, stiffness and armature, the joint and geom defaults, friction, solref/solimp,
     gears, control range, gravity, a 0.01 s Euler step (the environment takes 5 per step).
     Geom density 660.8849500774735 = 1000 * 14 / 21.1837 gives a total mass of 14, as Gym's
     (v2's) settotalmass="14" did. Dropped as purely visual: textures, materials, light,
     camera, rgba; also coordinate="local" (the default) and nuser_geom (unused).
     qpos/qvel: rootx, rootz, rooty, bthigh, bshin, bfoot, fthigh, fshin, ffoot; actuators
     (torques): bthigh, bshin, bfoot, fthigh, fshin, ffoot. -->
<mujoco model="half-cheetah">
  <compiler angle="radian" inertiafromgeom="true"/>
  <default>
    <joint armature=".1" damping=".01" limited="true" solimplimit="0 .8 .03" solreflimit=".02 1"
           stiffness="8"/>
    <geom density="660.8849500774735" conaffinity="0" condim="3" contype="1" friction=".4 .1 .1"
          solimp="0.0 0.8 0.01" solref="0.02 1"/>
    <motor ctrllimited="true" ctrlrange="-1 1"/>
  </default>
  <!-- The original asks for nstack="300000" (2.4 MB per mjData, allocated and cleared for
       every new environment). Only the 8 body capsules touch anything, the floor, with at
       most 2 contacts each (condim 3, pyramidal: 4 rows each), plus 6 joint limits: at most
       16 contacts and 70 constraint rows. Measured with MuJoCo 2.2.2: 200 random-action
       episodes of 1000 steps use at most 6 contacts, 26 rows and 488 stack numbers; the
       cheetah buried in the floor with every joint past a limit 16 contacts, 70 rows and 796
       numbers (nstack="700" then fails; tests/unit/test_env_half_cheetah.cpp). -->
  <size njmax="100" nconmax="20" nstack="4000"/>
  <option gravity="0 0 -9.81" timestep="0.01"/>
  <worldbody>
    <geom conaffinity="1" condim="3" name="floor" pos="0 0 0" size="40 40 40" type="plane"/>
    <body name="torso" pos="0 0 .7">
      <joint armature="0" axis="1 0 0" damping="0" limited="false" name="rootx" pos="0 0 0"
             stiffness="0" type="slide"/>
      <joint armature="0" axis="0 0 1" damping="0" limited="false" name="rootz" pos="0 0 0"
             stiffness="0" type="slide"/>
      <joint armature="0" axis="0 1 0" damping="0" limited="false" name="rooty" pos="0 0 0"
             stiffness="0" type="hinge"/>
      <geom fromto="-.5 0 0 .5 0 0" name="torso" size="0.046" type="capsule"/>
      <geom axisangle="0 1 0 .87" name="head" pos=".6 0 .1" size="0.046 .15" type="capsule"/>
      <body name="bthigh" pos="-.5 0 0">
        <joint axis="0 1 0" damping="6" name="bthigh" pos="0 0 0" range="-.52 1.05"
               stiffness="240" type="hinge"/>
        <geom axisangle="0 1 0 -3.8" name="bthigh" pos=".1 0 -.13" size="0.046 .145"
              type="capsule"/>
        <body name="bshin" pos=".16 0 -.25">
          <joint axis="0 1 0" damping="4.5" name="bshin" pos="0 0 0" range="-.785 .785"
                 stiffness="180" type="hinge"/>
          <geom axisangle="0 1 0 -2.03" name="bshin" pos="-.14 0 -.07" size="0.046 .15"
                type="capsule"/>
          <body name="bfoot" pos="-.28 0 -.14">
            <joint axis="0 1 0" damping="3" name="bfoot" pos="0 0 0" range="-.4 .785"
                   stiffness="120" type="hinge"/>
            <geom axisangle="0 1 0 -.27" name="bfoot" pos=".03 0 -.097" size="0.046 .094"
                  type="capsule"/>
          </body>
        </body>
      </body>
      <body name="fthigh" pos=".5 0 0">
        <joint axis="0 1 0" damping="4.5" name="fthigh" pos="0 0 0" range="-1 .7"
               stiffness="180" type="hinge"/>
        <geom axisangle="0 1 0 .52" name="fthigh" pos="-.07 0 -.12" size="0.046 .133"
              type="capsule"/>
        <body name="fshin" pos="-.14 0 -.24">
          <joint axis="0 1 0" damping="3" name="fshin" pos="0 0 0" range="-1.2 .87"
                 stiffness="120" type="hinge"/>
          <geom axisangle="0 1 0 -.6" name="fshin" pos=".065 0 -.09" size="0.046 .106"
                type="capsule"/>
          <body name="ffoot" pos=".13 0 -.18">
            <joint axis="0 1 0" damping="1.5" name="ffoot" pos="0 0 0" range="-.5 .5"
                   stiffness="60" type="hinge"/>
            <geom axisangle="0 1 0 -.6" name="ffoot" pos=".045 0 -.07" size="0.046 .07"
                  type="capsule"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor gear="120" joint="bthigh" name="bthigh"/>
    <motor gear="90" joint="bshin" name="bshin"/>
    <motor gear="60" joint="bfoot" name="bfoot"/>
    <motor gear="120" joint="fthigh" name="fthigh"/>
    <motor gear="60" joint="fshin" name="fshin"/>
    <motor gear="30" joint="ffoot" name="ffoot"/>
  </actuator>
</mujoco>
