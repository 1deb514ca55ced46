<?xml version="1.0"?>
<!-- An FRC-style swerve base (modules at (+-0.2667, +-0.2667) m, 0.0508 m wheels centred on
     the steer axis), written by hand in the style of xacro-expanded FRC robot descriptions:
     a base_footprint, module frames rotated about z by 0, 90, 180 and -90 deg (4-decimal
     rpy), wheel joints with rpy="-1.5708 0 0" and axis z, the right wheels' axles mirrored,
     revolute steer joints with limits on one module. Written by hand for swmr's tests
     (licence: as swmr's). -->
<robot name="frc_swerve">
  <link name="base_footprint"/>
  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/><child link="base_link"/><origin xyz="0 0 0.0508" rpy="0 0 0"/>
  </joint>
  <link name="base_link">
    <collision><geometry><box size="0.6858 0.6858 0.1"/></geometry></collision>
  </link>
  <joint name="front_left_module_mount" type="fixed">
    <parent link="base_link"/><child link="front_left_module"/>
    <origin xyz="0.2667 0.2667 0" rpy="0 0 0"/>
  </joint>
  <link name="front_left_module"/>
  <joint name="front_left_steer_joint" type="continuous">
    <parent link="front_left_module"/><child link="front_left_azimuth"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="10" velocity="12.0"/>
  </joint>
  <link name="front_left_azimuth"/>
  <joint name="front_left_drive_joint" type="continuous">
    <parent link="front_left_azimuth"/><child link="front_left_wheel"/>
    <origin xyz="0 0 0" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit effort="5" velocity="94.0"/>
  </joint>
  <link name="front_left_wheel">
    <collision><geometry><cylinder radius="0.0508" length="0.0381"/></geometry></collision>
  </link>
  <joint name="front_right_module_mount" type="fixed">
    <parent link="base_link"/><child link="front_right_module"/>
    <origin xyz="0.2667 -0.2667 0" rpy="0 0 -1.5708"/>
  </joint>
  <link name="front_right_module"/>
  <joint name="front_right_steer_joint" type="continuous">
    <parent link="front_right_module"/><child link="front_right_azimuth"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="10" velocity="12.0"/>
  </joint>
  <link name="front_right_azimuth"/>
  <joint name="front_right_drive_joint" type="continuous">
    <parent link="front_right_azimuth"/><child link="front_right_wheel"/>
    <origin xyz="0 0 0" rpy="1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit effort="5" velocity="94.0"/>
  </joint>
  <link name="front_right_wheel">
    <collision><geometry><cylinder radius="0.0508" length="0.0381"/></geometry></collision>
  </link>
  <joint name="back_left_module_mount" type="fixed">
    <parent link="base_link"/><child link="back_left_module"/>
    <origin xyz="-0.2667 0.2667 0" rpy="0 0 1.5708"/>
  </joint>
  <link name="back_left_module"/>
  <joint name="back_left_steer_joint" type="revolute">
    <parent link="back_left_module"/><child link="back_left_azimuth"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="10" velocity="12.0" lower="-3.1416" upper="6.2832"/>
  </joint>
  <link name="back_left_azimuth"/>
  <joint name="back_left_drive_joint" type="continuous">
    <parent link="back_left_azimuth"/><child link="back_left_wheel"/>
    <origin xyz="0 0 0" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit effort="5" velocity="94.0"/>
  </joint>
  <link name="back_left_wheel">
    <collision><geometry><cylinder radius="0.0508" length="0.0381"/></geometry></collision>
  </link>
  <joint name="back_right_module_mount" type="fixed">
    <parent link="base_link"/><child link="back_right_module"/>
    <origin xyz="-0.2667 -0.2667 0" rpy="0 0 3.1416"/>
  </joint>
  <link name="back_right_module"/>
  <joint name="back_right_steer_joint" type="continuous">
    <parent link="back_right_module"/><child link="back_right_azimuth"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="10" velocity="12.0"/>
  </joint>
  <link name="back_right_azimuth"/>
  <joint name="back_right_drive_joint" type="continuous">
    <parent link="back_right_azimuth"/><child link="back_right_wheel"/>
    <origin xyz="0 0 0" rpy="1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit effort="5" velocity="94.0"/>
  </joint>
  <link name="back_right_wheel">
    <collision><geometry><cylinder radius="0.0508" length="0.0381"/></geometry></collision>
  </link>
</robot>
