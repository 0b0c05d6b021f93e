within DrillStringDynamics.UsersGuide;
class References "References"
  annotation (DocumentationClass=true, Documentation(info="<html>
<ul>
<li>Numerical Investigation of the Nonlinear Drill String Dynamics Under Stick-Slip Vibration.
    MDPI, 2024 (the paper the models follow: Eq. 1-12, Tables 1, 3, 6, Fig. 6).</li>
<li>J.D. Jansen, L. van den Steen: Active damping of self-excited torsional vibrations in oil well
    drillstrings. Journal of Sound and Vibration 179(4), 1995.</li>
<li>E.M. Navarro-Lopez, D. Cortes: Avoiding harmful oscillations in a drillstring through dynamical
    analysis. Journal of Sound and Vibration 307, 2007.</li>
<li>D. Karnopp: Computer simulation of stick-slip friction in mechanical dynamic systems. Journal of
    Dynamic Systems, Measurement, and Control 107, 1985.</li>
<li>A. Kyllingstad, P.J. Nessjoen: A new stick-slip prevention system. SPE/IADC Drilling Conference,
    2009 (SoftSpeed tuning of the top drive).</li>
<li>S. Dwars: Recent advances in soft torque rotary systems. SPE/IADC-173037-MS, 2015 (Z-Torque: torque
    feedback through a band-pass).</li>
<li>U.J.F. Aarsnes, F. di Meglio, R.J. Shor: Benchmarking of industrial stick-slip mitigation
    controllers. IFAC-PapersOnLine 51(8), 233-238, 2018 (the SoftTorque and Z-Torque presets).</li>
<li>Modelica Association: Modelica Standard Library, Modelica.Mechanics.Rotational (connector and
    sign conventions).</li>
</ul>
</html>"));
end References;
