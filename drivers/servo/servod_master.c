/*
 * servod_master.c - servod's CANopen / CiA 402 master logic (see
 * servod_master.h for the phases, the stop and the invariants).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "drivers/can/can_error.h"
#include "drivers/servo/servod_master.h"

#define BACKOFF_NS 1000000000LL
#define BOOT_WAIT_MIN_NS 1000000000LL
#define SHUTDOWN_WAIT_NS 500000000LL
/* a heartbeat sent before the drive had our NMT start can arrive this late */
#define START_GRACE_NS 20000000LL

static void say(struct servod_master *m, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void say(struct servod_master *m, const char *fmt, ...)
{
	char line[SERVOD_LOG_MAX];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(line, sizeof line, fmt, ap);
	va_end(ap);
	if (m->log)
		m->log(m->arg, line);
}

static void emit(struct servod_master *m, const struct can_frame *f)
{
	m->send(m->arg, f);
}

static void nmt(struct servod_master *m, enum co_nmt_cmd cmd)
{
	struct can_frame f;
	co_nmt_encode(&f, cmd, m->c.node);
	emit(m, &f);
	m->n.nmt_sent++;
}

const char *servod_phase_name(enum servod_phase p)
{
	switch (p) {
	case SERVOD_WAIT_BOOT: return "waiting for the drive";
	case SERVOD_CONFIG: return "configuring by SDO";
	case SERVOD_BACKOFF: return "start-up failed, retrying";
	case SERVOD_RUN: return "running";
	case SERVOD_STOPPING: return "stopping";
	case SERVOD_DONE: return "stopped";
	}
	return "?";
}

void servod_master_cfg_from(struct servod_master_cfg *c, const struct servod_params *p)
{
	*c = (struct servod_master_cfg){
		.node = (unsigned)p->node,
		.vel_lsb_rad_s = p->vel_lsb_rad_s,
		.ramp_rad_s2 = p->ramp_rad_s2,
		.stale_ramp_rad_s2 = p->stale_ramp_rad_s2,
		.heartbeat_ms = (uint16_t)p->heartbeat_ms,
		.tpdo_ms = (uint16_t)p->tpdo_ms,
		.master_node = (unsigned)p->master_node,
		.master_heartbeat_ns = (int64_t)p->master_heartbeat_ms * 1000000,
		.drive_consumer_ms = p->master_heartbeat_ms ? (uint16_t)p->drive_consumer_ms : 0,
		.heartbeat_timeout_ns = llround(p->heartbeat_timeout_s * 1e9),
		.sdo_timeout_ns = llround(p->sdo_timeout_s * 1e9),
		.sdo_retries = p->sdo_retries,
		.fault_reset_ns = llround(p->fault_reset_s * 1e9),
		.fault_resets_max = p->fault_resets_max,
	};
}

static int64_t boot_wait_ns(const struct servod_master *m)
{
	return m->c.heartbeat_timeout_ns > BOOT_WAIT_MIN_NS ? m->c.heartbeat_timeout_ns
							    : BOOT_WAIT_MIN_NS;
}

void servod_master_init(struct servod_master *m, const struct servod_master_cfg *c,
			servod_send_fn send, servod_log_fn log, void *arg, int64_t now_ns)
{
	memset(m, 0, sizeof *m);
	m->c = *c;
	m->send = send;
	m->log = log;
	m->arg = arg;
	m->phase = SERVOD_WAIT_BOOT;
	m->wait_ns = now_ns + boot_wait_ns(m);
	m->nmt = SERVOD_NMT_UNKNOWN;
	m->state = CIA402_UNKNOWN;
	servod_sdo_init(&m->sdo, c->node, c->sdo_timeout_ns, c->sdo_retries);
	m->nboot = servod_boot_list(c->node, c->heartbeat_ms, c->tpdo_ms, c->master_node,
				    c->drive_consumer_ms, m->boot);
}

/* Starts the SDO transfer boot[boot_at]. */
static void boot_send(struct servod_master *m, int64_t now_ns)
{
	struct can_frame f;
	if (servod_sdo_start(&m->sdo, &m->boot[m->boot_at].sdo, &f, now_ns) == 0)
		emit(m, &f);
}

static void begin_config(struct servod_master *m, int64_t now_ns)
{
	m->phase = SERVOD_CONFIG;
	m->boot_at = 0;
	m->n.startups++;
	servod_sdo_cancel(&m->sdo);
	say(m, "node %u: configuring the drive by SDO (heartbeat %u ms, RPDO1 controlword + "
	       "target velocity, TPDO1 statusword + velocity actual every %u ms, profile velocity)",
	    m->c.node, m->c.heartbeat_ms, m->c.tpdo_ms);
	boot_send(m, now_ns);
}

static void backoff(struct servod_master *m, int64_t now_ns)
{
	m->phase = SERVOD_BACKOFF;
	m->wait_ns = now_ns + BACKOFF_NS;
}

static void set_state(struct servod_master *m, uint16_t sw, int64_t now_ns)
{
	enum cia402_state s = cia402_decode(sw), was = m->state;
	m->statusword = sw;
	if (s == was)
		return;
	m->state = s;
	bool fault = s == CIA402_FAULT || s == CIA402_FAULT_REACTION;
	bool was_fault = was == CIA402_FAULT || was == CIA402_FAULT_REACTION;
	if (fault && !was_fault) {
		m->fault_t0_ns = now_ns;
		say(m, "drive FAULT (statusword 0x%04X, error code 0x%04X: %s): the command is 0; "
		       "%s",
		    sw, m->error_code, co_emcy_class(m->error_code),
		    m->fault_attempts < m->c.fault_resets_max
			    ? "fault reset after servod.fault_reset_s"
			    : "no fault reset left (servod.fault_resets_max): it stays in fault");
	} else if (was_fault && !fault) {
		say(m, "fault cleared (reset %d of at most %d): drive %s", m->fault_attempts,
		    m->c.fault_resets_max, cia402_state_name(s));
	} else {
		say(m, "drive %s (statusword 0x%04X)", cia402_state_name(s), sw);
	}
	if (s == CIA402_OPERATION_ENABLED)
		m->enabled_once = true;
}

static void config_result(struct servod_master *m, enum servod_sdo_result r, uint32_t v,
			  int64_t now_ns)
{
	const struct servod_boot_step *st = &m->boot[m->boot_at];
	const char *dir = st->sdo.kind == CO_SDO_UPLOAD_REQ ? "upload" : "download";
	if (r == SERVOD_SDO_ABORTED) {
		m->n.sdo_aborts++;
		say(m, "SDO %s of %s (0x%04X.%u) aborted by the drive: 0x%08X %s: start-up again in "
		       "1 s",
		    dir, st->what, st->sdo.index, st->sdo.sub, v, co_abort_text(v));
		backoff(m, now_ns);
		return;
	}
	if (st->sdo.kind == CO_SDO_UPLOAD_REQ && st->sdo.index == CIA402_OBJ_ERROR_CODE)
		m->error_code = (uint16_t)v;
	if (st->sdo.kind == CO_SDO_UPLOAD_REQ && st->sdo.index == CIA402_OBJ_STATUSWORD)
		set_state(m, (uint16_t)v, now_ns);
	if (++m->boot_at < m->nboot) {
		boot_send(m, now_ns);
		return;
	}
	nmt(m, CO_NMT_START);
	m->start_ns = now_ns;
	m->phase = SERVOD_RUN;
	m->last_hb_ns = now_ns; /* the heartbeat period was just set: a grace of one timeout */
	m->out_rad_s = 0;
	say(m, "node %u configured (%zu SDO transfers): NMT start, drive %s", m->c.node, m->nboot,
	    cia402_state_name(m->state));
}

static void on_heartbeat(struct servod_master *m, enum co_nmt_state st, int64_t now_ns)
{
	uint8_t was = m->nmt;
	m->nmt = (uint8_t)st;
	m->last_hb_ns = now_ns;
	if (m->hb_lost) {
		m->hb_lost = false;
		say(m, "heartbeat of node %u back (NMT %s)", m->c.node, co_nmt_state_name(st));
	}
	if (m->bus_off && now_ns - m->bus_err_ns > m->c.heartbeat_timeout_ns) {
		m->bus_off = false;
		say(m, "CAN bus carries the drive's frames again: bus-off / error-passive cleared");
	}
	switch (m->phase) {
	case SERVOD_WAIT_BOOT:
		say(m, "node %u is there (NMT %s)%s", m->c.node, co_nmt_state_name(st),
		    st == CO_STATE_PREOP || st == CO_STATE_BOOTUP ? ""
								   : ": NMT enter pre-operational first");
		if (st != CO_STATE_PREOP && st != CO_STATE_BOOTUP)
			nmt(m, CO_NMT_PREOP);
		begin_config(m, now_ns);
		break;
	case SERVOD_CONFIG:
	case SERVOD_BACKOFF:
	case SERVOD_RUN:
		if (st == CO_STATE_BOOTUP) {
			say(m, "node %u booted again (boot-up message): start-up again", m->c.node);
			m->state = CIA402_UNKNOWN;
			m->last_tpdo_ns = 0;
			begin_config(m, now_ns);
		} else if (m->phase == SERVOD_RUN && st != CO_STATE_OPERATIONAL &&
			   now_ns - m->start_ns >= START_GRACE_NS) {
			if (was != (uint8_t)st)
				say(m, "node %u left operational (NMT %s): NMT start", m->c.node,
				    co_nmt_state_name(st));
			nmt(m, CO_NMT_START);
			m->start_ns = now_ns;
		}
		break;
	case SERVOD_STOPPING:
	case SERVOD_DONE:
		break;
	}
}

static void on_emcy(struct servod_master *m, const struct co_emcy *e)
{
	m->n.emcys++;
	m->error_code = e->code;
	if (e->code == 0)
		say(m, "EMCY from node %u: error reset (error register 0x%02X)", m->c.node, e->reg);
	else
		say(m, "EMCY from node %u: error code 0x%04X (%s), error register 0x%02X", m->c.node,
		    e->code, co_emcy_class(e->code), e->reg);
}

static void on_error_frame(struct servod_master *m, const struct can_frame *f, int64_t now_ns)
{
	uint32_t bits = can_error_decode(f);
	m->n.error_frames++;
	if (can_error_is_safety(bits)) {
		m->bus_err_ns = now_ns;
		if (!m->bus_off)
			say(m, "SAFETY: CAN %s%s%s: the command ramps to 0 until the bus recovers",
			    bits & CANE_BUS_OFF ? "bus-off" : "",
			    (bits & CANE_BUS_OFF) && (bits & CANE_ERROR_PASSIVE) ? " and " : "",
			    bits & CANE_ERROR_PASSIVE ? "error-passive" : "");
		m->bus_off = true;
	} else if ((bits & (CANE_RESTARTED | CANE_ACTIVE)) && m->bus_off) {
		m->bus_off = false;
		say(m, "CAN controller %s: bus-off / error-passive cleared",
		    bits & CANE_RESTARTED ? "restarted" : "error-active again");
	}
}

static void on_sdo(struct servod_master *m, const struct can_frame *f, int64_t now_ns)
{
	uint32_t v;
	m->n.sdo_frames++;
	enum servod_sdo_result r = servod_sdo_rx(&m->sdo, f, &v);
	if (m->phase == SERVOD_CONFIG && (r == SERVOD_SDO_DONE || r == SERVOD_SDO_ABORTED))
		config_result(m, r, v, now_ns);
}

static void on_tpdo(struct servod_master *m, const struct can_frame *f, int64_t now_ns)
{
	uint32_t v[2];
	m->n.tpdos++;
	if (co_pdo_unpack(f, &servod_boot_tpdo_map, v) < 0)
		return;
	m->vel_actual = (int32_t)v[1];
	m->last_tpdo_ns = now_ns;
	set_state(m, (uint16_t)v[0], now_ns);
}

static void ignore(struct servod_master *m, const struct can_frame *f)
{
	uint64_t n = ++m->n.ignored;
	if (n & (n - 1))
		return; /* 1, 2, 4, 8, ... */
	say(m, "%llu frame(s) ignored that are not node %u's (last: identifier 0x%03X, %u bytes)",
	    (unsigned long long)n, m->c.node, (unsigned)(f->can_id & CAN_EFF_MASK), f->len);
}

void servod_master_rx(struct servod_master *m, const struct can_frame *f, int64_t now_ns)
{
	if (f->can_id & CAN_ERR_FLAG) {
		on_error_frame(m, f, now_ns);
		return;
	}
	unsigned node = m->c.node;
	enum co_nmt_state st;
	struct co_emcy e;
	if (co_node_of(f, CO_COB_HEARTBEAT) == node) {
		if (co_heartbeat_decode(f, node, &st) == 0) {
			m->n.heartbeats++;
			on_heartbeat(m, st, now_ns);
		} else {
			ignore(m, f);
		}
	} else if (co_node_of(f, CO_COB_EMCY) == node) {
		if (co_emcy_decode(f, node, &e) == 0)
			on_emcy(m, &e);
		else
			ignore(m, f);
	} else if (co_node_of(f, CO_COB_SDO_TX) == node) {
		on_sdo(m, f, now_ns);
	} else if (co_node_of(f, CO_COB_TPDO(1)) == node && f->len == 6) {
		on_tpdo(m, f, now_ns);
	} else {
		ignore(m, f);
	}
}

static void sdo_time(struct servod_master *m, int64_t now_ns)
{
	struct can_frame f;
	enum servod_sdo_result r = servod_sdo_poll(&m->sdo, now_ns, &f);
	if (r == SERVOD_SDO_RETRY) {
		emit(m, &f);
	} else if (r == SERVOD_SDO_TIMED_OUT) {
		emit(m, &f); /* the abort 0x05040000 */
		m->n.sdo_aborts++;
		const struct servod_boot_step *st = &m->boot[m->boot_at];
		say(m, "SDO %s of %s (0x%04X.%u): no answer after %d tries of %g s "
		       "(servod.sdo_timeout_s, sdo_retries): is node %u on the bus? Start-up again "
		       "in 1 s",
		    st->sdo.kind == CO_SDO_UPLOAD_REQ ? "upload" : "download", st->what,
		    st->sdo.index, st->sdo.sub, m->c.sdo_retries + 1,
		    (double)m->c.sdo_timeout_ns * 1e-9, m->c.node);
		backoff(m, now_ns);
	}
}

/* The controlword in FAULT: disable voltage, then timed reset edges. */
static uint16_t fault_cw(struct servod_master *m, int64_t now_ns)
{
	if (m->state == CIA402_FAULT_REACTION || m->stop_req)
		return CIA402_CW_DISABLE_VOLTAGE;
	bool due = now_ns - m->fault_t0_ns >= m->c.fault_reset_ns;
	if (m->cw & CIA402_CW_FAULT_RESET) {
		if (!due)
			return m->cw; /* hold the reset until the drive answers */
		m->fault_t0_ns = now_ns;
		say(m, "fault reset %d did not clear the fault (error code 0x%04X)", m->fault_attempts,
		    m->error_code);
		return CIA402_CW_DISABLE_VOLTAGE;
	}
	if (due && m->fault_attempts < m->c.fault_resets_max) {
		m->fault_t0_ns = now_ns;
		m->fault_attempts++;
		m->n.fault_resets++;
		say(m, "fault reset %d of at most %d (servod.fault_resets_max)", m->fault_attempts,
		    m->c.fault_resets_max);
		return CIA402_CW_FAULT_RESET;
	}
	if (due && !m->gave_up_said) {
		m->gave_up_said = true;
		say(m, "SAFETY: giving up after %d fault reset(s) (servod.fault_resets_max): the drive "
		       "stays in fault with error code 0x%04X (%s); fix the cause and restart servod",
		    m->fault_attempts, m->error_code, co_emcy_class(m->error_code));
	}
	return CIA402_CW_DISABLE_VOLTAGE;
}

static void ramp_to(struct servod_master *m, double target, double rate, double dt_s)
{
	double step = rate * dt_s, d = target - m->out_rad_s;
	m->out_rad_s = fabs(d) <= step ? target : m->out_rad_s + (d > 0 ? step : -step);
}

static void send_rpdo(struct servod_master *m)
{
	double u = nearbyint(m->out_rad_s / m->c.vel_lsb_rad_s);
	int32_t units = u > INT32_MAX ? INT32_MAX : u < INT32_MIN ? INT32_MIN : (int32_t)u;
	uint32_t v[2] = { m->cw, (uint32_t)units };
	struct can_frame f;
	if (co_pdo_pack(&f, CO_COB_RPDO(1) + m->c.node, &servod_boot_rpdo_map, v) == 0) {
		emit(m, &f);
		m->n.rpdos++;
	}
}

static bool tpdo_fresh(const struct servod_master *m, int64_t now_ns)
{
	return m->last_tpdo_ns && now_ns - m->last_tpdo_ns <= m->c.heartbeat_timeout_ns;
}

static void finish(struct servod_master *m, const char *how)
{
	nmt(m, CO_NMT_PREOP);
	m->phase = SERVOD_DONE;
	say(m, "%s: NMT enter pre-operational sent, drive %s", how, cia402_state_name(m->state));
}

/* STOPPING: ramp down, shutdown at rest, then pre-operational. */
static void stopping(struct servod_master *m, int64_t now_ns, double dt_s)
{
	bool fault = m->state == CIA402_FAULT || m->state == CIA402_FAULT_REACTION;
	ramp_to(m, 0, m->c.stale_ramp_rad_s2, dt_s);
	if (m->state != CIA402_OPERATION_ENABLED)
		m->out_rad_s = 0;
	double w = tpdo_fresh(m, now_ns) ? fabs((double)m->vel_actual * m->c.vel_lsb_rad_s) : 0;
	if (now_ns > m->stop_deadline_ns) {
		m->cw = CIA402_CW_QUICK_STOP;
		m->out_rad_s = 0;
		send_rpdo(m);
		m->stop_late = true;
		finish(m, "SAFETY: not at rest within |command| / servod.stale_ramp_rad_s2 + 1 s: "
			  "quick stop sent");
		return;
	}
	if (fault) {
		m->cw = CIA402_CW_DISABLE_VOLTAGE;
		send_rpdo(m);
		finish(m, "stopped in fault");
		return;
	}
	if (m->out_rad_s != 0 || (w > SERVOD_REST_RAD_S && !m->hb_lost)) {
		int done;
		if (m->state == CIA402_OPERATION_ENABLED)
			m->cw = cia402_next(m->state, CIA402_OPERATION_ENABLED, m->cw, &done);
		send_rpdo(m);
		return;
	}
	if (!m->shutdown_ns)
		m->shutdown_ns = now_ns;
	m->cw = CIA402_CW_SHUTDOWN;
	send_rpdo(m);
	bool disabled = m->state == CIA402_READY || m->state == CIA402_SWITCH_ON_DISABLED;
	if (disabled)
		finish(m, "at rest, drive disabled (shutdown)");
	else if (now_ns - m->shutdown_ns > SHUTDOWN_WAIT_NS)
		finish(m, "at rest; shutdown sent but the drive did not show ready to switch on "
			  "within 0.5 s");
}

static void run(struct servod_master *m, int64_t now_ns, bool cmd_fresh, double cmd, double dt_s)
{
	if (!m->hb_lost && now_ns - m->last_hb_ns > m->c.heartbeat_timeout_ns) {
		m->hb_lost = true;
		say(m, "SAFETY: no heartbeat from node %u for %.3g s (servod.heartbeat_timeout_s): "
		       "the command ramps to 0 on servod's authority",
		    m->c.node, (double)(now_ns - m->last_hb_ns) * 1e-9);
	}
	if (m->phase == SERVOD_STOPPING) {
		stopping(m, now_ns, dt_s);
		return;
	}
	int done;
	if (m->state == CIA402_FAULT || m->state == CIA402_FAULT_REACTION)
		m->cw = fault_cw(m, now_ns);
	else
		m->cw = cia402_next(m->state, CIA402_OPERATION_ENABLED, m->cw, &done);
	bool own = !cmd_fresh || m->hb_lost || m->bus_off;
	if (m->state != CIA402_OPERATION_ENABLED)
		m->out_rad_s = 0;
	else if (own)
		ramp_to(m, 0, m->c.stale_ramp_rad_s2, dt_s);
	else
		ramp_to(m, cmd, m->c.ramp_rad_s2, dt_s);
	send_rpdo(m);
}

static void fill(const struct servod_master *m, int64_t now_ns, bool cmd_fresh,
		 struct ch_servo_rec *r)
{
	memset(r, 0, sizeof *r);
	r->h.t_ns = now_ns;
	r->omega1_rad_s = tpdo_fresh(m, now_ns) ? (double)m->vel_actual * m->c.vel_lsb_rad_s : NAN;
	r->omega1_cmd_rad_s = m->out_rad_s;
	r->statusword = m->statusword;
	r->controlword = m->cw;
	r->error_code = m->error_code;
	r->cia402_state = (uint8_t)m->state;
	r->nmt_state = m->nmt;
	bool live = m->phase == SERVOD_RUN || m->phase == SERVOD_STOPPING;
	if (live && m->state == CIA402_OPERATION_ENABLED && !m->hb_lost)
		r->flags |= CH_SERVO_ENABLED;
	if (m->hb_lost)
		r->flags |= CH_SERVO_HEARTBEAT_LOST;
	if (m->state == CIA402_FAULT || m->state == CIA402_FAULT_REACTION)
		r->flags |= CH_SERVO_FAULT;
	if (!cmd_fresh)
		r->flags |= CH_SERVO_CMD_STALE;
	if (m->bus_off)
		r->flags |= CH_SERVO_BUS_OFF;
	r->emcy_count = m->n.emcys;
	r->sdo_aborts = m->n.sdo_aborts;
}

void servod_master_period(struct servod_master *m, int64_t now_ns, bool cmd_fresh,
			  double cmd_rad_s, struct ch_servo_rec *rec)
{
	static const double dt_max_s = 0.1; /* a stalled caller does not jump the ramp */
	if (m->c.master_heartbeat_ns && now_ns >= m->next_own_hb_ns) {
		/* ours, in every phase: the drive watches it once configured to */
		struct can_frame hb;
		co_heartbeat_encode(&hb, m->c.master_node, CO_STATE_OPERATIONAL);
		emit(m, &hb);
		m->n.heartbeats_sent++;
		m->next_own_hb_ns = m->next_own_hb_ns && now_ns - m->next_own_hb_ns < m->c.master_heartbeat_ns
					    ? m->next_own_hb_ns + m->c.master_heartbeat_ns
					    : now_ns + m->c.master_heartbeat_ns;
	}
	double dt_s = m->last_period_ns ? (double)(now_ns - m->last_period_ns) * 1e-9 : 0;
	m->last_period_ns = now_ns;
	if (dt_s < 0)
		dt_s = 0;
	if (dt_s > dt_max_s)
		dt_s = dt_max_s;
	switch (m->phase) {
	case SERVOD_WAIT_BOOT:
		if (now_ns >= m->wait_ns) {
			if (!m->reset_said)
				say(m, "no boot-up or heartbeat from node %u within %.3g s: NMT reset "
				       "node, repeated every %.3g s until it answers",
				    m->c.node, (double)boot_wait_ns(m) * 1e-9,
				    (double)boot_wait_ns(m) * 1e-9);
			m->reset_said = true;
			nmt(m, CO_NMT_RESET_NODE);
			m->wait_ns = now_ns + boot_wait_ns(m);
		}
		break;
	case SERVOD_BACKOFF:
		if (now_ns >= m->wait_ns) {
			if (now_ns - m->last_hb_ns <= m->c.heartbeat_timeout_ns + BACKOFF_NS) {
				begin_config(m, now_ns);
			} else {
				m->phase = SERVOD_WAIT_BOOT;
				m->wait_ns = now_ns;
			}
		}
		break;
	case SERVOD_CONFIG: sdo_time(m, now_ns); break;
	case SERVOD_RUN:
	case SERVOD_STOPPING: run(m, now_ns, cmd_fresh, cmd_rad_s, dt_s); break;
	case SERVOD_DONE: break;
	}
	fill(m, now_ns, cmd_fresh, rec);
}

void servod_master_stop(struct servod_master *m, int64_t now_ns)
{
	if (m->stop_req)
		return;
	m->stop_req = true;
	if (m->phase != SERVOD_RUN) {
		say(m, "stop requested while %s: nothing was enabled", servod_phase_name(m->phase));
		m->phase = SERVOD_DONE;
		return;
	}
	m->phase = SERVOD_STOPPING;
	m->stop_deadline_ns = now_ns + llround((fabs(m->out_rad_s) / m->c.stale_ramp_rad_s2 + 1.0) * 1e9);
	say(m, "stop requested: the command ramps from %.4g rad/s to 0 at %g rad/s^2, then "
	       "shutdown",
	    m->out_rad_s, m->c.stale_ramp_rad_s2);
}

bool servod_master_done(const struct servod_master *m)
{
	return m->phase == SERVOD_DONE;
}
