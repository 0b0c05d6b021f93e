within DrillStringDynamics.Components;
model BitRockFriction "Bit-rock friction: static-kinetic exponential decay with a true stick state (paper Eq. 1-2, 11-12)"
  extends Interfaces.PartialFriction;
  parameter Real mu_s(unit="1", min=0) = 0.8 "Static friction coefficient mu_s [1]";
  parameter Real mu_c(unit="1", min=0) = 0.5 "Kinetic (Coulomb) friction coefficient mu_c [1], 0 < mu_c <= mu_s";
  parameter Units.DecayCoefficient gamma(min=0) = 0.9 "Decay coefficient gamma [s/rad (Angular) or s/m (SlipRate)]";
  parameter Units.Length R_b(min=0) = 0.1555 "Bit radius";
  parameter Units.FrictionSpeed frictionSpeed = Units.FrictionSpeed.Angular "Speed the decay uses: bit angular speed or slip rate R_b*|w|";
  Interfaces.RealInput wob(unit="N") "Weight on bit W_b [N], >= 0"
    annotation (Placement(transformation(extent={{-20,-20},{20,20}}, rotation=-90, origin={0,120})));
  Real mu(unit="1") "Current friction coefficient mu(v) [1]";
  Real v "Speed in the decay law: |w| [rad/s] (Angular) or R_b*|w| [m/s] (SlipRate)";
equation
  assert(wob >= 0, "BitRockFriction: the weight on bit must be >= 0");
  v = if frictionSpeed == Units.FrictionSpeed.SlipRate then R_b*noEvent(abs(w)) else noEvent(abs(w));
  mu = mu_c + (mu_s - mu_c)*exp(-gamma*v);
  tau0 = mu_s*R_b*wob;
  tau_sl = mu*R_b*wob;
  annotation (Documentation(info="<html>
<p>Torque on bit T_b (paper Eq. 1, 2, 11, 12), with <code>tau = T_b &gt; 0</code> resisting
forward rotation:</p>
<pre>  T0   = mu_s R_b W_b                                   break-away torque
  T_sl = mu(v) R_b W_b,  mu(v) = mu_c + (mu_s - mu_c) exp(-gamma v)
  v    = |omega_b|        (frictionSpeed = Angular, the paper's Eq. 2 as printed)
  v    = R_b |omega_b|    (frictionSpeed = SlipRate, the slip rate ABAQUS's exponential decay uses)

  stuck:    omega_b = 0,  T_b = T_st (holding torque),  while |T_st| &lt;= T0
  sliding:  T_b = T_sl(v) sgn(omega_b)</pre>
<p>Mode logic (event driven, no tanh) from
<a href=\"modelica://DrillStringDynamics.Interfaces.PartialFriction\">PartialFriction</a>.
Defaults are the paper's Table 3: mu_s = 0.8, mu_c = 0.5, gamma = 0.9, R_b = 0.1555 m.</p>
</html>"));
end BitRockFriction;
