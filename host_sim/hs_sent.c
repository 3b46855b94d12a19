/* hs_sent.c - see hs_sent.h. */
#include "hs_sent.h"

#include <stdio.h>
#include <string.h>

#include "hs_diag.h"

const char *hs_sent_fault_name(uint8_t fault)
{
    /* rb_co_fault_t, firmware/include/rb_co_master.h */
    static const char *const names[] = { "none", "boot-up timeout", "SDO abort", "SDO timeout",
                                         "enable timeout", "drive heartbeat lost", "drive not operational",
                                         "emergency message", "drive fault", "drive rebooted", "PDO timeout",
                                         "bus off", "transmit failure", "environment stale", "stopped by the app" };
    return fault < sizeof names / sizeof names[0] ? names[fault] : "unknown fault";
}

void hs_sent_read(const hs_motion_t *m, hs_sent_t *s)
{
    memset(s, 0, sizeof *s);
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        s->wheel[i] = m->master.node[i].vel_sent;
        s->controlword[i] = m->master.node[i].controlword;
    }
    hs_motion_describe(m, s->master, sizeof s->master);
    s->stopped = (uint8_t)(m->master.phase == RB_CO_PHASE_STOP);
    if (s->stopped) {
        s->stop_ms = m->master.fault_ms;
        (void)snprintf(s->reason, sizeof s->reason, "CANopen stop at %u ms: %s", (unsigned)m->master.fault_ms,
                       hs_sent_fault_name(m->master.fault));
    }
}

int hs_sent_report_stop(const hs_sent_t *s)
{
    if (!s->stopped)
        return 0;
    hs_diag_error("canopen", 0, "the master stopped the robot at %u ms: %s; from there the bus carries quick stop "
                  "and velocity 0", (unsigned)s->stop_ms, s->master);
    return 1;
}
