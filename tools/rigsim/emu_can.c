/*
 * emu_can.c - the emulated rig's CAN bus, drive and load cell (see
 * emu_can.h).
 */
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>

#include "drivers/can/can_error.h"
#include "drivers/loadcell/loadcelld_schema.h"
#include "tools/rigsim/emu_can.h"

#define HUB_SLICE_MS 20
#define GARBAGE_ID_FIRST 0x7E0u /* identifiers no device of the rig uses */
#define GARBAGE_IDS 16u

static void *hub_main(void *arg)
{
	struct emu_can *c = arg;
	/* the hub is the emulated bus's wire, which has no software latency on
	 * a real rig: it runs SCHED_FIFO just below the model's thread when the
	 * process may (else as it is, said once) */
	struct sched_param sp = { .sched_priority = c->hub_priority };
	int rc0 = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
	if (rc0 != 0)
		fprintf(stderr, "rigsim: CAN hub thread: SCHED_FIFO %d refused (%s): it runs "
				"SCHED_OTHER, frames may wait behind other processes\n",
			c->hub_priority, strerror(rc0));
	while (!atomic_load_explicit(&c->hub_stop, memory_order_relaxed)) { /* lone flag */
		int rc = can_hub_run(&c->hub, HUB_SLICE_MS);
		if (rc < 0) {
			fprintf(stderr, "rigsim: CAN hub %s: %s (the emulated bus is down)\n",
				c->hub.path, strerror(-rc));
			return NULL;
		}
	}
	return NULL;
}

static void send_frame(void *arg, const struct can_frame *f)
{
	struct emu_can *c = arg;
	int rc = can_port_send(&c->port, f);
	if (rc == 0) {
		c->n.tx++;
	} else {
		c->n.tx_failed++;
		c->n.last_tx_errno = -rc;
	}
}

static int64_t at_ns(double s)
{
	return s > 0 ? llround(s * 1e9) : 0;
}

int emu_can_open(struct emu_can *c, const struct offline_config *cfg, int64_t now_ns,
		 char err[EMU_CAN_ERR_MAX])
{
	const struct emu_params *e = &cfg->emu;
	memset(c, 0, sizeof *c);
	atomic_init(&c->hub_stop, false);
	c->drive_on = e->servo == EMU_CAN;
	c->lc_on = e->loadcell == EMU_CAN;
	if (!c->drive_on && !c->lc_on)
		return 0;
	const char *ifname = cfg->servod.interface;
	if (!c->drive_on)
		ifname = cfg->loadcelld.interface;
	if (c->drive_on && c->lc_on && strcmp(cfg->servod.interface, cfg->loadcelld.interface)) {
		snprintf(err, EMU_CAN_ERR_MAX,
			 "emulated CAN bus: servod.interface \"%s\" and loadcelld.interface \"%s\" "
			 "differ; rigsim plays both devices on one bus: make them the same",
			 cfg->servod.interface, cfg->loadcelld.interface);
		return -1;
	}
	char hub_if[sizeof e->can_hub + sizeof CAN_HUB_PREFIX];
	if (e->can_hub[0]) {
		snprintf(hub_if, sizeof hub_if, "%s%s", CAN_HUB_PREFIX, e->can_hub);
		if (strcmp(hub_if, ifname)) {
			snprintf(err, EMU_CAN_ERR_MAX,
				 "emulated CAN bus: rigsim hosts its hub at %s (emulator.can_hub) but "
				 "the drivers are told \"%s\" (%s.interface): set it to \"%s\"",
				 e->can_hub, ifname, c->drive_on ? "servod" : "loadcelld", hub_if);
			return -1;
		}
		char herr[CAN_PORT_ERR_MAX];
		if (can_hub_open(&c->hub, e->can_hub, herr) < 0) {
			snprintf(err, EMU_CAN_ERR_MAX, "emulated CAN bus: %s", herr);
			return -1;
		}
		c->hub_on = true;
		c->hub_priority = e->priority > 1 ? e->priority - 1 : 1;
		int rc = pthread_create(&c->hub_thread, NULL, hub_main, c);
		if (rc != 0) {
			snprintf(err, EMU_CAN_ERR_MAX, "emulated CAN bus: hub thread: %s", strerror(rc));
			emu_can_close(c);
			return -1;
		}
		c->hub_started = true;
	}
	char perr[CAN_PORT_ERR_MAX];
	if (can_port_open(&c->port, ifname, NULL, 0, perr) < 0) {
		snprintf(err, EMU_CAN_ERR_MAX, "emulated CAN devices: %s", perr);
		emu_can_close(c);
		return -1;
	}
	c->port_open = true;
	c->t0_ns = now_ns;
	if (c->drive_on) {
		const struct servod_params *s = &cfg->servod;
		struct drive_emu_params dp = { .node = (unsigned)s->node,
					       .vel_lsb_rad_s = s->vel_lsb_rad_s,
					       .heartbeat_ms = (uint16_t)s->heartbeat_ms,
					       .tpdo_ms = (uint16_t)s->tpdo_ms };
		drive_emu_init(&c->drive, &dp, send_frame, c, now_ns);
	}
	if (c->lc_on)
		loadcelld_layout(&cfg->loadcelld, &c->lc);
	prng_seed(&c->g, (uint64_t)e->fault_seed ^ 0xca11ab1e5eedull);
	c->drive_fault_ns = at_ns(e->fault_drive_at_s);
	c->drive_fault_code = (uint16_t)e->fault_drive_code;
	c->silent_from_ns = at_ns(e->fault_heartbeat_at_s);
	c->silent_until_ns = e->fault_heartbeat_for_s > 0
				     ? c->silent_from_ns + at_ns(e->fault_heartbeat_for_s)
				     : INT64_MAX;
	c->bus_off_ns = at_ns(e->fault_bus_off_at_s);
	c->freeze_ns = at_ns(e->fault_loadcell_freeze_at_s);
	c->garbage_per_ns = e->fault_can_garbage_hz * 1e-9;
	c->garbage_last_ns = now_ns;
	return 0;
}

void emu_can_rx(struct emu_can *c, int64_t now_ns)
{
	if (!c->port_open)
		return;
	struct can_frame f;
	int64_t t;
	while (can_port_recv(&c->port, &f, &t) == 1) {
		c->n.rx++;
		if (c->drive_on)
			drive_emu_rx(&c->drive, &f, now_ns);
	}
}

double emu_can_speed_cmd(const struct emu_can *c)
{
	return c->drive_on ? drive_emu_speed_cmd(&c->drive) : 0;
}

static void faults(struct emu_can *c, int64_t now_ns)
{
	int64_t t = now_ns - c->t0_ns;
	if (c->drive_on && c->drive_fault_ns && !c->drive_fault_done && t >= c->drive_fault_ns) {
		drive_emu_fault(&c->drive, c->drive_fault_code, now_ns);
		c->drive_fault_done = true;
	}
	if (c->drive_on && c->silent_from_ns) {
		bool silent = t >= c->silent_from_ns && t < c->silent_until_ns;
		if (silent != c->silent) {
			drive_emu_set_silent(&c->drive, silent);
			c->silent = silent;
		}
	}
	if (c->bus_off_ns && !c->bus_off_done && t >= c->bus_off_ns) {
		struct can_frame f;
		can_error_frame(&f, CANE_BUS_OFF);
		send_frame(c, &f);
		c->n.bus_off++;
		c->bus_off_done = true;
	}
	if (c->garbage_per_ns > 0) {
		/* by wall time: a tick after a catch-up owes the whole stall's */
		c->garbage_credit += c->garbage_per_ns * (double)(now_ns - c->garbage_last_ns);
		c->garbage_last_ns = now_ns;
		while (c->garbage_credit >= 1) {
			c->garbage_credit -= 1;
			uint64_t r = prng_next(&c->g);
			struct can_frame f = { .can_id = GARBAGE_ID_FIRST + (canid_t)(r % GARBAGE_IDS),
					       .len = (uint8_t)((r >> 8) % 9) };
			for (int i = 0; i < 8; i++)
				f.data[i] = (uint8_t)(r >> (16 + 5 * i));
			send_frame(c, &f);
			c->n.garbage++;
		}
	}
}

void emu_can_tick(struct emu_can *c, int64_t now_ns, const struct plant_output *out)
{
	if (!c->port_open)
		return;
	faults(c, now_ns);
	if (c->drive_on)
		drive_emu_tick(&c->drive, now_ns, out->servo.omega1_rad_s);
	if (c->lc_on && out->loadcell_fresh) {
		bool frozen = c->freeze_ns && now_ns - c->t0_ns >= c->freeze_ns && c->lc_have_last;
		if (!frozen) {
			lc_encode(&c->lc, out->loadcell.wob_n, out->loadcell.tob_nm, &c->lc_last, NULL);
			c->lc_have_last = true;
		}
		send_frame(c, &c->lc_last);
		c->n.lc_frames++;
	}
}

void emu_can_close(struct emu_can *c)
{
	if (c->port_open)
		can_port_close(&c->port);
	c->port_open = false;
	if (c->hub_started) {
		atomic_store_explicit(&c->hub_stop, true, memory_order_relaxed); /* lone flag */
		pthread_join(c->hub_thread, NULL);
		c->hub_started = false;
	}
	if (c->hub_on)
		can_hub_close(&c->hub);
	c->hub_on = false;
}
