# The reachability bound's widening (REQ-KER-072, kernel/src/monitor.cpp
# reach_of): ext = v * (age * 1e-9) in binary64, against the real v * age / 1e9.
# v = reach_speed_m_s in [0, SSM_MAX_REACH_SPEED_M_S = 3] m/s (binary64, as
# validated); a = the age in whole nanoseconds, an integer in
# [0, SSM_MAX_AGE_S * 1e9] (reach_of returns before it for an age above the
# gap, at most 10 s; the conversion to binary64 is exact below 2^53). The
# result is the hypothesis `L - ext in [-2^-41, 2^-41]` of squared_threshold.g
# and decision.g, with L the real widening.
@rnd = float<ieee_64, ne>;

k = rnd(1e-9);
e = rnd(v * rnd(a * k));
R = v * (a * 1e-9);

{ @FIX(v, -1074) /\ @FIX(a, 0) /\
  v in [0, 3] /\ a in [0, 1e10]
  -> e - R in [-0x1p-41, 0x1p-41] }
