"""ssm_kernel: the ssm-kernel C API and its cell-file loader from Python.

    import ssm_kernel
    cell = ssm_kernel.load_cell("examples/paper/scenario_a.json")
    mon = ssm_kernel.Monitor(cell)
    d = mon.step(persons, robot, human_ns=t, robot_ns=t, now_ns=t)
    d.mode, d.speed_fraction, d.faults, d.pair

A thin layer over libssm_kernel.so (the certified boundary, unchanged) and
libssm_cell.so (the loader `ssm` uses, so a cell loads here exactly as `ssm`
loads it, with the same hash and the same refusal messages). Inputs are
copied into the kernel's structs as given: a NaN, an out-of-range coordinate
or a stale time reaches the kernel, which answers STOP with its fault named.
Only what cannot be represented (more persons than the capacity, a wrong
array shape) is refused here, with ValueError.

Implements: REQ-CLI-013, REQ-CHN-013
SPDX-License-Identifier: Apache-2.0
"""
import ctypes as C
import os

from . import _structs as S
from ._structs import Chain, Config, Decision as RawDecision, HumanInput, JointInput, RobotInput

__all__ = ["Cell", "CellError", "ChannelReceiver", "ChannelSender", "Decision", "KernelError", "Monitor", "SsmError",
           "load_cell", "version"]


class SsmError(Exception):
    """Base of every error of this package."""


class CellError(SsmError):
    """A cell file was refused; str(e) is the message `ssm` prints (FILE: POINTER: VALUE: REASON)."""


class KernelError(SsmError):
    """A kernel call returned a status other than SSM_OK (str(e) names the call and the status)."""


def _libdir():
    override = os.environ.get("SSM_KERNEL_LIBDIR")
    if override:
        return override
    from ._location import LIBDIR_FROM_PACKAGE
    return os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), LIBDIR_FROM_PACKAGE))


def _load():
    from ._location import SOVERSION
    d = _libdir()
    paths = [os.path.join(d, "libssm_kernel.so." + SOVERSION), os.path.join(d, "libssm_cell.so." + SOVERSION)]
    for p in paths:
        if not os.path.isfile(p):
            raise ImportError("ssm_kernel: %s is missing (install the components kernel and cell, or set "
                              "SSM_KERNEL_LIBDIR to the folder holding both libraries)" % p)
    # The kernel first: libssm_cell.so needs it by SONAME and then uses this copy.
    return C.CDLL(paths[0]), C.CDLL(paths[1])


_k, _c = _load()


def _sig(lib, name, restype, *argtypes):
    f = getattr(lib, name)
    f.restype = restype
    f.argtypes = list(argtypes)
    return f


_P = C.POINTER
_sig(_k, "ssm_version_string", C.c_char_p)
_sig(_k, "ssm_abi_version", C.c_uint32)
for _n in ("ssm_max_human_types", "ssm_max_robot_keypoints", "ssm_max_persons"):
    _sig(_k, _n, C.c_uint32)
for _n in ("ssm_status_name", "ssm_mode_name", "ssm_field_name", "ssm_reason_text", "ssm_fault_name", "ssm_flag_name"):
    _sig(_k, _n, C.c_char_p, C.c_uint32)
_sig(_k, "ssm_monitor_size", C.c_size_t)
_sig(_k, "ssm_monitor_alignment", C.c_size_t)
for _n in ("ssm_human_input_init", "ssm_robot_input_init", "ssm_joint_input_init", "ssm_chain_init",
           "ssm_decision_init", "ssm_config_init", "ssm_config_error_init"):
    _sig(_k, _n, None, C.c_void_p)
_sig(_k, "ssm_separation_matrices", C.c_int, _P(Config), _P(C.c_double), _P(C.c_double), _P(C.c_double),
     C.c_size_t, _P(S.ConfigError))
_sig(_k, "ssm_monitor_init", C.c_int, C.c_void_p, _P(Config), _P(S.ConfigError))
_sig(_k, "ssm_monitor_reset", C.c_int, C.c_void_p)
_sig(_k, "ssm_monitor_step", C.c_int, C.c_void_p, _P(HumanInput), _P(RobotInput), C.c_int64, _P(RawDecision))
_sig(_k, "ssm_monitor_set_chain", C.c_int, C.c_void_p, _P(Chain), _P(S.ConfigError))
_sig(_k, "ssm_chain_forward", C.c_int, _P(Chain), _P(C.c_double), C.c_size_t, _P(S.Vec3), C.c_size_t)
_sig(_k, "ssm_monitor_step_joints", C.c_int, C.c_void_p, _P(HumanInput), _P(JointInput), C.c_int64,
     _P(RawDecision))

# The safety channel (REQ-CHN-003..008).
_sig(_k, "ssm_chan_fault_name", C.c_char_p, C.c_uint32)
_sig(_k, "ssm_msg_kind_name", C.c_char_p, C.c_uint32)
_sig(_k, "ssm_channel_config_init", None, _P(S.ChannelConfig))
_sig(_k, "ssm_channel_tx_init", C.c_int, _P(S.ChannelTx), _P(S.ChannelConfig), _P(S.ConfigError))
_sig(_k, "ssm_channel_rx_init", C.c_int, _P(S.ChannelRx), _P(S.ChannelConfig), C.c_int64, _P(S.ConfigError))
_sig(_k, "ssm_channel_send_joints", C.c_int, _P(S.ChannelTx), _P(JointInput), C.c_int64, _P(C.c_uint8), C.c_size_t,
     _P(C.c_size_t))
_sig(_k, "ssm_channel_receive", C.c_int, _P(S.ChannelRx), _P(C.c_uint8), C.c_size_t, C.c_int64, _P(C.c_uint32))
_sig(_k, "ssm_channel_take_faults", C.c_int, _P(S.ChannelRx), C.c_int64, _P(C.c_uint32))
_sig(_k, "ssm_channel_decision", C.c_int, _P(S.ChannelRx), C.c_int64, _P(RawDecision), _P(C.c_uint32))

_sig(_c, "ssm_cell_load", C.c_int, C.c_char_p, _P(C.c_void_p), C.c_char_p, C.c_size_t)
_sig(_c, "ssm_cell_free", None, C.c_void_p)
_sig(_c, "ssm_cell_config", _P(Config), C.c_void_p)
_sig(_c, "ssm_cell_chain", _P(Chain), C.c_void_p)
_sig(_c, "ssm_cell_hash", C.c_char_p, C.c_void_p)
_sig(_c, "ssm_cell_name", C.c_char_p, C.c_void_p)
for _n in ("human", "robot", "input_joint"):
    _sig(_c, "ssm_cell_%s_count" % _n, C.c_uint32, C.c_void_p)
    _sig(_c, "ssm_cell_%s_name" % _n, C.c_char_p, C.c_void_p, C.c_uint32)
_sig(_c, "ssm_cell_joint_input", C.c_int, C.c_void_p, _P(C.c_double), C.c_size_t, C.c_int64, _P(JointInput),
     C.c_char_p, C.c_size_t)

_ERROR_SIZE = 4096


_MIRRORS = (("ssm_config_init", Config), ("ssm_config_error_init", S.ConfigError),
            ("ssm_human_input_init", HumanInput), ("ssm_robot_input_init", RobotInput),
            ("ssm_joint_input_init", JointInput), ("ssm_chain_init", Chain), ("ssm_decision_init", RawDecision))


def _check_layout(mirrors=_MIRRORS):
    """Each mirror's size equals the library's (the initialisers write sizeof into struct_size)."""
    scratch = (C.c_uint64 * 65536)()  # 512 KiB, larger than any of the structs
    sizes = []
    for name, struct in mirrors:
        getattr(_k, name)(scratch)
        sizes.append((struct, C.cast(scratch, _P(C.c_uint32))[0]))
    # The channel's sender and receiver: initialised from a valid DECISION configuration.
    cfg = S.ChannelConfig()
    _k.ssm_channel_config_init(C.byref(cfg))
    sizes.append((S.ChannelConfig, cfg.struct_size))
    cfg.kind, cfg.source_id, cfg.dest_id, cfg.max_delay_ns, cfg.timeout_ns = 3, 1, 2, 1, 1
    for struct, init in ((S.ChannelTx, lambda: _k.ssm_channel_tx_init(C.cast(scratch, _P(S.ChannelTx)), cfg, None)),
                         (S.ChannelRx, lambda: _k.ssm_channel_rx_init(C.cast(scratch, _P(S.ChannelRx)), cfg, 0,
                                                                       None))):
        sizes.append((struct, C.cast(scratch, _P(C.c_uint32))[0] if init() == 0 else 0))
    for struct, size in sizes:
        if size != C.sizeof(struct):
            raise ImportError("ssm_kernel: %s is %d bytes in the library, %d in this package (a different "
                              "ssm.h)" % (struct.__name__, size, C.sizeof(struct)))
    for name, value in (("ssm_max_human_types", S.MAX_HUMAN_TYPES), ("ssm_max_robot_keypoints",
                        S.MAX_ROBOT_KEYPOINTS), ("ssm_max_persons", S.MAX_PERSONS)):
        if getattr(_k, name)() != value:
            raise ImportError("ssm_kernel: %s() is %d, this package assumes %d" % (name, getattr(_k, name)(), value))


_check_layout()


def version():
    """The kernel library's version string."""
    return _k.ssm_version_string().decode()


def _status_name(status):
    return _k.ssm_status_name(status).decode()


def _config_error_text(err):
    text = "%s" % _k.ssm_field_name(err.field).decode()
    if err.index != S.NO_INDEX:
        text += "[%d]" % err.index
    return "%s = %r: %s" % (text, err.value, _k.ssm_reason_text(err.reason).decode())


def _names(handle, kind):
    n = getattr(_c, "ssm_cell_%s_count" % kind)(handle)
    return tuple(getattr(_c, "ssm_cell_%s_name" % kind)(handle, i).decode() for i in range(n))


class Cell:
    """A cell file loaded and validated as `ssm` loads it. Use load_cell(path)."""

    def __init__(self, path):
        handle = C.c_void_p()
        err = C.create_string_buffer(_ERROR_SIZE)
        status = _c.ssm_cell_load(os.fsencode(path), C.byref(handle), err, _ERROR_SIZE)
        if status != 0:
            raise CellError(err.value.decode(errors="replace"))
        self._h = handle
        self.path = os.fspath(path)
        self.name = _c.ssm_cell_name(handle).decode()
        self.hash = _c.ssm_cell_hash(handle).decode()
        self.human_names = _names(handle, "human")
        self.robot_names = _names(handle, "robot")
        self.input_joint_names = _names(handle, "input_joint")
        self.has_chain = bool(_c.ssm_cell_chain(handle))

    def __del__(self):
        h = getattr(self, "_h", None)
        if h is not None:
            _c.ssm_cell_free(h)
            self._h = None

    def __repr__(self):
        return "<ssm_kernel.Cell %r sha256:%s>" % (self.name, self.hash)

    @property
    def config(self):
        """A copy of the validated kernel configuration (ssm_config)."""
        cfg = Config()
        C.memmove(C.byref(cfg), _c.ssm_cell_config(self._h), C.sizeof(Config))
        return cfg

    def _config_ptr(self):
        return _c.ssm_cell_config(self._h)

    def _chain_ptr(self):
        return _c.ssm_cell_chain(self._h)

    def matrices(self):
        """The separation matrices S_g, S_d and S_d_red as numpy arrays [human type][robot keypoint]."""
        import numpy as np
        nh, nr = len(self.human_names), len(self.robot_names)
        out = {k: np.zeros((nh, nr), dtype=np.float64) for k in ("S_g", "S_d", "S_d_red")}
        err = S.ConfigError()
        _k.ssm_config_error_init(C.byref(err))
        ptr = [out[k].ctypes.data_as(_P(C.c_double)) for k in ("S_g", "S_d", "S_d_red")]
        status = _k.ssm_separation_matrices(self._config_ptr(), ptr[0], ptr[1], ptr[2], nh * nr, C.byref(err))
        if status != 0:
            raise KernelError("ssm_separation_matrices: %s: %s" % (_status_name(status), _config_error_text(err)))
        return out

    def joint_input(self, q, capture_ns):
        """The kernel's joint input from values in input_joint_names order (mimic joints filled)."""
        import numpy as np
        if not self.has_chain:
            raise ValueError("%s: the cell has no kinematic chain (robot.chain)" % self.path)
        arr = np.ascontiguousarray(q, dtype=np.float64).reshape(-1)
        if arr.size != len(self.input_joint_names):
            raise ValueError("%s: %d joint values given, the chain takes %d (%s)" % (
                self.path, arr.size, len(self.input_joint_names), ", ".join(self.input_joint_names)))
        out = JointInput()
        err = C.create_string_buffer(_ERROR_SIZE)
        status = _c.ssm_cell_joint_input(self._h, arr.ctypes.data_as(_P(C.c_double)), arr.size, int(capture_ns),
                                         C.byref(out), err, _ERROR_SIZE)
        if status != 0:
            raise ValueError(err.value.decode(errors="replace"))
        return out

    def keypoints(self, q):
        """The robot keypoints (robot_names order, metres, chain base applied) for joint values in
        input_joint_names order, by the kernel's forward kinematics (ssm_chain_forward) as a numpy
        array [keypoint][x, y, z]. Joint limits are not checked here; a step checks them."""
        import numpy as np
        joints = self.joint_input(q, 0)
        n = len(self.robot_names)
        out = (S.Vec3 * n)()
        status = _k.ssm_chain_forward(self._chain_ptr(), joints.q, joints.n_joints, out, n)
        if status != 0:
            raise KernelError("ssm_chain_forward: %s" % _status_name(status))
        return np.array([[v.x_m, v.y_m, v.z_m] for v in out], dtype=np.float64)


def load_cell(path):
    """Loads a cell file; raises CellError with the message `ssm` would print."""
    return Cell(path)


class Decision:
    """One step's decision: mode and raw_mode as names ("STOP", "REDUCED", "NORMAL"), the speed
    fraction, the fault and flag names, the deciding pair (person, human type name, robot
    keypoint name or None for an unbounded missing keypoint) or None, and its distance,
    threshold and margin in metres. `raw` is the kernel's ssm_decision."""

    def __init__(self, raw, cell):
        self.raw = raw
        self.mode = _k.ssm_mode_name(raw.mode).decode()
        self.raw_mode = _k.ssm_mode_name(raw.raw_mode).decode()
        self.speed_fraction = raw.speed_fraction
        # Every set bit is named by the library ("?" for one it does not know): none is dropped.
        self.faults = tuple(_k.ssm_fault_name(1 << b).decode() for b in range(32) if raw.faults >> b & 1)
        self.flags = tuple(_k.ssm_flag_name(1 << b).decode() for b in range(32) if raw.flags >> b & 1)
        self.pair = None
        if raw.has_pair:
            # A decision off the channel was made by another process: an index this cell lacks is "?".
            def name(names, i):
                return names[i] if i < len(names) else "?"
            robot = None if raw.pair.robot == S.NO_INDEX else name(cell.robot_names, raw.pair.robot)
            self.pair = (raw.pair.person, name(cell.human_names, raw.pair.human), robot)
        self.distance_m = raw.distance_m
        self.threshold_m = raw.threshold_m
        self.margin_m = raw.margin_m

    def __repr__(self):
        return "<Decision %s %.3g faults=%s flags=%s pair=%s margin=%.4g>" % (
            self.mode, self.speed_fraction, self.faults, self.flags, self.pair, self.margin_m)


def _human_input(cell, persons, confidence, valid, capture_ns, ids=None):
    import numpy as np
    nh = len(cell.human_names)
    pos = np.asarray(persons, dtype=np.float64)
    if pos.size == 0:
        pos = pos.reshape(0, nh, 3)
    if pos.ndim != 3 or pos.shape[1:] != (nh, 3):
        raise ValueError("persons: shape %s, expected (P, %d, 3): P persons x the cell's %d human types x "
                         "(x, y, z) in metres, robot frame" % (pos.shape, nh, nh))
    p = pos.shape[0]
    if p > S.MAX_PERSONS:
        raise ValueError("persons: %d persons, the kernel's capacity is %d" % (p, S.MAX_PERSONS))
    conf = np.ones((p, nh)) if confidence is None else np.asarray(confidence, dtype=np.float64)
    val = np.ones((p, nh), dtype=np.uint32) if valid is None else np.asarray(valid).astype(np.uint32)
    for name, a in (("confidence", conf), ("valid", val)):
        if a.shape != (p, nh):
            raise ValueError("%s: shape %s, expected (%d, %d)" % (name, a.shape, p, nh))
    # The tracker's person ids (0 = untracked) for the reachability bound (REQ-KER-072).
    pid = [0] * p if ids is None else list(ids)
    if len(pid) != p:
        raise ValueError("ids: %d ids for %d persons" % (len(pid), p))
    for i, v in enumerate(pid):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 0 <= int(v) <= 0xFFFFFFFF:
            raise ValueError("ids[%d]: %r is not an integer in [0, 4294967295]" % (i, v))
    h = HumanInput()
    _k.ssm_human_input_init(C.byref(h))
    h.n_persons = p
    h.capture_ns = int(capture_ns)
    for i in range(p):
        h.persons[i].id = int(pid[i])
        for t in range(nh):
            kp = h.persons[i].kp[t]
            kp.p.x_m, kp.p.y_m, kp.p.z_m = pos[i, t]
            kp.confidence = conf[i, t]
            kp.valid = int(val[i, t])
    return h


class Monitor:
    """The kernel's monitor (ssm_monitor) for a cell: its configuration, and its chain when it has one."""

    def __init__(self, cell):
        self.cell = cell  # keeps the configuration and chain alive
        size, align = _k.ssm_monitor_size(), _k.ssm_monitor_alignment()
        self._buf = (C.c_uint8 * (size + align))()
        base = C.addressof(self._buf)
        self._mon = C.c_void_p(base + (-base % align))
        err = S.ConfigError()
        _k.ssm_config_error_init(C.byref(err))
        status = _k.ssm_monitor_init(self._mon, cell._config_ptr(), C.byref(err))
        if status != 0:
            raise KernelError("ssm_monitor_init: %s: %s" % (_status_name(status), _config_error_text(err)))
        if cell.has_chain:
            status = _k.ssm_monitor_set_chain(self._mon, cell._chain_ptr(), C.byref(err))
            if status != 0:
                raise KernelError("ssm_monitor_set_chain: %s: %s" % (_status_name(status), _config_error_text(err)))

    def reset(self):
        """Clears latched faults and the time history (the operator's restart); mode becomes STOP."""
        status = _k.ssm_monitor_reset(self._mon)
        if status != 0:
            raise KernelError("ssm_monitor_reset: %s" % _status_name(status))

    def _finish(self, call, status, out):
        if status != 0:
            raise KernelError("%s: %s" % (call, _status_name(status)))
        return Decision(out, self.cell)

    def step(self, persons, robot, *, human_ns, robot_ns, now_ns, confidence=None, valid=None, ids=None):
        """One step with robot keypoint positions: persons (P, n_human, 3), robot (n_robot, 3), metres in
        the robot frame; confidence and valid (P, n_human) default to 1 and measured; ids (P) the
        tracker's person ids, default 0 (untracked: no reachability bound)."""
        import numpy as np
        h = _human_input(self.cell, persons, confidence, valid, human_ns, ids)
        rob = np.asarray(robot, dtype=np.float64)
        nr = len(self.cell.robot_names)
        if rob.shape != (nr, 3):
            raise ValueError("robot: shape %s, expected (%d, 3): the cell's robot keypoints x (x, y, z)" % (
                rob.shape, nr))
        r = RobotInput()
        _k.ssm_robot_input_init(C.byref(r))
        r.n_keypoints = nr
        r.capture_ns = int(robot_ns)
        for j in range(nr):
            r.kp[j].x_m, r.kp[j].y_m, r.kp[j].z_m = rob[j]
        out = RawDecision()
        _k.ssm_decision_init(C.byref(out))
        status = _k.ssm_monitor_step(self._mon, C.byref(h), C.byref(r), int(now_ns), C.byref(out))
        return self._finish("ssm_monitor_step", status, out)

    def step_joints(self, persons, q, *, human_ns, joints_ns, now_ns, confidence=None, valid=None, ids=None):
        """One step with joint values (the cell's input_joint_names order); the kernel computes the robot
        keypoints by its forward kinematics."""
        h = _human_input(self.cell, persons, confidence, valid, human_ns, ids)
        j = self.cell.joint_input(q, joints_ns)
        out = RawDecision()
        _k.ssm_decision_init(C.byref(out))
        status = _k.ssm_monitor_step_joints(self._mon, C.byref(h), C.byref(j), int(now_ns), C.byref(out))
        return self._finish("ssm_monitor_step_joints", status, out)


# ------------------------------------------------------------ the safety channel (spec/channel.md)

HUMAN, JOINTS, DECISION = 1, 2, 3  # ssm_msg_kind
# The endpoints' ids of `ssm perceive`, `ssm monitor --listen` and `ssm robot` (spec/channel.md).
PERCEPTION_ID, MONITOR_ID, ROBOT_ID = 1, 2, 3
MSG_MAX_BYTES = S.MSG_MAX_BYTES  # the largest message (SSM_MSG_MAX_BYTES)


def fault_names(bits):
    """The channel fault names (ssm_chan_fault_name) of a mask of (1 << fault) bits."""
    return tuple(_k.ssm_chan_fault_name(b).decode() for b in range(32) if bits >> b & 1)


def _channel_config(kind, source_id, dest_id, n_items, max_delay_s, timeout_s, hold_s):
    cfg = S.ChannelConfig()
    _k.ssm_channel_config_init(C.byref(cfg))
    cfg.kind, cfg.source_id, cfg.dest_id, cfg.n_items = kind, source_id, dest_id, n_items
    cfg.max_delay_ns = int(round(max_delay_s * 1e9))
    cfg.timeout_ns = int(round(timeout_s * 1e9))
    cfg.hold_ns = int(round(hold_s * 1e9))
    return cfg


class ChannelSender:
    """One stream's sender (ssm_channel_tx): the kernel encodes each message (header, sequence
    number, times, payload, CRC-32C). Only JOINTS messages are sent from Python."""

    def __init__(self, kind, source_id, dest_id, n_items, *, max_delay_s, timeout_s):
        self._tx = S.ChannelTx()
        err = S.ConfigError()
        _k.ssm_config_error_init(C.byref(err))
        cfg = _channel_config(kind, source_id, dest_id, n_items, max_delay_s, timeout_s, 0.0)
        status = _k.ssm_channel_tx_init(C.byref(self._tx), C.byref(cfg), C.byref(err))
        if status != 0:
            raise KernelError("ssm_channel_tx_init: %s: %s" % (_status_name(status), _config_error_text(err)))
        self._buf = (C.c_uint8 * S.MSG_MAX_BYTES)()

    def send_joints(self, joints, send_ns):
        """The datagram of a JOINTS message: joints is a JointInput (Cell.joint_input), its capture time
        the message's."""
        n = C.c_size_t(0)
        status = _k.ssm_channel_send_joints(C.byref(self._tx), C.byref(joints), int(send_ns), self._buf,
                                            S.MSG_MAX_BYTES, C.byref(n))
        if status != 0:
            raise KernelError("ssm_channel_send_joints: %s" % _status_name(status))
        return bytes(self._buf[:n.value])


class ChannelReceiver:
    """One stream's receiver (ssm_channel_rx): every datagram goes through the kernel's receiving
    check; decision() is the kernel's robot side (ssm_channel_decision)."""

    def __init__(self, kind, source_id, dest_id, n_items, *, max_delay_s, timeout_s, hold_s=0.0, now_ns):
        self._rx = S.ChannelRx()
        err = S.ConfigError()
        _k.ssm_config_error_init(C.byref(err))
        cfg = _channel_config(kind, source_id, dest_id, n_items, max_delay_s, timeout_s, hold_s)
        status = _k.ssm_channel_rx_init(C.byref(self._rx), C.byref(cfg), int(now_ns), C.byref(err))
        if status != 0:
            raise KernelError("ssm_channel_rx_init: %s: %s" % (_status_name(status), _config_error_text(err)))

    def receive(self, datagram, now_ns):
        """The check of one datagram at now_ns: None when accepted, else the fault's name."""
        data = (C.c_uint8 * max(1, len(datagram))).from_buffer_copy(datagram or b"\0")
        fault = C.c_uint32(0)
        status = _k.ssm_channel_receive(C.byref(self._rx), data, len(datagram), int(now_ns), C.byref(fault))
        if status != 0:
            raise KernelError("ssm_channel_receive: %s" % _status_name(status))
        return None if fault.value == 0 else _k.ssm_chan_fault_name(fault.value).decode()

    def counts(self):
        """Receives per result name ("OK" = accepted; TIMEOUT = timeouts found)."""
        return {_k.ssm_chan_fault_name(i).decode(): self._rx.count[i] for i in range(S.CHAN_FAULT_COUNT)}

    def decision(self, now_ns, cell):
        """(Decision, fault names taken): the last accepted decision while it is fresh and the hold since
        the last fault has passed, else STOP with the CHANNEL fault."""
        out = RawDecision()
        _k.ssm_decision_init(C.byref(out))
        faults = C.c_uint32(0)
        status = _k.ssm_channel_decision(C.byref(self._rx), int(now_ns), C.byref(out), C.byref(faults))
        if status != 0:
            raise KernelError("ssm_channel_decision: %s" % _status_name(status))
        return Decision(out, cell), fault_names(faults.value)
