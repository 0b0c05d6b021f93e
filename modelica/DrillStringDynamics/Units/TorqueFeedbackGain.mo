within DrillStringDynamics.Units;
type TorqueFeedbackGain = Real(final quantity="TorqueFeedbackGain", final unit="rad/(N.m.s)") "Gain from a torque to a speed error [rad/(N.m.s)]";
