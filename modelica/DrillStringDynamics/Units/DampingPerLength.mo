within DrillStringDynamics.Units;
type DampingPerLength = Real(final quantity="RotationalDampingPerLength", final unit="N.m.s/(rad.m)") "Torsional viscous damping per unit length [N.m.s/(rad.m)]";
