/*
 * snapshot_fixture.h - building environment snapshots in the engine tests
 * from whole-unit values (mm, degrees), shared by the stage and sanity tests.
 */
#ifndef SNAPSHOT_FIXTURE_H
#define SNAPSHOT_FIXTURE_H

#include <stdint.h>

#include "rb_engine.h"

/* whole units to Q4 (exact for the sixteenths the tests use) */
#define MM(x) ((int32_t)((x) * 16))

static inline void snapshot_add(rb_snapshot_t *snap, uint8_t cls, double dist_mm, double heading_deg,
                                double radius_mm)
{
    rb_object_t *o = &snap->obj[snap->count++];
    o->cls = cls;
    o->distance = MM(dist_mm);
    o->heading = MM(heading_deg);
    o->radius = MM(radius_mm);
}

#endif /* SNAPSHOT_FIXTURE_H */
