(* Geometry of keypoint separation monitoring, over R^3 with the Euclidean
   norm (Coq standard library reals, nothing admitted).
   Proves: INV-11 (the paper's Section III-D claim), INV-12 (the skeleton
   bound for missing keypoints), INV-13 (the reachability bound, alone and
   beside the skeleton bound), INV-03 and INV-04 (monotonicity of the
   decision). See proofs/README.md for the mapping to code and assumptions.
   SPDX-License-Identifier: Apache-2.0 *)
Require Import Reals Lra Psatz List.
Import ListNotations.
Open Scope R_scope.

Record V3 := mkV { vx : R; vy : R; vz : R }.
Definition sub (a b : V3) : V3 := mkV (vx a - vx b) (vy a - vy b) (vz a - vz b).
Definition n2 (a : V3) : R := vx a * vx a + vy a * vy a + vz a * vz a.
Definition dot (a b : V3) : R := vx a * vx b + vy a * vy b + vz a * vz b.
Definition dist (a b : V3) : R := sqrt (n2 (sub a b)).

Lemma n2_nonneg : forall a, 0 <= n2 a.
Proof. intros [x y z]; unfold n2; simpl; nra. Qed.

Lemma dist_nonneg : forall a b, 0 <= dist a b.
Proof. intros; apply sqrt_pos. Qed.

Lemma dist_sym : forall a b, dist a b = dist b a.
Proof. intros [ax ay az] [bx by0 bz]; unfold dist, n2, sub; simpl; f_equal; ring. Qed.

(* Cauchy-Schwarz through Lagrange's identity. *)
Lemma dot_le : forall u v, dot u v <= sqrt (n2 u) * sqrt (n2 v).
Proof.
  intros [ux uy uz] [wx wy wz]; unfold dot, n2; simpl.
  rewrite <- sqrt_mult by nra.
  destruct (Rle_or_lt (ux * wx + uy * wy + uz * wz) 0) as [Hle | Hgt].
  - apply Rle_trans with 0; [lra | apply sqrt_pos].
  - rewrite <- (sqrt_pow2 (ux * wx + uy * wy + uz * wz)) by lra.
    apply sqrt_le_1_alt.
    assert (L : (ux * ux + uy * uy + uz * uz) * (wx * wx + wy * wy + wz * wz)
                - (ux * wx + uy * wy + uz * wz) ^ 2
              = (uy * wz - uz * wy) ^ 2 + (uz * wx - ux * wz) ^ 2 + (ux * wy - uy * wx) ^ 2) by ring.
    assert (S : 0 <= (uy * wz - uz * wy) ^ 2 + (uz * wx - ux * wz) ^ 2 + (ux * wy - uy * wx) ^ 2)
      by (repeat apply Rplus_le_le_0_compat; apply pow2_ge_0).
    lra.
Qed.

Lemma triangle : forall a b c, dist a c <= dist a b + dist b c.
Proof.
  intros a b c; unfold dist.
  set (u := sub a b); set (v := sub b c).
  assert (E : n2 (sub a c) = n2 u + 2 * dot u v + n2 v)
    by (unfold u, v, n2, dot, sub; simpl; ring).
  rewrite E.
  assert (Hu := n2_nonneg u); assert (Hv := n2_nonneg v).
  assert (Hd := dot_le u v).
  assert (Su := sqrt_sqrt (n2 u) Hu); assert (Sv := sqrt_sqrt (n2 v) Hv).
  assert (Pu := sqrt_pos (n2 u)); assert (Pv := sqrt_pos (n2 v)).
  rewrite <- (sqrt_pow2 (sqrt (n2 u) + sqrt (n2 v))) by lra.
  apply sqrt_le_1_alt; nra.
Qed.

(* INV-11, the paper's Section III-D: if every body point lies within its
   keypoint's compensation coefficient and the keypoint pair is farther apart
   than S_d = h_compen + S_g + r_compen (the kernel runs only then: equality
   is a violation), every pair of body points keeps more than S_g. *)
Theorem separation_guaranteed :
  forall (kh kr bh br : V3) (hc rc sg : R),
    dist bh kh <= hc -> dist br kr <= rc ->
    hc + sg + rc < dist kh kr ->
    sg < dist bh br.
Proof.
  intros kh kr bh br hc rc sg Hh Hr Hk.
  assert (T1 := triangle kh bh kr).
  assert (T2 := triangle bh br kr).
  rewrite (dist_sym kh bh) in T1.
  lra.
Qed.

(* INV-12, the skeleton bound (REQ-KER-024): a missing keypoint x lies within
   the summed limb lengths L of its present neighbour p; if the pair (p, kr)
   is farther apart than S_d + L, every body point b of the missing keypoint
   keeps more than S_g from every body point br of kr. *)
Theorem skeleton_bound_sound :
  forall (x p kr b br : V3) (L hc rc sg : R),
    dist x p <= L -> dist b x <= hc -> dist br kr <= rc ->
    hc + sg + rc + L < dist p kr ->
    sg < dist b br.
Proof.
  intros x p kr b br L hc rc sg Hx Hb Hr Hk.
  assert (T1 := triangle p x kr).
  assert (T2 := triangle x b kr).
  assert (T3 := triangle b br kr).
  rewrite (dist_sym p x) in T1.
  rewrite (dist_sym x b) in T2.
  lra.
Qed.

(* INV-13, the reachability bound (REQ-KER-072): a keypoint whose trajectory
   x moves no faster than v (the human-speed assumption, ASM-11) and that was
   seen at time t0 is, at time t >= t0, within v (t - t0) of where it was
   seen; if that place is farther from kr than S_d + v (t - t0), every body
   point b of the keypoint keeps more than S_g from every body point br of kr. *)
Theorem reach_bound_sound :
  forall (x : R -> V3) (v t0 t : R) (kr b br : V3) (hc rc sg : R),
    (forall s u, dist (x s) (x u) <= v * Rabs (s - u)) ->
    t0 <= t ->
    dist b (x t) <= hc -> dist br kr <= rc ->
    hc + sg + rc + v * (t - t0) < dist (x t0) kr ->
    sg < dist b br.
Proof.
  intros x v t0 t kr b br hc rc sg Hv Ht Hb Hr Hk.
  assert (Hx : dist (x t) (x t0) <= v * (t - t0)).
  { rewrite <- (Rabs_right (t - t0)) by lra. apply Hv. }
  exact (skeleton_bound_sound (x t) (x t0) kr b br (v * (t - t0)) hc rc sg Hx Hb Hr Hk).
Qed.

(* INV-13, both bounds: when the keypoint lies within L1 of p1 (the skeleton
   bound) and within L2 of p2 (the reach bound), a pair that clears either
   bound keeps its separation; so the kernel may count a pair as violated
   only when it violates both (the larger of the two lower bounds). *)
Theorem two_bounds_sound :
  forall (x p1 p2 kr b br : V3) (L1 L2 hc rc sg : R),
    dist x p1 <= L1 -> dist x p2 <= L2 ->
    dist b x <= hc -> dist br kr <= rc ->
    (hc + sg + rc + L1 < dist p1 kr \/ hc + sg + rc + L2 < dist p2 kr) ->
    sg < dist b br.
Proof.
  intros x p1 p2 kr b br L1 L2 hc rc sg H1 H2 Hb Hr [Hk | Hk].
  - exact (skeleton_bound_sound x p1 kr b br L1 hc rc sg H1 Hb Hr Hk).
  - exact (skeleton_bound_sound x p2 kr b br L2 hc rc sg H2 Hb Hr Hk).
Qed.

(* A faster human never relaxes the reach bound's verdict: the widened
   threshold grows with v, so a pair violated at v is violated at v' >= v. *)
Lemma reach_threshold_mono : forall (sd v v' age d : R),
  0 <= age -> v <= v' -> d <= sd + v * age -> d <= sd + v' * age.
Proof. intros; nra. Qed.

(* The decision of one pair: 0 = STOP, 1 = REDUCED, 2 = NORMAL. *)
Definition level (d td tr : R) : nat :=
  if Rle_dec d td then 0%nat else if Rle_dec d tr then 1%nat else 2%nat.

(* INV-03: a closer pair never gets a less severe level. *)
Lemma level_mono_distance : forall d d' td tr,
  d' <= d -> (level d' td tr <= level d td tr)%nat.
Proof.
  intros d d' td tr H; unfold level.
  destruct (Rle_dec d td); destruct (Rle_dec d' td); try lia;
  destruct (Rle_dec d tr); destruct (Rle_dec d' tr); try lia; lra.
Qed.

(* INV-04: larger thresholds never give a less severe level. *)
Lemma level_mono_thresholds : forall d td tr td' tr',
  td <= td' -> tr <= tr' -> (level d td' tr' <= level d td tr)%nat.
Proof.
  intros d td tr td' tr' H1 H2; unfold level.
  destruct (Rle_dec d td); destruct (Rle_dec d td'); try lia;
  destruct (Rle_dec d tr); destruct (Rle_dec d tr'); try lia; lra.
Qed.

(* The mode of a step: the most severe level over all pairs (d, S_d, S_d_red);
   NORMAL when there is no pair. *)
Definition mode (ps : list (R * R * R)) : nat :=
  fold_right (fun '(d, td, tr) m => Nat.min (level d td tr) m) 2%nat ps.

(* A pointwise change that makes every pair closer or its thresholds larger. *)
Definition more_severe (p q : R * R * R) : Prop :=
  let '(d, td, tr) := p in let '(d', td', tr') := q in d' <= d /\ td <= td' /\ tr <= tr'.

Lemma level_mono : forall d td tr d' td' tr',
  d' <= d -> td <= td' -> tr <= tr' -> (level d' td' tr' <= level d td tr)%nat.
Proof.
  intros.
  apply Nat.le_trans with (level d td' tr').
  - apply level_mono_distance; assumption.
  - apply level_mono_thresholds; assumption.
Qed.

(* INV-03 and INV-04 for the whole step. *)
Theorem mode_monotone : forall ps qs,
  Forall2 more_severe ps qs -> (mode qs <= mode ps)%nat.
Proof.
  intros ps qs H; induction H as [| [[d td] tr] [[d' td'] tr'] ps qs Hpq _ IH]; simpl.
  - lia.
  - destruct Hpq as [Hd [Ht Hr]].
    assert (Hl := level_mono d td tr d' td' tr' Hd Ht Hr).
    lia.
Qed.

(* Equality counts as a violation: at d = S_d the level is STOP. *)
Lemma equality_is_violation : forall td tr, level td td tr = 0%nat.
Proof. intros; unfold level; destruct (Rle_dec td td); [reflexivity | lra]. Qed.
