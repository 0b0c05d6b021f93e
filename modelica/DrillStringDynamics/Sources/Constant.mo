within DrillStringDynamics.Sources;
block Constant "Generate a constant signal"
  parameter Real k(start=1) "Constant output value";
  Interfaces.RealOutput y "Connector of Real output signal"
    annotation (Placement(transformation(extent={{100,-10},{120,10}})));
equation
  y = k;
  annotation (Documentation(info="<html>
<p><code>y = k</code> (as <code>Modelica.Blocks.Sources.Constant</code>).</p>
</html>"));
end Constant;
