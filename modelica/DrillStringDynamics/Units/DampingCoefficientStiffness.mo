within DrillStringDynamics.Units;
type DampingCoefficientStiffness = Real(final quantity="DampingCoefficient", final unit="s") "Stiffness-proportional Rayleigh coefficient beta [s]";
