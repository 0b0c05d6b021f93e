"""TopDrive.fmu: the top-drive motor (inertia at the quill, PI speed loop with torque limit and
anti-windup, first-order drive-torque lag), a separate FMU to couple with DrillString.fmu:

    TopDrive.rotary_speed -> DrillString.rotary_speed,  DrillString.surface_torque -> TopDrive.load_torque
"""

from pythonfmu import DefaultExperiment

# see DrillString.py for why the shared base is imported as Fmi2Slave
from fmi_plumbing import CoreSlave as Fmi2Slave
from fmi_plumbing import Fmi2Causality, Fmi2Initial, Fmi2Variability, RealVar, declare_inputs, declare_parameters


class TopDrive(Fmi2Slave):

    description = ("Top drive: quill inertia with the motor folded in through the gear ratio, PI speed "
                   "controller (stiff, SoftSpeed, SoftTorque or Z-Torque) with torque limit, anti-windup, "
                   "torque feedback, drive-torque lag and encoder filter")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=20.0, step_size=0.01)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from drillstring.model.parameters import CALCULATED
        from drillstring.model.topdrive import TopDriveParams

        d = TopDriveParams()
        declare_inputs(self, "TopDrive")
        self.output("rotary_speed", "rotary_speed", "quill angular speed; connect to DrillString.rotary_speed",
                    unit="rad/s")
        self.output("motor_torque", "motor_torque", "drive torque at the quill (after the lag)", unit="N.m")
        self.output("setpoint_error", "setpoint_error",
                    "the controller's error e = set-point - measured speed - Z BP(s) tau_meas at the end of the "
                    "last step (set-point minus quill speed with the filters off)",
                    unit="rad/s")
        kp, ki = d.stiff_gains()
        declare_parameters(self, "TopDrive", starts={"kp": kp, "ki": ki, "torque_feedback": 0.0,
                                                     "pipe_impedance": d.pipe_impedance})
        for name, (unit, text, _) in CALCULATED.items():
            var = RealVar(name, causality=Fmi2Causality.calculatedParameter, variability=Fmi2Variability.fixed,
                          initial=Fmi2Initial.calculated, description=text, unit=unit)
            self._register(var, float, self._gain_getter(name.split("_")[0]), None)

    def _params(self, p):
        from drillstring.model.topdrive import TopDriveParams

        from drillstring.model.parameters import core_values

        kw = core_values("TopDrive", "topdrive", p)
        if core_values("TopDrive", "fmu", p)["gains_from_mode"]:  # kp, ki and torque_feedback are then not used
            kw["kp"] = kw["ki"] = kw["torque_feedback"] = None
        return TopDriveParams(**kw)

    def _gain_getter(self, key):
        def get():
            try:
                return self._params(self.p).gains()[key]
            except Exception:
                return 0.0
        return get

    def make_stepper(self, p):
        from drillstring.integrate.stepper import Stepper
        from drillstring.model.topdrive import topdrive_system

        params = self._params(p)
        return Stepper(topdrive_system(params), None, h=p["h"], topdrive=params)

    def advance(self, stepper, n, u):
        stepper.advance(n, speed_setpoint=u["speed_setpoint"], load_torque=u["load_torque"])
