/* hs_output.c - see hs_output.h. */
#include "hs_output.h"

#include "hs_kb.h"
#include "hs_wb_json.h"

#if !RB_CFG_TRACE
#error "the output shows the fired rules: build robutt-sim with RB_CFG_TRACE=1"
#endif


const char *hs_output_status(rb_status_t engine)
{
    if (engine == RB_OK)
        return "ok";
    if (engine == RB_DEFAULTED)
        return "defaulted";
    return "stop";
}

void hs_output_xml_text(FILE *f, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        default:
            if ((unsigned char)*s >= 0x20u) /* no control characters in XML 1.0 */
                fputc(*s, f);
        }
    }
}

/* The cell's input sets, in its terms' (variable) order, space-separated. */
static void cell_sets(FILE *f, const rb_cell_t *c, int json)
{
    for (uint8_t t = 0; t < c->n_terms; t++) {
        if (json)
            fprintf(f, "%s\"%s\"", t ? "," : "", hs_kb_set_names[c->mf[t]]);
        else
            fprintf(f, "%s%s", t ? " " : "", hs_kb_set_names[c->mf[t]]);
    }
}

static int write_cells_xml(FILE *f, const hs_explain_t *x)
{
    if (x->n == 0u)
        return fputs("  <cells/>\n", f) < 0;
    int bad = fputs("  <cells>\n", f) < 0;
    for (uint16_t i = 0; i < x->n; i++) {
        const hs_explain_cell_t *e = &x->cell[i];
        const rb_cell_t *c = &hs_kb_tables()->cells[e->cell];
        bad |= fprintf(f, "    <cell class=\"%s\" sets=\"", hs_kb_class_names[c->cls]) < 0;
        cell_sets(f, c, 0);
        bad |= fprintf(f, "\" degree=\"%.6f\" object=\"%u\"", (double)e->degree / 32768.0, (unsigned)e->object + 1u) < 0;
        if (e->name[0] != '\0') {
            fputs(" name=\"", f);
            hs_output_xml_text(f, e->name);
            fputc('"', f);
        }
        bad |= fputs("/>\n", f) < 0;
    }
    return bad | (fputs("  </cells>\n", f) < 0);
}

rb_status_t hs_output_write(FILE *f, const hs_step_out_t *s)
{
    if (f == NULL || s == NULL || s->out == NULL || s->wheel == NULL)
        return RB_ERR_NULL;
    int bad = 0;
    bad |= fprintf(f, "<output step=\"%u\" t=\"%.6f\">\n", (unsigned)s->step, s->t) < 0;
    for (uint16_t i = 0; i < hs_kb_tables()->n_outvars; i++) {
        /* Q4 / 16 is exact in four decimals */
        bad |= fprintf(f, "  <%s>%.4f</%s>\n", hs_kb_out_names[i], (double)s->out->value[i] / 16.0,
                       hs_kb_out_names[i]) < 0;
    }
    bad |= fprintf(f, "  <status>%s</status>\n", hs_output_status(s->engine)) < 0;
    for (uint16_t i = 0; i < hs_kb_tables()->n_outvars; i++)
        if (s->out->out_status[i] == RB_OUT_DEFAULT)
            bad |= fprintf(f, "  <default output=\"%s\"/>\n", hs_kb_out_names[i]) < 0;
    if (s->reason != NULL) {
        fputs("  <reason>", f);
        hs_output_xml_text(f, s->reason);
        bad |= fputs("</reason>\n", f) < 0;
    }
    if (s->master != NULL) {
        fputs("  <master>", f);
        hs_output_xml_text(f, s->master);
        bad |= fputs("</master>\n", f) < 0;
    }
    bad |= fprintf(f, "  <wheels>") < 0;
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        if (s->node_id != NULL)
            bad |= fprintf(f, "<wheel index=\"%u\" node=\"%u\">%d</wheel>", i, (unsigned)s->node_id[i],
                           (int)s->wheel[i]) < 0;
        else
            bad |= fprintf(f, "<wheel index=\"%u\">%d</wheel>", i, (int)s->wheel[i]) < 0;
    }
    bad |= fprintf(f, "</wheels>\n") < 0;
    for (uint16_t b = 0; b < hs_kb_tables()->n_behaviours; b++)
        bad |= fprintf(f, "  <behaviour name=\"%s\" activation=\"%.6f\" active=\"%s\"/>\n",
                       hs_kb_behaviour_names[b], (double)s->out->activation[b] / 32768.0,
                       s->out->active[b] ? "true" : "false") < 0;
    bad |= fprintf(f, "  <rules_evaluated>%u</rules_evaluated>\n", (unsigned)s->out->rules_evaluated) < 0;
    if (s->limit.object != NULL) {
        fputs("  <envelope object=\"", f);
        hs_output_xml_text(f, s->limit.object);
        bad |= fprintf(f, "\" cut=\"%.4f\"/>\n", s->limit.cut) < 0;
    }
    if (s->explain != NULL)
        bad |= write_cells_xml(f, s->explain);
    /* the explanation: every rule that fired, where it is written, how
     * strongly; rule N is the N-th <rule> of the rules file, from 1 */
    const rb_kb_image_t *img = hs_kb_image();
    for (uint16_t r = 0; r < hs_kb_tables()->n_rules; r++) {
        if (s->out->rule_strength[r] == 0u)
            continue;
        bad |= fprintf(f, "  <fired rule=\"%u\" at=\"%s:%u\" strength=\"%.6f\"", (unsigned)r + 1u,
                       hs_kb_names()->rules_file, (unsigned)img->rule_lines[r], (double)s->out->rule_strength[r] / 32768.0) < 0;
        if (s->explain != NULL)
            bad |= fprintf(f, " alpha=\"%.6f\"", (double)s->out->rule_alpha[r] / 32768.0) < 0;
        bad |= fputs("/>\n", f) < 0;
    }
    bad |= fprintf(f, "</output>\n") < 0;
    return bad || ferror(f) ? RB_ERR_IO : RB_OK;
}

/* A number with the XML's decimals: JSON readers then see floats where the
 * XML has them (0.000000, not 0), and both forms carry the same digits. */
static void json_num(FILE *f, double v, int decimals)
{
    fprintf(f, "%.*f", decimals, v);
}

static void json_key(FILE *f, const char *key)
{
    fprintf(f, ",\"%s\":", key);
}

rb_status_t hs_output_write_json(FILE *f, const hs_step_out_t *s)
{
    if (f == NULL || s == NULL || s->out == NULL || s->wheel == NULL)
        return RB_ERR_NULL;
    const rb_output_t *out = s->out;
    fprintf(f, "{\"step\":%u,\"t\":", (unsigned)s->step);
    json_num(f, s->t, 6);
    fputs(",\"outputs\":{", f);
    for (uint16_t i = 0; i < hs_kb_tables()->n_outvars; i++) {
        fprintf(f, "%s\"%s\":", i ? "," : "", hs_kb_out_names[i]);
        json_num(f, (double)out->value[i] / 16.0, 4);
    }
    fprintf(f, "},\"status\":\"%s\",\"defaults\":[", hs_output_status(s->engine));
    int first = 1;
    for (uint16_t i = 0; i < hs_kb_tables()->n_outvars; i++)
        if (out->out_status[i] == RB_OUT_DEFAULT) {
            fprintf(f, "%s\"%s\"", first ? "" : ",", hs_kb_out_names[i]);
            first = 0;
        }
    fputc(']', f);
    json_key(f, "reason");
    hs_wb_json_str(f, s->reason);
    json_key(f, "master");
    hs_wb_json_str(f, s->master);
    fputs(",\"wheels\":[", f);
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        fprintf(f, "%s{\"index\":%u,\"node\":", i ? "," : "", i);
        if (s->node_id != NULL)
            fprintf(f, "%u", (unsigned)s->node_id[i]);
        else
            fputs("null", f);
        fprintf(f, ",\"value\":%d}", (int)s->wheel[i]);
    }
    fputs("],\"behaviours\":[", f);
    for (uint16_t b = 0; b < hs_kb_tables()->n_behaviours; b++) {
        fprintf(f, "%s{\"name\":\"%s\",\"activation\":", b ? "," : "", hs_kb_behaviour_names[b]);
        json_num(f, (double)out->activation[b] / 32768.0, 6);
        fprintf(f, ",\"active\":%s}", out->active[b] ? "true" : "false");
    }
    fprintf(f, "],\"rules_evaluated\":%u,\"envelope\":", (unsigned)out->rules_evaluated);
    if (s->limit.object != NULL) {
        fputs("{\"object\":", f);
        hs_wb_json_str(f, s->limit.object);
        fputs(",\"cut\":", f);
        json_num(f, s->limit.cut, 4);
        fputc('}', f);
    } else {
        fputs("null", f);
    }
    if (s->explain != NULL) {
        fputs(",\"cells\":[", f);
        for (uint16_t i = 0; i < s->explain->n; i++) {
            const hs_explain_cell_t *e = &s->explain->cell[i];
            const rb_cell_t *c = &hs_kb_tables()->cells[e->cell];
            fprintf(f, "%s{\"class\":\"%s\",\"sets\":[", i ? "," : "", hs_kb_class_names[c->cls]);
            cell_sets(f, c, 1);
            fputs("],\"degree\":", f);
            json_num(f, (double)e->degree / 32768.0, 6);
            fprintf(f, ",\"object\":%u,\"name\":", (unsigned)e->object + 1u);
            hs_wb_json_str(f, e->name[0] != '\0' ? e->name : NULL);
            fputc('}', f);
        }
        fputc(']', f);
    }
    fputs(",\"fired\":[", f);
    first = 1;
    for (uint16_t r = 0; r < hs_kb_tables()->n_rules; r++) {
        if (out->rule_strength[r] == 0u)
            continue;
        fprintf(f, "%s{\"rule\":%u,\"at\":\"%s:%u\",\"strength\":", first ? "" : ",", (unsigned)r + 1u,
                hs_kb_names()->rules_file, (unsigned)hs_kb_image()->rule_lines[r]);
        json_num(f, (double)out->rule_strength[r] / 32768.0, 6);
        if (s->explain != NULL) {
            fputs(",\"alpha\":", f);
            json_num(f, (double)out->rule_alpha[r] / 32768.0, 6);
        }
        fputc('}', f);
        first = 0;
    }
    fputs("]}\n", f);
    return ferror(f) ? RB_ERR_IO : RB_OK;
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
