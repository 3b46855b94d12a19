/* hs_wb_json.c - see hs_wb_json.h. */
#include "hs_wb_json.h"

#include <string.h>

#include "hs_kb.h"
#include "robutt_kb_desc.h"
#include "robutt_robot.h"

/* the page's description of the KB must be the engine's */
#if RB_KB_DESC_FINGERPRINT32 != RB_KB_FINGERPRINT32
#error "robutt_kb_desc.h was generated from another knowledge base: rerun robutt-gen describe"
#endif
#if !RB_CFG_TRACE
#error "the workbench shows the fired rules: build robutt-sim with RB_CFG_TRACE=1"
#endif

void hs_wb_json_str(FILE *f, const char *s)
{
    if (s == NULL) {
        fputs("null", f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(f, "\\%c", c);
        else if (c < 0x20u || c == '<' || c == '>' || c == '&')
            fprintf(f, "\\u%04x", c);
        else
            fputc(c, f);
    }
    fputc('"', f);
}

void hs_wb_json_num(FILE *f, double v, int decimals)
{
    char buf[64];
    int n = snprintf(buf, sizeof buf, "%.*f", decimals, v);
    if (n <= 0 || (size_t)n >= sizeof buf) {
        fputs("0", f);
        return;
    }
    if (strchr(buf, '.') != NULL) {
        while (n > 0 && buf[n - 1] == '0')
            buf[--n] = '\0';
        if (n > 0 && buf[n - 1] == '.')
            buf[--n] = '\0';
    }
    if (strcmp(buf, "-0") == 0)
        strcpy(buf, "0");
    fputs(buf, f);
}

static int scenario_moves(const hs_sc_obj_t *o)
{
    return o->n_wp > 0u || o->vx != 0.0 || o->vy != 0.0;
}

void hs_wb_json_head(FILE *f, const char *mode, const hs_scenario_t *sc, const char *scenario_path)
{
    fprintf(f, "{\"format\":1,\"mode\":");
    hs_wb_json_str(f, mode);
    fprintf(f, ",\"kb\":");
    (void)fwrite(rb_kb_desc_json, 1, sizeof rb_kb_desc_json, f);
    fprintf(f, ",\"robot\":{\"name\":");
    hs_wb_json_str(f, RB_ROBOT_NAME);
    fprintf(f, ",\"radius_mm\":");
    if (sc != NULL)
        hs_wb_json_num(f, sc->robot_radius, 3);
    else
        fputs("null", f);
    fprintf(f, ",\"wheels\":[");
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++)
        fprintf(f, "%s{\"node\":%u,\"angle_deg\":%d}", i ? "," : "", (unsigned)hs_kb_robot()->wheel[i].node_id,
                (int)hs_kb_robot()->wheel[i].angle_deg);
    fprintf(f, "]},\"scenario\":");
    if (sc == NULL) {
        fputs("null", f);
    } else {
        fprintf(f, "{\"name\":");
        hs_wb_json_str(f, sc->name);
        fprintf(f, ",\"file\":");
        hs_wb_json_str(f, scenario_path);
        fprintf(f, ",\"time_slice_s\":");
        hs_wb_json_num(f, sc->time_slice, 6);
        fprintf(f, ",\"reach_distance_mm\":");
        hs_wb_json_num(f, sc->reach_distance, 3);
        fprintf(f, ",\"start\":[");
        hs_wb_json_num(f, sc->robot_x, 3);
        fputc(',', f);
        hs_wb_json_num(f, sc->robot_y, 3);
        fputc(',', f);
        hs_wb_json_num(f, sc->robot_heading, 3);
        /* target: the goal object's index, null when the task has none (survive) */
        if (sc->target != HS_NO_GOAL)
            fprintf(f, "],\"task\":\"%s\",\"target\":%u,\"objects\":[", hs_task_name(sc->goal.task),
                    (unsigned)sc->target);
        else
            fprintf(f, "],\"task\":\"%s\",\"target\":null,\"objects\":[", hs_task_name(sc->goal.task));
        for (uint16_t i = 0; i < sc->n_obj; i++) {
            const hs_sc_obj_t *o = &sc->obj[i];
            fprintf(f, "%s{\"name\":", i ? "," : "");
            hs_wb_json_str(f, o->name);
            fprintf(f, ",\"class\":%u,\"x\":", (unsigned)o->cls);
            hs_wb_json_num(f, o->x, 3);
            fprintf(f, ",\"y\":");
            hs_wb_json_num(f, o->y, 3);
            fprintf(f, ",\"radius\":");
            hs_wb_json_num(f, o->radius, 3);
            fprintf(f, ",\"moving\":%s}", scenario_moves(o) ? "true" : "false");
        }
        fputs("]}", f);
    }
    fprintf(f, ",\"steps\":[");
}

static void json_q(FILE *f, const char *key, const int32_t *v, unsigned n, double scale, int decimals)
{
    fprintf(f, ",\"%s\":[", key);
    for (unsigned i = 0; i < n; i++) {
        if (i)
            fputc(',', f);
        hs_wb_json_num(f, (double)v[i] / scale, decimals);
    }
    fputc(']', f);
}

void hs_wb_json_step(FILE *f, const hs_wb_step_t *s)
{
    const hs_step_out_t *so = s->so;
    const rb_output_t *out = so->out;
    int valid = so->engine == RB_OK || so->engine == RB_DEFAULTED;
    fprintf(f, "{\"step\":%u,\"t\":", (unsigned)so->step);
    hs_wb_json_num(f, so->t, 6);
    fprintf(f, ",\"status\":\"%s\",\"reason\":", hs_output_status(so->engine));
    hs_wb_json_str(f, so->reason);
    /* the object the safety envelope capped this step for, as an index of
     * scenario.objects (run only: replay has no scenario) */
    if (s->sc != NULL && so->limit.object != NULL) {
        for (uint16_t i = 0; i < s->sc->n_obj; i++) {
            if (strcmp(s->sc->obj[i].name, so->limit.object) == 0) {
                fprintf(f, ",\"limit\":%u", (unsigned)i);
                break;
            }
        }
    }
    fprintf(f, ",\"pose\":");
    if (s->pose != NULL) {
        fputc('[', f);
        hs_wb_json_num(f, s->pose->x, 3);
        fputc(',', f);
        hs_wb_json_num(f, s->pose->y, 3);
        fputc(',', f);
        hs_wb_json_num(f, s->pose->heading, 3);
        fputc(']', f);
    } else {
        fputs("null", f);
    }
    if (s->sc != NULL) {
        fprintf(f, ",\"moving\":[");
        int first = 1;
        for (uint16_t i = 0; i < s->sc->n_obj; i++) {
            if (!scenario_moves(&s->sc->obj[i]))
                continue;
            double x, y;
            hs_scenario_position(&s->sc->obj[i], s->t_pose, &x, &y);
            fprintf(f, "%s[%u,", first ? "" : ",", (unsigned)i);
            hs_wb_json_num(f, x, 3);
            fputc(',', f);
            hs_wb_json_num(f, y, 3);
            fputc(']', f);
            first = 0;
        }
        fputc(']', f);
    }
    /* the engine's input, Q4 as it saw it: [class, distance, heading, radius] */
    fprintf(f, ",\"objects\":");
    if (s->snap != NULL) {
        fputc('[', f);
        for (uint16_t i = 0; i < s->snap->count; i++) {
            const rb_object_t *o = &s->snap->obj[i];
            fprintf(f, "%s[%u,%d,%d,%d]", i ? "," : "", (unsigned)o->cls, (int)o->distance, (int)o->heading,
                    (int)o->radius);
        }
        fputc(']', f);
    } else {
        fputs("null", f);
    }
    json_q(f, "outputs", out->value, hs_kb_tables()->n_outvars, 16.0, 4);
    fprintf(f, ",\"defaulted\":[");
    for (unsigned i = 0; i < hs_kb_tables()->n_outvars; i++)
        fprintf(f, "%s%s", i ? "," : "", out->out_status[i] == RB_OUT_DEFAULT ? "true" : "false");
    fprintf(f, "],\"activation\":[");
    for (unsigned b = 0; b < hs_kb_tables()->n_behaviours; b++) {
        if (b)
            fputc(',', f);
        hs_wb_json_num(f, (double)out->activation[b] / 32768.0, 6);
    }
    fprintf(f, "],\"active\":[");
    for (unsigned b = 0; b < hs_kb_tables()->n_behaviours; b++)
        fprintf(f, "%s%s", b ? "," : "", out->active[b] ? "true" : "false");
    /* the engine's own product, weight x trigger degree */
    fprintf(f, "],\"desirability\":[");
    for (unsigned b = 0; b < hs_kb_tables()->n_behaviours; b++) {
        if (b)
            fputc(',', f);
        hs_wb_json_num(f, (double)hs_kb_tables()->behaviours[b].weight / 32768.0 * (double)out->activation[b] / 32768.0, 6);
    }
    fprintf(f, "],\"rules_evaluated\":%u,\"fired\":[", (unsigned)out->rules_evaluated);
    int first = 1;
    for (unsigned r = 0; r < hs_kb_tables()->n_rules; r++) {
        if (out->rule_strength[r] == 0u)
            continue;
        fprintf(f, "%s[%u,", first ? "" : ",", r);
        hs_wb_json_num(f, (double)out->rule_strength[r] / 32768.0, 6);
        fputc(']', f);
        first = 0;
    }
    /* every output set's aggregated activation: the heights of the clipped sets */
    fprintf(f, "],\"alpha\":");
    if (valid && s->eng != NULL) {
        fputc('[', f);
        for (unsigned i = 0; i < hs_kb_tables()->n_outsets; i++) {
            if (i)
                fputc(',', f);
            hs_wb_json_num(f, (double)s->eng->alpha[i] / 32768.0, 6);
        }
        fputc(']', f);
    } else {
        fputs("null", f);
    }
    json_q(f, "wheels", so->wheel, RB_ROBOT_N_WHEELS, 1.0, 0);
    fprintf(f, ",\"canopen\":");
    if (s->master != NULL) {
        const rb_co_master_t *m = s->master;
        fprintf(f, "{\"phase\":%u,\"fault\":%u,\"fault_node\":%u,\"drives\":[", (unsigned)m->phase,
                (unsigned)m->fault, (unsigned)m->fault_node);
        for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++) {
            const rb_co_node_t *n = &m->node[i];
            fprintf(f, "%s{\"node\":%u,\"nmt\":%u,\"ds402\":%u,\"statusword\":%u,\"vel_sent\":%d,\"vel_actual\":%d}",
                    i ? "," : "", (unsigned)n->node_id, (unsigned)n->nmt, (unsigned)n->ds402,
                    (unsigned)n->statusword, (int)n->vel_sent, (int)n->vel_actual);
        }
        fputs("]}", f);
    } else {
        fputs("null", f);
    }
    fputc('}', f);
}

void hs_wb_json_tail(FILE *f, const char *outcome, const char *hit, const hs_pose_t *final_pose,
                     unsigned n_steps)
{
    fprintf(f, "],\"result\":{\"steps\":%u,\"outcome\":", n_steps);
    hs_wb_json_str(f, outcome);
    fprintf(f, ",\"hit\":");
    hs_wb_json_str(f, hit);
    fprintf(f, ",\"final_pose\":");
    if (final_pose != NULL) {
        fputc('[', f);
        hs_wb_json_num(f, final_pose->x, 3);
        fputc(',', f);
        hs_wb_json_num(f, final_pose->y, 3);
        fputc(',', f);
        hs_wb_json_num(f, final_pose->heading, 3);
        fputc(']', f);
    } else {
        fputs("null", f);
    }
    fputs("}}", f);
}
