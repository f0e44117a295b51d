/*
 * bus_common.c - naming, error messages and header validation shared by the
 * bus writer and reader. Invariant: every refusal names the segment, what
 * was found, what was expected and what to do about it.
 */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "bus_internal.h"

static _Thread_local char errbuf[512];

const char *bus_errmsg(void)
{
	return errbuf[0] ? errbuf : "no bus error";
}

int bus_fail(int err, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(errbuf, sizeof errbuf, fmt, ap);
	va_end(ap);
	errno = err;
	return -err;
}

static int name_part_ok(const char *s)
{
	if (!s || !*s)
		return 0;
	for (; *s; s++) {
		char c = *s;
		if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
		      (c >= '0' && c <= '9') || c == '_' || c == '-'))
			return 0;
	}
	return 1;
}

int bus_format_name(char out[BUS_NAME_MAX], const char *instance, const char *channel)
{
	if (!name_part_ok(instance) || !name_part_ok(channel))
		return bus_fail(EINVAL,
				"bus: bad channel name \"%s.%s\": instance and channel must be "
				"non-empty and use only letters, digits, '_' and '-'",
				instance ? instance : "(null)", channel ? channel : "(null)");
	int n = snprintf(out, BUS_NAME_MAX, "/%s.%s", instance, channel);
	if (n < 0 || n >= BUS_NAME_MAX)
		return bus_fail(EINVAL, "bus: channel name \"/%s.%s\" is longer than %d bytes",
				instance, channel, BUS_NAME_MAX - 1);
	return 0;
}

int64_t bus_now_ns(void)
{
	struct timespec ts;
	/* CLOCK_MONOTONIC cannot fail with a valid pointer. */
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int bus_layout_check(const char *name, uint32_t record_size)
{
	if (record_size < sizeof(struct bus_rec_head) || record_size % 8u != 0 ||
	    record_size > (1u << 20))
		return bus_fail(EINVAL,
				"bus: %s: record size %u is not valid: it must be a multiple "
				"of 8 in %zu..%u and begin with struct bus_rec_head",
				name, record_size, sizeof(struct bus_rec_head), 1u << 20);
	return 0;
}

int bus_hdr_check(const struct bus_hdr *h, const char *name, size_t seg_bytes,
		  uint32_t record_type, uint32_t record_size)
{
	if (seg_bytes < sizeof *h)
		return bus_fail(EAGAIN,
				"bus: %s: segment is %zu bytes, shorter than its %zu-byte "
				"header: its writer is still creating it (retry) or died "
				"doing so (restart the writer)",
				name, seg_bytes, sizeof *h);
	/* Pairs with the release store of ready in the writer's init: the
	 * layout fields below are read after we see ready == 1. */
	if (atomic_load_explicit(&h->ready, memory_order_acquire) != 1u)
		return bus_fail(EAGAIN,
				"bus: %s: segment not ready (ready word %u, 1 once set up): its "
				"writer is initialising it (retry) or died doing so (restart "
				"the writer)",
				name, atomic_load_explicit(&h->ready, memory_order_relaxed));
	if (h->magic != BUS_MAGIC)
		return bus_fail(EPROTO,
				"bus: %s: not an rtrig bus segment: magic %#llx, expected %#llx "
				"(remove /dev/shm%s if nothing else owns it)",
				name, (unsigned long long)h->magic,
				(unsigned long long)BUS_MAGIC, name);
	if (h->abi_version != BUS_ABI_VERSION)
		return bus_fail(EPROTO,
				"bus: %s: bus ABI version %u in segment, %u in this program: "
				"rebuild so writer and readers match",
				name, h->abi_version, BUS_ABI_VERSION);
	if (h->hdr_size != sizeof *h)
		return bus_fail(EPROTO,
				"bus: %s: header size %u in segment, %zu in this program: "
				"rebuild so writer and readers match",
				name, h->hdr_size, sizeof *h);
	if (h->record_type != record_type)
		return bus_fail(EPROTO,
				"bus: %s: record type %#x in segment, %#x expected by this "
				"program: wrong channel, or writer and reader built from "
				"different versions",
				name, h->record_type, record_type);
	if (h->record_size != record_size)
		return bus_fail(EPROTO,
				"bus: %s: record size %u in segment, %u expected by this "
				"program: writer and reader built from different versions",
				name, h->record_size, record_size);
	if (h->capacity < 2u || (h->capacity & (h->capacity - 1u)) != 0)
		return bus_fail(EPROTO,
				"bus: %s: capacity %u in segment is not a power of two >= 2: "
				"corrupt segment, remove /dev/shm%s and restart its writer",
				name, h->capacity, name);
	if (h->slot_size != bus_slot_size(record_size))
		return bus_fail(EPROTO, "bus: %s: slot size %u in segment, %u expected: corrupt "
				"segment, remove /dev/shm%s and restart its writer",
				name, h->slot_size, bus_slot_size(record_size), name);
	if (h->clock_id != CLOCK_MONOTONIC)
		return bus_fail(EPROTO,
				"bus: %s: clock id %d in segment, %d (CLOCK_MONOTONIC) "
				"expected: corrupt segment, remove /dev/shm%s and restart its "
				"writer",
				name, h->clock_id, CLOCK_MONOTONIC, name);
	size_t want = bus_segment_size(record_size, h->capacity);
	if (seg_bytes < want)
		return bus_fail(EPROTO,
				"bus: %s: segment is %zu bytes, its header (capacity %u slots "
				"of %u bytes) needs %zu: truncated segment or corrupt "
				"capacity, remove /dev/shm%s and restart its writer",
				name, seg_bytes, h->capacity, h->slot_size, want, name);
	return 0;
}
