<robot name="srex_a">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0 -0.08 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0021333333333333343" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="0.0021333333333333343"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 -0.14854271466666666" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.03963794365633515" ixy="0" ixz="0" iyy="0.03963794365633515" iyz="0" izz="0.0035361019764"/>
    </inertial>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0 -0.08666666666666667 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0014083333333333341" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="0.0014083333333333341"/>
    </inertial>
  </link>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 -0.1419238315789474" rpy="0 0 0"/>
      <mass value="1.9"/>
      <inertia ixx="0.011458218464576559" ixy="0" ixz="0" iyy="0.011458218464576559" iyz="0" izz="0.0014313707567999998"/>
    </inertial>
  </link>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="link7">
    <inertial>
      <origin xyz="0.078036176 0 0" rpy="0 0 0"/>
      <mass value="0.75"/>
      <inertia ixx="0.00043443965519999995" ixy="0" ixz="0" iyy="0.0020935193369051677" iyz="0" izz="0.0020935193369051677"/>
    </inertial>
  </link>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <origin xyz="0 -0.000000000000000012246467991473533 -0.1" rpy="3.141592653589793 -0 0"/>
    <parent link="base_link"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.443460952792061" upper="0" effort="40" velocity="2"/>
  </joint>
  <joint name="joint2" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963267948963 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.443460952792061" effort="40" velocity="2"/>
  </joint>
  <joint name="joint3" type="revolute">
    <origin xyz="0 -0.32 0.00000000000000005551115123125783" rpy="1.5707963267948963 -0 0"/>
    <parent link="link2"/>
    <child link="link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.3089969389957472" upper="1.4835298641951802" effort="20" velocity="2"/>
  </joint>
  <joint name="joint4" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963267948963 0 0"/>
    <parent link="link3"/>
    <child link="link4"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.0943951023931953" effort="20" velocity="2"/>
  </joint>
  <joint name="joint5" type="revolute">
    <origin xyz="0 -0.26 0.00000000000000005551115123125783" rpy="1.5707963267948963 -0 0"/>
    <parent link="link4"/>
    <child link="link5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.4835298641951802" upper="1.4835298641951802" effort="5" velocity="2"/>
  </joint>
  <joint name="joint6" type="revolute">
    <origin xyz="0 0 0" rpy="-0.7853981633974484 -1.5707963267948963 -0.7853981633974483"/>
    <parent link="link5"/>
    <child link="link6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.3490658503988659" upper="0.5235987755982988" effort="5" velocity="2"/>
  </joint>
  <joint name="joint7" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963267948963 0 0"/>
    <parent link="link6"/>
    <child link="link7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0471975511965976" upper="0.8726646259971648" effort="5" velocity="2"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <origin xyz="0.09 0 0" rpy="0 -0 0"/>
    <parent link="link7"/>
    <child link="tool"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0" effort="0" velocity="0"/>
  </joint>
</robot>