within DrillStringDynamics.Units;
type DecayCoefficient = Real(final quantity="DecayCoefficient") "Exponential decay coefficient gamma [s/rad for the angular friction speed, s/m for the slip rate]";
