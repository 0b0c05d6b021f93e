within DrillStringDynamics.Validation;
block StickSlipStatistics "Online stick-slip figures of the bit: speed peak, stick-slip period, stuck fraction (the paper's protocol)"
  parameter Units.Time tStatistics = 10 "Start of the statistics window (stuck fraction)";
  parameter Units.Time tSteady = 70 "Start of the steady window (peak, period)";
  Interfaces.RealInput w(unit="rad/s") "Bit angular speed [rad/s]";
  Interfaces.RealInput a(unit="rad/s2") "Bit angular acceleration [rad/s2]";
  Interfaces.RealInput mode(unit="1") "Bit friction mode (-1, 0, 1)";
  discrete Units.AngularVelocity peak(start=0, fixed=true) "Largest local maximum of the bit speed in the steady window";
  Integer stickEvents(start=0, fixed=true) "Number of stick onsets in the steady window";
  discrete Units.Time tFirst(start=0, fixed=true) "First stick onset in the steady window";
  discrete Units.Time tLast(start=0, fixed=true) "Last stick onset in the steady window";
  Units.Time tStuck(start=0, fixed=true) "Time spent stuck in the statistics window";
  Units.Time period "Stick-slip period: mean interval between stick onsets in the steady window";
  Real stuckFraction(unit="1") "Fraction of the statistics window spent stuck [1]";
  Boolean stuck "The bit is stuck";
equation
  stuck = mode > -0.5 and mode < 0.5;
  when a < 0 then
    peak = if time >= tSteady then max(pre(peak), w) else pre(peak);
  end when;
  when stuck then
    stickEvents = if time >= tSteady then pre(stickEvents) + 1 else pre(stickEvents);
    tFirst = if time >= tSteady and pre(stickEvents) == 0 then time else pre(tFirst);
    tLast = if time >= tSteady then time else pre(tLast);
  end when;
  der(tStuck) = if stuck and time >= tStatistics then 1 else 0;
  stuckFraction = if time > tStatistics then tStuck/(time - tStatistics) else 0;
  period = if stickEvents >= 2 then (tLast - tFirst)/(stickEvents - 1) else 0;
  annotation (Documentation(info="<html>
<p>The paper's analysis protocol (section 4) evaluated with events instead of samples:</p>
<ul>
<li><code>peak</code>: the largest local maximum of the bit speed (events where the bit
    acceleration becomes negative) after <code>tSteady</code>;</li>
<li><code>period</code>: (t_last - t_first)/(n - 1) over the n stick onsets after
    <code>tSteady</code> (= the mean interval between onsets);</li>
<li><code>stuckFraction</code>: time stuck after <code>tStatistics</code> divided by the time elapsed
    since then.</li>
</ul>
</html>"));
end StickSlipStatistics;
