<!-- The robot on a floor, for viewing: python -m mujoco.viewer --mjcf=scene.xml -->
<mujoco model="rx60_parallel scene">
  <include file="rx60_parallel.xml"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <statistic center="0.3 0 0.4" extent="1.2"/>
  <visual><headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3"/></visual>
  <asset>
    <texture type="2d" name="grid" builtin="checker" rgb1="0.3 0.35 0.4" rgb2="0.2 0.25 0.3"
             width="300" height="300" mark="edge" markrgb="0.8 0.8 0.8"/>
    <material name="floor" texture="grid" texrepeat="5 5" reflectance="0.1"/>
  </asset>
  <worldbody>
    <light pos="0 0 2.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.05" material="floor"/>
  </worldbody>
  <keyframe>
    <key name="home" qpos="0 0.5 1.1 0 1.54159 0 0.034 0.034" ctrl="0 0.5 1.1 0 1.54159 0 0.068"/>
  </keyframe>
</mujoco>
