within DrillStringDynamics.Units;
type TorsionalImpedance = Real(final quantity="TorsionalImpedance", final unit="N.m.s/rad") "Torsional characteristic impedance [N.m.s/rad]";
