# The iso15066 speed table's formula with a constant deceleration (REQ-CFG-014,
# adapters/config/src/iso15066.cpp: terms, stopping, sp_formula,
# iso_speed_table), in binary64 against the real S_p at the commanded speed.
# s: the level's fraction k/(n-1) in binary64 (the number the kernel commands),
# in [0, 1]; vr = v_r; tr0 = T_r; lat = sensing_latency; a = deceleration;
# vh = the human speed (given, or ISO 13855's 2.0 or binary64 1.6, all within
# [0, kIsoMaxSpeed]); c = C, zd = Z_d, zr = Z_r. Ranges: the adapter's
# (iso15066.hpp), refused outside by derive_iso15066. The real speed is
# s * vr; T_s = v/a, S_s = v^2/(2a). phi: the robot's speed toward the
# person over that speed, in S_r only (1 for the undirected table, q/8 for the
# directed columns, REQ-KER-073). The bound 2^-33 m is one hypothesis of
# proofs/coq/IsoTable.v (table_entry_sound).
@rnd = float<ieee_64, ne>;

Tr = rnd(tr0 + lat);
v = rnd(s * vr);
vd = rnd(phi * v);
Sr = rnd(vd * Tr);
Ts = rnd(v / a);
Ss = rnd(rnd(v * v) / rnd(2 * a));
Sp = rnd(rnd(rnd(rnd(rnd(rnd(vh * rnd(Tr + Ts)) + Sr) + Ss) + c) + zd) + zr);

TrR = tr0 + lat;
vR = s * vr;
SpR = vh * (TrR + vR / a) + phi * vR * TrR + (vR * vR) / (2 * a) + c + zd + zr;

{ @FIX(s, -1074) /\ @FIX(phi, -1074) /\ @FIX(vr, -1074) /\ @FIX(tr0, -1074) /\ @FIX(lat, -1074) /\ @FIX(a, -1074) /\
  @FIX(vh, -1074) /\ @FIX(c, -1074) /\ @FIX(zd, -1074) /\ @FIX(zr, -1074) /\
  s in [0, 1] /\ phi in [0, 1] /\ vr in [0, 10] /\ tr0 in [0, 10] /\ lat in [0, 10] /\ a in [0.01, 1000] /\
  vh in [0, 10] /\ c in [0, 10] /\ zd in [0, 10] /\ zr in [0, 10]
  -> Sp - SpR in [-0x1p-33, 0x1p-33] }
