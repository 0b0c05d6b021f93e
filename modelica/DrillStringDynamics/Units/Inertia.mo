within DrillStringDynamics.Units;
type Inertia = Real(final quantity="MomentOfInertia", final unit="kg.m2") "Mass moment of inertia [kg.m2]";
