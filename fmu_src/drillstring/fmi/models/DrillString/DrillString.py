"""DrillString.fmu: the paper's finite-element drill string (thin wrapper over ``drillstring``).

Inputs rotary_speed [rad/s] and wob [N]; parameters: the string as section slots section[k].* (k = 1 .. 8; a
slot of length 0 is unused) with their element counts, up to 4 point inertias point_inertia[k].depth / .inertia
(inertia 0: unused), and the virtual sensors' depths sensor[k].depth; outputs
at the bit, at the surface and sensor[k].speed / sensor[k].torque (they do not depend on the mesh).  The well:
the hole and the profile well.*, or the survey text well.survey; outputs hook_load, contact_torque,
stuck_contact_nodes.  Changing the string, the mesh or the well needs no rebuild.
"""

from pythonfmu import DefaultExperiment

# pythonfmu's binary finds the slave class by the pattern "class X(Fmi2Slave):"; our shared base
# CoreSlave is therefore imported under that name.  build_fmu.py renames the module per build.
from fmi_plumbing import CoreSlave as Fmi2Slave
from fmi_plumbing import (check_sensors, declare_inputs, declare_parameters, declare_string_outputs, fe_string,
                          sensor_depths, survey_error)


class DrillString(Fmi2Slave):

    description = ("Torsional stick-slip of a drill string: finite-element model (2-node torsion elements, "
                   "Rayleigh damping, velocity-weakening bit-rock friction with an exact stick phase)")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=110.0, step_size=0.01)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from drillstring.model.damping import DEFAULT_XI, PAPER_OMEGA_I, PAPER_OMEGA_J, rayleigh_coefficients

        alpha, beta = rayleigh_coefficients(DEFAULT_XI, PAPER_OMEGA_I, PAPER_OMEGA_J)

        declare_inputs(self, "DrillString")
        declare_string_outputs(self)
        declare_parameters(self, "DrillString", starts={"rayleigh_alpha": alpha, "rayleigh_beta": beta})

    def make_stepper(self, p):
        import numpy as np
        from drillstring.integrate.stepper import Stepper
        from drillstring.model.parameters import solver_modal

        system, friction, contact = fe_string("DrillString", p)
        deviated = bool(np.any(contact.inclination))   # as the native FMU decides (fe_string.h, string_modal)
        modal = solver_modal(int(p["solver_form"]), system.n_nodes, deviated=deviated)
        stepper = Stepper(system, friction, h=p["h"], modal=modal, contact=contact)
        check_sensors(stepper, sensor_depths(p))
        return stepper

    def string_error(self, name, value):
        return survey_error(value) if name == "well.survey" else None

    def advance(self, stepper, n, u):
        stepper.advance(n, u["rotary_speed"], u["wob"])
