<?xml version="1.0"?>
<!-- The PUMA 560 of specs/puma560.yaml as a URDF (written for nfgen, MIT like the project).

     Kinematics: the standard DH table of that spec (Corke; Corke and Armstrong-Helouvry 1994),
     row i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i).  A URDF joint turns its child link about an
     axis after a fixed origin, so the fixed part of row i, Tz(d_i) Tx(a_i) Rx(alpha_i), is the
     <origin> of joint i+1: xyz = (a_i, 0, d_i), rpy = (alpha_i, 0, 0).  The angles are written
     with 12 digits, as URDF exporters write them; nfgen snaps them to multiples of pi/2.
     The plate carrying the features: 0.1 m out along the flange's z, flipped about x.

     Inertials: Armstrong, Khatib and Burdick (1986) as the spec gives them in the DH link
     frames (the end of each row), moved into the URDF link frames (the start of the row's fixed
     part): com_urdf = (a_i, 0, d_i) + Rx(alpha_i) com_dh, I_urdf = Rx(alpha_i) I_dh Rx(alpha_i)^T
     (with alpha_i a multiple of pi/2: I_yy and I_zz swap).  Motor inertias and gear ratios are
     not URDF data; the spec adds them (dynamics.per_joint).  Joint limits: the spec's branch of
     the inverse kinematics; q6 turns freely. -->
<robot name="puma560">
  <link name="base_link"/>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0"/>
      <inertia ixx="0.175" ixy="0" ixz="0" iyy="0.175" iyz="0" izz="0.35"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.068 0.006 0.2275" rpy="0 0 0"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.524" iyz="0" izz="0.539"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0 0.070 0.16415" rpy="0 0 0"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" ixy="0" ixz="0" iyy="0.0125" iyz="0" izz="0.086"/>
    </inertial>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.4508" rpy="0 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="1.8e-3" ixy="0" ixz="0" iyy="1.8e-3" iyz="0" izz="1.3e-3"/>
    </inertial>
  </link>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.34"/>
      <inertia ixx="0.3e-3" ixy="0" ixz="0" iyy="0.3e-3" iyz="0" izz="0.4e-3"/>
    </inertial>
  </link>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="0.15e-3" ixy="0" ixz="0" iyy="0.15e-3" iyz="0" izz="0.04e-3"/>
    </inertial>
  </link>
  <link name="plate"/>

  <joint name="q1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="1.0" effort="100" velocity="2"/>
  </joint>
  <joint name="q2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="1.8" effort="100" velocity="2"/>
  </joint>
  <joint name="q3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4318 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.0" upper="-2.3" effort="100" velocity="2"/>
  </joint>
  <joint name="q4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0203 0 0.15005" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="20" velocity="3"/>
  </joint>
  <joint name="q5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.4318" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.2" upper="1.6" effort="20" velocity="3"/>
  </joint>
  <joint name="q6" type="continuous">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="plate_joint" type="fixed">
    <parent link="link6"/>
    <child link="plate"/>
    <origin xyz="0 0 0.1" rpy="3.14159265359 0 0"/>
  </joint>
</robot>
