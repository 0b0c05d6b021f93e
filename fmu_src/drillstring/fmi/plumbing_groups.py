"""Parameter and output groups the slaves share (DrillString and DrillStringLumped: the string; TopDrive: the top
drive; DrillingSystem: both): FMU variable names -> core objects, no physics here."""

from __future__ import annotations

from plumbing_vars import RealVar
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Variability


def declare_inputs(slave, model):
    """The model's inputs, from the parameter schema (unit, range, description)."""
    from drillstring.model.parameters import fmu_inputs

    for p in fmu_inputs(model):
        slave.input(p.fmu, p.default, p.description, unit=p.unit or None, min=p.fmu_range[0], max=p.fmu_range[1])


def declare_parameters(slave, model, starts=None):
    """The model's parameters, in the schema's order, with the schema's unit, range and description.
    ``starts``: start values of the parameters the FMU derives (schema default None, e.g. Rayleigh alpha
    from xi) or whose default depends on the build."""
    from drillstring.model.parameters import fmu_description, fmu_kind, fmu_parameters, fmu_start

    starts = starts or {}
    for p in fmu_parameters(model):
        kind = fmu_kind(p)
        start = starts.get(p.fmu, fmu_start(p))
        if start is None:
            raise RuntimeError(f"{model}.{p.fmu}: the schema derives its default; pass its start value")
        lo, hi = p.fmu_range if p.fmu_range else (None, None)
        slave.parameter(p.fmu, kind(start), fmu_description(p), unit=(p.unit or None) if kind is float else None,
                        min=lo, max=hi, kind=kind)


def string_geometry(model, p, elements=None):
    """StringGeometry from the parameter dict (schema mapping): DrillString's section slots (checked by the
    core), or DrillStringLumped's pipe and collars with the given element counts."""
    from drillstring.model.geometry import Section, StringGeometry, slot_string
    from drillstring.model.parameters import MAX_NODES, core_values, slot_values

    if model != "DrillStringLumped":   # DrillString's section slots (also DrillingSystem's)
        return slot_string(slot_values(p), MAX_NODES)
    return StringGeometry(tuple(Section(prefix, elements=n, **core_values(model, prefix, p))
                                for prefix, n in zip(("pipe", "collar"), elements)))


def sensor_depths(p):
    """The virtual sensors' depths from the parameter dict, sensor 1 first."""
    from drillstring.model.parameters import SENSORS, sensor_name

    return [p[sensor_name(k, "depth")] for k in range(1, SENSORS + 1)]


def check_sensors(stepper, depths):
    """Refuse a sensor depth off the string, naming sensor[k].depth (the core checks, ds_sensor)."""
    from drillstring.errors import ParameterError
    from drillstring.model.parameters import sensor_name

    for k, d in enumerate(depths, 1):
        try:
            stepper.sensor(d)
        except ParameterError as e:
            raise ParameterError(sensor_name(k, "depth"), d, e.reason) from None


def fe_string(model, p):
    """(ChainSystem, BitRockFriction, WellContact) of DrillString's parameters (also DrillingSystem's): the string of
    the section slots, its Rayleigh damping (from xi or as given) and mass matrix with the point inertias of the
    slots point_inertia[k].*, the bit friction, the wall contact of its well."""
    from drillstring.model.damping import Rayleigh
    from drillstring.model.fe import fe_system

    if p["damping_from_ratio"]:
        damping = Rayleigh.from_ratio(p["xi"], p["omega_i"], p["omega_j"])
    else:
        damping = Rayleigh(p["rayleigh_alpha"], p["rayleigh_beta"])
    geometry = string_geometry(model, p)
    system = fe_system(geometry, damping, mass="lumped" if p["lumped_mass"] else "consistent")
    points = point_inertias(p, geometry.length)
    if points:
        system = system.with_point_inertias(points, geometry.length)
    return system, bit_friction(model, p), string_well(model, p).contact(geometry)


def point_inertias(p, length):
    """The PointInertia of the used point-inertia slots (inertia not 0), slot 1 first, each checked on the string of
    ``length`` m (the core's checks), a refusal naming the slot (point_inertia[k].depth)."""
    from drillstring.model.geometry import PointInertia
    from drillstring.model.parameters import POINT_INERTIAS, point_inertia_name

    out = []
    for k in range(1, POINT_INERTIAS + 1):
        inertia = p[point_inertia_name(k, "inertia")]
        if inertia != 0.0:
            point = PointInertia(p[point_inertia_name(k, "depth")], inertia)
            point.validate(length, point_inertia_name(k, ""))
            out.append(point)
    return out


def topdrive_params(model, p):
    """TopDriveParams of TopDrive's parameters (also DrillingSystem's): kp, ki and torque_feedback unused when
    gains_from_mode."""
    from drillstring.model.topdrive import TopDriveParams

    return TopDriveParams.from_fmu(model, p)


def declare_topdrive_outputs(slave, speed, speed_text):
    """The top drive's outputs: its quill speed under the name ``speed``, motor torque and set-point error."""
    slave.output(speed, "rotary_speed", speed_text, unit="rad/s")
    slave.output("motor_torque", "motor_torque", "drive torque at the quill (after the lag)", unit="N.m")
    slave.output("setpoint_error", "setpoint_error",
                 "the controller's error e = set-point - measured speed - Z BP(s) tau_meas at the end of the "
                 "last step (set-point minus quill speed with the filters off)",
                 unit="rad/s")


def declare_gains(slave, model):
    """The calculated parameters kp_used and ki_used: the gains in use (0 while the parameters are refused)."""
    from drillstring.model.parameters import CALCULATED

    def getter(key):
        def get():
            try:
                return topdrive_params(model, slave.p).gains()[key]
            except Exception:
                return 0.0
        return get

    for name, (unit, text, _) in CALCULATED.items():
        var = RealVar(name, causality=Fmi2Causality.calculatedParameter, variability=Fmi2Variability.fixed,
                      initial=Fmi2Initial.calculated, description=text, unit=unit)
        slave._register(var, float, getter(name.split("_")[0]), None)


def bit_friction(model, p):
    """BitRockFriction from the parameter dict (schema mapping; an unknown friction_speed code is handed
    on as is, for the core to refuse naming friction_speed and the value)."""
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.parameters import core_values

    return BitRockFriction(**core_values(model, "friction", p))


def declare_string_outputs(slave, n_nodes=None):
    """The outputs DrillString and DrillStringLumped share (same names, same meaning), then node_speed[1..n_nodes]
    (DrillStringLumped) or, with n_nodes None, the virtual sensors (DrillString: no output depends on the mesh)."""
    slave.output("bit_speed", "bit_speed", "angular speed of the bit", unit="rad/s")
    slave.output("bit_torque", "bit_torque",
                 "torque on bit (> 0 resists forward rotation), average over the last internal step", unit="N.m")
    slave.output("surface_torque", "surface_torque",
                 "torque the string applies to the top drive (> 0 in normal drilling), average over the "
                 "last internal step; connect to TopDrive.load_torque", unit="N.m")
    slave.output("twist", "twist", "twist of the string: top angle minus bit angle", unit="rad")
    slave.output("bit_mode", "bit_mode", "bit mode: -1 backward slip, 0 stuck, 1 forward slip", kind=int,
                 min=-1, max=1)
    slave.output("energy_dissipated", "dissipated",
                 "energy dissipated since the start by viscous damping and bit-rock friction", unit="J")
    if n_nodes is None:
        declare_well_outputs(slave)
        declare_sensor_outputs(slave)
        return
    for i in range(n_nodes):
        k = i + 1
        where = (f"node {k} of {n_nodes}, counted from the top (node 1: the top, rotary table or quill; "
                 f"node {n_nodes}: the bit)")
        slave.output(f"node_speed[{k}]", ("node", i), f"angular speed at the {where}", unit="rad/s")



def declare_sensor_outputs(slave):
    """DrillString's virtual sensors: speed and torque at the measured depth sensor[k].depth (outputs that do not
    depend on the mesh; the core's ds_sensor)."""
    from drillstring.model.parameters import SENSORS, sensor_name

    for field, i, unit, text in (("speed", 0, "rad/s", "angular speed at the depth of sensor {k}: linear between "
                                  "the nodes of the element it lies in"),
                                 ("torque", 1, "N.m", "torque at the depth of sensor {k}: the elastic torque of the "
                                  "element it lies in (> 0 when the top leads)")):
        for k in range(1, SENSORS + 1):
            slave.output(sensor_name(k, field), lambda st, d=sensor_name(k, "depth"), i=i: st.sensor(slave.p[d])[i],
                         text.format(k=k), unit=unit)


def declare_well_outputs(slave):
    """DrillString's outputs of the well (the core's soft-string forces and wall contact)."""
    slave.output("hook_load", "hook_load", "static hook load: the axial tension at the top (buoyed weight along the "
                 "path minus the weight on bit; rotating string, no axial friction) at the last step's wob", unit="N")
    slave.output("contact_torque", "contact_torque", "total torque of the borehole wall's contact friction on the "
                 "string (> 0 resists forward rotation), average over the last internal step; in steady rotation "
                 "surface_torque = bit_torque + contact_torque", unit="N.m")
    slave.output("stuck_contact_nodes", "stuck_contact_nodes", "number of contact nodes stuck to the wall (speed "
                 "exactly 0) after the last internal step", kind=int, min=0)


def string_well(model, p):
    """The Well of DrillString's parameters (also DrillingSystem's): the hole (well.*), the path the survey text well.survey (ParameterError
    naming survey ... for bad text) or, when it is empty, the profile (well.kickoff_depth ...)."""
    from drillstring.model.parameters import core_values
    from drillstring.model.well import Hole, Profile, Survey, Well

    values = core_values(model, "well", p)
    text = values.pop("survey")
    hole = Hole(**{k: values.pop(k) for k in ("mud_density", "shoe_depth", "mu_static_cased", "mu_kinetic_cased",
                                              "mu_static_open", "mu_kinetic_open")})
    return Well(Survey.from_text(text) if text.strip() else Profile(**values), hole)


def survey_error(text):
    """Why a survey text is refused (None: empty, or at most SURVEY_STATIONS stations the core reads), naming the
    line or the station as the native FMUs do."""
    from drillstring.errors import ParameterError
    from drillstring.model.parameters import SURVEY_STATIONS
    from drillstring.model.well import Survey

    try:
        n = len(Survey.from_text(text).md) if text.strip() else 0
    except ParameterError as e:
        return survey_text_error(e)
    if n > SURVEY_STATIONS:
        return f"well.survey: stations = {n}: more than {SURVEY_STATIONS} stations (the FMU's limit)"
    return None


def survey_text_error(e):
    """A core refusal of survey stations as DrillString names it: well.survey: station 3 md = 900.0: ..."""
    import re

    m = re.match(r"survey\.(\w+)\[(\d+)\]$", e.field)
    where = f"station {int(m.group(2)) + 1} {m.group(1)}" if m else "stations" if e.field == "survey" else e.field
    value = repr(float(e.value)) if isinstance(e.value, float) else str(e.value)   # as plumbing_vars.num writes it
    return f"well.survey: {where} = {value}: {e.reason}"
