within DrillStringDynamics.Units;
type RotationalSpringConstant = Real(final quantity="RotationalSpringConstant", final unit="N.m/rad") "Torsional stiffness [N.m/rad]";
