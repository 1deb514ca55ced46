<?xml version="1.0"?>
<!-- An MPO-700-like omnidirectional base for swmr: 4 steerable wheels at (+-0.24, +-0.19) m,
     steer offset d = 0.045 m (wheel centre at -d along the steer frame y axis), r_w = 0.09 m,
     steer rate 2 rad/s, drive rate 10 rad/s. Written by the swmr project. -->
<robot name="mpo700">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.15"/><mass value="60"/><inertia ixx="1.2" iyy="1.5" izz="2.0" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.15"/><geometry><box size="0.48 0.38 0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.15"/><geometry><box size="0.48 0.38 0.1"/></geometry></collision>
  </link>
  <joint name="fl_steer" type="continuous">
    <parent link="base_link"/><child link="fl_steer_link"/>
    <origin xyz="0.24 0.19 0.09" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="20" velocity="2.0"/>
  </joint>
  <link name="fl_steer_link">
    <inertial><mass value="1"/><inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="fl_drive" type="continuous">
    <parent link="fl_steer_link"/><child link="fl_wheel"/>
    <origin xyz="0 -0.045 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit effort="30" velocity="10.0"/>
  </joint>
  <link name="fl_wheel">
    <inertial><mass value="2"/><inertia ixx="0.004" iyy="0.008" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></visual>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></collision>
  </link>
  <joint name="fr_steer" type="continuous">
    <parent link="base_link"/><child link="fr_steer_link"/>
    <origin xyz="0.24 -0.19 0.09" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="20" velocity="2.0"/>
  </joint>
  <link name="fr_steer_link">
    <inertial><mass value="1"/><inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="fr_drive" type="continuous">
    <parent link="fr_steer_link"/><child link="fr_wheel"/>
    <origin xyz="0 -0.045 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit effort="30" velocity="10.0"/>
  </joint>
  <link name="fr_wheel">
    <inertial><mass value="2"/><inertia ixx="0.004" iyy="0.008" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></visual>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></collision>
  </link>
  <joint name="rr_steer" type="continuous">
    <parent link="base_link"/><child link="rr_steer_link"/>
    <origin xyz="-0.24 -0.19 0.09" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="20" velocity="2.0"/>
  </joint>
  <link name="rr_steer_link">
    <inertial><mass value="1"/><inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="rr_drive" type="continuous">
    <parent link="rr_steer_link"/><child link="rr_wheel"/>
    <origin xyz="0 -0.045 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit effort="30" velocity="10.0"/>
  </joint>
  <link name="rr_wheel">
    <inertial><mass value="2"/><inertia ixx="0.004" iyy="0.008" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></visual>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></collision>
  </link>
  <joint name="rl_steer" type="continuous">
    <parent link="base_link"/><child link="rl_steer_link"/>
    <origin xyz="-0.24 0.19 0.09" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="20" velocity="2.0"/>
  </joint>
  <link name="rl_steer_link">
    <inertial><mass value="1"/><inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="rl_drive" type="continuous">
    <parent link="rl_steer_link"/><child link="rl_wheel"/>
    <origin xyz="0 -0.045 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit effort="30" velocity="10.0"/>
  </joint>
  <link name="rl_wheel">
    <inertial><mass value="2"/><inertia ixx="0.004" iyy="0.008" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></visual>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></collision>
  </link>
</robot>
