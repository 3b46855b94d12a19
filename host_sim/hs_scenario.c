/*
 * hs_scenario.c - libexpat reader and validator of scenario files. Unlike
 * the per-step environment reader, a scenario is loaded once: every error
 * is reported (like the knowledge compiler), then loading fails.
 */
#include "hs_scenario.h"

#include <errno.h>
#include <expat.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hs_diag.h"
#include "hs_files.h"
#include "hs_xmlraw.h"

#define SC_TEXT_MAX 64
#define SC_COORD_MAX 1.0e6     /* |x|, |y| [mm]: a 2 km square */
#define SC_RADIUS_MAX 1.0e5
#define SC_SPEED_MAX 1.0e4     /* |v| of a moving object [mm/s] */
#define SC_T_MAX 1.0e5         /* waypoint time [s] */
#define SC_FILE_MAX (16u * 1024u * 1024u)
#define SC_SETTLE_MAX 3600.0   /* follow: time to get into the band [s] (a run's longest) */
/* without a <goal>, the goal is the one object of this class (the format
 * before issue 22; docs/scenario-format.md, "Compatibility") */
#define HS_LEGACY_GOAL_CLASS "target"

/* S_LEAF: inside <robot> or <waypoint>, which hold nothing */
typedef enum { S_TOP = 0, S_SCENARIO, S_OBJECT, S_TEXT, S_LEAF, S_DONE } slevel_t;

enum { T_TIME_SLICE = 0, T_TIMEOUT, T_REACH, T_DESCRIPTION, T_COUNT };
static const char *const k_text_el[T_COUNT] = { "time_slice", "timeout_loops", "reach_distance", "description" };

typedef struct {
    const char *file;
    const hs_classes_t *classes;
    hs_scenario_t *sc;
    XML_Parser xp;
    slevel_t level;
    uint32_t skip;
    uint32_t errors;
    uint8_t have_robot, have_text[T_COUNT], have_name;
    uint32_t obstacles;       /* class mask of obstacle classes (robot.xml) */
    uint32_t n_targets;       /* objects of class "target": the goal when there is no <goal> */
    uint32_t second_target_line;
    uint8_t have_goal;
    uint32_t goal_line;
    uint8_t goal_bad;         /* the <goal> had an error: no follow-up errors from it */
    char goal_object[HS_NAME_MAX];
    uint8_t goal_has_object;
    uint32_t reach_line;      /* line of <reach_distance>, 0: none */
    int text_el;
    uint32_t text_line;
    char text[SC_TEXT_MAX + 1];
    size_t text_len;
    int text_overflow;
    int cur_obj;              /* index being filled, -1 if none */
    uint8_t wp_bad;
    uint32_t root_line;
    uint8_t bad_root;
    uint8_t too_many;         /* "too many objects" reported */
    uint8_t text_ref;         /* the text value used a character or entity reference */
    const char *leaf_el;      /* S_LEAF: "robot" or "waypoint" */
    slevel_t leaf_back;       /* level to return to after it */
    uint8_t named[HS_MAX_OBJECTS]; /* the object's name was given (not a default) */
} sreader_t;

static uint32_t line_of(const sreader_t *r)
{
    return (uint32_t)XML_GetCurrentLineNumber(r->xp);
}

#define ERR(r, line, ...)                              \
    do {                                               \
        (r)->errors++;                                 \
        hs_diag_error((r)->file, (line), __VA_ARGS__); \
    } while (0)

static int class_of(const sreader_t *r, const char *el)
{
    for (uint16_t i = 0; i < r->classes->n && i < HS_MAX_CLASSES; i++)
        if (strcmp(r->classes->names[i], el) == 0)
            return (int)i;
    return -1;
}

/* A number attribute: 0 ok, -1 error reported. */
static int num_attr(sreader_t *r, const char *el, const char *attr, const char *text, double lo,
                    double hi, const char *unit, double *out)
{
    const char *why;
    double v;
    if (hs_parse_decimal(text, &v, &why) != 0) {
        if (text[0] == '\0')
            ERR(r, line_of(r), "<%s %s=\"\">: expected a number, found nothing", el, attr);
        else
            ERR(r, line_of(r), "<%s %s=\"%s\">: '%s' %s", el, attr, text, text, why);
        return -1;
    }
    if (!(v >= lo && v <= hi)) {
        ERR(r, line_of(r), "<%s %s=\"%s\">: out of range [%.10g, %.10g] %s", el, attr, text, lo, hi, unit);
        return -1;
    }
    *out = v;
    return 0;
}

typedef struct {
    const char *name;
    double lo, hi;
    const char *unit;
    uint8_t required;
    uint8_t seen;
    double value;
    const char *text;  /* a text attribute's value (unit NULL) */
} attr_spec_t;

/* Check attributes against a spec list; unknown ones are errors. Text
 * attribute "name" is handled by the caller (spec entry with unit NULL). */
static void check_attrs(sreader_t *r, const char *el, const char **attr, attr_spec_t *spec, size_t n,
                        const char **name_out)
{
    for (size_t i = 0; attr[i] != NULL; i += 2) {
        size_t k;
        for (k = 0; k < n; k++)
            if (strcmp(attr[i], spec[k].name) == 0)
                break;
        if (k == n) {
            char known[160] = "";
            size_t used = 0;
            for (size_t j = 0; j < n; j++) {
                int w = snprintf(known + used, sizeof known - used, "%s%s", j ? ", " : "", spec[j].name);
                if (w > 0 && (size_t)w < sizeof known - used)
                    used += (size_t)w;
            }
            ERR(r, line_of(r), "<%s> has no attribute '%s' (allowed: %s)", el, attr[i], known);
            continue;
        }
        spec[k].seen = 1;
        if (spec[k].unit == NULL) {
            spec[k].text = attr[i + 1];
            if (name_out != NULL)
                *name_out = attr[i + 1];
            continue;
        }
        if (num_attr(r, el, attr[i], attr[i + 1], spec[k].lo, spec[k].hi, spec[k].unit, &spec[k].value) != 0)
            spec[k].seen = 2; /* present but bad: no "missing" error too */
    }
    for (size_t k = 0; k < n; k++)
        if (spec[k].required && !spec[k].seen)
            ERR(r, line_of(r), "<%s> needs the attribute '%s'", el, spec[k].name);
}

static int valid_name(const char *s, size_t max)
{
    size_t n = strlen(s);
    if (n == 0u || n >= max)
        return 0;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
              c == '-' || c == '.'))
            return 0;
    }
    return 1;
}

static void start_robot(sreader_t *r, const char **attr)
{
    attr_spec_t spec[] = {
        { "x", -SC_COORD_MAX, SC_COORD_MAX, "mm", 1, 0, 0.0, NULL },
        { "y", -SC_COORD_MAX, SC_COORD_MAX, "mm", 1, 0, 0.0, NULL },
        { "heading", -720.0, 720.0, "deg", 0, 0, 0.0, NULL },
        { "radius", 1.0, 10000.0, "mm", 1, 0, 0.0, NULL },
    };
    if (r->have_robot)
        ERR(r, line_of(r), "duplicate <robot>");
    r->have_robot = 1;
    check_attrs(r, "robot", attr, spec, sizeof spec / sizeof spec[0], NULL);
    r->sc->robot_x = spec[0].value;
    r->sc->robot_y = spec[1].value;
    r->sc->robot_heading = spec[2].value;
    r->sc->robot_radius = spec[3].value;
}

static void start_object(sreader_t *r, const char *el, int cls, const char **attr)
{
    attr_spec_t spec[] = {
        { "name", 0, 0, NULL, 0, 0, 0.0, NULL },
        { "x", -SC_COORD_MAX, SC_COORD_MAX, "mm", 1, 0, 0.0, NULL },
        { "y", -SC_COORD_MAX, SC_COORD_MAX, "mm", 1, 0, 0.0, NULL },
        { "radius", 0.0, SC_RADIUS_MAX, "mm", 1, 0, 0.0, NULL },
        { "vx", -SC_SPEED_MAX, SC_SPEED_MAX, "mm/s", 0, 0, 0.0, NULL },
        { "vy", -SC_SPEED_MAX, SC_SPEED_MAX, "mm/s", 0, 0, 0.0, NULL },
    };
    hs_scenario_t *sc = r->sc;
    r->level = S_OBJECT;
    r->wp_bad = 0;
    /* the class named "target" matters only to a scenario without <goal>
     * (known at the end): count them, judge in final_checks */
    int is_target = strcmp(el, HS_LEGACY_GOAL_CLASS) == 0;
    if (is_target) {
        r->n_targets++;
        if (r->n_targets == 2u)
            r->second_target_line = line_of(r);
        if (r->n_targets == 1u)
            sc->target = sc->n_obj;
    }
    if (sc->n_obj >= r->classes->max_objects || sc->n_obj >= HS_MAX_OBJECTS) {
        if (!r->too_many)
            ERR(r, line_of(r), "too many objects: the knowledge base takes at most %u per snapshot",
                (unsigned)r->classes->max_objects);
        r->too_many = 1;
        r->cur_obj = -1;
        sc->n_obj = (uint16_t)(sc->n_obj + (sc->n_obj < UINT16_MAX ? 1 : 0));
        return;
    }
    hs_sc_obj_t *o = &sc->obj[sc->n_obj];
    memset(o, 0, sizeof *o);
    r->cur_obj = sc->n_obj;
    sc->n_obj++;
    o->cls = (uint8_t)cls;
    o->line = line_of(r);
    const char *name = NULL;
    check_attrs(r, el, attr, spec, sizeof spec / sizeof spec[0], &name);
    r->named[r->cur_obj] = 0;
    if (name != NULL) {
        if (!valid_name(name, HS_NAME_MAX)) {
            ERR(r, line_of(r), "<%s name=\"%s\">: a name is 1 to %d characters of A-Z a-z 0-9 _ - .", el, name,
                HS_NAME_MAX - 1);
        } else {
            (void)snprintf(o->name, sizeof o->name, "%s", name);
            r->named[r->cur_obj] = 1;
            /* only given names can clash; defaults are chosen around them (default_names) */
            for (int j = 0; j < r->cur_obj; j++)
                if (r->named[j] && strcmp(sc->obj[j].name, o->name) == 0) {
                    ERR(r, line_of(r), "duplicate object name '%s' (first on line %u)", o->name,
                        (unsigned)sc->obj[j].line);
                    break;
                }
        }
    }
    o->x = spec[1].value;
    o->y = spec[2].value;
    o->radius = spec[3].value;
    o->vx = spec[4].value;
    o->vy = spec[5].value;
    o->has_velocity = spec[4].seen || spec[5].seen;
}

static const char *const k_task_names[] = { "reach", "follow", "survive" };

const char *hs_task_name(hs_task_t task)
{
    return (unsigned)task < sizeof k_task_names / sizeof k_task_names[0] ? k_task_names[task] : "?";
}

/* <goal object="NAME" task="reach|follow|survive" min= max= distance= settle=/>:
 * which object is the goal and what the run must do with it. The object is
 * looked up by name once the whole file is read (final_checks). */
static void start_goal(sreader_t *r, const char **attr)
{
    enum { G_OBJECT = 0, G_TASK, G_MIN, G_MAX, G_DISTANCE, G_SETTLE, G_COUNT };
    attr_spec_t spec[G_COUNT] = {
        { "object", 0, 0, NULL, 0, 0, 0.0, NULL },
        { "task", 0, 0, NULL, 0, 0, 0.0, NULL },
        { "min", 0.0, SC_RADIUS_MAX, "mm", 0, 0, 0.0, NULL },
        { "max", 0.0, SC_RADIUS_MAX, "mm", 0, 0, 0.0, NULL },
        { "distance", 0.0, SC_RADIUS_MAX, "mm", 0, 0, 0.0, NULL },
        { "settle", 0.0, SC_SETTLE_MAX, "s", 0, 0, 0.0, NULL },
    };
    hs_goal_t *g = &r->sc->goal;
    uint32_t line = line_of(r);
    if (r->have_goal) {
        ERR(r, line, "duplicate <goal>");
        return;
    }
    r->have_goal = 1;
    r->goal_line = line;
    uint32_t before = r->errors;
    check_attrs(r, "goal", attr, spec, G_COUNT, NULL);
    g->given = 1;
    g->task = HS_TASK_REACH;
    if (spec[G_TASK].text != NULL) {
        size_t k;
        for (k = 0; k < sizeof k_task_names / sizeof k_task_names[0]; k++)
            if (strcmp(spec[G_TASK].text, k_task_names[k]) == 0)
                break;
        if (k == sizeof k_task_names / sizeof k_task_names[0]) {
            ERR(r, line, "<goal task=\"%s\">: unknown task (reach, follow or survive)", spec[G_TASK].text);
            r->goal_bad = 1;
            return;
        }
        g->task = (hs_task_t)k;
    }
    const char *task = k_task_names[g->task];
    if (spec[G_OBJECT].text != NULL) {
        if (g->task == HS_TASK_SURVIVE)
            ERR(r, line, "<goal task=\"survive\"> takes no object: the task is to touch no obstacle until the timeout");
        else if (!valid_name(spec[G_OBJECT].text, HS_NAME_MAX))
            ERR(r, line, "<goal object=\"%s\">: a name is 1 to %d characters of A-Z a-z 0-9 _ - .",
                spec[G_OBJECT].text, HS_NAME_MAX - 1);
        else {
            (void)snprintf(r->goal_object, sizeof r->goal_object, "%s", spec[G_OBJECT].text);
            r->goal_has_object = 1;
        }
    } else if (g->task != HS_TASK_SURVIVE) {
        ERR(r, line, "<goal task=\"%s\"> needs the attribute 'object'", task);
    }
    /* the band belongs to follow only */
    for (int k = G_MIN; k < G_COUNT; k++) {
        if (g->task == HS_TASK_FOLLOW && (k == G_MIN || k == G_MAX) && !spec[k].seen)
            ERR(r, line, "<goal task=\"follow\"> needs the attribute '%s'", spec[k].name);
        if (g->task != HS_TASK_FOLLOW && spec[k].seen)
            ERR(r, line, "<goal task=\"%s\"> has no attribute '%s' (the distance band is for task follow)", task,
                spec[k].name);
    }
    if (r->errors != before) {
        r->goal_bad = 1;
        return;
    }
    if (g->task != HS_TASK_FOLLOW)
        return;
    g->band_min = spec[G_MIN].value;
    g->band_max = spec[G_MAX].value;
    g->settle_s = spec[G_SETTLE].value;
    if (!(g->band_min < g->band_max)) {
        ERR(r, line, "<goal min=\"%g\" max=\"%g\">: the band is empty (min must be below max)", g->band_min,
            g->band_max);
        r->goal_bad = 1;
        return;
    }
    g->set_point = spec[G_DISTANCE].seen ? spec[G_DISTANCE].value : 0.5 * (g->band_min + g->band_max);
    if (g->set_point < g->band_min || g->set_point > g->band_max) {
        ERR(r, line, "<goal distance=\"%g\">: outside the band [%g, %g] mm", g->set_point, g->band_min,
            g->band_max);
        r->goal_bad = 1;
    }
}

static void start_waypoint(sreader_t *r, const char **attr)
{
    attr_spec_t spec[] = {
        { "t", 0.0, SC_T_MAX, "s", 1, 0, 0.0, NULL },
        { "x", -SC_COORD_MAX, SC_COORD_MAX, "mm", 1, 0, 0.0, NULL },
        { "y", -SC_COORD_MAX, SC_COORD_MAX, "mm", 1, 0, 0.0, NULL },
    };
    uint32_t before = r->errors;
    check_attrs(r, "waypoint", attr, spec, sizeof spec / sizeof spec[0], NULL);
    if (r->cur_obj < 0)
        return;
    hs_sc_obj_t *o = &r->sc->obj[r->cur_obj];
    if (r->errors != before) {
        r->wp_bad = 1;
        return;
    }
    if (o->has_velocity) {
        ERR(r, line_of(r), "<%s %s> has vx/vy: give either a velocity or waypoints, not both",
            r->classes->names[o->cls], o->name);
        o->has_velocity = 0; /* report once */
        o->vx = o->vy = 0.0;
        r->wp_bad = 1;
        return;
    }
    if (o->n_wp >= HS_MAX_WAYPOINTS) {
        if (o->n_wp == HS_MAX_WAYPOINTS)
            ERR(r, line_of(r), "too many waypoints (at most %d per object)", HS_MAX_WAYPOINTS);
        o->n_wp = HS_MAX_WAYPOINTS + 1; /* report once */
        r->wp_bad = 1;
        return;
    }
    double prev = o->n_wp ? o->wp[o->n_wp - 1].t : 0.0;
    if (!(spec[0].value > prev)) {
        ERR(r, line_of(r), "waypoint t=\"%g\" must be later than %g s", spec[0].value, prev);
        r->wp_bad = 1;
        return;
    }
    o->wp[o->n_wp].t = spec[0].value;
    o->wp[o->n_wp].x = spec[1].value;
    o->wp[o->n_wp].y = spec[2].value;
    o->n_wp++;
}

static void XMLCALL s_start(void *ud, const XML_Char *el, const XML_Char **attr)
{
    sreader_t *r = ud;
    if (r->skip) {
        r->skip++;
        return;
    }
    if (attr[0] != NULL && hs_xml_raw_has_ref(r->xp))
        ERR(r, line_of(r), "<%s>: attribute values are written out, not with character or entity references", el);
    switch (r->level) {
    case S_TOP: {
        r->root_line = line_of(r);
        if (strcmp(el, "scenario") != 0) {
            ERR(r, line_of(r), "unknown root element <%s> (expected <scenario>)", el);
            r->bad_root = 1;
            r->skip = 1;
            r->level = S_DONE;
            return;
        }
        attr_spec_t spec[] = { { "name", 0, 0, NULL, 1, 0, 0.0, NULL } };
        const char *name = NULL;
        check_attrs(r, "scenario", attr, spec, 1, &name);
        if (name != NULL) {
            if (!valid_name(name, HS_SCENARIO_NAME_MAX))
                ERR(r, line_of(r), "<scenario name=\"%s\">: a name is 1 to %d characters of A-Z a-z 0-9 _ - .",
                    name, HS_SCENARIO_NAME_MAX - 1);
            else
                (void)snprintf(r->sc->name, sizeof r->sc->name, "%s", name);
        }
        r->level = S_SCENARIO;
        return;
    }
    case S_SCENARIO: {
        /* <robot> and <goal> hold attributes only */
        int is_robot = strcmp(el, "robot") == 0;
        if (is_robot || strcmp(el, "goal") == 0) {
            if (is_robot)
                start_robot(r, attr);
            else
                start_goal(r, attr);
            r->leaf_el = is_robot ? "robot" : "goal";
            r->leaf_back = S_SCENARIO;
            r->level = S_LEAF;
            return;
        }
        for (int k = 0; k < T_COUNT; k++) {
            if (strcmp(el, k_text_el[k]) == 0) {
                if (r->have_text[k])
                    ERR(r, line_of(r), "duplicate <%s>", el);
                r->have_text[k] = 1;
                if (k == T_REACH)
                    r->reach_line = line_of(r);
                if (attr[0] != NULL)
                    ERR(r, line_of(r), "<%s> takes no attribute '%s'", el, attr[0]);
                r->text_el = k;
                r->text_line = line_of(r);
                r->text_len = 0;
                r->text_overflow = 0;
                r->text_ref = 0;
                r->level = S_TEXT;
                return;
            }
        }
        int cls = class_of(r, el);
        if (cls >= 0) {
            start_object(r, el, cls, attr);
            return;
        }
        char known[256] = "";
        size_t used = 0;
        for (uint16_t i = 0; i < r->classes->n && i < HS_MAX_CLASSES; i++) {
            int w = snprintf(known + used, sizeof known - used, "<%s>, ", r->classes->names[i]);
            if (w > 0 && (size_t)w < sizeof known - used)
                used += (size_t)w;
        }
        ERR(r, line_of(r),
            "unknown element <%s> in <scenario> (expected <robot>, <goal>, %s<time_slice>, <timeout_loops>, "
            "<reach_distance>, <description>)",
            el, known);
        r->skip = 1;
        return;
    }
    case S_OBJECT:
        if (strcmp(el, "waypoint") == 0) {
            start_waypoint(r, attr);
            r->leaf_el = "waypoint";
            r->leaf_back = S_OBJECT;
            r->level = S_LEAF;
            return;
        }
        ERR(r, line_of(r), "unknown element <%s> in an object (expected <waypoint>)", el);
        r->skip = 1;
        return;
    case S_LEAF:
        ERR(r, line_of(r), "unknown element <%s> in <%s> (it holds nothing)", el, r->leaf_el);
        r->skip = 1;
        return;
    case S_TEXT:
        ERR(r, line_of(r), "<%s> holds a value, not an element <%s>", k_text_el[r->text_el], el);
        r->skip = 1;
        return;
    default:
        r->skip = 1;
        return;
    }
}

static void end_text(sreader_t *r)
{
    const char *el = k_text_el[r->text_el];
    r->text[r->text_len] = '\0';
    r->level = S_SCENARIO;
    if (r->text_el == T_DESCRIPTION)
        return; /* free text, only for people */
    if (r->text_overflow) {
        ERR(r, r->text_line, "<%s> value is longer than %d characters", el, SC_TEXT_MAX);
        return;
    }
    if (r->text_ref) {
        ERR(r, r->text_line, "<%s>: a number is written in digits, not with character or entity references", el);
        return;
    }
    double v;
    const char *why;
    const char *s = r->text;
    while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r')
        s++;
    size_t n = strcspn(s, " \t\r\n");
    if (hs_parse_decimal(r->text, &v, &why) != 0) {
        if (*s == '\0')
            ERR(r, r->text_line, "<%s>: expected a number, found nothing", el);
        else
            ERR(r, r->text_line, "<%s>: '%.*s' %s", el, (int)n, s, why);
        return;
    }
    switch (r->text_el) {
    case T_TIME_SLICE:
        if (!(v >= 0.001 && v <= 1.0))
            ERR(r, r->text_line, "<%s>: %.*s is out of range [0.001, 1] s", el, (int)n, s);
        else if (fabs(v * 1000.0 - round(v * 1000.0)) > 1e-9)
            ERR(r, r->text_line, "<%s>: %.*s is not a whole number of milliseconds", el, (int)n, s);
        else
            r->sc->time_slice = v;
        return;
    case T_TIMEOUT:
        if (!(v >= 1.0 && v <= 1.0e6) || v != floor(v))
            ERR(r, r->text_line, "<%s>: %.*s is not a whole number in [1, 1000000]", el, (int)n, s);
        else
            r->sc->timeout_loops = (uint32_t)v;
        return;
    case T_REACH:
        if (!(v >= 0.0 && v <= 1.0e5))
            ERR(r, r->text_line, "<%s>: %.*s is out of range [0, 100000] mm", el, (int)n, s);
        else
            r->sc->reach_distance = v;
        return;
    default:
        return;
    }
}

static void XMLCALL s_end(void *ud, const XML_Char *el)
{
    sreader_t *r = ud;
    (void)el;
    if (r->skip) {
        r->skip--;
        return;
    }
    switch (r->level) {
    case S_TEXT:
        end_text(r);
        return;
    case S_LEAF:
        r->level = r->leaf_back;
        return;
    case S_OBJECT:
        if (r->cur_obj >= 0) {
            hs_sc_obj_t *o = &r->sc->obj[r->cur_obj];
            if (o->n_wp > HS_MAX_WAYPOINTS)
                o->n_wp = HS_MAX_WAYPOINTS;
        }
        r->level = S_SCENARIO;
        return;
    case S_SCENARIO:
        r->level = S_DONE;
        return;
    default:
        return;
    }
}

static void XMLCALL s_text(void *ud, const XML_Char *s, int len)
{
    sreader_t *r = ud;
    if (r->skip || len <= 0)
        return;
    if (r->level == S_TEXT) {
        size_t n = (size_t)len;
        if (hs_xml_raw_has_ref(r->xp))
            r->text_ref = 1;
        if (r->text_len + n > SC_TEXT_MAX) {
            r->text_overflow = 1;
            n = SC_TEXT_MAX - r->text_len;
        }
        memcpy(r->text + r->text_len, s, n);
        r->text_len += n;
        return;
    }
    for (int i = 0; i < len; i++) {
        if (s[i] != ' ' && s[i] != '\t' && s[i] != '\n' && s[i] != '\r') {
            ERR(r, line_of(r), "unexpected text in <%s>",
                r->level == S_LEAF ? r->leaf_el : r->level == S_OBJECT ? "object" : "scenario");
            return;
        }
    }
}

static void XMLCALL s_doctype(void *ud, const XML_Char *name, const XML_Char *sysid,
                              const XML_Char *pubid, int has_internal)
{
    sreader_t *r = ud;
    (void)name;
    (void)sysid;
    (void)pubid;
    (void)has_internal;
    ERR(r, line_of(r), "DOCTYPE is not allowed: scenario files never use DTDs or entities");
    XML_StopParser(r->xp, XML_FALSE);
}

/* Objects without a name get T<i> / O<i> (i = their index), or, when a given
 * name already holds that, the first free O<i>.<k>: a default never clashes. */
static void default_names(sreader_t *r, uint16_t n)
{
    hs_scenario_t *sc = r->sc;
    for (uint16_t i = 0; i < n; i++) {
        hs_sc_obj_t *o = &sc->obj[i];
        if (r->named[i])
            continue;
        for (unsigned k = 0; k <= HS_MAX_OBJECTS; k++) { /* at most n names can be in the way */
            if (k == 0u)
                (void)snprintf(o->name, sizeof o->name, "%c%u", o->is_goal ? 'T' : 'O', (unsigned)i);
            else
                (void)snprintf(o->name, sizeof o->name, "%c%u.%u", o->is_goal ? 'T' : 'O', (unsigned)i, k);
            uint16_t j = 0;
            while (j < n && (j == i || (!r->named[j] && j > i) || strcmp(sc->obj[j].name, o->name) != 0))
                j++;
            if (j == n)
                break;
        }
    }
}

/* The goal object and the task. With a <goal>: the object it names (by a
 * given name: defaults are chosen after this, around the goal). Without
 * one: the one object of class "target", task reach. */
static void resolve_goal(sreader_t *r, uint16_t n)
{
    hs_scenario_t *sc = r->sc;
    uint32_t line = r->root_line ? r->root_line : 1u;
    if (!r->have_goal) {
        if (r->n_targets == 0u)
            ERR(r, line, "<scenario> has no <target>");
        if (r->n_targets >= 2u)
            ERR(r, r->second_target_line, "a scenario has exactly one <target>; this is the second");
        if (class_of(r, HS_LEGACY_GOAL_CLASS) < 0)
            ERR(r, line, "the knowledge base has no object class 'target' for the goal: name the goal with "
                         "<goal object=\"...\" task=\"...\"/>");
        if (r->n_targets == 0u || sc->target >= n)
            sc->target = HS_NO_GOAL;
    } else {
        sc->target = HS_NO_GOAL;
        if (r->goal_has_object) {
            for (uint16_t i = 0; i < n; i++)
                if (r->named[i] && strcmp(sc->obj[i].name, r->goal_object) == 0)
                    sc->target = i;
            if (sc->target == HS_NO_GOAL && !r->too_many)
                ERR(r, r->goal_line, "<goal object=\"%s\">: no object of this scenario is named '%s'",
                    r->goal_object, r->goal_object);
        }
        if (sc->goal.task != HS_TASK_REACH && r->reach_line != 0u)
            ERR(r, r->reach_line, "<reach_distance> is for task reach; this scenario's task is %s",
                hs_task_name(sc->goal.task));
    }
    if (sc->target != HS_NO_GOAL)
        sc->obj[sc->target].is_goal = 1;
    /* obstacles: the robot description's classes; the goal of a reach is
     * where the robot is meant to get to, never something it hits */
    for (uint16_t i = 0; i < n; i++) {
        hs_sc_obj_t *o = &sc->obj[i];
        o->is_obstacle = (uint8_t)(o->cls < 32u && (r->obstacles >> o->cls) & 1u);
        if (o->is_goal && sc->goal.task == HS_TASK_REACH)
            o->is_obstacle = 0;
    }
}

/* Checks that need the whole file. */
static void final_checks(sreader_t *r)
{
    hs_scenario_t *sc = r->sc;
    uint32_t line = r->root_line ? r->root_line : 1u;
    if (!r->have_robot)
        ERR(r, line, "<scenario> has no <robot>");
    /* objects past the KB's limit were counted but never stored */
    uint16_t cap = r->classes->max_objects < HS_MAX_OBJECTS ? r->classes->max_objects : HS_MAX_OBJECTS;
    uint16_t n = sc->n_obj < cap ? sc->n_obj : cap;
    resolve_goal(r, n);
    if (!r->have_robot)
        return;
    default_names(r, n);
    for (uint16_t i = 0; i < n; i++) {
        const hs_sc_obj_t *o = &sc->obj[i];
        double d = hypot(o->x - sc->robot_x, o->y - sc->robot_y);
        if (o->is_obstacle && d < sc->robot_radius + o->radius)
            ERR(r, o->line, "%s '%s' overlaps the robot at the start (centres %.1f mm apart, radii %.1f + %.1f)",
                r->classes->names[o->cls], o->name, d, sc->robot_radius, o->radius);
    }
}

static sreader_t g_sr;

rb_status_t hs_scenario_load(const char *path, const hs_classes_t *classes, uint32_t obstacle_classes,
                             hs_scenario_t *sc)
{
    if (path == NULL || classes == NULL || sc == NULL)
        return RB_ERR_NULL;
    sreader_t *r = &g_sr;
    memset(r, 0, sizeof *r);
    memset(sc, 0, sizeof *sc);
    sc->time_slice = HS_SC_DEFAULT_TIME_SLICE;
    sc->timeout_loops = HS_SC_DEFAULT_TIMEOUT;
    sc->reach_distance = HS_SC_DEFAULT_REACH;
    r->file = path;
    r->classes = classes;
    r->obstacles = obstacle_classes;
    r->sc = sc;
    r->cur_obj = -1;
    FILE *f = hs_open_input(path); /* a device or FIFO (/dev/zero) would never end */
    if (f == NULL)
        return RB_ERR_IO;
    r->xp = XML_ParserCreate(NULL);
    if (r->xp == NULL) {
        fclose(f);
        return RB_ERR_IO;
    }
    XML_SetUserData(r->xp, r);
    XML_SetElementHandler(r->xp, s_start, s_end);
    XML_SetCharacterDataHandler(r->xp, s_text);
    XML_SetStartDoctypeDeclHandler(r->xp, s_doctype);
    char chunk[8192];
    int done = 0, broken = 0;
    size_t total = 0;
    while (!done) {
        size_t n = fread(chunk, 1, sizeof chunk, f);
        total += n;
        if (total > SC_FILE_MAX) {
            ERR(r, 0, "file is larger than %u bytes", SC_FILE_MAX);
            broken = 1;
            break;
        }
        done = feof(f) || ferror(f);
        if (XML_Parse(r->xp, chunk, (int)n, done ? XML_TRUE : XML_FALSE) == XML_STATUS_ERROR) {
            if (XML_GetErrorCode(r->xp) != XML_ERROR_ABORTED)
                ERR(r, line_of(r), "malformed XML: %s", XML_ErrorString(XML_GetErrorCode(r->xp)));
            broken = 1;
            break;
        }
    }
    XML_ParserFree(r->xp);
    fclose(f);
    if (!broken && !r->bad_root)
        final_checks(r);
    if (sc->n_obj > HS_MAX_OBJECTS)
        sc->n_obj = HS_MAX_OBJECTS;
    return r->errors ? RB_ERR_ARG : RB_OK;
}

void hs_scenario_position(const hs_sc_obj_t *o, double t, double *x, double *y)
{
    if (o->n_wp == 0u) {
        *x = o->x + o->vx * t;
        *y = o->y + o->vy * t;
        return;
    }
    double t0 = 0.0, x0 = o->x, y0 = o->y;
    for (uint16_t i = 0; i < o->n_wp && i < HS_MAX_WAYPOINTS; i++) {
        const hs_waypoint_t *w = &o->wp[i];
        if (t <= w->t) {
            double a = (t - t0) / (w->t - t0);
            if (a < 0.0)
                a = 0.0;
            *x = x0 + a * (w->x - x0);
            *y = y0 + a * (w->y - y0);
            return;
        }
        t0 = w->t;
        x0 = w->x;
        y0 = w->y;
    }
    *x = x0;
    *y = y0;
}
