within DrillStringDynamics.Functions;
function profileInclination "Inclination of a parametric J/S well profile at a measured depth"
  input Units.Length md "Measured depth";
  input Records.Well well "The well (its profile parameters)";
  output Units.Angle inc "Inclination at md";
protected
  Units.Length mdBuild "Measured depth of the end of the build";
  Units.Length mdDrop "Measured depth of the end of the drop";
algorithm
  if well.hold_inclination <= 0 then
    inc := 0;
  else
    mdBuild := well.kickoff_depth + well.hold_inclination/well.build_rate;
    inc := if md <= well.kickoff_depth then 0 elseif md < mdBuild then (md - well.kickoff_depth)*well.build_rate
      else well.hold_inclination;
    if well.drop_rate > 0 and md > well.drop_depth then
      mdDrop := well.drop_depth + (well.hold_inclination - well.final_inclination)/well.drop_rate;
      inc := if md < mdDrop then well.hold_inclination - (md - well.drop_depth)*well.drop_rate else well.final_inclination;
    end if;
  end if;
  annotation (Documentation(info="<html>
<p>The profile of <a href=\"modelica://DrillStringDynamics.Records.Well\">Records.Well</a> in its
vertical plane: inclination 0 down to <code>kickoff_depth</code>, growing at <code>build_rate</code>
to <code>hold_inclination</code>, constant, and with <code>drop_rate</code> &gt; 0 falling from
<code>drop_depth</code> at <code>drop_rate</code> to <code>final_inclination</code>. Between the
profile's stations the minimum-curvature arcs of a planar well are circular, so that the inclination
is linear in measured depth: this is the core's <code>ds_well_profile_stations</code> followed by
<code>ds_well_min_curvature</code>.</p>
</html>"));
end profileInclination;
