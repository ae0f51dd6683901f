<?xml version="1.0"?>
<!-- aplnav_diffdrive: a differential-drive transport robot (plain URDF, no xacro).
     base_footprint sits on the floor below the axle midpoint; x forward, z up.
     Two continuous wheel joints (radius 0.08 m, track 0.40 m), a rear caster sphere.
     Wheel limit 18.75 rad/s = 1.5 m/s, so the planner's 1.0 m/s leaves room to turn. -->
<robot name="aplnav_diffdrive">
  <material name="body_orange"><color rgba="0.95 0.55 0.10 1.0"/></material>
  <material name="tyre_black"><color rgba="0.08 0.08 0.08 1.0"/></material>
  <material name="sensor_grey"><color rgba="0.35 0.35 0.40 1.0"/></material>

  <link name="base_footprint"/>

  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>

  <link name="base_link">
    <visual>
      <origin xyz="-0.03 0 -0.01" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://aplnav_diffdrive/meshes/base.obj" scale="0.001 0.001 0.001"/>
      </geometry>
      <material name="body_orange"/>
    </visual>
    <collision>
      <origin xyz="-0.03 0 0.09" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.25" length="0.20"/>
      </geometry>
    </collision>
    <inertial>
      <origin xyz="-0.04 0 0.06" rpy="0 0 0"/>
      <mass value="18.0"/>
      <inertia ixx="0.33" ixy="0" ixz="0" iyy="0.33" iyz="0" izz="0.56"/>
    </inertial>
  </link>

  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left_link"/>
    <origin xyz="0 0.20 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit velocity="18.75" effort="12.0"/>
  </joint>

  <link name="wheel_left_link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
    </collision>
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.0017" ixy="0" ixz="0" iyy="0.0032" iyz="0" izz="0.0017"/>
    </inertial>
  </link>

  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right_link"/>
    <origin xyz="0 -0.20 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit velocity="18.75" effort="12.0"/>
  </joint>

  <link name="wheel_right_link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
    </collision>
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.0017" ixy="0" ixz="0" iyy="0.0032" iyz="0" izz="0.0017"/>
    </inertial>
  </link>

  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_link"/>
    <origin xyz="-0.20 0 -0.05" rpy="0 0 0"/>
  </joint>

  <link name="caster_link">
    <visual>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="sensor_grey"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="0.00004" ixy="0" ixz="0" iyy="0.00004" iyz="0" izz="0.00004"/>
    </inertial>
  </link>

  <joint name="lidar_joint" type="fixed">
    <parent link="base_link"/>
    <child link="lidar_link"/>
    <origin xyz="0.05 0 0.22" rpy="0 0 0"/>
  </joint>

  <link name="lidar_link">
    <visual>
      <geometry><cylinder radius="0.05" length="0.06"/></geometry>
      <material name="sensor_grey"/>
    </visual>
  </link>
</robot>
