within DrillStringDynamics.Types;
type TopDriveController = enumeration(
    Stiff "Stiff high-gain PI: kp = J w_c, ki = kp w_c/5 (FMU code 0)",
    SoftSpeed "SoftSpeed (Kyllingstad and Nessjoen 2009): kp = zeta, ki = (2 pi f_s)^2 J (FMU code 1)",
    SoftTorque "SoftTorque: kp = 4 zeta, ki = (2 pi f_s)^2 J (FMU code 2)",
    ZTorque "Z-Torque (Dwars 2015): kp = 100 zeta, ki = 5 J, torque feedback Z = 1/zeta (FMU code 3)")
  "Speed controller of the top drive (the TopDrive FMU's controller codes 0..3 in this order)";
