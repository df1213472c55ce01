<!--
  The unicycle robot of rhcd's configs as a MuJoCo model: a planar chassis
  (slides in x and y, a hinge about z) driven by a force F along its heading
  and a torque tau about the vertical, with the wheels' lateral no-slip
  constraint as a stiff lateral damper at the axle. mujoco_plant.py sets the
  mass (M) and the yaw inertia (J) from the config's [plant.robot]; the values
  below are config/external.toml's: M = 4 kg, J = 0.08 kg m^2. The output
  point L_a = 0.25 m ahead of the axle is where the controller steers.

  What rhcd's model does not have (the robot's uncertainty): the lateral
  damper lets the axle slip by about M v omega / kv (1 mm/s at v = 1 m/s,
  omega = 1 rad/s); yaw damping 0.004 N m s; MuJoCo's own implicit
  integration of the whole.

  Pitfalls: with these affine dampers use the implicit integrator
  (implicitfast gave wrong velocities); the inertia must satisfy the
  triangle inequality (Ixx + Iyy >= Izz), even with roll and pitch locked.
-->
<mujoco model="rhcd-unicycle">
  <option timestep="0.001" integrator="implicit" gravity="0 0 -9.81"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1" contype="0" conaffinity="0" rgba="0.8 0.8 0.8 1"/>
    <body name="chassis" pos="0 0 0.1">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <joint name="yaw" type="hinge" axis="0 0 1" damping="0.004"/>
      <inertial pos="0 0 0" mass="4" diaginertia="0.05 0.05 0.08"/>
      <geom type="box" size="0.2 0.15 0.05" contype="0" conaffinity="0" mass="0" rgba="0.2 0.4 0.8 1"/>
      <geom type="cylinder" size="0.08 0.02" pos="0 0.17 -0.02" euler="90 0 0" contype="0" conaffinity="0" mass="0"/>
      <geom type="cylinder" size="0.08 0.02" pos="0 -0.17 -0.02" euler="90 0 0" contype="0" conaffinity="0" mass="0"/>
      <site name="axle" pos="0 0 0"/>
      <site name="output_point" pos="0.25 0 0" size="0.02"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="F" site="axle" gear="1 0 0 0 0 0"/>
    <motor name="tau" site="axle" gear="0 0 0 0 0 1"/>
    <velocity name="no_slip" site="axle" gear="0 1 0 0 0 0" kv="4000"/>
  </actuator>
</mujoco>
