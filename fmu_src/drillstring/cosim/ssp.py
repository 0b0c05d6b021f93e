"""The drilling system as one SSP file (System Structure and Parameterization 1.0).

``build/DrillingSystem.ssp`` holds

* ``SystemStructure.ssd``: system ``DrillingSystem`` with the components ``TopDrive`` and ``DrillString``
  (FMI 2.0 co-simulation FMUs under ``resources/``), the connections
  ``TopDrive.rotary_speed -> DrillString.rotary_speed`` and ``DrillString.surface_torque -> TopDrive.load_torque``,
  the system inputs ``speed_setpoint`` [rad/s] and ``wob`` [N], the system outputs ``bit_speed``,
  ``bit_torque``, ``surface_torque``, ``quill_speed`` (TopDrive.rotary_speed) and ``motor_torque``, all with
  units; a default experiment (0 .. 110 s) and the fixed communication step 1 ms (OMSimulator's
  ``FixedStepMaster`` and libcosim's ``osp:FixedStepAlgorithm`` annotations), and OMSimulator's own
  ``oms:SimulationInformation`` in the default experiment with its signal filter
  (``resources/signalFilter.xml``), without which OMSimulator warns "Wrong/deprecated content";
* parameter sets ``resources/<name>.ssv`` (:data:`PARAMETER_SETS`): ``fig6_stiff`` (bound by default),
  ``fig6_soft``, ``field_test`` and ``deviated_j60`` (a multi-section string in a deviated well).  Names are
  hierarchical from the system (``TopDrive.inertia``;
  ``speed_setpoint`` and ``wob`` are the start values of the system inputs).

Only SSP 1.0 elements are used, FMU paths are relative to the archive, and every file validates against
the SSP 1.0 XSDs (those fmpy ships).  Three masters run this file: OMSimulator, fmpy's
``fmpy.ssp.simulation.simulate_ssp`` (:func:`simulate_fmpy` passes it the file's step, stop time, parameter
set and inputs) and ours (:func:`run_ssp`, the ``Master`` of :mod:`drillstring.cosim.master`).  libcosim and
Ecos refuse a connection to a system connector and read only sets bound to components: the ``osp`` form
(:func:`osp_path`, ``DrillingSystem_osp.ssp``) has neither system connectors nor their connections, and the
default set bound to each component with names relative to it (:mod:`drillstring.cosim.ssp_hosts` runs
both forms in OMSimulator, libcosim and Ecos).

fmpy 0.3.32's SSP master, read from its source (fmpy/ssp/simulation.py), and what the file does about it:

* FMI 1.0/2.0 only; it does not read the SSD's parameter bindings (pass ``parameter_set=read_ssv(...)``),
  nor the step or stop time (default step stop_time/100: pass ``step_size``);
* it sets a Boolean parameter from an .ssv with ``value != 0.0`` on the string, i.e. always true: the
  sets therefore never write a Boolean that is false (a false that equals the FMU's default is left out,
  any other false is refused when the file is written);
* Jacobi exchange: every FMU steps with the values of the previous step; a system input reaches the FMU
  one step late (the FMU sees ``u(t_{n-1})`` over [t_n, t_n+1], 0 over the first step), while our master
  gives ``u(t_{n+1})``; it records the outputs after the step under the label of the step's start time
  and advances time as ``time += step``.
"""

from __future__ import annotations

import shutil
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np

from ..errors import ParameterError

SSP_NAME = "DrillingSystem"
SSD = "SystemStructure.ssd"
COMPONENTS = ("TopDrive", "DrillString")  # also the Gauss-Seidel order of our master
STOP_TIME = 110.0
# communication step: the convergence table (README, docs/ssp.md) gives at 1 ms a bit-speed RMS error of
# 5.7e-4 rad/s (Jacobi) and 5.7e-3 rad/s (Gauss-Seidel) against the monolithic truth
STEP = 1e-3
DEFAULT_SET = "fig6_stiff"
# bit-speed RMS error against the monolithic truth of the convergence table's 1 ms rows at the sets'
# internal step 0.5 ms (docs/ssp.md: Jacobi 3.07e-3, Gauss-Seidel 3.19e-3 rad/s), rounded up
CONVERGENCE_BIT_SPEED_RMS = 3.3e-3
# fmpy (simulate_fmpy, align=True) against our master, same file and step, 20 s of fig6_stiff with the
# set-point ramp: max bit-speed difference measured 2.9e-6 rad/s (fmpy gives the inputs 0 over the first step)
ALIGNED_BIT_SPEED_MAX = 1e-5
CONNECTIONS = (("TopDrive", "rotary_speed", "DrillString", "rotary_speed"),
               ("DrillString", "surface_torque", "TopDrive", "load_torque"))
SYSTEM_INPUTS = (("speed_setpoint", "TopDrive", "speed_setpoint"), ("wob", "DrillString", "wob"))
SYSTEM_OUTPUTS = (("bit_speed", "DrillString", "bit_speed"), ("bit_torque", "DrillString", "bit_torque"),
                  ("surface_torque", "DrillString", "surface_torque"), ("quill_speed", "TopDrive", "rotary_speed"),
                  ("motor_torque", "TopDrive", "motor_torque"))

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations"}
for _p, _u in NS.items():
    ET.register_namespace(_p, _u)
SCHEMAS = {"ssd": "SystemStructureDescription.xsd", "ssv": "SystemStructureParameterValues.xsd"}
INPUT_TIMINGS = ("end", "fmpy")
SIGNAL_FILTER = "resources/signalFilter.xml"
# the two forms of the file (docs/ssp.md): "system" (DrillingSystem.ssp: system connectors, for OMSimulator,
# fmpy and our master) and "osp" (DrillingSystem_osp.ssp: connections between the components only, parameter
# set bound to each component, for libcosim and Ecos, which refuse a connection to a system connector)
FORMS = ("system", "osp")
OSP_SUFFIX = "_osp"


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


# ------------------------------------------------------------------------------------ parameter sets
def _set_values(values: dict, fmu_vars: dict) -> dict:
    """The values a parameter set stores: each named variable must exist; a Boolean equal to the FMU's
    default is left out, and a false Boolean is refused (fmpy's SSP master sets every .ssv Boolean to true)."""
    out = {}
    for pname, value in values.items():
        if "." not in pname:            # a system input's start value
            out[pname] = value
            continue
        comp, var = pname.split(".", 1)
        v = fmu_vars.get(comp, {}).get(var)
        if v is None:
            raise ParameterError(pname, value, "no such variable in the FMU")
        if v.type == "String" and value == (v.start or ""):   # the survey text of a profile well: the default
            continue
        if v.type == "Boolean":
            default = str(v.start).lower() in ("true", "1")
            if bool(value) == default:
                continue
            if not value:
                raise ParameterError(pname, value, "a parameter set cannot carry a false Boolean "
                                     "(fmpy's SSP master sets it true); change the FMU default instead")
        out[pname] = value
    return out


def _component_values(values: dict, comp: str) -> dict:
    """One component's share of a parameter set, named relative to it (the ``osp`` form): its
    ``comp.variable`` entries and the start values of the system inputs that feed it."""
    out = {k.split(".", 1)[1]: v for k, v in values.items() if k.startswith(f"{comp}.")}
    out.update({v: values[name] for name, c, v in SYSTEM_INPUTS if c == comp and name in values})
    return out


def _ssv(name: str, description: str, values: dict, types: dict) -> bytes:
    root = ET.Element(_q("ssv", "ParameterSet"), {"version": "1.0", "name": name, "description": description})
    params = ET.SubElement(root, _q("ssv", "Parameters"))
    for pname, value in values.items():
        p = ET.SubElement(params, _q("ssv", "Parameter"), {"name": pname})
        t = types[pname]
        if t == "Real":
            text = repr(float(value))
        elif t == "Integer":
            text = str(int(value))
        elif t == "Boolean":
            text = "true" if value else "false"
        else:  # pragma: no cover
            raise ParameterError(pname, t, "unsupported type in a parameter set")
        ET.SubElement(p, _q("ssv", t), {"value": text})
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def _ssvs(sets: dict, vars_: dict, form: str) -> dict:
    """{path in the archive: .ssv bytes}: one file per set (``system``: names from the system), or one per
    set and component (``osp``: names relative to the component)."""
    def system_type(pname):
        comp, var = pname.split(".", 1) if "." in pname else next((c, v) for n, c, v in SYSTEM_INPUTS if n == pname)
        return vars_[comp][var].type

    out = {}
    for name, (description, given) in sets.items():
        values = _set_values(given, vars_)
        if form == "system":
            out[f"resources/{name}.ssv"] = _ssv(name, description, values, {k: system_type(k) for k in values})
            continue
        for comp in COMPONENTS:
            cv = _component_values(values, comp)
            out[_osp_ssv(name, comp)] = _ssv(name, description, cv, {k: vars_[comp][k].type for k in cv})
    return out


def _osp_ssv(set_name: str, comp: str) -> str:
    return f"resources/{set_name}/{comp}.ssv"


# ------------------------------------------------------------------------------------ writing
def _model(path):
    from fmpy import read_model_description

    md = read_model_description(str(path))
    if md.fmiVersion != "2.0" or md.coSimulation is None:
        raise ParameterError("fmu", str(path), "the SSP needs FMI 2.0 co-simulation FMUs (fmpy runs no FMI 3.0)")
    return md


def _connector(parent, name: str, kind: str, var, units: dict):
    c = ET.SubElement(parent, _q("ssd", "Connector"), {"name": name, "kind": kind})
    attrs = {}
    if var.type == "Real" and var.unit:
        attrs["unit"] = var.unit
        units.setdefault(var.unit, None)
    ET.SubElement(c, _q("ssc", var.type), attrs)
    return c


def osp_path(path) -> Path:
    """The ``osp`` form's file beside the ``system`` form's: DrillingSystem_osp.ssp."""
    path = Path(path)
    return path.with_name(f"{path.stem}{OSP_SUFFIX}{path.suffix}")


def write_ssp(path, fmus: dict, sets: dict, default_set: str, step: float = STEP,
              stop_time: float = STOP_TIME, form: str = "system") -> Path:
    """Write the SSP to ``path`` from ``fmus`` = {"TopDrive": path, "DrillString": path} (copied into the
    archive's resources/) and the parameter sets ``sets`` = {name: (description, {"Component.variable" or
    system input name: value})}; ``default_set`` is the one the SSD binds (the ``osp`` form holds only
    that one, bound to each component).  ``form`` is one of :data:`FORMS`."""
    from ..errors import check_positive

    check_positive("step", step)
    check_positive("stop_time", stop_time)
    if form not in FORMS:
        raise ParameterError("form", form, f"must be one of {FORMS}")
    if default_set not in sets:
        raise ParameterError("default_set", default_set, f"must be one of {tuple(sets)}")
    mds = {}
    for comp in COMPONENTS:
        if comp not in fmus or not Path(fmus[comp]).is_file():
            raise ParameterError(f"fmus[{comp}]", fmus.get(comp), "no such FMU file")
        mds[comp] = _model(fmus[comp])
    vars_ = {c: {v.name: v for v in md.modelVariables} for c, md in mds.items()}
    # the osp form binds one set to each component: several bindings of an element all apply in SSP
    # (OMSimulator merges them), while libcosim and Ecos take them as alternatives
    order = [default_set] + ([n for n in sets if n != default_set] if form == "system" else [])
    ssvs = _ssvs({n: sets[n] for n in order}, vars_, form)
    ssd = _ssd(fmus, mds, vars_, order, step, stop_time, form)

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr(SSD, ssd)
        for comp in COMPONENTS:
            z.write(fmus[comp], f"resources/{comp}.fmu", compress_type=zipfile.ZIP_STORED)
        for name, data in ssvs.items():
            z.writestr(name, data)
        z.writestr(SIGNAL_FILTER, _signal_filter(mds, form))
    tmp.replace(path)
    validate(path)
    return path


_KINDS = {"local": "unknown"}  # what OMSimulator calls a local variable


def _signal_filter(mds: dict, form: str) -> bytes:
    """OMSimulator's signal filter (resources/signalFilter.xml, named by its SimulationInformation
    annotation): what it records, i.e. what it records by default: the system connectors and every
    variable of the components but their parameters, named model.system[.component].variable, with the
    kinds OMSimulator's own export gives them."""
    root = ET.Element(_q("oms", "SignalFilter"), {"version": "1.0"})
    base = f"{SSP_NAME}.{SSP_NAME}"
    rows = []
    if form == "system":
        rows += [(name, mds[c], v, "input") for name, c, v in SYSTEM_INPUTS]
        rows += [(name, mds[c], v, "output") for name, c, v in SYSTEM_OUTPUTS]
    for comp in COMPONENTS:
        rows += [(f"{comp}.{v.name}", mds[comp], v.name, _KINDS.get(v.causality, v.causality))
                 for v in mds[comp].modelVariables if v.causality != "parameter"]
    for name, md, var, kind in rows:
        t = next(v.type for v in md.modelVariables if v.name == var)
        ET.SubElement(root, _q("oms", "Variable"), {"name": f"{base}.{name}", "type": t, "kind": kind})
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def _annotation(parent, kind: str):
    """ssd:Annotations/ssc:Annotation of a vendor: OMSimulator reads only the first ssc:Annotation of an
    ssd:Annotations, so the org.openmodelica one always comes first."""
    anns = parent.find(_q("ssd", "Annotations"))
    if anns is None:
        anns = ET.SubElement(parent, _q("ssd", "Annotations"))
    return ET.SubElement(anns, _q("ssc", "Annotation"), {"type": kind})


def _experiment(root, step: float, stop_time: float) -> None:
    """ssd:DefaultExperiment with what OMSimulator writes itself (oms:SimulationInformation: result file,
    logging interval, buffer size, signal filter; without it OMSimulator warns "Wrong/deprecated content")
    and libcosim's fixed step (osp:FixedStepAlgorithm)."""
    de = ET.SubElement(root, _q("ssd", "DefaultExperiment"), {"startTime": "0.0", "stopTime": repr(float(stop_time))})
    oms = ET.SubElement(_annotation(de, "org.openmodelica"), _q("oms", "Annotations"))
    ET.SubElement(oms, _q("oms", "SimulationInformation"),
                  {"resultFile": f"{SSP_NAME}_res.mat", "loggingInterval": "0.0", "bufferSize": "10",
                   "signalFilter": SIGNAL_FILTER})
    osp = ET.SubElement(_annotation(de, "com.opensimulationplatform"), _q("osp", "Algorithm"))
    ET.SubElement(osp, _q("osp", "FixedStepAlgorithm"), {"baseStepSize": repr(float(step))})


def _component_connectors(comp: str, form: str) -> tuple:
    """(inputs, outputs) a component declares: the ends of the connections, and in the ``system`` form
    also the variables the system connectors feed or read."""
    ins = [dv for _, _, d, dv in CONNECTIONS if d == comp]
    outs = list(dict.fromkeys(sv for s, sv, _, _ in CONNECTIONS if s == comp))
    if form == "system":
        ins = [v for _, c, v in SYSTEM_INPUTS if c == comp] + ins
        outs += [v for _, c, v in SYSTEM_OUTPUTS if c == comp and v not in outs]
    return ins, outs


def _ssd(fmus: dict, mds: dict, vars_: dict, sets: list, step: float, stop_time: float, form: str) -> bytes:
    """SystemStructure.ssd: connectors with the FMUs' units, the two components, the connections, the
    parameter binding (``sets[0]``, the default), the fixed step (OMSimulator and libcosim annotations) and
    the default experiment.  ``system`` form: system connectors, their connections, the binding at the
    system; ``osp`` form: connections between the components only, the binding on each component."""

    def var(comp, name, causality):
        v = vars_[comp].get(name)
        if v is None or v.causality != causality:
            raise ParameterError(f"{comp}.{name}", getattr(v, "causality", None),
                                 f"the FMU {Path(fmus[comp]).name} needs a variable {name} of causality {causality}")
        return v

    units: dict = {}
    root = ET.Element(_q("ssd", "SystemStructureDescription"),
                      {"version": "1.0", "name": SSP_NAME, "generationTool": "drillstring.cosim.ssp",
                       "description": "Top drive + drill string (torsional stick-slip), FMI 2.0 co-simulation"})
    system = ET.SubElement(root, _q("ssd", "System"), {"name": SSP_NAME})
    if form == "system":
        cons = ET.SubElement(system, _q("ssd", "Connectors"))
        for name, comp, v in SYSTEM_INPUTS:
            _connector(cons, name, "input", var(comp, v, "input"), units)
        for name, comp, v in SYSTEM_OUTPUTS:
            _connector(cons, name, "output", var(comp, v, "output"), units)
        ET.SubElement(ET.SubElement(system, _q("ssd", "ParameterBindings")), _q("ssd", "ParameterBinding"),
                      {"type": "application/x-ssp-parameter-set", "source": f"resources/{sets[0]}.ssv"})
    elements = ET.SubElement(system, _q("ssd", "Elements"))
    for comp in COMPONENTS:
        e = ET.SubElement(elements, _q("ssd", "Component"), {"name": comp, "type": "application/x-fmu-sharedlibrary",
                                                            "source": f"resources/{comp}.fmu"})
        ccons = ET.SubElement(e, _q("ssd", "Connectors"))
        ins, outs = _component_connectors(comp, form)
        for v in ins:
            _connector(ccons, v, "input", var(comp, v, "input"), units)
        for v in outs:
            _connector(ccons, v, "output", var(comp, v, "output"), units)
        if form == "osp":
            ET.SubElement(ET.SubElement(e, _q("ssd", "ParameterBindings")), _q("ssd", "ParameterBinding"),
                          {"type": "application/x-ssp-parameter-set", "source": _osp_ssv(sets[0], comp)})
    conn = ET.SubElement(system, _q("ssd", "Connections"))
    if form == "system":
        for name, comp, v in SYSTEM_INPUTS:
            ET.SubElement(conn, _q("ssd", "Connection"), {"startConnector": name, "endElement": comp, "endConnector": v})
    for s, sv, d, dv in CONNECTIONS:
        ET.SubElement(conn, _q("ssd", "Connection"), {"startElement": s, "startConnector": sv, "endElement": d,
                                                      "endConnector": dv})
    if form == "system":
        for name, comp, v in SYSTEM_OUTPUTS:
            ET.SubElement(conn, _q("ssd", "Connection"), {"startElement": comp, "startConnector": v,
                                                          "endConnector": name})
    oms = ET.SubElement(_annotation(system, "org.openmodelica"), _q("oms", "Annotations"))
    si = ET.SubElement(oms, _q("oms", "SimulationInformation"))
    ET.SubElement(si, _q("oms", "FixedStepMaster"), {"description": "oms-ma", "stepSize": repr(float(step))})
    _units(root, mds, units)
    _experiment(root, step, stop_time)
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def _units(root, mds: dict, units: dict) -> None:
    """ssd:Units: the units of the connectors, as the FMUs define them."""
    uds = {}
    for md in mds.values():
        for u in md.unitDefinitions:
            uds.setdefault(u.name, u)
    ue = ET.SubElement(root, _q("ssd", "Units"))
    for uname in units:
        u = uds.get(uname)
        if u is None:
            raise ParameterError("unit", uname, "not defined in the FMUs' UnitDefinitions")
        ET.SubElement(ET.SubElement(ue, _q("ssc", "Unit"), {"name": uname}), _q("ssc", "BaseUnit"),
                      {k: str(getattr(u.baseUnit, k)) for k in ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
                       if getattr(u.baseUnit, k)} | ({"factor": repr(u.baseUnit.factor)}
                                                    if u.baseUnit.factor != 1.0 else {}))


def validate(path) -> None:
    """Validate the SSD and every .ssv in the archive against fmpy's shipped SSP 1.0 XSDs."""
    import fmpy
    from lxml import etree

    schema_dir = Path(fmpy.__file__).parent / "ssp" / "schema"
    with zipfile.ZipFile(path) as z:
        for name in z.namelist():
            kind = "ssd" if name == SSD else "ssv" if name.endswith(".ssv") else None
            if kind is None:
                continue
            schema = etree.XMLSchema(file=str(schema_dir / SCHEMAS[kind]))
            doc = etree.fromstring(z.read(name))
            if not schema.validate(doc):
                raise ParameterError(name, str(path), "; ".join(f"line {e.line}: {e.message}"
                                                                for e in schema.error_log))


@dataclass
class SspSystem:
    """What our master reads from an SSP."""

    path: str
    name: str
    components: dict                  # {name: source inside the archive}, in SSD order
    connections: list                 # [(src element or None, src connector, dst element or None, dst connector)]
    inputs: dict                      # system input -> unit
    outputs: dict                     # system output -> unit
    binding: str | None               # the SSD's parameter set (source inside the archive)
    parameter_sets: list              # every .ssv in the archive (names without resources/ and .ssv)
    step: float | None
    start_time: float = 0.0
    stop_time: float | None = None
    units: dict = field(default_factory=dict)

    def parameters(self, parameter_set: str | None = None) -> dict:
        """{name: value} of a parameter set (typed: float, int, bool); default: the SSD's binding."""
        source = self.resolve(parameter_set)
        if source is None:
            return {}
        with zipfile.ZipFile(self.path) as z:
            root = ET.fromstring(z.read(source))
        out = {}
        for p in root.iter(_q("ssv", "Parameter")):
            child = p[0]
            tag = child.tag.split("}")[1]
            v = child.get("value")
            out[p.get("name")] = {"Real": float, "Integer": int, "Boolean": lambda s: s in ("true", "1"),
                                  "String": str}[tag](v)
        return out

    def resolve(self, parameter_set: str | None) -> str | None:
        if parameter_set is None:
            return self.binding
        if parameter_set not in self.parameter_sets:
            raise ParameterError("parameter_set", parameter_set,
                                 f"no such parameter set in {Path(self.path).name}; it has {self.parameter_sets}")
        return f"resources/{parameter_set}.ssv"

    def source_of(self, system_connector: str):
        """(element, connector) the system input feeds, or that feeds the system output."""
        for s, sc, d, dc in self.connections:
            if s is None and sc == system_connector and d is not None:
                return d, dc
            if d is None and dc == system_connector and s is not None:
                return s, sc
        raise ParameterError("connector", system_connector, "not connected in the SSD")


def read_ssp(path) -> SspSystem:
    path = Path(path)
    if not path.is_file():
        raise ParameterError("ssp", str(path), "no such file")
    validate(path)
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        root = ET.fromstring(z.read(SSD))
    system = root.find("ssd:System", NS)

    def connectors(el):
        return {c.get("name"): (c.get("kind"), (c[0].get("unit") if len(c) else None))
                for c in el.findall("ssd:Connectors/ssd:Connector", NS)}

    sc = connectors(system)
    comps = {}
    for c in system.findall("ssd:Elements/ssd:Component", NS):
        src = c.get("source")
        if src not in names:
            raise ParameterError(f"component {c.get('name')}", src, "source is not inside the archive")
        comps[c.get("name")] = src
    if system.findall("ssd:Elements/ssd:System", NS):
        raise ParameterError("ssp", str(path), "sub-systems are not supported by our master")
    cons = [(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
            for c in system.findall("ssd:Connections/ssd:Connection", NS)]
    binds = [b.get("source") for b in system.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS)]
    if len(binds) > 1:
        raise ParameterError("ssp", str(path), "one parameter binding is supported at the system level")
    step = None
    fsm = system.find("ssd:Annotations/ssc:Annotation/oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster",
                      NS)
    if fsm is not None:
        step = float(fsm.get("stepSize"))
    de = root.find("ssd:DefaultExperiment", NS)
    t0 = float(de.get("startTime", 0.0)) if de is not None else 0.0
    t1 = float(de.get("stopTime")) if de is not None and de.get("stopTime") else None
    sets = sorted(n[len("resources/"):-len(".ssv")] for n in names if n.startswith("resources/") and n.endswith(".ssv"))
    return SspSystem(str(path), system.get("name"), comps, cons,
                     {k: u for k, (kind, u) in sc.items() if kind == "input"},
                     {k: u for k, (kind, u) in sc.items() if kind == "output"},
                     binds[0] if binds else None, sets, step, t0, t1)


# ------------------------------------------------------------------------------------ running
def _constant(x):
    from ..model.profiles import constant

    return constant(float(x))


def run_ssp(path, parameter_set: str | None = None, inputs: dict | None = None, t_end: float | None = None,
            step: float | None = None, scheme: str = "jacobi", sample_rate: float | None = None,
            input_timing: str = "end", record=(), progress=None, csv_path=None):
    """Run an SSP with our master (:class:`drillstring.cosim.master.Master`): the archive's components,
    connections, parameter set (default: the SSD's binding), step and stop time.

    inputs        {system input: profile(t)}; a system input without a profile is held at its start
                  value in the parameter set (0 if it has none)
    scheme        'jacobi' (fmpy's exchange, the default) or 'gauss-seidel' (components in SSD order)
    input_timing  'end': the FMU gets u(t_{n+1}) over [t_n, t_n+1] (our master's convention);
                  'fmpy': u(t_{n-1}) and 0 over the first step, as fmpy's simulate_ssp does
    record        extra ('Component', 'variable') columns, named 'Component.variable'

    Returns (data, master): the structured array (``time``, the system outputs, the extra columns) and
    the Master (its ``log``)."""
    from .master import Connection, Master

    ssp = read_ssp(path)
    step = float(step or ssp.step or 0.0)
    if step <= 0:
        raise ParameterError("step", step, "the SSP names no step (OMSimulator FixedStepMaster annotation): give one")
    t_end = float(t_end if t_end is not None else (ssp.stop_time or 0.0))
    if input_timing not in INPUT_TIMINGS:
        raise ParameterError("input_timing", input_timing, f"must be one of {INPUT_TIMINGS}")
    values = ssp.parameters(parameter_set)
    inputs = dict(inputs or {})
    for k in inputs:
        if k not in ssp.inputs:
            raise ParameterError("inputs", k, f"no such system input; the SSP has {list(ssp.inputs)}")
    params = {c: {} for c in ssp.components}
    for name, value in values.items():
        if "." in name:
            comp, var = name.split(".", 1)
            if comp not in params:
                raise ParameterError("parameter", name, f"unknown component '{comp}'")
            params[comp][var] = value
        elif name not in ssp.inputs:
            raise ParameterError("parameter", name, "neither a component variable nor a system input")
    H = step
    t0 = ssp.start_time
    ext = {}
    for name in ssp.inputs:
        prof = inputs.get(name) or _constant(values.get(name, 0.0))
        if input_timing == "fmpy":
            prof = (lambda f: (lambda t: f(t - 2 * H) if t >= t0 + 2 * H - 0.5 * H else 0.0))(prof)
        ext[ssp.source_of(name)] = prof
    conns = [Connection(s, sc, d, dc) for s, sc, d, dc in ssp.connections if s is not None and d is not None]
    rec = [ssp.source_of(o) for o in ssp.outputs] + [tuple(r) for r in record]
    names = {r: o for r, o in zip(rec, ssp.outputs)}
    work = Path(tempfile.mkdtemp(prefix="ssp_"))
    try:
        with zipfile.ZipFile(ssp.path) as z:
            fmus = {}
            for comp, src in ssp.components.items():
                fmus[comp] = str(work / f"{comp}.fmu")
                Path(fmus[comp]).write_bytes(z.read(src))
        m = Master(fmus, conns, params, ext, rec, names, step=H, scheme=scheme, t0=t0)
        data = m.run(t_end, sample_rate or 1.0 / H, csv_path=csv_path, progress=progress)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return data, m


def simulate_fmpy(path, parameter_set: str | None = None, inputs: dict | None = None, stop_time: float | None = None,
                  step: float | None = None, align: bool = True) -> np.ndarray:
    """fmpy's ``simulate_ssp`` on the SSP with the file's step and stop time, the parameter set (default:
    the SSD's binding, which fmpy does not read itself) and the system inputs (default: their start
    values in the parameter set).  fmpy hands a system input to the FMU two steps after it evaluates it;
    ``align`` passes it ``u(t + 2 step)`` so that from the second step on the FMUs see ``u(t_{n+1})`` over
    [t_n, t_n+1] as under our master (over the first step fmpy gives 0).  Returns fmpy's array as it is:
    columns ``time``, the system connectors (``bit_speed``, ...) and ``Component.variable``; row k holds
    the values at t_{k+1} (fmpy labels them with the step's start time)."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv

    ssp = read_ssp(path)
    source = ssp.resolve(parameter_set)
    pset = read_ssv(str(path), resource=source) if source else None
    values = ssp.parameters(parameter_set)
    inputs = dict(inputs or {})
    for name in ssp.inputs:
        inputs.setdefault(name, _constant(values.get(name, 0.0)))
    H = step or ssp.step
    if align:
        inputs = {k: (lambda f: (lambda t: f(t + 2 * H)))(f) for k, f in inputs.items()}
    return simulate_ssp(str(path), start_time=ssp.start_time, stop_time=stop_time or ssp.stop_time,
                        step_size=H, parameter_set=pset, input=inputs)


def main(argv=None) -> int:
    """python -m drillstring.cosim.ssp SSP: list what the file holds."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m drillstring.cosim.ssp", description=main.__doc__)
    ap.add_argument("ssp")
    a = ap.parse_args(argv)
    s = read_ssp(a.ssp)
    print(f"{s.path}: system {s.name}, components {list(s.components.items())}")
    print(f"  inputs {s.inputs}, outputs {s.outputs}")
    print(f"  step {s.step} s, stop time {s.stop_time} s, parameter sets {s.parameter_sets} (bound: {s.binding})")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
