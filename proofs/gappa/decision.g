# INV-02 / REQ-KER-032 in one statement: for inputs in the documented ranges,
# whenever the real squared distance is at most the real squared threshold
# (d <= T in exact arithmetic: STOP or REDUCED is due), the kernel's binary64
# comparison d2 <= T2 holds too: the computed decision is never less severe.
# The computation is the kernel's, operation by operation:
#   dx = fl(h.x - r.x), ...; d2 = fl(fl(fl(dx*dx) + fl(dy*dy)) + fl(dz*dz))
#   T  = fl(fl(fl(fl(fl(fl(h_s + S_p) + r_s) + extra) ... ) + ext) + hysteresis)
#   T2 = fl(fl(T*T) + M),  M = SSM_SQUARED_MARGIN_M2 = 2^-30
# Ranges: |coordinate| <= SSM_MAX_COORD_M = 100; offsets, S_p, S_p_red, extra
# in [0, SSM_MAX_OFFSET_M = 10]; ext in [0, 31 * SSM_MAX_LIMB_M = 93];
# hysteresis in [0, SSM_MAX_HYSTERESIS_M = 1].
@rnd = float<ieee_64, ne>;
M = 0x1p-30;

dx = rnd(hx - rx);
dy = rnd(hy - ry);
dz = rnd(hz - rz);
d2 = rnd(rnd(rnd(dx * dx) + rnd(dy * dy)) + rnd(dz * dz));
D2 = (hx - rx) * (hx - rx) + (hy - ry) * (hy - ry) + (hz - rz) * (hz - rz);

sg = rnd(rnd(rnd(hs + sp) + rs) + ex);
sd = rnd(rnd(hc + sg) + rc);
td = rnd(sd + ext);
th = rnd(td + hy);
T2 = rnd(rnd(th * th) + M);
TR = hc + hs + sp + rs + ex + rc + ext + hy;

{ @FIX(hx, -1074) /\ @FIX(hy, -1074) /\ @FIX(hz, -1074) /\
  @FIX(rx, -1074) /\ @FIX(ry, -1074) /\ @FIX(rz, -1074) /\
  hx in [-100, 100] /\ hy in [-100, 100] /\ hz in [-100, 100] /\
  rx in [-100, 100] /\ ry in [-100, 100] /\ rz in [-100, 100] /\
  @FIX(hs, -1074) /\ @FIX(sp, -1074) /\ @FIX(rs, -1074) /\ @FIX(ex, -1074) /\
  @FIX(hc, -1074) /\ @FIX(rc, -1074) /\ @FIX(ext, -1074) /\ @FIX(hy, -1074) /\
  hs in [0, 10] /\ sp in [0, 10] /\ rs in [0, 10] /\ ex in [0, 10] /\
  hc in [0, 10] /\ rc in [0, 10] /\ ext in [0, 93] /\ hy in [0, 1] /\
  D2 - TR * TR <= 0
  -> d2 - T2 <= 0 }

d2 - T2 -> (d2 - D2) + (D2 - TR * TR) - (T2 - TR * TR);
d2 - D2 -> (rnd(rnd(dx * dx) + rnd(dy * dy)) + rnd(dz * dz) - D2) + (d2 - (rnd(rnd(dx * dx) + rnd(dy * dy)) + rnd(dz * dz)));
T2 - TR * TR -> (T2 - (th * th + M)) + M + (th - TR) * (th + TR);
th - TR -> (th - (td + hy)) + (td - (sd + ext)) + (sd - (rnd(hc + sg) + rc)) + (rnd(hc + sg) - (hc + sg))
           + (sg - (rnd(rnd(hs + sp) + rs) + ex)) + (rnd(rnd(hs + sp) + rs) - (rnd(hs + sp) + rs))
           + (rnd(hs + sp) - (hs + sp));
