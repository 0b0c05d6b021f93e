within DrillStringDynamics.Examples;
model SurveyedWell "Paper's string in a surveyed 3-D well (build to 44.5 deg while turning from 150 deg through south to 208 deg) with wall contact, through FMUs.DrillString"
  parameter Units.AngularVelocity rotarySpeed = 7.33 "Rotary table speed after the ramp (70 rpm)";
  parameter Units.Time rampTime = 10 "Duration of the rotary speed ramp";
  parameter Units.Force weightOnBit = 40000 "Weight on bit";
  parameter Integer nPipe = 32 "Number of elements in the drill pipe";
  parameter Integer nCollar = 8 "Number of elements in the drill collars";
  Sources.Ramp speedSignal(height=rotarySpeed, duration=rampTime) "Rotary speed ramp";
  Sources.Constant wobSignal(k=weightOnBit) "Weight on bit";
  FMUs.DrillString drillString(section(elements={nPipe, nCollar}, contact_diameter={0.1683, 0}), n_nodes=nPipe + nCollar + 1,
    friction_speed=1, contact_wob=weightOnBit, well(shoe_depth=1000), n_stations=12,
    survey(md={0, 450, 600, 750, 900, 1050, 1200, 1350, 1500, 1700, 1900, 2150},
      inclination={0, 0, 4.5, 9.5, 15, 21, 27, 33, 38, 42, 44, 44.5}*Constants.pi/180,
      azimuth={150, 150, 152, 155, 160, 167, 175, 184, 193, 201, 206, 208}*Constants.pi/180)) "The string (5 in pipe with 6 5/8 in tool joints, 9 in collars) in the surveyed well, casing shoe at 1000 m";
equation
  connect(speedSignal.y, drillString.rotary_speed);
  connect(wobSignal.y, drillString.wob);
  annotation (experiment(StartTime=0, StopTime=60, Interval=0.0125, Tolerance=1e-08),
    Documentation(info="<html>
<p>The paper's Table 1 string (2000 m of 5 in drill pipe with 6 5/8 in tool joints as contact
diameter, 150 m of 9 in collars, 32 + 8 elements) in a well given as survey stations, the way a
survey listing is entered in <a href=\"modelica://DrillStringDynamics.FMUs.DrillString\">FMUs.DrillString</a>
(<code>n_stations</code> and the arrays <code>survey.md</code>, <code>survey.inclination</code>,
<code>survey.azimuth</code>, as in the FMI 3.0 <code>DrillString.fmu</code>; the listing in degrees
converted with <code>Constants.pi/180</code>):</p>
<table border=\"1\" cellspacing=\"0\" cellpadding=\"2\">
<tr><th>md [m]</th><td>0</td><td>450</td><td>600</td><td>750</td><td>900</td><td>1050</td><td>1200</td><td>1350</td><td>1500</td><td>1700</td><td>1900</td><td>2150</td></tr>
<tr><th>inclination [deg]</th><td>0</td><td>0</td><td>4.5</td><td>9.5</td><td>15</td><td>21</td><td>27</td><td>33</td><td>38</td><td>42</td><td>44</td><td>44.5</td></tr>
<tr><th>azimuth [deg]</th><td>150</td><td>150</td><td>152</td><td>155</td><td>160</td><td>167</td><td>175</td><td>184</td><td>193</td><td>201</td><td>206</td><td>208</td></tr>
</table>
<p>Vertical to the kick-off at 450 m, then a build of up to 1.2 deg/30 m to 44.5 deg while the hole
turns to the west through south (azimuth 180 deg between 1200 and 1350 m). Between the stations the
path follows minimum-curvature arcs
(<a href=\"modelica://DrillStringDynamics.Functions.surveyInclinationAzimuth\">surveyInclinationAzimuth</a>);
the soft-string normal forces take the bends in both planes. Casing shoe at 1000 m (cased-hole wall
friction 0.25/0.2 above it, open hole 0.35/0.3 below), mud 1200 kg/m3; rotary speed ramped to
7.33 rad/s over 10 s, W_b = 40 kN, bit friction with the decay on the slip rate.</p>
<p>Outputs to look at: <code>drillString.bit_speed</code>, <code>drillString.surface_torque</code>,
<code>drillString.contact_torque</code>, <code>drillString.stuck_contact_nodes</code>,
<code>drillString.hook_load</code>; the path at the nodes: <code>drillString.string.inc</code>,
<code>drillString.string.azi</code>.</p>
</html>"));
end SurveyedWell;
