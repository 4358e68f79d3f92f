/* The safety channel's sequence and timeout logic (spec/channel.md): the
 * receiving check's order and time checks (check_order in
 * kernel/src/channel.cpp), the timeout of take(), and the monitor step's
 * STOP on any channel fault with the automatic restart's hold
 * (ssm_monitor_step_channel), with the C++ names. The header and CRC checks
 * are abstracted to two flags a faulty network can set on a message
 * (m_corrupt: the CRC or format check fails; m_wrong: the source,
 * destination or kind check fails); the rest is the code's logic.
 *
 * One process: each round the sender may send, the network may deliver the
 * first or (reordering) the second of two messages in flight, lose one,
 * corrupt or misaddress one, replay the last delivered message, or let one
 * tick pass; then, in one indivisible step, the receiver checks what was
 * delivered and the monitor steps. Times are ticks; the horizon bounds the
 * state space. Data is always clear: every STOP here is the channel's.
 * Checked by proofs/check_proofs.py: spin -a, then pan -a -N each property.
 * Verifies: REQ-CHN-005, REQ-CHN-006, REQ-CHN-007
 * SPDX-License-Identifier: Apache-2.0 */

#define MAXSEQ   4
#define HORIZON  5
#define MAXDELAY 1
#define TIMEOUT  2
#define HOLD     2

#define SSM_CHAN_OK          0
#define SSM_CHAN_CORRUPT     1
#define SSM_CHAN_WRONG_SOURCE 3
#define SSM_CHAN_REPEATED    6
#define SSM_CHAN_REORDERED   7
#define SSM_CHAN_LOST        8
#define SSM_CHAN_STALE       9

#define STOP 0
#define RUN  1

byte now = 0;
bit  tick = 0;

/* the sender: the last sequence number used */
byte sent = 0;

/* the network: up to two messages in flight, and the last one delivered */
byte nq = 0;
byte q_seq[2];
byte q_send[2];
bit  q_corrupt[2];
bit  q_wrong[2];
bit  have_d = 0;
byte d_seq, d_send;

/* the message delivered this round */
bit  delivered = 0;
byte m_seq, m_send;
bit  m_corrupt, m_wrong;

/* the receiver (ssm_channel_rx) */
bit  have_seq = 0;
byte last_seq = 0;
byte last_send = 0;
bit  have_valid = 0;
byte last_valid_ns = 0;
bit  pending = 0;

/* the monitor */
byte mode = STOP;
bit  holding = 0;
byte clear_since = 0;

/* this round's results, kept for the properties */
byte result = SSM_CHAN_OK;
bit  accepted = 0;
bit  refused = 0;
bit  timed_out = 0;

/* independent observers: the sequence number last accepted before this
 * round, whether a fault was reported since that acceptance (both as they
 * were before this round), and the last instant the channel was faulty */
byte obs_acc = 0;
bit  obs_fault = 0;
byte obs_prev = 0;
bit  obs_fault_before = 0;
byte obs_fault_at = 0;

/* check_order() and the accept / refuse of ssm_channel_receive */
inline receive() {
    if
    :: m_corrupt -> result = SSM_CHAN_CORRUPT
    :: else ->
        if
        :: m_wrong -> result = SSM_CHAN_WRONG_SOURCE
        :: else ->
            if
            :: have_seq && m_seq == last_seq -> result = SSM_CHAN_REPEATED
            :: else ->
                if
                :: have_seq && (m_seq < last_seq || m_send < last_send) -> result = SSM_CHAN_REORDERED
                :: else ->
                    if
                    :: have_seq && m_seq != last_seq + 1 -> result = SSM_CHAN_LOST
                    :: else -> result = SSM_CHAN_OK
                    fi;
                    have_seq = 1; last_seq = m_seq; last_send = m_send;
                    if
                    :: result == SSM_CHAN_OK && (m_send > now || now - m_send > MAXDELAY) ->
                        result = SSM_CHAN_STALE
                    :: else -> skip
                    fi
                fi
            fi
        fi
    fi;
    if
    :: result == SSM_CHAN_OK -> have_valid = 1; last_valid_ns = now; accepted = 1
    :: else -> pending = 1; refused = 1
    fi
}

/* take() and ssm_monitor_step_channel with the automatic restart and data
 * that is always clear: STOP on a pending fault, a timeout or nothing
 * accepted yet; out of STOP only after HOLD ticks of clear steps
 * (mode_transition: pending, pending_since_ns; here holding, clear_since) */
inline monitor() {
    timed_out = (now < last_valid_ns || now - last_valid_ns > TIMEOUT);
    if
    :: pending || timed_out || !have_valid -> mode = STOP; holding = 0
    :: else ->
        if
        :: mode == STOP ->
            if
            :: !holding -> holding = 1; clear_since = now
            :: else -> skip
            fi;
            if
            :: now - clear_since >= HOLD -> mode = RUN; holding = 0
            :: else -> skip
            fi
        :: else -> skip
        fi
    fi;
    pending = 0
}

inline take_first(k) {
    m_seq = q_seq[k]; m_send = q_send[k]; m_corrupt = q_corrupt[k]; m_wrong = q_wrong[k];
    if
    :: k == 0 -> q_seq[0] = q_seq[1]; q_send[0] = q_send[1]; q_corrupt[0] = q_corrupt[1]; q_wrong[0] = q_wrong[1]
    :: else -> skip
    fi;
    nq--;
    delivered = 1
}

/* the network's action this round, chosen freely */
#define SEND     1
#define DELIVER  2
#define REORDER  3
#define LOSE     4
#define CORRUPT  5
#define MISROUTE 6
#define REPLAY   7
#define TICK     8
byte act = 0;

inline network() {
    if
    :: act == SEND ->
        sent++; q_seq[nq] = sent; q_send[nq] = now; q_corrupt[nq] = 0; q_wrong[nq] = 0; nq++
    :: act == DELIVER -> take_first(0)
    :: act == REORDER -> take_first(1)
    :: act == LOSE ->
        q_seq[0] = q_seq[1]; q_send[0] = q_send[1]; q_corrupt[0] = q_corrupt[1]; q_wrong[0] = q_wrong[1]; nq--
    :: act == CORRUPT -> q_corrupt[0] = 1
    :: act == MISROUTE -> q_wrong[0] = 1
    :: act == REPLAY -> m_seq = d_seq; m_send = d_send; m_corrupt = 0; m_wrong = 0; delivered = 1
    :: act == TICK -> now++
    fi
}

active proctype cell() {
    do
    :: now < HORIZON ->
        if
        :: sent < MAXSEQ && nq < 2 -> act = SEND
        :: nq > 0 -> act = DELIVER
        :: nq > 1 -> act = REORDER
        :: nq > 0 -> act = LOSE
        :: nq > 0 && !q_corrupt[0] -> act = CORRUPT
        :: nq > 0 && !q_wrong[0] -> act = MISROUTE
        :: have_d -> act = REPLAY
        :: act = TICK
        fi;
        d_step {
            accepted = 0; refused = 0; result = SSM_CHAN_OK;
            obs_prev = obs_acc; obs_fault_before = obs_fault;
            network();
            if
            :: delivered ->
                receive();
                if
                :: !m_corrupt && !m_wrong -> have_d = 1; d_seq = m_seq; d_send = m_send
                :: else -> skip
                fi
            :: else -> skip
            fi;
            monitor();
            delivered = 0;
            if
            :: accepted -> obs_acc = m_seq; obs_fault = 0
            :: refused -> obs_fault = 1
            :: else -> skip
            fi;
            if
            :: refused || !have_valid || now - last_valid_ns > TIMEOUT -> obs_fault_at = now
            :: else -> skip
            fi
        }
    :: else -> break
    od
}

/* An accepted message is genuine (not corrupt, not misaddressed) and fresh. */
ltl accept_only_fresh_and_genuine { [] (accepted -> (!m_corrupt && !m_wrong && m_send <= now && now - m_send <= MAXDELAY)) }
/* Never the same or an older message twice. */
ltl no_repeat_or_reorder { [] ((accepted && obs_prev > 0) -> m_seq > obs_prev) }
/* No message is skipped silently: an accepted message follows the previous
 * accepted one directly, or a fault was reported in between. */
ltl no_silent_loss { [] ((accepted && obs_prev > 0) -> (m_seq == obs_prev + 1 || obs_fault_before)) }
/* Every refused message stops the robot at that very step. */
ltl fault_stops { [] (refused -> mode == STOP) }
/* Silence longer than the timeout, or nothing received yet, stops it. */
ltl silence_stops { [] ((!have_valid || now - last_valid_ns > TIMEOUT) -> mode == STOP) }
/* It runs again only HOLD ticks after the channel was last faulty. */
ltl resume_after_hold { [] (mode == RUN -> now - obs_fault_at >= HOLD) }
/* Witnesses, expected to be violated (proofs/check_proofs.py): the robot
 * does run, and a lost message is followed by an accepted one, so the
 * properties above are not vacuous. */
ltl witness_runs { [] (mode == STOP) }
ltl witness_runs_after_loss { [] !(accepted && obs_fault_before && mode == RUN) }
