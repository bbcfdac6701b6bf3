<!-- ARMAR-III at its counter, for viewing: python -m mujoco.viewer --mjcf=scene.xml -->
<mujoco model="armar3_hand scene">
  <include file="armar3_hand.xml"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <statistic center="0.5 -0.2 1.0" extent="1.5"/>
  <visual><headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3"/></visual>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.05" rgba="0.35 0.37 0.4 1"/>
    <geom name="counter" type="box" size="0.3 0.6 0.015" pos="0.65 -0.15 0.835" rgba="0.55 0.4 0.25 1"/>
  </worldbody>
  <keyframe>
    <key name="home" qpos="-0.4 0.7 0 -1.5 0.3 0 0.4 0 0 0 0 0 0 0 1.183333 1.183333 1.183333 1.183333" ctrl="-0.4 0.7 0 -1.5 0.3 0 0.4 0 0 0 0 1 1"/>
  </keyframe>
</mujoco>
