<mujoco model="scheetah_rigid_scene">
  <include file="scheetah_rigid.xml" />
  <visual>
    <global offwidth="1280" offheight="720" azimuth="130" elevation="-20" />
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" />
  </visual>
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.6 0.75 0.9" rgb2="0.1 0.15 0.2" width="256" height="256" />
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.7 0.7 0.68" width="512" height="512" mark="edge" markrgb="0.5 0.5 0.5" />
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true" />
  </asset>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1" directional="true" />
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="0" conaffinity="1" friction="1.0 0.005 0.0001" solref="0.01 1" />
  </worldbody>
</mujoco>
