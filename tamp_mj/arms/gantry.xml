<!--
  gantry: a Cartesian gantry arm, carrying a parallel gripper.

  Kinematic chain: carriage_x (slide x, along the shelves) > carriage_z (slide z, height) >
  boom (slide y, depth; its front end is the RDDL arm's tip) > hand (slides "reach" in y, a
  telescoping wrist that carries the finger pads ahead of the tip; "shift" in x, which centres
  the pads on a can beside the arm's centre line; "lower" down, from above the cans onto one) >
  pad_left, pad_right (slide x, coupled to open symmetrically about the hand).

  The hand grasps from above: it travels raised over every can, and its pads only come down
  around the can they grasp, inside that can's RDDL footprint. So nothing of the robot but the
  boom is ever at a can's height outside the footprints the domain gives the arm and its can.

  Joint values are world metres: arm_x is the boom's centre line, arm_y its tip, arm_z the top
  of the board the arm works on (the boom sits at a can's mid-height above it, the raised hand's
  pads above a can's top, the lowered pads around a can's upper part).
  tamp_mj/arms/gantry.py loads this file, sizes the boom, pads and joint ranges from an RDDL instance,
  and attaches it to the rack (models/rack.xml); the numbers below are those of the paper's instances
  (10 x 10 shelves, a 1-wide arm, 0.05 m per RDDL unit), so the file also loads on its own.

  Collision bits: 1 static world (floor, boards), 2 cans, 4 robot. The robot collides with the
  world and with cans, never with itself.
-->
<mujoco model="gantry">
  <compiler angle="radian" autolimits="true"/>
  <asset>
    <material name="steel" rgba="0.55 0.57 0.60 1"/>
    <material name="arm" rgba="0.12 0.12 0.14 1"/>
    <material name="pad" rgba="0.85 0.55 0.10 1"/>
  </asset>
  <default>
    <default class="shelf_arm">
      <joint type="slide" armature="0.05" damping="1"/>
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0" material="arm"/>
      </default>
      <default class="collision">
        <geom type="box" contype="4" conaffinity="1" group="3" density="0"/>
        <default class="pad">
          <geom friction="1.0 0.02 0.001" condim="4" solref="0.004 1"/>
        </default>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="gantry" childclass="shelf_arm">
      <geom name="rail" class="visual" size="0.45 0.03 0.01" pos="0 -0.45 0.01" material="steel"/>
      <body name="carriage_x" gravcomp="1">
        <joint name="arm_x" axis="1 0 0" range="-0.225 0.225"/>
        <inertial pos="0 -0.45 0.3" mass="4" diaginertia="0.1 0.1 0.1"/>
        <geom name="column" class="visual" size="0.025 0.025 0.4" pos="0 -0.45 0.4" material="steel"/>
        <body name="carriage_z" gravcomp="1">
          <joint name="arm_z" axis="0 0 1" range="0 0.6"/>
          <inertial pos="0 -0.45 0.05" mass="2" diaginertia="0.02 0.02 0.02"/>
          <geom name="block" class="visual" size="0.04 0.04 0.04" pos="0 -0.45 0.05" material="steel"/>
          <body name="boom" gravcomp="1">
            <joint name="arm_y" axis="0 1 0" range="-0.3 0.55"/>
            <inertial pos="0 -0.45 0.05" mass="0.5" diaginertia="0.01 0.01 0.001"/>
            <geom name="boom" class="visual" size="0.0225 0.45 0.02" pos="0 -0.45 0.05"/>
            <geom name="boom_collision" class="collision" size="0.0225 0.45 0.02" pos="0 -0.45 0.05"/>
            <site name="tip" pos="0 0 0.05" size="0.004" rgba="1 1 1 1"/>
            <body name="hand" pos="0 -0.019 0.13" gravcomp="1">
              <joint name="reach" axis="0 1 0" range="0 0.14"/>
              <joint name="shift" axis="1 0 0" range="-0.025 0.025"/>
              <joint name="lower" axis="0 0 -1" range="0 0.045"/>
              <inertial pos="0 0 0" mass="0.2" diaginertia="0.001 0.001 0.001"/>
              <site name="tool" pos="0 0 0" size="0.004" rgba="0 1 0 1"/>
              <geom name="palm" class="visual" size="0.025 0.019 0.0035" pos="0 0 0.0235" material="steel"/>
              <geom name="wrist" class="visual" size="0.003 0.07 0.003" pos="0 -0.07 0.0235" material="steel"/>
              <body name="pad_left" gravcomp="1">
                <joint name="pad_left" axis="-1 0 0" range="0 0.04"/>
                <inertial pos="-0.001 0 0" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
                <geom name="pad_left" class="visual" size="0.001 0.019 0.02" pos="-0.001 0 0" material="pad"/>
                <geom name="pad_left_collision" class="pad" size="0.001 0.019 0.02" pos="-0.001 0 0"/>
              </body>
              <body name="pad_right" gravcomp="1">
                <joint name="pad_right" axis="1 0 0" range="0 0.04"/>
                <inertial pos="0.001 0 0" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
                <geom name="pad_right" class="visual" size="0.001 0.019 0.02" pos="0.001 0 0" material="pad"/>
                <geom name="pad_right_collision" class="pad" size="0.001 0.019 0.02" pos="0.001 0 0"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>


  <tendon>
    <!-- The gripper's opening: the mean of the two pads' travel. -->
    <fixed name="grip">
      <joint joint="pad_left" coef="0.5"/>
      <joint joint="pad_right" coef="0.5"/>
    </fixed>
  </tendon>

  <equality>
    <!-- The pads open and close symmetrically, so a closing grasp centres the can on the boom. -->
    <joint name="pads_coupled" joint1="pad_left" joint2="pad_right" solref="0.005 1"/>
  </equality>

  <actuator>
    <position name="arm_x" class="shelf_arm" joint="arm_x" kp="3000" kv="300" forcerange="-150 150"/>
    <position name="arm_z" class="shelf_arm" joint="arm_z" kp="3000" kv="200" forcerange="-150 150"/>
    <position name="arm_y" class="shelf_arm" joint="arm_y" kp="2000" kv="90" forcerange="-100 100"/>
    <position name="reach" class="shelf_arm" joint="reach" kp="1000" kv="45" forcerange="-40 40"/>
    <position name="shift" class="shelf_arm" joint="shift" kp="1000" kv="45" forcerange="-40 40"/>
    <!-- Stiff: a held can's weight hangs on it (0.3 mm of sag). -->
    <position name="lower" class="shelf_arm" joint="lower" kp="3000" kv="60" forcerange="-60 60"/>
    <!-- Force-limited: the pads squeeze a can with at most 10 N (on the tendon). -->
    <position name="grip" class="shelf_arm" tendon="grip" kp="600" kv="15" forcerange="-10 10"/>
  </actuator>

  <keyframe>
    <!-- Safe position (tip 5 units in front of the shelves), bottom shelf, hand raised, pads closed. -->
    <key name="home" qpos="-0.225 0.3 -0.25 0 0 0 0 0" ctrl="-0.225 0.3 -0.25 0 0 0 0"/>
  </keyframe>
</mujoco>
