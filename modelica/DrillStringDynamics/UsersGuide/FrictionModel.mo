within DrillStringDynamics.UsersGuide;
class FrictionModel "Bit-rock friction: equations and stick-slip switching"
  annotation (DocumentationClass=true, Documentation(info="<html>
<p>The torque on bit T_b (paper Eq. 1-2 and 11-12):</p>
<pre>  T0    = mu_s R_b W_b                                       break-away torque
  T_sl  = mu(v) R_b W_b,   mu(v) = mu_c + (mu_s - mu_c) exp(-gamma v)
  v     = |omega_b|   (frictionSpeed = Angular: the paper's Eq. 2 as printed)
        = R_b |omega_b|   (frictionSpeed = SlipRate: the slip rate ABAQUS's exponential decay uses)

  stick: omega_b = 0 and T_b = T_st while |T_st| &lt;= T0     (T_st: the holding torque)
  slip:  T_b = T_sl(v) sgn(omega_b)</pre>
<p>with the paper's Table 3 values mu_s = 0.8, mu_c = 0.5, gamma = 0.9, R_b = 0.1555 m.</p>
<p><b>True stick state.</b> The stick phase is set-valued and is modelled as such: while stuck the
friction element imposes zero acceleration on the bit and its torque is the unknown holding torque
(an algebraic loop the tool solves with the bit inertia); there is no tanh regularisation and no
viscous band. Switching is by events:</p>
<ul>
<li>stuck to sliding when |T_st| exceeds T0 (direction: the sign of T_st);</li>
<li>sliding to stuck when the bit speed crosses zero; if the holding torque at that instant exceeds
    T0 the event iteration switches straight on to sliding the other way.</li>
</ul>
<p>This is Karnopp's switch model (Eq. 11) in the limit V_d -&gt; 0, and the same law the Python core
solves per time step. Velocity weakening makes the sliding branch unstable at low speed, which is
what drives the stick-slip limit cycle.</p>
<p><b>Which friction speed?</b> With the decay on the angular speed, the paper's FE string ramped to
7.33 rad/s over 10 s ends on steady sliding (the case is bistable; the abrupt start of the lumped
Fig. 6 run does stick and slip). With the decay on the slip rate the ramped FE run sticks and slips
as the paper reports. The FE example therefore uses <code>SlipRate</code>; the lumped example uses
the paper's Eq. 2.</p>
</html>"));
end FrictionModel;
