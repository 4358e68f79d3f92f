(* The iso15066 speed table's entries are upper bounds of the real protective
   separation distance (REQ-CFG-014, adapters/config/src/iso15066.cpp
   iso_speed_table). Over the reals, nothing admitted.
   The Gappa proofs proofs/gappa/iso_table_decel.g and iso_table_given.g bound
   the binary64 formula's error, |a_fl - a| <= e and |b_fl - b| <= e, where a
   is S_p with the human speed 2.0 m/s and b with 1.6 m/s (binary64 1.6 is
   above the real 1.6, and S_p grows with the human speed, so b bounds ISO
   13855's value); iso_table_margin.g bounds the rounding of adding the margin.
   Here: the ISO 13855 choice made on the rounded values (iso13855 below, as
   the adapter's terms() makes it) costs no more than e, so each entry is at
   least the real value plus M = 2^-31 m, the slack the kernel's own proofs may
   draw on. See proofs/README.md.
   SPDX-License-Identifier: Apache-2.0 *)
Require Import Reals Lra.
Open Scope R_scope.

(* ISO 13855: S with K = 2.0 m/s when at most 0.5 m, else S with K = 1.6 m/s
   but not below 0.5 m; a is the former, b the latter (b <= a). *)
Definition iso13855 (a b : R) : R :=
  if Rle_dec a (1/2) then a else Rmax (1/2) b.

Lemma iso13855_mono_b : forall a b b', b <= b' -> iso13855 a b <= iso13855 a b'.
Proof.
  intros a b b' H; unfold iso13855.
  destruct (Rle_dec a (1/2)); [lra|]. unfold Rmax.
  destruct (Rle_dec (1/2) b); destruct (Rle_dec (1/2) b'); lra.
Qed.

(* The choice made on rounded values: never more than e below the real one. *)
Lemma iso13855_rounded : forall a b af bf e,
  0 <= e -> b <= a -> a - e <= af -> b - e <= bf ->
  iso13855 a b - e <= iso13855 af bf.
Proof.
  intros a b af bf e He Hba Ha Hb; unfold iso13855, Rmax.
  destruct (Rle_dec a (1/2)); destruct (Rle_dec af (1/2));
    destruct (Rle_dec (1/2) b); destruct (Rle_dec (1/2) bf); lra.
Qed.

(* Entry = fl(S_fl + 1e-9), S_fl the rounded formula or the rounded ISO 13855
   choice; e bounds the formula's error (2^-33, the Gappa goals) and e' the
   margin's rounding (2^-37). *)
Theorem table_entry_sound : forall s sf entry e e',
  s - e <= sf -> sf + 1/1000000000 - e' <= entry ->
  e = / 8589934592 -> e' = / 137438953472 ->
  s + / 2147483648 <= entry.
Proof. intros s sf entry e e' H1 H2 He He'; subst e e'; lra. Qed.

Theorem table_entry_sound_iso13855 : forall a b biso af bf entry e e',
  0 <= e -> biso <= b -> b <= a -> a - e <= af -> b - e <= bf ->
  iso13855 af bf + 1/1000000000 - e' <= entry ->
  e = / 8589934592 -> e' = / 137438953472 ->
  iso13855 a biso + / 2147483648 <= entry.
Proof.
  intros a b biso af bf entry e e' He0 Hbi Hba Ha Hb Hent He He'.
  pose proof (iso13855_mono_b a biso b Hbi).
  pose proof (iso13855_rounded a b af bf e He0 Hba Ha Hb).
  subst e e'; lra.
Qed.
