# The kernel's squared threshold is never below the real squared threshold by
# more than the margin allows (kernel/src/internal.hpp: sep_g, sep_d,
# sep_d_red, inflate_sq; monitor.cpp: + ext for a bounded missing keypoint,
# + hysteresis). Offsets and S_p / S_p_red within SSM_MAX_OFFSET_M = 10 m,
# skeleton path ext within 31 limbs of SSM_MAX_LIMB_M = 3 m and within 2^-41 m
# of the real walk length L it was summed from, hysteresis within
# SSM_MAX_HYSTERESIS_M = 1 m. M = SSM_SQUARED_MARGIN_M2 = 2^-30. Variables as in
# decision.g (one meaning, one range hypothesis each).
@rnd = float<ieee_64, ne>;
M = 0x1p-30;

sg = rnd(rnd(rnd(hs + sp) + rs) + ex);
sd = rnd(rnd(hc + sg) + rc);
td = rnd(sd + ext);
th = rnd(td + hys);
T2 = rnd(rnd(th * th) + M);
TR = hc + hs + sp + rs + ex + rc + L + hys;

{ @FIX(hs, -1074) /\ @FIX(sp, -1074) /\ @FIX(rs, -1074) /\ @FIX(ex, -1074) /\
  @FIX(hc, -1074) /\ @FIX(rc, -1074) /\ @FIX(ext, -1074) /\ @FIX(hys, -1074) /\
  hs in [0, 10] /\ sp in [0, 10] /\ rs in [0, 10] /\ ex in [0, 10] /\
  hc in [0, 10] /\ rc in [0, 10] /\ ext in [0, 93] /\ hys in [0, 1] /\
  L - ext in [-0x1p-41, 0x1p-41]
  -> T2 - TR * TR in [0x1p-32, 1] }

# Hints: split the error into the final rounding, the margin, and the error
# of the summed threshold times (th + TR).
T2 - TR * TR -> (T2 - (th * th + M)) + M + (th - TR) * (th + TR);
th - TR -> (th - (td + hys)) + (td - (sd + ext)) - (L - ext) + (sd - (rnd(hc + sg) + rc)) + (rnd(hc + sg) - (hc + sg))
           + (sg - (rnd(rnd(hs + sp) + rs) + ex)) + (rnd(rnd(hs + sp) + rs) - (rnd(hs + sp) + rs))
           + (rnd(hs + sp) - (hs + sp));
