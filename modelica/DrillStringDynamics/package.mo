within ;
package DrillStringDynamics "Torsional stick-slip of oil-well drill strings: lumped and finite-element strings, bit-rock friction with a true stick state, top drive"
  annotation (version="0.1.0",
    Documentation(info="<html>
<p>A self-contained Modelica library mirroring the Python physics core of this project
(<code>fmu_src/drillstring</code>): the 5-DOF lumped-parameter drill string and the finite-element
drill string of the paper <i>Numerical Investigation of the Nonlinear Drill String Dynamics Under
Stick-Slip Vibration</i> (MDPI, 2024), velocity-weakening bit-rock friction with an event-driven stick
state, and a PI top drive.</p>
<p><b>No Modelica Standard Library needed.</b> The library loads on its own. Its flanges
(<code>phi</code> [rad], <code>flow tau</code> [N.m]) and signal connectors have the same variables as
<code>Modelica.Mechanics.Rotational.Interfaces.Flange_a/Flange_b</code> and
<code>Modelica.Blocks.Interfaces.RealInput/RealOutput</code>, so they connect directly to MSL
components.</p>
<p>See the <a href=\"modelica://DrillStringDynamics.UsersGuide\">UsersGuide</a>.</p>
</html>"));
end DrillStringDynamics;
