within DrillStringDynamics.Units;
type SecondMomentOfArea = Real(final quantity="SecondMomentOfArea", final unit="m4") "Polar second moment of area [m4]";
