/*
 * rtctl_rec.c - the recorder (format and invariants in rtctl_rec.h).
 *
 * Each channel has a queue of records drained from its ring (sized at
 * open for a full ring and the hold time, grown by doubling beyond, so a
 * slow disk never costs records); notes wait in a small
 * time-sorted list. Emission takes the earliest of the queue heads and the
 * notes up to "now - hold", for at most the poll's budget.
 */
#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtloop/rt_cli.h"
#include "tools/rtctl/rtctl_chan.h"
#include "tools/rtctl/rtctl_rec.h"
#include "tools/rtctl/rtctl_spool.h"

#define NOTE_MAX 240
#define CHECK_EVERY_NS 100000000 /* writer locks and replaced segments: 10 Hz */
#define BEHIND_NOTE_BYTES (64u << 20) /* first "waiting for the disk" note, then doubling */

struct note {
	int64_t t_ns;
	char text[NOTE_MAX];
};

struct chan {
	bool on;
	const struct rtctl_chan_info *info;
	struct bus_reader *r;
	unsigned char *q;        /* queue of records */
	size_t cap, head, n;     /* in records */
	size_t col;              /* first CSV column of its fields */
	uint64_t rows, lost;
	bool have_prev;
	int64_t prev_t_ns;       /* last record's time */
	uint32_t prev_epoch;
	bool stale, dead;
};

struct rtctl_rec {
	const struct rtctl *x;
	struct rtctl_spool *spool;
	FILE *f;                 /* the spool's stream */
	size_t behind_note_bytes; /* the next "waiting for the disk" note */
	char path[512];
	int64_t t0_ns, last_check_ns, last_out_ns;
	int64_t emit_budget_ns;  /* writing time one poll may spend */
	size_t backlog_max;      /* most records queued after a poll */
	struct chan ch[RC_COUNT];
	size_t ncols;
	struct note *notes;
	size_t nnotes, capnotes;
	bool werr;
};

int rtctl_rec_parse_channels(const char *list, unsigned *mask)
{
	*mask = 0;
	char buf[256];
	snprintf(buf, sizeof buf, "%s", list);
	char *save = NULL;
	for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
		int c = rtctl_chan_by_name(t);
		if (c < 0) {
			char q[RT_CLI_QUOTE_SIZE];
			fprintf(stderr,
				"rtctl: unknown channel \"%s\" (channels: xbee, servo, loadcell, "
				"stepper, cmd, ctl, truth)\n",
				rt_cli_quote(q, t));
			return -1;
		}
		*mask |= 1u << c;
	}
	if (!*mask) {
		fprintf(stderr, "rtctl: --channels: no channel named\n");
		return -1;
	}
	return 0;
}

static double rel_s(const struct rtctl_rec *r, int64_t t_ns)
{
	return (double)(t_ns - r->t0_ns) * 1e-9;
}

__attribute__((format(printf, 3, 4))) static void note(struct rtctl_rec *r, int64_t t_ns,
							const char *fmt, ...)
{
	if (r->nnotes == r->capnotes) {
		size_t cap = r->capnotes ? 2 * r->capnotes : 16;
		struct note *n = realloc(r->notes, cap * sizeof *n);
		if (!n)
			return; /* out of memory: the note is lost, the rows are not */
		r->notes = n;
		r->capnotes = cap;
	}
	size_t at = r->nnotes;
	while (at > 0 && r->notes[at - 1].t_ns > t_ns)
		at--;
	memmove(&r->notes[at + 1], &r->notes[at], (r->nnotes - at) * sizeof *r->notes);
	struct note *n = &r->notes[at];
	n->t_ns = t_ns;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(n->text, sizeof n->text, fmt, ap);
	va_end(ap);
	r->nnotes++;
	fprintf(stderr, "rtctl record: t_s=%.3f: %s\n", rel_s(r, t_ns), n->text);
}

static int push(struct chan *c, const void *rec)
{
	size_t sz = c->info->size;
	if (c->n == c->cap) {
		size_t cap = c->cap ? 2 * c->cap : 1024;
		unsigned char *q = malloc(cap * sz);
		if (!q)
			return -1;
		for (size_t i = 0; i < c->n; i++)
			memcpy(q + i * sz, c->q + ((c->head + i) % c->cap) * sz, sz);
		free(c->q);
		c->q = q;
		c->cap = cap;
		c->head = 0;
	}
	memcpy(c->q + ((c->head + c->n) % c->cap) * sz, rec, sz);
	c->n++;
	return 0;
}

static const struct bus_rec_head *front(const struct chan *c)
{
	return (const struct bus_rec_head *)(c->q + c->head * c->info->size);
}

struct rtctl_rec *rtctl_rec_open(const struct rtctl *x, const char *path, unsigned mask)
{
	struct rtctl_rec *r = calloc(1, sizeof *r);
	if (!r) {
		fprintf(stderr, "rtctl: out of memory\n");
		return NULL;
	}
	r->x = x;
	r->emit_budget_ns = (int64_t)(RTCTL_REC_EMIT_BUDGET_S * 1e9);
	char q[RT_CLI_QUOTE_SIZE];
	/* for messages only: quoted (an escape sequence in a file name never
	 * reaches the terminal; an oversized one is cut) */
	snprintf(r->path, sizeof r->path, "%s", rt_cli_quote(q, path));
	r->ncols = 4;
	char absent[128] = "";
	for (int i = 0; i < RC_COUNT; i++) {
		struct chan *c = &r->ch[i];
		c->info = rtctl_chan_info((enum rtctl_ch)i);
		if (mask && !(mask & (1u << i)))
			continue;
		c->r = rtctl_chan_open(x, (enum rtctl_ch)i, BUS_FROM_HEAD);
		if (!c->r && (mask || errno != ENOENT)) {
			fprintf(stderr, "rtctl record: channel %s: %s\n", c->info->name,
				errno == ENOENT ? "not on this instance: is its writer running? "
						  "(rtctl status)"
						: bus_errmsg());
			goto fail;
		}
		if (!c->r) {
			size_t l = strlen(absent);
			snprintf(absent + l, sizeof absent - l, "%s%s", l ? "," : "", c->info->name);
			continue;
		}
		c->on = true;
		c->col = r->ncols;
		r->ncols += c->info->nfields;
		c->prev_epoch = bus_reader_epoch(c->r);
		/* the queue holds what one poll can drain (the ring) and the
		 * records of the hold time after it, allocated and touched now:
		 * recording neither allocates nor grows (push() still doubles
		 * it for a ring that holds less than half the hold time) */
		size_t cap = (size_t)bus_reader_capacity(c->r) * 3 / 2;
		c->q = malloc(cap * c->info->size);
		if (!c->q) {
			fprintf(stderr, "rtctl record: channel %s: out of memory for a queue of %zu "
					"records\n", c->info->name, cap);
			goto fail;
		}
		memset(c->q, 0, cap * c->info->size);
		c->cap = cap;
	}
	r->spool = rtctl_spool_open(path, r->path);
	if (!r->spool) {
		fprintf(stderr, "rtctl record: %s: cannot create: %s%s\n", r->path, strerror(errno),
			*path ? "" : " (an empty file name)");
		goto fail;
	}
	r->f = rtctl_spool_file(r->spool);
	r->behind_note_bytes = BEHIND_NOTE_BYTES;
	r->t0_ns = bus_now_ns();
	r->last_out_ns = INT64_MIN;
	fprintf(r->f,
		"# rtctl record: instance %s, config %s; t_s = seconds since CLOCK_MONOTONIC "
		"%.9f s\n"
		"# a row per bus record, merged in time order: t_s, channel, seq, epoch, then "
		"CHANNEL.FIELD columns (SI unit suffixes), filled for the row's own channel only\n"
		"# '#' lines are notes: lost records, gaps, stale/dead writers, restarts, counts\n",
		x->instance, x->config_src, (double)r->t0_ns * 1e-9);
	fprintf(r->f, "# channels:");
	for (int i = 0; i < RC_COUNT; i++)
		if (r->ch[i].on)
			fprintf(r->f, " %s (window %.3f s)", r->ch[i].info->name,
				(double)x->window_ns[i] * 1e-9);
	if (absent[0])
		fprintf(r->f, "; not present, not recorded: %s", absent);
	fprintf(r->f, "\nt_s,channel,seq,epoch");
	for (int i = 0; i < RC_COUNT; i++)
		for (size_t k = 0; r->ch[i].on && k < r->ch[i].info->nfields; k++)
			fprintf(r->f, ",%s.%s", r->ch[i].info->name, r->ch[i].info->fields[k].name);
	fputc('\n', r->f);
	r->werr = ferror(r->f) != 0;
	return r;
fail:
	for (int i = 0; i < RC_COUNT; i++) {
		if (r->ch[i].r)
			bus_reader_close(r->ch[i].r);
		free(r->ch[i].q);
	}
	free(r);
	return NULL;
}

static void write_row(struct rtctl_rec *r, int i)
{
	struct chan *c = &r->ch[i];
	const struct bus_rec_head *h = front(c);
	fprintf(r->f, "%.6f,%s,%" PRIu64 ",%" PRIu32, rel_s(r, h->t_ns), c->info->name, h->seq,
		h->epoch);
	for (size_t col = 4; col < r->ncols; col++) {
		fputc(',', r->f);
		if (col >= c->col && col < c->col + c->info->nfields)
			rtctl_field_print(r->f, &c->info->fields[col - c->col], h, false);
	}
	fputc('\n', r->f);
	c->rows++;
	c->head = (c->head + 1) % c->cap;
	c->n--;
}

/* Writes rows and notes up to until_ns (INT64_MAX: everything), stopping
 * at a batch boundary once deadline_ns (INT64_MAX: none) has passed. */
static void emit(struct rtctl_rec *r, int64_t until_ns, int64_t deadline_ns)
{
	for (unsigned k = 1;; k++) {
		if (k % RTCTL_REC_BATCH == 0 && deadline_ns != INT64_MAX && bus_now_ns() >= deadline_ns)
			break; /* the rest at the next poll: the rings first */
		int best = -1;
		int64_t bt = INT64_MAX;
		for (int i = 0; i < RC_COUNT; i++)
			if (r->ch[i].on && r->ch[i].n && front(&r->ch[i])->t_ns < bt) {
				bt = front(&r->ch[i])->t_ns;
				best = i;
			}
		if (r->nnotes && r->notes[0].t_ns <= bt && r->notes[0].t_ns <= until_ns) {
			fprintf(r->f, "# t_s=%.6f %s\n", rel_s(r, r->notes[0].t_ns), r->notes[0].text);
			memmove(&r->notes[0], &r->notes[1], (r->nnotes - 1) * sizeof *r->notes);
			r->nnotes--;
			continue;
		}
		if (best < 0 || bt > until_ns)
			break;
		if (bt < r->last_out_ns)
			note(r, r->last_out_ns, "late %s record of t_s=%.6f written out of order "
						"(published more than %.2f s after its time)",
			     r->ch[best].info->name, rel_s(r, bt), RTCTL_REC_HOLD_S);
		if (bt > r->last_out_ns)
			r->last_out_ns = bt;
		write_row(r, best);
	}
}

static void drain(struct rtctl_rec *r, int i, int64_t now_ns)
{
	struct chan *c = &r->ch[i];
	union {
		struct ch_xbee_rec xbee;
		struct ch_servo_rec servo;
		struct ch_loadcell_rec loadcell;
		struct ch_stepper_rec stepper;
		struct ch_cmd_rec cmd;
		struct ch_ctl_rec ctl;
		struct ch_truth_rec truth;
	} rec;
	uint64_t lost;
	const int64_t window = r->x->window_ns[i];
	while (bus_reader_next(c->r, &rec, &lost) == 1) {
		const struct bus_rec_head *h = &rec.xbee.h;
		if (lost) {
			c->lost += lost;
			note(r, h->t_ns - 1, "lost %s: %" PRIu64 " records overwritten before rtctl read "
					     "them (lapped)",
			     c->info->name, lost);
		}
		if (c->have_prev && h->epoch != c->prev_epoch)
			note(r, h->t_ns - 1, "restart %s: writer epoch %" PRIu32 " -> %" PRIu32
					     " (pid %d); no record from t_s=%.6f to %.6f (%.3f s)",
			     c->info->name, c->prev_epoch, h->epoch, (int)bus_reader_writer_pid(c->r),
			     rel_s(r, c->prev_t_ns), rel_s(r, h->t_ns),
			     (double)(h->t_ns - c->prev_t_ns) * 1e-9);
		else if (!c->have_prev && h->epoch != c->prev_epoch)
			note(r, h->t_ns - 1, "restart %s: writer epoch %" PRIu32 " -> %" PRIu32
					     " (pid %d) before its first record here",
			     c->info->name, c->prev_epoch, h->epoch, (int)bus_reader_writer_pid(c->r));
		else if (c->have_prev && h->t_ns - c->prev_t_ns > window)
			note(r, c->prev_t_ns + window,
			     "gap %s: no record for %.3f s (window %.3f s), from t_s=%.6f to %.6f",
			     c->info->name, (double)(h->t_ns - c->prev_t_ns) * 1e-9,
			     (double)window * 1e-9, rel_s(r, c->prev_t_ns), rel_s(r, h->t_ns));
		c->have_prev = true;
		c->prev_t_ns = h->t_ns;
		c->prev_epoch = h->epoch;
		if (push(c, &rec) < 0) {
			note(r, h->t_ns, "out of memory: %s record dropped", c->info->name);
			c->lost++;
		}
	}
	bool stale = bus_reader_stale(c->r, now_ns, window);
	if (stale != c->stale)
		note(r, stale ? bus_reader_heartbeat_ns(c->r) + window : now_ns,
		     stale ? "stale %s: heartbeat older than its window (%.3f s)"
			   : "fresh %s: heartbeat back within its window (%.3f s)",
		     c->info->name, (double)window * 1e-9);
	c->stale = stale;
}

static void check_writers(struct rtctl_rec *r, int64_t now_ns)
{
	for (int i = 0; i < RC_COUNT; i++) {
		struct chan *c = &r->ch[i];
		if (!c->on)
			continue;
		bool dead = bus_reader_writer_alive(c->r) <= 0;
		if (dead != c->dead)
			note(r, now_ns, dead ? "dead %s: its writer is gone (lock released)"
					     : "alive %s: a writer holds the channel again",
			     c->info->name);
		c->dead = dead;
		if (!bus_reader_replaced(c->r))
			continue;
		struct bus_reader *n = rtctl_chan_open(r->x, (enum rtctl_ch)i, BUS_FROM_OLDEST);
		if (!n)
			continue; /* being recreated: next check */
		drain(r, i, now_ns); /* the old segment's last records */
		bus_reader_close(c->r);
		c->r = n;
		note(r, now_ns, "replaced %s: a new segment (another layout or capacity); reading "
				"it from its oldest record",
		     c->info->name);
	}
}

int rtctl_rec_poll(struct rtctl_rec *r)
{
	int64_t now = bus_now_ns();
	for (int i = 0; i < RC_COUNT; i++)
		if (r->ch[i].on)
			drain(r, i, now);
	if (now - r->last_check_ns >= CHECK_EVERY_NS) {
		check_writers(r, now);
		r->last_check_ns = now;
	}
	emit(r, now - (int64_t)(RTCTL_REC_HOLD_S * 1e9), bus_now_ns() + r->emit_budget_ns);
	size_t b = rtctl_rec_backlog(r);
	if (b > r->backlog_max)
		r->backlog_max = b;
	if ((rtctl_spool_handoff(r->spool) < 0 || ferror(r->f)) && !r->werr) {
		int e = rtctl_spool_error(r->spool);
		fprintf(stderr, "rtctl record: %s: write error: %s%s\n", r->path,
			strerror(e ? e : EIO),
			e == ENOMEM ? " (no memory for the rows waiting; the file ends before them)"
				    : "");
		r->werr = true;
	}
	size_t w, most;
	rtctl_spool_bytes(r->spool, &w, &most);
	if (w >= r->behind_note_bytes) {
		note(r, now, "the file is behind: %.0f MiB of rows in memory waiting for the disk",
		     (double)w / (1 << 20));
		while (r->behind_note_bytes <= w)
			r->behind_note_bytes *= 2;
	}
	return r->werr ? -1 : 0;
}

size_t rtctl_rec_backlog(const struct rtctl_rec *r)
{
	size_t n = 0;
	for (int i = 0; i < RC_COUNT; i++)
		n += r->ch[i].on ? r->ch[i].n : 0;
	return n;
}

void rtctl_rec_set_emit_budget(struct rtctl_rec *r, double s)
{
	r->emit_budget_ns = s > 0 ? (int64_t)(s * 1e9) : 0;
}

int rtctl_rec_close(struct rtctl_rec *r, bool (*give_up)(void))
{
	int64_t now = bus_now_ns();
	for (int i = 0; i < RC_COUNT; i++)
		if (r->ch[i].on)
			drain(r, i, now);
	emit(r, INT64_MAX, INT64_MAX);
	fprintf(r->f, "# end: %.3f s recorded; records per channel:", rel_s(r, now));
	fprintf(stderr, "rtctl record: %s: %.3f s;", r->path, rel_s(r, now));
	for (int i = 0; i < RC_COUNT; i++) {
		struct chan *c = &r->ch[i];
		if (!c->on)
			continue;
		fprintf(r->f, " %s=%" PRIu64 " (lost %" PRIu64 ")", c->info->name, c->rows, c->lost);
		fprintf(stderr, " %s %" PRIu64 " (lost %" PRIu64 ")", c->info->name, c->rows, c->lost);
		bus_reader_close(c->r);
		free(c->q);
	}
	/* the hold time's records always wait; more is the CPU behind; bytes
	 * waiting for the disk are the disk behind */
	size_t waiting, disk;
	rtctl_spool_bytes(r->spool, &waiting, &disk);
	fprintf(r->f, "; most records waiting to be written: %zu; most bytes waiting for the "
		      "disk: %zu\n", r->backlog_max, disk);
	fprintf(stderr, "; at most %zu records waited to be written, %zu bytes for the disk\n",
		r->backlog_max, disk);
	int e = rtctl_spool_close(r->spool, give_up);
	if (e && !r->werr && e != ECANCELED) /* a poll said it already; close says a give-up */
		fprintf(stderr, "rtctl record: %s: write error: %s\n", r->path, strerror(e));
	int rc = r->werr || e ? -1 : 0;
	free(r->notes);
	free(r);
	return rc;
}
