within DrillStringDynamics.Units;
type DampingCoefficientMass = Real(final quantity="DampingCoefficient", final unit="1/s") "Mass-proportional Rayleigh coefficient alpha [1/s]";
