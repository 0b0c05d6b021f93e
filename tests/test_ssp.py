"""DrillingSystem.ssp: the SSD and parameter sets against the SSP 1.0 XSDs, fmpy's simulate_ssp and our
master on one file against the monolithic truth, parameter sets, rebuild with the FMUs."""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from drillstring.cosim import ssp
from drillstring.cosim.master import run_monolithic
from drillstring.studies import system
from drillstring.fmi.build import CHECKOUT
from drillstring.errors import ParameterError
from drillstring.model.profiles import Ramp, constant
from drillstring.model.topdrive import TopDriveParams
from shared_build import shared_build


@pytest.fixture(scope="session")
def built(tmp_path_factory):
    """TopDrive.fmu and DrillString.fmu of the session's build (shared_build.py), and the SSP the build writes."""
    mod = system
    build = shared_build(tmp_path_factory)
    out, paths = build["fmus"], build["paths"]
    path = out.parent / "DrillingSystem.ssp"
    assert path in paths
    return {"mod": mod, "out": out, "ssp": path, "fmus": mod.ssp_fmus(out)}


def test_ssd_and_parameter_sets_validate_against_fmpys_xsds(built):
    import fmpy
    from fmpy.ssp.ssd import find_components, get_connections, read_ssd
    from lxml import etree

    schema_dir = Path(fmpy.__file__).parent / "ssp" / "schema"
    with zipfile.ZipFile(built["ssp"]) as z:
        names = z.namelist()
        ssd = etree.fromstring(z.read("SystemStructure.ssd"))
        ssvs = {n: etree.fromstring(z.read(n)) for n in names if n.endswith(".ssv")}
    schema = etree.XMLSchema(file=str(schema_dir / "SystemStructureDescription.xsd"))
    assert schema.validate(ssd), schema.error_log
    assert sorted(ssvs) == ["resources/deviated_j60.ssv", "resources/field_test.ssv", "resources/fig6_soft.ssv",
                            "resources/fig6_stiff.ssv"]
    pschema = etree.XMLSchema(file=str(schema_dir / "SystemStructureParameterValues.xsd"))
    for n, doc in ssvs.items():
        assert pschema.validate(doc), (n, pschema.error_log)
    # fmpy reads it (validating again) with the connections and units the issue asks for
    d = read_ssd(str(built["ssp"]))
    assert [c.name for c in find_components(d.system)] == ["TopDrive", "DrillString"]
    links = {(a.parent.name, a.name, b.parent.name, b.name) for a, b in get_connections(d.system)}
    assert ("TopDrive", "rotary_speed", "DrillString", "rotary_speed") in links
    assert ("DrillString", "surface_torque", "TopDrive", "load_torque") in links
    s = ssp.read_ssp(built["ssp"])
    assert s.inputs == {"speed_setpoint": "rad/s", "wob": "N"}
    assert s.outputs == {"bit_speed": "rad/s", "bit_torque": "N.m", "surface_torque": "N.m", "quill_speed": "rad/s",
                         "motor_torque": "N.m"}
    assert {u.name for u in d.units} == {"rad/s", "N", "N.m"}
    assert (s.start_time, s.stop_time, s.step) == (0.0, 110.0, 1e-3)
    assert s.binding == "resources/fig6_stiff.ssv"


def test_archive_holds_the_fmus_it_refers_to_and_no_absolute_path(built):
    s = ssp.read_ssp(built["ssp"])
    assert s.components == {"TopDrive": "resources/TopDrive.fmu", "DrillString": "resources/DrillString.fmu"}
    with zipfile.ZipFile(built["ssp"]) as z:
        for comp, src in s.components.items():
            assert z.read(src) == Path(built["fmus"][comp]).read_bytes()
        text = b"".join(z.read(n) for n in z.namelist() if n.endswith((".ssd", ".ssv"))).decode()
    assert 'source="/' not in text and "file:" not in text and str(built["out"].parent) not in text
    assert str(CHECKOUT) not in text


def test_ssp_is_rebuilt_with_the_fmus(built, tmp_path):
    from fmpy import read_model_description

    mod = built["mod"]
    out = tmp_path / "fmus"
    out.mkdir()
    for comp, p in built["fmus"].items():
        (out / f"{comp}.fmu").write_bytes(Path(p).read_bytes())
    old = read_model_description(str(out / "TopDrive.fmu")).guid
    from drillstring.build import build

    build(out, only=["TopDrive"])
    new = read_model_description(str(out / "TopDrive.fmu")).guid
    assert new != old
    picked = mod.ssp_fmus(out)            # the native FMI 2.0 TopDrive the build made beside them
    assert picked["TopDrive"] == str(tmp_path / "fmi2" / "TopDrive.fmu")
    with zipfile.ZipFile(tmp_path / "DrillingSystem.ssp") as z:
        assert z.read("resources/TopDrive.fmu") == Path(picked["TopDrive"]).read_bytes()
        assert z.read("resources/DrillString.fmu") == (out / "DrillString.fmu").read_bytes()


def test_native_fmi2_fmus_are_preferred_when_present(built, tmp_path):
    mod = built["mod"]
    native = tmp_path / "fmi2"
    assert mod.ssp_fmus(built["out"], native) == {m: str(built["out"] / f"{m}.fmu") for m in ("TopDrive", "DrillString")}
    native.mkdir()
    (native / "TopDrive.fmu").write_bytes(Path(built["fmus"]["TopDrive"]).read_bytes())
    picked = mod.ssp_fmus(built["out"], native)
    assert picked == {"TopDrive": str(native / "TopDrive.fmu"), "DrillString": str(built["out"] / "DrillString.fmu")}
    path = ssp.write_ssp(tmp_path / "n.ssp", picked, system.parameter_sets(), ssp.DEFAULT_SET)
    with zipfile.ZipFile(path) as z:
        assert z.read("resources/TopDrive.fmu") == (native / "TopDrive.fmu").read_bytes()


def test_writer_refuses_a_missing_fmu(built, tmp_path):
    with pytest.raises(ParameterError, match="no such FMU"):
        ssp.write_ssp(tmp_path / "x.ssp", {"TopDrive": built["fmus"]["TopDrive"]}, system.parameter_sets(),
                      ssp.DEFAULT_SET)


def _ssd(path):
    with zipfile.ZipFile(path) as z:
        return ET.fromstring(z.read("SystemStructure.ssd")), set(z.namelist())


@pytest.mark.parametrize("osp", [False, True])
def test_annotations_are_the_ones_omsimulator_writes_itself(built, osp):
    """OMSimulator warns "Wrong/deprecated content" unless ssd:DefaultExperiment carries its
    oms:SimulationInformation (result file, buffer, signal filter) and the first ssc:Annotation of every
    ssd:Annotations is its org.openmodelica one; libcosim reads the step from osp:FixedStepAlgorithm."""
    from fmpy import read_model_description

    path = ssp.osp_path(built["ssp"]) if osp else built["ssp"]
    root, names = _ssd(path)
    ns = ssp.NS
    for anns in root.iter(f"{{{ns['ssd']}}}Annotations"):
        assert anns[0].get("type") == "org.openmodelica"
    si = root.find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/oms:Annotations/oms:SimulationInformation", ns)
    assert si is not None and si.get("resultFile") and int(si.get("bufferSize")) > 0
    assert si.get("signalFilter") == ssp.SIGNAL_FILTER and ssp.SIGNAL_FILTER in names
    fsm = root.find("ssd:System/ssd:Annotations/ssc:Annotation/oms:Annotations/oms:SimulationInformation/"
                    "oms:FixedStepMaster", ns)
    alg = root.find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", ns)
    assert float(fsm.get("stepSize")) == float(alg.get("baseStepSize")) == ssp.STEP
    # the signal filter records what OMSimulator records without one: all but the parameters
    with zipfile.ZipFile(path) as z:
        recorded = {v.get("name") for v in ET.fromstring(z.read(ssp.SIGNAL_FILTER))}
    want = set() if osp else {f"DrillingSystem.DrillingSystem.{c}" for c in ("speed_setpoint", "wob", "bit_speed",
                                                                           "bit_torque", "surface_torque",
                                                                           "quill_speed", "motor_torque")}
    for comp, fmu in built["fmus"].items():
        want |= {f"DrillingSystem.DrillingSystem.{comp}.{v.name}" for v in read_model_description(fmu).modelVariables
                 if v.causality != "parameter"}
    assert recorded == want
    assert "DrillingSystem.DrillingSystem.DrillString.sensor[16].speed" in recorded


def test_osp_form_connects_components_only_and_binds_the_default_set_to_each(built):
    """libcosim and Ecos refuse a connection without startElement or endElement and read parameter sets
    bound to components only, with names relative to the component."""
    root, names = _ssd(ssp.osp_path(built["ssp"]))
    ns = ssp.NS
    system_ = root.find("ssd:System", ns)
    assert system_.find("ssd:Connectors", ns) is None and system_.find("ssd:ParameterBindings", ns) is None
    links = [(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
             for c in system_.findall("ssd:Connections/ssd:Connection", ns)]
    assert links == list(ssp.CONNECTIONS)
    values = ssp.read_ssp(built["ssp"]).parameters()
    with zipfile.ZipFile(ssp.osp_path(built["ssp"])) as z:
        for comp in system_.findall("ssd:Elements/ssd:Component", ns):
            binds = comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", ns)
            assert [b.get("source") for b in binds] == [f"resources/{ssp.DEFAULT_SET}/{comp.get('name')}.ssv"]
            pset = ET.fromstring(z.read(binds[0].get("source")))
            assert pset.get("name") == ssp.DEFAULT_SET
            got = {p.get("name"): p[0].get("value") for p in pset.iter(f"{{{ns['ssv']}}}Parameter")}
            c = comp.get("name")
            want = {k.split(".", 1)[1]: v for k, v in values.items() if k.startswith(c + ".")}
            want |= {v: values[n] for n, cc, v in ssp.SYSTEM_INPUTS if cc == c}
            assert {k: float(v) if v not in ("true", "false") else v == "true" for k, v in got.items()} == want
    assert not [n for n in names if n.endswith(".ssv") and ssp.DEFAULT_SET not in n]
    with pytest.raises(ParameterError, match="must be one of"):
        ssp.write_ssp(built["out"].parent / "x.ssp", built["fmus"], system.parameter_sets(), ssp.DEFAULT_SET,
                      form="flat")


# ------------------------------------------------------------------ the masters on one file
# measured (benchmarks/ssp_masters.py, 20 s, fig6_stiff, H = 1 ms, h = 0.5 ms): fmpy vs our master with
# fmpy's input timing: max 2.2e-11 rad/s (rounding); see docs/ssp.md for the other figures
SAME_TIMING_MAX = 1e-9


@pytest.fixture(scope="module")
def twenty_seconds(built):
    case = system.case_of("fig6_stiff")
    inputs = {"speed_setpoint": Ramp(case.rotary_speed_value, 5.0), "wob": constant(case.wob_value)}
    path = built["ssp"]
    fm = ssp.simulate_fmpy(path, inputs=inputs, stop_time=20.0, align=False)
    fm_aligned = ssp.simulate_fmpy(path, inputs=inputs, stop_time=20.0)
    ours, _ = ssp.run_ssp(path, inputs=inputs, t_end=20.0)
    same, _ = ssp.run_ssp(path, inputs=inputs, t_end=20.0, input_timing="fmpy")
    H = ssp.read_ssp(path).step
    truth = run_monolithic(case.system(), case.friction, case.topdrive, inputs["speed_setpoint"], inputs["wob"],
                           20.0, h=case.internal_step, sample_rate=1.0 / H)
    return {"fmpy": fm, "fmpy_aligned": fm_aligned, "ours": ours, "same": same, "truth": truth.data, "H": H}


def _rows(fm, n):
    # fmpy labels the outputs after a step with the step's start time: its row k is t_{k+1}
    return fm["bit_speed"][:n]


def test_fmpy_simulate_ssp_runs_20_s_and_equals_our_master_at_its_timing(twenty_seconds):
    r = twenty_seconds
    n = len(r["ours"]) - 1
    assert n == 20000 and len(r["fmpy"]) >= n
    assert abs(r["fmpy"]["time"][n - 1] - 20.0 + r["H"]) < 1e-9
    assert np.ptp(r["ours"]["bit_speed"]) > 1.0  # the bit moves: a real comparison
    assert np.max(np.abs(_rows(r["fmpy"], n) - r["same"]["bit_speed"][1:])) < SAME_TIMING_MAX


def test_fmpy_aligned_and_our_master_agree_within_the_stated_bound(twenty_seconds):
    r = twenty_seconds
    n = len(r["ours"]) - 1
    d = _rows(r["fmpy_aligned"], n) - r["ours"]["bit_speed"][1:]
    assert np.max(np.abs(d)) < ssp.ALIGNED_BIT_SPEED_MAX


def test_both_masters_are_within_the_convergence_error_of_the_monolithic_truth(twenty_seconds):
    r = twenty_seconds
    n = len(r["ours"]) - 1
    truth = r["truth"]["bit_speed"]
    rms_ours = np.sqrt(np.mean((r["ours"]["bit_speed"] - truth) ** 2))
    rms_fmpy = np.sqrt(np.mean((_rows(r["fmpy_aligned"], n) - truth[1:]) ** 2))
    assert rms_ours < ssp.CONVERGENCE_BIT_SPEED_RMS
    assert rms_fmpy < ssp.CONVERGENCE_BIT_SPEED_RMS


# ------------------------------------------------------------------ parameter sets
def test_each_parameter_set_changes_what_it_says(built):
    path = built["ssp"]
    rec = [("TopDrive", v) for v in ("kp_used", "ki_used", "soft_mode", "inertia", "speed_setpoint")]
    rec += [("DrillString", v) for v in ("section[1].length", "section[2].length", "friction_speed", "xi", "wob")]
    got = {}
    for name in ("fig6_stiff", "fig6_soft", "field_test", "deviated_j60"):
        data, _ = ssp.run_ssp(path, name, t_end=0.01, record=rec)
        got[name] = {f"{c}.{v}": float(data[f"{c}.{v}"][-1]) for c, v in rec}
        values = ssp.read_ssp(path).parameters(name)
        td = TopDriveParams(inertia=values["TopDrive.inertia"], mode="soft" if values.get("TopDrive.soft_mode") else
                            "stiff", pipe_impedance=values["TopDrive.pipe_impedance"],
                            stick_slip_frequency=values["TopDrive.stick_slip_frequency"],
                            stiff_bandwidth=values["TopDrive.stiff_bandwidth"])
        g = td.gains()
        assert got[name]["TopDrive.kp_used"] == pytest.approx(g["kp"], rel=1e-12)
        assert got[name]["TopDrive.ki_used"] == pytest.approx(g["ki"], rel=1e-12)
        assert got[name]["TopDrive.speed_setpoint"] == values["speed_setpoint"]
        assert got[name]["DrillString.wob"] == values["wob"]
        assert got[name]["DrillString.friction_speed"] == 1  # slip rate in every set
    stiff, soft, field = got["fig6_stiff"], got["fig6_soft"], got["field_test"]
    # stiff: kp = J w_c, ki = kp w_c / 5; soft: kp = pipe impedance, ki = (2 pi f_s)^2 J
    assert stiff["TopDrive.soft_mode"] == 0 and soft["TopDrive.soft_mode"] == 1
    assert stiff["TopDrive.kp_used"] == pytest.approx(2900.0 * 20.0) and stiff["TopDrive.ki_used"] == pytest.approx(
        2900.0 * 20.0 * 20.0 / 5)
    assert soft["TopDrive.kp_used"] == pytest.approx(297.0611239724741, rel=1e-9)
    assert soft["TopDrive.ki_used"] == pytest.approx((2 * np.pi * 0.178) ** 2 * 2900.0)
    assert stiff["TopDrive.kp_used"] / soft["TopDrive.kp_used"] > 100
    assert (stiff["TopDrive.speed_setpoint"], stiff["DrillString.wob"]) == (7.33, 40000.0)
    assert (stiff["DrillString.section[1].length"], stiff["DrillString.section[2].length"]) == (2000.0, 150.0)
    assert (field["DrillString.section[1].length"], field["DrillString.section[2].length"]) == (3100.0, 100.0)
    assert field["TopDrive.speed_setpoint"] == 9.42 and field["TopDrive.soft_mode"] == 0
    j60 = got["deviated_j60"]
    assert (j60["DrillString.section[1].length"], j60["DrillString.section[2].length"]) == (3024.0, 18.3)
    assert j60["TopDrive.speed_setpoint"] == 6.283 and j60["DrillString.wob"] == 60000.0


def test_field_test_set_carries_the_files_mesh(built):
    """The sections' element counts are parameters: the field-test set carries the file's mesh (100 + 20)."""
    values = ssp.read_ssp(built["ssp"]).parameters("field_test")
    assert (values["DrillString.section[1].elements"], values["DrillString.section[2].elements"]) == (100, 20)


def test_deviated_set_runs_the_string_in_its_well(built):
    """The deviated_j60 set (5 sections, J profile to 60 deg) through our master and fmpy: both apply it alike
    (surface torque to 1e-9), and the string turns in the set's well: wall contact torque, and the static hook load
    of the core for the case's string, well and wob to 1e-12."""
    from drillstring.studies.system import case_of

    rec = [("DrillString", v) for v in ("contact_torque", "hook_load", "stuck_contact_nodes")]
    ours, _ = ssp.run_ssp(built["ssp"], "deviated_j60", t_end=1.0, scheme="jacobi", record=rec, input_timing="fmpy")
    fm = ssp.simulate_fmpy(built["ssp"], "deviated_j60", stop_time=1.0, align=False)
    n = len(ours) - 1
    assert np.max(np.abs(fm["surface_torque"][:n] - ours["surface_torque"][1:])) <= 1e-9 * np.abs(ours["surface_torque"]).max()
    case = case_of("deviated_j60")
    assert case.well is not None and len(case.geometry.sections) == 5
    contact = case.contact()
    assert ours["DrillString.contact_torque"][-1] > 1e3
    assert 0 < ours["DrillString.hook_load"][-1] < contact.weight.sum()
    hook = case.well.hook_load(case.geometry, case.wob_value)
    assert ours["DrillString.hook_load"][-1] == pytest.approx(hook, rel=1e-12)


@pytest.mark.parametrize("name", ["fig6_stiff", "fig6_soft", "field_test", "deviated_j60"])
def test_fmpy_applies_each_parameter_set_as_our_master_does(built, name):
    path = built["ssp"]
    fm = ssp.simulate_fmpy(path, name, stop_time=0.5, align=False)
    ours, _ = ssp.run_ssp(path, name, t_end=0.5, input_timing="fmpy")
    n = len(ours) - 1
    for c in ("motor_torque", "quill_speed", "surface_torque"):
        assert np.max(np.abs(fm[c][:n] - ours[c][1:])) <= 1e-9 * max(1.0, np.max(np.abs(ours[c])))
    assert np.ptp(ours["motor_torque"]) > 100.0


def test_sets_differ_in_the_torque_the_motor_gives(built):
    a, _ = ssp.run_ssp(built["ssp"], "fig6_stiff", t_end=0.5)
    b, _ = ssp.run_ssp(built["ssp"], "fig6_soft", t_end=0.5)
    assert np.max(np.abs(a["motor_torque"] - b["motor_torque"])) > 1000.0


def test_unknown_parameter_set_and_input_are_refused(built):
    with pytest.raises(ParameterError, match="no such parameter set"):
        ssp.run_ssp(built["ssp"], "fig7", t_end=0.01)
    with pytest.raises(ParameterError, match="no such system input"):
        ssp.run_ssp(built["ssp"], inputs={"rotary_speed": constant(1.0)}, t_end=0.01)


# ------------------------------------------------------------------ scenario files naming an SSP
def _doc(**kw):
    doc = {"t_end": 2.0, "sample_rate": 100.0, "rotary_speed": {"value": 7.33, "ramp_time": 1.0},
           "wob": {"value": 40000.0}, "analysis": {"statistics_window": [0.5, 2.0], "p2p_window": [0.5, 2.0],
                                                   "steady_window": [0.5, 2.0]}}
    doc.update(kw)
    return doc


def test_scenario_ssp_key_is_validated(built, tmp_path):
    from drillstring.studies.scenario import ScenarioError, scenario_from_dict

    where = str(tmp_path / "x.toml")
    f = str(built["ssp"])
    sc = scenario_from_dict(_doc(ssp={"file": f, "parameter_set": "fig6_soft"}), where)
    c = sc.cases[0]
    assert (c.ssp, c.ssp_parameter_set, c.communication_step, c.coupling_scheme) == (f, "fig6_soft", 1e-3, "jacobi")
    assert c.topdrive.mode == "soft" and c.drive == "topdrive"
    assert scenario_from_dict(_doc(ssp={"file": f}), where).cases[0].ssp_parameter_set == "fig6_stiff"
    bad = [({"ssp": {"file": f, "parameter_set": "fig7"}}, "ssp.parameter_set", "value"),
           ({"ssp": {"file": str(tmp_path / "none.ssp")}}, "ssp.file", "file"),
           ({"ssp": {"file": f, "paramter_set": "fig6_soft"}}, "ssp.paramter_set", "unknown_key"),
           ({"ssp": {"file": f}, "topdrive": {"mode": "soft"}}, "topdrive", "conflict"),
           ({"ssp": {"file": f}, "communication_step": 0.002}, "communication_step", "conflict"),
           ({"ssp": {"file": f}, "drive": "direct"}, "drive", "conflict"),
           ({"ssp": {"file": f}, "sample_rate": 80.0}, "sample_rate", "value")]
    for extra, key, kind in bad:
        with pytest.raises(ScenarioError) as e:
            scenario_from_dict(_doc(**extra), where)
        assert e.value.key == key and e.value.kind == kind, (extra, str(e.value))


def test_scenario_naming_the_ssp_runs_it_as_run_ssp_does(built, tmp_path):
    from drillstring.studies.scenario import scenario_from_dict
    from drillstring.studies.study import simulate_case

    case = scenario_from_dict(_doc(ssp={"file": str(built["ssp"]), "parameter_set": "fig6_soft"}),
                              str(tmp_path / "x.toml")).cases[0]
    run = simulate_case(case)
    direct, _ = ssp.run_ssp(built["ssp"], "fig6_soft", {"speed_setpoint": case.rotary_speed, "wob": case.wob},
                            t_end=2.0, sample_rate=100.0)
    assert np.array_equal(run.data["bit_speed"], direct["bit_speed"])
    assert np.array_equal(run.data["motor_torque"], direct["motor_torque"])
    assert run.meta["parameter_set"] == "fig6_soft" and run.speeds.shape[1] == len(case.observation_points)
    assert np.ptp(run.data["rotary_speed"]) > 5.0


def test_shipped_ssp_scenario_validates_with_both_engines():
    from drillstring.studies.scenario import load_scenario

    path = CHECKOUT / "scenarios" / "ssp" / "drilling_system_ssp.toml"
    fmu = load_scenario(path, engine="fmu")
    assert [(c.ssp_parameter_set, c.topdrive.mode) for c in fmu.cases] == [("fig6_stiff", "stiff"),
                                                                          ("fig6_soft", "soft")]
    assert all(c.ssp and c.communication_step == ssp.STEP for c in fmu.cases)
    core = load_scenario(path, engine="core")
    assert [c.ssp for c in core.cases] == [None, None]
    assert [c.topdrive.gains() for c in core.cases] == [c.topdrive.gains() for c in fmu.cases]
