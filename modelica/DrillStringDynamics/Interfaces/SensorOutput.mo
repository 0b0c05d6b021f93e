within DrillStringDynamics.Interfaces;
connector SensorOutput "Virtual sensor of the string: its measured depth and the speed and torque there"
  parameter Units.Length depth(min=0) = 0 "Measured depth of the sensor from the top (0 <= depth <= the string's length)";
  output Units.AngularVelocity speed "Angular speed at the depth: linear between the nodes of the element it lies in";
  output Units.Torque torque "Torque at the depth: the elastic torque of the element it lies in (> 0 when the top leads)";
  annotation (Documentation(info="<html>
<p>The outputs <code>sensor[k].speed</code> and <code>sensor[k].torque</code> and the parameter
<code>sensor[k].depth</code> of <code>DrillString.fmu</code>: at a depth on a node the element is the
one below it (the last element at the bit), as in the core's <code>ds_sensor</code>.</p>
</html>"));
end SensorOutput;
