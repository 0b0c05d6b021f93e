within DrillStringDynamics.Interfaces;
connector Flange_b "One-dimensional rotational flange of a shaft (non-filled circle icon), as Modelica.Mechanics.Rotational.Interfaces.Flange_b"
  Units.Angle phi "Absolute rotation angle of flange";
  flow Units.Torque tau "Cut torque in the flange";
  annotation (Documentation(info="<html>
<p>Rotational flange, identical to <a href=\"modelica://DrillStringDynamics.Interfaces.Flange_a\">Flange_a</a>
except for the icon. Same variables as the MSL <code>Flange_b</code>.</p>
</html>"), Icon(graphics={Ellipse(extent={{-98,100},{102,-100}}, lineColor={0,0,0},
          fillColor={255,255,255}, fillPattern=FillPattern.Solid)}));
end Flange_b;
