/*
 * ctl_supervisor.h - the safety supervisor's logic: measured values and
 * channel states in, trip conditions and alarms out; the latch; the trip
 * log; the count of windup end-stop contacts.
 *
 * Conditions (each a bit CTL_CAUSE_BIT(cause)), evaluated every cycle:
 *  - ESTOP       an e-stop request this cycle
 *  - LIMIT_LOWER lower switch active while the feed command is > 0
 *  - LIMIT_UPPER upper switch active while the feed command is < 0
 *  - TRAVEL      pos > pos_max while feeding, or pos < pos_min while retracting
 *  - WOB         WOB < wob_trip_min or > wob_trip_max     (load cell fresh)
 *  - TOB         |TOB| > tob_trip_max                      (load cell fresh)
 *  - TOP_SPEED   |omega1| > omega1_trip_max                (servo fresh)
 *  - WINDUP      end-stop contact, only with windup_trip
 *  - DEAD_x / STALE_x   channel x dead / stale
 * Limits and switches only count while the feed heads into them: at rest or
 * backing away the carriage may sit on a limit (else a trip at the retract
 * end could never be reset). Values of a channel that is not fresh are not
 * judged (its own stale/dead condition covers it).
 *
 * Which conditions trip depends on the mode (the gate): value, limit, e-stop
 * and windup conditions in every mode; servo, load-cell and stepper loss in
 * every mode but idle; down-hole (xbee) loss as safety.xbee_loss says.
 *
 * Invariants
 *  - Latched until ctl_supervisor_reset() succeeds; the cause recorded is
 *    the highest-priority gated condition of the tripping cycle.
 *  - Reset is refused while the trip sequence runs, while the latched
 *    cause's condition is present or cannot be judged (mode-independent:
 *    a lost channel stale or dead, the channel a value cause is judged on
 *    not fresh), or while any condition that trips in idle is present
 *    (reset would re-trip at once).
 *  - Every trip is recorded (cause, all conditions, time, values) in a ring
 *    of CTL_TRIP_LOG records; each trip needs a reset, so the ring only
 *    overflows after CTL_TRIP_LOG reset cycles nobody read.
 *  - End-stop contacts are counted on entering contact, with hysteresis
 *    (contact at end_stop - margin, release below it by windup_release).
 */
#ifndef RTRIG_RTLOOP_CTL_SUPERVISOR_H
#define RTRIG_RTLOOP_CTL_SUPERVISOR_H

#include <stdbool.h>
#include <stdint.h>

#include "rtloop/ctl_params.h"
#include "rtloop/ctl_types.h"

#define CTL_TRIP_LOG 16

struct ctl_sup_in {
	int64_t t_ns;
	enum ctl_mode mode;       /* mode whose gate applies */
	enum ctl_fresh chan[CTL_CHAN_COUNT];
	double wob_n, tob_nm;     /* load cell */
	double omega1_rad_s;      /* servo */
	double omega2_rad_s;      /* down-hole sensor (for the record) */
	double pos_m;             /* carriage position */
	bool limit_lower, limit_upper;
	double feed_m_s;          /* feed command about to be applied (its direction) */
	double omega_cmd_rad_s;   /* top-drive command (for the record) */
	double windup_rad;        /* windup estimate */
	bool estop;               /* e-stop requested this cycle */
	bool stalled;             /* this cycle came stall_trip_s or more after the last */
};

struct ctl_trip_record {
	uint32_t seq;             /* trip number since init, from 0 */
	int64_t t_ns;             /* cycle time of the trip */
	enum ctl_cause cause;     /* the recorded cause */
	uint32_t conditions;      /* every gated condition of that cycle */
	enum ctl_mode mode;       /* mode at the trip */
	double wob_n, tob_nm, omega1_rad_s, omega2_rad_s, pos_m, feed_m_s, omega_cmd_rad_s,
		windup_rad;
	bool limit_lower, limit_upper;
	enum ctl_fresh chan[CTL_CHAN_COUNT];
};

struct ctl_supervisor {
	bool latched;
	enum ctl_cause cause;     /* CTL_CAUSE_NONE unless latched */
	uint32_t raw;             /* conditions present at the last step (ungated) */
	uint32_t gated;           /* of those, the ones that trip in that step's mode */
	bool contact;             /* windup at the end stop */
	uint32_t contacts;        /* end-stop contacts since init */
	uint32_t ntrips;          /* trips since init */
	struct ctl_trip_record log[CTL_TRIP_LOG];
};

void ctl_supervisor_init(struct ctl_supervisor *s);

/* Conditions present (ungated), given the end-stop contact state. Pure. */
uint32_t ctl_supervisor_conditions(const struct ctl_safety_params *p, const struct ctl_sup_in *in,
				   bool windup_contact);

/* The conditions that trip in `mode`. Pure. */
uint32_t ctl_supervisor_gate(const struct ctl_safety_params *p, enum ctl_mode mode);

/* Highest-priority cause in a condition mask (CTL_CAUSE_NONE for 0). */
enum ctl_cause ctl_supervisor_first(uint32_t conditions);

/* One cycle: contact tracking, conditions, latch and record. Returns true
 * when this cycle tripped. *alarms receives WINDUP_CONTACT, NOTFRESH_x and
 * AT_LIMIT bits (others untouched). */
bool ctl_supervisor_step(struct ctl_supervisor *s, const struct ctl_safety_params *p,
			 const struct ctl_sup_in *in, uint32_t *alarms);

/* Clears the latch if allowed. On refusal *persisting is the condition in
 * the way (CTL_REFUSED_PERSISTS) and *reason a static sentence. */
enum ctl_refusal ctl_supervisor_reset(struct ctl_supervisor *s, const struct ctl_safety_params *p,
				      bool sequence_done, enum ctl_cause *persisting,
				      const char **reason);

/* Trip number `seq`, or NULL if it has not happened or left the ring. */
const struct ctl_trip_record *ctl_supervisor_trip(const struct ctl_supervisor *s, uint32_t seq);

#endif
