within DrillStringDynamics.Sources;
block Ramp "Generate a ramp signal"
  parameter Real height = 1 "Height of ramp";
  parameter Units.Time duration(min=0, start=2) "Duration of ramp (= 0 gives a step)";
  parameter Real offset = 0 "Offset of output signal";
  parameter Units.Time startTime = 0 "Output = offset for time < startTime";
  Interfaces.RealOutput y "Connector of Real output signal"
    annotation (Placement(transformation(extent={{100,-10},{120,10}})));
equation
  y = offset + (if time < startTime then 0 else if time < startTime + duration then (time - startTime)*height/max(duration, Constants.small) else height);
  annotation (Documentation(info="<html>
<p>As <code>Modelica.Blocks.Sources.Ramp</code>: <code>offset</code> before
<code>startTime</code>, rising linearly by <code>height</code> over <code>duration</code>, then
constant. The paper ramps the rotary speed over the first 10 s of its FE runs.</p>
</html>"));
end Ramp;
