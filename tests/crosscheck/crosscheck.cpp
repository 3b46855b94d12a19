/*
 * crosscheck.cpp - Robutt's fixed-point host build against fuzzylite 6
 * (Debian's libfuzzylite-dev) on random environments.
 *
 *   crosscheck ENGINE.fll BOUNDS N SEED RESOLUTION LABEL [ENGINE2.fll]
 *
 * ENGINE.fll comes from `robutt-gen export-fll` on a one-behaviour KB
 * variant (trigger forced to 1), and the Robutt side (rbx.c) is linked
 * against the tables of that same variant. BOUNDS holds "output bound"
 * lines: the generator's reported fixed-point bound (bounds.output_bounds).
 * Every fired output must agree within that bound plus fuzzylite's own
 * centroid sampling error at RESOLUTION (fl_side.hpp). Outputs whose
 * fired / defaulted decision is within 1/4096 of min_activation, and
 * circular outputs whose active sets span half a turn or more on
 * fuzzylite's linear axis (fuzzylite cannot wrap, docs/fll-export.md) are
 * counted and not compared; ENGINE2.fll, the same export with the circular
 * outputs' window moved by half a turn, is consulted for those first.
 * Prints the worst case per output; exits 1 on any disagreement.
 */
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "fl_side.hpp"
#include "rbx.h"

namespace {

struct Rng {
    uint64_t s;
    uint64_t next()
    {
        uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform(double lo, double hi) { return lo + (hi - lo) * (double)(next() >> 11) / 9007199254740992.0; }
};

int32_t q4(double v) { return (int32_t)(v >= 0 ? std::floor(v * 16 + 0.5) : -std::floor(-v * 16 + 0.5)); }

/* Class 0 is the target (anywhere within 4.5 m), the others obstacles
 * spread around the robot, headings beyond one turn included. */
std::vector<rbx_obj_t> random_env(Rng &rng, const std::vector<int> &counts)
{
    std::vector<rbx_obj_t> objs;
    for (size_t c = 0; c < counts.size(); c++) {
        for (int k = 0; k < counts[c]; k++) {
            rbx_obj_t o;
            o.cls = (uint8_t)c;
            if (c == 0) {
                o.distance = q4(rng.uniform(0, 4500));
                o.heading = q4(rng.uniform(0, 360));
                o.radius = q4(5);
            } else {
                o.distance = q4(rng.uniform(0, 3000));
                o.heading = q4(rng.uniform(-180, 540));
                o.radius = q4(rng.uniform(0, 300));
            }
            objs.push_back(o);
        }
    }
    return objs;
}

std::string describe(const std::vector<rbx_obj_t> &objs)
{
    std::string s;
    char buf[96];
    for (const auto &o : objs) {
        std::snprintf(buf, sizeof buf, "%s[cls %u d %.4f h %.4f r %.4f]", s.empty() ? "" : " ", (unsigned)o.cls,
                      o.distance / 16.0, o.heading / 16.0, o.radius / 16.0);
        s += buf;
    }
    return s;
}

double circ_diff(double a, double b, double turn)
{
    double d = std::fmod(a - b, turn);
    if (d < 0) {
        d += turn;
    }
    return d < turn - d ? d : turn - d;
}

struct Verdict {
    enum Kind { NEAR, WRAP, DEFAULT, FIRED_MISMATCH, COMPARED } kind;
    double top = 0, rb = 0, fl = 0, err = 0, samp = 0;
};

/* Compare output j of a processed fuzzylite engine with Robutt's step. */
/* The strongest activation of output j in fuzzylite's engine. */
double top_degree(flside::Engine &fe, size_t j)
{
    double top = 0;
    for (const auto &a : flside::Engine::actives(fe.outputs[j])) {
        top = a.degree > top ? a.degree : top;
    }
    return top;
}

/* Would fuzzylite's answer leave the direction without a rule? Then
 * Robutt's safety rule makes the speed default too (FLL cannot say so, so
 * it is applied here). Returns -1 for "too close to tell". */
int direction_defaulted(flside::Engine &fe)
{
    for (size_t j = 0; j < fe.outputs.size(); j++) {
        if (fe.outputs[j].index == rbx_role_direction()) {
            double top = top_degree(fe, j);
            if (std::fabs(top - fe.min_activation) < 1.0 / 4096) {
                return -1;
            }
            return top < fe.min_activation ? 1 : 0;
        }
    }
    return 0;
}

Verdict judge(flside::Engine &fe, size_t j, const std::vector<int32_t> &val, const std::vector<uint8_t> &fired,
              int res)
{
    const flside::Output &o = fe.outputs[j];
    Verdict v{Verdict::COMPARED};
    std::vector<flside::Active> act = flside::Engine::actives(o);
    v.top = top_degree(fe, j);
    if (std::fabs(v.top - fe.min_activation) < 1.0 / 4096) {
        v.kind = Verdict::NEAR;
        return v;
    }
    bool fl_fired = v.top >= fe.min_activation;
    if (o.index == rbx_role_speed()) {
        int dd = direction_defaulted(fe);
        if (dd < 0) {
            v.kind = Verdict::NEAR;
            return v;
        }
        fl_fired = fl_fired && dd == 0;
    }
    if (fl_fired != (fired[(size_t)o.index] != 0)) {
        v.kind = Verdict::FIRED_MISMATCH;
        return v;
    }
    if (!fl_fired) {
        v.kind = Verdict::DEFAULT;
        return v;
    }
    v.rb = val[(size_t)o.index] / 16.0;
    v.fl = o.var->getValue();
    const double turn = o.max - o.min;
    if (o.circular) {
        /* fuzzylite's axis is linear: it agrees with Robutt's unwrapped
         * mean only when the active centres lie within half a turn */
        double lo = INFINITY, hi = -INFINITY;
        for (const auto &a : act) {
            double c = flside::set_centre(a.a, a.b, a.c, a.d);
            lo = c < lo ? c : lo;
            hi = c > hi ? c : hi;
        }
        if (hi - lo >= turn / 2 - 1e-9) {
            v.kind = Verdict::WRAP;
            return v;
        }
        v.err = circ_diff(v.rb, v.fl, turn);
    } else {
        v.err = std::fabs(v.rb - v.fl);
    }
    v.samp = o.height ? 0.0 : flside::centroid_sampling_bound(act, o.var->getMinimum(), o.var->getMaximum(), res);
    return v;
}

struct Worst {
    double err = -1, tol = 0, rb = 0, fl = 0;
    long env = -1;
    std::string where;
};

} /* namespace */

int main(int argc, char **argv)
{
    if (argc != 7 && argc != 8) {
        std::fprintf(stderr, "usage: crosscheck ENGINE.fll BOUNDS N SEED RESOLUTION LABEL [ENGINE2.fll]\n");
        return 2;
    }
    const std::string fll = argv[1];
    const long n_env = std::atol(argv[3]);
    Rng rng{std::strtoull(argv[4], nullptr, 10)};
    const int res = std::atoi(argv[5]);
    const std::string label = argv[6];
    std::map<std::string, double> bound;
    {
        std::ifstream bf(argv[2]);
        std::string name;
        double v;
        while (bf >> name >> v) {
            bound[name] = v;
        }
    }
    if (rbx_init() != 0) {
        std::fprintf(stderr, "%s:0: error: rb_engine_init failed\n", fll.c_str());
        return 1;
    }
    try {
        flside::Engine fe(fll);
        fe.set_resolution(res);
        /* the same engine with circular outputs placed around another
         * window: compared where the first placement cuts the active sets */
        std::unique_ptr<flside::Engine> fe2;
        if (argc == 8) {
            fe2.reset(new flside::Engine(argv[7]));
            fe2->set_resolution(res);
        }
        const int n_out = rbx_n_outputs();
        if ((int)fe.outputs.size() != n_out) {
            std::fprintf(stderr, "%s:0: error: %zu outputs in the FLL, %d in the tables\n", fll.c_str(),
                         fe.outputs.size(), n_out);
            return 1;
        }
        for (const auto &o : fe.outputs) {
            if (bound.count(o.name) == 0) {
                std::fprintf(stderr, "%s:0: error: no bound for output '%s'\n", argv[2], o.name.c_str());
                return 1;
            }
        }
        std::vector<Worst> worst(fe.outputs.size());
        std::vector<long> compared(fe.outputs.size(), 0), both_default(fe.outputs.size(), 0),
            near(fe.outputs.size(), 0), wrap(fe.outputs.size(), 0);
        long failures = 0;
        std::vector<int32_t> val((size_t)n_out);
        std::vector<uint8_t> fired((size_t)n_out);
        for (long e = 0; e < n_env; e++) {
            std::vector<rbx_obj_t> objs = random_env(rng, fe.counts);
            uint16_t nrules = 0;
            int st = rbx_step(objs.data(), (int)objs.size(), val.data(), fired.data(), &nrules);
            if (st != 0 && st != 1) {
                std::fprintf(stderr, "%s:0: error: env %ld: rb_engine_step returned %d\n", fll.c_str(), e, st);
                return 1;
            }
            fe.process(objs);
            bool fe2_done = false;
            for (size_t j = 0; j < fe.outputs.size(); j++) {
                flside::Engine *eng = &fe;
                Verdict v = judge(fe, j, val, fired, res);
                if (v.kind == Verdict::WRAP && fe2) {
                    if (!fe2_done) {
                        fe2->process(objs);
                        fe2_done = true;
                    }
                    eng = fe2.get();
                    v = judge(*fe2, j, val, fired, res);
                }
                const flside::Output &o = eng->outputs[j];
                switch (v.kind) {
                case Verdict::NEAR:
                    near[j]++;
                    continue;
                case Verdict::WRAP:
                    wrap[j]++;
                    continue;
                case Verdict::DEFAULT:
                    both_default[j]++;
                    continue;
                case Verdict::FIRED_MISMATCH:
                    std::printf("[%s] FAIL env %ld: %s fired: robutt %d, fuzzylite %d (top degree %.6f): %s\n",
                                label.c_str(), e, o.name.c_str(), fired[(size_t)o.index], (int)!fired[(size_t)o.index],
                                v.top, describe(objs).c_str());
                    failures++;
                    continue;
                case Verdict::COMPARED:
                    break;
                }
                double tol = bound[o.name] + v.samp + 1e-9;
                compared[j]++;
                if (v.err > tol || std::isnan(v.fl)) {
                    std::printf("[%s] FAIL env %ld: %s robutt %.5f fuzzylite %.5f |diff| %.5f > %.5f "
                                "(bound %.5f + sampling %.5f): %s\n",
                                label.c_str(), e, o.name.c_str(), v.rb, v.fl, v.err, tol, bound[o.name], v.samp,
                                describe(objs).c_str());
                    failures++;
                }
                if (v.err > worst[j].err) {
                    worst[j] = Worst{v.err, tol, v.rb, v.fl, e, describe(objs)};
                }
            }
            if (failures > 20) {
                break;
            }
        }
        std::printf("[%s] %ld environments, objects per class:", label.c_str(), n_env);
        for (int c : fe.counts) {
            std::printf(" %d", c);
        }
        std::printf(", centroid resolution %d\n", res);
        for (size_t j = 0; j < fe.outputs.size(); j++) {
            const flside::Output &o = fe.outputs[j];
            const Worst &w = worst[j];
            std::printf("[%s]   %-6s compared %6ld, both default %6ld, near min_activation %4ld, wrap %5ld; ",
                        label.c_str(), o.name.c_str(), compared[j], both_default[j], near[j], wrap[j]);
            if (w.env < 0) {
                std::printf("nothing to compare\n");
            } else {
                std::printf("worst |diff| %.5f (%.4f %% of range, tolerance %.5f) at env %ld: robutt %.4f fuzzylite "
                            "%.4f; %s\n",
                            w.err, 100 * w.err / (o.max - o.min), w.tol, w.env, w.rb, w.fl, w.where.c_str());
            }
        }
        if (failures != 0) {
            std::printf("[%s] %ld disagreement(s)\n", label.c_str(), failures);
            return 1;
        }
    } catch (const fl::Exception &ex) {
        std::fprintf(stderr, "%s:0: error: fuzzylite: %s\n", fll.c_str(), ex.what());
        return 1;
    } catch (const std::exception &ex) {
        std::fprintf(stderr, "%s\n", ex.what());
        return 1;
    }
    return 0;
}
