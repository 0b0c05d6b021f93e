within DrillStringDynamics.Records;
record Section "One section of the drill string (a section slot of DrillString.fmu)"
  parameter Units.Length length(min=0) = 2000 "Length of the section";
  parameter Units.Diameter outer_diameter(min=0) = 0.1270 "Outer diameter D of the section";
  parameter Units.Diameter inner_diameter(min=0) = 0.1086 "Inner diameter d of the section (0 <= d < D)";
  parameter Units.Diameter contact_diameter(min=0) = 0 "Contact (tool-joint) diameter of the section, >= D (0: equal to D)";
  parameter Units.Density density = 7850 "Density rho of the section";
  parameter Units.ShearModulus shear_modulus = 7.96e10 "Shear modulus G of the section";
  parameter Integer elements(min=1) = 64 "Number of finite elements of the section";
  annotation (Documentation(info="<html>
<p>The fields of a section slot of <code>DrillString.fmu</code> (<code>section[k].length</code>, ...)
with its defaults for slot 1 (the paper's drill pipe).</p>
</html>"));
end Section;
