/* hs_socketcan.c - see hs_socketcan.h. */
#include "hs_socketcan.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include "hs_diag.h"

static rb_status_t sc_send(void *ctx, const rb_can_frame_t *frame)
{
    hs_socketcan_t *s = ctx;
    if (frame == NULL)
        return RB_ERR_NULL;
    if (frame->dlc > 8u || (frame->flags & RB_CAN_FLAG_ERR))
        return RB_ERR_ARG;
    if (s->state == RB_BUS_OFF)
        return RB_ERR_IO;
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = frame->id;
    if (frame->flags & RB_CAN_FLAG_EFF)
        cf.can_id = (frame->id & CAN_EFF_MASK) | CAN_EFF_FLAG;
    else
        cf.can_id = frame->id & CAN_SFF_MASK;
    if (frame->flags & RB_CAN_FLAG_RTR)
        cf.can_id |= CAN_RTR_FLAG;
    cf.can_dlc = frame->dlc;
    memcpy(cf.data, frame->data, frame->dlc);
    ssize_t n = send(s->fd, &cf, sizeof cf, MSG_DONTWAIT);
    if (n == (ssize_t)sizeof cf) {
        s->n_tx++;
        return RB_OK;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS))
        return RB_ERR_BUSY;
    return RB_ERR_IO;
}

static void take_error(hs_socketcan_t *s, const struct can_frame *cf)
{
    s->n_err_frames++;
    if (cf->can_id & CAN_ERR_BUSOFF) {
        s->state = RB_BUS_OFF;
        return;
    }
    if (cf->can_id & CAN_ERR_RESTARTED) {
        s->state = RB_BUS_ACTIVE;
        return;
    }
    if ((cf->can_id & CAN_ERR_CRTL) && cf->can_dlc > 1u) {
        uint8_t c = cf->data[1];
        if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE))
            s->state = RB_BUS_PASSIVE;
        else if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING))
            s->state = RB_BUS_WARNING;
#ifdef CAN_ERR_CRTL_ACTIVE
        else if (c & CAN_ERR_CRTL_ACTIVE)
            s->state = RB_BUS_ACTIVE;
#endif
    }
}

static rb_status_t sc_recv(void *ctx, rb_can_frame_t *frame)
{
    hs_socketcan_t *s = ctx;
    if (frame == NULL)
        return RB_ERR_NULL;
    struct can_frame cf;
    ssize_t n = recv(s->fd, &cf, sizeof cf, MSG_DONTWAIT);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
        return RB_NO_DATA;
    if (n != (ssize_t)sizeof cf)
        return RB_ERR_IO;
    memset(frame, 0, sizeof *frame);
    frame->dlc = cf.can_dlc > 8u ? 8u : cf.can_dlc;
    memcpy(frame->data, cf.data, frame->dlc);
    if (cf.can_id & CAN_ERR_FLAG) {
        take_error(s, &cf);
        frame->id = cf.can_id & CAN_ERR_MASK;
        frame->flags = RB_CAN_FLAG_ERR;
        return RB_OK;
    }
    if (cf.can_id & CAN_EFF_FLAG) {
        frame->id = cf.can_id & CAN_EFF_MASK;
        frame->flags |= RB_CAN_FLAG_EFF;
    } else {
        frame->id = cf.can_id & CAN_SFF_MASK;
    }
    if (cf.can_id & CAN_RTR_FLAG)
        frame->flags |= RB_CAN_FLAG_RTR;
    s->n_rx++;
    return RB_OK;
}

static rb_status_t sc_bus_state(void *ctx, rb_bus_state_t *state)
{
    hs_socketcan_t *s = ctx;
    if (state == NULL)
        return RB_ERR_NULL;
    *state = s->state;
    return RB_OK;
}

static rb_status_t sc_recover(void *ctx)
{
    hs_socketcan_t *s = ctx;
    /* the kernel restarts the controller (restart-ms); nothing to do here */
    return s->state == RB_BUS_OFF ? RB_ERR_IO : RB_OK;
}

rb_status_t hs_socketcan_open(hs_socketcan_t *s, const char *iface, rb_can_port_t *port)
{
    if (s == NULL || iface == NULL || port == NULL)
        return RB_ERR_NULL;
    memset(s, 0, sizeof *s);
    s->fd = -1;
    if (strlen(iface) == 0u || strlen(iface) >= IFNAMSIZ) {
        hs_diag_error(iface, 0, "bad CAN interface name");
        return RB_ERR_ARG;
    }
    int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd < 0) {
        int e = errno;
        hs_diag_error(iface, 0, "cannot open a SocketCAN socket: %s (errno %d)%s", strerror(e), e,
                      e == EAFNOSUPPORT ? "; this kernel has no CAN support" : "");
        return RB_ERR_IO;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    memcpy(ifr.ifr_name, iface, strlen(iface));
    if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
        hs_diag_error(iface, 0, "no such CAN interface: %s", strerror(errno));
        close(fd);
        return RB_ERR_IO;
    }
    can_err_mask_t err_mask = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED;
    (void)setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask);
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        hs_diag_error(iface, 0, "cannot bind: %s", strerror(errno));
        close(fd);
        return RB_ERR_IO;
    }
    int flags = fcntl(fd, F_GETFL, 0);
    if (flags >= 0)
        (void)fcntl(fd, F_SETFL, flags | O_NONBLOCK);
    s->fd = fd;
    s->state = RB_BUS_ACTIVE;
    port->ctx = s;
    port->send = sc_send;
    port->recv = sc_recv;
    port->bus_state = sc_bus_state;
    port->recover = sc_recover;
    return RB_OK;
}

void hs_socketcan_close(hs_socketcan_t *s)
{
    if (s != NULL && s->fd >= 0) {
        close(s->fd);
        s->fd = -1;
    }
}
