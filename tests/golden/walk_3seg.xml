<mujoco model="centipede">
  <compiler angle="radian"/>

  <option timestep="0.02" tolerance="1e-06" gravity="0 0 -24.525" integrator="discrete" cone="elliptic" iterations="20" ls_iterations="10"/>

  <visual>
    <global offwidth="1280" offheight="960"/>
  </visual>

  <asset>
    <texture type="2d" colorspace="auto" name="grid" builtin="checker" rgb1="0.82 0.84 0.8" rgb2="0.72 0.75 0.7" width="256" height="256"/>
    <material name="grid" texture="grid" texuniform="true"/>
  </asset>

  <worldbody>
    <geom name="floor" size="0 0 1" type="plane" contype="0" friction="0.7" solref="0.04" material="grid"/>
    <camera name="follow" quat="0.869271 0.448635 -0.0952069 -0.184472" pos="-3 -9 7.65" mode="trackcom" fovy="50"/>
    <light name="sun" castshadow="false" pos="0 0 30" dir="0.188144 0.282216 -0.940721" type="directional"/>
    <body name="seg01" pos="1 0 0.65">
      <joint name="root" type="free"/>
      <geom name="seg01_back" size="0.15" pos="-0.5 0 0" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
      <geom name="seg01_left" size="0.15" pos="0 0.5 0" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
      <geom name="seg01_right" size="0.15" pos="0 -0.5 0" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
      <geom name="seg01_top" size="0.15" pos="0 0 0.5" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
      <geom name="seg01_bottom" size="0.15" pos="0 0 -0.5" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
      <geom size="0.04 0.353553" pos="0.25 0.25 0" quat="0.707107 0.5 0.5 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
      <geom size="0.04 0.353553" pos="-0.25 0.25 0" quat="0.707107 -0.5 0.5 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
      <geom size="0.04 0.353553" pos="-0.25 -0.25 0" quat="0.707107 -0.5 -0.5 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
      <geom size="0.04 0.353553" pos="0.25 -0.25 0" quat="0.707107 0.5 -0.5 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
      <geom size="0.04 0.353553" pos="0 0.25 0.25" quat="0.92388 0.382683 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
      <geom size="0.04 0.353553" pos="0 -0.25 0.25" quat="0.92388 -0.382683 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
      <geom size="0.04 0.353553" pos="0 0.25 -0.25" quat="0.382683 0.92388 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
      <geom size="0.04 0.353553" pos="0 -0.25 -0.25" quat="0.382683 -0.92388 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
      <geom size="0.04 0.353553" pos="0.25 0 0.25" quat="0.92388 0 -0.382683 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
      <geom size="0.04 0.353553" pos="-0.25 0 0.25" quat="0.92388 0 0.382683 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
      <site name="seg01_front" size="0.05" pos="0.5 0 0"/>
      <site name="seg01_back" size="0.05" pos="-0.5 0 0"/>
      <site name="seg01_left" size="0.05" pos="0 0.5 0"/>
      <site name="seg01_right" size="0.05" pos="0 -0.5 0"/>
      <site name="seg01_top" size="0.05" pos="0 0 0.5"/>
      <site name="seg01_bottom" size="0.05" pos="0 0 -0.5"/>
      <body name="seg01_left_hip" pos="0 0.5 -0.5">
        <inertial pos="0 0.6 0" mass="0.05" diaginertia="0.00045 0.00045 0.00045"/>
        <joint name="seg01_left_hip" damping="255"/>
        <geom size="0.05 0.3" pos="0 0.3 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.35 0.22 0.12 1"/>
        <geom name="seg01_left_hip_point" size="0.15" pos="0 0.6 0" conaffinity="0" friction="0.7" rgba="0.35 0.22 0.12 1"/>
        <body name="seg01_left_knee" pos="0 0.6 0">
          <inertial pos="0 1.4 0" mass="0.05" diaginertia="0.00045 0.00045 0.00045"/>
          <joint name="seg01_left_knee" damping="105" axis="1 0 0"/>
          <geom size="0.04 0.7" pos="0 0.7 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.35 0.22 0.12 1"/>
          <geom name="seg01_left_foot" size="0.15" pos="0 1.4 0" conaffinity="0" friction="5" rgba="0.15 0.15 0.15 1"/>
        </body>
      </body>
      <body name="seg01_right_hip" pos="0 -0.5 -0.5">
        <inertial pos="0 -0.6 0" mass="0.05" diaginertia="0.00045 0.00045 0.00045"/>
        <joint name="seg01_right_hip" damping="255" axis="0 0 -1"/>
        <geom size="0.05 0.3" pos="0 -0.3 0" quat="0.707107 -0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.35 0.22 0.12 1"/>
        <geom name="seg01_right_hip_point" size="0.15" pos="0 -0.6 0" conaffinity="0" friction="0.7" rgba="0.35 0.22 0.12 1"/>
        <body name="seg01_right_knee" pos="0 -0.6 0">
          <inertial pos="0 -1.4 0" mass="0.05" diaginertia="0.00045 0.00045 0.00045"/>
          <joint name="seg01_right_knee" damping="105" axis="-1 0 0"/>
          <geom size="0.04 0.7" pos="0 -0.7 0" quat="0.707107 -0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.35 0.22 0.12 1"/>
          <geom name="seg01_right_foot" size="0.15" pos="0 -1.4 0" conaffinity="0" friction="5" rgba="0.15 0.15 0.15 1"/>
        </body>
      </body>
      <body name="seg02" pos="1 0 0">
        <joint name="conn01_slide" type="slide" stiffness="6600" range="-0.7 0.7" damping="330" pos="-0.5 0 0" axis="1 0 0" limited="true"/>
        <joint name="conn01_yaw" stiffness="1800" range="-0.7 0.7" damping="90" pos="-0.5 0 0" limited="true"/>
        <joint name="conn01_pitch" stiffness="2750" damping="137.5" pos="-0.5 0 0" axis="0 1 0"/>
        <geom name="seg02_front" size="0.15" pos="0.5 0 0" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
        <geom name="seg02_back" size="0.15" pos="-0.5 0 0" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
        <geom name="seg02_left" size="0.15" pos="0 0.5 0" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
        <geom name="seg02_right" size="0.15" pos="0 -0.5 0" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
        <geom name="seg02_top" size="0.15" pos="0 0 0.5" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
        <geom name="seg02_bottom" size="0.15" pos="0 0 -0.5" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0.25 0.25 0" quat="0.707107 0.5 0.5 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="-0.25 0.25 0" quat="0.707107 -0.5 0.5 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="-0.25 -0.25 0" quat="0.707107 -0.5 -0.5 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0.25 -0.25 0" quat="0.707107 0.5 -0.5 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0 0.25 0.25" quat="0.92388 0.382683 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0 -0.25 0.25" quat="0.92388 -0.382683 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0 0.25 -0.25" quat="0.382683 0.92388 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0 -0.25 -0.25" quat="0.382683 -0.92388 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0.25 0 0.25" quat="0.92388 0 -0.382683 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="-0.25 0 0.25" quat="0.92388 0 0.382683 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <site name="seg02_front" size="0.05" pos="0.5 0 0"/>
        <site name="seg02_back" size="0.05" pos="-0.5 0 0"/>
        <site name="seg02_left" size="0.05" pos="0 0.5 0"/>
        <site name="seg02_right" size="0.05" pos="0 -0.5 0"/>
        <site name="seg02_top" size="0.05" pos="0 0 0.5"/>
        <site name="seg02_bottom" size="0.05" pos="0 0 -0.5"/>
        <body name="seg02_left_hip" pos="0 0.5 -0.5">
          <inertial pos="0 0.6 0" mass="0.05" diaginertia="0.00045 0.00045 0.00045"/>
          <joint name="seg02_left_hip" damping="255"/>
          <geom size="0.05 0.3" pos="0 0.3 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.35 0.22 0.12 1"/>
          <geom name="seg02_left_hip_point" size="0.15" pos="0 0.6 0" conaffinity="0" friction="0.7" rgba="0.35 0.22 0.12 1"/>
          <body name="seg02_left_knee" pos="0 0.6 0">
            <inertial pos="0 1.4 0" mass="0.05" diaginertia="0.00045 0.00045 0.00045"/>
            <joint name="seg02_left_knee" damping="105" axis="1 0 0"/>
            <geom size="0.04 0.7" pos="0 0.7 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.35 0.22 0.12 1"/>
            <geom name="seg02_left_foot" size="0.15" pos="0 1.4 0" conaffinity="0" friction="5" rgba="0.15 0.15 0.15 1"/>
          </body>
        </body>
        <body name="seg02_right_hip" pos="0 -0.5 -0.5">
          <inertial pos="0 -0.6 0" mass="0.05" diaginertia="0.00045 0.00045 0.00045"/>
          <joint name="seg02_right_hip" damping="255" axis="0 0 -1"/>
          <geom size="0.05 0.3" pos="0 -0.3 0" quat="0.707107 -0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.35 0.22 0.12 1"/>
          <geom name="seg02_right_hip_point" size="0.15" pos="0 -0.6 0" conaffinity="0" friction="0.7" rgba="0.35 0.22 0.12 1"/>
          <body name="seg02_right_knee" pos="0 -0.6 0">
            <inertial pos="0 -1.4 0" mass="0.05" diaginertia="0.00045 0.00045 0.00045"/>
            <joint name="seg02_right_knee" damping="105" axis="-1 0 0"/>
            <geom size="0.04 0.7" pos="0 -0.7 0" quat="0.707107 -0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.35 0.22 0.12 1"/>
            <geom name="seg02_right_foot" size="0.15" pos="0 -1.4 0" conaffinity="0" friction="5" rgba="0.15 0.15 0.15 1"/>
          </body>
        </body>
      </body>
      <body name="seg00" pos="-1 0 0">
        <joint name="conn00_slide" type="slide" stiffness="6600" range="-0.7 0.7" damping="330" pos="0.5 0 0" axis="1 0 0" limited="true"/>
        <joint name="conn00_yaw" stiffness="1800" range="-0.7 0.7" damping="90" pos="0.5 0 0" limited="true"/>
        <joint name="conn00_pitch" stiffness="2750" damping="137.5" pos="0.5 0 0" axis="0 1 0"/>
        <geom name="seg00_back" size="0.15" pos="-0.5 0 0" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
        <geom name="seg00_left" size="0.15" pos="0 0.5 0" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
        <geom name="seg00_right" size="0.15" pos="0 -0.5 0" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
        <geom name="seg00_top" size="0.15" pos="0 0 0.5" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
        <geom name="seg00_bottom" size="0.15" pos="0 0 -0.5" conaffinity="0" friction="0.7" solref="0.04" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0.25 0.25 0" quat="0.707107 0.5 0.5 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="-0.25 0.25 0" quat="0.707107 -0.5 0.5 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="-0.25 -0.25 0" quat="0.707107 -0.5 -0.5 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0.25 -0.25 0" quat="0.707107 0.5 -0.5 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0 0.25 0.25" quat="0.92388 0.382683 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0 -0.25 0.25" quat="0.92388 -0.382683 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0 0.25 -0.25" quat="0.382683 0.92388 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0 -0.25 -0.25" quat="0.382683 -0.92388 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="0.25 0 0.25" quat="0.92388 0 -0.382683 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <geom size="0.04 0.353553" pos="-0.25 0 0.25" quat="0.92388 0 0.382683 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.8 0.45 0.2 1"/>
        <site name="seg00_front" size="0.05" pos="0.5 0 0"/>
        <site name="seg00_back" size="0.05" pos="-0.5 0 0"/>
        <site name="seg00_left" size="0.05" pos="0 0.5 0"/>
        <site name="seg00_right" size="0.05" pos="0 -0.5 0"/>
        <site name="seg00_top" size="0.05" pos="0 0 0.5"/>
        <site name="seg00_bottom" size="0.05" pos="0 0 -0.5"/>
        <body name="seg00_left_hip" pos="0 0.5 -0.5">
          <inertial pos="0 0.6 0" mass="0.05" diaginertia="0.00045 0.00045 0.00045"/>
          <joint name="seg00_left_hip" damping="255"/>
          <geom size="0.05 0.3" pos="0 0.3 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.35 0.22 0.12 1"/>
          <geom name="seg00_left_hip_point" size="0.15" pos="0 0.6 0" conaffinity="0" friction="0.7" rgba="0.35 0.22 0.12 1"/>
          <body name="seg00_left_knee" pos="0 0.6 0">
            <inertial pos="0 1.4 0" mass="0.05" diaginertia="0.00045 0.00045 0.00045"/>
            <joint name="seg00_left_knee" damping="105" axis="1 0 0"/>
            <geom size="0.04 0.7" pos="0 0.7 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.35 0.22 0.12 1"/>
            <geom name="seg00_left_foot" size="0.15" pos="0 1.4 0" conaffinity="0" friction="5" rgba="0.15 0.15 0.15 1"/>
          </body>
        </body>
        <body name="seg00_right_hip" pos="0 -0.5 -0.5">
          <inertial pos="0 -0.6 0" mass="0.05" diaginertia="0.00045 0.00045 0.00045"/>
          <joint name="seg00_right_hip" damping="255" axis="0 0 -1"/>
          <geom size="0.05 0.3" pos="0 -0.3 0" quat="0.707107 -0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.35 0.22 0.12 1"/>
          <geom name="seg00_right_hip_point" size="0.15" pos="0 -0.6 0" conaffinity="0" friction="0.7" rgba="0.35 0.22 0.12 1"/>
          <body name="seg00_right_knee" pos="0 -0.6 0">
            <inertial pos="0 -1.4 0" mass="0.05" diaginertia="0.00045 0.00045 0.00045"/>
            <joint name="seg00_right_knee" damping="105" axis="-1 0 0"/>
            <geom size="0.04 0.7" pos="0 -0.7 0" quat="0.707107 -0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="2" rgba="0.35 0.22 0.12 1"/>
            <geom name="seg00_right_foot" size="0.15" pos="0 -1.4 0" conaffinity="0" friction="5" rgba="0.15 0.15 0.15 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <spatial name="conn00_left" width="0.03" rgba="0.85 0.25 0.45 1" springlength="1">
      <site site="seg00_left"/>
      <site site="seg01_left"/>
    </spatial>
    <spatial name="conn00_right" width="0.03" rgba="0.85 0.25 0.45 1" springlength="1">
      <site site="seg00_right"/>
      <site site="seg01_right"/>
    </spatial>
    <spatial name="conn01_left" width="0.03" rgba="0.85 0.25 0.45 1" springlength="1">
      <site site="seg01_left"/>
      <site site="seg02_left"/>
    </spatial>
    <spatial name="conn01_right" width="0.03" rgba="0.85 0.25 0.45 1" springlength="1">
      <site site="seg01_right"/>
      <site site="seg02_right"/>
    </spatial>
  </tendon>

  <actuator>
    <general name="seg01_left_hip" joint="seg01_left_hip" ctrllimited="false" input="pos" biastype="affine" gainprm="5100" biasprm="0 -5100"/>
    <general name="seg01_left_knee" joint="seg01_left_knee" ctrllimited="false" input="pos" biastype="affine" gainprm="2100" biasprm="0 -2100"/>
    <general name="seg01_right_hip" joint="seg01_right_hip" ctrllimited="false" input="pos" biastype="affine" gainprm="5100" biasprm="0 -5100"/>
    <general name="seg01_right_knee" joint="seg01_right_knee" ctrllimited="false" input="pos" biastype="affine" gainprm="2100" biasprm="0 -2100"/>
    <general name="seg02_left_hip" joint="seg02_left_hip" ctrllimited="false" input="pos" biastype="affine" gainprm="5100" biasprm="0 -5100"/>
    <general name="seg02_left_knee" joint="seg02_left_knee" ctrllimited="false" input="pos" biastype="affine" gainprm="2100" biasprm="0 -2100"/>
    <general name="seg02_right_hip" joint="seg02_right_hip" ctrllimited="false" input="pos" biastype="affine" gainprm="5100" biasprm="0 -5100"/>
    <general name="seg02_right_knee" joint="seg02_right_knee" ctrllimited="false" input="pos" biastype="affine" gainprm="2100" biasprm="0 -2100"/>
    <general name="seg00_left_hip" joint="seg00_left_hip" ctrllimited="false" input="pos" biastype="affine" gainprm="5100" biasprm="0 -5100"/>
    <general name="seg00_left_knee" joint="seg00_left_knee" ctrllimited="false" input="pos" biastype="affine" gainprm="2100" biasprm="0 -2100"/>
    <general name="seg00_right_hip" joint="seg00_right_hip" ctrllimited="false" input="pos" biastype="affine" gainprm="5100" biasprm="0 -5100"/>
    <general name="seg00_right_knee" joint="seg00_right_knee" ctrllimited="false" input="pos" biastype="affine" gainprm="2100" biasprm="0 -2100"/>
    <general name="conn00_slide_drive" joint="conn00_slide" ctrllimited="false" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000 -150"/>
    <general name="conn00_yaw_drive" joint="conn00_yaw" ctrllimited="false" input="pos" biastype="affine" gainprm="750" biasprm="0 -750 -37.5"/>
    <general name="conn01_slide_drive" joint="conn01_slide" ctrllimited="false" input="pos" biastype="affine" gainprm="3000" biasprm="0 -3000 -150"/>
    <general name="conn01_yaw_drive" joint="conn01_yaw" ctrllimited="false" input="pos" biastype="affine" gainprm="750" biasprm="0 -750 -37.5"/>
  </actuator>

  <sensor>
    <contact geom1="seg00_left_foot" data="force" reduce="netforce" name="seg00_left_foot"/>
    <contact geom1="seg00_right_foot" data="force" reduce="netforce" name="seg00_right_foot"/>
    <contact geom1="seg01_left_foot" data="force" reduce="netforce" name="seg01_left_foot"/>
    <contact geom1="seg01_right_foot" data="force" reduce="netforce" name="seg01_right_foot"/>
    <contact geom1="seg02_left_foot" data="force" reduce="netforce" name="seg02_left_foot"/>
    <contact geom1="seg02_right_foot" data="force" reduce="netforce" name="seg02_right_foot"/>

    <tendonpos tendon="conn00_left" name="conn00_left"/>

    <tendonpos tendon="conn00_right" name="conn00_right"/>

    <tendonpos tendon="conn01_left" name="conn01_left"/>

    <tendonpos tendon="conn01_right" name="conn01_right"/>
    <framepos objtype="site" objname="seg00_front" name="seg00_front_pos"/>
    <framepos objtype="site" objname="seg00_back" name="seg00_back_pos"/>
    <framepos objtype="site" objname="seg01_front" name="seg01_front_pos"/>
    <framepos objtype="site" objname="seg01_back" name="seg01_back_pos"/>
    <framepos objtype="site" objname="seg02_front" name="seg02_front_pos"/>
    <framepos objtype="site" objname="seg02_back" name="seg02_back_pos"/>
  </sensor>
</mujoco>
