# Rounding error of the kernel's squared distance (kernel/src/monitor.cpp,
# dist2 and eval_present): binary64, round to nearest, left to right,
# no contraction. Coordinates within SSM_MAX_COORD_M = 100 m.
@rnd = float<ieee_64, ne>;

dx = rnd(hx - rx);
dy = rnd(hy - ry);
dz = rnd(hz - rz);
d2 = rnd(rnd(rnd(dx * dx) + rnd(dy * dy)) + rnd(dz * dz));
D2 = (hx - rx) * (hx - rx) + (hy - ry) * (hy - ry) + (hz - rz) * (hz - rz);

{ @FIX(hx, -1074) /\ @FIX(hy, -1074) /\ @FIX(hz, -1074) /\
  @FIX(rx, -1074) /\ @FIX(ry, -1074) /\ @FIX(rz, -1074) /\
  hx in [-100, 100] /\ hy in [-100, 100] /\ hz in [-100, 100] /\
  rx in [-100, 100] /\ ry in [-100, 100] /\ rz in [-100, 100]
  -> d2 - D2 in [-0x1p-32, 0x1p-32] }

d2 - D2 -> (rnd(rnd(dx * dx) + rnd(dy * dy)) + rnd(dz * dz) - D2) + (d2 - (rnd(rnd(dx * dx) + rnd(dy * dy)) + rnd(dz * dz)));
