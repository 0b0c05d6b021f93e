within DrillStringDynamics.Records;
record PointInertia "A point inertia on the string (a point-inertia slot of DrillString.fmu)"
  parameter Units.Length depth(min=0) = 0 "Measured depth of the point inertia from the top, 0 <= depth <= the string's length (split between the two nodes of its element by linear interpolation)";
  parameter Units.Inertia inertia(min=0) = 0 "Polar mass moment of inertia of the point inertia, added to the mass matrix diagonal with its alpha share of the Rayleigh damping (0: slot unused)";
  annotation (Documentation(info="<html>
<p>The fields of a point-inertia slot of <code>DrillString.fmu</code> (<code>point_inertia[k].depth</code>,
<code>point_inertia[k].inertia</code>) with its defaults (inertia 0: the slot is unused).</p>
</html>"));
end PointInertia;
