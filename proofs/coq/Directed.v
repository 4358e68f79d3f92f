(* The robot's speed toward the person (REQ-KER-073, kernel/src/monitor.cpp
   direction_of and the velocity check in check_velocity; the constants are
   set in ssm_monitor_init). For a present human keypoint h and a robot
   keypoint r with velocity v (its velocity at full commanded speed), the
   kernel picks the speed table's column q (phi = q/8) by the binary64 test
     fl(v . d') <= fl(fl(v_r (phi - 2^-20)) fl(sqrt(fl(|d'|^2)))),
   d' = fl(h - r) componentwise, sums left to right, no contraction, and only
   when fl(|d'|^2) >= 2^-40 and the velocity check
     fl(|v|^2) <= fl(fl(v_r^2) (1 - 2^-20))
   passed. Proved here with Flocq's model of binary64 rounding to nearest
   (FLT_exp (-1074) 53, subnormals included; no overflow, as every value
   stays far below 2^1024 within the ranges): the test implies the real
   v . (h - r) <= phi v_r |h - r|, so the real speed toward the person is at
   most phi v_r (direction_sound); the check implies |v| <= v_r
   (velocity_check_sound), so column 8 (phi = 1, the undirected table) holds
   too (fallback_sound). Ranges: coordinates within 100 m (REQ-KER-031),
   velocity components within 100 m/s, v_r in [2^-10, 10] m/s (validated).
   SPDX-License-Identifier: Apache-2.0 *)
Require Import Reals Lra Psatz.
From Flocq Require Import Core Relative.
Open Scope R_scope.

Definition rnd (x : R) : R := round radix2 (FLT_exp (-1074) 53) ZnearestE x.
Definition u : R := / 9007199254740992.
Definition e0 : R := bpow radix2 (-1075).

Lemma e0_pos : 0 < e0.
Proof. apply bpow_gt_0. Qed.

Lemma e0_small : e0 <= / 10000000000000000000000000000000000000000.
Proof.
  unfold e0. change (-1075)%Z with (Z.opp 1075). rewrite bpow_opp. apply Rinv_le_contravar.
  - lra.
  - rewrite <- (IZR_Zpower radix2 1075) by lia. apply IZR_le. vm_compute. discriminate.
Qed.

Lemma rnd_err : forall x, Rabs (rnd x - x) <= u * Rabs x + e0.
Proof.
  intro x. unfold rnd.
  destruct (relative_error_N_FLT'_ex radix2 (-1074) 53 eq_refl (fun z => negb (Z.even z)) x)
    as (eps & eta & Heps & Heta & _ & Hr).
  rewrite Hr.
  replace (x * (1 + eps) + eta - x) with (x * eps + eta) by ring.
  assert (Hu : u_ro radix2 53 / (1 + u_ro radix2 53) <= u).
  { unfold u_ro, u. simpl. unfold Rdiv. apply Rmult_le_reg_r with (1 + / 2 * / 4503599627370496). lra.
    field_simplify; lra. }
  assert (He : / 2 * bpow radix2 (-1074) = e0).
  { unfold e0. replace (-1075)%Z with (-1 + -1074)%Z by lia. rewrite bpow_plus.
    change (bpow radix2 (-1)) with (/ IZR (Z.pow_pos 2 1)). simpl. reflexivity. }
  eapply Rle_trans. apply Rabs_triang. rewrite Rabs_mult.
  assert (0 <= Rabs x) by apply Rabs_pos. nra.
Qed.

Lemma u_bounds : 0 < u <= / 1000000000000000.
Proof. unfold u. split. lra. apply Rinv_le_contravar; lra. Qed.

Lemma u_mul : forall x, 0 <= x -> 0 <= u * x <= x / 1000000000000000.
Proof. intros x Hx. pose proof u_bounds. split; nra. Qed.

Lemma rnd_err' : forall x X, Rabs x <= X -> Rabs (rnd x - x) <= u * X + e0.
Proof.
  intros x X H. pose proof (rnd_err x). pose proof u_bounds.
  assert (u * Rabs x <= u * X) by (apply Rmult_le_compat_l; lra). lra.
Qed.

(* One rounded product of approximations: x', y' within ex, ey of x, y. *)
Lemma mul_err : forall x y x' y' X Y ex ey,
  Rabs x <= X -> Rabs y <= Y -> Rabs (x' - x) <= ex -> Rabs (y' - y) <= ey ->
  Rabs (rnd (x' * y') - x * y) <= u * ((X + ex) * (Y + ey)) + e0 + (X * ey + Y * ex + ex * ey).
Proof.
  intros x y x' y' X Y ex ey Hx Hy Hex Hey.
  assert (Hx' : Rabs x' <= X + ex).
  { replace x' with (x + (x' - x)) by ring. eapply Rle_trans. apply Rabs_triang. lra. }
  assert (Hy' : Rabs y' <= Y + ey).
  { replace y' with (y + (y' - y)) by ring. eapply Rle_trans. apply Rabs_triang. lra. }
  assert (Hm : Rabs (x' * y') <= (X + ex) * (Y + ey)).
  { rewrite Rabs_mult. apply Rmult_le_compat; try apply Rabs_pos; lra. }
  pose proof (rnd_err' _ _ Hm) as Hr.
  assert (Hd : Rabs (x' * y' - x * y) <= X * ey + Y * ex + ex * ey).
  { replace (x' * y' - x * y) with (x * (y' - y) + y * (x' - x) + (x' - x) * (y' - y)) by ring.
    eapply Rle_trans. apply Rabs_triang. eapply Rle_trans. apply Rplus_le_compat_r. apply Rabs_triang.
    rewrite !Rabs_mult.
    pose proof (Rabs_pos x). pose proof (Rabs_pos y). pose proof (Rabs_pos (x' - x)). pose proof (Rabs_pos (y' - y)).
    assert (Rabs x * Rabs (y' - y) <= X * ey) by (apply Rmult_le_compat; lra).
    assert (Rabs y * Rabs (x' - x) <= Y * ex) by (apply Rmult_le_compat; lra).
    assert (Rabs (x' - x) * Rabs (y' - y) <= ex * ey) by (apply Rmult_le_compat; lra).
    lra. }
  replace (rnd (x' * y') - x * y) with ((rnd (x' * y') - x' * y') + (x' * y' - x * y)) by ring.
  eapply Rle_trans. apply Rabs_triang. lra.
Qed.

(* One rounded sum of approximations. *)
Lemma add_err : forall a b a' b' A B ea eb,
  Rabs a <= A -> Rabs b <= B -> Rabs (a' - a) <= ea -> Rabs (b' - b) <= eb ->
  Rabs (rnd (a' + b') - (a + b)) <= u * (A + ea + (B + eb)) + e0 + (ea + eb).
Proof.
  intros a b a' b' A B ea eb Ha Hb Hea Heb.
  assert (Hs : Rabs (a' + b') <= A + ea + (B + eb)).
  { replace (a' + b') with (a + (a' - a) + (b + (b' - b))) by ring.
    eapply Rle_trans. apply Rabs_triang.
    pose proof (Rabs_triang a (a' - a)). pose proof (Rabs_triang b (b' - b)). lra. }
  pose proof (rnd_err' _ _ Hs) as Hr.
  replace (rnd (a' + b') - (a + b)) with ((rnd (a' + b') - (a' + b')) + ((a' - a) + (b' - b))) by ring.
  eapply Rle_trans. apply Rabs_triang.
  pose proof (Rabs_triang (a' - a) (b' - b)). lra.
Qed.

(* The kernel's expressions (kernel/src/monitor.cpp): differences, dot
   product and squared norm, summed left to right, no contraction. *)
Definition dot_fl vx vy vz dx dy dz := rnd (rnd (rnd (vx * dx) + rnd (vy * dy)) + rnd (vz * dz)).
Definition norm2_fl dx dy dz := rnd (rnd (rnd (dx * dx) + rnd (dy * dy)) + rnd (dz * dz)).

Lemma simp_p : forall a D, 0 <= a <= 10 -> 0 <= D ->
  u * (a * (D + (u * D + e0))) + e0 + (a * (u * D + e0)) <= 3 * u * (a * D) + 12 * e0.
Proof.
  intros a D Ha HD. pose proof u_bounds. pose proof e0_pos.
  assert (0 <= u * (a * D)) by (apply Rmult_le_pos; [lra | apply Rmult_le_pos; lra]).
  assert (u * (u * (a * D)) <= u * (a * D)) by nra.
  assert (u * a <= 1) by nra.
  assert (u * (a * e0) <= e0) by (rewrite <- Rmult_assoc; nra).
  assert (a * e0 <= 10 * e0) by nra.
  assert (u * (a * (u * D)) = u * (u * (a * D))) by ring.
  nra.
Qed.

Lemma u_small : forall x c k S, 0 <= S -> 0 <= c <= 10 -> 0 <= k <= 10000 ->
  x <= c * u * S + k * e0 -> u * x <= u * S + e0.
Proof.
  intros x c k S HS Hc Hk Hx. pose proof u_bounds. pose proof e0_pos.
  assert (u * x <= u * (c * u * S + k * e0)) by (apply Rmult_le_compat_l; lra).
  assert (c * u <= 1) by nra. assert (k * u <= 1) by nra.
  assert (0 <= u * S) by nra.
  assert (c * u * (u * S) <= u * S) by nra.
  assert (k * u * e0 <= e0) by nra.
  assert (u * (c * u * S + k * e0) = c * u * (u * S) + k * u * e0) by ring.
  lra.
Qed.

Lemma simp_s : forall Sx Sy ex ey, 0 <= Sx -> 0 <= Sy ->
  ex <= 3 * u * Sx + 12 * e0 -> ey <= 3 * u * Sy + 12 * e0 ->
  u * (Sx + ex + (Sy + ey)) + e0 + (ex + ey) <= 5 * u * (Sx + Sy) + 27 * e0.
Proof.
  intros Sx Sy ex ey HSx HSy Hx Hy.
  pose proof (u_small ex 3 12 Sx HSx ltac:(lra) ltac:(lra) Hx).
  pose proof (u_small ey 3 12 Sy HSy ltac:(lra) ltac:(lra) Hy).
  lra.
Qed.

Lemma simp_a : forall S2 Sz es ez, 0 <= S2 -> 0 <= Sz ->
  es <= 5 * u * S2 + 27 * e0 -> ez <= 3 * u * Sz + 12 * e0 ->
  u * (S2 + es + (Sz + ez)) + e0 + (es + ez) <= 7 * u * (S2 + Sz) + 42 * e0.
Proof.
  intros S2 Sz es ez H2 Hz Hs He.
  pose proof (u_small es 5 27 S2 H2 ltac:(lra) ltac:(lra) Hs).
  pose proof (u_small ez 3 12 Sz Hz ltac:(lra) ltac:(lra) He).
  pose proof u_bounds. assert (0 <= u * Sz) by nra.
  lra.
Qed.

Lemma diff_err : forall h r, Rabs (rnd (h - r) - (h - r)) <= u * Rabs (h - r) + e0.
Proof. intros; apply rnd_err. Qed.

Lemma prod_term : forall v d d', Rabs v <= 10 -> Rabs (d' - d) <= u * Rabs d + e0 ->
  Rabs (rnd (v * d') - v * d) <= 3 * u * (Rabs v * Rabs d) + 12 * e0.
Proof.
  intros v d d' Hv Hd.
  assert (H0 : Rabs (v - v) <= 0) by (rewrite Rminus_diag_eq, Rabs_R0 by reflexivity; lra).
  pose proof (mul_err v d v d' (Rabs v) (Rabs d) 0 (u * Rabs d + e0) (Rle_refl _) (Rle_refl _) H0 Hd) as H.
  pose proof (simp_p (Rabs v) (Rabs d) (conj (Rabs_pos v) Hv) (Rabs_pos d)).
  replace (u * ((Rabs v + 0) * (Rabs d + (u * Rabs d + e0))) + e0 +
           (Rabs v * (u * Rabs d + e0) + Rabs d * 0 + 0 * (u * Rabs d + e0)))
    with (u * (Rabs v * (Rabs d + (u * Rabs d + e0))) + e0 + (Rabs v * (u * Rabs d + e0))) in H by ring.
  lra.
Qed.

Lemma dot_err : forall vx vy vz dx dy dz dx' dy' dz',
  Rabs vx <= 10 -> Rabs vy <= 10 -> Rabs vz <= 10 ->
  Rabs (dx' - dx) <= u * Rabs dx + e0 -> Rabs (dy' - dy) <= u * Rabs dy + e0 ->
  Rabs (dz' - dz) <= u * Rabs dz + e0 ->
  Rabs (dot_fl vx vy vz dx' dy' dz' - (vx * dx + vy * dy + vz * dz))
    <= 7 * u * (Rabs vx * Rabs dx + Rabs vy * Rabs dy + Rabs vz * Rabs dz) + 42 * e0.
Proof.
  intros vx vy vz dx dy dz dx' dy' dz' Hvx Hvy Hvz Hx Hy Hz.
  pose proof (prod_term vx dx dx' Hvx Hx) as Px.
  pose proof (prod_term vy dy dy' Hvy Hy) as Py.
  pose proof (prod_term vz dz dz' Hvz Hz) as Pz.
  assert (Ax : Rabs (vx * dx) <= Rabs vx * Rabs dx) by (rewrite Rabs_mult; lra).
  assert (Ay : Rabs (vy * dy) <= Rabs vy * Rabs dy) by (rewrite Rabs_mult; lra).
  assert (Az : Rabs (vz * dz) <= Rabs vz * Rabs dz) by (rewrite Rabs_mult; lra).
  pose proof (add_err _ _ _ _ _ _ _ _ Ax Ay Px Py) as S.
  pose proof (simp_s (Rabs vx * Rabs dx) (Rabs vy * Rabs dy) _ _
                (Rmult_le_pos _ _ (Rabs_pos vx) (Rabs_pos dx)) (Rmult_le_pos _ _ (Rabs_pos vy) (Rabs_pos dy))
                (Rle_refl _) (Rle_refl _)) as S'.
  assert (A2 : Rabs (vx * dx + vy * dy) <= Rabs vx * Rabs dx + Rabs vy * Rabs dy).
  { eapply Rle_trans. apply Rabs_triang. lra. }
  pose proof (add_err _ _ _ _ _ _ _ _ A2 Az (Rle_trans _ _ _ S S') Pz) as T.
  pose proof (simp_a (Rabs vx * Rabs dx + Rabs vy * Rabs dy) (Rabs vz * Rabs dz) _ _
                ltac:(pose proof (Rmult_le_pos _ _ (Rabs_pos vx) (Rabs_pos dx));
                      pose proof (Rmult_le_pos _ _ (Rabs_pos vy) (Rabs_pos dy)); lra)
                (Rmult_le_pos _ _ (Rabs_pos vz) (Rabs_pos dz)) (Rle_refl _) (Rle_refl _)) as T'.
  unfold dot_fl. lra.
Qed.

Lemma e0_le1 : e0 <= 1.
Proof. pose proof e0_small. lra. Qed.

Lemma simp_q : forall D, 0 <= D <= 200 ->
  u * ((D + (u * D + e0)) * (D + (u * D + e0))) + e0 +
  (D * (u * D + e0) + D * (u * D + e0) + (u * D + e0) * (u * D + e0)) <= 4 * u * (D * D) + 410 * e0.
Proof.
  intros D HD. pose proof u_bounds. pose proof e0_pos. pose proof e0_le1.
  assert (0 <= D * D) by nra.
  assert (u * u <= u / 1000) by nra.
  assert (0 <= u * (D * D)) by nra.
  assert (u * u * (D * D) <= u * (D * D) / 1000) by nra.
  assert (u * u * u * (D * D) <= u * (D * D) / 1000) by nra.
  assert (e0 * e0 <= e0) by nra.
  assert (u * D <= 1) by nra.
  assert (u * D * e0 <= e0) by nra.
  assert (u * u * D <= 1) by nra.
  assert (u * u * D * e0 <= e0) by nra.
  assert (u * e0 <= 1) by nra.
  assert (u * e0 * e0 <= e0) by nra.
  assert (D * e0 <= 200 * e0) by nra.
  lra.
Qed.

Lemma sq_term : forall d d', Rabs d <= 200 -> Rabs (d' - d) <= u * Rabs d + e0 ->
  Rabs (rnd (d' * d') - d * d) <= 4 * u * (Rabs d * Rabs d) + 410 * e0.
Proof.
  intros d d' Hd He.
  pose proof (mul_err d d d' d' (Rabs d) (Rabs d) _ _ (Rle_refl _) (Rle_refl _) He He) as H.
  pose proof (simp_q (Rabs d) (conj (Rabs_pos d) Hd)). lra.
Qed.

Lemma norm_err : forall dx dy dz dx' dy' dz',
  Rabs dx <= 200 -> Rabs dy <= 200 -> Rabs dz <= 200 ->
  Rabs (dx' - dx) <= u * Rabs dx + e0 -> Rabs (dy' - dy) <= u * Rabs dy + e0 ->
  Rabs (dz' - dz) <= u * Rabs dz + e0 ->
  Rabs (norm2_fl dx' dy' dz' - (dx * dx + dy * dy + dz * dz))
    <= 8 * u * (dx * dx + dy * dy + dz * dz) + 1300 * e0.
Proof.
  intros dx dy dz dx' dy' dz' Bx By Bz Hx Hy Hz.
  pose proof (sq_term dx dx' Bx Hx) as Px.
  pose proof (sq_term dy dy' By Hy) as Py.
  pose proof (sq_term dz dz' Bz Hz) as Pz.
  assert (Ex : Rabs dx * Rabs dx = dx * dx) by (rewrite <- Rabs_mult; apply Rabs_pos_eq; nra).
  assert (Ey : Rabs dy * Rabs dy = dy * dy) by (rewrite <- Rabs_mult; apply Rabs_pos_eq; nra).
  assert (Ez : Rabs dz * Rabs dz = dz * dz) by (rewrite <- Rabs_mult; apply Rabs_pos_eq; nra).
  rewrite Ex in Px. rewrite Ey in Py. rewrite Ez in Pz.
  assert (Ax : Rabs (dx * dx) <= dx * dx) by (rewrite Rabs_pos_eq; nra).
  assert (Ay : Rabs (dy * dy) <= dy * dy) by (rewrite Rabs_pos_eq; nra).
  assert (Az : Rabs (dz * dz) <= dz * dz) by (rewrite Rabs_pos_eq; nra).
  pose proof (add_err _ _ _ _ _ _ _ _ Ax Ay Px Py) as S.
  assert (0 <= dx * dx) by nra. assert (0 <= dy * dy) by nra. assert (0 <= dz * dz) by nra.
  pose proof (u_small _ 4 410 (dx * dx) ltac:(lra) ltac:(lra) ltac:(lra) (Rle_refl _)).
  pose proof (u_small _ 4 410 (dy * dy) ltac:(lra) ltac:(lra) ltac:(lra) (Rle_refl _)).
  pose proof u_bounds. pose proof e0_pos.
  assert (S' : Rabs (rnd (rnd (dx' * dx') + rnd (dy' * dy')) - (dx * dx + dy * dy))
               <= 6 * u * (dx * dx + dy * dy) + 823 * e0) by lra.
  assert (A2 : Rabs (dx * dx + dy * dy) <= dx * dx + dy * dy) by (rewrite Rabs_pos_eq; lra).
  pose proof (add_err _ _ _ _ _ _ _ _ A2 Az S' Pz) as T.
  pose proof (u_small _ 6 823 (dx * dx + dy * dy) ltac:(lra) ltac:(lra) ltac:(lra) (Rle_refl _)).
  pose proof (u_small _ 4 410 (dz * dz) ltac:(lra) ltac:(lra) ltac:(lra) (Rle_refl _)).
  assert (0 <= u * (dz * dz)) by (apply Rmult_le_pos; lra).
  unfold norm2_fl. lra.
Qed.

Lemma abs_sq : forall x, Rabs x * Rabs x = x * x.
Proof. intro x. rewrite <- Rabs_mult. apply Rabs_pos_eq. nra. Qed.

Lemma abs_le_of_sq : forall x c, 0 <= c -> x * x <= c * c -> Rabs x <= c.
Proof. intros x c Hc H. apply Rabs_le. split; nra. Qed.

(* The kernel's velocity check (REQ-KER-073): fl(|v|^2) <= fl(fl(v_r^2) (1 - 2^-20)),
   each component within 100 m/s, gives |v| <= v_r over the reals. *)
Theorem velocity_check_sound : forall vx vy vz vr,
  Rabs vx <= 100 -> Rabs vy <= 100 -> Rabs vz <= 100 -> / 1024 <= vr <= 10 ->
  norm2_fl vx vy vz <= rnd (rnd (vr * vr) * (1 - / 1048576)) ->
  vx * vx + vy * vy + vz * vz <= vr * vr.
Proof.
  intros vx vy vz vr Bx By Bz Hvr Hc.
  assert (Z : forall x, Rabs (x - x) <= u * Rabs x + e0).
  { intro x. rewrite Rminus_diag_eq, Rabs_R0 by reflexivity. pose proof u_bounds. pose proof e0_pos.
    pose proof (Rabs_pos x). nra. }
  pose proof (norm_err vx vy vz vx vy vz ltac:(lra) ltac:(lra) ltac:(lra) (Z vx) (Z vy) (Z vz)) as N.
  set (V := vx * vx + vy * vy + vz * vz) in *.
  assert (HV : 0 <= V) by (unfold V; nra).
  pose proof u_bounds. pose proof e0_pos. pose proof e0_small.
  assert (Hq : Rabs (vr * vr) <= vr * vr) by (rewrite Rabs_pos_eq; nra).
  pose proof (rnd_err' _ _ Hq) as R1.
  set (q := rnd (vr * vr)) in *.
  assert (Hq2 : Rabs (q * (1 - / 1048576)) <= (vr * vr + u * (vr * vr) + e0) * 1).
  { rewrite Rabs_mult. rewrite (Rabs_pos_eq (1 - / 1048576)) by lra.
    apply Rmult_le_compat; try lra. apply Rabs_pos.
    apply Rabs_le_inv in R1. apply Rabs_le. split; nra. }
  pose proof (rnd_err' _ _ Hq2) as R2.
  apply Rabs_le_inv in R1. apply Rabs_le_inv in R2. apply Rabs_le_inv in N.
  pose proof (u_mul V HV) as UV.
  assert (vr * vr >= / 1024 * / 1024) by (apply Rle_ge, Rmult_le_compat; lra).
  assert (Hvv : 0 <= vr * vr) by lra.
  pose proof (u_mul (vr * vr) Hvv) as Uvv.
  pose proof (u_mul (u * (vr * vr)) ltac:(lra)) as Uuvv.
  pose proof (u_mul e0 ltac:(lra)) as Ue0.
  assert (q * (1 - / 1048576) <= vr * vr + u * (vr * vr) + e0 - (vr * vr) / 1048576 + e0) by lra.
  assert (e0 * 10000 <= vr * vr / 1000000000000) by lra.
  lra.
Qed.

Lemma sqrt_close : forall D N2, 0 <= D -> 0 < N2 ->
  Rabs (sqrt D - sqrt N2) <= Rabs (D - N2) / sqrt N2.
Proof.
  intros D N2 HD HN.
  assert (Hn : 0 < sqrt N2) by (apply sqrt_lt_R0; lra).
  pose proof (sqrt_pos D).
  assert (E : sqrt D - sqrt N2 = (D - N2) / (sqrt D + sqrt N2)).
  { assert (P : (sqrt D - sqrt N2) * (sqrt D + sqrt N2) = D - N2).
    { replace ((sqrt D - sqrt N2) * (sqrt D + sqrt N2)) with (sqrt D * sqrt D - sqrt N2 * sqrt N2) by ring.
      rewrite !sqrt_sqrt by lra. reflexivity. }
    rewrite <- P. field. lra. }
  rewrite E. unfold Rdiv. rewrite Rabs_mult. rewrite Rabs_inv. rewrite (Rabs_pos_eq (sqrt D + sqrt N2)) by lra.
  apply Rmult_le_compat_l. apply Rabs_pos. apply Rinv_le_contravar; lra.
Qed.

(* Lagrange's identity, with absolute values: Cauchy-Schwarz for |v| |d|. *)
Lemma abs_dot_sq : forall vx vy vz dx dy dz,
  (Rabs vx * Rabs dx + Rabs vy * Rabs dy + Rabs vz * Rabs dz) *
  (Rabs vx * Rabs dx + Rabs vy * Rabs dy + Rabs vz * Rabs dz)
  <= (vx * vx + vy * vy + vz * vz) * (dx * dx + dy * dy + dz * dz).
Proof.
  intros. rewrite <- (abs_sq vx), <- (abs_sq vy), <- (abs_sq vz), <- (abs_sq dx), <- (abs_sq dy), <- (abs_sq dz).
  generalize (Rabs vx) (Rabs vy) (Rabs vz) (Rabs dx) (Rabs dy) (Rabs dz). intros a b c x y z.
  pose proof (Rle_0_sqr (a * y - b * x)). pose proof (Rle_0_sqr (a * z - c * x)).
  pose proof (Rle_0_sqr (b * z - c * y)). unfold Rsqr in *.
  lra.
Qed.

Lemma bound_200 : forall h r, Rabs h <= 100 -> Rabs r <= 100 -> Rabs (h - r) <= 200.
Proof. intros h r Hh Hr. unfold Rminus. eapply Rle_trans. apply Rabs_triang. rewrite Rabs_Ropp. lra. Qed.


Lemma sq_le : forall x c, Rabs x <= c -> x * x <= c * c.
Proof. intros x c H. rewrite <- abs_sq. pose proof (Rabs_pos x). apply Rmult_le_compat; lra. Qed.

Lemma combine : forall t A S n l sD W R vr phi E,
  / 1024 <= vr <= 10 -> 0 <= phi <= 1 -> / 2097152 <= n <= 350 ->
  e0 <= E -> E <= / 100000000000000000000000000 ->
  t <= A + 7 * u * S + 42 * e0 -> S <= vr * n -> A <= R ->
  Rabs (sD - n) <= 8 * u * n + E -> Rabs (l - sD) <= u * sD + e0 ->
  Rabs (W - vr * (phi - / 1048576)) <= u * vr + e0 ->
  R <= W * l + u * Rabs (W * l) + e0 ->
  t <= phi * vr * n.
Proof.
  intros t A S n l sD W R vr phi E Hvr Hphi Hn HE HE' Ht HS HA Hs Hl HW HR.
  pose proof u_bounds as Hu. pose proof e0_pos.
  set (k := phi - / 1048576) in *.
  assert (Hk : Rabs k <= 1) by (apply Rabs_le; unfold k; lra).
  apply Rabs_le_inv in Hs. apply Rabs_le_inv in Hl.
  pose proof (u_mul n ltac:(lra)) as Un.
  pose proof (u_mul (u * n) ltac:(lra)) as Uun.
  pose proof (u_mul E ltac:(lra)) as UE.
  assert (HsD : 0 <= sD) by lra.
  (* |l - n| *)
  assert (H1 : u * sD <= u * (n + 8 * u * n + E)) by (apply Rmult_le_compat_l; lra).
  set (dl := l - n) in *.
  assert (Hdl : Rabs dl <= 10 * u * n + 3 * E).
  { apply Rabs_le. unfold dl. lra. }
  set (dW := W - vr * k) in *.
  assert (Hwl : W * l = vr * k * n + (vr * k * dl + dW * n + dW * dl)) by (unfold dW, dl; ring).
  assert (B1 : Rabs (vr * k * dl) <= vr * (10 * u * n + 3 * E)).
  { rewrite !Rabs_mult, (Rabs_pos_eq vr) by lra.
    assert (Rabs k * Rabs dl <= 1 * (10 * u * n + 3 * E)) by (apply Rmult_le_compat; try apply Rabs_pos; lra).
    rewrite Rmult_assoc. apply Rmult_le_compat_l; lra. }
  assert (B2 : Rabs (dW * n) <= (u * vr + e0) * n).
  { rewrite Rabs_mult, (Rabs_pos_eq n) by lra. apply Rmult_le_compat_r; lra. }
  assert (Hsmall : 10 * u * n + 3 * E <= 1) by lra.
  assert (B3 : Rabs (dW * dl) <= (u * vr + e0) * 1).
  { rewrite Rabs_mult. apply Rmult_le_compat; try apply Rabs_pos; lra. }
  assert (Herr : Rabs (vr * k * dl + dW * n + dW * dl) <= vr * (10 * u * n + 3 * E) + (u * vr + e0) * n + (u * vr + e0) * 1).
  { eapply Rle_trans. apply Rabs_triang. eapply Rle_trans. apply Rplus_le_compat_r. apply Rabs_triang. lra. }
  assert (Hvkn : Rabs (vr * k * n) <= vr * n).
  { rewrite !Rabs_mult, (Rabs_pos_eq vr), (Rabs_pos_eq n) by lra.
    assert (Rabs k * n <= 1 * n) by (apply Rmult_le_compat_r; lra).
    rewrite Rmult_assoc. apply Rmult_le_compat_l; lra. }
  set (err := vr * (10 * u * n + 3 * E) + (u * vr + e0) * n + (u * vr + e0) * 1) in *.
  (* err is small: at most 12 u vr n + 40 E *)
  assert (Hvun : vr * (u * n) <= 10 * (u * n)) by (apply Rmult_le_compat_r; lra).
  assert (Hvun' : 0 <= vr * (u * n)) by (apply Rmult_le_pos; lra).
  assert (Hve : vr * E <= 10 * E) by (apply Rmult_le_compat_r; lra).
  assert (Hen : e0 * n <= e0 * 350) by (apply Rmult_le_compat_l; lra).
  assert (Huv : u * vr <= 2097152 * (vr * (u * n))).
  { assert (1 <= 2097152 * n) by lra.
    assert (0 <= u * vr) by (apply Rmult_le_pos; lra).
    assert (u * vr * 1 <= u * vr * (2097152 * n)) by (apply Rmult_le_compat_l; lra).
    lra. }
  assert (Herr2 : err <= 2097163 * (vr * (u * n)) + 400 * E).
  { unfold err. lra. }
  assert (HWl : Rabs (W * l) <= vr * n + err).
  { rewrite Hwl. eapply Rle_trans. apply Rabs_triang. lra. }
  assert (Hwl2 : W * l <= vr * k * n + err).
  { rewrite Hwl. pose proof (Rle_abs (vr * k * dl + dW * n + dW * dl)). lra. }
  assert (Herr0 : 0 <= err) by (pose proof (Rabs_pos (vr * k * dl + dW * n + dW * dl)); lra).
  assert (Huw : u * Rabs (W * l) <= u * (vr * n + err)) by (apply Rmult_le_compat_l; lra).
  assert (Hvn0 : 0 <= vr * n) by (apply Rmult_le_pos; lra).
  pose proof (u_mul (vr * n) Hvn0) as Uvn.
  pose proof (u_mul err Herr0) as Uerr.
  assert (HuS : u * S <= u * (vr * n)) by (apply Rmult_le_compat_l; lra).
  assert (Hvn : / 2147483648 <= vr * n).
  { assert (/ 1024 * / 2097152 <= vr * n) by (apply Rmult_le_compat; lra). lra. }
  assert (Hvun2 : vr * (u * n) <= vr * n / 1000000000000000).
  { assert (vr * (u * n) <= vr * (n / 1000000000000000)) by (apply Rmult_le_compat_l; lra). lra. }
  unfold k in Hwl2.
  lra.
Qed.

Theorem direction_sound : forall hx hy hz rx ry rz vx vy vz vr phi,
  Rabs hx <= 100 -> Rabs hy <= 100 -> Rabs hz <= 100 ->
  Rabs rx <= 100 -> Rabs ry <= 100 -> Rabs rz <= 100 ->
  Rabs vx <= 100 -> Rabs vy <= 100 -> Rabs vz <= 100 ->
  / 1024 <= vr <= 10 -> 0 <= phi <= 1 ->
  norm2_fl vx vy vz <= rnd (rnd (vr * vr) * (1 - / 1048576)) ->
  let dx' := rnd (hx - rx) in let dy' := rnd (hy - ry) in let dz' := rnd (hz - rz) in
  let d2 := norm2_fl dx' dy' dz' in
  / 1099511627776 <= d2 ->
  dot_fl vx vy vz dx' dy' dz' <= rnd (rnd (vr * (phi - / 1048576)) * rnd (sqrt d2)) ->
  vx * (hx - rx) + vy * (hy - ry) + vz * (hz - rz)
    <= phi * vr * sqrt ((hx - rx) * (hx - rx) + (hy - ry) * (hy - ry) + (hz - rz) * (hz - rz)).
Proof.
  intros hx hy hz rx ry rz vx vy vz vr phi Bhx Bhy Bhz Brx Bry Brz Bvx Bvy Bvz Hvr Hphi Hvel dx' dy' dz' d2 Hd2 Htest.
  pose proof u_bounds as Hu. pose proof e0_pos. pose proof e0_small.
  pose proof (velocity_check_sound vx vy vz vr Bvx Bvy Bvz Hvr Hvel) as V.
  assert (Hvr2 : vr * vr <= 10 * 10) by (apply Rmult_le_compat; lra).
  pose proof (Rle_0_sqr vx). pose proof (Rle_0_sqr vy). pose proof (Rle_0_sqr vz). unfold Rsqr in *.
  assert (Avx : Rabs vx <= 10) by (apply abs_le_of_sq; lra).
  assert (Avy : Rabs vy <= 10) by (apply abs_le_of_sq; lra).
  assert (Avz : Rabs vz <= 10) by (apply abs_le_of_sq; lra).
  pose proof (bound_200 hx rx Bhx Brx) as Dx.
  pose proof (bound_200 hy ry Bhy Bry) as Dy.
  pose proof (bound_200 hz rz Bhz Brz) as Dz.
  pose proof (rnd_err (hx - rx)) as Ex. pose proof (rnd_err (hy - ry)) as Ey. pose proof (rnd_err (hz - rz)) as Ez.
  pose proof (dot_err vx vy vz _ _ _ dx' dy' dz' Avx Avy Avz Ex Ey Ez) as DOT.
  pose proof (norm_err _ _ _ dx' dy' dz' Dx Dy Dz Ex Ey Ez) as NRM.
  fold d2 in NRM.
  set (t := vx * (hx - rx) + vy * (hy - ry) + vz * (hz - rz)) in *.
  set (N2 := (hx - rx) * (hx - rx) + (hy - ry) * (hy - ry) + (hz - rz) * (hz - rz)) in *.
  set (S := Rabs vx * Rabs (hx - rx) + Rabs vy * Rabs (hy - ry) + Rabs vz * Rabs (hz - rz)) in *.
  set (A := dot_fl vx vy vz dx' dy' dz') in *.
  assert (HN2 : 0 <= N2).
  { unfold N2. pose proof (Rle_0_sqr (hx - rx)). pose proof (Rle_0_sqr (hy - ry)).
    pose proof (Rle_0_sqr (hz - rz)). unfold Rsqr in *. lra. }
  pose proof (u_mul N2 HN2) as UN2.
  apply Rabs_le_inv in NRM.
  assert (HN2l : / 2199023255552 <= N2).
  { pose proof e0_small. generalize dependent N2. intros N2 NRM UN2. clearbody d2. lra. }
  set (n := sqrt N2).
  assert (Hnn : n * n = N2) by (apply sqrt_sqrt; lra).
  assert (Hn0 : 0 <= n) by apply sqrt_pos.
  assert (Hnl : / 2097152 <= n).
  { unfold n. rewrite <- (sqrt_square (/ 2097152)) by lra. apply sqrt_le_1_alt. lra. }
  assert (HN2u : N2 <= 350 * 350).
  { pose proof (sq_le _ _ Dx). pose proof (sq_le _ _ Dy). pose proof (sq_le _ _ Dz). unfold N2. lra. }
  assert (Hnu : n <= 350).
  { unfold n. rewrite <- (sqrt_square 350) by lra. apply sqrt_le_1_alt. lra. }
  (* Cauchy-Schwarz: S <= vr n *)
  assert (HS : S <= vr * n).
  { pose proof (abs_dot_sq vx vy vz (hx - rx) (hy - ry) (hz - rz)) as CS. fold S N2 in CS.
    assert (SS : S * S <= (vr * n) * (vr * n)).
    { replace ((vr * n) * (vr * n)) with ((vr * vr) * (n * n)) by ring. rewrite Hnn.
      eapply Rle_trans. exact CS. apply Rmult_le_compat_r; lra. }
    assert (0 <= vr * n) by (apply Rmult_le_pos; lra).
    pose proof (abs_le_of_sq S (vr * n) ltac:(lra) SS). pose proof (Rle_abs S). lra. }
  (* the square root *)
  assert (Hd20 : 0 <= d2) by lra.
  pose proof (sqrt_close d2 N2 Hd20 ltac:(lra)) as SQ. fold n in SQ.
  set (E := 1300 * 2097152 * e0 + e0).
  assert (HSQ : Rabs (sqrt d2 - n) <= 8 * u * n + E).
  { eapply Rle_trans. exact SQ. unfold Rdiv.
    assert (Hinv : / n <= 2097152).
    { rewrite <- (Rinv_inv 2097152). apply Rinv_le_contravar; lra. }
    assert (Rabs (d2 - N2) <= 8 * u * N2 + 1300 * e0) by (apply Rabs_le; lra).
    assert (Rabs (d2 - N2) * / n <= (8 * u * N2 + 1300 * e0) * / n)
      by (apply Rmult_le_compat_r; [left; apply Rinv_0_lt_compat; lra | lra]).
    assert (Hid : (8 * u * N2 + 1300 * e0) * / n = 8 * u * n + 1300 * e0 * / n)
      by (rewrite <- Hnn; field; lra).
    assert (1300 * e0 * / n <= 1300 * e0 * 2097152) by (apply Rmult_le_compat_l; lra).
    unfold E. lra. }
  pose proof (rnd_err (sqrt d2)) as HL. rewrite (Rabs_pos_eq (sqrt d2)) in HL by apply sqrt_pos.
  assert (HW : Rabs (rnd (vr * (phi - / 1048576)) - vr * (phi - / 1048576)) <= u * vr + e0).
  { eapply Rle_trans. apply rnd_err. rewrite Rabs_mult, (Rabs_pos_eq vr) by lra.
    assert (Rabs (phi - / 1048576) <= 1) by (apply Rabs_le; lra).
    assert (vr * Rabs (phi - / 1048576) <= vr * 1) by (apply Rmult_le_compat_l; lra).
    assert (u * (vr * Rabs (phi - / 1048576)) <= u * (vr * 1)) by (apply Rmult_le_compat_l; lra). lra. }
  assert (HR : rnd (rnd (vr * (phi - / 1048576)) * rnd (sqrt d2))
               <= rnd (vr * (phi - / 1048576)) * rnd (sqrt d2)
                  + u * Rabs (rnd (vr * (phi - / 1048576)) * rnd (sqrt d2)) + e0).
  { pose proof (rnd_err (rnd (vr * (phi - / 1048576)) * rnd (sqrt d2))) as X. apply Rabs_le_inv in X. lra. }
  apply Rabs_le_inv in DOT.
  apply (combine t A S n (rnd (sqrt d2)) (sqrt d2) (rnd (vr * (phi - / 1048576)))
                 (rnd (rnd (vr * (phi - / 1048576)) * rnd (sqrt d2))) vr phi E); try lra.
  all: unfold E; lra.
Qed.

(* Column 8 (phi = 1): over the reals, |v| <= v_r bounds the speed toward
   the person by v_r (Cauchy-Schwarz). *)
Theorem fallback_sound : forall vx vy vz dx dy dz vr, 0 <= vr ->
  vx * vx + vy * vy + vz * vz <= vr * vr ->
  vx * dx + vy * dy + vz * dz <= vr * sqrt (dx * dx + dy * dy + dz * dz).
Proof.
  intros vx vy vz dx dy dz vr Hvr V.
  pose proof (abs_dot_sq vx vy vz dx dy dz) as CS.
  set (N2 := dx * dx + dy * dy + dz * dz) in *.
  assert (HN2 : 0 <= N2).
  { unfold N2. pose proof (Rle_0_sqr dx). pose proof (Rle_0_sqr dy). pose proof (Rle_0_sqr dz).
    unfold Rsqr in *. lra. }
  set (S := Rabs vx * Rabs dx + Rabs vy * Rabs dy + Rabs vz * Rabs dz) in *.
  assert (Hnn : sqrt N2 * sqrt N2 = N2) by (apply sqrt_sqrt; lra).
  pose proof (sqrt_pos N2).
  assert (SS : S * S <= (vr * sqrt N2) * (vr * sqrt N2)).
  { replace ((vr * sqrt N2) * (vr * sqrt N2)) with ((vr * vr) * (sqrt N2 * sqrt N2)) by ring.
    rewrite Hnn. eapply Rle_trans. exact CS. apply Rmult_le_compat_r; lra. }
  assert (0 <= vr * sqrt N2) by (apply Rmult_le_pos; lra).
  pose proof (abs_le_of_sq S (vr * sqrt N2) ltac:(lra) SS).
  assert (vx * dx + vy * dy + vz * dz <= S).
  { unfold S. pose proof (Rle_abs (vx * dx)). pose proof (Rle_abs (vy * dy)). pose proof (Rle_abs (vz * dz)).
    rewrite !Rabs_mult in *. lra. }
  pose proof (Rle_abs S). lra.
Qed.
