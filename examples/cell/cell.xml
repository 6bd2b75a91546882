<!-- An example work cell for `mjws place` (see README.md beside this file). World frame: z up, metres.
     A work table with a fixture plate and an upright panel on it, and a guard wall along one side.
     Static geoms only: mjws attaches the arm at each candidate base itself. -->
<mujoco model="example cell">
  <visual>
    <global offwidth="1600" offheight="1600"/>
  </visual>
  <worldbody>
    <light name="top" pos="0.4 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.05" rgba="0.55 0.6 0.65 1"/>
    <!-- the table: top at z = 0.75 m, x from -0.4 to 1.1, y from -0.6 to 0.6 -->
    <geom name="table" type="box" pos="0.35 0 0.725" size="0.75 0.6 0.025" rgba="0.72 0.6 0.45 1"/>
    <geom name="table_leg" type="box" pos="0.35 0 0.35" size="0.6 0.5 0.35" rgba="0.5 0.45 0.4 1"/>
    <!-- the fixture plate (parts are picked from above it) and an upright panel (pegs go in from the side) -->
    <geom name="fixture" type="box" pos="0.7 0 0.775" size="0.18 0.3 0.025" rgba="0.3 0.35 0.5 1"/>
    <geom name="panel" type="box" pos="0.98 0 1.0" size="0.02 0.3 0.25" rgba="0.3 0.35 0.5 1"/>
    <!-- a guard wall along y = -0.9 -->
    <geom name="guard" type="box" pos="0.3 -0.9 1.0" size="1.5 0.02 1.0" rgba="0.8 0.8 0.2 0.6"/>
  </worldbody>
</mujoco>
