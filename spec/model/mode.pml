/* The kernel's mode state machine: ssm::detail::mode_transition and the
 * fault latch / reset of ssm_monitor_step and ssm_monitor_reset
 * (kernel/src/monitor.cpp), with the C++ names. Time is discrete: each step
 * advances by dt in {0, 1} ticks; HOLD is the hold time in ticks
 * (pending_since_ns is abstracted to `held`, the ticks since the pending
 * period began, saturating at HOLD). Inputs of a step are chosen freely:
 * raw (the step's data mode), relaxed (the same with the hysteresis margin,
 * never less severe than raw), fault (any fault of the step) and stale (one
 * kind of fault, named to state property never_normal_when_stale).
 * Checked by proofs/check_proofs.py: spin -a, then pan -a -N each property.
 * Verifies: REQ-KER-011, REQ-KER-012, REQ-KER-022, REQ-KER-023, INV-08, INV-09, INV-10
 * SPDX-License-Identifier: Apache-2.0 */

#define SSM_MODE_STOP    0
#define SSM_MODE_REDUCED 1
#define SSM_MODE_NORMAL  2
#define HOLD 2

byte mode = SSM_MODE_STOP;
bit  pending = 0;
byte pending_mode = SSM_MODE_STOP;
byte held = 0;
bit  latched_faults = 0;
bit  manual_restart;

/* the last step's inputs, kept for the properties */
byte raw, relaxed, dt;
bit  fault, stale, fault_active;
bit  stepped = 0;
byte prev_mode;

/* independent observers: ticks of continuous clearance out of STOP, and
 * whether a fault has occurred since the last reset */
bit  obs_on = 0;
byte obs_clear = 0;
bit  obs_fault_since_reset = 0;

inline min_mode(a, b, r) { if :: a <= b -> r = a :: else -> r = b fi }

/* ssm::detail::mode_transition(s, raw, relaxed, fault, now, hold) */
inline mode_transition() {
  if
  :: fault_active -> mode = SSM_MODE_STOP; pending = 0
  :: else ->
     if
     :: raw < mode -> mode = raw; pending = 0                 /* more severe: at once */
     :: else ->
        if
        :: relaxed <= mode -> pending = 0                      /* not clear by the margin */
        :: else ->
           if
           :: pending == 0 -> pending = 1; held = 0; pending_mode = relaxed
           :: else -> min_mode(pending_mode, relaxed, pending_mode);
                      if :: held + dt >= HOLD -> held = HOLD :: else -> held = held + dt fi
           fi;
           if
           :: held >= HOLD -> mode = pending_mode; pending = 0
           :: else -> skip
           fi
        fi
     fi
  fi
}

active proctype monitor() {
  if :: manual_restart = 1 :: manual_restart = 0 fi;
  do
  :: atomic {                                          /* ssm_monitor_step */
       prev_mode = mode;
       if :: raw = SSM_MODE_STOP :: raw = SSM_MODE_REDUCED :: raw = SSM_MODE_NORMAL fi;
       if :: relaxed = raw
          :: raw >= SSM_MODE_REDUCED -> relaxed = raw - 1
          :: raw == SSM_MODE_NORMAL -> relaxed = SSM_MODE_STOP
       fi;
       if :: fault = 0 :: fault = 1 fi;
       if :: stale = 0 :: stale = 1 fi;
       if :: dt = 0 :: dt = 1 fi;
       if :: (fault || stale) -> raw = SSM_MODE_STOP; relaxed = SSM_MODE_STOP :: else -> skip fi;
       if :: manual_restart && (fault || stale) -> latched_faults = 1 :: else -> skip fi;
       fault_active = fault || stale || latched_faults;
       /* observers */
       if :: (fault || stale) -> obs_fault_since_reset = 1 :: else -> skip fi;
       if
       :: prev_mode == SSM_MODE_STOP && relaxed > SSM_MODE_STOP && !fault_active ->
          if :: obs_on == 0 -> obs_on = 1; obs_clear = 0
             :: else -> if :: obs_clear + dt >= HOLD -> obs_clear = HOLD :: else -> obs_clear = obs_clear + dt fi
          fi
       :: else -> obs_on = 0; obs_clear = 0
       fi;
       mode_transition();
       stepped = 1
     }
  :: atomic {                                          /* ssm_monitor_reset */
       latched_faults = 0; mode = SSM_MODE_STOP; pending = 0; pending_mode = SSM_MODE_STOP;
       held = 0; obs_on = 0; obs_clear = 0; obs_fault_since_reset = 0; stepped = 0
     }
  od
}

/* A violating input gives STOP in the same step (and, generally, the mode is
 * never less severe than the step's data). */
ltl violation_stops_same_step { [] (stepped -> (mode <= raw && (raw == SSM_MODE_STOP -> mode == SSM_MODE_STOP))) }
/* Never NORMAL (indeed always STOP) while data is stale or a fault is present or latched. */
ltl never_normal_when_stale { [] (stepped && (stale || fault || latched_faults) -> mode == SSM_MODE_STOP) }
/* Leaving STOP requires a clear hold period. */
ltl leave_stop_needs_hold { [] (stepped && prev_mode == SSM_MODE_STOP && mode != SSM_MODE_STOP -> obs_clear >= HOLD) }
/* With manual restart, any fault holds STOP until an explicit reset. */
ltl latch_holds_until_reset { [] ((manual_restart && obs_fault_since_reset && stepped) -> mode == SSM_MODE_STOP) }
