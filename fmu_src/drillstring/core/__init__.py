"""ctypes binding of dscore, the one C core of the model (dscore.h and its C files in this folder).

The shared library is built by ``pip install -e .`` (setuptools extension ``drillstring.core._dscore``).
When it is missing (e.g. a source tree copied without building) it is compiled once with the machine's
C compiler (``CC`` or ``cc``) into this folder or, if that is read-only, into a user cache folder.
``DRILLSTRING_DSCORE_LIB`` may point at a prebuilt library.
"""

from __future__ import annotations

import ctypes as C
import hashlib
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

HERE = Path(__file__).resolve().parent
# the C core, one concern per file (README.md beside this file); every build compiles these
C_SOURCES = ("dscore.c", "ds_mesh.c", "ds_topdrive.c", "ds_friction.c", "ds_stepper.c", "ds_modal.c", "ds_state.c",
             "ds_well_glue.c", "ds_well.c", "ds_controller.c")
SOURCES = C_SOURCES + ("dscore.h", "ds_well.h", "ds_internal.h", "ds_controller.h")
N_SCALARS = 19
N_CONTACT = 3        # state scalars after N_SCALARS when a well is set: contact work, contact torque, stuck nodes
PROFILE_STATIONS = 6
(I_N, I_THETA0, I_OMEGA0, I_TBIT, I_MODE, I_TSURF, I_WIN, I_DDAMP, I_DFRIC, I_TM, I_XI, I_TMAVG, I_WLOAD,
 I_ERR, I_TSAT, I_WOB, I_SAT, I_E0, I_DNUM) = range(N_SCALARS)
MASS = {"consistent": 0, "lumped": 1, "mixed": 2}
FRICTION_SPEED = {"angular": 0, "slip_rate": 1}

dp = C.POINTER(C.c_double)


class ds_error(C.Structure):
    _fields_ = [("variable", C.c_char * 64), ("value", C.c_double), ("message", C.c_char * 256)]


class ds_section(C.Structure):
    _fields_ = [("length", C.c_double), ("outer_diameter", C.c_double), ("inner_diameter", C.c_double),
                ("density", C.c_double), ("shear_modulus", C.c_double), ("elements", C.c_int)]


class ds_chain(C.Structure):
    _fields_ = [("n_nodes", C.c_int), ("m_diag", dp), ("m_off", dp), ("c_diag", dp), ("c_off", dp),
                ("k_el", dp), ("positions", dp)]


class ds_friction(C.Structure):
    _fields_ = [("mu_static", C.c_double), ("mu_kinetic", C.c_double), ("decay", C.c_double),
                ("bit_radius", C.c_double), ("friction_speed", C.c_int)]


class ds_topdrive(C.Structure):
    _fields_ = [("inertia", C.c_double), ("motor_inertia", C.c_double), ("gear_ratio", C.c_double),
                ("soft", C.c_int), ("kp", C.c_double), ("ki", C.c_double), ("kp_given", C.c_int),
                ("ki_given", C.c_int), ("torque_limit", C.c_double), ("lag", C.c_double),
                ("pipe_impedance", C.c_double), ("stick_slip_frequency", C.c_double),
                ("stiff_bandwidth", C.c_double), ("bearing_damping", C.c_double),
                ("encoder_lag", C.c_double), ("torque_feedback", C.c_double), ("torque_feedback_given", C.c_int),
                ("highpass_time", C.c_double), ("lowpass_time", C.c_double)]


class ds_controller(C.Structure):
    _fields_ = [(n, C.c_double) for n in ("kp", "ki", "z", "t_vfd", "t_enc", "t_hp", "t_lp")]


class ds_lumped(C.Structure):
    _fields_ = [(n, C.c_double) for n in ("J_p", "J_c", "J_b", "k_p", "c_p", "c_b", "pipe_length", "collar_length")]


class ds_options(C.Structure):
    _fields_ = [("theta", C.c_double), ("modal", C.c_int)]


class ds_hole(C.Structure):
    _fields_ = [(n, C.c_double) for n in ("mud_density", "shoe_depth", "mu_static_cased", "mu_kinetic_cased",
                                         "mu_static_open", "mu_kinetic_open")]


class ds_well_profile(C.Structure):
    _fields_ = [(n, C.c_double) for n in ("kickoff_depth", "build_rate", "hold_inclination", "azimuth", "drop_depth",
                                         "drop_rate", "final_inclination")]


class ds_well(C.Structure):
    _fields_ = [(n, dp) for n in ("inclination", "azimuth", "weight", "radius", "mu_static", "mu_kinetic")]


class ds_energy(C.Structure):
    _fields_ = [(n, C.c_double) for n in ("input_work", "load_work", "damping_dissipated", "friction_dissipated",
                                         "kinetic", "strain", "balance_residual")]


def source_digest() -> str:
    h = hashlib.sha256()
    for name in SOURCES:
        h.update((HERE / name).read_bytes())
    return h.hexdigest()[:16]


def _candidates():
    env = os.environ.get("DRILLSTRING_DSCORE_LIB")
    if env:
        yield Path(env)
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
    yield HERE / f"_dscore{suffix}"
    yield from sorted(HERE.glob("_dscore*.so"))
    yield from sorted(HERE.glob("_dscore*.pyd"))
    yield from sorted(HERE.glob("_dscore*.dll"))


def _compile(dest: Path) -> Path:
    cc = os.environ.get("CC", "cc")
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp = dest.with_suffix(f".{os.getpid()}.tmp")
    cmd = [cc, "-std=c99", "-O2", "-fPIC", "-shared", "-DDS_BUILD_DLL", "-o", str(tmp), *(str(HERE / c) for c in C_SOURCES), "-lm"]
    try:
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    except (OSError, subprocess.CalledProcessError) as e:
        detail = getattr(e, "stderr", "") or str(e)
        raise ImportError(f"drillstring: the C core is not built and compiling it failed ({' '.join(cmd)}): "
                          f"{detail}. Run `pip install -e .` with a C compiler available.") from None
    os.replace(tmp, dest)
    return dest


def _load() -> C.CDLL:
    for p in _candidates():
        if p.is_file():
            return C.CDLL(str(p))
    name = f"libdscore-{source_digest()}{'.dll' if sys.platform == 'win32' else '.so'}"
    for folder in (HERE, Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "drillstring"):
        p = folder / name
        if p.is_file():
            return C.CDLL(str(p))
        if os.access(folder if folder.exists() else folder.parent, os.W_OK):
            try:
                return C.CDLL(str(_compile(p)))
            except ImportError:
                if folder is not HERE:
                    raise
    raise ImportError("drillstring: the C core library is missing; run `pip install -e .`")


lib = _load()
LIBRARY_PATH = lib._name

_vp = C.c_void_p
_E = C.POINTER(ds_error)
_sigs = {
    "ds_rayleigh_from_ratio": (C.c_int, [C.c_double, C.c_double, C.c_double, dp, dp, _E]),
    "ds_fe_n_nodes": (C.c_int, [C.POINTER(ds_section), C.c_int]),
    "ds_fe_mesh": (C.c_int, [C.POINTER(ds_section), C.c_int, dp, dp, dp, dp, _E]),
    "ds_fe_assemble": (C.c_int, [C.POINTER(ds_section), C.c_int, C.c_int, C.c_double, C.c_double,
                                 C.POINTER(ds_chain), _E]),
    "ds_lumped_params": (C.c_int, [C.POINTER(ds_section), C.POINTER(ds_section), C.c_double,
                                   C.POINTER(ds_lumped), _E]),
    "ds_lumped_assemble": (C.c_int, [C.POINTER(ds_lumped), C.POINTER(ds_chain), _E]),
    "ds_topdrive_gains": (C.c_int, [C.POINTER(ds_topdrive), dp, dp, _E]),
    "ds_topdrive_controller": (C.c_int, [C.POINTER(ds_topdrive), C.POINTER(ds_controller), _E]),
    "ds_topdrive_impedance": (C.c_int, [C.POINTER(ds_topdrive), C.c_double, dp, dp, _E]),
    "ds_topdrive_total_inertia": (C.c_double, [C.POINTER(ds_topdrive)]),
    "ds_section_polar_moment": (C.c_double, [C.POINTER(ds_section)]),
    "ds_friction_max_slope": (C.c_double, [C.POINTER(ds_friction), C.c_double]),
    "ds_ldl_tridiagonal": (C.c_int, [C.c_int, dp, dp, dp, dp, C.c_char_p, _E]),
    "ds_stepper_new": (_vp, [C.POINTER(ds_chain), C.POINTER(ds_friction), C.POINTER(ds_topdrive), C.c_double,
                             C.c_double, _E]),
    "ds_stepper_new_opt": (_vp, [C.POINTER(ds_chain), C.POINTER(ds_friction), C.POINTER(ds_topdrive), C.c_double,
                                 C.c_double, C.POINTER(ds_options), _E]),
    "ds_theta": (C.c_double, [_vp]),
    "ds_is_modal": (C.c_int, [_vp]),
    "ds_modal_frequency": (C.c_double, [_vp, C.c_int]),
    "ds_bit_speed": (C.c_double, [_vp]),
    "ds_twist": (C.c_double, [_vp]),
    "ds_node_speeds": (None, [_vp, dp]),
    "ds_node_angles": (None, [_vp, dp]),
    "ds_numerical_dissipated": (C.c_double, [_vp]),
    "ds_stepper_free": (None, [_vp]),
    "ds_stepper_reset": (None, [_vp, C.c_double]),
    "ds_stepper_check_wob": (C.c_int, [_vp, C.c_double, _E]),
    "ds_stepper_advance": (C.c_int, [_vp, C.c_long, _vp, C.c_long, _vp, C.c_long, _vp, C.c_long, _vp]),
    "ds_stepper_advance_sampled": (C.c_int, [_vp, C.c_long, C.c_long, _vp, _vp, _vp, _vp, _vp]),
    "ds_n_nodes": (C.c_int, [_vp]),
    "ds_n_free": (C.c_int, [_vp]),
    "ds_state_data": (_vp, [_vp]),
    "ds_state_size": (C.c_long, [_vp]),
    "ds_state_get": (None, [_vp, dp]),
    "ds_state_set": (C.c_int, [_vp, dp, _E]),
    "ds_serialized_size": (C.c_size_t, [_vp]),
    "ds_serialize": (C.c_int, [_vp, C.c_char_p, C.c_size_t, _E]),
    "ds_deserialize": (C.c_int, [_vp, C.c_char_p, C.c_size_t, _E]),
    "ds_sigma_bit": (C.c_double, [_vp]),
    "ds_kinetic_energy": (C.c_double, [_vp]),
    "ds_strain_energy": (C.c_double, [_vp]),
    "ds_energy_get": (None, [_vp, C.POINTER(ds_energy)]),
    "ds_stepper_chain": (None, [_vp, C.POINTER(ds_chain)]),
    "ds_stepper_factors": (None, [_vp, dp, dp, dp, dp]),
    "ds_count_single_step_alternations": (C.c_long, [C.POINTER(C.c_int), C.c_long]),
    "ds_version": (C.c_char_p, []),
    # ds_well.h: the well path, the soft-string forces, the wall contact in the step
    "ds_well_min_curvature": (C.c_int, [C.c_int, dp, dp, dp, C.c_int, dp, dp, dp, dp, dp, dp, _E]),
    "ds_well_parse_survey": (C.c_int, [C.c_char_p, C.c_int, dp, dp, dp, C.POINTER(C.c_int), _E]),
    "ds_well_profile_stations": (C.c_int, [C.POINTER(ds_well_profile), C.c_double, dp, dp, dp, C.POINTER(C.c_int),
                                           _E]),
    "ds_well_elements": (C.c_int, [C.POINTER(ds_section), C.c_int, dp, C.POINTER(ds_hole), dp, dp, dp, dp, _E]),
    "ds_well_string": (C.c_int, [C.POINTER(ds_section), C.c_int, dp, C.POINTER(ds_hole), C.c_int, dp, dp, dp,
                                 dp, dp, dp, dp, dp, dp, _E]),
    "ds_well_check": (C.c_int, [C.POINTER(ds_well), C.c_int, _E]),
    "ds_well_forces": (C.c_int, [C.POINTER(ds_well), C.c_int, C.c_double, dp, dp, _E]),
    "ds_stepper_set_well": (C.c_int, [_vp, C.POINTER(ds_well), _E]),
    "ds_has_well": (C.c_int, [_vp]),
    "ds_hook_load": (C.c_double, [_vp]),
    "ds_contact_torque": (C.c_double, [_vp]),
    "ds_stuck_contact_nodes": (C.c_int, [_vp]),
    "ds_contact_dissipated": (C.c_double, [_vp]),
    "ds_contact_iterations": (C.c_long, [_vp]),
    "ds_contact_iterations_max": (C.c_long, [_vp]),
    "ds_contact_iterations_total": (C.c_double, [_vp]),
    "ds_contact_steps": (C.c_double, [_vp]),
    "ds_contact_node_torques": (None, [_vp, dp]),
    "ds_contact_node_bounds": (None, [_vp, dp, dp]),
    "ds_chain_add_point_inertias": (C.c_int, [C.POINTER(ds_chain), C.c_int, dp, dp, C.c_double, _E]),
    "ds_section_slots": (C.c_int, [C.POINTER(ds_section), dp, C.c_int, C.c_int, _E]),
    "ds_sensor": (C.c_int, [_vp, C.c_double, dp, dp, _E]),
}
for _name, (_res, _args) in _sigs.items():
    _f = getattr(lib, _name)
    _f.restype = _res
    _f.argtypes = _args


def raise_error(e: ds_error):
    from ..errors import ParameterError

    raise ParameterError(e.variable.decode(errors="replace"), e.value, e.message.decode(errors="replace"))


def call(fn, *args):
    """Call a core function whose last argument is its ds_error; its refusal raises ParameterError."""
    e = ds_error()
    if fn(*args, C.byref(e)):
        raise_error(e)


def ptr(a) -> "C._Pointer":
    """float64 contiguous numpy array -> double*"""
    return a.ctypes.data_as(dp)


def chain_struct(n_nodes: int, arrays: dict | None = None):
    """(ds_chain, {name: numpy array}) with fresh (or the given) float64 arrays of the chain sizes."""
    import numpy as np

    sizes = {"m_diag": n_nodes, "m_off": n_nodes - 1, "c_diag": n_nodes, "c_off": n_nodes - 1,
             "k_el": n_nodes - 1, "positions": n_nodes}
    if arrays is None:
        arrays = {k: np.zeros(max(n, 1)) for k, n in sizes.items()}
    else:
        arrays = {k: np.ascontiguousarray(arrays[k], dtype=float) for k in sizes}
        arrays = {k: (a if a.size else np.zeros(1)) for k, a in arrays.items()}
    ch = ds_chain(n_nodes, *(ptr(arrays[k]) for k in sizes))
    return ch, {k: arrays[k][:n] for k, n in sizes.items()}


def count_single_step_alternations(modes) -> int:
    """Steps whose bit mode differs from both neighbours (a mode held for exactly one step)."""
    import numpy as np

    m = np.ascontiguousarray(modes, dtype=np.intc)
    return int(lib.ds_count_single_step_alternations(m.ctypes.data_as(C.POINTER(C.c_int)), m.size))
