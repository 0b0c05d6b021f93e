within DrillStringDynamics.Units;
type RotationalDampingConstant = Real(final quantity="RotationalDampingConstant", final unit="N.m.s/rad") "Torsional viscous damping coefficient [N.m.s/rad]";
