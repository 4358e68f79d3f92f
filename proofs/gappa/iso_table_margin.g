# The speed table's margin (REQ-CFG-014, iso_speed_table: sp + kIsoTableMargin):
# adding binary64 1e-9 to a formula value y rounds to within 2^-37 m of
# y + 1e-9 (real). y is at most the formula's largest value over the ranges of
# iso_table_decel.g and iso_table_given.g (15430 m, computed by
# proofs/check_proofs.py; 16384 contains it). One hypothesis of
# proofs/coq/IsoTable.v (table_entry_sound).
@rnd = float<ieee_64, ne>;

m = rnd(1e-9);
e = rnd(y + m);

{ @FIX(y, -1074) /\ y in [0, 16384] -> e - (y + 1e-9) in [-0x1p-37, 0x1p-37] }
