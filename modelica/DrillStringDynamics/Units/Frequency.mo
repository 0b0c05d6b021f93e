within DrillStringDynamics.Units;
type Frequency = Real(final quantity="Frequency", final unit="Hz") "Frequency [Hz]";
