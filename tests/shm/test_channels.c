/*
 * test_channels.c - the channel records: compiled with -Wpadded (so a hole
 * in any record is a build error), each one round-trips through a channel
 * of its own type, and a reader of one type is refused by another's segment.
 */
#include <stdio.h>
#include <string.h>

#include "shm/channels.h"
#include "tests/testutil.h"

struct chan {
	const char *name;
	uint32_t type, size;
};

static const struct chan chans[] = {
	{ CH_XBEE, CH_TYPE_XBEE, sizeof(struct ch_xbee_rec) },
	{ CH_SERVO, CH_TYPE_SERVO, sizeof(struct ch_servo_rec) },
	{ CH_LOADCELL, CH_TYPE_LOADCELL, sizeof(struct ch_loadcell_rec) },
	{ CH_STEPPER, CH_TYPE_STEPPER, sizeof(struct ch_stepper_rec) },
	{ CH_CMD, CH_TYPE_CMD, sizeof(struct ch_cmd_rec) },
	{ CH_CTL, CH_TYPE_CTL, sizeof(struct ch_ctl_rec) },
	{ CH_TRUTH, CH_TYPE_TRUTH, sizeof(struct ch_truth_rec) },
};
#define NCHAN (sizeof chans / sizeof chans[0])

static void test_every_record_round_trips(void **state)
{
	(void)state;
	const char *inst = tu_instance("chans");
	for (size_t i = 0; i < NCHAN; i++) {
		tu_cleanup_channel(inst, chans[i].name);
		struct bus_writer *w =
			bus_writer_open(inst, chans[i].name, chans[i].type, chans[i].size, NULL);
		assert_non_null(w);
		struct bus_reader *r = bus_reader_open(inst, chans[i].name, chans[i].type,
						       chans[i].size, BUS_FROM_HEAD);
		assert_non_null(r);
		unsigned char in[1024], out[1024];
		assert_true(chans[i].size <= sizeof in);
		for (size_t b = 0; b < chans[i].size; b++)
			in[b] = (unsigned char)(b * 7 + i);
		memset(in, 0, sizeof(struct bus_rec_head));
		bus_writer_publish(w, in, 1);
		assert_int_equal(bus_reader_next(r, out, NULL), 1);
		assert_memory_equal(in + sizeof(struct bus_rec_head), out + sizeof(struct bus_rec_head),
				    chans[i].size - sizeof(struct bus_rec_head));
		/* every other channel's layout is refused on this segment */
		for (size_t j = 0; j < NCHAN; j++) {
			if (j == i)
				continue;
			assert_null(bus_reader_open(inst, chans[i].name, chans[j].type,
						    chans[j].size, BUS_FROM_HEAD));
		}
		bus_reader_close(r);
		bus_writer_close(w);
	}
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_every_record_round_trips),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
