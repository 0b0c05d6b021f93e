"""DrillString.fmu: the paper's finite-element drill string (thin wrapper over ``drillstring``).

Inputs rotary_speed [rad/s] and wob [N]; parameters: the string as section slots section[k].* (k = 1 .. 8; a
slot of length 0 is unused) with their element counts, and the virtual sensors' depths sensor[k].depth; outputs
at the bit, at the surface and sensor[k].speed / sensor[k].torque (they do not depend on the mesh).  Changing
the string or the mesh needs no rebuild.
"""

from pythonfmu import DefaultExperiment

# pythonfmu's binary finds the slave class by the pattern "class X(Fmi2Slave):"; our shared base
# CoreSlave is therefore imported under that name.  build_fmu.py renames the module per build.
from fmi_plumbing import CoreSlave as Fmi2Slave
from fmi_plumbing import (bit_friction, check_sensors, declare_inputs, declare_parameters, declare_string_outputs,
                          sensor_depths, string_geometry)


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
        from drillstring.model.damping import Rayleigh
        from drillstring.model.fe import fe_system
        from drillstring.integrate.stepper import Stepper
        from drillstring.model.parameters import solver_modal

        geometry = string_geometry("DrillString", p)
        if p["damping_from_ratio"]:
            damping = Rayleigh.from_ratio(p["xi"], p["omega_i"], p["omega_j"])
        else:
            damping = Rayleigh(p["rayleigh_alpha"], p["rayleigh_beta"])
        system = fe_system(geometry, damping, mass="lumped" if p["lumped_mass"] else "consistent")
        modal = solver_modal(int(p["solver_form"]), system.n_nodes)   # as the native FMU (model.c, string_modal)
        stepper = Stepper(system, bit_friction("DrillString", p), h=p["h"], modal=modal)
        check_sensors(stepper, sensor_depths(p))
        return stepper

    def advance(self, stepper, n, u):
        stepper.advance(n, u["rotary_speed"], u["wob"])
