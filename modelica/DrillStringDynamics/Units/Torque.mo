within DrillStringDynamics.Units;
type Torque = Real(final quantity="Torque", final unit="N.m") "Torque [N.m]";
