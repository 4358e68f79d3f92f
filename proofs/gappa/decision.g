# INV-02 / REQ-KER-032 in one statement: for inputs in the documented ranges,
# whenever the real squared distance is at most the real squared threshold
# (d <= T in exact arithmetic: STOP or REDUCED is due), the kernel's binary64
# comparison d2 <= T2 holds too: the computed decision is never less severe.
# The computation is the kernel's, operation by operation:
#   dx = fl(h.x - r.x), ...; d2 = fl(fl(fl(dx*dx) + fl(dy*dy)) + fl(dz*dz))
#   S_g = fl(fl(fl(h_s + S_p) + r_s) + extra); S_d = fl(fl(h_compen + S_g) + r_compen)
#   td = fl(S_d + ext); th = fl(td + hys); T2 = fl(fl(th*th) + M)
# M = SSM_SQUARED_MARGIN_M2 = 2^-30. Every variable has exactly one meaning and
# one range hypothesis (proofs/check_proofs.py refuses anything else):
#   hx hy hz, rx ry rz   human and robot coordinates, |c| <= SSM_MAX_COORD_M = 100
#   hs sp rs ex hc rc    h_s, S_p (or S_p_red), r_s, pair extra, h_compen, r_compen,
#                        each in [0, SSM_MAX_OFFSET_M = 10]
#   ext                  the kernel's skeleton path (Floyd-Warshall in binary64),
#                        in [0, 31 * SSM_MAX_LIMB_M = 93]
#   L                    the real length of the limb walk that ext was summed from:
#                        |L - ext| <= 32 * 2^-53 * 93.01 < 2^-41 (at most 32 nested
#                        roundings of non-negative sums below 128; proofs/README.md)
#   hys                  hysteresis in [0, SSM_MAX_HYSTERESIS_M = 1]
# The real threshold TR uses L, so the statement covers the real skeleton bound.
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
th = rnd(td + hys);
T2 = rnd(rnd(th * th) + M);
TR = hc + hs + sp + rs + ex + rc + L + hys;

{ @FIX(hx, -1074) /\ @FIX(hy, -1074) /\ @FIX(hz, -1074) /\
  @FIX(rx, -1074) /\ @FIX(ry, -1074) /\ @FIX(rz, -1074) /\
  hx in [-100, 100] /\ hy in [-100, 100] /\ hz in [-100, 100] /\
  rx in [-100, 100] /\ ry in [-100, 100] /\ rz in [-100, 100] /\
  @FIX(hs, -1074) /\ @FIX(sp, -1074) /\ @FIX(rs, -1074) /\ @FIX(ex, -1074) /\
  @FIX(hc, -1074) /\ @FIX(rc, -1074) /\ @FIX(ext, -1074) /\ @FIX(hys, -1074) /\
  hs in [0, 10] /\ sp in [0, 10] /\ rs in [0, 10] /\ ex in [0, 10] /\
  hc in [0, 10] /\ rc in [0, 10] /\ ext in [0, 93] /\ hys in [0, 1] /\
  L - ext in [-0x1p-41, 0x1p-41] /\
  D2 - TR * TR <= 0
  -> d2 - T2 <= 0 }

d2 - T2 -> (d2 - D2) + (D2 - TR * TR) - (T2 - TR * TR);
d2 - D2 -> (rnd(rnd(dx * dx) + rnd(dy * dy)) + rnd(dz * dz) - D2) + (d2 - (rnd(rnd(dx * dx) + rnd(dy * dy)) + rnd(dz * dz)));
T2 - TR * TR -> (T2 - (th * th + M)) + M + (th - TR) * (th + TR);
th - TR -> (th - (td + hys)) + (td - (sd + ext)) - (L - ext) + (sd - (rnd(hc + sg) + rc)) + (rnd(hc + sg) - (hc + sg))
           + (sg - (rnd(rnd(hs + sp) + rs) + ex)) + (rnd(rnd(hs + sp) + rs) - (rnd(hs + sp) + rs))
           + (rnd(hs + sp) - (hs + sp));
