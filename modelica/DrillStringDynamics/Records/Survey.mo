within DrillStringDynamics.Records;
record Survey "Survey stations of a well path: measured depth, inclination and azimuth (the FMI 3.0 arrays survey.* of DrillString.fmu)"
  parameter Integer n_stations(min=0, max=200) = 0 "Number of survey stations (0: none)";
  parameter Units.Length md[n_stations] = zeros(n_stations) "Measured depth of each station from the string's top: 0 first, increasing, the last at or below the string's length";
  parameter Units.Angle inclination[n_stations] = zeros(n_stations) "Inclination of each station, 0 (vertical) .. pi";
  parameter Units.Angle azimuth[n_stations] = zeros(n_stations) "Azimuth of each station (0 north, pi/2 east)";
  annotation (Documentation(info="<html>
<p>A well path as a survey listing: <code>n_stations</code> stations, each with its measured depth
<code>md</code> [m], <code>inclination</code> [rad] and <code>azimuth</code> [rad], top to bottom, the
arrays <code>survey.md</code>, <code>survey.inclination</code>, <code>survey.azimuth</code> of the FMI
3.0 <code>DrillString.fmu</code> (FMI 2.0: the text <code>well.survey</code>, \"md inc azi\" per line
in m and deg). Between the stations the path follows minimum-curvature arcs
(<a href=\"modelica://DrillStringDynamics.Functions.surveyInclinationAzimuth\">surveyInclinationAzimuth</a>).
A survey listed in degrees converts with <code>Constants.pi/180</code>, e.g.
<code>inclination = {0, 0, 6, 18}*Constants.pi/180</code>.</p>
</html>"));
end Survey;
