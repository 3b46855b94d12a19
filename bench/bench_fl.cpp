/*
 * bench_fl.cpp - fuzzylite 6 on the engine `robutt-gen export-fll` wrote,
 * with the same environments as bench_rb (envgen.h).
 *
 *   bench_fl time  ENGINE.fll N_OBSTACLES RESOLUTION        ns/step (median of batches)
 *   bench_fl count ENGINE.fll N_OBSTACLES RESOLUTION STEPS  for valgrind --tool=callgrind
 *                                           --toggle-collect='fl::Engine::process()'
 *   bench_fl agree ENGINE.fll ENGINE2.fll N_OBSTACLES RESOLUTION
 *        worst |fuzzylite - Robutt| per output in % of its range, against the
 *        Robutt build linked in (rbx.c over the flat KB variant that has the
 *        FLL's semantics). Circular outputs whose active sets span half a turn
 *        on both placements are counted, not compared (docs/fll-export.md).
 * A step is: set every input from the environment, then Engine::process().
 */
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "envgen.h"
#include "fl_side.hpp"

namespace {

const int N_ENVS = 256;

std::vector<std::vector<rbx_obj_t>> make_envs(int n_obs)
{
    envgen_t g = {12345u};
    std::vector<std::vector<rbx_obj_t>> envs;
    std::vector<rbx_obj_t> objs((size_t)n_obs + 1);
    for (int e = 0; e < N_ENVS; e++) {
        int n = envgen_env(&g, n_obs, objs.data());
        envs.emplace_back(objs.begin(), objs.begin() + n);
    }
    return envs;
}

double circ_diff(double a, double b, double turn)
{
    double d = std::fmod(a - b, turn);
    if (d < 0) {
        d += turn;
    }
    return std::min(d, turn - d);
}

/* Active output-set centres span less than half a turn on this axis? */
bool no_wrap(const flside::Output &o)
{
    double lo = INFINITY, hi = -INFINITY;
    for (const auto &a : flside::Engine::actives(o)) {
        double c = flside::set_centre(a.a, a.b, a.c, a.d);
        lo = std::min(lo, c);
        hi = std::max(hi, c);
    }
    return hi - lo < (o.max - o.min) / 2 - 1e-9;
}

double top_degree(const flside::Output &o)
{
    double top = 0;
    for (const auto &a : flside::Engine::actives(o)) {
        top = std::max(top, a.degree);
    }
    return top;
}

} /* namespace */

int main(int argc, char **argv)
{
    if (argc < 5) {
        std::fprintf(stderr, "usage: see bench/bench_fl.cpp\n");
        return 2;
    }
    const std::string mode = argv[1];
    try {
        flside::Engine fe(argv[2]);
        if (mode == "agree") {
            flside::Engine fe2(argv[3]);
            int n_obs = std::atoi(argv[4]);
            int res = std::atoi(argv[5]);
            fe.set_resolution(res);
            fe2.set_resolution(res);
            if (rbx_init() != 0) {
                std::fprintf(stderr, "bench/bench_fl.cpp:%d: error: rb_engine_init failed\n", __LINE__);
                return 1;
            }
            auto envs = make_envs(n_obs);
            std::vector<double> worst(fe.outputs.size(), 0.0);
            long compared = 0, skipped = 0;
            std::vector<int32_t> val((size_t)rbx_n_outputs());
            std::vector<uint8_t> fired((size_t)rbx_n_outputs());
            for (const auto &env : envs) {
                rbx_step(env.data(), (int)env.size(), val.data(), fired.data(), nullptr);
                fe.process(env);
                bool fe2_done = false;
                for (size_t j = 0; j < fe.outputs.size(); j++) {
                    const flside::Output *o = &fe.outputs[j];
                    double top = top_degree(*o);
                    bool fl_fired = top >= fe.min_activation;
                    bool rb_fired = fired[(size_t)o->index] != 0;
                    if (std::fabs(top - fe.min_activation) < 1.0 / 4096) {
                        skipped++; /* the fired/defaulted decision is within rounding */
                        continue;
                    }
                    if (fl_fired != rb_fired) {
                        worst[j] = 100.0; /* reported as 100 % of the range: never hidden */
                        continue;
                    }
                    if (!fl_fired) {
                        skipped++;
                        continue;
                    }
                    if (o->circular && !no_wrap(*o)) {
                        if (!fe2_done) {
                            fe2.process(env);
                            fe2_done = true;
                        }
                        o = &fe2.outputs[j];
                        if (!no_wrap(*o)) {
                            skipped++;
                            continue;
                        }
                    }
                    double rb = val[(size_t)o->index] / 16.0, fl = o->var->getValue();
                    double span = o->max - o->min;
                    double err = o->circular ? circ_diff(rb, fl, span) : std::fabs(rb - fl);
                    worst[j] = std::max(worst[j], 100.0 * err / span);
                    compared++;
                }
            }
            for (size_t j = 0; j < fe.outputs.size(); j++) {
                std::printf("%s %.5f\n", fe.outputs[j].name.c_str(), worst[j]);
            }
            std::printf("compared %ld skipped %ld\n", compared, skipped);
            return 0;
        }
        int n_obs = std::atoi(argv[3]);
        int res = std::atoi(argv[4]);
        fe.set_resolution(res);
        auto envs = make_envs(n_obs);
        if (mode == "count") {
            long steps = argc > 5 ? std::atol(argv[5]) : 20;
            for (long s = 0; s < steps; s++) {
                fe.process(envs[(size_t)(s % N_ENVS)]);
            }
            std::printf("%ld\n", steps);
            return 0;
        }
        for (int w = 0; w < 64; w++) {
            fe.process(envs[(size_t)(w % N_ENVS)]);
        }
        /* batches of about 2 ms, 31 of them, at most ~2 s in all */
        auto t0 = std::chrono::steady_clock::now();
        fe.process(envs[0]);
        double one = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
        int per = std::max(1, std::min(2000, (int)(2e6 / std::max(one, 1.0))));
        std::vector<double> ns;
        long s = 0;
        for (int b = 0; b < 31; b++) {
            auto b0 = std::chrono::steady_clock::now();
            for (int k = 0; k < per; k++, s++) {
                fe.process(envs[(size_t)(s % N_ENVS)]);
            }
            ns.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - b0).count() / per);
        }
        std::sort(ns.begin(), ns.end());
        std::printf("%.1f\n", ns[ns.size() / 2]);
    } catch (const fl::Exception &ex) {
        std::fprintf(stderr, "%s:0: error: fuzzylite: %s\n", argv[2], ex.what());
        return 1;
    } catch (const std::exception &ex) {
        std::fprintf(stderr, "%s\n", ex.what());
        return 1;
    }
    return 0;
}
