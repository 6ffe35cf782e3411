<mujoco model="hitogata_body">
  <compiler angle="radian" inertiafromgeom="false"/>

  <option timestep="0.00416667"/>

  <statistic extent="2" center="0 0 0.835988"/>

  <visual>
    <global offwidth="1920" offheight="1080"/>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.35 0.35 0.35"/>
  </visual>

  <asset>
    <texture type="2d" colorspace="auto" name="grid" builtin="checker" mark="edge" rgb1="0.32 0.36 0.4" rgb2="0.22 0.25 0.28" markrgb="0.6 0.6 0.6" width="512" height="512"/>
    <texture type="skybox" colorspace="auto" name="sky" builtin="gradient" rgb1="0.55 0.65 0.75" rgb2="0.1 0.12 0.15" width="256" height="1536"/>
    <material name="floor" texture="grid" texrepeat="2 2" texuniform="true" reflectance="0.1"/>
    <material name="skin" specular="0.2" rgba="0.85 0.72 0.62 1"/>
    <material name="left" specular="0.2" rgba="0.35 0.55 0.85 1"/>
    <material name="right" specular="0.2" rgba="0.85 0.4 0.35 1"/>
    <material name="trunk" specular="0.2" rgba="0.55 0.6 0.55 1"/>
  </asset>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" contype="0" material="floor"/>
    <light name="key" pos="2 -2 4" dir="-0.450473 0.450473 -0.77081"/>
    <light name="fill" castshadow="false" pos="-2 2 3" dir="0.502519 -0.502519 -0.703526" diffuse="0.35 0.35 0.35"/>
    <body name="pelvis" pos="0 0 0.928876">
      <inertial pos="0 0 0.0568971" quat="0.707107 0.707107 0 0" mass="7.819" diaginertia="0.0634306 0.0577863 0.0509157"/>
      <joint name="root" type="free"/>
      <geom name="pelvis" size="0.1225 0.0907266" pos="0 0 0.0557266" quat="0 1 0 0" type="cylinder" conaffinity="0" material="trunk"/>
      <body name="torso" pos="0 0 0.146453">
        <inertial pos="0 0 0.251505" mass="22.603" diaginertia="0.869259 0.620519 0.404799"/>
        <joint name="torso_x" range="-0.610865 0.610865" axis="1 0 0" limited="true"/>
        <joint name="torso_y" range="-0.523599 1.39626" axis="0 1 0" limited="true"/>
        <joint name="torso_z" range="-0.785398 0.785398" limited="true"/>
        <geom name="torso" size="0.14 0.229983" pos="0 0 0.229983" quat="0 1 0 0" type="cylinder" conaffinity="0" material="trunk"/>
        <body name="head" pos="0 0 0.459966">
          <inertial pos="0 0 0.122029" quat="0.707107 0 0 0.707107" mass="4.858" diaginertia="0.0287351 0.0265874 0.0197275"/>
          <joint name="neck_x" range="-0.785398 0.785398" axis="1 0 0" limited="true"/>
          <joint name="neck_y" range="-1.0472 0.872665" axis="0 1 0" limited="true"/>
          <joint name="neck_z" range="-1.39626 1.39626" limited="true"/>
          <geom name="neck" size="0.0525 0.0427272" pos="0 0 0.0427272" quat="0 1 0 0" type="cylinder" conaffinity="0" material="skin"/>
          <geom name="head" size="0.105 0.0875 0.0976623" pos="0 0 0.146493" type="ellipsoid" conaffinity="0" material="skin"/>
        </body>
        <body name="upper_arm_l" pos="0 0.1813 0.407466">
          <inertial pos="0 0 -0.163438" mass="1.897" diaginertia="0.012354 0.0110059 0.00379694"/>
          <joint name="shoulder_l_x" range="-0.872665 3.14159" axis="1 0 0" limited="true"/>
          <joint name="shoulder_l_y" range="-3.14159 1.0472" axis="0 1 0" limited="true"/>
          <joint name="shoulder_l_z" range="-1.5708 1.5708" limited="true"/>
          <geom name="upper_arm_l" size="0.04375 0.141578" pos="0 0 -0.141578" type="cylinder" conaffinity="0" material="left"/>
          <body name="forearm_l" pos="0 0 -0.283156">
            <inertial pos="0 0 -0.182472" mass="1.561" diaginertia="0.0219286 0.021015 0.00172843"/>
            <joint name="elbow_l_x" range="-0.261799 0.261799" axis="1 0 0" limited="true"/>
            <joint name="elbow_l_y" range="-2.61799 0.174533" axis="0 1 0" limited="true"/>
            <joint name="elbow_l_z" range="-1.5708 1.5708" limited="true"/>
            <geom name="forearm_l" size="0.035 0.135145" pos="0 0 -0.135145" type="cylinder" conaffinity="0" material="left"/>
            <geom name="hand_l" size="0.04375 0.014 0.0945" pos="0 0 -0.36479" type="box" conaffinity="0" material="left"/>
          </body>
        </body>
        <body name="upper_arm_r" pos="0 -0.1813 0.407466">
          <inertial pos="0 0 -0.163438" mass="1.897" diaginertia="0.012354 0.0110059 0.00379694"/>
          <joint name="shoulder_r_x" range="-3.14159 0.872665" axis="1 0 0" limited="true"/>
          <joint name="shoulder_r_y" range="-3.14159 1.0472" axis="0 1 0" limited="true"/>
          <joint name="shoulder_r_z" range="-1.5708 1.5708" limited="true"/>
          <geom name="upper_arm_r" size="0.04375 0.141578" pos="0 0 -0.141578" type="cylinder" conaffinity="0" material="right"/>
          <body name="forearm_r" pos="0 0 -0.283156">
            <inertial pos="0 0 -0.182472" mass="1.561" diaginertia="0.0219286 0.021015 0.00172843"/>
            <joint name="elbow_r_x" range="-0.261799 0.261799" axis="1 0 0" limited="true"/>
            <joint name="elbow_r_y" range="-2.61799 0.174533" axis="0 1 0" limited="true"/>
            <joint name="elbow_r_z" range="-1.5708 1.5708" limited="true"/>
            <geom name="forearm_r" size="0.035 0.135145" pos="0 0 -0.135145" type="cylinder" conaffinity="0" material="right"/>
            <geom name="hand_r" size="0.04375 0.014 0.0945" pos="0 0 -0.36479" type="box" conaffinity="0" material="right"/>
          </body>
        </body>
      </body>
      <body name="thigh_l" pos="0 0.0835625 0">
        <inertial pos="0 0 -0.173785" mass="9.912" diaginertia="0.193227 0.193227 0.0396323"/>
        <joint name="hip_l_x" range="-0.523599 0.785398" axis="1 0 0" limited="true"/>
        <joint name="hip_l_y" range="-2.18166 0.523599" axis="0 1 0" limited="true"/>
        <joint name="hip_l_z" range="-0.785398 0.785398" limited="true"/>
        <geom name="thigh_l" size="0.06475 0.212191" pos="0 0 -0.212191" type="cylinder" conaffinity="0" material="left"/>
        <body name="shank_l" pos="0 0 -0.424383">
          <inertial pos="0.0150588 0 -0.260821" quat="0.705086 -0.0534224 -0.0534224 0.705086" mass="3.99" diaginertia="0.097931 0.0958526 0.0113236"/>
          <joint name="knee_l_x" range="-0.261799 0.261799" axis="1 0 0" limited="true"/>
          <joint name="knee_l_y" range="-0.174533 2.61799" axis="0 1 0" limited="true"/>
          <joint name="knee_l_z" range="-0.698132 0.698132" limited="true"/>
          <geom name="shank_l" size="0.049 0.218122" pos="0 0 -0.218122" type="cylinder" conaffinity="0" material="left"/>
          <geom name="foot_l" size="0.129717 0.048125 0.034125" pos="0.0778303 0 -0.470369" type="box" conaffinity="0" material="left"/>
        </body>
      </body>
      <body name="thigh_r" pos="0 -0.0835625 0">
        <inertial pos="0 0 -0.173785" mass="9.912" diaginertia="0.193227 0.193227 0.0396323"/>
        <joint name="hip_r_x" range="-0.785398 0.523599" axis="1 0 0" limited="true"/>
        <joint name="hip_r_y" range="-2.18166 0.523599" axis="0 1 0" limited="true"/>
        <joint name="hip_r_z" range="-0.785398 0.785398" limited="true"/>
        <geom name="thigh_r" size="0.06475 0.212191" pos="0 0 -0.212191" type="cylinder" conaffinity="0" material="right"/>
        <body name="shank_r" pos="0 0 -0.424383">
          <inertial pos="0.0150588 0 -0.260821" quat="0.705086 -0.0534224 -0.0534224 0.705086" mass="3.99" diaginertia="0.097931 0.0958526 0.0113236"/>
          <joint name="knee_r_x" range="-0.261799 0.261799" axis="1 0 0" limited="true"/>
          <joint name="knee_r_y" range="-0.174533 2.61799" axis="0 1 0" limited="true"/>
          <joint name="knee_r_z" range="-0.698132 0.698132" limited="true"/>
          <geom name="shank_r" size="0.049 0.218122" pos="0 0 -0.218122" type="cylinder" conaffinity="0" material="right"/>
          <geom name="foot_r" size="0.129717 0.048125 0.034125" pos="0.0778303 0 -0.470369" type="box" conaffinity="0" material="right"/>
        </body>
      </body>
    </body>
  </worldbody>

  <custom>
    <numeric name="height_m" size="1" data="1.75"/>
    <numeric name="mass_kg" size="1" data="70"/>
    <text name="sex" data="male"/>
  </custom>
</mujoco>
