within DrillStringDynamics.Interfaces;
connector Flange_a "One-dimensional rotational flange of a shaft (filled circle icon), as Modelica.Mechanics.Rotational.Interfaces.Flange_a"
  Units.Angle phi "Absolute rotation angle of flange";
  flow Units.Torque tau "Cut torque in the flange";
  annotation (Documentation(info="<html>
<p>Rotational flange. <code>phi</code> is the absolute angle [rad]; <code>tau</code> is the cut
torque [N.m], positive when it acts on the component in the positive direction of rotation. Same
variables as the MSL <code>Flange_a</code>, so the two connect.</p>
</html>"), Icon(graphics={Ellipse(extent={{-100,100},{100,-100}}, lineColor={0,0,0},
          fillColor={95,95,95}, fillPattern=FillPattern.Solid)}));
end Flange_a;
