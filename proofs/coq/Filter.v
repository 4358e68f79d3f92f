(* The exact passes' filter (REQ-KER-008, kernel/src/monitor.cpp
   track_column, track_present and eval_present's column test): the
   smallest-margin search computes a pair's square root only when the
   filter admits it, so the filter must never skip a pair whose margin
   could be below the smallest margin t found so far. With A = 2^-20 and
     bb = fl(fl(fl(Sx + ext) + t) + A),
   a pair (threshold S <= Sx, path ext) is skipped only when bb >= 2^-19
   and fl(bb * bb) <= d2 (its squared distance); filter_sound shows that
   then its margin fl(fl(fl(sqrt d2) - ext) - S) is at least t, so it
   cannot replace the tracker (a strictly smaller margin replaces it,
   REQ-KER-008). filter_sound_present is the same with ext = 0, as the
   passes of a person with every keypoint present compute it:
   bb = fl(fl(Sx + t) + A) and the margin fl(fl(sqrt d2) - S).
   Flocq's binary64 rounding to nearest (FLT_exp (-1074) 53, subnormals
   included); the helpers (rnd, u, e0, rnd_err', sqrt_close) are those of
   Directed.v. Ranges: S_d and the column's largest S_d in [0, 64] (each of
   its six terms within SSM_MAX_OFFSET_M = 10), ext in [0, 256] (the
   skeleton path, at most 31 * SSM_MAX_LIMB_M = 93, or a reach bound's
   extent), t in [-512, 2^21] (a margin of coordinates within 100 m, or the
   tracker's start, 10^6).
   (REQ-KER-008's proof citation is in proofs/check_proofs.py, the test that runs this file.)
   SPDX-License-Identifier: Apache-2.0 *)
Require Import Reals Lra Psatz.
From Flocq Require Import Core.
Require Import SSM.Directed.
Open Scope R_scope.

Definition slack : R := / 1048576.
Definition least : R := / 524288.

Lemma rnd_mono : forall x y, x <= y -> rnd x <= rnd y.
Proof.
  intros x y H. unfold rnd. apply round_le; [apply FLT_exp_valid; reflexivity | apply valid_rnd_N | exact H].
Qed.

Lemma rnd_id : forall x, generic_format radix2 (FLT_exp (-1074) 53) x -> rnd x = x.
Proof.
  intros x H. unfold rnd. apply round_generic; auto with typeclass_instances.
Qed.

Lemma rnd_lo : forall x X, Rabs x <= X -> x - (u * X + e0) <= rnd x.
Proof. intros x X H. pose proof (rnd_err' x X H) as E. apply Rabs_le_inv in E. lra. Qed.

Lemma rnd_hi : forall x X, Rabs x <= X -> rnd x <= x + (u * X + e0).
Proof. intros x X H. pose proof (rnd_err' x X H) as E. apply Rabs_le_inv in E. lra. Qed.

Lemma abs_in : forall x a b, -b <= a -> a <= x <= b -> Rabs x <= b.
Proof. intros x a b H1 H2. apply Rabs_le. lra. Qed.

Theorem filter_sound : forall S Sx ext t d2,
  0 <= S <= Sx -> Sx <= 64 -> 0 <= ext <= 256 -> -512 <= t <= 2097152 ->
  generic_format radix2 (FLT_exp (-1074) 53) t ->
  least <= rnd (rnd (rnd (Sx + ext) + t) + slack) ->
  rnd (rnd (rnd (rnd (Sx + ext) + t) + slack) * rnd (rnd (rnd (Sx + ext) + t) + slack)) <= d2 ->
  t <= rnd (rnd (rnd (sqrt d2) - ext) - S).
Proof.
  intros S Sx ext t d2 HS HSx He Ht Hf Hbb Hq.
  pose proof u_bounds as U. pose proof e0_pos as E0. pose proof e0_small as E0s.
  set (s := rnd (Sx + ext)) in *.
  set (b := rnd (s + t)) in *.
  set (bb := rnd (b + slack)) in *.
  set (q := rnd (bb * bb)) in *.
  unfold slack, least in *.
  assert (Hs1 : Sx + ext - (u * 512 + e0) <= s) by (apply rnd_lo; apply (abs_in _ 0); lra).
  assert (Hs2 : s <= Sx + ext + (u * 512 + e0)) by (apply rnd_hi; apply (abs_in _ 0); lra).
  assert (Hb1 : s + t - (u * 4194304 + e0) <= b) by (apply rnd_lo; apply (abs_in _ (-1024)); lra).
  assert (Hb2 : b <= s + t + (u * 4194304 + e0)) by (apply rnd_hi; apply (abs_in _ (-1024)); lra).
  assert (Hc1 : b + / 1048576 - (u * 8388608 + e0) <= bb)
    by (apply rnd_lo; apply (abs_in _ (-2048)); lra).
  assert (Hc2 : bb <= b + / 1048576 + (u * 8388608 + e0))
    by (apply rnd_hi; apply (abs_in _ (-2048)); lra).
  assert (Hbb0 : 0 < bb) by lra.
  assert (Hbbm : bb <= 8388608) by lra.
  (* q is within u bb^2 + e0 of bb^2, so sqrt q within u bb + e0 / bb of bb *)
  assert (Hq0 : 0 <= q).
  { unfold q. rewrite <- (round_0 radix2 (FLT_exp (-1074) 53) ZnearestE). fold (rnd 0).
    apply rnd_mono. nra. }
  pose proof (rnd_err (bb * bb)) as Eq. fold q in Eq.
  rewrite (Rabs_pos_eq (bb * bb)) in Eq by nra.
  pose proof (sqrt_close q (bb * bb) Hq0 ltac:(nra)) as Sq.
  rewrite sqrt_square in Sq by lra.
  assert (Hdiv : Rabs (q - bb * bb) / bb <= u * bb + e0 * 524288).
  { apply (Rmult_le_reg_r bb); [lra|]. unfold Rdiv. rewrite Rmult_assoc, Rinv_l by lra.
    assert (e0 <= e0 * 524288 * bb) by nra. nra. }
  assert (Hub : u * bb <= u * 8388608) by (apply Rmult_le_compat_l; lra).
  assert (Hsq : bb - (u * 8388608 + e0 * 524288) <= sqrt q).
  { apply Rabs_le_inv in Sq. lra. }
  assert (Hsq2 : sqrt q <= 16777216).
  { apply Rabs_le_inv in Sq. lra. }
  assert (Hr1 : sqrt q - (u * 16777216 + e0) <= rnd (sqrt q))
    by (apply rnd_lo; rewrite Rabs_pos_eq by apply sqrt_pos; lra).
  assert (Hr2 : rnd (sqrt q) <= 16777217).
  { assert (rnd (sqrt q) <= sqrt q + (u * 16777216 + e0))
      by (apply rnd_hi; rewrite Rabs_pos_eq by apply sqrt_pos; lra). lra. }
  assert (Hr0 : 0 <= rnd (sqrt q)).
  { rewrite <- (round_0 radix2 (FLT_exp (-1074) 53) ZnearestE). fold (rnd 0).
    apply rnd_mono. apply sqrt_pos. }
  assert (Hy1 : rnd (sqrt q) - ext - (u * 33554432 + e0) <= rnd (rnd (sqrt q) - ext))
    by (apply rnd_lo; apply (abs_in _ (-256)); lra).
  (* the chain: rnd (rnd (sqrt q) - ext) - S >= t + 2^-20 - (the errors) > t *)
  assert (Hkey : t <= rnd (rnd (sqrt q) - ext) - S) by lra.
  assert (Hm : rnd (rnd (rnd (sqrt q) - ext) - S) <= rnd (rnd (rnd (sqrt d2) - ext) - S)).
  { apply rnd_mono. apply Rplus_le_compat_r. apply rnd_mono. apply Rplus_le_compat_r.
    apply rnd_mono. apply sqrt_le_1_alt. exact Hq. }
  rewrite <- (rnd_id t Hf). eapply Rle_trans; [apply rnd_mono; exact Hkey | exact Hm].
Qed.

Theorem filter_sound_present : forall S Sx t d2,
  0 <= S <= Sx -> Sx <= 64 -> -512 <= t <= 2097152 ->
  generic_format radix2 (FLT_exp (-1074) 53) Sx ->
  generic_format radix2 (FLT_exp (-1074) 53) t ->
  least <= rnd (rnd (Sx + t) + slack) ->
  rnd (rnd (rnd (Sx + t) + slack) * rnd (rnd (Sx + t) + slack)) <= d2 ->
  t <= rnd (rnd (sqrt d2) - S).
Proof.
  intros S Sx t d2 HS HSx Ht FSx Ft Hbb Hq.
  assert (Z : forall x, generic_format radix2 (FLT_exp (-1074) 53) x -> rnd (x - 0) = x).
  { intros x Hx. rewrite Rminus_0_r. apply rnd_id. exact Hx. }
  assert (R0 : rnd (Sx + 0) = Sx) by (rewrite Rplus_0_r; apply rnd_id; exact FSx).
  assert (G : generic_format radix2 (FLT_exp (-1074) 53) (rnd (sqrt d2))).
  { unfold rnd. apply generic_format_round; [apply FLT_exp_valid; reflexivity | apply valid_rnd_N]. }
  rewrite <- (Z _ G).
  apply (filter_sound S Sx 0 t d2); [lra | lra | lra | lra | exact Ft | rewrite R0; exact Hbb |
                                     rewrite R0; exact Hq].
Qed.
