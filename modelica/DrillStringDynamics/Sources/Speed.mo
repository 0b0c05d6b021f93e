within DrillStringDynamics.Sources;
model Speed "Forced movement of a flange according to a reference angular velocity signal"
  parameter Boolean exact = true "true: w = w_ref exactly; false: w_ref filtered by a first-order lag of time constant 1/w_crit";
  parameter Units.AngularVelocity w_crit = 2000 "Inverse time constant of the filter if exact = false [1/s]";
  Interfaces.Flange_b flange "Flange driven at the reference speed"
    annotation (Placement(transformation(extent={{90,-10},{110,10}})));
  Interfaces.RealInput w_ref(unit="rad/s") "Reference angular velocity [rad/s]"
    annotation (Placement(transformation(extent={{-140,-20},{-100,20}})));
  Units.Angle phi(start=0, fixed=true) "Rotation angle of the flange";
  Units.AngularVelocity w(start=0, fixed=not exact) "Angular velocity of the flange";
equation
  phi = flange.phi;
  der(phi) = w;
  if exact then
    w = w_ref;
  else
    der(w) = w_crit*(w_ref - w);
  end if;
  annotation (Documentation(info="<html>
<p>Rotary table / quill with prescribed speed (massless, infinitely stiff drive), as
<code>Modelica.Mechanics.Rotational.Sources.Speed</code>:</p>
<pre>  der(phi) = w,   w = w_ref                     (exact = true)
                  der(w) = w_crit (w_ref - w)     (exact = false)</pre>
<p>With <code>exact = true</code> an inertia connected directly to the flange needs the derivative of
<code>w_ref</code> (the tool differentiates the signal); when <code>w_ref</code> is an external
input (FMU) use <code>exact = false</code>. The reaction torque <code>flange.tau</code> is the torque
the driven system needs; <code>-flange.tau</code> is the surface torque.</p>
</html>"));
end Speed;
