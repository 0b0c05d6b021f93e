within DrillStringDynamics.Units;
type Density = Real(final quantity="Density", final unit="kg/m3") "Mass density [kg/m3]";
