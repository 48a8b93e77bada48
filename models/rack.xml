<!--
  rack: the world every arm works in: floor, lights, two cameras, the materials of the shelves
  and cans, and the physics options. tamp_mj/scene.py loads it, adds one board per RDDL shelf and
  a cylinder per can, and attaches an arm from tamp_mj/arms/ (its .xml beside its .py).

  Collision bits: 1 static world (floor, boards), 2 cans, 4 robot. An arm collides with the world
  and with cans, never with itself.
-->
<mujoco model="rack">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <visual>
    <global offwidth="1280" offheight="960" azimuth="135" elevation="-25"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.80" rgb2="0.74 0.74 0.72"
      width="300" height="300"/>
    <material name="floor" texture="grid" texrepeat="8 8" reflectance="0"/>
    <material name="wood" rgba="0.55 0.36 0.20 1"/>
    <material name="can" rgba="0.80 0.12 0.10 1"/>
  </asset>

  <default>
    <default class="world">
      <geom contype="1" conaffinity="0" friction="0.6 0.005 0.0001"/>
    </default>
    <!-- Every can weighs 100 g whatever its size: RDDL has no masses, and a fixed load keeps the
         arm's servos as accurate with a wide can as with a narrow one. -->
    <default class="can">
      <geom type="cylinder" contype="2" conaffinity="7" condim="4" mass="0.1" material="can"
        friction="0.6 0.005 0.0001"/>
    </default>
  </default>

  <worldbody>
    <light name="key" pos="0.6 -1.2 1.8" dir="-0.3 0.6 -1" directional="true" castshadow="false"
      diffuse="0.6 0.6 0.6"/>
    <light name="fill" pos="-0.8 -0.5 1.5" dir="0.4 0.3 -1" directional="true" castshadow="false"
      diffuse="0.3 0.3 0.3"/>
    <geom name="floor" class="world" type="plane" size="0 0 0.05" material="floor"/>

    <camera name="front_three_quarter" pos="1.1 -1.1 1.0" xyaxes="0.707 0.707 0 -0.33 0.33 0.88"/>
    <camera name="into_shelves" pos="0 -1.3 0.55" xyaxes="1 0 0 0 0.26 0.97"/>

  </worldbody>
</mujoco>
