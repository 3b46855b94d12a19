/* hs_output.c - see hs_output.h. */
#include "hs_output.h"

#include "hs_kb.h"

const char *hs_output_status(rb_status_t engine)
{
    if (engine == RB_OK)
        return "ok";
    if (engine == RB_DEFAULTED)
        return "defaulted";
    return "stop";
}

rb_status_t hs_output_write(FILE *f, const hs_step_out_t *s)
{
    if (f == NULL || s == NULL || s->out == NULL || s->wheel == NULL)
        return RB_ERR_NULL;
    int bad = 0;
    bad |= fprintf(f, "<?xml version=\"1.0\"?>\n<output step=\"%u\" t=\"%.6f\">\n", (unsigned)s->step, s->t) < 0;
    for (uint16_t i = 0; i < RB_KB_N_OUTPUTS; i++) {
        /* Q4 / 16 is exact in four decimals */
        bad |= fprintf(f, "  <%s>%.4f</%s>\n", hs_kb_out_names[i], (double)s->out->value[i] / 16.0,
                       hs_kb_out_names[i]) < 0;
    }
    bad |= fprintf(f, "  <status>%s</status>\n", hs_output_status(s->engine)) < 0;
    for (uint16_t i = 0; i < RB_KB_N_OUTPUTS; i++)
        if (s->out->out_status[i] == RB_OUT_DEFAULT)
            bad |= fprintf(f, "  <default output=\"%s\"/>\n", hs_kb_out_names[i]) < 0;
    if (s->reason != NULL)
        bad |= fprintf(f, "  <reason>%s</reason>\n", s->reason) < 0;
    if (s->master != NULL)
        bad |= fprintf(f, "  <master>%s</master>\n", s->master) < 0;
    bad |= fprintf(f, "  <wheels>") < 0;
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        if (s->node_id != NULL)
            bad |= fprintf(f, "<wheel index=\"%u\" node=\"%u\">%d</wheel>", i, (unsigned)s->node_id[i],
                           (int)s->wheel[i]) < 0;
        else
            bad |= fprintf(f, "<wheel index=\"%u\">%d</wheel>", i, (int)s->wheel[i]) < 0;
    }
    bad |= fprintf(f, "</wheels>\n") < 0;
    for (uint16_t b = 0; b < RB_KB_N_BEHAVIOURS; b++)
        bad |= fprintf(f, "  <behaviour name=\"%s\" activation=\"%.6f\" active=\"%s\"/>\n",
                       hs_kb_behaviour_names[b], (double)s->out->activation[b] / 32768.0,
                       s->out->active[b] ? "true" : "false") < 0;
    bad |= fprintf(f, "  <rules_evaluated>%u</rules_evaluated>\n", (unsigned)s->out->rules_evaluated) < 0;
    if (s->limit.object != NULL)
        bad |= fprintf(f, "  <envelope object=\"%s\" cut=\"%.4f\"/>\n", s->limit.object, s->limit.cut) < 0;
#if RB_CFG_TRACE
    /* the explanation: every rule that fired, where it is written, how strongly */
    const rb_kb_image_t *img = hs_kb_image();
    for (uint16_t r = 0; r < RB_KB_N_RULES; r++)
        if (s->out->rule_strength[r] != 0u)
            bad |= fprintf(f, "  <fired rule=\"%u\" at=\"%s:%u\" strength=\"%.6f\"/>\n", (unsigned)r,
                           img->names.rules_file, (unsigned)img->rule_lines[r],
                           (double)s->out->rule_strength[r] / 32768.0) < 0;
#endif
    bad |= fprintf(f, "</output>\n") < 0;
    return bad ? RB_ERR_IO : RB_OK;
}

hs_output_limit_t hs_output_limit(const rb_envelope_t *e, const hs_env_t *env)
{
    hs_output_limit_t l = { NULL, 0.0 };
    if (e != NULL && env != NULL && e->limited && e->worst_obj < env->count) {
        l.object = env->obj[e->worst_obj].name;
        l.cut = (double)e->worst_cut / 16.0;
    }
    return l;
}
