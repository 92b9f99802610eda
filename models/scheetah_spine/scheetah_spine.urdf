<?xml version="1.0"?>
<robot name="scheetah_spine">
  <material name="trunk">
    <color rgba="0.2 0.22 0.25 1" />
  </material>
  <material name="spine">
    <color rgba="0.95 0.55 0.1 1" />
  </material>
  <material name="body">
    <color rgba="0.62 0.64 0.68 1" />
  </material>
  <material name="joint">
    <color rgba="0.3 0.32 0.36 1" />
  </material>
  <material name="foot">
    <color rgba="0.08 0.08 0.08 1" />
  </material>
  <link name="trunk_front">
    <inertial>
      <origin xyz="0.0261895 0 0" rpy="0 0 0" />
      <mass value="3.23" />
      <inertia ixx="0.03102" ixy="0" ixz="0" iyy="0.00747985" iyz="0" izz="0.0302799" />
    </inertial>
    <visual name="trunk_front">
      <origin xyz="0.06 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.22 0.14 0.1" />
      </geometry>
      <material name="trunk" />
    </visual>
    <collision name="trunk_front">
      <origin xyz="0.06 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.22 0.14 0.1" />
      </geometry>
    </collision>
  </link>
  <joint name="FL_hip" type="revolute">
    <origin xyz="0.0432 0.1 0" rpy="0 0 0" />
    <parent link="trunk_front" />
    <child link="FL_hip_link" />
    <axis xyz="1 0 0" />
    <limit lower="-1.5" upper="1.5" effort="33.5" velocity="21" />
  </joint>
  <link name="FL_hip_link">
    <inertial>
      <origin xyz="0.0769837 0.0596482 0" rpy="0 0 0" />
      <mass value="0.83" />
      <inertia ixx="0.00139841" ixy="-0.000281251" ixz="0" iyy="0.000899037" iyz="0" izz="0.00148745" />
    </inertial>
    <visual name="FL_hip">
      <origin xyz="0.0833 0.0523 0" rpy="1.5708 0 0" />
      <geometry>
        <cylinder radius="0.03" length="0.0146" />
      </geometry>
      <material name="joint" />
    </visual>
  </link>
  <joint name="FL_thigh" type="revolute">
    <origin xyz="0.0833 0.0796 0" rpy="0 0 0" />
    <parent link="FL_hip_link" />
    <child link="FL_thigh_link" />
    <axis xyz="0 1 0" />
    <limit lower="-2" upper="2.2" effort="33.5" velocity="21" />
  </joint>
  <link name="FL_thigh_link">
    <inertial>
      <origin xyz="-0.00508273 -0.0011295 -0.0446151" rpy="0 0 0" />
      <mass value="1.39" />
      <inertia ixx="0.00844375" ixy="-6.15011e-06" ixz="-0.000242929" iyy="0.00897005" iyz="-5.39843e-05" izz="0.000939042" />
    </inertial>
    <visual name="FL_thigh">
      <origin xyz="0 0 -0.115" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.022" length="0.23" />
      </geometry>
      <material name="body" />
    </visual>
    <collision name="FL_thigh">
      <origin xyz="0 0 -0.115" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.022" length="0.23" />
      </geometry>
    </collision>
  </link>
  <joint name="FL_calf" type="revolute">
    <origin xyz="0 -0.002 -0.23" rpy="0 0 0" />
    <parent link="FL_thigh_link" />
    <child link="FL_calf_link" />
    <axis xyz="0 1 0" />
    <limit lower="-2.2" upper="-0.7" effort="33.5" velocity="21" />
  </joint>
  <link name="FL_calf_link">
    <inertial>
      <origin xyz="0.017 0 -0.106" rpy="0 0 0" />
      <mass value="0.31" />
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="5e-05" />
    </inertial>
    <visual name="FL_calf">
      <origin xyz="0 0 -0.13" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.013" length="0.24" />
      </geometry>
      <material name="body" />
    </visual>
    <collision name="FL_calf">
      <origin xyz="0 0 -0.13" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.013" length="0.24" />
      </geometry>
    </collision>
    <visual name="FL_foot">
      <origin xyz="0 0 -0.28" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.02" />
      </geometry>
      <material name="foot" />
    </visual>
    <collision name="FL_foot">
      <origin xyz="0 0 -0.28" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.02" />
      </geometry>
    </collision>
  </link>
  <joint name="FR_hip" type="revolute">
    <origin xyz="0.0432 -0.1 0" rpy="0 0 0" />
    <parent link="trunk_front" />
    <child link="FR_hip_link" />
    <axis xyz="1 0 0" />
    <limit lower="-1.5" upper="1.5" effort="33.5" velocity="21" />
  </joint>
  <link name="FR_hip_link">
    <inertial>
      <origin xyz="0.0769837 -0.0596482 0" rpy="0 0 0" />
      <mass value="0.83" />
      <inertia ixx="0.00139841" ixy="0.000281251" ixz="0" iyy="0.000899037" iyz="0" izz="0.00148745" />
    </inertial>
    <visual name="FR_hip">
      <origin xyz="0.0833 -0.0523 0" rpy="1.5708 0 0" />
      <geometry>
        <cylinder radius="0.03" length="0.0146" />
      </geometry>
      <material name="joint" />
    </visual>
  </link>
  <joint name="FR_thigh" type="revolute">
    <origin xyz="0.0833 -0.0796 0" rpy="0 0 0" />
    <parent link="FR_hip_link" />
    <child link="FR_thigh_link" />
    <axis xyz="0 1 0" />
    <limit lower="-2" upper="2.2" effort="33.5" velocity="21" />
  </joint>
  <link name="FR_thigh_link">
    <inertial>
      <origin xyz="-0.00508273 0.0011295 -0.0446151" rpy="0 0 0" />
      <mass value="1.39" />
      <inertia ixx="0.00844375" ixy="6.15011e-06" ixz="-0.000242929" iyy="0.00897005" iyz="5.39843e-05" izz="0.000939042" />
    </inertial>
    <visual name="FR_thigh">
      <origin xyz="0 0 -0.115" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.022" length="0.23" />
      </geometry>
      <material name="body" />
    </visual>
    <collision name="FR_thigh">
      <origin xyz="0 0 -0.115" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.022" length="0.23" />
      </geometry>
    </collision>
  </link>
  <joint name="FR_calf" type="revolute">
    <origin xyz="0 0.002 -0.23" rpy="0 0 0" />
    <parent link="FR_thigh_link" />
    <child link="FR_calf_link" />
    <axis xyz="0 1 0" />
    <limit lower="-2.2" upper="-0.7" effort="33.5" velocity="21" />
  </joint>
  <link name="FR_calf_link">
    <inertial>
      <origin xyz="0.017 0 -0.106" rpy="0 0 0" />
      <mass value="0.31" />
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="5e-05" />
    </inertial>
    <visual name="FR_calf">
      <origin xyz="0 0 -0.13" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.013" length="0.24" />
      </geometry>
      <material name="body" />
    </visual>
    <collision name="FR_calf">
      <origin xyz="0 0 -0.13" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.013" length="0.24" />
      </geometry>
    </collision>
    <visual name="FR_foot">
      <origin xyz="0 0 -0.28" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.02" />
      </geometry>
      <material name="foot" />
    </visual>
    <collision name="FR_foot">
      <origin xyz="0 0 -0.28" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.02" />
      </geometry>
    </collision>
  </link>
  <joint name="yaw_spine" type="revolute">
    <origin xyz="-0.0386 0 -0.0053" rpy="0 0 0" />
    <parent link="trunk_front" />
    <child link="yaw_link" />
    <axis xyz="0 0 1" />
    <limit lower="-1" upper="1" effort="50" velocity="30" />
  </joint>
  <link name="yaw_link">
    <inertial>
      <origin xyz="-0.0244725 0 0.00133486" rpy="0 0 0" />
      <mass value="1.09" />
      <inertia ixx="0.000812423" ixy="0" ixz="4.44175e-05" iyy="0.00202674" iyz="0" izz="0.00232432" />
    </inertial>
    <visual name="yaw_link">
      <origin xyz="-0.06 0 0" rpy="0 1.5708 0" />
      <geometry>
        <cylinder radius="0.035" length="0.12" />
      </geometry>
      <material name="spine" />
    </visual>
    <collision name="yaw_link">
      <origin xyz="-0.06 0 0" rpy="0 1.5708 0" />
      <geometry>
        <cylinder radius="0.035" length="0.12" />
      </geometry>
    </collision>
  </link>
  <joint name="pitch_spine" type="revolute">
    <origin xyz="-0.12 0.0053 0.0053" rpy="0 0 0" />
    <parent link="yaw_link" />
    <child link="pitch_link" />
    <axis xyz="0 1 0" />
    <limit lower="-1.5" upper="1.5" effort="50" velocity="30" />
  </joint>
  <link name="pitch_link">
    <inertial>
      <origin xyz="-0.00974713 0 0" rpy="0 0 0" />
      <mass value="0.87" />
      <inertia ixx="0.00061" ixy="0" ixz="0" iyy="0.0010987" iyz="0" izz="0.000898704" />
    </inertial>
    <visual name="pitch_link">
      <origin xyz="-0.05265 0 0" rpy="0 1.5708 0" />
      <geometry>
        <cylinder radius="0.035" length="0.1053" />
      </geometry>
      <material name="spine" />
    </visual>
    <collision name="pitch_link">
      <origin xyz="-0.05265 0 0" rpy="0 1.5708 0" />
      <geometry>
        <cylinder radius="0.035" length="0.1053" />
      </geometry>
    </collision>
  </link>
  <joint name="roll_spine" type="revolute">
    <origin xyz="-0.1053 -0.0053 0" rpy="0 0 0" />
    <parent link="pitch_link" />
    <child link="trunk_rear" />
    <axis xyz="1 0 0" />
    <limit lower="-2" upper="2" effort="50" velocity="30" />
  </joint>
  <link name="trunk_rear">
    <inertial>
      <origin xyz="-0.0312512 0 0" rpy="0 0 0" />
      <mass value="4.41" />
      <inertia ixx="0.03613" ixy="0" ixz="0" iyy="0.0124373" iyz="0" izz="0.0379373" />
    </inertial>
    <visual name="trunk_rear">
      <origin xyz="-0.0823 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.22 0.14 0.1" />
      </geometry>
      <material name="trunk" />
    </visual>
    <collision name="trunk_rear">
      <origin xyz="-0.0823 0 0" rpy="0 0 0" />
      <geometry>
        <box size="0.22 0.14 0.1" />
      </geometry>
    </collision>
  </link>
  <joint name="RL_hip" type="revolute">
    <origin xyz="-0.0655 0.1 0" rpy="0 0 0" />
    <parent link="trunk_rear" />
    <child link="RL_hip_link" />
    <axis xyz="1 0 0" />
    <limit lower="-1.5" upper="1.5" effort="33.5" velocity="21" />
  </joint>
  <link name="RL_hip_link">
    <inertial>
      <origin xyz="-0.0769837 0.0596482 0" rpy="0 0 0" />
      <mass value="0.83" />
      <inertia ixx="0.00139841" ixy="0.000281251" ixz="0" iyy="0.000899037" iyz="0" izz="0.00148745" />
    </inertial>
    <visual name="RL_hip">
      <origin xyz="-0.0833 0.0523 0" rpy="1.5708 0 0" />
      <geometry>
        <cylinder radius="0.03" length="0.0146" />
      </geometry>
      <material name="joint" />
    </visual>
  </link>
  <joint name="RL_thigh" type="revolute">
    <origin xyz="-0.0833 0.0796 0" rpy="0 0 0" />
    <parent link="RL_hip_link" />
    <child link="RL_thigh_link" />
    <axis xyz="0 1 0" />
    <limit lower="-2" upper="2.2" effort="33.5" velocity="21" />
  </joint>
  <link name="RL_thigh_link">
    <inertial>
      <origin xyz="-0.00508273 -0.0011295 -0.0446151" rpy="0 0 0" />
      <mass value="1.39" />
      <inertia ixx="0.00844375" ixy="-6.15011e-06" ixz="-0.000242929" iyy="0.00897005" iyz="-5.39843e-05" izz="0.000939042" />
    </inertial>
    <visual name="RL_thigh">
      <origin xyz="0 0 -0.115" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.022" length="0.23" />
      </geometry>
      <material name="body" />
    </visual>
    <collision name="RL_thigh">
      <origin xyz="0 0 -0.115" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.022" length="0.23" />
      </geometry>
    </collision>
  </link>
  <joint name="RL_calf" type="revolute">
    <origin xyz="0 -0.002 -0.23" rpy="0 0 0" />
    <parent link="RL_thigh_link" />
    <child link="RL_calf_link" />
    <axis xyz="0 1 0" />
    <limit lower="-2.2" upper="-0.7" effort="33.5" velocity="21" />
  </joint>
  <link name="RL_calf_link">
    <inertial>
      <origin xyz="0.017 0 -0.106" rpy="0 0 0" />
      <mass value="0.31" />
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="5e-05" />
    </inertial>
    <visual name="RL_calf">
      <origin xyz="0 0 -0.13" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.013" length="0.24" />
      </geometry>
      <material name="body" />
    </visual>
    <collision name="RL_calf">
      <origin xyz="0 0 -0.13" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.013" length="0.24" />
      </geometry>
    </collision>
    <visual name="RL_foot">
      <origin xyz="0 0 -0.28" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.02" />
      </geometry>
      <material name="foot" />
    </visual>
    <collision name="RL_foot">
      <origin xyz="0 0 -0.28" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.02" />
      </geometry>
    </collision>
  </link>
  <joint name="RR_hip" type="revolute">
    <origin xyz="-0.0655 -0.1 0" rpy="0 0 0" />
    <parent link="trunk_rear" />
    <child link="RR_hip_link" />
    <axis xyz="1 0 0" />
    <limit lower="-1.5" upper="1.5" effort="33.5" velocity="21" />
  </joint>
  <link name="RR_hip_link">
    <inertial>
      <origin xyz="-0.0769837 -0.0596482 0" rpy="0 0 0" />
      <mass value="0.83" />
      <inertia ixx="0.00139841" ixy="-0.000281251" ixz="0" iyy="0.000899037" iyz="0" izz="0.00148745" />
    </inertial>
    <visual name="RR_hip">
      <origin xyz="-0.0833 -0.0523 0" rpy="1.5708 0 0" />
      <geometry>
        <cylinder radius="0.03" length="0.0146" />
      </geometry>
      <material name="joint" />
    </visual>
  </link>
  <joint name="RR_thigh" type="revolute">
    <origin xyz="-0.0833 -0.0796 0" rpy="0 0 0" />
    <parent link="RR_hip_link" />
    <child link="RR_thigh_link" />
    <axis xyz="0 1 0" />
    <limit lower="-2" upper="2.2" effort="33.5" velocity="21" />
  </joint>
  <link name="RR_thigh_link">
    <inertial>
      <origin xyz="-0.00508273 0.0011295 -0.0446151" rpy="0 0 0" />
      <mass value="1.39" />
      <inertia ixx="0.00844375" ixy="6.15011e-06" ixz="-0.000242929" iyy="0.00897005" iyz="5.39843e-05" izz="0.000939042" />
    </inertial>
    <visual name="RR_thigh">
      <origin xyz="0 0 -0.115" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.022" length="0.23" />
      </geometry>
      <material name="body" />
    </visual>
    <collision name="RR_thigh">
      <origin xyz="0 0 -0.115" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.022" length="0.23" />
      </geometry>
    </collision>
  </link>
  <joint name="RR_calf" type="revolute">
    <origin xyz="0 0.002 -0.23" rpy="0 0 0" />
    <parent link="RR_thigh_link" />
    <child link="RR_calf_link" />
    <axis xyz="0 1 0" />
    <limit lower="-2.2" upper="-0.7" effort="33.5" velocity="21" />
  </joint>
  <link name="RR_calf_link">
    <inertial>
      <origin xyz="0.017 0 -0.106" rpy="0 0 0" />
      <mass value="0.31" />
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="5e-05" />
    </inertial>
    <visual name="RR_calf">
      <origin xyz="0 0 -0.13" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.013" length="0.24" />
      </geometry>
      <material name="body" />
    </visual>
    <collision name="RR_calf">
      <origin xyz="0 0 -0.13" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.013" length="0.24" />
      </geometry>
    </collision>
    <visual name="RR_foot">
      <origin xyz="0 0 -0.28" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.02" />
      </geometry>
      <material name="foot" />
    </visual>
    <collision name="RR_foot">
      <origin xyz="0 0 -0.28" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.02" />
      </geometry>
    </collision>
  </link>
</robot>
