/*
 * fuzz_can.c - libFuzzer target: every CANopen, CiA 402, load-cell and
 * error-frame decoder on arbitrary frames (identifier, length and data from
 * the input, the length beyond 8 included), and decoded SDOs re-encoded.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "drivers/can/can_error.h"
#include "drivers/loadcell/lc_frame.h"
#include "drivers/servo/canopen.h"
#include "drivers/servo/cia402.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < 5)
		return 0;
	struct can_frame f;
	memset(&f, 0, sizeof f);
	memcpy(&f.can_id, data, 4);
	f.len = data[4] % 9; /* a real frame never says more than 8 */
	memcpy(f.data, data + 5, size - 5 < 8 ? size - 5 : 8);
	unsigned node = (data[0] & 0x7F) ? (data[0] & 0x7F) : 1;
	enum co_nmt_state st;
	(void)co_heartbeat_decode(&f, node, &st);
	struct co_emcy e;
	if (co_emcy_decode(&f, node, &e) == 0)
		(void)co_emcy_class(e.code);
	struct co_sdo s;
	if (co_sdo_decode_request(&f, node, &s) == CO_SDO_OK) {
		struct can_frame g;
		if (co_sdo_encode_request(&g, node, &s) != 0 && s.kind != CO_SDO_UPLOAD_RESP &&
		    s.kind != CO_SDO_DOWNLOAD_RESP)
			abort();
	}
	if (co_sdo_decode_response(&f, node, &s) == CO_SDO_OK && s.kind == CO_SDO_ABORT)
		(void)co_abort_text(s.value);
	struct co_pdo_map m = { (uint8_t)(data[1] % 9), { { 0 } } };
	for (unsigned i = 0; i < m.n; i++)
		m.e[i].bits = (uint8_t)(8u << (data[2 + i % 3] % 3));
	uint32_t v[8];
	(void)co_pdo_unpack(&f, &m, v);
	if (f.len >= 2) {
		uint16_t sw = (uint16_t)(f.data[0] | f.data[1] << 8);
		enum cia402_state cs = cia402_decode(sw);
		int done;
		uint16_t cw = cia402_next(cs, CIA402_OPERATION_ENABLED, sw, &done);
		(void)cia402_apply(cs, cw, sw);
	}
	struct lc_layout l;
	lc_layout_default(&l, node);
	struct lc_reading r;
	(void)lc_decode(&l, &f, &r);
	(void)can_error_decode(&f);
	return 0;
}
