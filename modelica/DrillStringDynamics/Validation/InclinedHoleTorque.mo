within DrillStringDynamics.Validation;
model InclinedHoleTorque "Straight inclined hole in steady rotation: surface torque - torque on bit = sum mu_k r w_b sin(inc) dL"
  parameter Units.Angle inclination = 30*Constants.pi/180 "Inclination of the straight hole (constant from the top to the bit)";
  parameter Units.AngularVelocity rotarySpeed = 7.33 "Rotary table speed after the ramp";
  parameter Units.Time rampTime = 10 "Duration of the rotary speed ramp";
  parameter Units.Force weightOnBit = 40000 "Weight on bit";
  parameter Integer nPipe = 16 "Number of elements in the drill pipe";
  parameter Integer nCollar = 8 "Number of elements in the drill collars";
  parameter Real relTol(unit="1") = 1e-6 "Relative tolerance of the torque split [1]";
  Sources.Ramp speedSignal(height=rotarySpeed, duration=rampTime) "Rotary speed ramp";
  Sources.Constant wobSignal(k=weightOnBit) "Weight on bit";
  Sources.Speed rotaryTable "Rotary table (prescribed speed, drives node 0)";
  DrillStrings.FEString string(nElements={nPipe, nCollar}, N=nPipe + nCollar, alpha=0, beta=0.5, enableContact=true,
    inc=fill(inclination, nPipe + nCollar + 1), wob=weightOnBit) "Paper's string in the straight inclined hole, stiffness-proportional damping only";
  Components.BitRockFriction bitRock(mu_s=0.5, mu_c=0.5) "Bit-rock friction without decay (Coulomb, mu = 0.5): steady sliding";
  final parameter Units.Torque contactTorque_ref = sum({string.mu_kOpen*string.D_contact[s]/2*string.rho[s]*Constants.g_n*Constants.pi/4*(string.D[s]^2 - string.d[s]^2)*(1 - string.rho_mud/string.rho[s])*sin(inclination)*string.L[s] for s in 1:string.nSections}) "Closed form sum over the sections of mu_k r w_b sin(inc) L";
  Units.Torque torqueSplit = string.tau_surface - bitRock.tau "Surface torque minus torque on bit";
  Boolean passed "torqueSplit within relTol of contactTorque_ref (meaningful at the end of the run)";
equation
  connect(speedSignal.y, rotaryTable.w_ref);
  connect(rotaryTable.flange, string.flange_top);
  connect(string.flange_bit, bitRock.flange);
  connect(wobSignal.y, bitRock.wob);
  passed = abs(torqueSplit - contactTorque_ref) <= relTol*contactTorque_ref;
  annotation (experiment(StartTime=0, StopTime=60, Interval=0.05, Tolerance=1e-08),
    Documentation(info="<html>
<p>The paper's string (16 + 8 elements) in a straight hole inclined at 30 deg from the top to the
bit, with wall contact at every interior node, driven to 7.33 rad/s over 10 s. The bit friction has
no decay (mu_s = mu_c = 0.5) and the damping is stiffness-proportional only (alpha = 0,
beta = 0.5 s: no torque in rigid rotation, first mode damped at about 0.28), so that the string
settles on steady rotation, where</p>
<pre>  tau_surface - T_b = sum over the sections of mu_k (D_contact/2) w_b sin(inc) L
  w_b = rho g A (1 - rho_mud/rho)      buoyed weight per metre</pre>
<p>In a straight hole the soft-string normal force is the normal component of the buoyed weight
(the tension does not enter), so the right-hand side is a closed form, computed here from the
section data independently of the string's node lumping. <code>passed</code> is true when the two
agree to <code>relTol</code> = 1e-6 at the end of the run.</p>
</html>"));
end InclinedHoleTorque;
