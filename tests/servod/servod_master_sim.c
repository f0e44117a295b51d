/*
 * servod_master_sim.c - the servod master tests' simulation (see
 * servod_master_sim.h).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/servod/servod_master_sim.h"
#include "tests/testutil.h"

struct sim S;

static void on_log(void *arg, const char *line)
{
	struct sim *s = arg;
	int n = snprintf(s->log + s->nlog, sizeof s->log - s->nlog, "%s\n", line);
	if (n > 0 && s->nlog + (size_t)n < sizeof s->log)
		s->nlog += (size_t)n;
	if (getenv("SM_TRACE"))
		fprintf(stderr, "[%7.3f] %s\n", (double)s->now * 1e-9, line);
}

static void master_send(void *arg, const struct can_frame *f)
{
	struct sim *s = arg;
	canid_t id = f->can_id & CAN_SFF_MASK;
	if (id == 0x200 + NODE) {
		uint16_t cw = (uint16_t)(f->data[0] | f->data[1] << 8);
		if ((cw & 0x80) && !(s->last_cw & 0x80))
			s->cw_rises++;
		if (s->ncws < 32 && (s->ncws == 0 || s->cws[s->ncws - 1] != cw))
			s->cws[s->ncws++] = cw;
		s->last_cw = cw;
	} else if (id == 0) {
		s->nmt_cmds[f->data[0]]++;
	} else if (id == 0x600 + NODE) {
		if (f->data[0] == 0x80)
			s->sdo_client_aborts++;
		else
			s->sdo_req_by_index[f->data[2]]++;
	}
	assert_true(s->nd < Q);
	s->to_drive[s->nd++] = *f;
}

static void drive_send(void *arg, const struct can_frame *f)
{
	struct sim *s = arg;
	struct can_frame g = *f;
	if ((g.can_id & CAN_SFF_MASK) == 0x580 + NODE) {
		if (s->drop_sdo)
			return;
		uint16_t index = (uint16_t)(g.data[1] | g.data[2] << 8);
		if (index == CIA402_OBJ_MODE && s->abort_mode_left > 0) {
			s->abort_mode_left--;
			g.data[0] = 0x80;
			uint32_t a = CO_ABORT_RANGE;
			memcpy(g.data + 4, &a, 4); /* little-endian machine */
		}
	}
	assert_true(s->nm < Q);
	s->to_master[s->nm++] = g;
}

void deliver(struct sim *s)
{
	while (s->nd || s->nm) {
		struct can_frame f;
		if (s->nm) {
			f = s->to_master[0];
			memmove(s->to_master, s->to_master + 1, --s->nm * sizeof f);
			servod_master_rx(&s->m, &f, s->now);
		} else {
			f = s->to_drive[0];
			memmove(s->to_drive, s->to_drive + 1, --s->nd * sizeof f);
			if (s->connected)
				drive_emu_rx(&s->d, &f, s->now);
		}
	}
}

static const struct servod_master_cfg mcfg = {
	.node = NODE, .vel_lsb_rad_s = LSB, .ramp_rad_s2 = 50, .stale_ramp_rad_s2 = 10,
	.heartbeat_ms = 100, .tpdo_ms = 1, .heartbeat_timeout_ns = 350 * MS,
	.sdo_timeout_ns = 100 * MS, .sdo_retries = 2, .fault_reset_ns = 500 * MS,
	.fault_resets_max = 2, .master_node = 0x7F, .master_heartbeat_ns = 20 * MS,
	.drive_consumer_ms = 100,
};

void drive_boot(struct sim *s)
{
	/* the drive's defaults differ from what servod writes, so the start-up shows */
	const struct drive_emu_params dp = { .node = NODE, .vel_lsb_rad_s = LSB, .heartbeat_ms = 50,
					     .tpdo_ms = 10 };
	s->connected = true;
	drive_emu_init(&s->d, &dp, drive_send, s, s->now);
}

void sim_start(struct sim *s, bool with_drive)
{
	memset(s, 0, sizeof *s);
	s->now = 1000 * MS;
	servod_master_init(&s->m, &mcfg, master_send, on_log, s, s->now);
	if (with_drive)
		drive_boot(s);
	deliver(s);
}

void step(struct sim *s)
{
	s->now += MS;
	if (s->connected) {
		drive_emu_tick(&s->d, s->now, s->omega);
		if (!s->motor_stuck)
			s->omega = drive_emu_speed_cmd(&s->d); /* an ideal motor */
	}
	deliver(s);
	servod_master_period(&s->m, s->now, s->fresh, s->cmd, &s->rec);
	deliver(s);
}

void run_ms(struct sim *s, int ms)
{
	for (int i = 0; i < ms; i++)
		step(s);
}

/* Steps until flags & mask == want; the milliseconds it took, or -1. */
int until_flags(struct sim *s, uint32_t mask, uint32_t want, int max_ms)
{
	for (int i = 0; i < max_ms; i++) {
		step(s);
		if ((s->rec.flags & mask) == want)
			return i + 1;
	}
	return -1;
}

int until_enabled(struct sim *s, int max_ms)
{
	return until_flags(s, CH_SERVO_ENABLED, CH_SERVO_ENABLED, max_ms);
}

/* Started and the drive operation enabled (within 1 s). */
void sim_enabled(struct sim *s)
{
	sim_start(s, true);
	assert_true(until_enabled(s, 1000) > 0);
}

/* Enabled, then ms of a fresh command of 10 rad/s. */
void sim_turning(struct sim *s, int ms)
{
	sim_enabled(s);
	s->fresh = true;
	s->cmd = 10.0;
	run_ms(s, ms);
}
