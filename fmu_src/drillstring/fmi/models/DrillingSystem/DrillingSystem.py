"""DrillingSystem.fmu: the top drive and the finite-element drill string in one core stepper (the monolithic
truth: no co-simulation error), for tools that cannot open an SSP.

Inputs speed_setpoint [rad/s] and wob [N]; parameters: every DrillString parameter (the string as section slots,
sensors, damping, friction, mesh, the well) and every TopDrive parameter; outputs: DrillString's (bit_speed, bit_torque,
surface_torque, ..., the virtual sensors), the top drive's quill_speed, motor_torque and setpoint_error.
"""

from pythonfmu import DefaultExperiment

# see DrillString.py for why the shared base is imported as Fmi2Slave
from fmi_plumbing import CoreSlave as Fmi2Slave
from fmi_plumbing import (check_sensors, declare_gains, declare_inputs, declare_parameters, declare_string_outputs,
                          declare_topdrive_outputs, fe_string, sensor_depths, survey_error, topdrive_params)


class DrillingSystem(Fmi2Slave):

    description = ("Drilling system: the top drive (PI speed controller, quill inertia) driving the finite-element "
                   "drill string with bit-rock friction, in one stepper (no co-simulation error)")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=110.0, step_size=0.01)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from drillstring.model.damping import DEFAULT_XI, PAPER_OMEGA_I, PAPER_OMEGA_J, rayleigh_coefficients
        from drillstring.model.topdrive import TopDriveParams

        alpha, beta = rayleigh_coefficients(DEFAULT_XI, PAPER_OMEGA_I, PAPER_OMEGA_J)
        d = TopDriveParams()
        kp, ki = d.stiff_gains()
        declare_inputs(self, "DrillingSystem")
        declare_string_outputs(self)
        declare_topdrive_outputs(self, "quill_speed", "quill (top) angular speed of the top drive")
        declare_parameters(self, "DrillingSystem", starts={"rayleigh_alpha": alpha, "rayleigh_beta": beta, "kp": kp,
                                                           "ki": ki, "torque_feedback": 0.0,
                                                           "pipe_impedance": d.pipe_impedance})
        declare_gains(self, "DrillingSystem")

    def make_stepper(self, p):
        from drillstring.integrate.stepper import Stepper
        from drillstring.model.parameters import solver_modal

        system, friction, contact = fe_string("DrillingSystem", p)
        solver_modal(int(p["solver_form"]), system.n_nodes, top_driven=True)   # refuses modal, as fe_string.h
        stepper = Stepper(system, friction, h=p["h"], topdrive=topdrive_params("DrillingSystem", p), contact=contact)
        check_sensors(stepper, sensor_depths(p))
        return stepper

    def string_error(self, name, value):
        return survey_error(value) if name == "well.survey" else None

    def advance(self, stepper, n, u):
        stepper.advance(n, speed_setpoint=u["speed_setpoint"], wob=u["wob"])
