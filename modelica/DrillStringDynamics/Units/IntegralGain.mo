within DrillStringDynamics.Units;
type IntegralGain = Real(final quantity="IntegralGain", final unit="N.m/rad") "Integral gain of a speed controller [N.m/rad]";
