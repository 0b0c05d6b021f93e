within DrillStringDynamics.Units;
type Diameter = Real(final quantity="Length", final unit="m") "Diameter [m]";
