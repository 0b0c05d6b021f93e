within DrillStringDynamics.Functions;
function surveyInclinationAzimuth "Inclination and azimuth of the well path at measured depths, by minimum curvature between survey stations"
  input Units.Length md[:] "Measured depths, within the survey: stationMd[1] <= md <= stationMd[end]";
  input Units.Length stationMd[:] "Measured depth of the survey stations, increasing";
  input Units.Angle stationInc[size(stationMd, 1)] "Inclination of the survey stations, 0 .. pi";
  input Units.Angle stationAzi[size(stationMd, 1)] "Azimuth of the survey stations";
  output Units.Angle incAzi[size(md, 1), 2] "Inclination (column 1, 0 .. pi) and azimuth (column 2, -pi .. pi) at each md";
protected
  Integer n = size(stationMd, 1) "Number of survey stations";
  Real T[n, 3](each unit="1") "Unit tangent (north, east, down) at each station [1]";
  Units.Angle beta[max(n - 1, 0)] "Dogleg angle of each arc, station j to j + 1";
  Boolean increasing "All station depths increase from station to station";
  Integer k "The current md lies on the arc from station k to k + 1";
  Real t[3](each unit="1") "Unit tangent at the current md [1]";
  Real f(unit="1") "Fraction of the arc at the current md, 0 .. 1 [1]";
  Real wa(unit="1") "Weight of the upper station's tangent in the interpolated tangent [1]";
  Real wb(unit="1") "Weight of the lower station's tangent in the interpolated tangent [1]";
algorithm
  assert(n >= 2, "surveyInclinationAzimuth: at least two survey stations are needed, got " + String(n));
  assert(min(stationInc) >= 0 and max(stationInc) <= Constants.pi, "surveyInclinationAzimuth: a station inclination lies outside 0 .. pi rad");
  for j in 1:n loop
    T[j, :] := {sin(stationInc[j])*cos(stationAzi[j]), sin(stationInc[j])*sin(stationAzi[j]), cos(stationInc[j])};
  end for;
  increasing := true;
  for j in 1:n - 1 loop
    increasing := increasing and stationMd[j + 1] > stationMd[j];
    beta[j] := 2*asin(min(0.5*sqrt((T[j + 1, 1] - T[j, 1])^2 + (T[j + 1, 2] - T[j, 2])^2 + (T[j + 1, 3] - T[j, 3])^2), 1));
  end for;
  assert(increasing, "surveyInclinationAzimuth: survey depths must increase from station to station");
  assert(max(beta) <= Constants.pi - 1e-9, "surveyInclinationAzimuth: the hole reverses its direction (a dogleg of 180 deg)");
  assert(min(md) >= stationMd[1] and max(md) <= stationMd[n], "surveyInclinationAzimuth: the measured depths "
    + String(min(md)) + " .. " + String(max(md)) + " m are not all within the survey " + String(stationMd[1]) + " .. "
    + String(stationMd[n]) + " m");
  for p in 1:size(md, 1) loop
    k := 1;
    for j in 2:n - 1 loop
      if md[p] > stationMd[j] then
        k := j;
      end if;
    end for;
    f := (md[p] - stationMd[k])/(stationMd[k + 1] - stationMd[k]);
    if beta[k] > 1e-9 then
      wa := sin((1 - f)*beta[k])/sin(beta[k]);
      wb := sin(f*beta[k])/sin(beta[k]);
    else
      wa := 1 - f;
      wb := f;
    end if;
    t := wa*T[k, :] + wb*T[k + 1, :];
    t := t/sqrt(t[1]^2 + t[2]^2 + t[3]^2);
    incAzi[p, 1] := acos(max(-1, min(1, t[3])));
    incAzi[p, 2] := if sqrt(t[1]^2 + t[2]^2) > 1e-12 then atan2(t[2], t[1]) elseif f < 0.5 then stationAzi[k] else stationAzi[k + 1];
  end for;
  annotation (Documentation(info="<html>
<p>The core's minimum-curvature interpolation (<code>core/ds_well.c</code>,
<code>ds_well_min_curvature</code>). Station j has the unit tangent (north, east, down)</p>
<pre>  t_j = (sin(inc_j) cos(azi_j), sin(inc_j) sin(azi_j), cos(inc_j)).</pre>
<p>A depth md lies on the arc from station k to station k + 1, the last interval whose upper station
lies above md (a depth on a station belongs to the interval above it). With the dogleg angle and the
fraction of the arc</p>
<pre>  beta = 2 asin(min(|t_k+1 - t_k| / 2, 1)),   f = (md - md_k) / (md_k+1 - md_k)</pre>
<p>the tangent at md is the great-circle interpolation of the two station tangents (the
minimum-curvature arc turns at a constant rate in their plane)</p>
<pre>  t = w_a t_k + w_b t_k+1, normalised,
  w_a = sin((1 - f) beta) / sin(beta),  w_b = sin(f beta) / sin(beta)   (beta &gt; 1e-9)
  w_a = 1 - f,                          w_b = f                          (a straight segment)</pre>
<p>and</p>
<pre>  inc = acos(t_down)                  (clamped to [-1, 1] against rounding)
  azi = atan2(t_east, t_north)        in -pi .. pi; for a vertical tangent (horizontal part &lt;= 1e-12)
                                      the azimuth of the nearer station (station k for f &lt; 0.5)</pre>
<p>Between two stations of the same azimuth the inclination is linear in measured depth; in a turn it
is not. The azimuth of a station comes back in -pi .. pi (a survey azimuth of 350 deg as -10 deg); the
normal forces use the change of azimuth modulo 2 pi
(<a href=\"modelica://DrillStringDynamics.Functions.softStringNormalForces\">softStringNormalForces</a>).
A depth outside the survey (above the first or below the last station: the core refuses it too; a
string longer than its survey is refused by the model that calls this function), fewer than two
stations, depths that do not increase and a dogleg of 180 deg stop with an assert.</p>
</html>"));
end surveyInclinationAzimuth;
