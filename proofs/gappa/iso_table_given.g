# The iso15066 speed table's formula with stopping time and distance given
# (at full or reduced speed, or a sample of the manufacturer's stopping table;
# REQ-CFG-014, REQ-CFG-016, adapters/config/src/iso15066.cpp), in binary64
# against the real S_p at the commanded speed. ts, ss: the chosen stopping time
# and distance (binary64 inputs, used as given; the sample is chosen by a speed
# at least the real one, speed_bound, ASM-10). Other names and ranges as in
# iso_table_decel.g (phi included). The bound 2^-33 m is one hypothesis of
# proofs/coq/IsoTable.v (table_entry_sound).
@rnd = float<ieee_64, ne>;

Tr = rnd(tr0 + lat);
v = rnd(s * vr);
vd = rnd(phi * v);
Sr = rnd(vd * Tr);
Sp = rnd(rnd(rnd(rnd(rnd(rnd(vh * rnd(Tr + ts)) + Sr) + ss) + c) + zd) + zr);

TrR = tr0 + lat;
vR = s * vr;
SpR = vh * (TrR + ts) + phi * vR * TrR + ss + c + zd + zr;

{ @FIX(s, -1074) /\ @FIX(phi, -1074) /\ @FIX(vr, -1074) /\ @FIX(tr0, -1074) /\ @FIX(lat, -1074) /\ @FIX(ts, -1074) /\
  @FIX(ss, -1074) /\ @FIX(vh, -1074) /\ @FIX(c, -1074) /\ @FIX(zd, -1074) /\ @FIX(zr, -1074) /\
  s in [0, 1] /\ phi in [0, 1] /\ vr in [0, 10] /\ tr0 in [0, 10] /\ lat in [0, 10] /\ ts in [0, 10] /\
  ss in [0, 10] /\ vh in [0, 10] /\ c in [0, 10] /\ zd in [0, 10] /\ zr in [0, 10]
  -> Sp - SpR in [-0x1p-33, 0x1p-33] }
