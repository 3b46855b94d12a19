/*
 * ram_sizes.c - compiled for the firmware's target with the firmware's
 * flags, never linked: each array's symbol size (nm -S) is the size of one
 * state struct on the target, so `make size` can split the board's static
 * rb_app_t (one symbol in main.c) into the components it holds.
 */
#include <stdint.h>
#include "rb_app.h"

const uint8_t rb_size_app[sizeof(rb_app_t)] = {0};
const uint8_t rb_size_envlink[sizeof(rb_envlink_rx_t)] = {0};
const uint8_t rb_size_engine[sizeof(rb_engine_t) + sizeof(rb_output_t)] = {0};
const uint8_t rb_size_kin[sizeof(rb_ramp_t)] = {0};
const uint8_t rb_size_canopen[sizeof(rb_co_master_t)] = {0};
