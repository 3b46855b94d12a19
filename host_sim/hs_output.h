/*
 * hs_output.h - the engine's output, one record per step (paper section
 * III: "a new XML formatted file containing information that the robot
 * controller must simply transfer to its actuators"). Same elements as
 * `robutt-gen eval` prints, plus the step, the wheel velocities and, on a
 * safe stop, the reason. docs/output-format.md is the schema of both forms:
 *
 *   <output step="3" t="0.030000">
 *     <speed>350.0000</speed> <phy>0.0000</phy> <jog>0.0000</jog>
 *     <status>ok|defaulted|stop</status>
 *     <default output="jog"/>                    (outputs that took their default)
 *     <reason>input error</reason>               (status stop only)
 *     <master>RUN</master>                       (CANopen master; STOP (fault ...) once latched)
 *     <wheels><wheel index="0" node="1">123</wheel>...</wheels>
 *                       (the target velocities the master last sent, not the engine's wish)
 *     <behaviour name="reach_target" activation="0.812500" active="true"/>
 *     <rules_evaluated>48</rules_evaluated>
 *     <envelope object="O3" cut="41.2500"/>      (the safety envelope capped the
 *                                                  step: the object that cut most,
 *                                                  approach speed removed, mm/s)
 *     <fired rule="4" at="rules.xml:29" strength="0.500000"/>
 *                       (RB_CFG_TRACE: every rule above 0; rule N is the N-th
 *                        <rule> of the rules file, counting from 1)
 *     --explain adds alpha="..." to <fired> (the strength after the behaviour's
 *     desirability) and, before the rules, every map cell above 0:
 *     <cells><cell class="obstacle" sets="close N" degree="0.750000" object="2" name="O1"/>...</cells>
 *                       (object: the 1-based position in the snapshot of the
 *                        object that gave the degree; name only when it has one)
 *   </output>
 *
 * or the same as one JSON object a line (hs_output_write_json).
 */
#ifndef HS_OUTPUT_H
#define HS_OUTPUT_H

#include <stdio.h>
#include "hs_env.h"
#include "rb_engine.h"
#include "rb_envelope.h"
#include "rb_robot.h"

typedef struct {
    const char *object;         /* the object that cut most; NULL: not limited */
    double cut;                 /* approach speed it removed [mm/s] */
} hs_output_limit_t;

/* One map cell above 0 and the object that gave its degree (hs_explain.h). */
typedef struct {
    uint16_t cell;              /* rb_kb_t.cells index */
    rb_q15_t degree;
    uint16_t object;            /* 0-based position in the snapshot */
    char name[HS_NAME_MAX];     /* that object's name, "" for none */
} hs_explain_cell_t;

typedef struct {
    uint16_t n;
    hs_explain_cell_t cell[RB_CFG_MAX_CELLS];
} hs_explain_t;

typedef struct {
    uint32_t step;
    double t;
    rb_status_t engine;         /* RB_OK / RB_DEFAULTED / error (stop) */
    const char *reason;         /* stop: why, else NULL */
    const rb_output_t *out;
    const int32_t *wheel;       /* RB_ROBOT_N_WHEELS drive units */
    const uint8_t *node_id;     /* RB_ROBOT_N_WHEELS, may be NULL */
    const char *master;         /* CANopen master state ("RUN", "STOP (fault ...)"), may be NULL */
    hs_output_limit_t limit;    /* the safety envelope's report */
    const hs_explain_t *explain; /* --explain: the map cells and each rule's alpha; NULL: off */
} hs_step_out_t;

/* One <output> element (no XML declaration), or one JSON object and its
 * newline. RB_ERR_IO when a write failed. */
rb_status_t hs_output_write(FILE *f, const hs_step_out_t *s);
rb_status_t hs_output_write_json(FILE *f, const hs_step_out_t *s);

/* Text as an XML attribute value or element content: & < > " escaped. */
void hs_output_xml_text(FILE *f, const char *s);

/* The envelope's report of the step, with the object's name from env
 * (whose objects are the snapshot's, in order). */
hs_output_limit_t hs_output_limit(const rb_envelope_t *e, const hs_env_t *env);

/* "ok", "defaulted" or "stop". */
const char *hs_output_status(rb_status_t engine);

#endif /* HS_OUTPUT_H */
