within DrillStringDynamics.Interfaces;
partial model PartialTwoFlanges "Component with two rotational flanges"
  Flange_a flange_a "Flange of left shaft"
    annotation (Placement(transformation(extent={{-110,-10},{-90,10}})));
  Flange_b flange_b "Flange of right shaft"
    annotation (Placement(transformation(extent={{90,-10},{110,10}})));
  annotation (Documentation(info="<html>
<p>Base class of components with two flanges (no equations).</p>
</html>"));
end PartialTwoFlanges;
