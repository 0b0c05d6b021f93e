within DrillStringDynamics.Units;
type FrictionSpeed = enumeration(
    Angular "v = |omega_b|, the bit angular speed [rad/s] (paper Eq. 2 as printed)",
    SlipRate "v = R_b*|omega_b|, the slip rate of the contact [m/s] (ABAQUS exponential decay)")
  "Speed the velocity weakening of the bit-rock friction uses";
