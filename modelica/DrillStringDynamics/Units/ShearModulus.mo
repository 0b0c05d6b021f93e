within DrillStringDynamics.Units;
type ShearModulus = Real(final quantity="ShearModulus", final unit="Pa") "Shear modulus [Pa]";
