"""TopDrive.fmu: the top-drive motor (inertia at the quill, PI speed loop with torque limit and
anti-windup, first-order drive-torque lag), a separate FMU to couple with DrillString.fmu:

    TopDrive.rotary_speed -> DrillString.rotary_speed,  DrillString.surface_torque -> TopDrive.load_torque
"""

from pythonfmu import DefaultExperiment

# see DrillString.py for why the shared base is imported as Fmi2Slave
from fmi_plumbing import CoreSlave as Fmi2Slave
from fmi_plumbing import declare_gains, declare_inputs, declare_parameters, declare_topdrive_outputs, topdrive_params


class TopDrive(Fmi2Slave):

    description = ("Top drive: quill inertia with the motor folded in through the gear ratio, PI speed "
                   "controller (stiff, SoftSpeed, SoftTorque or Z-Torque) with torque limit, anti-windup, "
                   "torque feedback, drive-torque lag and encoder filter")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=20.0, step_size=0.01)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from drillstring.model.topdrive import TopDriveParams

        d = TopDriveParams()
        declare_inputs(self, "TopDrive")
        declare_topdrive_outputs(self, "rotary_speed", "quill angular speed; connect to DrillString.rotary_speed")
        kp, ki = d.stiff_gains()
        declare_parameters(self, "TopDrive", starts={"kp": kp, "ki": ki, "torque_feedback": 0.0,
                                                     "pipe_impedance": d.pipe_impedance})
        declare_gains(self, "TopDrive")

    def make_stepper(self, p):
        from drillstring.integrate.stepper import Stepper
        from drillstring.model.topdrive import topdrive_system

        params = topdrive_params("TopDrive", p)
        return Stepper(topdrive_system(params), None, h=p["h"], topdrive=params)

    def advance(self, stepper, n, u):
        stepper.advance(n, speed_setpoint=u["speed_setpoint"], load_torque=u["load_torque"])
