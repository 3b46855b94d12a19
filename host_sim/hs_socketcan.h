/*
 * hs_socketcan.h - rb_can_port_t on a Linux SocketCAN raw socket.
 *
 * Non-blocking: send maps EAGAIN/ENOBUFS (the queue of the interface is
 * full) to RB_ERR_BUSY, recv maps EAGAIN to RB_NO_DATA. Error frames
 * (CAN_RAW_ERR_FILTER on bus-off, controller and restart classes) update the
 * bus state instead of reaching the master; an error frame is also handed
 * out with RB_CAN_FLAG_ERR so that a log shows it. Bus-off recovery is the
 * kernel's (`ip link set can0 type can restart-ms 100`), so recover is
 * a no-op that reports the state the kernel last told us.
 *
 * This kernel may have no CAN at all: open then fails with a clear
 * `iface: error: ...` (errno 97, EAFNOSUPPORT) and returns RB_ERR_IO.
 */
#ifndef HS_SOCKETCAN_H
#define HS_SOCKETCAN_H

#include <stdint.h>
#include "rb_can_port.h"
#include "rb_status.h"

typedef struct {
    int fd;
    rb_bus_state_t state;
    uint32_t n_tx, n_rx, n_err_frames;
} hs_socketcan_t;

rb_status_t hs_socketcan_open(hs_socketcan_t *s, const char *iface, rb_can_port_t *port);
void hs_socketcan_close(hs_socketcan_t *s);

#endif /* HS_SOCKETCAN_H */
