/*
 * bus_types.h - the registry of record type ids, so that no two record
 * layouts share one. An id is (family << 16) | layout version: bump the
 * version whenever a record's fields change, even at the same size, so
 * that readers built against the old layout are refused.
 */
#ifndef RTRIG_SHM_BUS_TYPES_H
#define RTRIG_SHM_BUS_TYPES_H

#define BUS_TYPE(family, version) (((unsigned)(family) << 16) | (unsigned)(version))

/* families 0x0001..0x00ff: rig channels (xbee, servo, loadcell, stepper,
 * cmd, ctl, truth), defined with their records */

/* test and benchmark records */
#define BUS_TYPE_TEST BUS_TYPE(0x7e57, 1)  /* tests/testutil.h: struct tu_rec */
#define BUS_TYPE_BENCH BUS_TYPE(0xbe4c, 1) /* tests/bench: 56-byte record */

#endif
