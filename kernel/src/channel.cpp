// The safety channel's sending and receiving side (spec/channel.md): the
// message format, CRC-32C, and the receiving check that turns a corrupt,
// lost, repeated, reordered, late or misdirected message into STOP. No heap,
// no I/O, loops bounded by SSM_MSG_MAX_BYTES and the capacities.
// Implements: REQ-CHN-001, REQ-CHN-002, REQ-CHN-003, REQ-CHN-004, REQ-CHN-005, REQ-CHN-006,
// REQ-CHN-007, REQ-CHN-008
// SPDX-License-Identifier: Apache-2.0
#include "internal.hpp"

namespace ssm {
namespace detail {
namespace {

constexpr uint32_t kTxMagic = 0x53535458u;  // "SSTX"
constexpr uint32_t kRxMagic = 0x53535258u;  // "SSRX"
constexpr size_t kHeader = SSM_MSG_HEADER_BYTES;
constexpr size_t kMinBytes = SSM_MSG_HEADER_BYTES + SSM_MSG_CRC_BYTES;
constexpr size_t kPersonBytes = 8u;  // id, reserved
constexpr size_t kKp = SSM_MSG_HUMAN_KEYPOINT_BYTES;
constexpr int64_t kMaxDelayNs = 10000000000;  // SSM_CHANNEL_MAX_DELAY_S
constexpr int64_t kMaxHoldNs = 60000000000;   // SSM_MAX_HOLD_S
static_assert(kHeader + 8u + SSM_MAX_PERSONS * (kPersonBytes + SSM_MAX_HUMAN_TYPES * kKp) +
                      SSM_MSG_CRC_BYTES ==
                  SSM_MSG_MAX_BYTES,
              "SSM_MSG_MAX_BYTES is the largest HUMAN message");

// CRC-32C, reflected polynomial 0x82F63B78, one byte per step
// (tests/unit/test_channel.cpp recomputes every entry bit by bit).
const uint32_t kCrcTable[256] = {
    0x00000000u, 0xF26B8303u, 0xE13B70F7u, 0x1350F3F4u, 0xC79A971Fu, 0x35F1141Cu, 0x26A1E7E8u,
    0xD4CA64EBu, 0x8AD958CFu, 0x78B2DBCCu, 0x6BE22838u, 0x9989AB3Bu, 0x4D43CFD0u, 0xBF284CD3u,
    0xAC78BF27u, 0x5E133C24u, 0x105EC76Fu, 0xE235446Cu, 0xF165B798u, 0x030E349Bu, 0xD7C45070u,
    0x25AFD373u, 0x36FF2087u, 0xC494A384u, 0x9A879FA0u, 0x68EC1CA3u, 0x7BBCEF57u, 0x89D76C54u,
    0x5D1D08BFu, 0xAF768BBCu, 0xBC267848u, 0x4E4DFB4Bu, 0x20BD8EDEu, 0xD2D60DDDu, 0xC186FE29u,
    0x33ED7D2Au, 0xE72719C1u, 0x154C9AC2u, 0x061C6936u, 0xF477EA35u, 0xAA64D611u, 0x580F5512u,
    0x4B5FA6E6u, 0xB93425E5u, 0x6DFE410Eu, 0x9F95C20Du, 0x8CC531F9u, 0x7EAEB2FAu, 0x30E349B1u,
    0xC288CAB2u, 0xD1D83946u, 0x23B3BA45u, 0xF779DEAEu, 0x05125DADu, 0x1642AE59u, 0xE4292D5Au,
    0xBA3A117Eu, 0x4851927Du, 0x5B016189u, 0xA96AE28Au, 0x7DA08661u, 0x8FCB0562u, 0x9C9BF696u,
    0x6EF07595u, 0x417B1DBCu, 0xB3109EBFu, 0xA0406D4Bu, 0x522BEE48u, 0x86E18AA3u, 0x748A09A0u,
    0x67DAFA54u, 0x95B17957u, 0xCBA24573u, 0x39C9C670u, 0x2A993584u, 0xD8F2B687u, 0x0C38D26Cu,
    0xFE53516Fu, 0xED03A29Bu, 0x1F682198u, 0x5125DAD3u, 0xA34E59D0u, 0xB01EAA24u, 0x42752927u,
    0x96BF4DCCu, 0x64D4CECFu, 0x77843D3Bu, 0x85EFBE38u, 0xDBFC821Cu, 0x2997011Fu, 0x3AC7F2EBu,
    0xC8AC71E8u, 0x1C661503u, 0xEE0D9600u, 0xFD5D65F4u, 0x0F36E6F7u, 0x61C69362u, 0x93AD1061u,
    0x80FDE395u, 0x72966096u, 0xA65C047Du, 0x5437877Eu, 0x4767748Au, 0xB50CF789u, 0xEB1FCBADu,
    0x197448AEu, 0x0A24BB5Au, 0xF84F3859u, 0x2C855CB2u, 0xDEEEDFB1u, 0xCDBE2C45u, 0x3FD5AF46u,
    0x7198540Du, 0x83F3D70Eu, 0x90A324FAu, 0x62C8A7F9u, 0xB602C312u, 0x44694011u, 0x5739B3E5u,
    0xA55230E6u, 0xFB410CC2u, 0x092A8FC1u, 0x1A7A7C35u, 0xE811FF36u, 0x3CDB9BDDu, 0xCEB018DEu,
    0xDDE0EB2Au, 0x2F8B6829u, 0x82F63B78u, 0x709DB87Bu, 0x63CD4B8Fu, 0x91A6C88Cu, 0x456CAC67u,
    0xB7072F64u, 0xA457DC90u, 0x563C5F93u, 0x082F63B7u, 0xFA44E0B4u, 0xE9141340u, 0x1B7F9043u,
    0xCFB5F4A8u, 0x3DDE77ABu, 0x2E8E845Fu, 0xDCE5075Cu, 0x92A8FC17u, 0x60C37F14u, 0x73938CE0u,
    0x81F80FE3u, 0x55326B08u, 0xA759E80Bu, 0xB4091BFFu, 0x466298FCu, 0x1871A4D8u, 0xEA1A27DBu,
    0xF94AD42Fu, 0x0B21572Cu, 0xDFEB33C7u, 0x2D80B0C4u, 0x3ED04330u, 0xCCBBC033u, 0xA24BB5A6u,
    0x502036A5u, 0x4370C551u, 0xB11B4652u, 0x65D122B9u, 0x97BAA1BAu, 0x84EA524Eu, 0x7681D14Du,
    0x2892ED69u, 0xDAF96E6Au, 0xC9A99D9Eu, 0x3BC21E9Du, 0xEF087A76u, 0x1D63F975u, 0x0E330A81u,
    0xFC588982u, 0xB21572C9u, 0x407EF1CAu, 0x532E023Eu, 0xA145813Du, 0x758FE5D6u, 0x87E466D5u,
    0x94B49521u, 0x66DF1622u, 0x38CC2A06u, 0xCAA7A905u, 0xD9F75AF1u, 0x2B9CD9F2u, 0xFF56BD19u,
    0x0D3D3E1Au, 0x1E6DCDEEu, 0xEC064EEDu, 0xC38D26C4u, 0x31E6A5C7u, 0x22B65633u, 0xD0DDD530u,
    0x0417B1DBu, 0xF67C32D8u, 0xE52CC12Cu, 0x1747422Fu, 0x49547E0Bu, 0xBB3FFD08u, 0xA86F0EFCu,
    0x5A048DFFu, 0x8ECEE914u, 0x7CA56A17u, 0x6FF599E3u, 0x9D9E1AE0u, 0xD3D3E1ABu, 0x21B862A8u,
    0x32E8915Cu, 0xC083125Fu, 0x144976B4u, 0xE622F5B7u, 0xF5720643u, 0x07198540u, 0x590AB964u,
    0xAB613A67u, 0xB831C993u, 0x4A5A4A90u, 0x9E902E7Bu, 0x6CFBAD78u, 0x7FAB5E8Cu, 0x8DC0DD8Fu,
    0xE330A81Au, 0x115B2B19u, 0x020BD8EDu, 0xF0605BEEu, 0x24AA3F05u, 0xD6C1BC06u, 0xC5914FF2u,
    0x37FACCF1u, 0x69E9F0D5u, 0x9B8273D6u, 0x88D28022u, 0x7AB90321u, 0xAE7367CAu, 0x5C18E4C9u,
    0x4F48173Du, 0xBD23943Eu, 0xF36E6F75u, 0x0105EC76u, 0x12551F82u, 0xE03E9C81u, 0x34F4F86Au,
    0xC69F7B69u, 0xD5CF889Du, 0x27A40B9Eu, 0x79B737BAu, 0x8BDCB4B9u, 0x988C474Du, 0x6AE7C44Eu,
    0xBE2DA0A5u, 0x4C4623A6u, 0x5F16D052u, 0xAD7D5351u};

// Little-endian fields, byte by byte (no alignment or host-order assumption).
void put_u16(uint8_t* p, uint32_t v) {
    p[0] = static_cast<uint8_t>(v & 0xFFu);
    p[1] = static_cast<uint8_t>((v >> 8) & 0xFFu);
}
void put_u32(uint8_t* p, uint32_t v) {
    put_u16(p, v & 0xFFFFu);
    put_u16(p + 2, v >> 16);
}
void put_u64(uint8_t* p, uint64_t v) {
    put_u32(p, static_cast<uint32_t>(v & 0xFFFFFFFFu));
    put_u32(p + 4, static_cast<uint32_t>(v >> 32));
}
void put_f64(uint8_t* p, double v) { put_u64(p, bits_of(v)); }
uint32_t get_u16(const uint8_t* p) {
    return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8);
}
uint32_t get_u32(const uint8_t* p) { return get_u16(p) | (get_u16(p + 2) << 16); }
uint64_t get_u64(const uint8_t* p) {
    return static_cast<uint64_t>(get_u32(p)) | (static_cast<uint64_t>(get_u32(p + 4)) << 32);
}
double get_f64(const uint8_t* p) {
    const uint64_t b = get_u64(p);
    double v = 0.0;
    __builtin_memcpy(&v, &b, sizeof v);
    return v;
}
int64_t get_i64(const uint8_t* p) {
    const uint64_t b = get_u64(p);
    int64_t v = 0;
    __builtin_memcpy(&v, &b, sizeof v);
    return v;
}
uint64_t u64_of(int64_t v) { return static_cast<uint64_t>(v); }
// Writes a result through a caller's pointer (checked non-NULL before).
template <class T>
void set_out(T* out, T v) {
    *out = v;
}

uint32_t crc_of(const uint8_t* data, size_t len) {
    uint32_t c = 0xFFFFFFFFu;
    for (size_t k = 0; k < len; ++k) {
        c = kCrcTable[(c ^ data[k]) & 0xFFu] ^ (c >> 8);
    }
    return c ^ 0xFFFFFFFFu;
}

// Payload length of a message of this kind and count(s).
size_t human_bytes(uint32_t n_persons, uint32_t n_types) {
    return 8u +
           static_cast<size_t>(n_persons) * (kPersonBytes + static_cast<size_t>(n_types) * kKp);
}
size_t joint_bytes(uint32_t n_joints) { return 8u + 8u * static_cast<size_t>(n_joints); }

// REQ-CHN-004: a valid endpoint configuration, or the first bad field.
bool channel_field_ok(const ssm_channel_config& c, ssm_config_error* err) {
    const uint32_t cap[SSM_MSG_KIND_COUNT] = {0u, SSM_MAX_HUMAN_TYPES, SSM_MAX_JOINTS, 0u};
    if (c.kind < SSM_MSG_HUMAN || c.kind >= SSM_MSG_KIND_COUNT) {
        write_error(err, SSM_FIELD_CHANNEL_KIND, SSM_NO_INDEX, SSM_REASON_BAD_ENUM, c.kind);
    } else if (c.source_id == 0u) {
        write_error(err, SSM_FIELD_CHANNEL_SOURCE, SSM_NO_INDEX, SSM_REASON_NOT_POSITIVE, 0.0);
    } else if (c.dest_id == 0u || c.dest_id == c.source_id) {
        const ssm_reason why = c.dest_id == 0u ? SSM_REASON_NOT_POSITIVE : SSM_REASON_DUPLICATE;
        write_error(err, SSM_FIELD_CHANNEL_DESTINATION, SSM_NO_INDEX, why, c.dest_id);
    } else if (c.kind == SSM_MSG_DECISION ? c.n_items != 0u
                                          : (c.n_items == 0u || c.n_items > cap[c.kind])) {
        const ssm_reason why =
            c.kind == SSM_MSG_DECISION
                ? SSM_REASON_NOT_ZERO
                : (c.n_items == 0u ? SSM_REASON_ZERO_COUNT : SSM_REASON_OVER_CAPACITY);
        write_error(err, SSM_FIELD_CHANNEL_N_ITEMS, SSM_NO_INDEX, why, c.n_items);
    } else if (c.reserved != 0u) {
        write_error(err, SSM_FIELD_CHANNEL_STRUCT_SIZE, SSM_NO_INDEX, SSM_REASON_NOT_ZERO,
                    c.reserved);
    } else {
        return true;
    }
    return false;
}
bool channel_time_ok(const ssm_channel_config& c, ssm_config_error* err) {
    const int64_t t[3] = {c.max_delay_ns, c.timeout_ns, c.hold_ns};
    const ssm_field f[3] = {SSM_FIELD_CHANNEL_MAX_DELAY, SSM_FIELD_CHANNEL_TIMEOUT,
                            SSM_FIELD_CHANNEL_HOLD};
    for (uint32_t k = 0; k < 3u; ++k) {
        const bool hold = k == 2u;
        const int64_t lim = hold ? kMaxHoldNs : kMaxDelayNs;
        ssm_reason why = SSM_REASON_NONE;
        if (hold && c.kind != SSM_MSG_DECISION && t[k] != 0) {
            why = SSM_REASON_NOT_ZERO;
        } else if (hold ? t[k] < 0 : t[k] <= 0) {
            why = hold ? SSM_REASON_NEGATIVE : SSM_REASON_NOT_POSITIVE;
        } else if (t[k] > lim) {
            why = SSM_REASON_TOO_LARGE;
        }
        if (why != SSM_REASON_NONE) {
            write_error(err, f[k], SSM_NO_INDEX, why, static_cast<double>(t[k]));
            return false;
        }
    }
    return true;
}
ssm_status check_channel_config(const ssm_channel_config* c, ssm_config_error* err) {
    if (!reset_error(err)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (c == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    if (c->struct_size != sizeof(ssm_channel_config)) {
        write_error(err, SSM_FIELD_CHANNEL_STRUCT_SIZE, SSM_NO_INDEX, SSM_REASON_MISMATCH,
                    c->struct_size);
        return SSM_ERR_STRUCT_SIZE;
    }
    return channel_field_ok(*c, err) && channel_time_ok(*c, err) ? SSM_OK : SSM_ERR_INVALID_CONFIG;
}

// The sender's checks shared by every kind; the header and CRC around a
// payload already written at buf + kHeader.
ssm_status tx_ready(const ssm_channel_tx* tx, const void* payload, uint32_t kind,
                    const uint8_t* buf, const size_t* len) {
    if (tx == nullptr || payload == nullptr || buf == nullptr || len == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    if (tx->struct_size != sizeof(ssm_channel_tx)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (tx->magic != kTxMagic) {
        return SSM_ERR_NOT_INITIALIZED;
    }
    return tx->cfg.kind == kind ? SSM_OK : SSM_ERR_WRONG_KIND;
}
void seal(ssm_channel_tx& tx, int64_t capture_ns, int64_t send_ns, size_t payload, uint8_t* buf,
          size_t* len) {
    put_u32(buf, SSM_MSG_MAGIC);
    put_u16(buf + 4, SSM_MSG_VERSION);
    put_u16(buf + 6, tx.cfg.kind);
    put_u32(buf + 8, tx.cfg.source_id);
    put_u32(buf + 12, tx.cfg.dest_id);
    put_u64(buf + 16, tx.next_seq);
    put_u64(buf + 24, u64_of(capture_ns));
    put_u64(buf + 32, u64_of(send_ns));
    put_u32(buf + 40, static_cast<uint32_t>(payload));
    put_u32(buf + 44, 0u);
    const size_t body = kHeader + payload;
    put_u32(buf + body, crc_of(buf, body));
    set_out(len, body + SSM_MSG_CRC_BYTES);
    tx.next_seq += 1u;
}

void write_human(const ssm_human_input& h, uint32_t nt, uint8_t* p) {
    put_u32(p, h.n_persons);
    put_u32(p + 4, nt);
    p += 8;
    for (uint32_t q = 0; q < h.n_persons; ++q) {
        put_u32(p, h.persons[q].id);
        put_u32(p + 4, 0u);
        p += kPersonBytes;
        for (uint32_t i = 0; i < nt; ++i) {
            const ssm_human_keypoint& k = h.persons[q].kp[i];
            put_f64(p, k.p.x_m);
            put_f64(p + 8, k.p.y_m);
            put_f64(p + 16, k.p.z_m);
            put_f64(p + 24, k.confidence);
            put_u32(p + 32, k.valid);
            put_u32(p + 36, 0u);
            p += kKp;
        }
    }
}
void write_decision(const ssm_decision& d, uint8_t* p) {
    const uint32_t w[6] = {d.mode, d.raw_mode, d.faults, d.flags, d.has_pair, 0u};
    for (uint32_t k = 0; k < 6u; ++k) {
        put_u32(p + 4u * static_cast<size_t>(k), w[k]);
    }
    put_f64(p + 24, d.speed_fraction);
    put_u32(p + 32, d.pair.person);
    put_u32(p + 36, d.pair.human);
    put_u32(p + 40, d.pair.robot);
    put_u32(p + 44, 0u);
    put_f64(p + 48, d.distance_m);
    put_f64(p + 56, d.threshold_m);
    put_f64(p + 64, d.margin_m);
}

// The payload checks of a genuine header (REQ-CHN-005): counts against the
// endpoint and the length, reserved fields zero. Nothing is written, so a
// refused payload leaves the last accepted one as it was.
uint32_t payload_fault(const ssm_channel_rx& rx, const uint8_t* p, size_t n) {
    const uint32_t ni = rx.cfg.n_items;
    if (rx.cfg.kind == SSM_MSG_DECISION) {
        if (n != SSM_MSG_DECISION_BYTES) {
            return SSM_CHAN_WRONG_LENGTH;
        }
        return (get_u32(p + 20) | get_u32(p + 44)) == 0u ? SSM_CHAN_OK : SSM_CHAN_CORRUPT;
    }
    if (rx.cfg.kind == SSM_MSG_JOINTS) {
        if (n < 8u || get_u32(p) != ni || n != joint_bytes(ni)) {
            return SSM_CHAN_WRONG_LENGTH;
        }
        return get_u32(p + 4) == 0u ? SSM_CHAN_OK : SSM_CHAN_CORRUPT;
    }
    const uint32_t np = n < 8u ? 0u : get_u32(p);
    if (n < 8u || np > SSM_MAX_PERSONS || get_u32(p + 4) != ni || n != human_bytes(np, ni)) {
        return SSM_CHAN_WRONG_LENGTH;
    }
    uint32_t reserved = 0u;
    const uint8_t* q = p + 8;
    for (uint32_t s = 0; s < np; ++s) {
        reserved |= get_u32(q + 4);
        q += kPersonBytes;
        for (uint32_t i = 0; i < ni; ++i) {
            reserved |= get_u32(q + 36);
            q += kKp;
        }
    }
    return reserved == 0u ? SSM_CHAN_OK : SSM_CHAN_CORRUPT;
}

void read_human(uint32_t nt, const uint8_t* p, int64_t capture_ns, ssm_human_input& h) {
    ssm_human_input_init(&h);
    h.n_persons = get_u32(p);
    h.capture_ns = capture_ns;
    const uint8_t* q = p + 8;
    for (uint32_t s = 0; s < h.n_persons; ++s) {
        h.persons[s].id = get_u32(q);
        q += kPersonBytes;
        for (uint32_t i = 0; i < nt; ++i) {
            ssm_human_keypoint& k = h.persons[s].kp[i];
            k.p = ssm_vec3{get_f64(q), get_f64(q + 8), get_f64(q + 16)};
            k.confidence = get_f64(q + 24);
            k.valid = get_u32(q + 32);
            q += kKp;
        }
    }
}
void read_joints(uint32_t nj, const uint8_t* p, int64_t capture_ns, ssm_joint_input& j) {
    ssm_joint_input_init(&j);
    j.n_joints = nj;
    j.capture_ns = capture_ns;
    for (uint32_t k = 0; k < nj; ++k) {
        j.q[k] = get_f64(p + 8u + 8u * static_cast<size_t>(k));
    }
}
void read_decision(const uint8_t* p, ssm_decision& d) {
    ssm_decision_init(&d);
    d.mode = get_u32(p);
    d.raw_mode = get_u32(p + 4);
    d.faults = get_u32(p + 8);
    d.flags = get_u32(p + 12);
    d.has_pair = get_u32(p + 16);
    d.speed_fraction = get_f64(p + 24);
    d.pair.person = get_u32(p + 32);
    d.pair.human = get_u32(p + 36);
    d.pair.robot = get_u32(p + 40);
    d.distance_m = get_f64(p + 48);
    d.threshold_m = get_f64(p + 56);
    d.margin_m = get_f64(p + 64);
}
void read_payload(ssm_channel_rx& rx, const uint8_t* m) {
    const uint8_t* p = m + kHeader;
    const int64_t capture = get_i64(m + 24);
    if (rx.cfg.kind == SSM_MSG_HUMAN) {
        read_human(rx.cfg.n_items, p, capture, rx.last.human);
    } else if (rx.cfg.kind == SSM_MSG_JOINTS) {
        read_joints(rx.cfg.n_items, p, capture, rx.last.joints);
    } else {
        read_decision(p, rx.last.decision);
    }
}

// The header checks, in this order (spec/channel.md): length, CRC, format,
// length field, kind, source, destination.
uint32_t check_header(const ssm_channel_rx& rx, const uint8_t* m, size_t len) {
    if (len < kMinBytes || len > SSM_MSG_MAX_BYTES) {
        return SSM_CHAN_WRONG_LENGTH;
    }
    const size_t body = len - SSM_MSG_CRC_BYTES;
    if (crc_of(m, body) != get_u32(m + body)) {
        return SSM_CHAN_CORRUPT;
    }
    if (get_u32(m) != SSM_MSG_MAGIC || get_u16(m + 4) != SSM_MSG_VERSION || get_u32(m + 44) != 0u) {
        return SSM_CHAN_CORRUPT;
    }
    if (get_u32(m + 40) != body - kHeader) {
        return SSM_CHAN_WRONG_LENGTH;
    }
    if (get_u16(m + 6) != rx.cfg.kind) {
        return SSM_CHAN_WRONG_KIND;
    }
    if (get_u32(m + 8) != rx.cfg.source_id) {
        return SSM_CHAN_WRONG_SOURCE;
    }
    return get_u32(m + 12) == rx.cfg.dest_id ? SSM_CHAN_OK : SSM_CHAN_WRONG_DESTINATION;
}

// Sequence and time (REQ-CHN-005): a newer genuine header moves the
// sequence on even when it reports LOST or STALE, an older one never.
uint32_t check_order(ssm_channel_rx& rx, const uint8_t* m, int64_t now) {
    const uint64_t seq = get_u64(m + 16);
    const int64_t capture = get_i64(m + 24);
    const int64_t send = get_i64(m + 32);
    bool lost = false;
    if (rx.have_seq != 0u) {
        if (seq == rx.last_seq) {
            return SSM_CHAN_REPEATED;
        }
        if (seq < rx.last_seq || send < rx.last_send_ns) {
            return SSM_CHAN_REORDERED;
        }
        lost = seq != rx.last_seq + 1u;
    }
    rx.have_seq = 1u;
    rx.last_seq = seq;
    rx.last_send_ns = send;
    if (lost) {
        return SSM_CHAN_LOST;
    }
    if (send > now || u64_of(now) - u64_of(send) > u64_of(rx.cfg.max_delay_ns) || capture > send) {
        return SSM_CHAN_STALE;
    }
    return SSM_CHAN_OK;
}

// The pending faults at now, TIMEOUT included; cleared (REQ-CHN-006).
uint32_t take(ssm_channel_rx& rx, int64_t now) {
    if (now < rx.last_valid_ns ||
        u64_of(now) - u64_of(rx.last_valid_ns) > u64_of(rx.cfg.timeout_ns)) {
        rx.pending |= 1u << SSM_CHAN_TIMEOUT;
        rx.count[SSM_CHAN_TIMEOUT] += 1u;
        rx.last_fault_ns = now;
    }
    const uint32_t f = rx.pending;
    rx.pending = 0u;
    return f;
}

}  // namespace
}  // namespace detail
}  // namespace ssm

using namespace ssm::detail;

extern "C" {

uint32_t ssm_crc32c(const uint8_t* data, size_t len) {
    return data == nullptr || len > SSM_MSG_MAX_BYTES ? 0u : crc_of(data, len);
}

void ssm_channel_config_init(ssm_channel_config* cfg) {
    if (cfg != nullptr) {
        __builtin_memset(cfg, 0, sizeof *cfg);
        cfg->struct_size = static_cast<uint32_t>(sizeof *cfg);
    }
}

ssm_status ssm_channel_tx_init(ssm_channel_tx* tx, const ssm_channel_config* cfg,
                               ssm_config_error* err) {
    if (tx == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    __builtin_memset(tx, 0, sizeof *tx);
    tx->struct_size = static_cast<uint32_t>(sizeof *tx);
    const ssm_status s = check_channel_config(cfg, err);
    if (s == SSM_OK) {
        tx->cfg = *cfg;
        tx->next_seq = 1u;
        tx->magic = kTxMagic;
    }
    return s;
}

ssm_status ssm_channel_rx_init(ssm_channel_rx* rx, const ssm_channel_config* cfg, int64_t now_ns,
                               ssm_config_error* err) {
    if (rx == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    __builtin_memset(rx, 0, sizeof *rx);
    rx->struct_size = static_cast<uint32_t>(sizeof *rx);
    const ssm_status s = check_channel_config(cfg, err);
    if (s == SSM_OK) {
        rx->cfg = *cfg;
        rx->last_valid_ns = now_ns;
        rx->last_fault_ns = now_ns;  // the robot side's hold runs from the start too
        if (cfg->kind == SSM_MSG_HUMAN) {
            ssm_human_input_init(&rx->last.human);
        } else if (cfg->kind == SSM_MSG_JOINTS) {
            ssm_joint_input_init(&rx->last.joints);
        } else {
            ssm_decision_init(&rx->last.decision);
        }
        rx->magic = kRxMagic;
    }
    return s;
}

ssm_status ssm_channel_send_human(ssm_channel_tx* tx, const ssm_human_input* human, int64_t send_ns,
                                  uint8_t* buf, size_t capacity, size_t* len) {
    const ssm_status s = tx_ready(tx, human, SSM_MSG_HUMAN, buf, len);
    if (s != SSM_OK) {
        return s;
    }
    if (human->struct_size != sizeof(ssm_human_input)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (human->n_persons > SSM_MAX_PERSONS) {
        return SSM_ERR_BAD_INPUT;
    }
    const size_t payload = human_bytes(human->n_persons, tx->cfg.n_items);
    if (capacity < kMinBytes + payload) {
        return SSM_ERR_BUFFER_TOO_SMALL;
    }
    write_human(*human, tx->cfg.n_items, buf + kHeader);
    seal(*tx, human->capture_ns, send_ns, payload, buf, len);
    return SSM_OK;
}

ssm_status ssm_channel_send_joints(ssm_channel_tx* tx, const ssm_joint_input* joints,
                                   int64_t send_ns, uint8_t* buf, size_t capacity, size_t* len) {
    const ssm_status s = tx_ready(tx, joints, SSM_MSG_JOINTS, buf, len);
    if (s != SSM_OK) {
        return s;
    }
    if (joints->struct_size != sizeof(ssm_joint_input)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (joints->n_joints != tx->cfg.n_items) {
        return SSM_ERR_BAD_INPUT;
    }
    const size_t payload = joint_bytes(joints->n_joints);
    if (capacity < kMinBytes + payload) {
        return SSM_ERR_BUFFER_TOO_SMALL;
    }
    uint8_t* p = buf + kHeader;
    put_u32(p, joints->n_joints);
    put_u32(p + 4, 0u);
    for (uint32_t k = 0; k < joints->n_joints; ++k) {
        put_f64(p + 8u + 8u * static_cast<size_t>(k), joints->q[k]);
    }
    seal(*tx, joints->capture_ns, send_ns, payload, buf, len);
    return SSM_OK;
}

ssm_status ssm_channel_send_decision(ssm_channel_tx* tx, const ssm_decision* decision,
                                     int64_t capture_ns, int64_t send_ns, uint8_t* buf,
                                     size_t capacity, size_t* len) {
    const ssm_status s = tx_ready(tx, decision, SSM_MSG_DECISION, buf, len);
    if (s != SSM_OK) {
        return s;
    }
    if (decision->struct_size != sizeof(ssm_decision)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (capacity < kMinBytes + SSM_MSG_DECISION_BYTES) {
        return SSM_ERR_BUFFER_TOO_SMALL;
    }
    write_decision(*decision, buf + kHeader);
    seal(*tx, capture_ns, send_ns, SSM_MSG_DECISION_BYTES, buf, len);
    return SSM_OK;
}

ssm_status ssm_channel_receive(ssm_channel_rx* rx, const uint8_t* msg, size_t len, int64_t now_ns,
                               uint32_t* fault) {
    if (rx == nullptr || fault == nullptr || (msg == nullptr && len != 0u)) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    *fault = SSM_CHAN_CORRUPT;
    if (rx->struct_size != sizeof(ssm_channel_rx)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (rx->magic != kRxMagic) {
        return SSM_ERR_NOT_INITIALIZED;
    }
    uint32_t f = check_header(*rx, msg, len);
    if (f == SSM_CHAN_OK) {
        f = payload_fault(*rx, msg + kHeader, len - kMinBytes);
    }
    if (f == SSM_CHAN_OK) {
        f = check_order(*rx, msg, now_ns);
    }
    if (f == SSM_CHAN_OK) {
        read_payload(*rx, msg);
        rx->have_valid = 1u;
        rx->last_valid_ns = now_ns;
    } else {
        rx->pending |= 1u << f;
        rx->last_fault_ns = now_ns;
    }
    rx->count[f] += 1u;
    rx->last_fault = f;
    *fault = f;
    return SSM_OK;
}

ssm_status ssm_channel_take_faults(ssm_channel_rx* rx, int64_t now_ns, uint32_t* faults) {
    if (rx == nullptr || faults == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    set_out(faults, 1u << SSM_CHAN_TIMEOUT);
    if (rx->struct_size != sizeof(ssm_channel_rx)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (rx->magic != kRxMagic) {
        return SSM_ERR_NOT_INITIALIZED;
    }
    *faults = take(*rx, now_ns);
    return SSM_OK;
}

// Implements: REQ-CHN-007
ssm_status ssm_monitor_step_channel(ssm_monitor* mon, ssm_channel_rx* human_rx,
                                    ssm_channel_rx* robot_rx, int64_t now_ns, ssm_decision* out,
                                    uint32_t* human_faults, uint32_t* robot_faults) {
    write_stop(out);
    if (mon == nullptr || human_rx == nullptr || robot_rx == nullptr || out == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    if (mon->struct_size != sizeof(ssm_monitor) || out->struct_size != sizeof(ssm_decision) ||
        human_rx->struct_size != sizeof(ssm_channel_rx) ||
        robot_rx->struct_size != sizeof(ssm_channel_rx)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (mon->magic != kMonitorMagic || human_rx->magic != kRxMagic || robot_rx->magic != kRxMagic) {
        return SSM_ERR_NOT_INITIALIZED;
    }
    if (mon->has_chain != 1u) {
        return SSM_ERR_NO_CHAIN;
    }
    if (human_rx->cfg.kind != SSM_MSG_HUMAN || robot_rx->cfg.kind != SSM_MSG_JOINTS ||
        human_rx->cfg.n_items != mon->cfg.n_human || robot_rx->cfg.n_items != mon->chain.n_joints) {
        return SSM_ERR_WRONG_KIND;
    }
    const uint32_t hf = take(*human_rx, now_ns);
    const uint32_t rf = take(*robot_rx, now_ns);
    if (human_faults != nullptr) {
        *human_faults = hf;
    }
    if (robot_faults != nullptr) {
        *robot_faults = rf;
    }
    const bool bad = (hf | rf) != 0u || human_rx->have_valid == 0u || robot_rx->have_valid == 0u;
    step_joints_impl(*mon, human_rx->last.human, robot_rx->last.joints, now_ns,
                     bad ? SSM_FAULT_CHANNEL : 0u, *out);
    return SSM_OK;
}

// Implements: REQ-CHN-008
ssm_status ssm_channel_decision(ssm_channel_rx* rx, int64_t now_ns, ssm_decision* out,
                                uint32_t* faults) {
    write_stop(out);
    if (rx == nullptr || out == nullptr) {
        return SSM_ERR_NULL_ARGUMENT;
    }
    if (rx->struct_size != sizeof(ssm_channel_rx) || out->struct_size != sizeof(ssm_decision)) {
        return SSM_ERR_STRUCT_SIZE;
    }
    if (rx->magic != kRxMagic) {
        return SSM_ERR_NOT_INITIALIZED;
    }
    if (rx->cfg.kind != SSM_MSG_DECISION) {
        return SSM_ERR_WRONG_KIND;
    }
    const uint32_t f = take(*rx, now_ns);
    if (faults != nullptr) {
        *faults = f;
    }
    const bool held = now_ns < rx->last_fault_ns ||
                      u64_of(now_ns) - u64_of(rx->last_fault_ns) <= u64_of(rx->cfg.hold_ns);
    if (f == 0u && rx->have_valid != 0u && !held) {
        *out = rx->last.decision;
    } else {
        out->faults = SSM_FAULT_CHANNEL;
        out->flags = f == 0u && rx->have_valid != 0u ? SSM_FLAG_HOLDING : 0u;
    }
    return SSM_OK;
}

}  // extern "C"
