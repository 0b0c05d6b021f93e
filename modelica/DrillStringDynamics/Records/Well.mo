within DrillStringDynamics.Records;
record Well "The well of DrillString.fmu: the hole (mud, casing shoe, wall friction) and a parametric J/S profile"
  parameter Units.Density mud_density(min=0) = 1200 "Mud density rho_mud (buoyancy factor 1 - rho_mud / rho of the string)";
  parameter Units.Length shoe_depth(min=0) = 0 "Measured depth of the casing shoe: cased hole above, open hole below";
  parameter Real mu_static_cased(unit="1", min=0) = 0.25 "Static wall friction coefficient in the cased hole [1]";
  parameter Real mu_kinetic_cased(unit="1", min=0) = 0.2 "Kinetic wall friction coefficient in the cased hole, <= static [1]";
  parameter Real mu_static_open(unit="1", min=0) = 0.35 "Static wall friction coefficient in the open hole [1]";
  parameter Real mu_kinetic_open(unit="1", min=0) = 0.3 "Kinetic wall friction coefficient in the open hole, <= static [1]";
  parameter Units.Length kickoff_depth(min=0) = 0 "Profile: measured depth where the build starts";
  parameter Units.BuildRate build_rate(min=0) = 3*Constants.pi/180/30 "Profile: build rate (3 deg/30 m)";
  parameter Units.Angle hold_inclination(min=0, max=Constants.pi) = 0 "Profile: inclination of the hold section (0: vertical well)";
  parameter Units.Angle azimuth = 0 "Profile: azimuth of the well's vertical plane";
  parameter Units.Length drop_depth(min=0) = 0 "Profile: measured depth where the drop starts (with drop_rate > 0), at or below the end of the build";
  parameter Units.BuildRate drop_rate(min=0) = 0 "Profile: drop rate (0: no drop, a J profile; > 0: an S profile)";
  parameter Units.Angle final_inclination(min=0, max=Constants.pi) = 0 "Profile: inclination at the end of the drop, < hold_inclination";
  annotation (Documentation(info="<html>
<p>The <code>well.*</code> parameters of <code>DrillString.fmu</code> with the defaults of the
project's parameter schema. The profile lies in one vertical plane: vertical to
<code>kickoff_depth</code>, a build at <code>build_rate</code> to <code>hold_inclination</code>, a
straight hold; with <code>drop_rate</code> &gt; 0 a drop from <code>drop_depth</code> to
<code>final_inclination</code> (<a href=\"modelica://DrillStringDynamics.Functions.profileInclination\">profileInclination</a>).
The wall friction is that of the cased hole for the elements whose mid depth lies above
<code>shoe_depth</code>, of the open hole for the others.</p>
</html>"));
end Well;
