<?xml version="1.0"?>
<!-- Variant of the reference cell (common/cell/reference/cell.urdf) for the scenario
     jog-probe-link4: identical except for the probe's cable connector housing (link "probe",
     collision "probe_connector"). The unit test ReferenceCell.ProbeConnectorVariantDiffersOnlyInTheProbe
     keeps the two in step. -->
<!-- Vigil reference cell: a Viper s650-class arm with a laser probe, a rotary table carrying the
     scanned part, a CNC machine and a work table (docs/cell.md). World frame: z up, metres; the
     arm base frame (DH frame 0) is the world origin, on top of a 0.60 m pedestal; x points to the
     rotary table. Arm link frames follow the classic DH chain (frame L_i = F_(i-1) Rz(theta_i)),
     link6 is the flange (DH frame 6); the loader checks this chain against the DH model. -->
<robot name="vigil_reference_cell">
  <link name="world"/>

  <!-- Pedestal under the arm: floor at z = -0.60. -->
  <link name="pedestal">
    <collision name="pedestal_column">
      <origin xyz="0 0 -0.30" rpy="0 0 0"/>
      <geometry><cylinder radius="0.14" length="0.60"/></geometry>
    </collision>
  </link>
  <joint name="world_pedestal" type="fixed">
    <parent link="world"/><child link="pedestal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- ===================== arm ===================== -->
  <link name="base_link">
    <collision name="base_housing">
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.105" length="0.20"/></geometry>
    </collision>
  </link>
  <joint name="world_base" type="fixed">
    <parent link="world"/><child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="link1">
    <collision name="turret"><geometry><mesh filename="../../../meshes/link1.stl"/></geometry></collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="5.724679946541401" effort="0"/>
  </joint>

  <link name="link2">
    <collision name="upper_arm"><geometry><mesh filename="../../../meshes/link2.stl"/></geometry></collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.075 0 0.335" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.3161255787892263" upper="0.7853981633974483" velocity="5.235987755982989" effort="0"/>
  </joint>

  <link name="link3">
    <collision name="elbow"><geometry><mesh filename="../../../meshes/link3.stl"/></geometry></collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.270 0 0" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5061454830783556" upper="4.468042885105484" velocity="6.544984694978735" effort="0"/>
  </joint>

  <link name="link4">
    <collision name="forearm"><geometry><mesh filename="../../../meshes/link4.stl"/></geometry></collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0.090 0 0" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.3161255787892263" upper="3.3161255787892263" velocity="6.544984694978735" effort="0"/>
  </joint>

  <!-- Wrist housing around the J5 axis (link z) plus the J6 bearing tube towards the flange. -->
  <link name="link5">
    <collision name="wrist_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.11"/></geometry>
    </collision>
    <collision name="wrist_tube">
      <origin xyz="0 -0.035 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.035" length="0.07"/></geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0.295" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="6.544984694978735" effort="0"/>
  </joint>

  <!-- link6 frame = the flange (DH frame 6): z out of the flange face. -->
  <link name="link6">
    <collision name="flange">
      <origin xyz="0 0 -0.006" rpy="0 0 0"/>
      <geometry><cylinder radius="0.032" length="0.012"/></geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 -0.080 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="10.471975511965978" effort="0"/>
  </joint>

  <!-- Laser probe on the flange: electronics box offset to flange +x, lens on the flange axis.
       THIS VARIANT: a cable connector housing sits at the back of the +x side. That is the side
       that folds onto the forearm when J5 bends up with J6 = 0, and it meets link 4 at J5 of
       about 113 deg, inside the 120 deg limit (the reference probe stays 10 mm away). -->
  <link name="probe">
    <collision name="probe_body">
      <origin xyz="0.010 0 0.0425" rpy="0 0 0"/>
      <geometry><box size="0.060 0.05 0.075"/></geometry>
    </collision>
    <collision name="probe_connector">
      <origin xyz="0.055 0 0.0175" rpy="0 0 0"/>
      <geometry><box size="0.050 0.04 0.035"/></geometry>
    </collision>
    <collision name="probe_lens">
      <origin xyz="0 0 0.0875" rpy="0 0 0"/>
      <geometry><cylinder radius="0.018" length="0.015"/></geometry>
    </collision>
  </link>
  <joint name="flange_probe" type="fixed">
    <parent link="link6"/><child link="probe"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- Tool centre point: end of the probe's 45 mm measuring standoff, 0.14 m ahead of the flange. -->
  <link name="tcp"/>
  <joint name="probe_tcp" type="fixed">
    <parent link="probe"/><child link="tcp"/>
    <origin xyz="0 0 0.14" rpy="0 0 0"/>
  </joint>

  <!-- ===================== rotary table (stack of two cylinders) and part ===================== -->
  <link name="rotary_base">
    <collision name="rotary_base_cylinder">
      <origin xyz="0 0 -0.385" rpy="0 0 0"/>
      <geometry><cylinder radius="0.17" length="0.77"/></geometry>
    </collision>
  </link>
  <joint name="world_rotary_base" type="fixed">
    <parent link="world"/><child link="rotary_base"/>
    <origin xyz="0.42 0 0.17" rpy="0 0 0"/>
  </joint>
  <link name="table_top">
    <collision name="table_plate">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.15" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="table_joint" type="revolute">
    <parent link="rotary_base"/><child link="table_top"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="1.5707963267948966" effort="0"/>
  </joint>
  <link name="part">
    <collision name="scanned_part">
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.12 0.12 0.12"/></geometry>
    </collision>
  </link>
  <joint name="table_part" type="fixed">
    <parent link="table_top"/><child link="part"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>

  <!-- ===================== CNC machine (left of the arm, +y) ===================== -->
  <link name="cnc">
    <collision name="cnc_bed">
      <origin xyz="0.15 0.875 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.80 0.55 0.90"/></geometry>
    </collision>
    <collision name="cnc_column">
      <origin xyz="0.15 1.05 0.70" rpy="0 0 0"/>
      <geometry><box size="0.30 0.20 0.80"/></geometry>
    </collision>
    <collision name="cnc_spindle_head">
      <origin xyz="0.15 0.81 0.80" rpy="0 0 0"/>
      <geometry><box size="0.22 0.28 0.25"/></geometry>
    </collision>
    <collision name="cnc_spindle">
      <origin xyz="0.15 0.78 0.60" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.15"/></geometry>
    </collision>
  </link>
  <joint name="world_cnc" type="fixed">
    <parent link="world"/><child link="cnc"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- ===================== work table (right of the arm, -y) ===================== -->
  <link name="work_table">
    <collision name="work_table_top">
      <origin xyz="0.15 -0.85 0.13" rpy="0 0 0"/>
      <geometry><box size="0.70 0.50 0.04"/></geometry>
    </collision>
    <collision name="work_table_leg_1">
      <origin xyz="-0.17 -0.65 -0.245" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.71"/></geometry>
    </collision>
    <collision name="work_table_leg_2">
      <origin xyz="0.47 -0.65 -0.245" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.71"/></geometry>
    </collision>
    <collision name="work_table_leg_3">
      <origin xyz="-0.17 -1.05 -0.245" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.71"/></geometry>
    </collision>
    <collision name="work_table_leg_4">
      <origin xyz="0.47 -1.05 -0.245" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.71"/></geometry>
    </collision>
  </link>
  <joint name="world_work_table" type="fixed">
    <parent link="world"/><child link="work_table"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
