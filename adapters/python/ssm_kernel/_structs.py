# ctypes mirrors of the structs of kernel/include/ssm/ssm.h, field for field.
# Their sizes are checked against the library's own at import (each
# initialiser writes sizeof(struct) into struct_size; see _check_layout).
# SPDX-License-Identifier: Apache-2.0
import ctypes as C

MAX_HUMAN_TYPES = 32
MAX_ROBOT_KEYPOINTS = 64
MAX_PERSONS = 8
MAX_PAIR_OFFSETS = 64
MAX_LIMBS = 64
MAX_JOINTS = 16
MAX_SPEED_LEVELS = 65
SPEED_DIRECTIONS = 8
NO_INDEX = 0xFFFFFFFF


class PairOffset(C.Structure):
    _fields_ = [("human", C.c_uint32), ("robot", C.c_uint32), ("extra_m", C.c_double)]


class Limb(C.Structure):
    _fields_ = [("a", C.c_uint32), ("b", C.c_uint32), ("max_length_m", C.c_double)]


class Config(C.Structure):
    _fields_ = [
        ("struct_size", C.c_uint32), ("abi_version", C.c_uint32),
        ("n_human", C.c_uint32), ("n_robot", C.c_uint32),
        ("h_s_m", C.c_double * MAX_HUMAN_TYPES), ("h_compen_m", C.c_double * MAX_HUMAN_TYPES),
        ("r_s_m", C.c_double * MAX_ROBOT_KEYPOINTS), ("r_compen_m", C.c_double * MAX_ROBOT_KEYPOINTS),
        ("s_p_m", C.c_double), ("s_p_red_m", C.c_double), ("hysteresis_m", C.c_double),
        ("hold_s", C.c_double), ("max_human_age_s", C.c_double), ("max_robot_age_s", C.c_double),
        ("min_confidence", C.c_double),
        ("restart", C.c_uint32), ("missing_policy", C.c_uint32),
        ("n_pair_offsets", C.c_uint32), ("n_limbs", C.c_uint32),
        ("pair_offsets", PairOffset * MAX_PAIR_OFFSETS), ("limbs", Limb * MAX_LIMBS),
        ("speed_policy", C.c_uint32), ("n_speed_levels", C.c_uint32),
        ("min_speed_fraction", C.c_double), ("speed_s_p_m", C.c_double * MAX_SPEED_LEVELS),
        ("reach_speed_m_s", C.c_double), ("reach_gap_s", C.c_double),
        ("directed_speed", C.c_uint32), ("reserved_dir", C.c_uint32), ("speed_v_r_m_s", C.c_double),
        ("speed_s_p_dir_m", (C.c_double * MAX_SPEED_LEVELS) * SPEED_DIRECTIONS),
    ]


class ConfigError(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("field", C.c_uint32), ("index", C.c_uint32),
                ("reason", C.c_uint32), ("value", C.c_double)]


class Vec3(C.Structure):
    _fields_ = [("x_m", C.c_double), ("y_m", C.c_double), ("z_m", C.c_double)]


class HumanKeypoint(C.Structure):
    _fields_ = [("p", Vec3), ("confidence", C.c_double), ("valid", C.c_uint32), ("reserved", C.c_uint32)]


class Person(C.Structure):
    _fields_ = [("kp", HumanKeypoint * MAX_HUMAN_TYPES), ("id", C.c_uint32), ("reserved", C.c_uint32)]


class HumanInput(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("n_persons", C.c_uint32), ("capture_ns", C.c_int64),
                ("persons", Person * MAX_PERSONS)]


class RobotInput(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("n_keypoints", C.c_uint32), ("capture_ns", C.c_int64),
                ("kp", Vec3 * MAX_ROBOT_KEYPOINTS), ("has_velocity", C.c_uint32), ("reserved", C.c_uint32),
                ("v", Vec3 * MAX_ROBOT_KEYPOINTS)]


class PairRef(C.Structure):
    _fields_ = [("person", C.c_uint32), ("human", C.c_uint32), ("robot", C.c_uint32), ("reserved", C.c_uint32)]


class Decision(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("mode", C.c_uint32), ("raw_mode", C.c_uint32),
                ("faults", C.c_uint32), ("flags", C.c_uint32), ("has_pair", C.c_uint32),
                ("speed_fraction", C.c_double), ("pair", PairRef), ("distance_m", C.c_double),
                ("threshold_m", C.c_double), ("margin_m", C.c_double)]


class Joint(C.Structure):
    _fields_ = [("parent", C.c_uint32), ("type", C.c_uint32), ("origin_rot", C.c_double * 9),
                ("origin_xyz_m", C.c_double * 3), ("axis", C.c_double * 3),
                ("lower", C.c_double), ("upper", C.c_double)]


class ChainKeypoint(C.Structure):
    _fields_ = [("joint", C.c_uint32), ("reserved", C.c_uint32), ("offset_m", C.c_double * 3)]


class Chain(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("n_joints", C.c_uint32), ("n_keypoints", C.c_uint32),
                ("reserved", C.c_uint32), ("base_rot", C.c_double * 9), ("base_xyz_m", C.c_double * 3),
                ("joints", Joint * MAX_JOINTS), ("keypoints", ChainKeypoint * MAX_ROBOT_KEYPOINTS)]


class JointInput(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("n_joints", C.c_uint32), ("capture_ns", C.c_int64),
                ("q", C.c_double * MAX_JOINTS)]


CHAN_FAULT_COUNT = 11
MSG_MAX_BYTES = 10364


class ChannelConfig(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("kind", C.c_uint32), ("source_id", C.c_uint32),
                ("dest_id", C.c_uint32), ("n_items", C.c_uint32), ("reserved", C.c_uint32),
                ("max_delay_ns", C.c_int64), ("timeout_ns", C.c_int64), ("hold_ns", C.c_int64)]


class ChannelTx(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("magic", C.c_uint32), ("cfg", ChannelConfig),
                ("next_seq", C.c_uint64)]


class ChannelPayload(C.Union):
    _fields_ = [("human", HumanInput), ("joints", JointInput), ("decision", Decision)]


class ChannelRx(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("magic", C.c_uint32), ("cfg", ChannelConfig),
                ("last_seq", C.c_uint64), ("last_send_ns", C.c_int64), ("last_valid_ns", C.c_int64),
                ("last_fault_ns", C.c_int64), ("have_seq", C.c_uint32), ("have_valid", C.c_uint32),
                ("pending", C.c_uint32), ("last_fault", C.c_uint32), ("count", C.c_uint64 * CHAN_FAULT_COUNT),
                ("last", ChannelPayload)]
