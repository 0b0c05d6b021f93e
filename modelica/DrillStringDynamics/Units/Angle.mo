within DrillStringDynamics.Units;
type Angle = Real(final quantity="Angle", final unit="rad", displayUnit="deg") "Angle [rad]";
