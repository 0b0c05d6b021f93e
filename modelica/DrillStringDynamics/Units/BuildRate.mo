within DrillStringDynamics.Units;
type BuildRate = Real(final quantity="AngularRatePerLength", final unit="rad/m") "Change of the well's inclination per measured depth [rad/m]";
