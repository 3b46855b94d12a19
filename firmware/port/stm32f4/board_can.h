/*
 * board_can.h - the CAN1 bit rate of the image. It is the robot
 * description's (robot.xml canopen/bitrate, RB_ROBOT_CAN_BITRATE in the
 * generated robutt_robot.h): the drives are configured from the same
 * description, so by default the board and the bus agree.
 *
 * A board override (-DRB_BOARD_CAN_BITRATE=..., e.g. in FW_BOARD_FLAGS)
 * that differs from it still builds, but with a warning where main.c takes
 * the rate: a warning that -Werror leaves a warning, since a bench bus at
 * another rate is a legitimate choice, just not a silent one.
 */
#ifndef RB_BOARD_CAN_H
#define RB_BOARD_CAN_H

#include <stdint.h>
#include "robutt_robot.h"

#ifndef RB_BOARD_CAN_BITRATE
#define RB_BOARD_CAN_BITRATE RB_ROBOT_CAN_BITRATE
#endif

#if RB_BOARD_CAN_BITRATE != RB_ROBOT_CAN_BITRATE
/* #warning is an error under -pedantic -Werror; a deprecated declaration
 * used once gives the same message as a real, non-fatal compiler warning. */
_Pragma("GCC diagnostic warning \"-Wdeprecated-declarations\"")
#define RB_BOARD_CAN_STR_(x) #x
#define RB_BOARD_CAN_STR(x) RB_BOARD_CAN_STR_(x)
#define RB_BOARD_CAN_BITRATE_NOTE                                                                   \
    __attribute__((deprecated("RB_BOARD_CAN_BITRATE " RB_BOARD_CAN_STR(RB_BOARD_CAN_BITRATE)        \
                              " differs from robot.xml's canopen/bitrate "                          \
                              RB_BOARD_CAN_STR(RB_ROBOT_CAN_BITRATE)                                \
                              ": the drives are configured for that rate")))
#else
#define RB_BOARD_CAN_BITRATE_NOTE
#endif

/* The bit rate CAN1 runs at, bit/s. */
static inline RB_BOARD_CAN_BITRATE_NOTE uint32_t rb_board_can_bitrate(void)
{
    return (uint32_t)RB_BOARD_CAN_BITRATE;
}

#endif /* RB_BOARD_CAN_H */
